"""The computations of the water reproduction: the EI grid, the runs on water, the curves of
Fig. 10 and the numbers the report quotes. No matplotlib."""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from waterrunner import water
from waterrunner._progress import ProgressFn
from waterrunner.optimize import FootpadCost, _psi
from waterrunner.paper._common import PAPER_NAMED_EI, PAPER_OPTIMUM_EI, invalid, sci
from waterrunner.paper.water.constants import (
    DEFAULT_EI_COUNT,
    EI_RANGE,
    FIG10_CURVE_POINTS,
    FIG10_CURVE_TOP_FACTOR,
    FLAT_FRACTION,
    LIFT_FREQ_HZ,
    NEAR_ZERO_PERCENT,
    PAPER_FULL_REDUCTION_EI,
    PAPER_NO_REDUCTION_EI,
    ROBOT_EI,
    STAY_UP_FREQS_HZ,
    WEIGHTINGS,
    weight_key,
)
from waterrunner.planar import simulate

__all__ = [
    "beam",
    "ei_grid",
    "fig10_curves",
    "nearest",
    "report_numbers",
    "stay_up_runs",
    "unclipped_length_ratio",
    "water_runs",
]


def ei_grid(count: int = DEFAULT_EI_COUNT) -> list[float]:
    """``count`` log-spaced EI values over :data:`EI_RANGE` and the paper's named values
    (:data:`~waterrunner.paper._common.PAPER_NAMED_EI`), merged and sorted (N m²)."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 2:
        raise invalid("ei_count", f"ei_count must be an int >= 2, got {count!r}")
    values = sorted({*np.geomspace(*EI_RANGE, int(count)).tolist(), *PAPER_NAMED_EI})
    merged: list[float] = []
    for v in values:  # a named value equal to a grid value up to rounding counts once
        if merged and math.isclose(v, merged[-1], rel_tol=1e-9):
            continue
        merged.append(v)
    return merged


def nearest(values: np.ndarray, target: float) -> int:
    return int(np.argmin(np.abs(np.log(np.asarray(values) / target))))


def beam(cost: FootpadCost) -> tuple[float, float]:
    """The beam of Fig. 10: the pad's length r_l and width 2 r_f (m)."""
    return cost.params["r_l"], 2.0 * cost.params["r_f"]


def fig10_curves(cost: FootpadCost) -> tuple[np.ndarray, np.ndarray]:
    """Smooth Fig. 10 curves: EI values and the reduction (%) ``[water f][EI]``."""
    length, width = beam(cost)
    top = max(float(cost.ei.max()), FIG10_CURVE_TOP_FACTOR * PAPER_NO_REDUCTION_EI)
    curve_ei = np.geomspace(float(cost.ei.min()), top, FIG10_CURVE_POINTS)
    curves = np.array(
        [
            water.lift_reduction_percent(curve_ei, float(d), length=length, width=width)
            for d in cost.peak_pressure
        ]
    )
    return curve_ei, curves


def unclipped_length_ratio(cost: FootpadCost) -> np.ndarray:
    """The beam's l_d/l0 before clipping, ``[water f][EI]`` (negative: curled past its clamp)."""
    length, width = beam(cost)
    return np.array(
        [
            water.projected_length_ratio(cost.ei, d, length=length, width=width)
            for d in cost.peak_pressure
        ]
    )


def water_runs(
    eis: np.ndarray,
    overrides: dict[str, float],
    progress: ProgressFn | None,
    start: int,
    total: int,
) -> list[dict[str, Any]]:
    """Per EI: the minimum running frequency and the run at :data:`LIFT_FREQ_HZ` (in threads:
    the core releases the GIL)."""

    def one(ei: float) -> dict[str, Any]:
        f_min = water.min_running_frequency(ei, **overrides)
        r = simulate(
            ei, LIFT_FREQ_HZ, duration=water.MIN_FREQ_DURATION_S, terrain="water", **overrides
        )
        return {
            "ei": float(ei),
            "min_running_frequency_hz": f_min,
            "lift_freq_hz": LIFT_FREQ_HZ,
            "sank": r.sank,
            "sank_time": r.sank_time,
            "lift_to_weight": r.lift_to_weight,
            "mean_lift": r.mean_lift,
            "peak_pressure": r.peak_pressure,
            "max_abs_theta_t_deg": math.degrees(r.max_abs_theta_t),
        }

    rows: list[dict[str, Any]] = []
    workers = max(1, min(len(eis), os.cpu_count() or 1))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for k, row in enumerate(pool.map(one, [float(e) for e in eis])):
            rows.append(row)
            if progress is not None:
                f_min = row["min_running_frequency_hz"]
                progress(
                    start + k + 1,
                    total,
                    f"water runs: EI = {sci(row['ei'])}, minimum frequency "
                    + ("none" if f_min is None else f"{f_min:.2f} Hz"),
                )
    return rows


def stay_up_runs(overrides: dict[str, float]) -> list[dict[str, Any]]:
    rows = []
    for f in STAY_UP_FREQS_HZ:
        r = simulate(ROBOT_EI, f, duration=water.MIN_FREQ_DURATION_S, terrain="water", **overrides)
        rows.append(
            {
                "ei": ROBOT_EI,
                "freq_hz": f,
                "duration": water.MIN_FREQ_DURATION_S,
                "sank": r.sank,
                "sank_time": r.sank_time,
                "lift_to_weight": r.lift_to_weight,
                "peak_pressure": r.peak_pressure,
            }
        )
    return rows


def report_numbers(
    cost: FootpadCost,
    curve_ei: np.ndarray,
    curves: np.ndarray,
    raw_ratio: np.ndarray,
    water_rows: list[dict[str, Any]],
    stay_up: list[dict[str, Any]],
) -> dict[str, Any]:
    in_band = lambda ei: PAPER_OPTIMUM_EI[0] <= ei <= PAPER_OPTIMUM_EI[1]  # noqa: E731
    minimisers = {}
    for w in WEIGHTINGS:
        psi = cost.psi_for(w)
        i = int(np.argmin(psi))
        near = cost.ei[psi <= psi[i] * (1.0 + FLAT_FRACTION)]
        minimisers[weight_key(w)] = {
            "weights": list(w),
            "ei": float(cost.ei[i]),
            "psi": float(psi[i]),
            "in_paper_range": in_band(float(cost.ei[i])),
            "near_min_ei": [float(near.min()), float(near.max())],
            "near_min_count": int(near.size),
            "psi_at_paper_range": [
                float(psi[nearest(cost.ei, PAPER_OPTIMUM_EI[0])]),
                float(psi[nearest(cost.ei, PAPER_OPTIMUM_EI[1])]),
            ],
        }

    length, width = beam(cost)
    i_full = nearest(cost.ei, PAPER_FULL_REDUCTION_EI)
    i_zero = nearest(cost.ei, PAPER_NO_REDUCTION_EI)
    soft = cost.ei <= PAPER_FULL_REDUCTION_EI * (1 + 1e-9)
    stiff = cost.ei >= PAPER_NO_REDUCTION_EI * (1 - 1e-9)
    per_freq = {}
    for k, f in enumerate(cost.water_freqs_hz):
        red = cost.lift_reduction_percent[:, k]
        full = curves[k] >= 100.0
        small = curves[k] < NEAR_ZERO_PERCENT
        # the stiffest EI of the curve still at 100 %, and the softest from which it stays < 1 %
        full_up_to = float(curve_ei[full].max()) if full.any() else None
        tail = np.flatnonzero(~small)
        near_zero_from = (
            float(curve_ei[tail[-1] + 1])
            if tail.size and tail[-1] + 1 < curve_ei.size
            else (float(curve_ei[0]) if not tail.size else None)
        )
        short = [float(e) for e, r in zip(cost.ei[soft], red[soft], strict=True) if r < 100.0]
        per_freq[f"{f:g}"] = {
            "peak_pressure": float(cost.peak_pressure[k]),
            "reduction_at_no_reduction_ei": float(red[i_zero]),
            "reduction_at_full_reduction_ei": float(red[i_full]),
            "max_reduction_at_or_above_no_reduction_ei": float(red[stiff].max()),
            "min_reduction_at_or_below_full_reduction_ei": float(red[soft].min()),
            "ei_below_full_reduction_short_of_100": short,
            "q_below_full_reduction_short_of_100": [
                float(cost.peak_pressure[k]) * width * length**3 / e for e in short
            ],
            "min_unclipped_ratio_at_or_below_full_reduction_ei": float(raw_ratio[k][soft].min()),
            "full_reduction_up_to_ei": full_up_to,
            "near_zero_from_ei": near_zero_from,
        }

    # sensitivity: the paper's "100 % below" rule applied to the curled (spiral) pads
    ratio = np.array(cost.length_ratio)
    for k in range(cost.water_freqs_hz.size):
        curled = np.flatnonzero(raw_ratio[k] <= 0.0)
        if curled.size:
            ratio[cost.ei <= cost.ei[curled].max(), k] = 0.0
    paper_water_term = np.sum((1.0 - ratio) ** 2, axis=1)
    paper_rule = {
        weight_key(w): float(cost.ei[int(np.argmin(_psi(paper_water_term, cost.ground_term, w)))])
        for w in WEIGHTINGS
    }

    robot = water_rows[nearest(np.array([r["ei"] for r in water_rows]), ROBOT_EI)]
    return {
        "ei_grid": cost.ei,
        "minimisers": minimisers,
        "paper_rule_minimisers": paper_rule,
        "fig10": per_freq,
        "fig10_eis": {
            "full_reduction": float(cost.ei[i_full]),
            "no_reduction": float(cost.ei[i_zero]),
        },
        "peak_pressure": {
            f"{f:g}": d for f, d in zip(cost.water_freqs_hz, cost.peak_pressure, strict=True)
        },
        "s_max": {f"{f:g}": s for f, s in zip(cost.ground_freqs_hz, cost.s_max, strict=True)},
        "robot": {
            "ei": robot["ei"],
            "min_running_frequency_hz": robot["min_running_frequency_hz"],
        },
        "water_runs": water_rows,
        "stay_up": stay_up,
    }
