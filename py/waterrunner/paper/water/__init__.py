"""Water locomotion and the footpad optimisation (Figs. 10, 11) and a report comparing them.

:func:`reproduce_water` runs the footpad study (:func:`waterrunner.optimize.footpad_cost`), the
planar robot on water (:func:`waterrunner.planar.simulate` with ``terrain="water"``) and the
minimum-running-frequency search (:func:`waterrunner.water.min_running_frequency`), and writes,
into one folder:

============================== ============================================================
file                           content
============================== ============================================================
``fig10_lift_reduction``       lift reduction 100 (1 − l_d/l0) vs EI (log axis) at 7 … 11 Hz
``fig11_cost``                 Ψ vs EI for weights (w_w, w_g) = (1, 1), (1, 2), (2, 1), and
                               its two terms
``ground_distance_per_step``   (CSV only) the ground term's distance per step, EI × 1 … 7 Hz
``water_pressure``             (CSV only) peak pad pressure D per water frequency
``water_min_frequency``        minimum running frequency on water and the 9 Hz run vs EI
``water_stay_up``              (CSV only) the sink / stay-up check at 3 and 11 Hz
``report.md``                  "paper statement | paper value | ours" tables, figures embedded
``manifest.json``              the returned manifest
============================== ============================================================

The EI grid is log-spaced from 2.83e-5 to 6.11e-3 N m² plus the values the paper names. The
study's decisions (:mod:`waterrunner.optimize`): the pressure of a frequency is measured with a
rigid pad (1 N m²), ground runs last 6 s and water runs 2 s, the ground runs use the paper's
tip-only contact (``joint_contact = 0``). The paper's values are constants
(:mod:`~waterrunner.paper.water.constants`); every "ours" number is computed
(:mod:`~waterrunner.paper.water.numbers`); :mod:`~waterrunner.paper.water.figures` draws and
:mod:`~waterrunner.paper.water.report` writes the report from ``paper/templates/water.md``.

>>> import tempfile
>>> with tempfile.TemporaryDirectory() as d:
...     manifest = reproduce_water(d, ei_count=3, ground_duration=1.5, water_duration=1.0)
>>> sorted(manifest["files"])[:3]
['fig10_csv', 'fig10_png', 'fig11_csv']
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

from waterrunner import water
from waterrunner._progress import ProgressFn, progress_fn
from waterrunner.optimize import GROUND_DURATION_S, GROUND_FREQS_HZ, WATER_FREQS_HZ, footpad_cost
from waterrunner.paper._common import (
    PAPER_GROUND_PARAMS,
    PAPER_OPTIMUM_EI,
    invalid,
    output_dir,
    overrides_note,
    paper_overrides,
    write_manifest,
)
from waterrunner.paper.water import figures, numbers
from waterrunner.paper.water.constants import (
    DEFAULT_EI_COUNT,
    EI_RANGE,
    LIFT_FREQ_HZ,
    LONG_STAY_UP_DURATION_S,
    MIN_GROUND_DURATION_S,
    PAPER_FULL_REDUCTION_EI,
    PAPER_NO_REDUCTION_EI,
    PAPER_RUNNING_FREQS_HZ,
    ROBOT_EI,
    STAY_UP_FREQS_HZ,
    WEIGHTINGS,
    weight_key,
)
from waterrunner.paper.water.numbers import ei_grid
from waterrunner.paper.water.report import render_report, verdicts
from waterrunner.planar import FRICTION_MODES

__all__ = [
    "DEFAULT_EI_COUNT",
    "EI_RANGE",
    "LIFT_FREQ_HZ",
    "PAPER_FULL_REDUCTION_EI",
    "PAPER_NO_REDUCTION_EI",
    "PAPER_RUNNING_FREQS_HZ",
    "STAY_UP_FREQS_HZ",
    "WEIGHTINGS",
    "ei_grid",
    "reproduce_water",
]


def reproduce_water(
    out_dir: str | os.PathLike[str],
    *,
    ei_count: int = DEFAULT_EI_COUNT,
    ground_duration: float = GROUND_DURATION_S,
    water_duration: float = water.WATER_DURATION_S,
    friction: str = "regularized",
    params: dict[str, float] | None = None,
    progress: bool | ProgressFn | None = None,
) -> dict[str, Any]:
    """Write Figs. 10 and 11 (PNG + CSV), the water-run figure, ``report.md`` and
    ``manifest.json``.

    Args:
        out_dir: Folder to write into (created if missing; existing files are overwritten).
        ei_count: Log-spaced EI values over :data:`EI_RANGE` (>= 2); the paper's named EIs are
            merged in.
        ground_duration: Simulated time of each ground run of Ψ (s), default 6.
        water_duration: Simulated time of each pressure run (s), default 2.
        friction: Ground friction law (``"regularized"`` or ``"paper"``).
        params: Parameter overrides for every run, on top of the paper's tip-only ground
            contact (``joint_contact = 0``); ``ei`` is set by the study.
        progress: ``True`` for a progress bar on stderr (the Ψ sweep, then one step per EI
            of the water runs), or a callable ``progress(done, total, label)``;
            ``None``/``False`` for silence (see :mod:`waterrunner._progress`).

    Returns:
        A JSON-serialisable manifest: ``out_dir``, ``files`` (name → path), ``verdicts``
        (each row of the report's table; :mod:`waterrunner.paper.verdict`), ``numbers`` (the
        report's computed values), ``timings`` (s) and the run settings.

    Raises:
        InvalidParameterError: for a bad argument or an ``out_dir`` that is an existing file.
        SimulationDivergedError: if a run diverges.
    """
    t_start = time.perf_counter()
    eis = ei_grid(ei_count)
    ground_duration = water._number("ground_duration", ground_duration, minimum=0.0)
    if ground_duration < MIN_GROUND_DURATION_S:
        raise invalid(
            "ground_duration",
            f"ground_duration must be >= {MIN_GROUND_DURATION_S:g} s (one crank turn at 1 Hz), "
            f"got {ground_duration:g}",
        )
    water_duration = water._number("water_duration", water_duration, minimum=0.0, strict=True)
    if friction not in FRICTION_MODES:
        raise invalid("friction", f"friction must be one of {FRICTION_MODES}, got {friction!r}")
    report = progress_fn(progress, "paper water", "steps")
    overrides = paper_overrides(params)
    out = output_dir(out_dir)
    total = 2 + len(eis)
    timings: dict[str, float] = {}

    if report is not None:
        report(
            0,
            total,
            f"Ψ sweep: {len(eis)} EI × {len(GROUND_FREQS_HZ)} ground f × {ground_duration:g} s "
            f"+ {len(WATER_FREQS_HZ)} water f × {water_duration:g} s (one parallel batch) ...",
        )
    t0 = time.perf_counter()
    cost = footpad_cost(
        eis,
        WEIGHTINGS[0],
        ground_duration=ground_duration,
        water_duration=water_duration,
        friction=friction,
        **overrides,
    )
    timings["footpad_cost"] = time.perf_counter() - t0
    if report is not None:
        report(1, total, f"Ψ sweep done in {timings['footpad_cost']:.1f} s")

    t0 = time.perf_counter()
    water_rows = numbers.water_runs(cost.ei, overrides, report, 1, total)
    stay_up = numbers.stay_up_runs(overrides)
    long_f_min = water.min_running_frequency(
        ROBOT_EI, duration=LONG_STAY_UP_DURATION_S, **overrides
    )
    timings["water_runs"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    note = overrides_note(cost.params)
    # water runs never touch the ground: its contact model is no news on the water figures
    water_note = overrides_note(
        {k: v for k, v in cost.params.items() if k not in PAPER_GROUND_PARAMS}
    )
    files: dict[str, Path] = {}
    curve_ei, curves = numbers.fig10_curves(cost)
    raw_ratio = numbers.unclipped_length_ratio(cost)
    fig10 = figures.fig10(out, cost, curve_ei, curves, raw_ratio, water_note)
    files["fig10_png"], files["fig10_csv"] = fig10["png"], fig10["csv"]
    fig11 = figures.fig11(out, cost, note)
    files["fig11_png"], files["fig11_csv"] = fig11["png"], fig11["csv"]
    files["ground_csv"] = figures.ground_csv(out, cost)
    files["pressure_csv"] = figures.pressure_csv(out, cost)
    fig_w = figures.fig_water(out, water_rows, cost, water_note)
    files["water_min_frequency_png"], files["water_min_frequency_csv"] = fig_w["png"], fig_w["csv"]
    files["stay_up_csv"] = figures.stay_up_csv(out, stay_up)
    quoted = numbers.report_numbers(cost, curve_ei, curves, raw_ratio, water_rows, stay_up)
    quoted["robot"]["long_duration"] = LONG_STAY_UP_DURATION_S
    quoted["robot"]["min_running_frequency_long_hz"] = long_f_min
    settings = {
        "ei_count": ei_count,
        "ground_duration": cost.ground_duration,
        "water_duration": cost.water_duration,
        "pressure_ei": cost.pressure_ei,
        "friction": friction,
        "params": overrides,
        "ground_freqs_hz": cost.ground_freqs_hz,
        "water_freqs_hz": cost.water_freqs_hz,
        "stay_up_duration": water.MIN_FREQ_DURATION_S,
    }
    files["report_md"] = out / "report.md"
    verdict_rows = verdicts(quoted, curves)
    text = render_report(files, cost, quoted, settings, verdict_rows)
    files["report_md"].write_text(text, encoding="utf-8")
    timings["figures_and_report"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - t_start
    if report is not None:
        report(total, total, "stay-up checks, figures and report")

    files["manifest_json"] = out / "manifest.json"
    return write_manifest(
        files["manifest_json"],
        {
            "figure": "water",
            "out_dir": out.resolve(),
            **settings,
            "files": {k: v.resolve() for k, v in files.items()},
            "verdicts": [v.to_dict() for v in verdict_rows.values()],
            "numbers": {
                **quoted,
                "psi": {weight_key(w): cost.psi_for(w) for w in WEIGHTINGS},
                "water_term": cost.water_term,
                "ground_term": cost.ground_term,
                "paper": {
                    "optimum_ei": list(PAPER_OPTIMUM_EI),
                    "full_reduction_below_ei": PAPER_FULL_REDUCTION_EI,
                    "no_reduction_above_ei": PAPER_NO_REDUCTION_EI,
                    "running_freqs_hz": list(PAPER_RUNNING_FREQS_HZ),
                },
            },
            "timings": timings,
        },
    )
