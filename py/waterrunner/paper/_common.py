"""What the paper reproductions share: the paper's constants, CSV/figure/manifest writing,
number formatting (progress is :mod:`waterrunner._progress`'s).

This module is light (no matplotlib at import), so that library code such as
:mod:`waterrunner.optimize` can use the paper's constants without loading the plotting stack.
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from waterrunner._core import default_params
from waterrunner._json import jsonable
from waterrunner.errors import InvalidParameterError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "PAPER_GROUND_PARAMS",
    "PAPER_NAMED_EI",
    "PAPER_OPTIMUM_EI",
    "fmt",
    "invalid",
    "output_dir",
    "overrides_note",
    "paper_overrides",
    "save_figure",
    "sci",
    "write_csv",
    "write_manifest",
]

#: The paper's contact model: Eq. 8 acts at the pad tip only (Eqs. 5, 8, 9). Our default model
#: (docs/model.md §3) also lets the foot joint and the pseudo-pivot touch the ground
#: (``joint_contact = 1``); the paper reproductions and the footpad study use the paper's unless
#: told otherwise.
PAPER_GROUND_PARAMS: Mapping[str, float] = {"joint_contact": 0.0}
#: The EI values the paper names in the text (N m²).
PAPER_NAMED_EI = (2.83e-5, 2.27e-4, 7.65e-4, 1.22e-3, 1.81e-3, 6e-3)
#: §III-C: "Ψ is minimized at EI = 7.65e-4 ~ 1.81e-3 Pa m⁴ regardless of the choice of weights".
PAPER_OPTIMUM_EI = (7.65e-4, 1.81e-3)


def invalid(name: str, message: str) -> InvalidParameterError:
    """An :class:`~waterrunner.errors.InvalidParameterError` about the argument ``name``, which
    it carries as ``err.name`` (the command line finds the flag to blame from it)."""
    return InvalidParameterError(message, name)


def fmt(v: object, digits: int = 6) -> str:
    """A CSV cell: ints as ints, bools as 0/1, floats to ``digits`` significant figures, None
    and non-finite values empty."""
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return str(int(bool(v)))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    f = float(v)  # type: ignore[arg-type]
    return f"{f:.{digits}g}" if math.isfinite(f) else ""


def write_csv(path: Path, header: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in rows:
            w.writerow([fmt(v) for v in row])


def save_figure(fig: Figure, path: Path) -> None:
    """Render a ``matplotlib.figure.Figure`` with the Agg canvas (no pyplot, no display)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=120)


def sci(v: float, digits: int = 3) -> str:
    """``7.65e-4`` style: ``digits`` significant figures, short exponent."""
    mant, exp = f"{v:.{digits - 1}e}".split("e")
    mant = mant.rstrip("0").rstrip(".") if "." in mant else mant
    return f"{mant}e{int(exp)}"


def write_manifest(path: Path, manifest: dict[str, Any]) -> dict[str, Any]:
    """Write ``manifest`` (made JSON-safe) to ``path`` and return the JSON-safe version."""
    safe = jsonable(manifest)
    path.write_text(json.dumps(safe, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    return safe


def output_dir(out_dir: str | os.PathLike[str]) -> Path:
    """The output folder, created if missing; an existing non-folder is an error."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise invalid("out_dir", f"out_dir {str(out)!r} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    return out


def paper_overrides(params: Mapping[str, float] | None) -> dict[str, float]:
    """:data:`PAPER_GROUND_PARAMS` updated with ``params``; ``ei`` and unknown names rejected."""
    known = default_params()
    overrides = {k: v for k, v in PAPER_GROUND_PARAMS.items() if k in known}
    overrides.update(params or {})
    if "ei" in overrides:
        raise invalid("params", "params may not set ei: the figures choose it")
    unknown = sorted(set(overrides) - set(known))
    if unknown:
        raise invalid(f"params.{unknown[0]}", f"unknown parameter {unknown[0]!r}")
    return overrides


def overrides_note(params: Mapping[str, float]) -> str:
    """``", joint_contact = 0"``: the contact model and any parameter off its default (not EI)."""
    defaults = default_params()
    diff = [
        f"{k} = {v:g}"
        for k, v in sorted(params.items())
        if k != "ei" and (defaults.get(k) != v or k in PAPER_GROUND_PARAMS)
    ]
    return (", " + ", ".join(diff)) if diff else ""
