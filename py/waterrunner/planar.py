"""The paper's planar model: body in x and y, trot gait, compliant PRBM footpads on the ground.

>>> from waterrunner.planar import simulate
>>> run = simulate(ei=7.65e-4, freq_hz=3.0, duration=1.0)
>>> run.t.shape == run.y.shape
True
>>> bool(run.distance_per_step > 0)
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from waterrunner import _core
from waterrunner._validate import real as _real
from waterrunner.errors import InvalidParameterError

__all__ = ["FRICTION_MODES", "PlanarResult", "Terrain", "simulate", "terrain_segments"]

#: Friction laws of the ground: the paper's stick/slip (Eqs. 9-10) or regularised Coulomb.
FRICTION_MODES = ("paper", "regularized")


@dataclass(frozen=True)
class PlanarResult:
    """A planar run: arrays with one row per recorded step, and summaries.

    Per-pair arrays have shape ``(n, 2)``: column 0 is the diagonal pair whose crank starts at
    ``crank_phase0``, column 1 the pair half a turn behind. Forces are the ground's on the body
    from both legs of the pair.
    """

    t: np.ndarray
    """Time (s)."""
    x: np.ndarray
    """Forward position of the centre of mass (m)."""
    y: np.ndarray
    """Height of the centre of mass above the ground (m)."""
    vx: np.ndarray
    """Forward velocity (m/s)."""
    vy: np.ndarray
    """Vertical velocity (m/s)."""
    theta_t: np.ndarray
    """PRBM joint deflection θ_t per pair (rad), positive = tip bent up."""
    theta_dot_t: np.ndarray
    """θ̇_t per pair (rad/s)."""
    theta_ct: np.ndarray
    """Contact angle θ_ct = −(φ + c_θ θ_t) per pair (rad); < 0 is surface contact (Fig. 7)."""
    leg_orientation: np.ndarray
    """Leg orientation θ_leg = π + φ per pair (rad), the abscissa of Figs. 6-7."""
    crank_angle: np.ndarray
    """Crank angle θ2 per pair (rad, unwrapped, decreasing: the crank turns clockwise)."""
    fx: np.ndarray
    """Horizontal ground force per pair (N)."""
    fy: np.ndarray
    """Vertical ground force per pair (N)."""
    contact: np.ndarray
    """Whether the pair touches the ground (bool)."""
    energy: np.ndarray
    """Mechanical energy (J); conserved only with cranks still and dissipation off."""
    dt: float
    """Integration step used (s): the largest ≤ the requested one dividing the crank period."""
    steps_per_period: int
    """Integration steps per crank period (0 when the cranks are still)."""
    distance_per_step: float
    """Forward distance per step s (m), one step = one footfall of a pair (Fig. 9)."""
    mean_speed: float
    """Mean forward speed over the steady window (m/s)."""
    contact_fraction: float
    """Fraction of the steady window a pair is on the ground (mean over pairs)."""
    double_support_fraction: float
    """Fraction of the steady window both pairs are on the ground."""
    steady_state_time: float | None
    """Time to steady state by the paper's 2 % criterion (s), or None if it never settles."""
    window_start: float
    """Start of the window the summaries cover (s)."""
    window_end: float
    """End of that window (s)."""
    max_abs_theta_t: float
    """Largest |θ_t| of the run (rad)."""
    prbm_exceeded_fraction: float
    """Fraction of steps with some |θ_t| > 60°, beyond the PRBM's validity."""
    pressure: np.ndarray
    """Pressure D of Eq. 14 on each pair's pad (Pa); 0 out of the water."""
    lift: np.ndarray
    """Vertical water force on all four legs (N)."""
    mean_lift: float
    """Mean water lift on the legs over the summary window (N): the lift per cycle."""
    peak_pressure: float
    """Largest pressure D on a pad over the window (Pa): Fig. 10's load."""
    sank_time: float | None
    """When the body met the water (s), ending the run; None if it stayed up."""
    params: dict[str, float] = field(repr=False)
    """Every parameter value the run used."""
    friction: str = "regularized"
    """Friction mode of the run."""
    running_freq_hz: float = 0.0
    """Crank frequency (Hz)."""

    @property
    def sank(self) -> bool:
        """Whether the robot sank (its body met the water)."""
        return self.sank_time is not None

    @property
    def lift_to_weight(self) -> float:
        """Mean water lift over the robot's weight M g."""
        p = self.params
        mass = p["robot_mass"] + 4 * p["gamma"] * p["pad_mass"]
        return self.mean_lift / (mass * p["gravity"])


Terrain = str | Sequence[tuple[str, float]]
"""``"ground"``, ``"water"``, or segments ``[(kind, length_m), ...]`` along x from x = 0."""


def terrain_segments(terrain: Terrain) -> list[tuple[str, float]] | None:
    """A terrain description converted for the core (``None`` = ground); the core checks the
    kinds and lengths and names the bad segment."""
    if isinstance(terrain, str):
        if terrain in ("ground", "water"):
            return None if terrain == "ground" else [("water", math.inf)]
        raise InvalidParameterError(
            "terrain must be 'ground', 'water' or a list of (kind, length) segments, "
            f"got {terrain!r}",
            "terrain",
        )
    try:
        return [(str(kind), float(length)) for kind, length in terrain]
    except (TypeError, ValueError) as err:
        raise InvalidParameterError(
            f"terrain must be 'ground', 'water' or a list of (kind, length) segments: {err}",
            "terrain",
        ) from None


#: PlanarConfig's field names (as the core's errors give them) → this module's argument names.
_ARGUMENT_OF = {
    "running_freq_hz": "freq_hz",
    "duration_s": "duration",
    "dt_s": "dt",
    "initial_clearance_m": "initial_clearance",
}


def simulate(
    ei: float,
    freq_hz: float,
    k_d: float | None = None,
    duration: float = 2.0,
    friction: str = "regularized",
    dt: float | None = None,
    *,
    terrain: Terrain = "ground",
    crank_phase0: float = 0.0,
    initial_clearance: float = 0.0,
    record_every: int = 1,
    **params: float,
) -> PlanarResult:
    """Simulate the planar robot on level ground.

    Args:
        ei: Flexural rigidity of the footpad EI (N m²).
        freq_hz: Crank (running) frequency (Hz), at most the ``motor_max_freq_hz`` parameter
            (15); 0 holds the cranks still.
        k_d: PRBM joint damping K_d (N m s/rad); None: the core's default (Table I, 0.003).
        duration: Simulated time (s).
        friction: ``"regularized"`` (smooth Coulomb, default) or ``"paper"`` (stick/slip).
        terrain: ``"ground"``, ``"water"`` or ``[(kind, length_m), ...]`` from x = 0; the planar
            robot's legs meet a transition at their foot joint's x.
        dt: Largest integration step (s); default from the convergence study (README).
        crank_phase0: Crank angle of pair 0 at t = 0 (rad, counter-clockwise from forward).
        initial_clearance: Height of the lowest contact point above the ground at t = 0 (m).
        record_every: Keep every n-th step in the arrays (summaries use every step).
        **params: Overrides of any other parameter (see ``waterrunner.default_params()``).

    Returns:
        A :class:`PlanarResult`.

    Raises:
        InvalidParameterError: (a ``ValueError``) naming the bad argument or parameter, also
            for a run too long to hold in memory (``duration``: 2 GiB a request).
        SimulationDivergedError: if the state became non-finite or absurd (faster than 50 m/s,
            the env's criterion).
    """
    # Types here; every range (and the parameter names) once, in the core.
    freq_hz = _real("freq_hz", freq_hz)
    if isinstance(record_every, bool) or not isinstance(record_every, int) or record_every < 1:
        raise InvalidParameterError(
            f"record_every must be an int >= 1, got {record_every!r}", "record_every"
        )
    given = {"ei": ei, **({} if k_d is None else {"k_d": k_d}), **params}
    overrides = {name: _real(name, value) for name, value in given.items()}
    segments = terrain_segments(terrain)
    try:
        raw = _core.planar_simulate(
            overrides,
            friction,
            freq_hz,
            _real("duration", duration),
            _core.PLANAR_DEFAULT_DT if dt is None else _real("dt", dt),
            _real("crank_phase0", crank_phase0),
            _real("initial_clearance", initial_clearance),
            record_every,
            segments,
        )
    except InvalidParameterError as err:
        # The core names PlanarConfig's fields; name this function's arguments instead.
        if err.name in _ARGUMENT_OF:
            raise InvalidParameterError(str(err), _ARGUMENT_OF[err.name]) from None
        raise
    state = raw.pop("state")
    return PlanarResult(
        x=state[:, 0],
        y=state[:, 1],
        vx=state[:, 2],
        vy=state[:, 3],
        theta_t=state[:, 4::2],
        theta_dot_t=state[:, 5::2],
        friction=friction,
        running_freq_hz=freq_hz,
        **raw,
    )
