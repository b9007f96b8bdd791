"""The files of the water reproduction: Figs. 10 and 11, the water-run figure (PNG + CSV)
and the CSV-only tables."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from waterrunner import water
from waterrunner.optimize import FootpadCost
from waterrunner.paper._common import PAPER_OPTIMUM_EI, save_figure, sci, write_csv
from waterrunner.paper.water.constants import (
    LIFT_FREQ_HZ,
    PAPER_FULL_REDUCTION_EI,
    PAPER_NO_REDUCTION_EI,
    PAPER_RUNNING_FREQS_HZ,
    ROBOT_EI,
    WEIGHTINGS,
    weight_key,
    weight_label,
)
from waterrunner.paper.water.numbers import beam, nearest

__all__ = ["fig10", "fig11", "fig_water", "ground_csv", "pressure_csv", "stay_up_csv"]

_COLORS = matplotlib.colormaps["tab10"].colors
_MARKERS = "osD^v"


def fig10(
    out: Path,
    cost: FootpadCost,
    curve_ei: np.ndarray,
    curves: np.ndarray,
    raw: np.ndarray,
    note: str,
) -> dict[str, Path]:
    """Fig. 10 (PNG + CSV): the reduction vs EI per water frequency; ``curve_ei``, ``curves``
    from :func:`~waterrunner.paper.water.numbers.fig10_curves`, ``raw`` the unclipped ratio."""
    length, width = beam(cost)
    rows = []
    for k, f in enumerate(cost.water_freqs_hz):
        d = cost.peak_pressure[k]
        for i, ei in enumerate(cost.ei):
            q = d * width * length**3 / ei
            rows.append(
                (
                    f,
                    d,
                    ei,
                    q,
                    raw[k, i],
                    cost.length_ratio[i, k],
                    cost.lift_reduction_percent[i, k],
                )
            )
    csv_path = out / "fig10_lift_reduction.csv"
    write_csv(
        csv_path,
        [
            "freq_hz",
            "peak_pressure_pa",
            "ei_N_m2",
            "q_wL3_over_EI",
            "length_ratio_unclipped",
            "length_ratio",
            "lift_reduction_percent",
        ],
        rows,
    )

    fig = Figure(figsize=(9.4, 5.8), layout="constrained")
    ax = fig.add_subplot()
    ax.axvspan(curve_ei[0] / 1.15, PAPER_FULL_REDUCTION_EI, color="tab:red", alpha=0.06, lw=0)
    ax.axvspan(PAPER_NO_REDUCTION_EI, curve_ei[-1] * 1.15, color="tab:green", alpha=0.10, lw=0)
    ax.axvline(PAPER_FULL_REDUCTION_EI, color="tab:red", ls="--", lw=1.2)
    ax.axvline(PAPER_NO_REDUCTION_EI, color="tab:green", ls="--", lw=1.2)
    for k, f in enumerate(cost.water_freqs_hz):
        d = float(cost.peak_pressure[k])
        curve = curves[k]
        color, m = _COLORS[k % len(_COLORS)], _MARKERS[k % len(_MARKERS)]
        ax.plot(curve_ei, curve, "-", color=color, lw=1.5, label=f"{f:g} Hz (D = {d:.0f} Pa)")
        ax.plot(cost.ei, cost.lift_reduction_percent[:, k], m, color=color, ms=5, mfc="white")
    ax.plot([], [], "o", color="0.3", mfc="white", label="EI values of the Ψ sweep")
    handles, labels = ax.get_legend_handles_labels()
    handles += [Patch(color="tab:red", alpha=0.2), Patch(color="tab:green", alpha=0.25)]
    labels += [
        f"paper: 100 % below EI = {sci(PAPER_FULL_REDUCTION_EI)}",
        f"paper: ≈ 0 % above EI = {sci(PAPER_NO_REDUCTION_EI)}",
    ]
    ax.set_xscale("log")
    ax.set_xlim(curve_ei[0] / 1.15, curve_ei[-1] * 1.15)
    ax.set_ylim(-3.0, 105.0)
    ax.set_xlabel("flexural rigidity EI (N m²)")
    ax.set_ylabel("lift reduction 100 (1 − l_d / l0) (%)")
    ax.set_title(
        "Fig. 10: lift reduction by the pad's deflection under hydrodynamic pressure\n"
        f"{length * 1e3:.0f} mm × {width * 1e3:.0f} mm clamped elastica, uniform follower load "
        "= each frequency's peak pressure D\n"
        f"(D from the planar robot on water with a rigid pad, EI = {cost.pressure_ei:g} N m², "
        f"{cost.water_duration:g} s runs{note})",
        fontsize=10.5,
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(handles, labels, loc="center right", fontsize=8.5, title="running frequency")
    png_path = out / "fig10_lift_reduction.png"
    save_figure(fig, png_path)
    return {"png": png_path, "csv": csv_path}


def fig11(out: Path, cost: FootpadCost, note: str) -> dict[str, Path]:
    """Fig. 11 (PNG + CSV): Ψ vs EI for each weighting, and its two terms."""
    psis = {w: cost.psi_for(w) for w in WEIGHTINGS}
    csv_path = out / "fig11_cost.csv"
    write_csv(
        csv_path,
        ["ei_N_m2", "water_term", "ground_term", *(f"psi_{weight_key(w)}" for w in WEIGHTINGS)],
        [
            (ei, cost.water_term[i], cost.ground_term[i], *(psis[w][i] for w in WEIGHTINGS))
            for i, ei in enumerate(cost.ei)
        ],
    )

    fig = Figure(figsize=(9.4, 8.0), layout="constrained")
    ax, ax_t = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    for a in (ax, ax_t):
        a.axvspan(*PAPER_OPTIMUM_EI, color="tab:green", alpha=0.12, lw=0)
        a.grid(True, which="both", alpha=0.3)
    for k, w in enumerate(WEIGHTINGS):
        psi = psis[w]
        i = int(np.argmin(psi))
        color = _COLORS[k]
        ax.plot(cost.ei, psi, "-", marker=_MARKERS[k], ms=4, color=color, lw=1.5, label=None)
        ax.plot(
            cost.ei[i],
            psi[i],
            "*",
            ms=17,
            color=color,
            mec="k",
            mew=0.8,
            zorder=5,
            label=f"{weight_label(w)}: min Ψ = {psi[i]:.3f} at EI = {sci(cost.ei[i])}",
        )
    handles, labels = ax.get_legend_handles_labels()
    handles.append(Patch(color="tab:green", alpha=0.25))
    labels.append(f"paper's optimum EI = {sci(PAPER_OPTIMUM_EI[0])} … {sci(PAPER_OPTIMUM_EI[1])}")
    ax.legend(handles, labels, loc="upper right", fontsize=8.5, title="weights (★ = minimum)")
    ax.set_ylabel("cost Ψ (Eq. 15)")
    ax.set_ylim(bottom=0.0)
    n_w, n_g = cost.water_freqs_hz.size, cost.ground_freqs_hz.size
    ax.set_title(
        "Fig. 11: footpad cost Ψ = [w_w·water term + w_g·ground term] / (w_w + w_g)\n"
        f"(water {cost.water_freqs_hz[0]:g}–{cost.water_freqs_hz[-1]:g} Hz, "
        f"ground {cost.ground_freqs_hz[0]:g}–{cost.ground_freqs_hz[-1]:g} Hz, "
        f"{cost.ground_duration:g} s ground runs, {cost.friction} friction{note})",
        fontsize=10.5,
    )
    ax_t.plot(
        cost.ei,
        cost.water_term,
        "-o",
        ms=4,
        color="tab:blue",
        label=f"water term Σ (1 − l_d/l0)²  (max {n_w})",
    )
    ax_t.plot(
        cost.ei,
        cost.ground_term,
        "-s",
        ms=4,
        color="tab:brown",
        label=f"ground term Σ (1 − s/s_max)²  (max {n_g})",
    )
    ax_t.set_xscale("log")
    ax_t.set_ylim(bottom=0.0)
    ax_t.set_xlabel("flexural rigidity EI (N m²)")
    ax_t.set_ylabel("term of Ψ")
    ax_t.legend(loc="center right", fontsize=8.5)
    png_path = out / "fig11_cost.png"
    save_figure(fig, png_path)
    return {"png": png_path, "csv": csv_path}


_WATER_COLUMNS = (
    ("ei_N_m2", "ei"),
    ("min_running_frequency_hz", "min_running_frequency_hz"),
    ("lift_freq_hz", "lift_freq_hz"),
    ("sank", "sank"),
    ("sank_time_s", "sank_time"),
    ("lift_to_weight", "lift_to_weight"),
    ("mean_lift_N", "mean_lift"),
    ("peak_pressure_pa", "peak_pressure"),
    ("max_abs_theta_t_deg", "max_abs_theta_t_deg"),
)


def fig_water(
    out: Path, rows: list[dict[str, Any]], cost: FootpadCost, note: str
) -> dict[str, Path]:
    """The minimum running frequency and the pad pressure vs EI (PNG + CSV) of ``rows``
    (:func:`~waterrunner.paper.water.numbers.water_runs`)."""
    csv_path = out / "water_min_frequency.csv"
    write_csv(
        csv_path, [h for h, _ in _WATER_COLUMNS], [[r[k] for _, k in _WATER_COLUMNS] for r in rows]
    )

    ei = np.array([r["ei"] for r in rows])
    f_min = np.array(
        [
            np.nan if r["min_running_frequency_hz"] is None else r["min_running_frequency_hz"]
            for r in rows
        ]
    )
    pressure = np.array([r["peak_pressure"] for r in rows])
    sank = np.array([r["sank"] for r in rows], dtype=bool)
    fig = Figure(figsize=(9.0, 7.4), layout="constrained")
    ax, ax_p = fig.subplots(2, 1, sharex=True)
    lo, hi = PAPER_RUNNING_FREQS_HZ
    ax.axhspan(lo, hi, color="tab:blue", alpha=0.10, lw=0)
    ax.plot(ei, f_min, "-o", color="tab:blue", ms=5, label="ours: lowest frequency that stays up")
    none = np.isnan(f_min)
    if none.any():
        # off the scale: a marker just inside the top edge (x in data, y in axes coordinates)
        ax.plot(
            ei[none],
            np.full(none.sum(), 0.96),
            "^",
            color="tab:red",
            ms=9,
            transform=ax.get_xaxis_transform(),
            label="sinks even at 15 Hz (off the scale)",
        )
    i_robot = nearest(ei, ROBOT_EI)
    if not none[i_robot]:
        ax.plot(
            ei[i_robot],
            f_min[i_robot],
            "*",
            ms=16,
            color="tab:orange",
            mec="k",
            mew=0.8,
            label=f"robot's pad EI = {sci(ROBOT_EI)}: {f_min[i_robot]:.2f} Hz",
        )
    handles, labels = ax.get_legend_handles_labels()
    handles.append(Patch(color="tab:blue", alpha=0.2))
    labels.append(f"paper: running on water at {lo:g}–{hi:g} Hz")
    ax.legend(handles, labels, loc="upper right", fontsize=8.5)
    ax.set_ylabel("minimum running frequency (Hz)")
    ax.set_ylim(0.0, max(hi, np.nanmax(f_min) if not none.all() else hi) + 1.5)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(
        "Planar robot on water: lowest crank frequency that keeps the body up for "
        f"{water.MIN_FREQ_DURATION_S:g} s\n(bisection to 0.1 Hz on 1–15 Hz{note})",
        fontsize=10.5,
    )
    ax_p.plot(
        ei,
        pressure,
        "-s",
        color="tab:purple",
        ms=5,
        label=f"peak pad pressure D, {LIFT_FREQ_HZ:g} Hz, {water.MIN_FREQ_DURATION_S:g} s runs",
    )
    if sank.any():
        ax_p.plot(
            ei[sank],
            pressure[sank],
            "x",
            color="tab:red",
            ms=10,
            mew=1.8,
            label=f"sank at {LIFT_FREQ_HZ:g} Hz",
        )
    rigid = np.flatnonzero(np.isclose(cost.water_freqs_hz, LIFT_FREQ_HZ))
    if rigid.size:
        d = float(cost.peak_pressure[rigid[0]])
        ax_p.axhline(d, color="0.4", ls="--", lw=1.2)
        ax_p.plot(
            [],
            [],
            color="0.4",
            ls="--",
            label=f"rigid pad (EI = {cost.pressure_ei:g}), {cost.water_duration:g} s run: "
            f"{d:.0f} Pa (Fig. 10's load)",
        )
    ax_p.set_xscale("log")
    ax_p.set_xlabel("flexural rigidity EI (N m²)")
    ax_p.set_ylabel(f"peak pressure D at {LIFT_FREQ_HZ:g} Hz (Pa)")
    ax_p.set_ylim(bottom=0.0)
    ax_p.grid(True, which="both", alpha=0.3)
    ax_p.legend(loc="lower right", fontsize=8.5)
    png_path = out / "water_min_frequency.png"
    save_figure(fig, png_path)
    return {"png": png_path, "csv": csv_path}


def ground_csv(out: Path, cost: FootpadCost) -> Path:
    """The ground term's distance per step, EI × ground frequency (CSV only)."""
    path = out / "ground_distance_per_step.csv"
    write_csv(
        path,
        ["ei_N_m2", "freq_hz", "distance_per_step_m", "s_max_m", "ground_term_of_ei"],
        [
            (ei, f, s, cost.s_max[k], cost.ground_term[i])
            for i, ei in enumerate(cost.ei)
            for k, (f, s) in enumerate(
                zip(cost.ground_freqs_hz, cost.distance_per_step[i], strict=True)
            )
        ],
    )
    return path


def pressure_csv(out: Path, cost: FootpadCost) -> Path:
    """The peak pad pressure D per water frequency (CSV only)."""
    path = out / "water_pressure.csv"
    write_csv(
        path,
        ["freq_hz", "peak_pressure_pa", "pressure_ei_N_m2", "duration_s"],
        [
            (f, d, cost.pressure_ei, cost.water_duration)
            for f, d in zip(cost.water_freqs_hz, cost.peak_pressure, strict=True)
        ],
    )
    return path


def stay_up_csv(out: Path, rows: list[dict[str, Any]]) -> Path:
    """The sink / stay-up check of ``rows`` (from
    :func:`~waterrunner.paper.water.numbers.stay_up_runs`; CSV only)."""
    path = out / "water_stay_up.csv"
    write_csv(
        path,
        [
            "ei_N_m2",
            "freq_hz",
            "duration_s",
            "sank",
            "sank_time_s",
            "lift_to_weight",
            "peak_pressure_pa",
        ],
        [
            (
                r["ei"],
                r["freq_hz"],
                r["duration"],
                r["sank"],
                r["sank_time"],
                r["lift_to_weight"],
                r["peak_pressure"],
            )
            for r in rows
        ],
    )
    return path
