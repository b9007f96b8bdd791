"""The files of the ground reproduction: Figs. 4, 6, 7, 8 and 9, each as PNG + CSV."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from waterrunner import analysis
from waterrunner.paper._common import (
    PAPER_OPTIMUM_EI,
    overrides_note,
    save_figure,
    sci,
    write_csv,
)
from waterrunner.paper.ground.constants import (
    EI_BASE,
    PAD_EVERY_DEG,
    PAPER_STEADY_STATE_S,
    PLOT_SAMPLE_S,
    SWEEP_FREQS_HZ,
    SWEEP_THICKNESS_RATIOS,
)
from waterrunner.planar import PlanarResult

__all__ = ["fig4", "fig8", "fig9", "pad_figure", "pad_series", "stride"]

_PAIR_COLORS = ("tab:blue", "tab:orange")
#: Pair 0 wide and pale, pair 1 thin and dashed on top, so identical pairs both show.
_PAIR_STYLE = (
    (
        {"lw": 3.5, "alpha": 0.45, "solid_capstyle": "round"},
        {"ls": "none", "marker": "o", "ms": 6, "mfc": "none", "mew": 1.2},
    ),
    ({"lw": 1.1, "ls": "--"}, {"ls": "none", "marker": ".", "ms": 3}),
)


def stride(result: PlanarResult) -> int:
    return max(1, round(PLOT_SAMPLE_S / result.dt))


def fig4(out: Path, loop: analysis.FootLoop) -> dict[str, Any]:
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


def pad_series(run: PlanarResult, mask: np.ndarray, stride: int) -> dict[str, np.ndarray]:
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


def pad_figure(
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


def fig8(out: Path, run: PlanarResult) -> dict[str, Any]:
    s = stride(run)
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
    handles = [
        ax_x.plot([], [], color="tab:gray", ls="--", lw=1.2)[0],
        Patch(color="0.85"),
    ]
    labels = [f"paper: {PAPER_STEADY_STATE_S} s", "window of the summaries"]
    if run.steady_state_time is not None:
        handles.insert(0, ax_x.plot([], [], color="tab:red", lw=1.4)[0])
        labels.insert(0, f"ours: steady state at {run.steady_state_time:.2f} s")
    else:  # no line to draw: said beside the paper's
        labels[0] += f"; ours: no steady state within {run.t[-1]:.1f} s"
    ax_x.legend(handles, labels, loc="upper left", fontsize=8.5)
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


def fig9(
    out: Path, rows: list[dict[str, Any]], friction: str, duration: float, note: str
) -> dict[str, Any]:
    csv_path = out / "fig9_distance_per_step.csv"
    write_csv(csv_path, _SWEEP_HEADER, [[r[c] for c in _SWEEP_COLUMNS] for r in rows])

    fig = Figure(figsize=(9.4, 6.0), layout="constrained")
    ax = fig.add_subplot()
    # frequency in order along a colormap, and a line style and marker each, so that the close
    # 4-7 Hz lines stay apart
    cmap = matplotlib.colormaps["viridis"]
    styles = ("-", "--", "-.", ":")
    markers = "osD^vP*"
    n_f = len(SWEEP_FREQS_HZ)
    ax.axvspan(*PAPER_OPTIMUM_EI, color="tab:green", alpha=0.08, lw=0)
    for k, f in enumerate(SWEEP_FREQS_HZ):
        sub = [r for r in rows if r["freq_hz"] == f]
        ei = np.array([r["ei"] for r in sub])
        s = np.array([r["distance_per_step"] for r in sub]) * 1e3
        settled = np.array([r["steady_state_time"] is not None for r in sub])
        color, m = cmap(0.92 * k / max(n_f - 1, 1)), markers[k % len(markers)]
        ax.plot(
            ei,
            s,
            ls=styles[k % len(styles)],
            color=color,
            lw=1.8,
            marker=m,
            ms=7,
            mfc="white",
            label=f"{f:g} Hz",
        )
        ax.plot(ei[settled], s[settled], m, color=color, ms=7)
        folded = np.array([r["prbm_exceeded_fraction"] > 0.0 for r in sub])
        ax.plot(ei[folded], s[folded], "x", color="tab:red", ms=11, mew=1.6)
    ax.plot([], [], "o", color="0.3", label="filled: steady state reached")
    ax.plot([], [], "o", mfc="white", color="0.3", label="open: not settled\n(2nd half used)")
    if any(r["prbm_exceeded_fraction"] > 0.0 for r in rows):
        ax.plot([], [], "x", color="tab:red", ms=9, mew=1.6, label="|θ_t| > 60° (PRBM invalid)")
    handles, labels = ax.get_legend_handles_labels()
    handles.append(Patch(color="tab:green", alpha=0.15))
    labels.append(f"paper's optimum EI\n({sci(PAPER_OPTIMUM_EI[0])} … {sci(PAPER_OPTIMUM_EI[1])})")
    ax.set_xscale("log")
    ax.set_xlabel(f"flexural rigidity EI (N m²) = {sci(EI_BASE)} · t³")
    top = ax.secondary_xaxis(
        "top", functions=(lambda e: np.cbrt(np.maximum(e, 0.0) / EI_BASE), lambda t: EI_BASE * t**3)
    )
    top.set_xticks(SWEEP_THICKNESS_RATIOS, [f"{t:g}" for t in SWEEP_THICKNESS_RATIOS])
    top.set_xlabel("pad thickness t (× the thinnest pad's; EI ∝ t³)")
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
