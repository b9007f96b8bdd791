"""The ground reproduction's ``report.md``: the numbers of :mod:`waterrunner.paper.ground.numbers`
in the prose of ``paper/templates/ground.md``, and the verdict of each row of its table
(:func:`verdicts`, by the rules of :mod:`waterrunner.paper.verdict`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from waterrunner.paper import verdict
from waterrunner.paper._common import PAPER_NAMED_EI, sci
from waterrunner.paper._template import Template
from waterrunner.paper.ground.constants import (
    EI_BASE,
    FIG_EI,
    LOW_EI,
    MODEL_LOOP,
    PAD_EVERY_DEG,
    PAPER_STEADY_STATE_S,
    PAPER_Y_HARMONIC,
    SWEEP_FREQS_HZ,
    SWEEP_THICKNESS_RATIOS,
    TREND_FREQS_HZ,
    sweep_ei_values,
)

__all__ = ["FIGURES", "render_report", "verdicts"]

#: The figures of the report, in order (keys of the files; each has its ``_csv``).
FIGURES = ("fig4_png", "fig6_png", "fig7_png", "fig8_png", "fig9_png")


def _mm(v: float) -> str:
    return f"{v * 1e3:.1f}"


_SPECS = {
    "sci": sci,
    "sci4": lambda v: sci(v, 4),
    "mm": _mm,
    "yn": lambda b: "yes" if b else "no",
}


def render_report(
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
    verdicts: dict[str, verdict.Verdict],
) -> str:
    """The text of ``report.md``: ``files`` (name → path), the numbers of the Figs. 6–8 run
    (``fig``) and of the sweep (``sweep``, its ``sweep_rows``), the foot ``loop``'s extents and
    peak speed, the run settings of :func:`~waterrunner.paper.ground.reproduce_ground` and the
    rows' :func:`verdicts`."""
    t = Template("ground", _SPECS)
    values = {
        "verdict_rules": verdict.rules_section(list(verdicts.values())),
        "v": {k: v.cell for k, v in verdicts.items()},
        "friction": friction,
        "dt": dt,
        "duration": duration,
        "overrides": t(
            "overrides", overrides=", ".join(f"`{k} = {v:g}`" for k, v in overrides.items())
        )
        if overrides
        else t("no_overrides"),
        "paper_contact": [t("paper_contact")] if overrides.get("joint_contact") == 0.0 else [],
        **_statements(t, fig, sweep, sweep_rows, loop, duration, verdicts),
        "figures": [_figure(t, files, key, fig["freq_hz"]) for key in FIGURES],
        **_sweep_tables(t, sweep, sweep_rows, duration),
        **_run(fig, peak_speed_per_hz),
    }
    return t("report", **values)


def _statements(
    t: Template,
    fig: dict[str, Any],
    sweep: dict[str, Any],
    sweep_rows: list[dict[str, Any]],
    loop: dict[str, float],
    duration: float,
    verdicts: dict[str, verdict.Verdict],
) -> dict[str, Any]:
    """The values of the "paper statement | paper value | ours | verdict" table."""
    f = fig["freq_hz"]
    ss = fig["steady_state_time"]
    pairs = fig["pairs"]
    beyond = [r for r in sweep_rows if r["prbm_exceeded_fraction"] > 0.0]
    beyond_ei = sorted({sci(r["ei"]) for r in beyond}, key=float)
    worst = max(sweep_rows, key=lambda r: r["max_abs_theta_t_deg"])

    def trend_row(fr: float) -> str:
        tr = sweep["trend"][f"{fr:g}"]
        return t(
            "row.trend",
            verdict=verdicts[f"trend_{fr:g}"].cell,
            freq=fr,
            distances=", ".join(_mm(v) for v in tr["distance_per_step"]),
            ei_first=tr["ei"][0],
            ei_last=tr["ei"][-1],
            decreases=tr["decreases"],
            pairs=tr["pairs"],
            monotone=tr["monotone_decreasing"],
            spearman_rho=tr["spearman_rho"],
        )

    return {
        "fig_ei": FIG_EI,
        "freq": f,
        "paper_steady_state": PAPER_STEADY_STATE_S,
        "steady_state": t("steady.reached", steady_state_time=ss)
        if ss is not None
        else t("steady.not_reached", duration=duration),
        "harmonic_hz": PAPER_Y_HARMONIC * f,
        "harmonic": PAPER_Y_HARMONIC,
        "y_dominant_hz": fig["y_dominant_frequency_hz"],
        "y_dominant_ratio": fig["y_dominant_frequency_ratio"],
        "window_start": fig["window_start"],
        "window_end": fig["window_end"],
        "y_amplitude_at_f": fig["y_amplitude_at_f"],
        "y_amplitude_at_2f": fig["y_amplitude_at_2f"],
        "trend_rows": [trend_row(fr) for fr in TREND_FREQS_HZ],
        "low_ei": LOW_EI,
        "sweep_low_ei": sweep["low_ei"],
        "sweep_stiff_ei": sweep["stiff_ei"],
        "double_support": "; ".join(
            t("item.double_support", freq=k, **v) for k, v in sweep["double_support"].items()
        ),
        "min_theta_ct_stance_deg": fig["min_theta_ct_stance_deg"],
        "stance_fraction_theta_ct_negative": fig["stance_fraction_theta_ct_negative"],
        "pair_contact": "; ".join(t("item.pair_contact", pair=j, **p) for j, p in enumerate(pairs)),
        "n_beyond": len(beyond),
        "n_sweep": len(sweep_rows),
        "beyond_ei": ", ".join(beyond_ei) if beyond_ei else None,
        "worst_theta_t_deg": worst["max_abs_theta_t_deg"],
        "worst_ei": worst["ei"],
        "worst_freq": worst["freq_hz"],
        "worst_exceeded_fraction": worst["prbm_exceeded_fraction"],
        "fig_max_theta_t_deg": max(p["max_abs_theta_t_deg"] for p in pairs),
        "model_x_min": MODEL_LOOP["x_min"],
        "model_x_max": MODEL_LOOP["x_max"],
        "model_y_min": MODEL_LOOP["y_min"],
        "model_y_max": MODEL_LOOP["y_max"],
        "loop_x_min_mm": loop["x_min"] * 1e3,
        "loop_x_max_mm": loop["x_max"] * 1e3,
        "loop_y_min_mm": loop["y_min"] * 1e3,
        "loop_y_max_mm": loop["y_max"] * 1e3,
    }


def _figure(t: Template, files: dict[str, Path], key: str, freq: float) -> str:
    caption = t(f"caption.{key}", pad_every_deg=PAD_EVERY_DEG, fig_ei=FIG_EI, freq=freq)
    csv = files[key.replace("_png", "_csv")].name
    return t("figure", caption=caption, png=files[key].name, csv=csv)


def _sweep_tables(
    t: Template, sweep: dict[str, Any], sweep_rows: list[dict[str, Any]], duration: float
) -> dict[str, Any]:
    """The values of the Fig. 9 data section: the EI series and the distance per step."""
    series = sweep_ei_values()
    short = [fr for fr in SWEEP_FREQS_HZ if math.floor(duration * fr + 1e-9) + 1 < 6]

    def named_row(named: float) -> str:
        t_ratio, ei = min(series, key=lambda s: abs(math.log(s[1] / named)))
        return t(
            "row.named_ei",
            named=named,
            ei=ei,
            thickness_ratio=t_ratio,
            difference_percent=100 * (ei / named - 1),
        )

    def distance_row(fr: float) -> str:
        cells = [
            _mm(r["distance_per_step"]) + ("" if r["steady_state_time"] is not None else "*")
            for r in sweep_rows
            if r["freq_hz"] == fr
        ]
        return t("row.distance", freq=fr, cells=" | ".join(cells))

    return {
        "thickness_ratios": ", ".join(f"{r:g}" for r in SWEEP_THICKNESS_RATIOS),
        "named_ei_rows": [named_row(named) for named in PAPER_NAMED_EI],
        "t3_ei": EI_BASE * 27,
        "sweep_ei_columns": " | ".join(sci(ei) for _, ei in series),
        "sweep_separator": "|---" * (len(series) + 1) + "|",
        "distance_rows": [distance_row(fr) for fr in SWEEP_FREQS_HZ],
        "settled_runs": sweep["settled_runs"],
        "runs": sweep["runs"],
        "short_runs": [
            t("short_runs", duration=duration, freqs=", ".join(f"{fr:g}" for fr in short))
        ]
        if short
        else [],
    }


def _run(fig: dict[str, Any], peak_speed_per_hz: float) -> dict[str, Any]:
    """The values of the list of the Figs. 6–8 run's other numbers."""
    pairs = fig["pairs"]
    return {
        "distance_per_step": fig["distance_per_step"],
        "mean_speed": fig["mean_speed"],
        "contact_fraction_0": pairs[0]["contact_fraction"],
        "contact_fraction_1": pairs[1]["contact_fraction"],
        "mean_stance_0": pairs[0]["mean_stance_duration_s"],
        "mean_stance_1": pairs[1]["mean_stance_duration_s"],
        "double_support_fraction": fig["double_support_fraction"],
        "flight_fraction": fig["flight_fraction"],
        "y_min": fig["y_min"],
        "y_max": fig["y_max"],
        "max_theta_t_0": pairs[0]["max_abs_theta_t_deg"],
        "max_theta_t_1": pairs[1]["max_abs_theta_t_deg"],
        "peak_speed_per_hz": peak_speed_per_hz,
    }


def verdicts(
    fig: dict[str, Any],
    sweep: dict[str, Any],
    sweep_rows: list[dict[str, Any]],
    loop: dict[str, float],
) -> dict[str, verdict.Verdict]:
    """The verdict of each row of the report's table, by its key, in the table's order: the
    numbers of the Figs. 6–8 run (``fig``), of the sweep (``sweep`` and its ``sweep_rows``) and
    the foot ``loop``'s extents (m)."""
    V = verdict.Verdict
    f = fig["freq_hz"]
    ss = fig["steady_state_time"]
    out = {
        "steady_state": V(
            f"Fig. 8: steady-state time (EI {sci(FIG_EI)}, {f:g} Hz)",
            f"{PAPER_STEADY_STATE_S:g} s",
            "not reached" if ss is None else f"{ss:.2f} s",
            verdict.value(ss, PAPER_STEADY_STATE_S),
            "value",
        ),
        "harmonic": V(
            "Fig. 8: vertical motion locks to 2f",
            f"{PAPER_Y_HARMONIC * f:g} Hz",
            f"{fig['y_dominant_frequency_hz']:.2f} Hz",
            verdict.value(fig["y_dominant_frequency_hz"], PAPER_Y_HARMONIC * f),
            "value",
        ),
    }
    for fr in TREND_FREQS_HZ:
        tr = sweep["trend"][f"{fr:g}"]
        rho = tr["spearman_rho"]
        out[f"trend_{fr:g}"] = V(
            f"Fig. 9: distance per step falls as EI rises ({fr:g} Hz)",
            "monotone decrease",
            f"falls at {tr['decreases']}/{tr['pairs']} steps, ρ = "
            + ("—" if rho is None else f"{rho:+.2f}"),
            verdict.trend([tr["distance_per_step"]]),
            "trend",
        )
    double = sweep["double_support"]
    holds = {k: d["low_ei"] > 0.0 and d["low_ei"] > d["stiff_ei"] for k, d in double.items()}
    at = [k for k, h in holds.items() if h]
    out["double_support"] = V(
        f"Fig. 9: double support at EI {sci(LOW_EI)}, not stiffer",
        "yes (1–7 Hz)",
        (f"at {', '.join(at)} Hz only" if at else "at no frequency")
        + f" ({len(at)}/{len(holds)} f)",
        verdict.cases(holds.values()),
        "cases",
    )
    pairs = fig["pairs"]
    out["theta_ct"] = V(
        f"Fig. 7: θ_ct < 0 in stance (EI {sci(FIG_EI)}, {f:g} Hz)",
        "yes",
        ", ".join(
            "—"
            if p["stance_fraction_theta_ct_negative"] is None
            else f"{p['stance_fraction_theta_ct_negative']:.0%}"
            for p in pairs
        )
        + " of stance (pairs 0, 1)",
        verdict.cases((p["stance_fraction_theta_ct_negative"] or 0.0) > 0.5 for p in pairs),
        "cases",
    )
    within = [r["prbm_exceeded_fraction"] == 0.0 for r in sweep_rows]
    worst = max(r["max_abs_theta_t_deg"] for r in sweep_rows)
    out["prbm"] = V(
        "PRBM valid: |θ_t| ≤ 60° (docs/model.md §3)",
        "≤ 60°",
        f"{sum(within)}/{len(within)} sweep runs (max {worst:.0f}°)",
        verdict.cases(within),
        "cases",
    )
    for axis in ("x", "y"):
        lo, hi = loop[f"{axis}_min"] * 1e3, loop[f"{axis}_max"] * 1e3
        plo, phi = MODEL_LOOP[f"{axis}_min"] * 1e3, MODEL_LOOP[f"{axis}_max"] * 1e3
        out[f"loop_{axis}"] = V(
            f"Fig. 4: foot loop {axis} extent",
            f"{plo:.1f} … {phi:.1f} mm",
            f"{lo:.2f} … {hi:.2f} mm",
            verdict.value((lo, hi), (plo, phi)),
            "value",
        )
    return out
