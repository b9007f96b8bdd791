"""``waterrunner paper --out DIR``: every reproduction (ground, water, stability) into one folder
and one report.

:func:`reproduce_all` runs each reproduction into a subfolder of ``out_dir`` (``ground/``,
``water/``, ``stability/``) and writes ``report.md``: the verdict rules, one table of every paper
anchor beside our value and its verdict (the rows of the sub-reports' tables, with a column
naming the part), then each part's figures, embedded from its subfolder; and ``verdicts.md``:
the rules and one short line per row (part, quantity, paper, ours, verdict), the table
``waterrunner paper`` prints (:func:`verdict_table`). A reproduction that is not available in
this build is listed as missing rather than failing the whole run.
"""

from __future__ import annotations

import importlib
import json
import os
import re
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from waterrunner._progress import ProgressFn
from waterrunner.errors import InvalidParameterError
from waterrunner.execution import Executor
from waterrunner.paper import verdict

__all__ = ["PARTS", "reproduce_all", "verdict_rows", "verdict_table"]

#: Part name → (module, entry point, title).
PARTS: dict[str, tuple[str, str, str]] = {
    "ground": ("waterrunner.paper.ground", "reproduce_ground", "Ground locomotion (Figs. 4, 6–9)"),
    "water": ("waterrunner.paper.water", "reproduce_water", "Water locomotion (Figs. 10–11)"),
    "stability": (
        "waterrunner.paper.stability",
        "reproduce_stability",
        "Stability (Figs. 12–13)",
    ),
}

_IMAGE = re.compile(r"!\[([^\]]*)\]\(([^)]+)\)")
#: The header of every part's table.
_HEADER = ["paper statement", "paper value", "ours", "verdict"]


def _entry(part: str) -> Callable[..., dict[str, Any]] | None:
    module, name, _ = PARTS[part]
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        return None


def _table_rows(text: str) -> tuple[list[str], list[str]]:
    """The header cells and the body rows (as raw markdown lines) of the first table."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("|") and i + 1 < len(lines) and lines[i + 1].startswith("|---"):
            header = [c.strip() for c in line.strip("|").split("|")]
            body = []
            for row in lines[i + 2 :]:
                if not row.startswith("|"):
                    break
                body.append(row)
            return header, body
    return [], []


def _figures(text: str, folder: str) -> list[str]:
    """The sub-report's image lines, with paths relative to the combined report."""
    out = []
    for line in text.splitlines():
        m = _IMAGE.search(line)
        if m:
            out.append(f"![{m.group(1)}]({folder}/{m.group(2)})")
            out.append("")
            out.append(f"*{m.group(1)}.*")
            out.append("")
    return out


def reproduce_all(
    out_dir: str | os.PathLike[str],
    *,
    progress: bool | ProgressFn | None = None,
    parts: tuple[str, ...] = tuple(PARTS),
    executor: Executor | None = None,
) -> dict[str, Any]:
    """Run the reproductions ``parts`` into subfolders of ``out_dir`` and write the combined
    ``report.md``, ``verdicts.md`` and ``manifest.json``; returns the manifest (``parts``: each
    part's manifest, ``missing``: parts not available in this build, ``verdicts``: every row's
    verdict with its part, ``timings``: each part's wall time, s). ``executor`` is where the
    stability part's map runs (:func:`~waterrunner.paper.stability.reproduce_stability`)."""
    unknown = [p for p in parts if p not in PARTS]
    if unknown:
        raise InvalidParameterError(f"unknown part {unknown[0]!r} (expected one of {tuple(PARTS)})")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InvalidParameterError(f"out_dir {str(out)!r} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    manifests: dict[str, Any] = {}
    missing: list[str] = []
    timings: dict[str, float] = {}
    for part in parts:
        fn = _entry(part)
        if fn is None:
            missing.append(part)
            continue
        t0 = time.perf_counter()
        extra = {"executor": executor} if part == "stability" and executor is not None else {}
        manifests[part] = fn(out / part, progress=progress, **extra)
        timings[part] = time.perf_counter() - t0
    rows = verdict_rows({"parts": manifests})

    lines = ["# Park & Sitti, compliant footpad: paper vs waterrunner", ""]
    lines.append(
        "Each part was reproduced into its own folder (its `report.md` has the details and its "
        "CSV files the data). The table collects every paper anchor beside our value and its "
        "verdict; [verdicts.md](verdicts.md) has them in short."
    )
    if missing:
        lines.append("")
        lines.append("Not available in this build: " + ", ".join(missing) + ".")
    lines.append("")
    if rows:
        lines.extend(verdict.rules_section([v for _, v in rows]))
        lines.append("")
    combined: list[str] = []
    separate: dict[str, tuple[list[str], list[str]]] = {}
    texts: dict[str, str] = {}
    for part in manifests:
        text = (out / part / "report.md").read_text(encoding="utf-8")
        texts[part] = text
        header, body = _table_rows(text)
        if header == _HEADER:
            combined.extend(f"| {part} {row}" for row in body)
        elif header:
            separate[part] = (header, body)
    if combined:
        lines.append("| part | " + " | ".join(_HEADER) + " |")
        lines.append("|" + "---|" * (len(_HEADER) + 1))
        lines.extend(combined)
        lines.append("")
    for part, (header, body) in separate.items():
        lines.append(f"### {PARTS[part][2]}: anchors")
        lines.append("")
        lines.append("| " + " | ".join(header) + " |")
        lines.append("|" + "---|" * len(header))
        lines.extend(body)
        lines.append("")
    for part, text in texts.items():
        lines.append(f"## {PARTS[part][2]}")
        lines.append("")
        lines.append(f"Details: [{part}/report.md]({part}/report.md).")
        lines.append("")
        lines.extend(_figures(text, part))
    report = out / "report.md"
    report.write_text("\n".join(lines) + "\n", encoding="utf-8")
    verdicts_md = out / "verdicts.md"
    verdicts_md.write_text(_verdicts_md(rows, missing), encoding="utf-8")
    manifest = {
        "figure": "all",
        "out_dir": str(out.resolve()),
        "parts": manifests,
        "missing": missing,
        "verdicts": [{"part": part, **v.to_dict()} for part, v in rows],
        "timings": timings,
        "files": {
            "report_md": str(report.resolve()),
            "verdicts_md": str(verdicts_md.resolve()),
            "manifest_json": str(out / "manifest.json"),
        },
    }
    (out / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n", encoding="utf-8")
    return manifest


def verdict_rows(manifest: dict[str, Any]) -> list[tuple[str, verdict.Verdict]]:
    """``(part, verdict)`` for every row of every part of a :func:`reproduce_all` manifest (or
    of ``{"parts": {part: manifest}}``), in the order of the parts and their tables."""
    return [
        (part, verdict.Verdict(**v))
        for part, m in manifest["parts"].items()
        for v in m.get("verdicts", [])
    ]


def verdict_table(manifest: dict[str, Any]) -> str:
    """The verdicts of a :func:`reproduce_all` manifest as plain text: one line per row (part,
    quantity, paper, ours, verdict), then the count."""
    rows = verdict_rows(manifest)
    return verdict.table(rows) + f"\n\n{verdict.summary(v for _, v in rows)}"


def _verdicts_md(rows: list[tuple[str, verdict.Verdict]], missing: list[str]) -> str:
    lines = ["# Park & Sitti, compliant footpad: what waterrunner reproduces", ""]
    lines += verdict.rules_section([v for _, v in rows]) if rows else ["No verdicts."]
    if missing:
        lines += ["", "Not available in this build: " + ", ".join(missing) + "."]
    lines += ["", verdict.table(rows, markdown=True), ""]
    return "\n".join(lines)
