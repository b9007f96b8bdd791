"""The YAML of the training files (``training/hyperparams/*.yml``, a run's ``config.yml``),
without a YAML library: none of the package's dependencies brings one, and the files must read
the same whether or not PyYAML happens to be installed.

The subset read and written here is what those files need, and every file in it is also
plain YAML (PyYAML and any other reader agree on it):

- block mappings, nested by indentation (spaces only), ``key: value`` or ``key:`` then a
  more indented block; keys are plain words or quoted strings;
- scalars: ``null``/``~``, ``true``/``false``, integers, floats with a dot (``0.0003``,
  ``3.0e-4``: ``3e-4`` and ``1.0e5`` are refused, YAML 1.1 reads them as strings), ``.inf``,
  ``'single'`` or ``"double"`` (JSON) quoted strings, or a plain word (a string);
- flow collections written as JSON: ``[64, 64]``, ``[["ground", 1.0], ["water", 2.0]]``,
  ``{"pi": [64]}``, ``{}``;
- ``#`` comments on their own line or after a value.

Anything else (block sequences, anchors, tags, multi-line strings) is refused with the line
number. :func:`dump` writes floats with a dot and a signed exponent (``1.0e-05``), which is
what YAML 1.1 readers need to see a float.

>>> text = dump({"a": {"b": 1, "c": [1.5, "x"]}, "lr": 1e-05, "s": "two words"})
>>> print(text, end="")
a:
  b: 1
  c: [1.5, "x"]
lr: 1.0e-05
s: "two words"
>>> loads(text) == {"a": {"b": 1, "c": [1.5, "x"]}, "lr": 1e-05, "s": "two words"}
True
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from typing import Any

__all__ = ["YamlError", "dump", "loads"]

_PLAIN_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*\Z")
_INT = re.compile(r"[-+]?[0-9][0-9_]*\Z")
_FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9][0-9_]*\.[0-9_]*)([eE][-+][0-9]+)?\Z")
#: What YAML 1.1 readers (PyYAML) take for a string although it looks like a float.
_NOT_A_YAML11_FLOAT = re.compile(r"[-+]?[0-9.]+([eE][0-9]+|[eE][-+]?[0-9]+)\Z")
_SPECIAL = {
    "null": None,
    "~": None,
    "true": True,
    "false": False,
    ".inf": math.inf,
    "+.inf": math.inf,
    "-.inf": -math.inf,
    ".nan": math.nan,
}


class YamlError(ValueError):
    """A file outside the supported subset; the message gives the line."""


# --------------------------------------------------------------------------------------------
# reading


def _strip_comment(line: str) -> str:
    """``line`` without a trailing ``# comment`` (a ``#`` inside quotes stays)."""
    quote = None
    escaped = False
    for i, ch in enumerate(line):
        if quote:
            if escaped:
                escaped = False
            elif ch == "\\" and quote == '"':
                escaped = True
            elif ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i].rstrip()
    return line.rstrip()


def _scalar(text: str, where: str) -> Any:
    text = text.strip()
    if text.lower() in _SPECIAL:
        return _SPECIAL[text.lower()]
    if text[:1] in '[{"':
        try:
            return json.loads(text)
        except json.JSONDecodeError as err:
            raise YamlError(f"{where}: flow values must be JSON ({err.msg}): {text!r}") from None
    if text[:1] == "'":
        if len(text) < 2 or not text.endswith("'"):
            raise YamlError(f"{where}: unterminated string {text!r}")
        return text[1:-1].replace("''", "'")
    if _INT.match(text):
        return int(text.replace("_", ""))
    if _FLOAT.match(text):
        return float(text.replace("_", ""))
    if _NOT_A_YAML11_FLOAT.match(text):
        raise YamlError(
            f"{where}: write {text!r} with a dot and a signed exponent (3.0e-4, 1.0e+6): "
            "YAML 1.1 readers take it for a string"
        )
    if text[:1] in "&*!|>-%@`" or ": " in text:
        raise YamlError(f"{where}: unsupported YAML {text!r} (see waterrunner._yaml)")
    return text


def _key(text: str, where: str) -> str:
    text = text.strip()
    if text[:1] in "'\"":
        value = _scalar(text, where)
        if not isinstance(value, str):
            raise YamlError(f"{where}: bad key {text!r}")
        return value
    if not text or not _PLAIN_KEY.match(text):
        raise YamlError(f"{where}: bad key {text!r}")
    return text


def _split_key(content: str, where: str) -> tuple[str, str]:
    """``key: value`` → (key, value text); the colon is the first one outside quotes."""
    quote = None
    for i, ch in enumerate(content):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == ":" and (i + 1 == len(content) or content[i + 1] == " "):
            return _key(content[:i], where), content[i + 1 :].strip()
    raise YamlError(f"{where}: expected 'key: value', got {content!r}")


def _pure_loads(text: str, source: str) -> Any:
    lines: list[tuple[int, int, str]] = []  # (line number, indent, content)
    for number, raw in enumerate(text.splitlines(), start=1):
        if "\t" in raw[: len(raw) - len(raw.lstrip())]:
            raise YamlError(f"{source}:{number}: indent with spaces, not tabs")
        content = _strip_comment(raw)
        if not content.strip() or content.strip() in ("---", "..."):
            continue
        lines.append((number, len(content) - len(content.lstrip()), content.strip()))
    if not lines:
        return None
    if len(lines) == 1 and not re.search(r":( |$)", lines[0][2]):
        return _scalar(lines[0][2], f"{source}:{lines[0][0]}")
    pos = 0

    def block(indent: int) -> dict[str, Any]:
        nonlocal pos
        out: dict[str, Any] = {}
        while pos < len(lines):
            number, ind, content = lines[pos]
            where = f"{source}:{number}"
            if ind < indent:
                break
            if ind > indent:
                raise YamlError(f"{where}: unexpected indentation")
            if content.startswith("- ") or content == "-":
                raise YamlError(f"{where}: block sequences are not supported; write [a, b]")
            key, value = _split_key(content, where)
            if key in out:
                raise YamlError(f"{where}: duplicate key {key!r}")
            pos += 1
            if value:
                out[key] = _scalar(value, where)
            elif pos < len(lines) and lines[pos][1] > indent:
                out[key] = block(lines[pos][1])
            else:
                out[key] = None
        return out

    result = block(lines[0][1])
    if pos < len(lines):
        raise YamlError(f"{source}:{lines[pos][0]}: unexpected indentation")
    return result


def loads(text: str, source: str = "<yaml>") -> Any:
    """Parse ``text``, the subset above, whatever else is installed (PyYAML, which Ray brings,
    would read a key ``off:`` as ``False``: a file must not change meaning with the install).

    Raises:
        YamlError: naming ``source`` and the line, for text outside the subset.
    """
    return _pure_loads(text, source)


# --------------------------------------------------------------------------------------------
# writing


def _float(v: float) -> str:
    if math.isnan(v):
        return ".nan"
    if math.isinf(v):
        return ".inf" if v > 0 else "-.inf"
    text = repr(v)
    if "e" in text:
        mantissa, exponent = text.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        if exponent[0] not in "+-":
            exponent = "+" + exponent
        text = f"{mantissa}e{exponent}"
    return text


def _flow(value: Any, nested: bool = False) -> str:
    """A value on one line: a scalar, or JSON for lists and mappings (``nested``: inside
    one, where a non-finite float has no JSON form)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if nested and not math.isfinite(value):
            raise ValueError(f"cannot write {value!r} inside a list or mapping")
        return _float(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_flow(v, True) for v in value) + "]"
    if isinstance(value, Mapping):
        items = ", ".join(f"{json.dumps(str(k))}: {_flow(v, True)}" for k, v in value.items())
        return "{" + items + "}"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as YAML")


def dump(data: Mapping[str, Any], indent: int = 0) -> str:
    """``data`` (mappings of scalars, lists and mappings) as block-style YAML text."""
    lines = []
    pad = " " * indent
    for k, v in data.items():
        key = k if isinstance(k, str) and _PLAIN_KEY.match(k) else json.dumps(str(k))
        if isinstance(v, Mapping) and v:
            lines.append(f"{pad}{key}:\n{dump(v, indent + 2)}")
        else:
            lines.append(f"{pad}{key}: {_flow(v)}\n")
    return "".join(lines)
