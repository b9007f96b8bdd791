"""The footpad stiffness optimisation of §III-C: the cost Ψ of Eq. 15 over a sweep of EI values.

    Ψ(EI) = [w_w Σ_{f = 7…11 Hz} (1 − l_d,f/l0)² + w_g Σ_{f = 1…7 Hz} (1 − s_f/s_max,f)²]
            / (w_w + w_g)

The water term uses Fig. 10's projected length ratio l_d/l0 (clipped to [0, 1]) of the pad
under each water frequency's peak pressure; the ground term uses Fig. 9's distance per step s
and, per frequency, s_max = the largest s over the EI values swept (docs/model.md §7).
:func:`footpad_cost` runs the whole sweep in the native core (``_core.footpad_cost``: every
(EI, frequency) run in parallel) and returns a :class:`FootpadCost` holding every term, so that
Ψ for other weights (:meth:`FootpadCost.psi_for`) needs no new simulation.

Decisions (the core's defaults, kept here):

- the pressure of a water frequency is measured with a rigid pad (``pressure_ei`` = 1 N m²);
- ground runs last 6 s (longer windows average out the noise of chaotic gaits), water runs 2 s;
- the ground term uses the paper's tip-only ground contact,
  :data:`waterrunner.paper._common.PAPER_GROUND_PARAMS` (``joint_contact = 0``), unless
  ``joint_contact`` is passed; water runs never touch the ground, so it does not matter there.

>>> cost = footpad_cost([3e-4, 1.2e-3, 5e-3], ground_freqs_hz=[3, 5],
...                     water_freqs_hz=[9], ground_duration=1.5, water_duration=1.0)
>>> cost.psi.shape, cost.distance_per_step.shape, cost.length_ratio.shape
((3,), (3, 2), (3, 1))
>>> bool(np.allclose(cost.psi, (cost.water_term + cost.ground_term) / 2))
True
>>> cost.minimiser in cost.ei
True
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from waterrunner import _core
from waterrunner._validate import number as _number
from waterrunner._validate import numbers as _numbers
from waterrunner.errors import InvalidParameterError
from waterrunner.paper._common import PAPER_GROUND_PARAMS
from waterrunner.planar import FRICTION_MODES
from waterrunner.water import PRESSURE_EI, WATER_DURATION_S, _params

__all__ = [
    "GROUND_DURATION_S",
    "GROUND_FREQS_HZ",
    "WATER_FREQS_HZ",
    "FootpadCost",
    "footpad_cost",
]

#: Frequencies of Eq. 15's ground term (Hz).
GROUND_FREQS_HZ = tuple(float(f) for f in range(1, 8))
#: Frequencies of Eq. 15's water term (Hz).
WATER_FREQS_HZ = tuple(float(f) for f in range(7, 12))
#: Simulated time of each ground run of the study (s).
GROUND_DURATION_S = 6.0


def _weights(weights: object) -> tuple[float, float]:
    """``(w_w, w_g)``: two finite numbers >= 0, not both 0."""
    try:
        w_w, w_g = weights  # type: ignore[misc]
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"weights must be a pair (w_w, w_g) of numbers, got {weights!r}", "weights"
        ) from None
    w_w = _number("weights[0] (w_w)", w_w, minimum=0.0)
    w_g = _number("weights[1] (w_g)", w_g, minimum=0.0)
    if w_w + w_g <= 0.0:
        raise InvalidParameterError(f"weights must not both be 0, got {weights!r}", "weights")
    return w_w, w_g


def _psi(water_term: np.ndarray, ground_term: np.ndarray, weights: object) -> np.ndarray:
    """Eq. 15: (w_w · water_term + w_g · ground_term) / (w_w + w_g)."""
    w_w, w_g = _weights(weights)
    return (w_w * water_term + w_g * ground_term) / (w_w + w_g)


def _frozen(a: object) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class FootpadCost:
    """Ψ of Eq. 15 and everything it is made of, per EI of a sweep (arrays are read-only)."""

    ei: np.ndarray
    """The EI values swept (N m²), shape ``(n_ei,)``, in the order given."""
    psi: np.ndarray
    """Ψ for :attr:`weights`, shape ``(n_ei,)``."""
    water_term: np.ndarray
    """Σ over the water frequencies of (1 − l_d/l0)², shape ``(n_ei,)``."""
    ground_term: np.ndarray
    """Σ over the ground frequencies of (1 − s/s_max)², shape ``(n_ei,)``."""
    distance_per_step: np.ndarray
    """Distance per step s on ground (m), shape ``(n_ei, n_ground_f)``."""
    s_max: np.ndarray
    """Largest s over the EI values, per ground frequency (m), shape ``(n_ground_f,)``."""
    peak_pressure: np.ndarray
    """Peak pad pressure D per water frequency (Pa), shape ``(n_water_f,)``."""
    length_ratio: np.ndarray
    """l_d/l0 clipped to [0, 1], shape ``(n_ei, n_water_f)``."""
    lift_reduction_percent: np.ndarray
    """Fig. 10's 100 (1 − l_d/l0) (%), shape ``(n_ei, n_water_f)``."""
    weights: tuple[float, float]
    """``(w_w, w_g)`` of :attr:`psi`."""
    ground_freqs_hz: np.ndarray
    """Frequencies of the ground term (Hz)."""
    water_freqs_hz: np.ndarray
    """Frequencies of the water term (Hz)."""
    ground_duration: float
    """Simulated time of each ground run (s)."""
    water_duration: float
    """Simulated time of each water (pressure) run (s)."""
    pressure_ei: float
    """Rigidity of the pad the pressures were measured with (N m²)."""
    friction: str
    """Ground friction law of the ground runs."""
    params: dict[str, float] = field(repr=False)
    """Every parameter value of the runs (``ei`` is the default's; the sweep sets it)."""

    def psi_for(self, weights: Sequence[float]) -> np.ndarray:
        """Ψ for other weights ``(w_w, w_g)``, from the stored terms (no new simulation)."""
        return _psi(self.water_term, self.ground_term, weights)

    def minimiser_for(self, weights: Sequence[float]) -> float:
        """The EI of the sweep with the smallest Ψ for ``weights`` (the first on a tie)."""
        return float(self.ei[int(np.argmin(self.psi_for(weights)))])

    @property
    def minimiser(self) -> float:
        """The EI of the sweep with the smallest :attr:`psi` (the first on a tie)."""
        return float(self.ei[int(np.argmin(self.psi))])

    @property
    def psi_min(self) -> float:
        """The smallest :attr:`psi`."""
        return float(np.min(self.psi))


def footpad_cost(
    ei_values: Iterable[float],
    weights: Sequence[float] = (1.0, 1.0),
    *,
    ground_freqs_hz: Iterable[float] = GROUND_FREQS_HZ,
    water_freqs_hz: Iterable[float] = WATER_FREQS_HZ,
    ground_duration: float = GROUND_DURATION_S,
    water_duration: float = WATER_DURATION_S,
    pressure_ei: float = PRESSURE_EI,
    friction: str = "regularized",
    **params: float,
) -> FootpadCost:
    """Sweep the pad rigidity and compute Ψ of Eq. 15 with all its terms.

    Runs ``len(ei_values) × len(ground_freqs_hz)`` ground runs and ``len(water_freqs_hz)``
    water runs, in parallel in the native core.

    Args:
        ei_values: Pad rigidities EI to sweep (N m²), each > 0. s_max is taken over them, so
            Ψ depends on the sweep, as in the paper.
        weights: ``(w_w, w_g)``, the weights of the water and ground terms (>= 0, not both 0).
        ground_freqs_hz: Frequencies of the ground term (Hz), default 1, 2, …, 7.
        water_freqs_hz: Frequencies of the water term (Hz), default 7, 8, …, 11.
        ground_duration: Simulated time of each ground run (s), default 6.
        water_duration: Simulated time of each water (pressure) run (s), default 2.
        pressure_ei: Rigidity of the pad the water pressures are measured with (N m²),
            default 1 (rigid).
        friction: Ground friction law (``"regularized"`` or ``"paper"``).
        **params: Overrides of any other parameter, on top of the paper's tip-only ground
            contact (``joint_contact = 0``); ``ei`` is set by ``ei_values``. The beam has the
            pad's length ``r_l`` and width ``2 r_f``.

    Returns:
        A :class:`FootpadCost`.

    Raises:
        InvalidParameterError: (a ``ValueError``) naming the bad argument or parameter.
        SimulationDivergedError: if a run diverges.
    """
    eis = _numbers("ei_values", ei_values)
    w = _weights(weights)
    ground_f = _numbers("ground_freqs_hz", ground_freqs_hz)
    water_f = _numbers("water_freqs_hz", water_freqs_hz)
    ground_duration = _number("ground_duration", ground_duration, minimum=0.0, strict=True)
    water_duration = _number("water_duration", water_duration, minimum=0.0, strict=True)
    pressure_ei = _number("pressure_ei", pressure_ei, minimum=0.0, strict=True)
    if friction not in FRICTION_MODES:
        raise InvalidParameterError(
            f"friction must be one of {FRICTION_MODES}, got {friction!r}", "friction"
        )
    full = _params({**PAPER_GROUND_PARAMS, **params}, reserved={"ei": "ei_values"})
    raw = _core.footpad_cost(
        full, eis, ground_f, water_f, ground_duration, water_duration, pressure_ei, friction
    )
    water_term = _frozen(raw["water_term"])
    ground_term = _frozen(raw["ground_term"])
    length_ratio = _frozen(raw["length_ratio"])
    return FootpadCost(
        ei=_frozen(raw["ei"]),
        psi=_frozen(_psi(water_term, ground_term, w)),
        water_term=water_term,
        ground_term=ground_term,
        distance_per_step=_frozen(raw["distance_per_step"]),
        s_max=_frozen(raw["s_max"]),
        peak_pressure=_frozen(raw["peak_pressure"]),
        length_ratio=length_ratio,
        lift_reduction_percent=_frozen(100.0 * (1.0 - length_ratio)),
        weights=w,
        ground_freqs_hz=_frozen(ground_f),
        water_freqs_hz=_frozen(water_f),
        ground_duration=ground_duration,
        water_duration=water_duration,
        pressure_ei=pressure_ei,
        friction=friction,
        params=full,
    )
