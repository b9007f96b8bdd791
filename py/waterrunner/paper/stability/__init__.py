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
draws and :mod:`~waterrunner.paper.stability.report` writes the report from
``paper/templates/stability.md``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from waterrunner._progress import ProgressFn, progress_fn
from waterrunner.execution import Executor
from waterrunner.paper._common import (
    invalid,
    output_dir,
    paper_overrides,
    write_manifest,
)
from waterrunner.paper.stability import figures, numbers
from waterrunner.paper.stability.constants import CLASS_COLORS, MAP_EI, MAP_FREQ_HZ, MAP_K_D
from waterrunner.paper.stability.figures import plot_stability_map
from waterrunner.paper.stability.report import render_report, verdicts
from waterrunner.stability import FLOQUET_DEFAULT_DT, PAPER_PARAMS, stability_map

__all__ = [
    "CLASS_COLORS",
    "MAP_EI",
    "MAP_FREQ_HZ",
    "MAP_K_D",
    "plot_stability_map",
    "reproduce_stability",
]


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
    executor: Executor | None = None,
) -> dict[str, Any]:
    """Write Figs. 12 and 13 (PNG + CSV), ``report.md`` and ``manifest.json``.

    Args:
        out_dir: Folder to write into (created if missing; existing files are overwritten).
        ei, k_d, freq_hz: Axes of the Fig. 13 map (N m², N m s/rad, Hz).
        dt: Integration step (s); default :data:`~waterrunner.stability.FLOQUET_DEFAULT_DT`.
        transient_periods: Periods of every transient from rest.
        params: Parameter overrides on top of :data:`PAPER_PARAMS` (the paper's tip-only
            contact); ``ei`` and ``k_d`` are set by the figures.
        progress: ``True`` for a progress bar on stderr during the map (one step per cell,
            with elapsed time and ETA), a callable ``progress(done, total, label)``, or
            ``None``/``False`` (see :mod:`waterrunner._progress`).
        executor: Where the map's cells run (:class:`~waterrunner.execution.Executor`: on Ray,
            with a cache to resume from); None: here. The map is the same either way.

    Returns:
        A JSON-serialisable manifest: ``out_dir``, ``files`` (name → path), ``verdicts``
        (each row of the report's table; :mod:`waterrunner.paper.verdict`), ``numbers``.
    """
    overrides = paper_overrides({**PAPER_PARAMS, **(params or {})})
    if "k_d" in overrides:
        raise invalid("params", "params may not set k_d: the figures choose it")
    notify = progress_fn(progress, "Fig. 13 stability map", "cells")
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
        progress=notify,
        executor=executor,
        **overrides,
    )
    for key, p in plot_stability_map(out, smap, note).items():
        files[f"fig13_{key}"] = p

    results = {key: numbers.result_numbers(r) for key, r in analyses.items()}
    results["map"] = numbers.map_numbers(smap)
    results["paper"] = numbers.paper_numbers()
    files["report_md"] = out / "report.md"
    verdict_rows = verdicts(results, smap)
    text = render_report(files, results, smap, dt, overrides, verdict_rows)
    files["report_md"].write_text(text, encoding="utf-8")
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
            "verdicts": [v.to_dict() for v in verdict_rows.values()],
            "numbers": results,
        },
    )
