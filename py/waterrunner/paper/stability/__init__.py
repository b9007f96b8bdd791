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
:mod:`waterrunner.stability`; the reproduction's own (the Fig. 13 axes) are in
:mod:`~waterrunner.paper.stability.constants`; every "ours" number is computed
(:mod:`~waterrunner.paper.stability.numbers`); :mod:`~waterrunner.paper.stability.figures`
draws.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from waterrunner.paper._common import (
    ProgressFn,
    invalid,
    output_dir,
    paper_overrides,
    progress_fn,
    sci,
    write_manifest,
)
from waterrunner.paper.stability import figures, numbers
from waterrunner.paper.stability.constants import CLASS_COLORS, MAP_EI, MAP_FREQ_HZ, MAP_K_D
from waterrunner.paper.stability.figures import plot_stability_map
from waterrunner.stability import (
    FLOQUET_DEFAULT_DT,
    PAPER_CONFIG,
    PAPER_MULTIPLIERS,
    PAPER_PARAMS,
    PAPER_SETTLING_TIME,
    StabilityMap,
    stability_map,
)

__all__ = [
    "CLASS_COLORS",
    "MAP_EI",
    "MAP_FREQ_HZ",
    "MAP_K_D",
    "plot_stability_map",
    "reproduce_stability",
]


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

    analyses = numbers.fig12_analyses(dt, transient_periods, overrides)
    x, sections = numbers.fig12_transient(dt, transient_periods, overrides)
    note = ", ".join(f"{k} = {v:g}" for k, v in overrides.items())
    files: dict[str, Path] = {}
    fig12 = figures.fig12(
        out,
        analyses["shooting"],
        analyses["lstsq_closed"],
        analyses["lstsq_paper"],
        x,
        sections,
        note,
    )
    for key, p in fig12.items():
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

    results = {key: numbers.result_numbers(r) for key, r in analyses.items()}
    results["map"] = numbers.map_numbers(smap)
    results["paper"] = numbers.paper_numbers()
    files["report_md"] = out / "report.md"
    _report(files["report_md"], files, results, smap, dt, overrides)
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
            "numbers": results,
        },
    )
