"""The prose of the paper reports: markdown templates shipped in ``paper/templates/``.

A template file holds named blocks. A block opens with a line ``<!-- NAME -->`` and runs to the
line before the next such line (or the end of the file), blank lines included; text before the
first block is a comment for whoever edits the file. One block is the report itself; the
others are the pieces it repeats (a table row) or leaves out (an optional paragraph).

A block is filled line by line with :meth:`str.format` fields: ``{ei:sci}``, ``{psi:.3f}``. A
format spec may be one of the report's own (``sci``, ``pct``, ..., given to
:class:`Template`); a spec starting with ``?`` writes ``—`` for None (``{t:?.2f}``). A line
that is nothing but one field, ``{rows}``, whose value is a list, becomes the list's items, one
after another (rendered rows, an optional paragraph); an empty list removes the line. Braces
meant as text are doubled, as in :meth:`str.format`.
"""

from __future__ import annotations

import re
import string
from collections.abc import Callable, Mapping
from functools import cache
from importlib import resources
from typing import Any

__all__ = ["Template", "blocks"]

_MARKER = re.compile(r"<!-- ([\w.-]+) -->")
_LIST_LINE = re.compile(r"\{(\w+)\}")


@cache
def blocks(name: str) -> dict[str, tuple[str, ...]]:
    """The blocks of ``templates/<name>.md``: block name → its lines."""
    path = resources.files("waterrunner.paper") / "templates" / f"{name}.md"
    text = path.read_text(encoding="utf-8")
    found: dict[str, tuple[str, ...]] = {}
    current: str | None = None  # text before the first marker is a comment
    lines: list[str] = []

    def close() -> None:
        if current is None:
            return
        if current in found:
            raise ValueError(f"templates/{name}.md: block {current!r} twice")
        found[current] = tuple(lines)

    for line in text.splitlines():
        m = _MARKER.fullmatch(line)
        if m is None:
            lines.append(line)
            continue
        close()
        current, lines = m.group(1), []
    close()
    return found


class _Formatter(string.Formatter):
    def __init__(self, specs: Mapping[str, Callable[[Any], str]]) -> None:
        super().__init__()
        self._specs = specs

    def format_field(self, value: Any, format_spec: str) -> str:
        if format_spec.startswith("?"):
            if value is None:
                return "—"
            format_spec = format_spec[1:]
        if format_spec in self._specs:
            return self._specs[format_spec](value)
        return format(value, format_spec)


class Template:
    """The blocks of ``templates/<name>.md``, rendered with the report's format ``specs``."""

    def __init__(self, name: str, specs: Mapping[str, Callable[[Any], str]]) -> None:
        self.name = name
        self._blocks = blocks(name)
        self._formatter = _Formatter(specs)

    def __call__(self, block: str, **values: Any) -> str:
        """The block ``block`` filled with ``values`` (its lines joined by newlines)."""
        try:
            lines = self._blocks[block]
        except KeyError:
            raise KeyError(f"templates/{self.name}.md has no block {block!r}") from None
        out: list[str] = []
        for line in lines:
            m = _LIST_LINE.fullmatch(line)
            if m is not None and isinstance(values.get(m.group(1)), list):
                out.extend(values[m.group(1)])
            else:
                out.append(self._formatter.vformat(line, (), values))
        return "\n".join(out)
