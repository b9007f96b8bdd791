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
constants (:mod:`~waterrunner.paper.ground.constants`); every "ours" number is computed from the
runs (:mod:`~waterrunner.paper.ground.numbers`); :mod:`~waterrunner.paper.ground.figures` draws
and :mod:`~waterrunner.paper.ground.report` writes the report from ``paper/templates/ground.md``.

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

import numpy as np

from waterrunner import analysis
from waterrunner._progress import ProgressFn, progress_fn
from waterrunner.paper._common import (
    PAPER_GROUND_PARAMS,
    PAPER_OPTIMUM_EI,
    invalid,
    output_dir,
    overrides_note,
    paper_overrides,
    write_manifest,
)
from waterrunner.paper.ground import figures, numbers
from waterrunner.paper.ground.constants import (
    EI_BASE,
    FIG_EI,
    FIG_FREQ_HZ,
    MIN_DURATION_S,
    MODEL_LOOP,
    PAPER_STEADY_STATE_S,
    PAPER_Y_HARMONIC,
    SWEEP_FREQS_HZ,
    SWEEP_THICKNESS_RATIOS,
    sweep_ei_values,
)
from waterrunner.paper.ground.report import render_report, verdicts
from waterrunner.planar import FRICTION_MODES, simulate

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
        progress: ``True`` for a progress bar on stderr during the Fig. 9 sweep, or a
            callable ``progress(done, total, label)``; ``None``/``False`` for silence (see
            :mod:`waterrunner._progress`).
        friction: Ground friction mode of every run (``"regularized"`` or ``"paper"``).
        params: Parameter overrides for every run (see ``waterrunner.default_params()``), on
            top of :data:`PAPER_GROUND_PARAMS` (the paper's tip-only contact; pass
            ``{"joint_contact": 1.0}`` for our default model). ``ei`` is set by the figures.

    Returns:
        A JSON-serialisable manifest: ``out_dir``, ``files`` (name → path; ``fig4_png``,
        ``fig4_csv``, …, ``report_md``, ``manifest_json``), ``verdicts`` (each row of the
        report's table: quantity, paper, ours, verdict, rule; :mod:`waterrunner.paper.verdict`),
        ``numbers`` (the report's computed values) and the run settings.

    Raises:
        InvalidParameterError: for a bad duration, friction, progress or an ``out_dir`` that is
            an existing file.
        SimulationDivergedError: if a run diverges.
    """
    if isinstance(duration, bool) or not isinstance(duration, (int, float, np.floating)):
        raise invalid("duration", f"duration must be a number, got {duration!r}")
    duration = float(duration)
    if not math.isfinite(duration) or duration < MIN_DURATION_S:
        raise invalid(
            "duration",
            f"duration must be >= {MIN_DURATION_S:g} s (one crank turn at 1 Hz), got {duration}",
        )
    if friction not in FRICTION_MODES:
        raise invalid("friction", f"friction must be one of {FRICTION_MODES}, got {friction!r}")
    report_progress = progress_fn(progress, "Fig. 9 sweep", "runs")
    overrides = paper_overrides(params)
    out = output_dir(out_dir)

    files: dict[str, Path] = {}

    loop = analysis.foot_loop()
    for k, v in figures.fig4(out, loop).items():
        files[f"fig4_{k}"] = v

    run = simulate(FIG_EI, FIG_FREQ_HZ, duration=duration, friction=friction, **overrides)
    win = analysis.window_mask(run.t, run.window_start, run.window_end)
    series = figures.pad_series(run, win, figures.stride(run))
    for k, v in figures.pad_figure(out, run, series, "theta_t").items():
        files[f"fig6_{k}"] = v
    for k, v in figures.pad_figure(out, run, series, "theta_ct").items():
        files[f"fig7_{k}"] = v
    for k, v in figures.fig8(out, run).items():
        files[f"fig8_{k}"] = v

    sweep_rows = numbers.sweep(duration, friction, overrides, report_progress)
    note = overrides_note(run.params)
    for k, v in figures.fig9(out, sweep_rows, friction, duration, note).items():
        files[f"fig9_{k}"] = v

    fig_numbers = numbers.fig_run_numbers(run)
    sweep_numbers = numbers.sweep_numbers(sweep_rows)
    extents = loop.extents()
    peak = loop.peak_speed_per_hz()
    verdict_rows = verdicts(fig_numbers, sweep_numbers, sweep_rows, extents)
    files["report_md"] = out / "report.md"
    text = render_report(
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
        verdict_rows,
    )
    files["report_md"].write_text(text, encoding="utf-8")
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
            "verdicts": [v.to_dict() for v in verdict_rows.values()],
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
