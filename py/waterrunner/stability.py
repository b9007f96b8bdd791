"""Stability of periodic gaits: Poincaré sections, Floquet multipliers, the stability map.

The paper (§IV, Eqs. 16-24) samples the state at each crank period T = 1/f (a stroboscopic
Poincaré section), estimates the Jacobian J of the section-to-section map at its fixed point and
calls the gait stable when every eigenvalue λ of J (a Floquet multiplier) lies inside the unit
circle. Two estimators (docs/model.md §8):

- ``"shooting"`` (default): Newton on P(z) - z = 0 from the state after a transient, then a
  central-difference Jacobian of the one-period map, checked against a 10x larger difference
  step (``fd_sensitivity``).
- ``"lstsq"``: the paper's least squares (Eqs. 20-23) on section samples, centred and scaled
  and solved by SVD; reports the condition number. Fits short runs from small random
  perturbations of the fixed point (``samples="perturbed"``, default) or the transient itself
  (``samples="transient"``, the paper's data).

Coordinates (``state``): ``"closed"`` is our model's closed state
z = [y, ẏ, θ_t0, θ̇_t0, θ_t1, θ̇_t1, ẋ]; ``"paper"`` is the paper's X = [y, ẏ, y_i, ẏ_i, θ_t, θ̇_t]
(y_i = height of pair 0's foot joint), usable with ``lstsq``. At a stroboscopic section
y_i - y is a constant, so X is rank deficient: its fit has an infinite condition number and a
zero multiplier for that direction.

The paper's own model has tip-only ground contact: pass ``joint_contact=0`` (see
:data:`PAPER_PARAMS`) to reproduce it; our default (``joint_contact=1``) adds contact points at
the foot joint, under which many settings hop chaotically.

>>> r = floquet(1.22e-3, 5.0, 0.003, joint_contact=0.0)
>>> r.classification, bool(r.max_abs < 1)
('stable_limit_cycle', True)
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from waterrunner import _core
from waterrunner._progress import ProgressFn, progress_fn
from waterrunner._validate import number as _number
from waterrunner._validate import real as _real
from waterrunner.errors import InvalidParameterError
from waterrunner.execution import Codec, Executor, Tick
from waterrunner.planar import FRICTION_MODES, PlanarResult

__all__ = [
    "CLASSIFICATIONS",
    "FLOQUET_DEFAULT_DT",
    "METHODS",
    "PAPER_CONFIG",
    "PAPER_MULTIPLIERS",
    "PAPER_PARAMS",
    "PAPER_SETTLING_TIME",
    "SAMPLES",
    "STATES",
    "FloquetResult",
    "StabilityMap",
    "floquet",
    "oscillator_floquet",
    "paper_state",
    "stability_map",
]

#: Integration step of the Floquet work (s): 5e-5, a quarter of the planar model's default, the
#: largest at which the spectrum has converged (see ``benchmarks/floquet_convergence.py``).
FLOQUET_DEFAULT_DT: float = _core.FLOQUET_DEFAULT_DT
#: Estimators of the Jacobian of the Poincaré map.
METHODS = ("shooting", "lstsq")
#: Section coordinates: our closed state or the paper's X.
STATES = ("closed", "paper")
#: Samples the least squares fits.
SAMPLES = ("perturbed", "transient")
#: What a run can be classified as.
CLASSIFICATIONS = ("stable_limit_cycle", "unstable_periodic", "subharmonic", "chaotic", "diverged")

#: The paper's Fig. 12 configuration: EI (N m²), running frequency (Hz), joint damping (N m s).
PAPER_CONFIG: dict[str, float] = {"ei": 1.22e-3, "freq_hz": 5.0, "k_d": 0.003}
#: The paper's contact model: the pad tip is the only contact point (Eqs. 5, 8).
PAPER_PARAMS: dict[str, float] = {"joint_contact": 0.0}
#: The paper's multipliers at :data:`PAPER_CONFIG` (Fig. 12 caption).
PAPER_MULTIPLIERS = np.array(
    [-0.2286, 0.003, 0.1782, 0.4910, 0.0792 + 0.3017j, 0.0792 - 0.3017j], dtype=complex
)
#: The paper's measured settling time at :data:`PAPER_CONFIG` (s, §IV-B, 2 % criterion).
PAPER_SETTLING_TIME = 0.8

_STATE_COLUMNS = ("x", "y", "vx", "vy")


@dataclass(frozen=True)
class FloquetResult:
    """The stability analysis of one periodically driven run.

    ``fixed_point``, ``jacobian`` and ``sections`` are in the coordinates ``names`` (the closed
    state for shooting; ``state`` for lstsq).
    """

    multipliers: np.ndarray
    """Floquet multipliers λ (complex), by decreasing modulus; empty if none were estimated."""
    max_abs: float
    """max|λ| (NaN without multipliers); < 1 is asymptotically stable."""
    fixed_point: np.ndarray | None
    """The fixed point of the Poincaré map."""
    settling_time: float | None
    """Settling time predicted by max|λ|: T ln 0.02 / ln max|λ| (s), for a stable cycle."""
    measured_settling_time: float | None
    """Settling time measured on the transient from the start (s): the first section after
    which every component's |X_i - X_f| stays below 2 % of its largest value (paper §IV-B)."""
    perturbed_settling_time: float | None
    """The same, measured on a run from a small random perturbation of the fixed point (s):
    the linear regime (the start from rest adds a nonlinear touchdown phase)."""
    condition: float | None
    """lstsq: condition number of the centred, scaled regressor (inf if rank deficient)."""
    classification: str
    """One of :data:`CLASSIFICATIONS`."""
    method: str
    """The estimator used."""
    state: str
    """The coordinates of the fit: ``"closed"`` or ``"paper"``."""
    names: tuple[str, ...]
    """Names of the coordinates."""
    period: float
    """Section period T (s)."""
    jacobian: np.ndarray | None
    """Jacobian J of the map at the fixed point."""
    sections: np.ndarray
    """The transient's section samples, one row per period from t = 0."""
    tail_period: int | None
    """Map iterations after which the transient's tail repeats (1 = settled), if it does."""
    rank: int | None = None
    """lstsq: singular values kept."""
    relative_residual: float | None = None
    """lstsq: relative residual of the fit."""
    iterations: int | None = None
    """shooting: Newton iterations."""
    residual: float | None = None
    """shooting: final scaled residual max|P(z) - z| / scale."""
    fd_sensitivity: float | None = None
    """shooting: relative change of the scaled Jacobian when the difference step grows 10x."""
    fd_max_abs_change: float | None = None
    """shooting: change of max|λ| when the difference step grows 10x."""
    diverged: str | None = None
    """Why the run counts as diverged, if it does."""
    dt: float | None = None
    """Integration step used (s) (planar runs)."""
    params: dict[str, float] = field(default_factory=dict, repr=False)
    """Every parameter the run used (planar runs)."""

    @property
    def stable(self) -> bool:
        """A period-T limit cycle with max|λ| < 1 (the paper's criterion)."""
        return self.classification == "stable_limit_cycle"


def _choice(name: str, value: object, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise InvalidParameterError(f"{name} must be one of {allowed}, got {value!r}", name)
    return str(value)


def _count(name: str, value: object, minimum: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InvalidParameterError(f"{name} must be an int >= {minimum}, got {value!r}", name)
    return int(value)


def _options(
    *,
    transient_periods: int,
    skip_periods: int,
    perturbation: float,
    perturbed_runs: int,
    perturbed_periods: int,
    seed: int,
    rcond: float,
    fd_step: float,
    check_fd_step: bool,
) -> dict[str, float]:
    transient_periods = _count("transient_periods", transient_periods, 4)
    skip_periods = _count("skip_periods", skip_periods)
    if skip_periods >= transient_periods:
        raise InvalidParameterError(
            f"skip_periods must be < transient_periods = {transient_periods}, got {skip_periods}",
            "skip_periods",
        )
    return {
        "transient_periods": transient_periods,
        "skip_periods": skip_periods,
        "perturbation": _number("perturbation", perturbation, minimum=0.0, strict=True),
        "perturbed_runs": _count("perturbed_runs", perturbed_runs),
        "perturbed_periods": _count("perturbed_periods", perturbed_periods, 1),
        "seed": _count("seed", seed),
        "rcond": _number("rcond", rcond, minimum=0.0),
        "fd_step": _number("fd_step", fd_step, minimum=0.0, strict=True),
        "check_factor": 10.0 if check_fd_step else 0.0,
    }


def _param_overrides(params: dict[str, float]) -> dict[str, float]:
    """Parameter overrides as floats; their names and ranges are the core's to check."""
    return {name: _real(name, value) for name, value in params.items()}


def result_of(raw: dict[str, Any], method: str, state: str) -> FloquetResult:
    """A :class:`FloquetResult` from the core's analysis dict (planar, oscillator and gait)."""
    names = tuple(raw.pop("names"))
    return FloquetResult(
        multipliers=np.asarray(raw.pop("multipliers"), dtype=complex),
        max_abs=float(raw.pop("max_abs")),
        fixed_point=raw.pop("fixed_point"),
        settling_time=raw.pop("settling_time"),
        measured_settling_time=raw.pop("measured_settling_time"),
        perturbed_settling_time=raw.pop("perturbed_settling_time"),
        condition=raw.pop("condition"),
        classification=raw.pop("classification"),
        method=method,
        state="closed" if method == "shooting" else state,
        names=names,
        period=float(raw.pop("period")),
        jacobian=raw.pop("jacobian"),
        sections=raw.pop("sections"),
        tail_period=raw.pop("tail_period"),
        rank=raw.pop("rank"),
        relative_residual=raw.pop("relative_residual"),
        iterations=raw.pop("iterations"),
        residual=raw.pop("residual"),
        fd_sensitivity=raw.pop("fd_sensitivity"),
        fd_max_abs_change=raw.pop("fd_max_abs_change"),
        diverged=raw.pop("diverged"),
        dt=raw.pop("dt", None),
        params=raw.pop("params", {}),
    )


def floquet(
    ei: float = 1.22e-3,
    freq_hz: float = 5.0,
    k_d: float | None = None,
    method: str = "shooting",
    *,
    state: str = "closed",
    samples: str = "perturbed",
    friction: str = "regularized",
    dt: float | None = None,
    section_phase: float = 0.0,
    transient_periods: int = 40,
    skip_periods: int = 0,
    perturbation: float = 1e-4,
    perturbed_runs: int = 0,
    perturbed_periods: int = 1,
    seed: int = 0,
    rcond: float = 1e-9,
    fd_step: float = 1e-5,
    check_fd_step: bool = True,
    **params: float,
) -> FloquetResult:
    """Floquet multipliers and stability class of the planar robot's gait.

    The robot starts at rest (as :func:`waterrunner.planar.simulate`), runs
    ``transient_periods`` crank periods, and the chosen estimator finds the fixed point of the
    stroboscopic map and its multipliers.

    Args:
        ei: Footpad flexural rigidity EI (N m²).
        freq_hz: Running (crank) frequency (Hz), > 0.
        k_d: PRBM joint damping K_d (N m s/rad); None: the core's default (Table I, 0.003).
        method: ``"shooting"`` or ``"lstsq"``.
        state: Coordinates of the lstsq fit: ``"closed"`` or ``"paper"`` (shooting always uses
            the closed state).
        samples: lstsq samples: ``"perturbed"`` (short runs around the fixed point) or
            ``"transient"`` (the transient from rest, minus ``skip_periods`` leading sections).
        friction: ``"regularized"`` (default; a smooth map) or ``"paper"`` (stick/slip: only
            ``method="lstsq", samples="transient"`` applies, the map carrying hidden stick state).
        section_phase: The section's reference phase Θ0: pair 0's crank angle θ2 (rad, from
            forward) at the sections t = kT; the run from rest starts there too.
        dt: Largest integration step (s, divides the period); default
            :data:`FLOQUET_DEFAULT_DT`, a quarter of the planar default, at which the spectrum
            has converged (the regularised stick is stiff for RK4 at 2e-4 s).
        transient_periods: Periods of the transient from rest (>= 4).
        skip_periods: lstsq on the transient: leading sections left out.
        perturbation: lstsq perturbed: perturbation size in units of each component's scale.
        perturbed_runs: lstsq perturbed: number of runs (0: three per state component).
        perturbed_periods: lstsq perturbed: periods per run.
        seed: Seed of the perturbations.
        rcond: lstsq: relative cut-off of the singular values.
        fd_step: shooting: central-difference step relative to each component's scale.
        check_fd_step: shooting: also difference with a 10x step and report the change.
        **params: Any other parameter (``waterrunner.default_params()``), e.g.
            ``joint_contact=0`` for the paper's tip-only contact.

    Returns:
        A :class:`FloquetResult`.

    Raises:
        InvalidParameterError: (a ``ValueError``) naming the bad argument or parameter, or an
            unsupported combination (shooting with ``friction="paper"``).
    """
    method = _choice("method", method, METHODS)
    state = _choice("state", state, STATES)
    samples = _choice("samples", samples, SAMPLES)
    friction = _choice("friction", friction, FRICTION_MODES)
    freq_hz = _number("freq_hz", freq_hz, minimum=0.0, strict=True)
    dt = FLOQUET_DEFAULT_DT if dt is None else _number("dt", dt, minimum=0.0, strict=True)
    if method == "shooting" and state != "closed":
        raise InvalidParameterError("state must be 'closed' for method 'shooting'", "state")
    options = _options(
        transient_periods=transient_periods,
        skip_periods=skip_periods,
        perturbation=perturbation,
        perturbed_runs=perturbed_runs,
        perturbed_periods=perturbed_periods,
        seed=seed,
        rcond=rcond,
        fd_step=fd_step,
        check_fd_step=check_fd_step,
    )
    # Types here; the parameters' ranges once, in the core.
    given = {"ei": ei, **({} if k_d is None else {"k_d": k_d})}
    overrides = {**{k: _real(k, v) for k, v in given.items()}, **_param_overrides(params)}
    phase = _number("section_phase", section_phase)
    raw = _core.floquet_planar(
        overrides, friction, freq_hz, dt, phase, method, state, samples, options
    )
    return result_of(raw, method, state)


def oscillator_floquet(
    damping: float = 0.2,
    stiffness: float = 4.0,
    cubic: float = 0.0,
    force: float = 1.0,
    freq_hz: float = 0.5,
    method: str = "shooting",
    *,
    z0: tuple[float, float] = (0.0, 0.0),
    steps_per_period: int = 1000,
    samples: str = "perturbed",
    transient_periods: int = 40,
    skip_periods: int = 0,
    perturbation: float = 1e-4,
    perturbed_runs: int = 0,
    perturbed_periods: int = 1,
    seed: int = 0,
    rcond: float = 1e-9,
    fd_step: float = 1e-5,
    check_fd_step: bool = True,
) -> FloquetResult:
    """The same analysis on the forced Duffing oscillator ẍ + c ẋ + k x + β x³ = F cos(2π f t),
    a reference system with known answers (linear for β = 0: the multipliers are the
    eigenvalues of exp(A T), A = [[0, 1], [-k, -c]]). Closed state [x, ẋ], started at ``z0``.

    Arguments as :func:`floquet`; ``damping`` c, ``stiffness`` k, ``cubic`` β, ``force`` F,
    ``freq_hz`` f, ``steps_per_period`` RK4 steps per period.
    """
    method = _choice("method", method, METHODS)
    samples = _choice("samples", samples, SAMPLES)
    coeffs = {
        "damping": _number("damping", damping),
        "stiffness": _number("stiffness", stiffness),
        "cubic": _number("cubic", cubic),
        "force": _number("force", force),
        "freq_hz": _number("freq_hz", freq_hz, minimum=0.0, strict=True),
    }
    steps_per_period = _count("steps_per_period", steps_per_period, 1)
    if len(z0) != 2:
        raise InvalidParameterError(f"z0 must have 2 components, got {z0!r}", "z0")
    start = [_number("z0", v) for v in z0]
    options = _options(
        transient_periods=transient_periods,
        skip_periods=skip_periods,
        perturbation=perturbation,
        perturbed_runs=perturbed_runs,
        perturbed_periods=perturbed_periods,
        seed=seed,
        rcond=rcond,
        fd_step=fd_step,
        check_fd_step=check_fd_step,
    )
    raw = _core.floquet_oscillator(
        *coeffs.values(), steps_per_period, start, method, "closed", samples, options
    )
    return result_of(raw, method, "closed")


@dataclass(frozen=True)
class StabilityMap:
    """A swept stability map (Fig. 13). Per-cell arrays have shape
    ``(len(ei), len(k_d), len(freq_hz))``."""

    ei: np.ndarray
    """EI axis (N m²)."""
    k_d: np.ndarray
    """K_d axis (N m s/rad)."""
    freq_hz: np.ndarray
    """Frequency axis (Hz)."""
    classification: np.ndarray
    """Class of each cell (str), one of :data:`CLASSIFICATIONS`."""
    max_abs: np.ndarray
    """max|λ| of each cell (NaN without multipliers)."""
    multipliers: np.ndarray
    """Multipliers of each cell, shape (..., m), padded with NaN."""
    settling_time: np.ndarray
    """Settling time from max|λ| (s; NaN if not stable)."""
    measured_settling_time: np.ndarray
    """Settling time measured from rest (s; NaN if none)."""
    perturbed_settling_time: np.ndarray
    """Settling time measured from a perturbation of the fixed point (s; NaN if none)."""
    tail_period: np.ndarray
    """Period of the transient's tail in map iterations (0: does not repeat)."""
    method: str
    """Estimator used."""
    params: dict[str, float] = field(default_factory=dict, repr=False)
    """Parameter overrides common to every cell."""

    @property
    def stable(self) -> np.ndarray:
        """Whether each cell is a stable limit cycle."""
        return self.classification == "stable_limit_cycle"

    @property
    def stable_all_frequencies(self) -> np.ndarray:
        """Fig. 13's criterion per (EI, K_d): stable at every frequency of the sweep."""
        return self.stable.all(axis=2)

    def rows(self) -> list[dict[str, Any]]:
        """One dict per cell (EI outer, then K_d, then frequency)."""
        out = []
        for i, ei in enumerate(self.ei):
            for j, kd in enumerate(self.k_d):
                for k, f in enumerate(self.freq_hz):
                    lam = self.multipliers[i, j, k]
                    lam = lam[np.isfinite(lam)]
                    out.append(
                        {
                            "ei": float(ei),
                            "k_d": float(kd),
                            "freq_hz": float(f),
                            "classification": str(self.classification[i, j, k]),
                            "max_abs": float(self.max_abs[i, j, k]),
                            "settling_time": float(self.settling_time[i, j, k]),
                            "measured_settling_time": float(self.measured_settling_time[i, j, k]),
                            "perturbed_settling_time": float(self.perturbed_settling_time[i, j, k]),
                            "tail_period": int(self.tail_period[i, j, k]),
                            "stable_all_frequencies": bool(self.stable_all_frequencies[i, j]),
                            "multipliers": " ".join(f"{c.real:.6g}{c.imag:+.6g}j" for c in lam),
                        }
                    )
        return out

    def write_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write :meth:`rows` as CSV (empty cells for NaN) and return the path."""
        path = Path(path)
        rows = self.rows()
        with path.open("w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            for row in rows:
                w.writerow(
                    {
                        k: ("" if isinstance(v, float) and not math.isfinite(v) else v)
                        for k, v in row.items()
                    }
                )
        return path


def _axis(name: str, values: Iterable[float], strict: bool) -> list[float]:
    try:
        items = list(values)
    except TypeError:
        msg = f"{name} must be a sequence of numbers, got {values!r}"
        raise InvalidParameterError(msg, name) from None
    if not items:
        raise InvalidParameterError(f"{name} must not be empty", name)
    return [_number(name, v, minimum=0.0, strict=strict) for v in items]


def stability_map(
    ei: Iterable[float],
    k_d: Iterable[float],
    freq_hz: Iterable[float] = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0),
    method: str = "shooting",
    *,
    friction: str = "regularized",
    dt: float | None = None,
    transient_periods: int = 40,
    seed: int = 0,
    check_fd_step: bool = False,
    progress: bool | ProgressFn | None = None,
    executor: Executor | None = None,
    **params: float,
) -> StabilityMap:
    """Sweep EI × K_d × running frequency and analyse every cell (Fig. 13).

    Cells run in parallel in the core (rayon) and are independent and seeded by their index,
    so the map does not depend on the thread count, nor on where its cells run: with an
    ``executor`` on Ray, or resumed from a cache, it is bit-identical. Ctrl-C stops the sweep
    within a cell's time (the cells not yet started are skipped).

    Args:
        ei: EI values (N m²).
        k_d: K_d values (N m s/rad).
        freq_hz: Running frequencies (Hz).
        method: ``"shooting"`` or ``"lstsq"`` (perturbed samples).
        friction: Friction mode (regularized: a smooth map).
        dt: Largest integration step (s); default :data:`FLOQUET_DEFAULT_DT`.
        transient_periods: Periods of each cell's transient from rest.
        seed: Base seed (cell i uses seed + i).
        check_fd_step: Shooting: also compute each Jacobian with a 10x step (twice the cost).
        progress: ``True`` for a progress bar on stderr (per cell, with elapsed time and ETA),
            or a callable ``progress(done, total, label)`` called with 0 cells done, then once
            per finished cell (on Ray: per finished chunk of cells); ``None``/``False`` for
            silence (see :mod:`waterrunner._progress`).
        executor: Where the cells run and whether they are cached
            (:class:`~waterrunner.execution.Executor`); None: here, uncached.
        **params: Other parameter overrides, e.g. ``joint_contact=0`` (the paper's model).
    """
    method = _choice("method", method, METHODS)
    friction = _choice("friction", friction, FRICTION_MODES)
    eis = _axis("ei", ei, strict=True)
    kds = _axis("k_d", k_d, strict=False)
    freqs = _axis("freq_hz", freq_hz, strict=True)
    dt = FLOQUET_DEFAULT_DT if dt is None else _number("dt", dt, minimum=0.0, strict=True)
    report = progress_fn(progress, "stability map", "cells")
    options = _options(
        transient_periods=transient_periods,
        skip_periods=0,
        perturbation=1e-4,
        perturbed_runs=0,
        perturbed_periods=1,
        seed=seed,
        rcond=1e-9,
        fd_step=1e-5,
        check_fd_step=check_fd_step,
    )
    overrides = _param_overrides(params)
    label = f"{len(eis)} EI × {len(kds)} K_d × {len(freqs)} f"
    context = {
        "params": overrides,
        "friction": friction,
        "ei": eis,
        "k_d": kds,
        "freq_hz": freqs,
        "dt": dt,
        "method": method,
        "options": options,
    }
    shape = (len(eis), len(kds), len(freqs))
    _core.stability_map_check(*shape)  # a map too large to hold, refused before any cell
    total = math.prod(shape)
    if executor is not None and not isinstance(executor, Executor):
        raise InvalidParameterError(f"executor must be an Executor, got {executor!r}", "executor")
    runner = Executor() if executor is None else executor
    cells = runner.run(
        _map_cells,
        context,
        range(total),
        name="stability-map",
        grain=_LOCAL_CHUNK_CELLS,
        report=None if report is None else (lambda done, _unit: report(done, total, label)),
        codec=_CELL_CODEC,
    )
    width = max((len(c["multipliers"]) for c in cells), default=0)
    lam = np.full((total, width), complex(np.nan, np.nan))
    for row, c in zip(lam, cells, strict=True):
        row[: len(c["multipliers"])] = c["multipliers"]

    def column(key: str, dtype: Any) -> np.ndarray:
        return np.array([c[key] for c in cells], dtype=dtype).reshape(shape)

    return StabilityMap(
        ei=np.asarray(eis),
        k_d=np.asarray(kds),
        freq_hz=np.asarray(freqs),
        classification=column("classification", object).astype(str),
        max_abs=column("max_abs", np.float64),
        multipliers=lam.reshape(*shape, width),
        settling_time=column("settling_time", np.float64),
        measured_settling_time=column("measured_settling_time", np.float64),
        perturbed_settling_time=column("perturbed_settling_time", np.float64),
        tail_period=column("tail_period", np.int64),
        method=method,
        params=overrides,
    )


#: Local runs with a cache: the least cells of a chunk (each written when it ends), enough
#: for rayon to keep the cores busy to the chunk's end.
_LOCAL_CHUNK_CELLS = 8 * (os.cpu_count() or 1)

_CELL_KEYS = (
    "classification",
    "max_abs",
    "settling_time",
    "measured_settling_time",
    "perturbed_settling_time",
    "tail_period",
)


def _cell_from_plain(plain: Any) -> dict[str, Any]:
    """A cell of :func:`_map_cells` read back from the sweep cache (plain data, kept as it
    is); ValueError for anything else."""
    if type(plain) is not dict or sorted(plain) != sorted((*_CELL_KEYS, "multipliers")):
        raise ValueError("not a stability map cell")
    lam = plain["multipliers"]
    if not (isinstance(lam, np.ndarray) and lam.dtype == np.complex128 and lam.ndim == 1):
        raise ValueError("a cell's multipliers are not a complex128 vector")
    if plain["classification"] not in CLASSIFICATIONS:
        raise ValueError(f"unknown classification {plain['classification']!r}")
    for key in _CELL_KEYS[1:]:
        kind = "i" if key == "tail_period" else "f"
        if not (isinstance(plain[key], np.generic) and plain[key].dtype.kind == kind):
            raise ValueError(f"a cell's {key} is not a numpy scalar of dtype kind {kind!r}")
    return plain


#: How the sweep cache keeps a map cell (:class:`~waterrunner.execution.Codec`).
_CELL_CODEC = Codec(decode=_cell_from_plain)


def _boxes(a: int, b: int, nk: int, nf: int) -> list[tuple[int, int, int, int, int, int]]:
    """The flat cell range [a, b) of an EI × K_d × f map (f inner) as few boxes
    ``(i0, i1, j0, j1, k0, k1)`` whose own flat order is the map's: a part of one row, rows
    of one EI, whole EIs."""
    out = []
    plane = nk * nf
    while a < b:
        i, rest = divmod(a, plane)
        j, k = divmod(rest, nf)
        if k or b - a < nf:
            stop = min(b, a - k + nf)
            out.append((i, i + 1, j, j + 1, k, k + stop - a))
            a = stop
        elif j or b - a < plane:
            rows = min((b - a) // nf, nk - j)
            out.append((i, i + 1, j, j + rows, 0, nf))
            a += rows * nf
        else:
            planes = (b - a) // plane
            out.append((i, i + planes, 0, nk, 0, nf))
            a += planes * plane
    return out


def _map_cells(
    context: dict[str, Any],
    cells: Sequence[int],
    threads: int | None,
    tick: Tick | None,
) -> list[dict[str, Any]]:
    """The cells (flat indices) of a map (:class:`~waterrunner.execution.Executor`'s compute):
    each run of consecutive cells as few core calls, each seeded so that its cells get the
    seeds (``seed`` + flat index) they have in the whole map. ``threads`` is the rayon pool's
    (set by the executor)."""
    eis, kds, freqs = context["ei"], context["k_d"], context["freq_hz"]
    nk, nf = len(kds), len(freqs)
    runs: list[list[int]] = []
    for c in cells:
        if runs and c == runs[-1][-1] + 1:
            runs[-1].append(c)
        else:
            runs.append([c])
    out: list[dict[str, Any]] = []
    for run in runs:
        for i0, i1, j0, j1, k0, k1 in _boxes(run[0], run[-1] + 1, nk, nf):
            first = (i0 * nk + j0) * nf + k0
            base = len(out)
            options = {**context["options"], "seed": context["options"]["seed"] + first}
            raw = _core.stability_map(
                context["params"],
                context["friction"],
                eis[i0:i1],
                kds[j0:j1],
                freqs[k0:k1],
                context["dt"],
                context["method"],
                "closed",
                "perturbed",
                options,
                None if tick is None else (lambda done, _total, b=base: tick(b + done, None)),
            )
            lam = np.asarray(raw["multipliers"])
            for n in range(lam.shape[0]):
                out.append({key: raw[key][n] for key in _CELL_KEYS} | {"multipliers": lam[n]})
    return out


def paper_state(run: PlanarResult) -> np.ndarray:
    """The paper's X = [y, ẏ, y_i, ẏ_i, θ_t, θ̇_t] at every recorded step of a planar run
    (pair 0's foot joint and pad), shape (n, 6): the phase plots of Fig. 12."""
    if not isinstance(run, PlanarResult):
        raise InvalidParameterError(f"run must be a PlanarResult, got {type(run).__name__}", "run")
    if run.running_freq_hz <= 0:
        raise InvalidParameterError("run must have a turning crank (running_freq_hz > 0)", "run")
    full = np.column_stack(
        [getattr(run, c) for c in _STATE_COLUMNS]
        + [run.theta_t[:, 0], run.theta_dot_t[:, 0], run.theta_t[:, 1], run.theta_dot_t[:, 1]]
    )
    return _core.planar_paper_state(
        dict(run.params), run.running_freq_hz, full, np.ascontiguousarray(run.crank_angle[:, 0])
    )
