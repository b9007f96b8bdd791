"""Stability figures of the paper (Figs. 12 and 13) and a report comparing them.

:func:`reproduce_stability` runs :mod:`waterrunner.stability` and writes, into one folder:

================================ ==========================================================
file                              content
================================ ==========================================================
``fig12_phase_plots``             phase plots of X = [y ẏ y_i ẏ_i θ_t θ̇_t] along the transient
                                  from rest, section points every period, the fixed point;
                                  multipliers in the complex plane with the unit circle
``fig12_multipliers.csv``         ours (shooting, lstsq on z and on X) and the paper's
``fig13_stability_map``           (EI, K_d) points stable at every frequency (Fig. 13 style)
``fig13_by_frequency.png``        the class and max|λ| of every cell, one panel per frequency
``report.md``                     "paper statement | paper value | ours", figures embedded
``manifest.json``                 the returned manifest
================================ ==========================================================

The runs use the paper's tip-only ground contact (``joint_contact = 0``, :data:`PAPER_PARAMS`)
unless ``params`` says otherwise; the report also analyses the paper's configuration with our
default joint contact (``joint_contact = 1``). The paper's values are constants of
:mod:`waterrunner.stability`; every "ours" number is computed here.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from waterrunner.paper._common import (
    ProgressFn,
    invalid,
    output_dir,
    paper_overrides,
    progress_fn,
    save_figure,
    sci,
    write_manifest,
)
from waterrunner.planar import simulate
from waterrunner.stability import (
    FLOQUET_DEFAULT_DT,
    PAPER_CONFIG,
    PAPER_MULTIPLIERS,
    PAPER_PARAMS,
    PAPER_SETTLING_TIME,
    FloquetResult,
    StabilityMap,
    floquet,
    paper_state,
    stability_map,
)

__all__ = ["MAP_EI", "MAP_FREQ_HZ", "MAP_K_D", "plot_stability_map", "reproduce_stability"]

#: Fig. 13's EI axis (N m²): the paper's optimised range 7.65e-4 … 1.81e-3 (§IV).
MAP_EI = (7.65e-4, 1.0e-3, 1.22e-3, 1.5e-3, 1.81e-3)
#: Fig. 13's K_d axis (N m s/rad), around the paper's 0.003 ("various damping coefficients").
MAP_K_D = (0.001, 0.002, 0.003, 0.004, 0.005)
#: Fig. 13's frequencies (Hz): "through whole running frequency (1-7 Hz)".
MAP_FREQ_HZ = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0)

#: Colours of the classes in the figures.
CLASS_COLORS = {
    "stable_limit_cycle": "tab:green",
    "unstable_periodic": "tab:orange",
    "subharmonic": "tab:purple",
    "chaotic": "tab:red",
    "diverged": "black",
}


def _cell(v: object) -> str:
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


def _lam(values: np.ndarray, digits: int = 4) -> str:
    out = []
    for c in values:
        if abs(c.imag) < 10 ** (-digits):
            out.append(f"{c.real:.{digits}f}")
        else:
            out.append(f"{c.real:.{digits}f}{c.imag:+.{digits}f}i")
    return ", ".join(out)


def _opt(v: float | None, fmt: str = ".2f", unit: str = " s", none: str = "—") -> str:
    return none if v is None or not math.isfinite(v) else f"{v:{fmt}}{unit}"


def _cond(v: float | None) -> str:
    if v is None:
        return "—"
    return "∞" if math.isinf(v) else f"{v:.2g}"


# --------------------------------------------------------------------------------------------
# Fig. 12


def _fig12(
    out: Path,
    shooting: FloquetResult,
    lstsq_z: FloquetResult,
    lstsq_x: FloquetResult,
    x: np.ndarray,
    sections: np.ndarray,
    subtitle: str,
) -> dict[str, Path]:
    fig = Figure(figsize=(11.0, 9.0), layout="constrained")
    axes = fig.subplots(2, 2)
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
            c=np.minimum(k, 20),
            cmap="viridis",
            vmin=0,
            vmax=20,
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
            label="section index i, one per crank period (20 and later: yellow)",
        )
    axes[0, 0].legend(
        [
            Line2D([], [], color="0.75", lw=1),
            Line2D([], [], marker="o", ls="", color="tab:olive", mec="k"),
            Line2D([], [], marker="*", ls="", color="tab:red", ms=12, mec="k"),
        ],
        ["trajectory", "Poincaré section X_i", "fixed point (shooting)"],
        loc="best",
        fontsize=8,
    )
    ax = axes[1, 1]
    th = np.linspace(0, 2 * math.pi, 400)
    ax.plot(np.cos(th), np.sin(th), color="k", lw=1)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    series = (
        (shooting.multipliers, "o", "tab:blue", "ours, shooting (closed z, 7)", 9),
        (lstsq_z.multipliers, "x", "tab:cyan", "ours, lstsq (closed z, 7)", 9),
        (lstsq_x.multipliers, "s", "tab:green", "ours, lstsq (paper X, 6)", 6),
        (PAPER_MULTIPLIERS, "D", "tab:red", "paper (X, 6)", 8),
    )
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
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title(
        f"multipliers: max|λ| ours {shooting.max_abs:.3f} (shooting on z), "
        f"{lstsq_x.max_abs:.3f} (lstsq on X);\npaper {np.abs(PAPER_MULTIPLIERS).max():.3f}",
        fontsize=9,
    )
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


# --------------------------------------------------------------------------------------------
# Fig. 13


def plot_stability_map(out: Path, m: StabilityMap, subtitle: str) -> dict[str, Path]:
    """Write Fig. 13 (``fig13_stability_map.png``), its per-frequency companion
    (``fig13_by_frequency.png``) and the map's CSV (``fig13_stability_map.csv``) into ``out``."""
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
    ax.legend(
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
        loc="upper right",
        fontsize=8,
        framealpha=0.9,
    )
    ax.set_title(
        "Fig. 13: stable (max|λ| < 1 at every running frequency) vs unstable designs\n"
        f"n/{n_f}: frequencies with a stable limit cycle; {subtitle}",
        fontsize=10,
    )
    png = out / "fig13_stability_map.png"
    save_figure(fig, png)

    cols = min(n_f, 4)
    rows = math.ceil(n_f / cols)
    fig = Figure(figsize=(3.3 * cols + 1.0, 3.0 * rows + 0.9), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    names = list(CLASS_COLORS)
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
                    "—" if not math.isfinite(v) else f"{v:.2f}",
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
    handles = [
        Line2D([], [], marker="s", ls="", ms=10, color=CLASS_COLORS[n], alpha=0.7) for n in names
    ]
    fig.legend(
        handles,
        [n.replace("_", " ") for n in names],
        loc="outside lower center",
        ncol=len(names),
        fontsize=8,
    )
    fig.suptitle(
        f"Class of every cell of Fig. 13 and max|λ| of its period-T orbit (— none found); "
        f"{subtitle}",
        fontsize=10,
    )
    png2 = out / "fig13_by_frequency.png"
    save_figure(fig, png2)
    csv_path = m.write_csv(out / "fig13_stability_map.csv")
    return {"png": png, "by_frequency_png": png2, "csv": csv_path}


# --------------------------------------------------------------------------------------------
# numbers and report


def _result_numbers(r: FloquetResult) -> dict[str, Any]:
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


def _map_numbers(m: StabilityMap) -> dict[str, Any]:
    cls = m.classification.ravel().tolist()
    unstable = [c for c in cls if c != "stable_limit_cycle"]
    counts = {name: unstable.count(name) for name in CLASS_COLORS if name != "stable_limit_cycle"}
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


def _report(
    path: Path,
    files: dict[str, Path],
    n: dict[str, Any],
    m: StabilityMap,
    dt: float,
    overrides: dict[str, float],
) -> None:
    sh, lz, lx = n["shooting"], n["lstsq_closed"], n["lstsq_paper"]
    jc = n["joint_contact_1"]
    mp = n["map"]
    lines: list[str] = []
    add = lines.append
    cfg = f"EI {sci(PAPER_CONFIG['ei'])} N m², {PAPER_CONFIG['freq_hz']:g} Hz, K_d 0.003 N m s"
    add("# Stability: paper vs waterrunner (Figs. 12–13)")
    add("")
    add(
        f"Planar model, regularized friction (a smooth map), integration step {dt:.3g} s "
        "(the Floquet step: the planar default 2e-4 s is too coarse for the spectrum, see "
        "`benchmarks/floquet_convergence.py`), "
        + ", ".join(f"`{k} = {v:g}`" for k, v in overrides.items())
        + ". Every run starts at rest on the ground; sections every crank period T = 1/f. "
        "*z* is our closed state [y, ẏ, θ_t0, θ̇_t0, θ_t1, θ̇_t1, ẋ]; *X* the paper's "
        "[y, ẏ, y_i, ẏ_i, θ_t, θ̇_t]. Every *ours* number is computed by "
        "`waterrunner.paper.stability.reproduce_stability`."
    )
    add("")
    if overrides.get("joint_contact") == 0.0:
        add(
            "`joint_contact = 0` is the paper's contact model (only the pad tip touches the "
            "ground). With our default (`joint_contact = 1`, contact points at the foot joint "
            f"too) the paper's configuration is **{jc['classification'].replace('_', ' ')}** "
            f"(max|λ| of the period-T orbit Newton finds: {_opt(jc['max_abs'], '.2f', '')})."
        )
        add("")
    paper_max = float(np.abs(PAPER_MULTIPLIERS).max())

    def lam(d: dict[str, Any]) -> str:
        return _lam(np.array([complex(a, b) for a, b in d["multipliers"]]), 4)

    add("| paper statement | paper value | ours |")
    add("|---|---|---|")
    add(
        f"| Fig. 12: Floquet multipliers ({cfg}) | {_lam(PAPER_MULTIPLIERS)} "
        f"| shooting on z: {lam(sh)}; lstsq on X: {lam(lx)} |"
    )
    add(
        f"| Fig. 12: max\\|λ\\| | {paper_max:.4f} | shooting {sh['max_abs']:.4f}, lstsq on z "
        f"{lz['max_abs']:.4f}, lstsq on X {lx['max_abs']:.4f} |"
    )
    all_in = all(abs(complex(a, b)) < 1 for a, b in sh["multipliers"]) and all(
        abs(complex(a, b)) < 1 for a, b in lz["multipliers"]
    )
    add(
        "| Fig. 12: every multiplier inside the unit circle (asymptotically stable) | yes "
        f"| {'yes' if all_in else 'no'} ({sh['classification'].replace('_', ' ')}) |"
    )
    add(
        "| Fig. 12: a multiplier ≈ 0 (0.003) | 0.003 "
        f"| lstsq on X: rank {lx['rank']} of 6, condition {_cond(lx['condition'])} — "
        "y_i − y is constant at a stroboscopic section, so X has two zero-multiplier "
        "directions; the pad modes of z decay within a period (multipliers ~1e-7 and less) |"
    )
    add(
        f"| §IV-B: settling time (2 % criterion) | {PAPER_SETTLING_TIME} s "
        f"| measured from rest {_opt(sh['measured_settling_time'])}; from a small perturbation "
        f"of the fixed point {_opt(sh['perturbed_settling_time'])}; predicted "
        f"T ln 0.02 / ln max\\|λ\\| = {_opt(sh['settling_time'])} (paper's own max\\|λ\\| "
        f"gives {0.2 * math.log(0.02) / math.log(paper_max):.2f} s) |"
    )
    add(
        "| Fig. 12: states converge to the limit cycle after a few transient cycles | yes "
        f"| Newton residual {_opt(sh['residual'], '.1e', '')} after {sh['iterations']} "
        f"iteration(s); Jacobian moves {_opt(sh['fd_sensitivity'], '.1e', '')} (relative) "
        "when the difference step grows 10× |"
    )
    stable_all = mp["stable_all_frequencies"]
    sa_txt = ", ".join(f"({sci(e)}, {k * 1e3:g})" for e, k in stable_all) or "none"
    add(
        f"| Fig. 13: designs stable at every frequency {m.freq_hz.min():g}–"
        f"{m.freq_hz.max():g} Hz | a stable region | {len(stable_all)}/"
        f"{m.ei.size * m.k_d.size} (EI N m², K_d mN m s): {sa_txt} |"
    )
    by = mp["stable_fraction_by_freq"]
    add(
        "| Fig. 13: stability depends on stiffness, damping and running frequency | yes "
        "| stable fraction by EI "
        + ", ".join(f"{v:.0%}" for v in mp["stable_fraction_by_ei"])
        + "; by K_d "
        + ", ".join(f"{v:.0%}" for v in mp["stable_fraction_by_k_d"])
        + "; by f "
        + ", ".join(f"{f:g} Hz {v:.0%}" for f, v in zip(m.freq_hz, by, strict=True))
        + " |"
    )
    uc = mp["unstable_classes"]
    n_un = sum(uc.values())
    add(
        "| §IV-B: most unstable systems are chaotic (bounded) rather than diverging | yes "
        f"| of {n_un} unstable cells: "
        + ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in uc.items())
        + " |"
    )
    add("")
    add("## Figures")
    add("")
    captions = {
        "fig12_png": "Fig. 12: phase plots of X with section points, multipliers",
        "fig13_png": "Fig. 13: (EI, K_d) designs stable at every frequency",
        "fig13_by_frequency_png": "Fig. 13, per frequency: class and max|λ| of each cell",
    }
    for key, caption in captions.items():
        add(f"![{caption}]({files[key].name})")
        add("")
        add(f"*{caption}.*")
        add("")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def reproduce_stability(
    out_dir: str | os.PathLike[str],
    *,
    ei: Sequence[float] = MAP_EI,
    k_d: Sequence[float] = MAP_K_D,
    freq_hz: Sequence[float] = MAP_FREQ_HZ,
    dt: float | None = None,
    transient_periods: int = 40,
    params: dict[str, float] | None = None,
    progress: bool | ProgressFn | None = None,
) -> dict[str, Any]:
    """Write Figs. 12 and 13 (PNG + CSV), ``report.md`` and ``manifest.json``.

    Args:
        out_dir: Folder to write into (created if missing; existing files are overwritten).
        ei, k_d, freq_hz: Axes of the Fig. 13 map (N m², N m s/rad, Hz).
        dt: Integration step (s); default :data:`~waterrunner.stability.FLOQUET_DEFAULT_DT`.
        transient_periods: Periods of every transient from rest.
        params: Parameter overrides on top of :data:`PAPER_PARAMS` (the paper's tip-only
            contact); ``ei`` and ``k_d`` are set by the figures.
        progress: ``True`` for a progress line on stderr during the map, a callable
            ``progress(done, total, label)``, or ``None``/``False``.

    Returns:
        A JSON-serialisable manifest: ``out_dir``, ``files`` (name → path), ``numbers``.
    """
    overrides = paper_overrides({**PAPER_PARAMS, **(params or {})})
    if "k_d" in overrides:
        raise invalid("params", "params may not set k_d: the figures choose it")
    report = progress_fn(progress, "stability map", "cells", every=1)
    dt = FLOQUET_DEFAULT_DT if dt is None else dt
    out = output_dir(out_dir)

    common = {"dt": dt, "transient_periods": transient_periods, **overrides}
    shooting = floquet(**PAPER_CONFIG, method="shooting", **common)
    lstsq_z = floquet(**PAPER_CONFIG, method="lstsq", **common)
    lstsq_x = floquet(**PAPER_CONFIG, method="lstsq", state="paper", **common)
    other = {**common, "joint_contact": 1.0}
    with_joints = floquet(**PAPER_CONFIG, method="shooting", **other)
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
    sections = x[:: run.steps_per_period]
    every = max(1, run.steps_per_period // 1000)
    note = ", ".join(f"{k} = {v:g}" for k, v in overrides.items())
    files: dict[str, Path] = {}
    for key, p in _fig12(out, shooting, lstsq_z, lstsq_x, x[::every], sections, note).items():
        files[f"fig12_{key}"] = p

    smap = stability_map(
        ei,
        k_d,
        freq_hz,
        dt=dt,
        transient_periods=transient_periods,
        progress=None if report is None else (lambda done, total: report(done, total, "")),
        **overrides,
    )
    for key, p in plot_stability_map(out, smap, note).items():
        files[f"fig13_{key}"] = p

    numbers = {
        "shooting": _result_numbers(shooting),
        "lstsq_closed": _result_numbers(lstsq_z),
        "lstsq_paper": _result_numbers(lstsq_x),
        "joint_contact_1": _result_numbers(with_joints),
        "map": _map_numbers(smap),
        "paper": {
            "multipliers": [[c.real, c.imag] for c in PAPER_MULTIPLIERS],
            "max_abs": float(np.abs(PAPER_MULTIPLIERS).max()),
            "settling_time": PAPER_SETTLING_TIME,
        },
    }
    files["report_md"] = out / "report.md"
    _report(files["report_md"], files, numbers, smap, dt, overrides)
    files["manifest_json"] = out / "manifest.json"
    return write_manifest(
        files["manifest_json"],
        {
            "figure": "stability",
            "out_dir": out.resolve(),
            "dt": dt,
            "params": overrides,
            "map_axes": {"ei": list(ei), "k_d": list(k_d), "freq_hz": list(freq_hz)},
            "files": {k: v.resolve() for k, v in files.items()},
            "numbers": numbers,
        },
    )
