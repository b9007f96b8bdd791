"""Reproductions of the paper's figures (Park & Sitti, compliant footpad).

Each reproduction is one module with one entry point that writes PNG figures, the CSV data behind
them and a ``report.md`` comparing the paper's statements with our numbers, and returns a
JSON-serialisable manifest:

- :func:`waterrunner.paper.ground.reproduce_ground` — ground locomotion, Figs. 4 and 6–9.
- :func:`waterrunner.paper.water.reproduce_water` — water locomotion and the footpad cost,
  Figs. 10 and 11.
- :func:`waterrunner.paper.stability.reproduce_stability` — stability, Figs. 12 and 13.
- :func:`waterrunner.paper.report.reproduce_all` — all of them, one combined report and
  ``verdicts.md``.

Every row of a report's table carries a verdict (reproduced, partly, not) by the rules of
:mod:`waterrunner.paper.verdict`, which the report states at its top.

The command line exposes them as ``waterrunner paper <name>`` (``waterrunner paper ground``,
``waterrunner paper water``, ``waterrunner paper stability``) and ``waterrunner paper --out
DIR``. The entry points are imported on first use, so that importing
this package (or its light ``_common`` module) does not load matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from waterrunner.paper.ground import reproduce_ground
    from waterrunner.paper.report import reproduce_all
    from waterrunner.paper.stability import reproduce_stability
    from waterrunner.paper.water import reproduce_water

__all__ = ["reproduce_all", "reproduce_ground", "reproduce_stability", "reproduce_water"]

_ENTRY_POINTS = {
    "reproduce_all": "waterrunner.paper.report",
    "reproduce_ground": "waterrunner.paper.ground",
    "reproduce_stability": "waterrunner.paper.stability",
    "reproduce_water": "waterrunner.paper.water",
}


def __getattr__(name: str) -> Any:
    if name in _ENTRY_POINTS:
        import importlib

        return getattr(importlib.import_module(_ENTRY_POINTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
