"""Argument checks shared by the Python API: numbers that must be finite and in range, each
failure an :class:`~waterrunner.errors.InvalidParameterError` naming the argument."""

from __future__ import annotations

import math
from collections.abc import Iterable
from numbers import Real

import numpy as np

from waterrunner.errors import InvalidParameterError

__all__ = ["number", "numbers", "real"]


def real(name: str, value: object) -> float:
    """``value`` as a float if it is a real number (not a bool), else an error naming it. Only
    the type: the core checks the range, once, where the value enters it."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (Real, np.floating)):
        raise InvalidParameterError(f"{name} must be a real number, got {value!r}", name)
    return float(value)


def number(
    name: str,
    value: object,
    *,
    minimum: float | None = None,
    strict: bool = False,
) -> float:
    """A finite real number ``>= minimum`` (``> minimum`` if ``strict``), or an error naming it:
    for the arguments that only Python uses (the core's own are checked by the core)."""
    v = real(name, value)
    if not math.isfinite(v):
        raise InvalidParameterError(f"{name} must be finite, got {v}", name)
    if minimum is not None and (v <= minimum if strict else v < minimum):
        op = ">" if strict else ">="
        raise InvalidParameterError(f"{name} must be {op} {minimum:g}, got {v:g}", name)
    return v


def numbers(name: str, values: object, *, minimum: float = 0.0, strict: bool = True) -> list[float]:
    """A non-empty sequence of numbers, each checked by :func:`number` (as ``name[i]``)."""
    if isinstance(values, (str, bytes)) or not isinstance(values, (Iterable, np.ndarray)):
        raise InvalidParameterError(f"{name} must be a sequence of numbers, got {values!r}", name)
    seq = values.ravel().tolist() if isinstance(values, np.ndarray) else list(values)
    out = [number(f"{name}[{i}]", v, minimum=minimum, strict=strict) for i, v in enumerate(seq)]
    if not out:
        raise InvalidParameterError(f"{name} needs at least one value", name)
    return out
