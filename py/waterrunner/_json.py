"""JSON-safe values, shared by the command line, the paper reproductions and the baselines.

Light on purpose (numpy only): the command line's parsers and library code import it without
loading matplotlib.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["finite_or_none", "jsonable"]


def finite_or_none(v: float | None) -> float | None:
    """``v`` as a float, or None when it is None, NaN or infinite."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def jsonable(obj: Any) -> Any:
    """``obj`` with mappings as dicts with str keys, tuples and numpy arrays as lists, paths as
    str, numpy scalars as Python ones and non-finite floats as None; anything else as it is.

    >>> jsonable({1: (np.float64(0.5), float("inf")), "p": Path("a/b"), "n": np.arange(2)})
    {'1': [0.5, None], 'p': 'a/b', 'n': [0, 1]}
    """
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return finite_or_none(float(obj))
    return obj
