"""Every code block of README.md runs: each ```python, ```sh, ```bash or ```console block is
classified by an HTML comment on the line(s) just above it, invisible on GitHub::

    <!-- readme-test: run -->               run in `make test`, as written
    <!-- readme-test: slow -->              run as written, in `make test-slow` only
    <!-- readme-test: skip: REASON -->      never run; REASON says why (and what covers it)

``run`` and ``slow`` take clauses after a ``;``, each separated by ``;``:

- ``replace "OLD" "NEW"``: run the block with OLD replaced by NEW — a smaller budget for
  `make test` (``learn(16_384)`` → ``learn(4_096)``), a file instead of a viewer. OLD must occur
  in the block, so a substitution cannot go stale;
- ``continue``: a Python block that goes on from the previous Python block of the same section
  runs after it in one interpreter (one namespace), as one test.

A block without a marker, with an unknown mode, a skip without a reason, or a fenced block
without a language fails :func:`test_every_block_is_classified`.

Each block (or chain of blocks) runs in a fresh interpreter or ``bash -euo pipefail``, in a
fresh temporary folder with this environment's ``bin/`` first on ``PATH`` (``waterrunner``,
``python``) and ``MPLBACKEND=Agg``. The folder holds ``runs/shipped/``, a copy of the shipped
policy's run folder, for the blocks that take a run folder of yours. A ``console`` block runs
its ``$ `` lines.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"

PYTHON = ("python", "py")
SHELL = ("sh", "bash", "console", "shell")
MODES = ("run", "slow", "skip")

#: Wall-clock limit of one block (s): a hung block fails instead of stalling the suite.
TIMEOUT_S = 600


@dataclass
class Block:
    """One fenced code block of the README and its marker."""

    line: int  # line of the opening fence (1-based)
    lang: str
    code: str
    section: str
    marker: str | None  # the marker comment's text after "readme-test:", None if absent
    mode: str = ""
    reason: str = ""
    replacements: list[tuple[str, str]] = field(default_factory=list)
    continues: bool = False

    @property
    def label(self) -> str:
        return f"L{self.line}-{self.lang}"


def parse_marker(block: Block) -> None:
    """Fill ``mode``, ``reason``, ``replacements`` and ``continues`` from ``block.marker``
    (raises ValueError naming the problem)."""
    if block.marker is None:
        raise ValueError("no <!-- readme-test: ... --> marker above it")
    mode, _, rest = block.marker.strip().partition(" ")
    mode = mode.rstrip(":;")
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r} (choose from {', '.join(MODES)})")
    block.mode = mode
    if mode == "skip":
        block.reason = rest.strip().lstrip(":").strip()
        if not block.reason:
            raise ValueError("a skip needs a reason: <!-- readme-test: skip: REASON -->")
        return
    lexer = shlex.shlex(rest, posix=True, punctuation_chars=";")
    lexer.whitespace_split = True
    clause: list[str] = []
    for token in [*lexer, ";"]:
        if token != ";":
            clause.append(token)
            continue
        if not clause:
            continue
        if clause[0] == "replace" and len(clause) == 3:
            old, new = clause[1], clause[2]
            if old not in block.code:
                raise ValueError(f"replace: {old!r} is not in the block")
            block.replacements.append((old, new))
        elif clause == ["continue"]:
            if block.lang not in PYTHON:
                raise ValueError("continue is for Python blocks")
            block.continues = True
        else:
            raise ValueError(f"unknown clause {' '.join(clause)!r}")
        clause = []


def readme_blocks(text: str) -> list[Block]:
    """The fenced blocks of ``text`` with their section and marker (not yet parsed)."""
    lines = text.splitlines()
    blocks, section, i = [], "", 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#") and not line.startswith("#!"):
            section = line.lstrip("#").strip()
        fence = re.match(r"^(```+)\s*(\S*)", line)
        if not fence:
            i += 1
            continue
        end = next(
            (j for j in range(i + 1, len(lines)) if lines[j].startswith(fence[1])), len(lines)
        )
        blocks.append(
            Block(
                line=i + 1,
                lang=fence[2].lower(),
                code="\n".join(lines[i + 1 : end]) + "\n",
                section=section,
                marker=_marker_above(lines, i),
            )
        )
        i = end + 1
    return blocks


def _marker_above(lines: list[str], fence: int) -> str | None:
    """The text of a ``<!-- readme-test: ... -->`` comment that ends on the line above."""
    j = fence - 1
    if j < 0 or not lines[j].rstrip().endswith("-->"):
        return None
    while j >= 0 and "<!--" not in lines[j]:
        j -= 1
    comment = " ".join(x.strip() for x in lines[j:fence])
    m = re.fullmatch(r"<!--\s*readme-test:(.*?)-->", comment)
    return m[1].strip() if m else None


def executable(block: Block) -> bool:
    return block.lang in PYTHON + SHELL


def _parsed_blocks() -> list[Block]:
    blocks = [b for b in readme_blocks(README.read_text(encoding="utf-8")) if executable(b)]
    for b in blocks:
        try:
            parse_marker(b)
        except ValueError:
            pass  # reported by test_every_block_is_classified
    return blocks


def chains(blocks: list[Block]) -> list[list[Block]]:
    """The units that run: a block, or a Python block with those that ``continue`` it."""
    units: list[list[Block]] = []
    for b in blocks:
        if b.continues and units and units[-1][-1].lang in PYTHON:
            units[-1].append(b)
        else:
            units.append([b])
    return units


def _code(block: Block) -> str:
    code = block.code
    for old, new in block.replacements:
        code = code.replace(old, new)
    if block.lang == "console":
        code = "".join(line[2:] + "\n" for line in code.splitlines() if line.startswith("$ "))
    return code


def _params(units: list[list[Block]]) -> list:
    """One test per unit, named by its section and place there (``using-it-2-sh``), which
    edits elsewhere in the README do not change."""
    params, seen = [], {}
    for unit in units:
        first = unit[0]
        slug = "-".join(re.findall(r"[a-z0-9]+", first.section.lower())[:4]) or "top"
        seen[slug] = seen.get(slug, 0) + 1
        marks = []
        if first.mode == "slow" or any(b.mode == "slow" for b in unit):
            marks.append(pytest.mark.slow)
        if first.mode == "skip":
            marks.append(pytest.mark.skip(reason=f"README {first.label}: {first.reason}"))
        params.append(pytest.param(unit, id=f"{slug}-{seen[slug]}-{first.lang}", marks=marks))
    return params


def _workdir(tmp_path: Path) -> dict[str, str]:
    """The block's folder (``runs/shipped``) and environment."""
    from waterrunner.evaluation import PRETRAINED_DIR

    shutil.copytree(PRETRAINED_DIR, tmp_path / "runs" / "shipped")
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["MPLBACKEND"] = "Agg"
    env.pop("PYTHONWARNINGS", None)
    return env


def test_every_block_is_classified():
    problems = []
    for b in readme_blocks(README.read_text(encoding="utf-8")):
        if not b.lang:
            problems.append(f"README line {b.line}: a fenced block needs a language")
            continue
        if not executable(b):
            continue
        try:
            parse_marker(b)
        except ValueError as err:
            problems.append(f"README line {b.line} ({b.lang}, section {b.section!r}): {err}")
    assert not problems, "\n".join(problems)


def test_the_marker_grammar():
    """The parser itself, on blocks of a made-up README."""
    text = "\n".join(
        [
            "## A",
            "<!-- readme-test: run; replace 'x = 1' 'x = 2'; replace \"a; b\" \"c\" -->",
            "```python",
            "x = 1  # a; b",
            "```",
            "<!-- readme-test: run; continue -->",
            "```python",
            "assert x == 2",
            "```",
            "<!-- readme-test:",
            "     skip: needs a display -->",
            "```sh",
            "rerun",
            "```",
            "```console",
            "$ true",
            "```",
            "<!-- readme-test: run; replace 'nowhere' 'x' -->",
            "```bash",
            "true",
            "```",
        ]
    )
    first, second, third, fourth, fifth = readme_blocks(text)
    for b in (first, second, third):
        parse_marker(b)
    assert first.replacements == [("x = 1", "x = 2"), ("a; b", "c")]
    assert _code(first) == "x = 2  # c\n"
    assert second.continues and chains([first, second]) == [[first, second]]
    assert (third.mode, third.reason, third.section) == ("skip", "needs a display", "A")
    with pytest.raises(ValueError, match="marker"):
        parse_marker(fourth)
    fourth.code += "some output\n$ echo $((1 + 1))\n"
    assert _code(fourth) == "true\necho $((1 + 1))\n"  # a console block runs its $ lines
    with pytest.raises(ValueError, match="not in the block"):
        parse_marker(fifth)


@pytest.mark.parametrize("unit", _params(chains(_parsed_blocks())))
def test_readme_block(unit: list[Block], tmp_path: Path):
    first = unit[0]
    if first.mode not in MODES:
        pytest.fail(
            f"README line {first.line} has no valid marker (test_every_block_is_classified)"
        )
    env = _workdir(tmp_path)
    if first.lang in PYTHON:
        script = tmp_path / f"readme_{first.label}.py"
        script.write_text("".join(_code(b) for b in unit), encoding="utf-8")
        argv = [sys.executable, str(script)]
    else:
        argv = ["bash", "-euxo", "pipefail", "-c", _code(first)]
    done = subprocess.run(
        argv, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=TIMEOUT_S
    )
    assert done.returncode == 0, (
        f"README block at line {first.line} failed (exit {done.returncode}):\n"
        f"{done.stdout[-3000:]}\n{done.stderr[-6000:]}"
    )
