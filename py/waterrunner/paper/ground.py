"""Ground locomotion figures of the paper (Figs. 4, 6, 7, 8, 9) and a report comparing them.

:func:`reproduce_ground` runs the planar model (:func:`waterrunner.planar.simulate`) and writes,
into one folder:

========================== ================================================================
file                        content
========================== ================================================================
``fig4_foot_trajectory``    foot-joint loop over one crank turn, pad drawn every 15° (leg frame)
``fig6_theta_t``            PRBM deflection θ_t vs leg orientation θ_leg, EI 7.65e-4, 3 Hz
``fig7_theta_ct``           contact angle θ_ct vs θ_leg, same run (θ_ct < 0: surface contact)
``fig8_com``                COM x(t), y(t), same run, steady-state time marked
``fig9_distance_per_step``  distance per step vs EI (log axis) at 1 … 7 Hz
``report.md``               "paper statement | paper value | ours" table, figures embedded
``manifest.json``           the returned manifest
========================== ================================================================

each figure as ``.png`` and ``.csv``. The runs use the paper's tip-only ground contact
(:data:`PAPER_GROUND_PARAMS`) unless ``params`` says otherwise. The paper's values are
constants of this module; every "ours" number is computed from the runs.

>>> import tempfile
>>> with tempfile.TemporaryDirectory() as d:
...     manifest = reproduce_ground(d, duration=1.5)
>>> sorted(manifest["files"])[:3]
['fig4_csv', 'fig4_png', 'fig6_csv']
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from waterrunner import analysis
from waterrunner._json import finite_or_none
from waterrunner.errors import InvalidParameterError
from waterrunner.paper._common import (
    PAPER_GROUND_PARAMS,
    PAPER_NAMED_EI,
    PAPER_OPTIMUM_EI,
    ProgressFn,
    output_dir,
    overrides_note,
    paper_overrides,
    progress_fn,
    save_figure,
    sci,
    write_csv,
    write_manifest,
)
from waterrunner.planar import FRICTION_MODES, PlanarResult, simulate

__all__ = [
    "EI_BASE",
    "FIG_EI",
    "FIG_FREQ_HZ",
    "PAPER_GROUND_PARAMS",
    "SWEEP_FREQS_HZ",
    "SWEEP_THICKNESS_RATIOS",
    "reproduce_ground",
    "sweep_ei_values",
]

#: Fig. 9's EI values follow EI = EI_BASE · t³ (a pad of t times the base thickness).
EI_BASE = 2.83e-5
#: Thickness ratios t of the sweep.
SWEEP_THICKNESS_RATIOS = (1.0, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0)
#: Running frequencies of Fig. 9 (Hz): "all running frequencies up to 7 Hz".
SWEEP_FREQS_HZ = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0)
#: EI (N m²) and frequency (Hz) of Figs. 6-8.
FIG_EI = 7.65e-4
FIG_FREQ_HZ = 3.0
#: Paper: "it enters steady state in 0.3 seconds" (Fig. 8).
PAPER_STEADY_STATE_S = 0.3
#: Paper: "Vertical motion gets synchronized with 2ω_ru (trot gait)" (Fig. 8).
PAPER_Y_HARMONIC = 2
#: docs/model.md §2: expected foot-joint loop (m).
MODEL_LOOP = {"x_min": 19.7e-3, "x_max": 75.0e-3, "y_min": -75.0e-3, "y_max": 2.0e-3}
#: EI of the "too low stiffness" statement and of the stiffest pad in the paper's optimum.
LOW_EI = 2.83e-5
STIFF_EI = 1.81e-3
#: Frequencies at which the report checks the trend of Fig. 9.
TREND_FREQS_HZ = (3.0, 5.0, 7.0)
#: Pad drawn every this many degrees of crank progress in Fig. 4.
PAD_EVERY_DEG = 15.0
#: Minimum duration: one whole crank turn at the lowest sweep frequency.
MIN_DURATION_S = 1.0
#: Sampling of the CSV/plotted time series (s); the analysis uses every step.
PLOT_SAMPLE_S = 1e-3

_PAIR_COLORS = ("tab:blue", "tab:orange")
#: Pair 0 wide and pale, pair 1 thin and dashed on top, so identical pairs both show.
_PAIR_STYLE = (
    (
        {"lw": 3.5, "alpha": 0.45, "solid_capstyle": "round"},
        {"ls": "none", "marker": "o", "ms": 6, "mfc": "none", "mew": 1.2},
    ),
    ({"lw": 1.1, "ls": "--"}, {"ls": "none", "marker": ".", "ms": 3}),
)


def sweep_ei_values() -> list[tuple[float, float]]:
    """``(thickness ratio t, EI = EI_BASE · t³)`` for each EI of the Fig. 9 sweep."""
    return [(t, EI_BASE * t**3) for t in SWEEP_THICKNESS_RATIOS]


# --------------------------------------------------------------------------------------------
# small utilities


def _stride(result: PlanarResult) -> int:
    return max(1, round(PLOT_SAMPLE_S / result.dt))


# --------------------------------------------------------------------------------------------
# Fig. 4


def _fig4(out: Path, loop: analysis.FootLoop) -> dict[str, Any]:
    mm = 1e3
    p = loop.p * mm
    tip = loop.tip * mm
    progress_deg = -np.degrees(loop.crank_angle)  # clockwise crank progress from "forward"
    n_pad = round(360.0 / PAD_EVERY_DEG)
    idx = [int(np.argmin(np.abs(progress_deg - k * PAD_EVERY_DEG))) for k in range(n_pad)]

    rows = [
        (
            progress_deg[i],
            math.degrees(loop.crank_angle[i]) % 360.0,
            p[i, 0],
            p[i, 1],
            math.degrees(loop.phi[i]),
            tip[i, 0],
            tip[i, 1],
        )
        for i in idx
    ]
    csv_path = out / "fig4_foot_trajectory.csv"
    write_csv(
        csv_path,
        [
            "crank_progress_deg",
            "crank_angle_deg",
            "joint_x_mm",
            "joint_y_mm",
            "pad_direction_deg",
            "pad_tip_x_mm",
            "pad_tip_y_mm",
        ],
        rows,
    )

    fig = Figure(figsize=(7.0, 7.4), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(p[:, 0], p[:, 1], color="0.2", lw=1.6, label="foot joint P (one crank turn)")
    for k, i in enumerate(idx):
        ax.plot(
            [p[i, 0], tip[i, 0]],
            [p[i, 1], tip[i, 1]],
            color="tab:blue",
            lw=1.6,
            alpha=0.85,
            solid_capstyle="round",
            label=f"pad, undeflected (r_l = {loop.r_l * mm:.0f} mm), every {PAD_EVERY_DEG:.0f}°"
            if k == 0
            else None,
        )
        ax.plot(p[i, 0], p[i, 1], "o", color="tab:blue", ms=3)
    centre = p.mean(axis=0)
    for deg in (0, 90, 180, 270):
        i = idx[int(deg / PAD_EVERY_DEG)]
        radial = p[i] - centre
        radial /= np.hypot(*radial)
        ax.annotate(
            f"{deg}°",
            xy=(p[i, 0], p[i, 1]),
            xytext=(22 * radial[0] - 8, 22 * radial[1] - 4),
            textcoords="offset points",
            fontsize=10,
            color="tab:red",
            fontweight="bold",
        )
        ax.plot(p[i, 0], p[i, 1], "o", color="tab:red", ms=5)
    # direction of travel along the loop: arrowheads between the labelled points
    for frac in (0.06, 0.31, 0.56, 0.81):
        j = int(frac * (len(p) - 1))
        ax.annotate(
            "",
            xy=(p[j + 20, 0], p[j + 20, 1]),
            xytext=(p[j, 0], p[j, 1]),
            arrowprops={"arrowstyle": "-|>", "color": "0.2", "lw": 1.2, "mutation_scale": 18},
        )
    ax.plot([0.0], [0.0], "k+", ms=10, mew=1.5, label="crank axis O2 (origin)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x, forward (mm)")
    ax.set_ylabel("y, up (mm)")
    ax.set_title(
        "Fig. 4: foot trajectory with footpad orientation\n"
        "(leg frame, origin at the crank axis; red: crank progress, clockwise)"
    )
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8.5)
    png_path = out / "fig4_foot_trajectory.png"
    save_figure(fig, png_path)
    return {"png": png_path, "csv": csv_path}


# --------------------------------------------------------------------------------------------
# Figs. 6-8 (one run)


def _pad_series(run: PlanarResult, mask: np.ndarray, stride: int) -> dict[str, np.ndarray]:
    sel = np.flatnonzero(mask)[::stride]
    return {
        "t": run.t[sel],
        "theta_leg": np.degrees(run.leg_orientation[sel]),
        "theta_t": np.degrees(run.theta_t[sel]),
        "theta_ct": np.degrees(run.theta_ct[sel]),
        "contact": run.contact[sel],
    }


def _direction_arrows(
    ax: Any, t: np.ndarray, x: np.ndarray, y: np.ndarray, period: float, n: int = 4
) -> None:
    """Arrowheads along a curve, showing which way it runs in time (first period)."""
    if t.size < 8 or period <= 0.0:
        return
    first = np.flatnonzero(t <= t[0] + period)
    for k in range(n):
        i = first[int((k + 0.5) / n * (first.size - 1))]
        j = min(i + max(2, first.size // 60), t.size - 1)
        if j <= i:
            continue
        ax.annotate(
            "",
            xy=(x[j], y[j]),
            xytext=(x[i], y[i]),
            arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.0, "mutation_scale": 16},
        )


def _window_label(run: PlanarResult) -> str:
    how = "after steady state" if run.steady_state_time is not None else "no steady state; 2nd half"
    return f"t = {run.window_start:.2f} … {run.window_end:.2f} s ({how})"


def _pad_figure(
    out: Path, run: PlanarResult, series: dict[str, np.ndarray], key: str
) -> dict[str, Any]:
    fig_no, name, ylabel = {
        "theta_t": ("6", "fig6_theta_t", "PRBM deflection θ_t (deg), + = tip bent up"),
        "theta_ct": ("7", "fig7_theta_ct", "contact angle θ_ct (deg)"),
    }[key]
    header = ["t_s"]
    for j in range(2):
        header += [f"theta_leg_deg_pair{j}", f"{key}_deg_pair{j}", f"contact_pair{j}"]
    rows = []
    for i in range(series["t"].size):
        row: list[object] = [series["t"][i]]
        for j in range(2):
            row += [series["theta_leg"][i, j], series[key][i, j], series["contact"][i, j]]
        rows.append(row)
    csv_path = out / f"{name}.csv"
    write_csv(csv_path, header, rows)

    period = 1.0 / run.running_freq_hz if run.running_freq_hz > 0 else 0.0
    fig = Figure(figsize=(8.0, 5.4), layout="constrained")
    ax = fig.add_subplot()
    if key == "theta_ct":
        ax.axhline(0.0, color="k", lw=1.0)
        ax.axhspan(-180.0, 0.0, color="tab:green", alpha=0.08, label="θ_ct < 0: surface contact")
    for j in range(2):
        xs, ys, on = series["theta_leg"][:, j], series[key][:, j], series["contact"][:, j]
        line, stance = _PAIR_STYLE[j]
        ax.plot(xs, ys, color=_PAIR_COLORS[j], label=f"pair {j}", **line)
        ax.plot(xs[on], ys[on], color=_PAIR_COLORS[j], label=f"pair {j} in contact", **stance)
    _direction_arrows(ax, series["t"], series["theta_leg"][:, 0], series[key][:, 0], period)
    vals = series[key]
    lo, hi = float(np.min(vals)), float(np.max(vals))
    margin = 0.08 * max(hi - lo, 1.0)
    ax.set_ylim(min(lo, 0.0) - margin, max(hi, 0.0) + margin)
    ax.set_xlabel("leg orientation θ_leg = π + φ (deg)")
    ax.set_ylabel(ylabel)
    ax.set_title(
        f"Fig. {fig_no}: {ylabel.split(' (')[0]} vs leg orientation\n"
        f"EI = {sci(run.params['ei'])} N m², f = {run.running_freq_hz:g} Hz, "
        f"{_window_label(run)}{overrides_note(run.params)}"
    )
    ax.grid(True, alpha=0.3)
    ax.plot([], [], color="k", marker=r"$\rightarrow$", ls="none", ms=12, label="direction in time")
    ax.legend(loc="best", fontsize=8.5)
    png_path = out / f"{name}.png"
    save_figure(fig, png_path)
    return {"png": png_path, "csv": csv_path}


def _fig8(out: Path, run: PlanarResult) -> dict[str, Any]:
    s = _stride(run)
    t, x, y = run.t[::s], run.x[::s], run.y[::s]
    csv_path = out / "fig8_com.csv"
    write_csv(
        csv_path,
        ["t_s", "x_m", "y_m", "vx_m_s", "vy_m_s", "contact_pair0", "contact_pair1"],
        [
            (t[i], x[i], y[i], run.vx[::s][i], run.vy[::s][i], *run.contact[::s][i])
            for i in range(t.size)
        ],
    )
    fig = Figure(figsize=(8.0, 6.4), layout="constrained")
    ax_x, ax_y = fig.subplots(2, 1, sharex=True)
    ax_x.plot(t, x, color="tab:blue", lw=1.4)
    ax_y.plot(t, y * 1e3, color="tab:blue", lw=1.2)
    for ax in (ax_x, ax_y):
        ax.axvspan(run.window_start, run.window_end, color="0.85", alpha=0.5, lw=0)
        ax.axvline(PAPER_STEADY_STATE_S, color="tab:gray", ls="--", lw=1.2)
        if run.steady_state_time is not None:
            ax.axvline(run.steady_state_time, color="tab:red", lw=1.4)
        ax.grid(True, alpha=0.3)
    ours = (
        f"ours: steady state at {run.steady_state_time:.2f} s"
        if run.steady_state_time is not None
        else f"ours: no steady state within {run.t[-1]:.1f} s"
    )
    handles = [
        ax_x.plot([], [], color="tab:red", lw=1.4)[0],
        ax_x.plot([], [], color="tab:gray", ls="--", lw=1.2)[0],
        Patch(color="0.85"),
    ]
    ax_x.legend(
        handles,
        [ours, f"paper: {PAPER_STEADY_STATE_S} s", "window of the summaries"],
        loc="upper left",
        fontsize=8.5,
    )
    ax_x.set_ylabel("x, forward (m)")
    ax_y.set_ylabel("y, COM height (mm)")
    ax_y.set_xlabel("time t (s)")
    ax_x.set_title(
        f"Fig. 8: centre-of-mass position, EI = {sci(run.params['ei'])} N m², "
        f"f = {run.running_freq_hz:g} Hz\n({run.friction} friction{overrides_note(run.params)})"
    )
    png_path = out / "fig8_com.png"
    save_figure(fig, png_path)
    return {"png": png_path, "csv": csv_path}


# --------------------------------------------------------------------------------------------
# Fig. 9 (sweep)


def _sweep(
    duration: float, friction: str, params: dict[str, float], progress: ProgressFn | None
) -> list[dict[str, Any]]:
    eis = sweep_ei_values()
    total = len(eis) * len(SWEEP_FREQS_HZ)
    rows = []
    done = 0
    for f in SWEEP_FREQS_HZ:
        for t_ratio, ei in eis:
            if progress is not None:
                progress(done, total, f"f = {f:g} Hz, EI = {sci(ei)} N m²")
            r = simulate(ei, f, duration=duration, friction=friction, **params)
            rows.append(
                {
                    "freq_hz": f,
                    "thickness_ratio": t_ratio,
                    "ei": ei,
                    "distance_per_step": r.distance_per_step,
                    "mean_speed": r.mean_speed,
                    "contact_fraction": r.contact_fraction,
                    "double_support_fraction": r.double_support_fraction,
                    "steady_state_time": r.steady_state_time,
                    "window_start": r.window_start,
                    "window_end": r.window_end,
                    "max_abs_theta_t_deg": math.degrees(r.max_abs_theta_t),
                    "prbm_exceeded_fraction": r.prbm_exceeded_fraction,
                }
            )
            done += 1
    if progress is not None:
        progress(done, total, "done")
    return rows


_SWEEP_COLUMNS = (
    "freq_hz",
    "thickness_ratio",
    "ei",
    "distance_per_step",
    "mean_speed",
    "contact_fraction",
    "double_support_fraction",
    "steady_state_time",
    "window_start",
    "window_end",
    "max_abs_theta_t_deg",
    "prbm_exceeded_fraction",
)
_SWEEP_HEADER = (
    "freq_hz",
    "thickness_ratio_t",
    "ei_N_m2",
    "distance_per_step_m",
    "mean_speed_m_s",
    "contact_fraction",
    "double_support_fraction",
    "steady_state_time_s",
    "window_start_s",
    "window_end_s",
    "max_abs_theta_t_deg",
    "prbm_exceeded_fraction",
)


def _fig9(
    out: Path, rows: list[dict[str, Any]], friction: str, duration: float, note: str
) -> dict[str, Any]:
    csv_path = out / "fig9_distance_per_step.csv"
    write_csv(csv_path, _SWEEP_HEADER, [[r[c] for c in _SWEEP_COLUMNS] for r in rows])

    fig = Figure(figsize=(9.0, 5.6), layout="constrained")
    ax = fig.add_subplot()
    colors = matplotlib.colormaps["tab10"].colors
    markers = "osD^vP*"
    ax.axvspan(*PAPER_OPTIMUM_EI, color="tab:green", alpha=0.08, lw=0)
    for k, f in enumerate(SWEEP_FREQS_HZ):
        sub = [r for r in rows if r["freq_hz"] == f]
        ei = np.array([r["ei"] for r in sub])
        s = np.array([r["distance_per_step"] for r in sub]) * 1e3
        settled = np.array([r["steady_state_time"] is not None for r in sub])
        color, m = colors[k % len(colors)], markers[k % len(markers)]
        ax.plot(ei, s, "-", color=color, lw=1.6, marker=m, ms=6, mfc="white", label=f"{f:g} Hz")
        ax.plot(ei[settled], s[settled], m, color=color, ms=6)
        folded = np.array([r["prbm_exceeded_fraction"] > 0.0 for r in sub])
        ax.plot(ei[folded], s[folded], "x", color="tab:red", ms=11, mew=1.6)
    ax.plot([], [], "o", color="0.3", label="filled: steady state reached")
    ax.plot([], [], "o", mfc="white", color="0.3", label="open: not settled\n(2nd half used)")
    if any(r["prbm_exceeded_fraction"] > 0.0 for r in rows):
        ax.plot([], [], "x", color="tab:red", ms=9, mew=1.6, label="|θ_t| > 60° (PRBM invalid)")
    handles, labels = ax.get_legend_handles_labels()
    handles.append(Patch(color="tab:green", alpha=0.15))
    labels.append("paper's optimum EI\n(7.65e-4 … 1.81e-3)")
    ax.set_xscale("log")
    ax.set_xlabel("flexural rigidity EI (N m²), EI = 2.83e-5 · t³")
    ax.set_ylabel("distance per step s (mm)")
    ax.set_ylim(bottom=0.0)
    ax.set_title(
        f"Fig. 9: distance per step vs footpad stiffness, 1–7 Hz\n"
        f"({friction} friction, {duration:g} s runs{note})"
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(
        handles,
        labels,
        loc="center left",
        bbox_to_anchor=(1.01, 0.5),
        fontsize=9,
        title="frequency",
    )
    png_path = out / "fig9_distance_per_step.png"
    save_figure(fig, png_path)
    return {"png": png_path, "csv": csv_path}


# --------------------------------------------------------------------------------------------
# numbers for the report


def _fig_run_numbers(run: PlanarResult) -> dict[str, Any]:
    win = analysis.window_mask(run.t, run.window_start, run.window_end)
    # the FFT wants whole periods: drop the closing sample of the window
    idx = np.flatnonzero(win)[:-1]
    t_w, y_w = run.t[idx], run.y[idx]
    f = run.running_freq_hz
    f_dom = analysis.dominant_frequency(t_w, y_w)
    amps = analysis.harmonic_amplitudes(t_w, y_w, f, (1, 2))

    stance = run.contact[win]
    ct = run.theta_ct[win]
    per_pair = []
    for j in range(2):
        on = stance[:, j]
        frac = float(np.mean(ct[on, j] < 0.0)) if on.any() else None
        min_ct = float(np.degrees(ct[on, j].min())) if on.any() else None
        intervals = analysis.stance_intervals(run.t[win], on)
        durations = [b - a + run.dt for a, b in intervals]
        per_pair.append(
            {
                "stance_fraction_theta_ct_negative": frac,
                "min_theta_ct_stance_deg": min_ct,
                "contact_fraction": float(on.mean()),
                "mean_stance_duration_s": float(np.mean(durations)) if durations else None,
                "max_abs_theta_t_deg": float(np.degrees(np.abs(run.theta_t[win, j]).max())),
            }
        )
    all_on = stance.ravel()
    all_ct = ct.ravel()
    return {
        "ei": run.params["ei"],
        "freq_hz": f,
        "steady_state_time": run.steady_state_time,
        "window_start": run.window_start,
        "window_end": run.window_end,
        "distance_per_step": run.distance_per_step,
        "mean_speed": run.mean_speed,
        "contact_fraction": run.contact_fraction,
        "double_support_fraction": run.double_support_fraction,
        "flight_fraction": float(np.mean(~run.contact[win].any(axis=1))),
        "y_min": float(run.y[win].min()),
        "y_max": float(run.y[win].max()),
        "y_dominant_frequency_hz": f_dom,
        "y_dominant_frequency_ratio": f_dom / f if f > 0 else None,
        "y_amplitude_at_f": amps[1],
        "y_amplitude_at_2f": amps[2],
        "min_theta_ct_deg": float(np.degrees(all_ct.min())),
        "min_theta_ct_stance_deg": float(np.degrees(all_ct[all_on].min()))
        if all_on.any()
        else None,
        "stance_fraction_theta_ct_negative": float(np.mean(all_ct[all_on] < 0.0))
        if all_on.any()
        else None,
        "pairs": per_pair,
    }


def _sweep_numbers(rows: list[dict[str, Any]]) -> dict[str, Any]:
    def at(f: float, ei: float, key: str) -> Any:
        best = min(
            (r for r in rows if r["freq_hz"] == f), key=lambda r: abs(math.log(r["ei"] / ei))
        )
        return best[key]

    trend = {}
    for f in SWEEP_FREQS_HZ:
        sub = [r for r in rows if r["freq_hz"] == f]
        s = [r["distance_per_step"] for r in sub]
        ei = [r["ei"] for r in sub]
        dec, pairs = analysis.count_decreases(s)
        trend[f"{f:g}"] = {
            "ei": ei,
            "distance_per_step": s,
            "decreases": dec,
            "pairs": pairs,
            "monotone_decreasing": analysis.is_monotone_decreasing(s),
            "spearman_rho": finite_or_none(analysis.spearman_rho(ei, s)),
            "settled": [r["steady_state_time"] is not None for r in sub],
        }
    double = {
        f"{f:g}": {
            "low_ei": at(f, LOW_EI, "double_support_fraction"),
            "stiff_ei": at(f, STIFF_EI, "double_support_fraction"),
        }
        for f in SWEEP_FREQS_HZ
    }
    return {
        "trend": trend,
        "double_support": double,
        "low_ei": at(SWEEP_FREQS_HZ[0], LOW_EI, "ei"),
        "stiff_ei": at(SWEEP_FREQS_HZ[0], STIFF_EI, "ei"),
        "settled_runs": sum(r["steady_state_time"] is not None for r in rows),
        "runs": len(rows),
    }


# --------------------------------------------------------------------------------------------
# report


def _mm(v: float) -> str:
    return f"{v * 1e3:.1f}"


def _opt(v: float | None, fmt: str, none: str = "—") -> str:
    return none if v is None else format(v, fmt)


def _report(
    path: Path,
    files: dict[str, Path],
    fig: dict[str, Any],
    sweep: dict[str, Any],
    sweep_rows: list[dict[str, Any]],
    loop: dict[str, float],
    peak_speed_per_hz: float,
    duration: float,
    friction: str,
    dt: float,
    overrides: dict[str, float],
) -> None:
    f = fig["freq_hz"]
    ss = fig["steady_state_time"]
    ss_txt = f"{ss:.2f} s" if ss is not None else f"not reached within {duration:g} s"
    lines: list[str] = []
    add = lines.append
    add("# Ground locomotion: paper vs waterrunner (Figs. 4, 6–9)")
    add("")
    add(
        f"Planar model, `{friction}` friction, integration step {dt:.3g} s, runs of "
        f"{duration:g} s starting at rest on the ground, "
        + (
            "parameter overrides " + ", ".join(f"`{k} = {v:g}`" for k, v in overrides.items())
            if overrides
            else "default parameters"
        )
        + ". Summaries cover each run's steady "
        "window (from the 2 % steady-state time, or the second half of the run when it never "
        "settles, to the last whole crank period). Every number in the *ours* column is "
        "computed by `waterrunner.paper.ground.reproduce_ground`."
    )
    add("")
    if overrides.get("joint_contact") == 0.0:
        add(
            "`joint_contact = 0` is the paper's contact model: only the pad tip meets the ground "
            "(Eq. 8). Our default model also gives the foot joint and the pseudo-pivot contact "
            "points (docs/model.md §3); rerun with `--param joint_contact=1` to see its figures."
        )
    add("")
    add("| paper statement | paper value | ours |")
    add("|---|---|---|")
    add(
        f"| Fig. 8: steady state reached (EI {sci(FIG_EI)} N m², {f:g} Hz) "
        f"| {PAPER_STEADY_STATE_S} s | {ss_txt} |"
    )
    ratio = fig["y_dominant_frequency_ratio"]
    add(
        f"| Fig. 8: vertical motion synchronised with 2f (trot) "
        f"| {PAPER_Y_HARMONIC * f:g} Hz (= {PAPER_Y_HARMONIC}f) "
        f"| dominant y frequency {fig['y_dominant_frequency_hz']:.2f} Hz "
        f"(= {_opt(ratio, '.2f')} f; FFT of y over t = {fig['window_start']:.2f}…"
        f"{fig['window_end']:.2f} s); amplitude at f {_mm(fig['y_amplitude_at_f'])} mm, "
        f"at 2f {_mm(fig['y_amplitude_at_2f'])} mm |"
    )
    for fr in TREND_FREQS_HZ:
        tr = sweep["trend"][f"{fr:g}"]
        s_list = ", ".join(_mm(v) for v in tr["distance_per_step"])
        add(
            f"| Fig. 9: distance per step falls as EI rises ({fr:g} Hz) | monotone decrease "
            f"| s = [{s_list}] mm for EI = {sci(tr['ei'][0])} … {sci(tr['ei'][-1])}; "
            f"{tr['decreases']}/{tr['pairs']} steps decrease; "
            f"monotone: {'yes' if tr['monotone_decreasing'] else 'no'}; "
            f"Spearman ρ(EI, s) = {_opt(tr['spearman_rho'], '+.2f')} |"
        )
    ds = "; ".join(
        f"{k} Hz: {v['low_ei']:.3f} vs {v['stiff_ei']:.3f}"
        for k, v in sweep["double_support"].items()
    )
    add(
        f"| Fig. 9: double support (both pairs on the ground) at EI {sci(LOW_EI)} N m² "
        f"| overlapping contact at {sci(LOW_EI)}, not at stiffer pads "
        f"| double-support fraction at EI {sci(sweep['low_ei'])} vs {sci(sweep['stiff_ei'])}: "
        f"{ds} |"
    )
    pairs = fig["pairs"]
    pair_txt = "; ".join(
        f"pair {j}: min {_opt(p['min_theta_ct_stance_deg'], '.1f')}°, "
        f"{_opt(p['stance_fraction_theta_ct_negative'], '.0%')}"
        for j, p in enumerate(pairs)
    )
    add(
        f"| Fig. 7: surface contact θ_ct < 0 during stance (EI {sci(FIG_EI)}, {f:g} Hz) "
        f"| θ_ct < 0 "
        f"| min θ_ct in stance {_opt(fig['min_theta_ct_stance_deg'], '.1f')}°; "
        f"θ_ct < 0 in {_opt(fig['stance_fraction_theta_ct_negative'], '.0%')} of stance "
        f"samples ({pair_txt}) |"
    )
    beyond = [r for r in sweep_rows if r["prbm_exceeded_fraction"] > 0.0]
    beyond_ei = sorted({sci(r["ei"]) for r in beyond}, key=float)
    worst = max(sweep_rows, key=lambda r: r["max_abs_theta_t_deg"])
    add(
        "| docs/model.md §3: PRBM valid for \\|θ_t\\| ≲ 60° | ≤ 60° "
        f"| sweep: {len(beyond)}/{len(sweep_rows)} runs exceed 60° "
        f"(EI {', '.join(beyond_ei) if beyond_ei else '—'}); largest "
        f"{worst['max_abs_theta_t_deg']:.0f}° at EI {sci(worst['ei'])}, "
        f"{worst['freq_hz']:g} Hz, beyond 60° for "
        f"{worst['prbm_exceeded_fraction']:.0%} of that run; Figs. 6–8 run: "
        f"{max(p['max_abs_theta_t_deg'] for p in pairs):.1f}° |"
    )
    add(
        f"| Fig. 4 / docs/model.md §2: foot loop x extent "
        f"| {_mm(MODEL_LOOP['x_min'])} … {_mm(MODEL_LOOP['x_max'])} mm "
        f"| {loop['x_min'] * 1e3:.2f} … {loop['x_max'] * 1e3:.2f} mm |"
    )
    add(
        f"| Fig. 4 / docs/model.md §2: foot loop y extent "
        f"| {_mm(MODEL_LOOP['y_min'])} … +{_mm(MODEL_LOOP['y_max'])} mm "
        f"| {loop['y_min'] * 1e3:.2f} … {loop['y_max'] * 1e3:+.2f} mm |"
    )
    add("")
    add("## Figures")
    add("")
    captions = {
        "fig4_png": "Fig. 4: foot-joint loop over one crank turn, undeflected pad every "
        f"{PAD_EVERY_DEG:.0f}° (leg frame)",
        "fig6_png": f"Fig. 6: θ_t vs leg orientation, EI {sci(FIG_EI)} N m², {f:g} Hz",
        "fig7_png": f"Fig. 7: θ_ct vs leg orientation, EI {sci(FIG_EI)} N m², {f:g} Hz",
        "fig8_png": f"Fig. 8: COM x(t), y(t), EI {sci(FIG_EI)} N m², {f:g} Hz",
        "fig9_png": "Fig. 9: distance per step vs EI, 1–7 Hz",
    }
    for key, caption in captions.items():
        name = files[key].name
        csv_name = files[key.replace("_png", "_csv")].name
        add(f"![{caption}]({name})")
        add("")
        add(f"*{caption}* — data: [{csv_name}]({csv_name})")
        add("")

    add("## Fig. 9 data: distance per step s (mm)")
    add("")
    add(
        "The EI values follow the thickness-cubed series EI = 2.83e-5 · t³ N m² "
        f"(t = {', '.join(f'{t:g}' for t in SWEEP_THICKNESS_RATIOS)}); the values the paper "
        "names in the text are this series rounded:"
    )
    add("")
    add("| paper's named EI (N m²) | nearest series value | t | difference |")
    add("|---|---|---|---|")
    series = sweep_ei_values()
    for named in PAPER_NAMED_EI:
        t_ratio, ei = min(series, key=lambda s: abs(math.log(s[1] / named)))
        add(f"| {sci(named)} | {sci(ei, 4)} | {t_ratio:g} | {100 * (ei / named - 1):+.1f} % |")
    add("")
    add(
        "Figs. 6–8 use EI = 7.65e-4 exactly; the sweep's t = 3 point is "
        f"{sci(EI_BASE * 27, 4)}. Runs marked * did not reach a steady state "
        "(their s is the mean over the second half of the run)."
    )
    add("")
    header = "| f (Hz) | " + " | ".join(f"{sci(ei)}" for _, ei in series) + " |"
    add(header)
    add("|---" * (len(series) + 1) + "|")
    for fr in SWEEP_FREQS_HZ:
        sub = [r for r in sweep_rows if r["freq_hz"] == fr]
        cells = [
            _mm(r["distance_per_step"]) + ("" if r["steady_state_time"] is not None else "*")
            for r in sub
        ]
        add(f"| {fr:g} | " + " | ".join(cells) + " |")
    add("")
    add(f"{sweep['settled_runs']} of {sweep['runs']} sweep runs reached a steady state.")
    add("")
    short = [fr for fr in SWEEP_FREQS_HZ if math.floor(duration * fr + 1e-9) + 1 < 6]
    if short:
        add(
            "The 2 % criterion needs at least 6 stroboscopic samples (one per crank period, "
            f"t = 0 included), so {duration:g} s runs at "
            + ", ".join(f"{fr:g}" for fr in short)
            + " Hz cannot be declared settled whatever their motion."
        )
    add("")

    add("## Other numbers of the Figs. 6–8 run")
    add("")
    add(
        f"- distance per step {_mm(fig['distance_per_step'])} mm, mean speed "
        f"{fig['mean_speed']:.3f} m/s"
    )
    add(
        f"- contact fraction per pair {pairs[0]['contact_fraction']:.3f} (pair 0), "
        f"{pairs[1]['contact_fraction']:.3f} (pair 1); mean stance "
        f"{_opt(pairs[0]['mean_stance_duration_s'], '.4f')} s vs "
        f"{_opt(pairs[1]['mean_stance_duration_s'], '.4f')} s; "
        f"double support {fig['double_support_fraction']:.3f}; all feet off the ground "
        f"{fig['flight_fraction']:.0%} of the window"
    )
    add(
        f"- COM height y {_mm(fig['y_min'])} … {_mm(fig['y_max'])} mm in the window; "
        f"max |θ_t| {pairs[0]['max_abs_theta_t_deg']:.1f}° (pair 0), "
        f"{pairs[1]['max_abs_theta_t_deg']:.1f}° (pair 1)"
    )
    add(
        f"- foot-joint peak speed {peak_speed_per_hz:.3f} m/s per Hz (docs/model.md: ≈ 0.34); "
        "loop extents from 3601 samples per turn (docs/model.md's figures come from a 10° table)"
    )
    add("")
    path.write_text("\n".join(lines), encoding="utf-8")


# --------------------------------------------------------------------------------------------
# entry point


def reproduce_ground(
    out_dir: str | os.PathLike[str],
    *,
    duration: float = 3.0,
    progress: bool | ProgressFn | None = None,
    friction: str = "regularized",
    params: dict[str, float] | None = None,
) -> dict[str, Any]:
    """Write Figs. 4, 6, 7, 8 and 9 (PNG + CSV), ``report.md`` and ``manifest.json``.

    Args:
        out_dir: Folder to write into (created if missing; existing files are overwritten).
        duration: Simulated time of every run (s), at least 1 s.
        progress: ``True`` for a progress line on stderr during the Fig. 9 sweep, or a
            callable ``progress(done, total, label)``; ``None``/``False`` for silence.
        friction: Ground friction mode of every run (``"regularized"`` or ``"paper"``).
        params: Parameter overrides for every run (see ``waterrunner.default_params()``), on
            top of :data:`PAPER_GROUND_PARAMS` (the paper's tip-only contact; pass
            ``{"joint_contact": 1.0}`` for our default model). ``ei`` is set by the figures.

    Returns:
        A JSON-serialisable manifest: ``out_dir``, ``files`` (name → path; ``fig4_png``,
        ``fig4_csv``, …, ``report_md``, ``manifest_json``), ``numbers`` (the report's computed
        values) and the run settings.

    Raises:
        InvalidParameterError: for a bad duration, friction, progress or an ``out_dir`` that is
            an existing file.
        SimulationDivergedError: if a run diverges.
    """
    if isinstance(duration, bool) or not isinstance(duration, (int, float, np.floating)):
        raise InvalidParameterError(f"duration must be a number, got {duration!r}")
    duration = float(duration)
    if not math.isfinite(duration) or duration < MIN_DURATION_S:
        raise InvalidParameterError(
            f"duration must be >= {MIN_DURATION_S:g} s (one crank turn at 1 Hz), got {duration}"
        )
    if friction not in FRICTION_MODES:
        raise InvalidParameterError(f"friction must be one of {FRICTION_MODES}, got {friction!r}")
    report_progress = progress_fn(progress, "Fig. 9 sweep", "runs", every=8)
    overrides = paper_overrides(params)
    out = output_dir(out_dir)

    files: dict[str, Path] = {}

    loop = analysis.foot_loop()
    for k, v in _fig4(out, loop).items():
        files[f"fig4_{k}"] = v

    run = simulate(FIG_EI, FIG_FREQ_HZ, duration=duration, friction=friction, **overrides)
    win = analysis.window_mask(run.t, run.window_start, run.window_end)
    series = _pad_series(run, win, _stride(run))
    for k, v in _pad_figure(out, run, series, "theta_t").items():
        files[f"fig6_{k}"] = v
    for k, v in _pad_figure(out, run, series, "theta_ct").items():
        files[f"fig7_{k}"] = v
    for k, v in _fig8(out, run).items():
        files[f"fig8_{k}"] = v

    sweep_rows = _sweep(duration, friction, overrides, report_progress)
    for k, v in _fig9(out, sweep_rows, friction, duration, overrides_note(run.params)).items():
        files[f"fig9_{k}"] = v

    fig_numbers = _fig_run_numbers(run)
    sweep_numbers = _sweep_numbers(sweep_rows)
    extents = loop.extents()
    peak = loop.peak_speed_per_hz()
    files["report_md"] = out / "report.md"
    _report(
        files["report_md"],
        files,
        fig_numbers,
        sweep_numbers,
        sweep_rows,
        extents,
        peak,
        duration,
        friction,
        run.dt,
        overrides,
    )
    files["manifest_json"] = out / "manifest.json"
    return write_manifest(
        files["manifest_json"],
        {
            "figure": "ground",
            "out_dir": out.resolve(),
            "duration": duration,
            "friction": friction,
            "params": overrides,
            "dt": run.dt,
            "files": {k: v.resolve() for k, v in files.items()},
            "numbers": {
                "figs678": fig_numbers,
                "fig9": sweep_numbers,
                "foot_loop": {**extents, "peak_speed_per_hz": peak},
                "paper": {
                    "steady_state_time": PAPER_STEADY_STATE_S,
                    "y_harmonic": PAPER_Y_HARMONIC,
                    "foot_loop": MODEL_LOOP,
                    "optimum_ei": list(PAPER_OPTIMUM_EI),
                },
            },
        },
    )
