"""Running on water (§III-B): the footpad's deflection under hydrodynamic pressure (Fig. 10),
the pressure each running frequency puts on the pad (Eq. 14), and the lowest frequency at which
the planar robot stays up.

The numerics are in the native core; this module validates arguments and converts results.

- :func:`projected_length_ratio` — l_d/l0 of a 40 mm cantilever (the pad) under a uniform
  pressure: a planar elastica, clamped at one end, with a **follower** load (normal to the bent
  beam, like water pressure; docs/model.md §6) or a **dead** load (fixed direction). The ratio
  depends only on q = w L³/EI with w = pressure × width; for the follower load it reaches 0 at
  q ≈ 14.33 and is negative beyond (the beam curled past its clamp).
- :func:`lift_reduction_percent` — Fig. 10's 100 (1 − l_d/l0), clipped to [0, 100].
- :func:`peak_pressure` — the per-cycle peak pad pressure D of Eq. 14 (averaged over the
  cycles of the steady window) of the planar robot running on water at a frequency, measured
  with a rigid pad (``pressure_ei`` =
  1 N m²) as the paper takes it from its rigid-foot water model; the beam then adds the
  compliance.
- :func:`min_running_frequency` — bisection on the crank frequency for "stays up for 3 s".

>>> round(projected_length_ratio(1e-3, 0.0), 6)  # no load: the beam stays straight
1.0
>>> q = 7.0  # w L³ / EI
>>> ei = 1e-3
>>> pressure = q * ei / (0.04 * 0.04**3)  # Pa, for the default 40 mm × 40 mm pad
>>> round(projected_length_ratio(ei, pressure), 3)
0.63
>>> round(lift_reduction_percent(ei, pressure), 1)
37.0
>>> lift_reduction_percent(ei, 3 * pressure)  # curled past its clamp: clipped
100.0
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from waterrunner import _core
from waterrunner._validate import number as _number
from waterrunner._validate import numbers as _numbers
from waterrunner._validate import real as _real
from waterrunner.errors import InvalidParameterError

__all__ = [
    "LOADS",
    "MIN_FREQ_DURATION_S",
    "PAD_LENGTH_M",
    "PAD_WIDTH_M",
    "PRESSURE_EI",
    "WATER_DURATION_S",
    "lift_reduction_percent",
    "min_running_frequency",
    "peak_pressure",
    "projected_length_ratio",
]

_DEFAULTS = _core.default_params()

#: Directions of the beam's distributed load: normal to the bent beam, or fixed.
LOADS = ("follower", "dead")
#: Pad length r_l (m), the beam's length (the default parameter).
PAD_LENGTH_M: float = _DEFAULTS["r_l"]
#: Pad width 2 r_f (m), the beam's width (the default parameter).
PAD_WIDTH_M: float = 2.0 * _DEFAULTS["r_f"]
#: Rigidity of the "rigid" pad the pressure of a frequency is measured with (N m²).
PRESSURE_EI = 1.0
#: Simulated time of a pressure run (s): the study's default.
WATER_DURATION_S = 2.0
#: "Stays up" means: the body does not meet the water for this long (s).
MIN_FREQ_DURATION_S = 3.0


# --------------------------------------------------------------------------------------------
# argument checks (shared with waterrunner.optimize)


def _params(params: Mapping[str, object], *, reserved: Mapping[str, str]) -> dict[str, float]:
    """A complete parameter dict for the core: the defaults with ``params`` on top.

    ``reserved`` maps parameter names that an argument sets to that argument's name (``ei`` →
    ``pressure_ei``): passing them in ``params`` is an error. The names and ranges are the
    core's to check.
    """
    full = dict(_core.default_params())
    for name, value in params.items():
        if name in reserved:
            raise InvalidParameterError(
                f"parameter {name!r} is set by the {reserved[name]} argument", name
            )
        full[name] = _real(name, value)
    return full


def _load(load: object) -> str:
    if load not in LOADS:
        raise InvalidParameterError(f"load must be one of {LOADS}, got {load!r}", "load")
    return str(load)


# --------------------------------------------------------------------------------------------
# Fig. 10: the cantilever


def _elementwise(
    core_fn: Any, ei: float | Any, pressure_pa: float | Any, length: float, width: float, load: str
) -> float | np.ndarray:
    """Validate and broadcast (ei, pressure) and apply a core cantilever function per element."""
    length = _number("length", length, minimum=0.0, strict=True)
    width = _number("width", width, minimum=0.0, strict=True)
    load = _load(load)
    scalar = np.ndim(ei) == 0 and np.ndim(pressure_pa) == 0
    try:
        e_arr, p_arr = np.broadcast_arrays(
            np.asarray(ei, dtype=object), np.asarray(pressure_pa, dtype=object)
        )
    except ValueError:
        raise InvalidParameterError(
            f"ei and pressure_pa must broadcast, got shapes {np.shape(ei)} and "
            f"{np.shape(pressure_pa)}"
        ) from None
    out = np.empty(e_arr.shape)
    for idx in np.ndindex(e_arr.shape):
        e = _number("ei", e_arr[idx], minimum=0.0, strict=True)
        p = _number("pressure_pa", p_arr[idx], minimum=0.0)
        out[idx] = core_fn(e, p, length, width, load)
    return float(out[()]) if scalar else out


def projected_length_ratio(
    ei: float | Any,
    pressure_pa: float | Any,
    length: float = PAD_LENGTH_M,
    width: float = PAD_WIDTH_M,
    load: str = "follower",
) -> float | np.ndarray:
    """Projected length ratio l_d/l0 of the pad under a uniform pressure (Fig. 3a, Fig. 10).

    Args:
        ei: Flexural rigidity EI (N m²), > 0. A number or an array (broadcast with
            ``pressure_pa``).
        pressure_pa: Uniform pressure D (Pa), >= 0; the load per length is D × ``width``.
        length: Beam length l0 (m), > 0; default the pad length r_l.
        width: Beam width (m), > 0; default the pad width 2 r_f.
        load: ``"follower"`` (normal to the bent beam: pressure; default) or ``"dead"``.

    Returns:
        (r(L) − r(0))·t(0) / L: 1 for a straight beam, negative for a beam curled past its
        clamp (follower load beyond q = w L³/EI ≈ 14.33). A float for scalar inputs, else an
        array of the broadcast shape.

    Raises:
        InvalidParameterError: (a ``ValueError``) naming the bad argument.
    """
    return _elementwise(_core.projected_length_ratio, ei, pressure_pa, length, width, load)


def lift_reduction_percent(
    ei: float | Any,
    pressure_pa: float | Any,
    length: float = PAD_LENGTH_M,
    width: float = PAD_WIDTH_M,
    load: str = "follower",
) -> float | np.ndarray:
    """Fig. 10's lift reduction 100 (1 − l_d/l0) in %, clipped to [0, 100].

    The paper: "the reduction is set to be 100 % because too much deflection results in higher
    than 100 % reduction". A follower-loaded beam folded back past its clamp (q beyond ≈ 14.33)
    keeps 100 % even where, curled further into a spiral, its tip projects forward again. Same
    arguments as :func:`projected_length_ratio`; the same ratio as the water term of
    :func:`waterrunner.optimize.footpad_cost`.
    """
    return _elementwise(_core.lift_reduction_percent, ei, pressure_pa, length, width, load)


# --------------------------------------------------------------------------------------------
# Eq. 14: the pressure of a running frequency


def peak_pressure(
    freq_hz: float | Iterable[float],
    *,
    pressure_ei: float = PRESSURE_EI,
    duration: float = WATER_DURATION_S,
    **params: float,
) -> float | np.ndarray:
    """Peak pad pressure D (Pa, Eq. 14) of the planar robot running on water at ``freq_hz``.

    Args:
        freq_hz: Crank frequency (Hz), > 0, or a sequence of them (run in parallel).
        pressure_ei: Rigidity of the pad the pressure is measured with (N m²); default a rigid
            pad (1 N m²), so that the pressure is the rigid-foot load the beam then bends under.
        duration: Simulated time of each run (s); the per-cycle peaks are averaged over the
            run's steady window (a robot that sinks reports its peaks before sinking).
        **params: Overrides of any other parameter (``waterrunner.default_params()``).

    Returns:
        A float for a scalar ``freq_hz``, else an array with one pressure per frequency.
    """
    pressure_ei = _number("pressure_ei", pressure_ei, minimum=0.0, strict=True)
    duration = _number("duration", duration, minimum=0.0, strict=True)
    full = _params(params, reserved={"ei": "pressure_ei"})
    scalar = np.ndim(freq_hz) == 0
    if scalar:
        freqs = [_number("freq_hz", freq_hz, minimum=0.0, strict=True)]
    else:
        freqs = _numbers("freq_hz", freq_hz)
    out = np.array(_core.peak_pressures(full, freqs, duration, pressure_ei), dtype=float)
    return float(out[0]) if scalar else out


# --------------------------------------------------------------------------------------------
# the lowest running frequency


def min_running_frequency(
    ei: float | None = None,
    *,
    lo_hz: float = 1.0,
    hi_hz: float = 15.0,
    tol_hz: float = 0.1,
    duration: float = MIN_FREQ_DURATION_S,
    **params: float,
) -> float | None:
    """The lowest crank frequency (Hz) at which the planar robot stays up on water.

    "Stays up": its body does not meet the water within ``duration`` (default 3 s). Bisection
    on [``lo_hz``, ``hi_hz``] to within ``tol_hz``: the returned frequency stays up and one
    ``tol_hz`` below it did not; ``lo_hz`` itself if that already stays up. Assumes staying up
    is monotone in the frequency over the bracket.

    Args:
        ei: Pad rigidity EI (N m²); default the default parameter (1.22e-3, the robot's pad).
        lo_hz, hi_hz: The bracket (Hz), 0 < lo_hz < hi_hz.
        tol_hz: Bisection tolerance (Hz), > 0.
        duration: How long the robot must stay up (s).
        **params: Overrides of any other parameter.

    Returns:
        The frequency, or ``None`` if the robot sinks even at ``hi_hz``.
    """
    overrides = dict(params)
    if ei is not None:
        if "ei" in overrides:
            raise InvalidParameterError("parameter 'ei' is set by the ei argument", "parameter")
        overrides["ei"] = _number("ei", ei, minimum=0.0, strict=True)
    lo_hz = _number("lo_hz", lo_hz, minimum=0.0, strict=True)
    hi_hz = _number("hi_hz", hi_hz, minimum=0.0, strict=True)
    if hi_hz <= lo_hz:
        raise InvalidParameterError(f"hi_hz must be > lo_hz ({lo_hz:g}), got {hi_hz:g}", "hi_hz")
    tol_hz = _number("tol_hz", tol_hz, minimum=0.0, strict=True)
    duration = _number("duration", duration, minimum=0.0, strict=True)
    full = _params(overrides, reserved={})
    if full["ei"] <= 0.0:
        raise InvalidParameterError(f"ei must be > 0, got {full['ei']:g}", "ei")
    found = _core.min_running_frequency(full, lo_hz, hi_hz, tol_hz, duration)
    return None if found is None else float(found)
