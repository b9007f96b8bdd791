"""The files of the stability reproduction: Fig. 12 (phase plots, multipliers; PNG + 2 CSV)
and Fig. 13 (the map and its per-frequency companion; 2 PNG + CSV)."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from waterrunner.paper._common import save_figure, sci
from waterrunner.paper.stability.constants import CLASS_COLORS, SECTION_COLOR_LIMIT
from waterrunner.stability import PAPER_CONFIG, PAPER_MULTIPLIERS, FloquetResult, StabilityMap

__all__ = ["fig12", "plot_stability_map"]

#: One series of the multiplier panel: values, marker, colour, label (the CSV's source), size.
_Series = tuple[np.ndarray, str, str, str, int]


def _cell(v: object) -> str:
    """A CSV cell: text as is, numbers to 6 significant figures, None and non-finite empty."""
    if v is None:
        return ""
    if isinstance(v, str):
        return v
    f = float(v)  # type: ignore[arg-type]
    return f"{f:.6g}" if math.isfinite(f) else ""


def _write_csv(path: Path, header: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in rows:
            w.writerow([_cell(v) for v in row])


# --------------------------------------------------------------------------------------------
# Fig. 12


def fig12(
    out: Path,
    shooting: FloquetResult,
    lstsq_z: FloquetResult,
    lstsq_x: FloquetResult,
    x: np.ndarray,
    sections: np.ndarray,
    subtitle: str,
) -> dict[str, Path]:
    """Write ``fig12_phase_plots.png``, ``fig12_sections.csv`` and ``fig12_multipliers.csv``:
    the transient ``x`` (the paper's X) with its ``sections``, and the multipliers of the
    three analyses beside the paper's."""
    fig = Figure(figsize=(11.0, 9.0), layout="constrained")
    axes = fig.subplots(2, 2)
    _phase_panels(fig, axes, shooting, x, sections)
    series = _multiplier_series(shooting, lstsq_z, lstsq_x)
    _multiplier_panel(axes[1, 1], series, shooting, lstsq_x)
    fig.suptitle(
        f"Fig. 12: phase plots and Floquet multipliers, EI = {sci(PAPER_CONFIG['ei'])} N m², "
        f"f = {PAPER_CONFIG['freq_hz']:g} Hz, K_d = {PAPER_CONFIG['k_d']:g} N m s\n{subtitle}",
        fontsize=11,
    )
    png = out / "fig12_phase_plots.png"
    save_figure(fig, png)

    sec_csv = out / "fig12_sections.csv"
    _write_csv(
        sec_csv,
        ["i", "t_s", *lstsq_x.names],
        [(i, i * shooting.period, *row) for i, row in enumerate(sections)],
    )
    lam_csv = out / "fig12_multipliers.csv"
    rows: list[tuple[object, ...]] = []
    for lam, _m, _c, label, _ms in series:
        for c in lam:
            rows.append((label, c.real, c.imag, abs(c)))
    _write_csv(lam_csv, ["source", "re", "im", "abs"], rows)
    return {"png": png, "sections_csv": sec_csv, "multipliers_csv": lam_csv}


def _phase_panels(
    fig: Figure, axes: np.ndarray, shooting: FloquetResult, x: np.ndarray, sections: np.ndarray
) -> None:
    """The three phase planes of X: trajectory, section points coloured by index, and the
    shooting fixed point."""
    k = np.arange(sections.shape[0])
    # The shooting fixed point z* in the paper's X: y_i - y and ẏ_i - ẏ are constants at the
    # section (the crank is always at the same angle there), read off the section samples.
    xf = None
    if shooting.fixed_point is not None:
        z = shooting.fixed_point
        off = sections[0, 2:4] - sections[0, 0:2]
        xf = np.array([z[0], z[1], z[0] + off[0], z[1] + off[1], z[2], z[3]])
    panels = (
        (axes[0, 0], 0, 1, 1e3, 1.0, "y, COM height (mm)", "ẏ (m/s)"),
        (axes[0, 1], 2, 3, 1e3, 1.0, "y_i, foot joint height (mm)", "ẏ_i (m/s)"),
        (axes[1, 0], 4, 5, 180 / math.pi, 1.0, "θ_t, pad deflection (deg)", "θ̇_t (rad/s)"),
    )
    scatter = None
    for ax, i, j, si, sj, xl, yl in panels:
        ax.plot(x[:, i] * si, x[:, j] * sj, color="0.75", lw=0.5, zorder=1)
        scatter = ax.scatter(
            sections[:, i] * si,
            sections[:, j] * sj,
            c=np.minimum(k, SECTION_COLOR_LIMIT),
            cmap="viridis",
            vmin=0,
            vmax=SECTION_COLOR_LIMIT,
            s=22,
            zorder=3,
            edgecolors="k",
            linewidths=0.3,
        )
        if xf is not None:
            ax.plot(xf[i] * si, xf[j] * sj, marker="*", color="tab:red", ms=14, mec="k", zorder=4)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, alpha=0.3)
    if scatter is not None:
        fig.colorbar(
            scatter,
            ax=axes[1, 0],
            location="bottom",
            shrink=0.9,
            label="section index i, one per crank period "
            f"({SECTION_COLOR_LIMIT} and later: yellow)",
        )
    # below the panels: a trajectory from rest fills its phase plane
    fig.legend(
        [
            Line2D([], [], color="0.75", lw=1),
            Line2D([], [], marker="o", ls="", color="0.5", mec="k"),
            Line2D([], [], marker="*", ls="", color="tab:red", ms=12, mec="k"),
        ],
        [
            "trajectory from rest",
            "Poincaré section X_i (colour: index i)",
            "fixed point (shooting)",
        ],
        loc="outside lower center",
        ncol=3,
        fontsize=8.5,
    )


def _multiplier_series(
    shooting: FloquetResult, lstsq_z: FloquetResult, lstsq_x: FloquetResult
) -> tuple[_Series, ...]:
    return (
        (shooting.multipliers, "o", "tab:blue", "ours, shooting (closed z, 7)", 9),
        (lstsq_z.multipliers, "x", "tab:cyan", "ours, lstsq (closed z, 7)", 9),
        (lstsq_x.multipliers, "s", "tab:green", "ours, lstsq (paper X, 6)", 6),
        (PAPER_MULTIPLIERS, "D", "tab:red", "paper (X, 6)", 8),
    )


def _multiplier_panel(
    ax: Axes, series: tuple[_Series, ...], shooting: FloquetResult, lstsq_x: FloquetResult
) -> None:
    """The multipliers of every series in the complex plane, with the unit circle."""
    th = np.linspace(0, 2 * math.pi, 400)
    ax.plot(np.cos(th), np.sin(th), color="k", lw=1)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    for lam, marker, color, label, ms in series:
        filled = marker in ("o", "x")
        ax.plot(
            lam.real,
            lam.imag,
            ls="",
            marker=marker,
            ms=ms,
            color=color,
            mfc=color if filled else "none",
            mew=1.5,
            label=label,
        )
    ax.set_aspect("equal")
    radius = max(
        [1.0] + [float(np.nanmax(np.abs(lam))) for lam, *_ in series if np.isfinite(lam).any()]
    )
    lim = 1.15 * min(radius, 100.0)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("Re λ")
    ax.set_ylabel("Im λ")
    ax.grid(True, alpha=0.3)
    # below the panel: the unit circle and the multipliers fill it
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, fontsize=8)
    ax.set_title(
        f"multipliers: max|λ| ours {shooting.max_abs:.3f} (shooting on z), "
        f"{lstsq_x.max_abs:.3f} (lstsq on X);\npaper {np.abs(PAPER_MULTIPLIERS).max():.3f}",
        fontsize=9,
    )


# --------------------------------------------------------------------------------------------
# Fig. 13


def plot_stability_map(out: Path, m: StabilityMap, subtitle: str) -> dict[str, Path]:
    """Write Fig. 13 (``fig13_stability_map.png``), its per-frequency companion
    (``fig13_by_frequency.png``) and the map's CSV (``fig13_stability_map.csv``) into ``out``."""
    png = out / "fig13_stability_map.png"
    save_figure(_map_figure(m, subtitle), png)
    png2 = out / "fig13_by_frequency.png"
    save_figure(_by_frequency_figure(m, subtitle), png2)
    csv_path = m.write_csv(out / "fig13_stability_map.csv")
    return {"png": png, "by_frequency_png": png2, "csv": csv_path}


def _map_figure(m: StabilityMap, subtitle: str) -> Figure:
    """Fig. 13: every (EI, K_d) design, stable at every frequency or not."""
    n_f = m.freq_hz.size
    stable_count = m.stable.sum(axis=2)
    fig = Figure(figsize=(8.0, 6.0), layout="constrained")
    ax = fig.subplots()
    for i, ei in enumerate(m.ei):
        for j, kd in enumerate(m.k_d):
            ok = bool(m.stable_all_frequencies[i, j])
            ax.plot(
                ei,
                kd * 1e3,
                ls="",
                marker="o" if ok else "X",
                ms=13 if ok else 11,
                color="tab:green" if ok else "tab:red",
                mec="k",
                mew=0.6,
            )
            ax.annotate(
                f"{stable_count[i, j]}/{n_f}",
                (ei, kd * 1e3),
                textcoords="offset points",
                xytext=(0, -17),
                ha="center",
                fontsize=8,
            )
    paper = (PAPER_CONFIG["ei"], PAPER_CONFIG["k_d"] * 1e3)
    ax.plot(*paper, marker="s", ms=22, mfc="none", mec="tab:blue", mew=1.5, ls="")
    ax.set_xscale("log")
    ax.set_xticks(m.ei, [sci(v) for v in m.ei])
    ax.minorticks_off()
    pad_x = (math.log(m.ei.max()) - math.log(m.ei.min())) * 0.08 or 0.1
    ax.set_xlim(m.ei.min() * math.exp(-pad_x), m.ei.max() * math.exp(pad_x))
    span = (m.k_d.max() - m.k_d.min()) * 1e3
    ax.set_ylim(m.k_d.min() * 1e3 - 0.12 * span - 0.3, m.k_d.max() * 1e3 + 0.08 * span + 0.2)
    ax.set_xlabel("footpad stiffness EI (N m²)")
    ax.set_ylabel("joint damping K_d (mN m s)")
    ax.grid(True, alpha=0.3)
    # below the axes: inside, every corner of the grid holds a design
    fig.legend(
        [
            Line2D([], [], marker="o", ls="", color="tab:green", mec="k", ms=10),
            Line2D([], [], marker="X", ls="", color="tab:red", mec="k", ms=9),
            Line2D([], [], marker="s", ls="", mfc="none", mec="tab:blue", ms=12),
        ],
        [
            f"stable limit cycle at every f ({m.freq_hz.min():g}-{m.freq_hz.max():g} Hz)",
            "not stable at some f",
            "paper's Fig. 12 configuration",
        ],
        loc="outside lower center",
        ncol=3,
        fontsize=8.5,
    )
    ax.set_title(
        "Fig. 13: stable (max|λ| < 1 at every running frequency) vs unstable designs\n"
        f"n/{n_f}: frequencies with a stable limit cycle; {subtitle}",
        fontsize=10,
    )
    return fig


def _by_frequency_figure(m: StabilityMap, subtitle: str) -> Figure:
    """One panel per frequency: the class and max|λ| of every (EI, K_d) cell."""
    n_f = m.freq_hz.size
    cols = min(n_f, 4)
    rows = math.ceil(n_f / cols)
    fig = Figure(figsize=(3.3 * cols + 1.0, 3.0 * rows + 0.9), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    for k, f in enumerate(m.freq_hz):
        ax = axes[k]
        for i in range(m.ei.size):
            for j in range(m.k_d.size):
                cls = str(m.classification[i, j, k])
                ax.add_patch(
                    Rectangle(
                        (i - 0.5, j - 0.5),
                        1,
                        1,
                        fc=CLASS_COLORS[cls],
                        alpha=0.55,
                        ec="white",
                        lw=1.5,
                    )
                )
                v = m.max_abs[i, j, k]
                ax.text(
                    i,
                    j,
                    "none" if not math.isfinite(v) else f"{v:.2f}",
                    ha="center",
                    va="center",
                    fontsize=7.5,
                )
        ax.set_xlim(-0.5, m.ei.size - 0.5)
        ax.set_ylim(-0.5, m.k_d.size - 0.5)
        ax.set_xticks(range(m.ei.size), [sci(v) for v in m.ei], fontsize=7, rotation=30)
        ax.set_yticks(range(m.k_d.size), [f"{v * 1e3:g}" for v in m.k_d], fontsize=7)
        ax.set_title(f"{f:g} Hz", fontsize=9)
        if k % cols == 0:
            ax.set_ylabel("K_d (mN m s)", fontsize=8)
        if k >= n_f - cols:
            ax.set_xlabel("EI (N m²)", fontsize=8)
    for ax in axes[n_f:]:
        ax.axis("off")
    present = [n for n in CLASS_COLORS if (m.classification == n).any()]
    fig.legend(
        [Patch(fc=CLASS_COLORS[n], alpha=0.55) for n in present],
        [n.replace("_", " ") for n in present],
        loc="outside lower center",
        ncol=len(present),
        fontsize=8,
    )
    fig.suptitle(
        "Class of every cell of Fig. 13 and max|λ| of its period-T orbit "
        f"(none: no period-T orbit found); {subtitle}",
        fontsize=10,
    )
    return fig
