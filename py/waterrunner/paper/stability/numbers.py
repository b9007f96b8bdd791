"""The computations of the stability reproduction: the Fig. 12 Floquet analyses and transient,
and the numbers the report quotes. No matplotlib."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from waterrunner.paper.stability.constants import PLOT_SAMPLES_PER_PERIOD
from waterrunner.planar import simulate
from waterrunner.stability import (
    CLASSIFICATIONS,
    PAPER_CONFIG,
    PAPER_MULTIPLIERS,
    PAPER_SETTLING_TIME,
    FloquetResult,
    StabilityMap,
    floquet,
    paper_state,
)

__all__ = [
    "SETTLING_FRACTION",
    "fig12_analyses",
    "fig12_transient",
    "inside_unit_circle",
    "map_numbers",
    "multipliers",
    "paper_numbers",
    "predicted_settling_time",
    "result_numbers",
]

#: The 2 % criterion of the settling times (§IV-B).
SETTLING_FRACTION = 0.02


def fig12_analyses(
    dt: float, transient_periods: int, overrides: dict[str, float]
) -> dict[str, FloquetResult]:
    """The Floquet analyses of the paper's Fig. 12 configuration (:data:`PAPER_CONFIG`), by
    their key in the numbers: shooting on our closed state z, least squares on z and on the
    paper's X, and shooting with our default joint contact (``joint_contact = 1``)."""
    common = {"dt": dt, "transient_periods": transient_periods, **overrides}
    with_joints = {**common, "joint_contact": 1.0}
    return {
        "shooting": floquet(**PAPER_CONFIG, method="shooting", **common),
        "lstsq_closed": floquet(**PAPER_CONFIG, method="lstsq", **common),
        "lstsq_paper": floquet(**PAPER_CONFIG, method="lstsq", state="paper", **common),
        "joint_contact_1": floquet(**PAPER_CONFIG, method="shooting", **with_joints),
    }


def fig12_transient(
    dt: float, transient_periods: int, overrides: dict[str, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The paper's X along the transient from rest of the Fig. 12 configuration: every sample
    to plot (about :data:`PLOT_SAMPLES_PER_PERIOD` a period) and the section samples (one per
    crank period, t = 0 first)."""
    period = 1.0 / PAPER_CONFIG["freq_hz"]
    run = simulate(
        PAPER_CONFIG["ei"],
        PAPER_CONFIG["freq_hz"],
        k_d=PAPER_CONFIG["k_d"],
        duration=transient_periods * period,
        dt=dt,
        **overrides,
    )
    x = paper_state(run)
    every = max(1, run.steps_per_period // PLOT_SAMPLES_PER_PERIOD)
    return x[::every], x[:: run.steps_per_period]


def result_numbers(r: FloquetResult) -> dict[str, Any]:
    """What the manifest and the report keep of one Floquet analysis."""
    return {
        "classification": r.classification,
        "multipliers": [[c.real, c.imag] for c in r.multipliers],
        "max_abs": r.max_abs,
        "settling_time": r.settling_time,
        "measured_settling_time": r.measured_settling_time,
        "perturbed_settling_time": r.perturbed_settling_time,
        "condition": r.condition,
        "rank": r.rank,
        "iterations": r.iterations,
        "residual": r.residual,
        "fd_sensitivity": r.fd_sensitivity,
        "tail_period": r.tail_period,
        "names": list(r.names),
    }


def map_numbers(m: StabilityMap) -> dict[str, Any]:
    """The counts and fractions of the Fig. 13 map."""
    cls = m.classification.ravel().tolist()
    unstable = [c for c in cls if c != "stable_limit_cycle"]
    counts = {c: unstable.count(c) for c in CLASSIFICATIONS if c != "stable_limit_cycle"}
    stable_all = [
        [float(m.ei[i]), float(m.k_d[j])]
        for i in range(m.ei.size)
        for j in range(m.k_d.size)
        if m.stable_all_frequencies[i, j]
    ]
    return {
        "cells": len(cls),
        "stable_cells": len(cls) - len(unstable),
        "unstable_classes": counts,
        "stable_all_frequencies": stable_all,
        "stable_fraction_by_ei": m.stable.mean(axis=(1, 2)).tolist(),
        "stable_fraction_by_k_d": m.stable.mean(axis=(0, 2)).tolist(),
        "stable_fraction_by_freq": m.stable.mean(axis=(0, 1)).tolist(),
    }


def paper_numbers() -> dict[str, Any]:
    """The paper's Fig. 12 values, in the form of :func:`result_numbers`."""
    return {
        "multipliers": [[c.real, c.imag] for c in PAPER_MULTIPLIERS],
        "max_abs": float(np.abs(PAPER_MULTIPLIERS).max()),
        "settling_time": PAPER_SETTLING_TIME,
    }


def multipliers(numbers: dict[str, Any]) -> np.ndarray:
    """The complex multipliers of :func:`result_numbers`' ``[[re, im], ...]``."""
    return np.array([complex(a, b) for a, b in numbers["multipliers"]])


def inside_unit_circle(*numbers: dict[str, Any]) -> bool:
    """Every multiplier of every analysis strictly inside the unit circle."""
    return all(abs(complex(a, b)) < 1 for n in numbers for a, b in n["multipliers"])


def predicted_settling_time(max_abs: float, period: float) -> float:
    """The time for a perturbation to fall to 2 % at the rate ``max_abs`` per ``period``:
    T ln 0.02 / ln max|λ|."""
    return period * math.log(SETTLING_FRACTION) / math.log(max_abs)
