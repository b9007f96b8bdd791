"""The water reproduction's ``report.md``: the numbers of
:func:`~waterrunner.paper.water.numbers.report_numbers` in the prose of
``paper/templates/water.md``, and the verdict of each row of its table (:func:`verdicts`, by
the rules of :mod:`waterrunner.paper.verdict`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from waterrunner import water
from waterrunner.optimize import FootpadCost
from waterrunner.paper import verdict
from waterrunner.paper._common import PAPER_NAMED_EI, PAPER_OPTIMUM_EI, sci
from waterrunner.paper._template import Template
from waterrunner.paper.water.constants import (
    FIG10_CURVE_POINTS,
    FLAT_FRACTION,
    LIFT_FREQ_HZ,
    NEAR_ZERO_PERCENT,
    PAPER_FULL_REDUCTION_EI,
    PAPER_NO_REDUCTION_EI,
    PAPER_RUNNING_FREQS_HZ,
    ROBOT_EI,
    WEIGHTINGS,
    weight_key,
    weight_label,
)
from waterrunner.paper.water.numbers import beam

__all__ = ["FIGURES", "FULL_PERCENT", "render_report", "verdicts"]

#: Fig. 10's "100 %" read as above this (%), as its "≈ 0 %" is read as below
#: :data:`~waterrunner.paper.water.constants.NEAR_ZERO_PERCENT`.
FULL_PERCENT = 100.0 - NEAR_ZERO_PERCENT

#: The figures of the report, in order (keys of the files; each has its ``_csv``).
FIGURES = ("fig10_png", "fig11_png", "water_min_frequency_png")


def _pct(v: float) -> str:
    return f"{v:.1f} %" if v >= 0.05 or v == 0.0 else f"{v:.2g} %"


def _hz(v: float | None) -> str:
    return "sinks even at 15 Hz" if v is None else f"{v:.2f} Hz"


_SPECS = {
    "sci": sci,
    "pct": _pct,
    "hz": _hz,
    "yes": lambda b: "yes" if b else "**no**",
    "yn": lambda b: "yes" if b else "no",
}


def render_report(
    files: dict[str, Path],
    cost: FootpadCost,
    numbers: dict[str, Any],
    settings: dict[str, Any],
    verdicts: dict[str, verdict.Verdict],
) -> str:
    """The text of ``report.md``: ``files`` (name → path), the study ``cost``, the report's
    ``numbers``, the run ``settings`` of :func:`~waterrunner.paper.water.reproduce_water` and
    the rows' :func:`verdicts`."""
    t = Template("water", _SPECS)
    values = {
        "verdict_rules": verdict.rules_section(list(verdicts.values())),
        "v": {k: v.cell for k, v in verdicts.items()},
        **_study(t, cost, settings),
        **_statements(t, numbers, verdicts),
        "figures": [_figure(t, files, key) for key in FIGURES],
        **_tables(t, files, cost, numbers),
        "curled_pads": _curled_pads(t, numbers),
    }
    return t("report", **values)


def _study(t: Template, cost: FootpadCost, settings: dict[str, Any]) -> dict[str, Any]:
    """The values of the opening paragraphs: the study's runs and decisions."""
    overrides = settings["params"]
    return {
        "n_ei": cost.ei.size,
        "ei_first": cost.ei[0],
        "ei_last": cost.ei[-1],
        "ei_count": settings["ei_count"],
        "n_ground": cost.ground_freqs_hz.size,
        "n_water": cost.water_freqs_hz.size,
        "ground_duration": cost.ground_duration,
        "water_duration": cost.water_duration,
        "friction": cost.friction,
        "ground_f_lo": cost.ground_freqs_hz[0],
        "ground_f_hi": cost.ground_freqs_hz[-1],
        "water_f_lo": cost.water_freqs_hz[0],
        "water_f_hi": cost.water_freqs_hz[-1],
        "overrides": ", ".join(f"`{k} = {v:g}`" for k, v in overrides.items()) or "none",
        "pressure_ei": cost.pressure_ei,
        "tip_only_contact": t("tip_only_contact") if overrides.get("joint_contact") == 0.0 else "",
        "stay_up_duration": water.MIN_FREQ_DURATION_S,
    }


def _near_min(m: dict[str, Any]) -> dict[str, Any]:
    """A weighting's minimiser (``numbers["minimisers"][key]``) as template values."""
    return {
        "ei": m["ei"],
        "psi": m["psi"],
        "in_paper_range": m["in_paper_range"],
        "near_min_count": m["near_min_count"],
        "near_min_lo": m["near_min_ei"][0],
        "near_min_hi": m["near_min_ei"][1],
    }


def _statements(
    t: Template, numbers: dict[str, Any], verdicts: dict[str, verdict.Verdict]
) -> dict[str, Any]:
    """The values of the "paper statement | paper value | ours | verdict" table."""
    lo, hi = PAPER_OPTIMUM_EI
    plo, phi = PAPER_RUNNING_FREQS_HZ
    fr = numbers["fig10"]
    robot = numbers["robot"]
    smallest = min(v["min_reduction_at_or_below_full_reduction_ei"] for v in fr.values())

    def reductions(key: str) -> str:
        return ", ".join(t("item.reduction", freq=k, reduction=v[key]) for k, v in fr.items())

    def eis_at(key: str) -> str:
        return ", ".join(
            t("item.ei_at", ei=v[key], freq=k) for k, v in fr.items() if v[key] is not None
        )

    def stay_up(r: dict[str, Any]) -> str:
        below = r["freq_hz"] < plo
        expect = t("expect.sinks" if below else "expect.stays_up", paper_f_lo=plo, paper_f_hi=phi)
        got = t("got.sank", **r) if r["sank"] else t("got.stayed_up", **r)
        return t(
            "row.stay_up_statement",
            freq=r["freq_hz"],
            ei=r["ei"],
            expect=expect,
            got=got,
            verdict=verdicts[f"stay_up_{r['freq_hz']:g}"].cell,
        )

    return {
        "minimised_rows": [
            t(
                "row.minimised",
                optimum_lo=lo,
                optimum_hi=hi,
                weights=weight_label(w),
                flat_fraction=FLAT_FRACTION,
                verdict=verdicts[f"minimised_{weight_key(w)}"].cell,
                **_near_min(numbers["minimisers"][weight_key(w)]),
            )
            for w in WEIGHTINGS
        ],
        "no_reduction_ei": PAPER_NO_REDUCTION_EI,
        "near_zero_percent": NEAR_ZERO_PERCENT,
        "at_no_reduction_ei": numbers["fig10_eis"]["no_reduction"],
        "reductions_at_no_reduction_ei": reductions("reduction_at_no_reduction_ei"),
        "largest_reduction": max(
            v["max_reduction_at_or_above_no_reduction_ei"] for v in fr.values()
        ),
        "full_reduction_ei": PAPER_FULL_REDUCTION_EI,
        "full_percent": FULL_PERCENT,
        "at_full_reduction_ei": numbers["fig10_eis"]["full_reduction"],
        "reductions_at_full_reduction_ei": reductions("reduction_at_full_reduction_ei"),
        "smallest_reduction": smallest,
        "see_curled_pads": t("see_curled_pads") if smallest < 100.0 else "",
        "full_reduction_up_to": eis_at("full_reduction_up_to_ei"),
        "near_zero_from": eis_at("near_zero_from_ei"),
        "paper_f_lo": plo,
        "paper_f_hi": phi,
        "robot_ei": robot["ei"],
        "robot_min_freq": robot["min_running_frequency_hz"],
        "long_duration": robot["long_duration"],
        "robot_min_freq_long": robot["min_running_frequency_long_hz"],
        "stay_up_duration": water.MIN_FREQ_DURATION_S,
        "stay_up_statement_rows": [stay_up(r) for r in numbers["stay_up"]],
    }


def _figure(t: Template, files: dict[str, Path], key: str) -> str:
    caption = t(f"caption.{key}", lift_freq=LIFT_FREQ_HZ)
    csv = files[key.replace("_png", "_csv")].name
    return t("figure", caption=caption, png=files[key].name, csv=csv)


def _tables(
    t: Template, files: dict[str, Path], cost: FootpadCost, numbers: dict[str, Any]
) -> dict[str, Any]:
    """The values of the sections after the figures: one table each."""
    lo, hi = PAPER_OPTIMUM_EI
    length, width = beam(cost)
    minimisers = {w: numbers["minimisers"][weight_key(w)] for w in WEIGHTINGS}
    named = [
        r
        for r in numbers["water_runs"]
        if any(math.isclose(r["ei"], e, rel_tol=1e-9) for e in PAPER_NAMED_EI)
    ]
    return {
        "optimum_lo": lo,
        "optimum_hi": hi,
        "flat_fraction": FLAT_FRACTION,
        "minimiser_rows": [
            t(
                "row.minimiser",
                w_w=w[0],
                w_g=w[1],
                psi_at_lo=m["psi_at_paper_range"][0],
                psi_at_hi=m["psi_at_paper_range"][1],
                **_near_min(m),
            )
            for w, m in minimisers.items()
        ],
        "s_max": ", ".join(
            t("item.s_max", freq=k, s_max_mm=v * 1e3) for k, v in numbers["s_max"].items()
        ),
        "ground_csv": files["ground_csv"].name,
        "reduction_rows": [
            t(
                "row.reduction",
                freq=k,
                peak_pressure=v["peak_pressure"],
                at_full_reduction=v["reduction_at_full_reduction_ei"],
                at_no_reduction=v["reduction_at_no_reduction_ei"],
                full_reduction_up_to=v["full_reduction_up_to_ei"],
                near_zero_from=v["near_zero_from_ei"],
            )
            for k, v in numbers["fig10"].items()
        ],
        "fig10_curve_points": FIG10_CURVE_POINTS,
        "pressure_csv": files["pressure_csv"].name,
        "pad_ei": ROBOT_EI,
        "pressure_rows": [
            t("row.pressure", freq=f, peak_pressure=d, q=d * width * length**3 / ROBOT_EI)
            for f, d in zip(cost.water_freqs_hz, cost.peak_pressure, strict=True)
        ],
        "lift_freq": LIFT_FREQ_HZ,
        "named_ei_rows": [
            t(
                "row.named_ei",
                ei=r["ei"],
                min_freq=r["min_running_frequency_hz"],
                lift_to_weight=r["lift_to_weight"],
                sank=t("sank.at", sank_time=r["sank_time"]) if r["sank"] else t("sank.no"),
                peak_pressure=r["peak_pressure"],
                max_abs_theta_t_deg=r["max_abs_theta_t_deg"],
            )
            for r in named
        ],
        "water_min_frequency_csv": files["water_min_frequency_csv"].name,
        "stay_up_rows": [
            t(
                "row.stay_up",
                freq=r["freq_hz"],
                sank=r["sank"],
                sank_time=r["sank_time"],
                lift_to_weight=r["lift_to_weight"],
                peak_pressure=r["peak_pressure"],
            )
            for r in numbers["stay_up"]
        ],
    }


def _curled_pads(t: Template, numbers: dict[str, Any]) -> list[str]:
    """The *Curled pads* section, if a soft pad's clipped reduction fell short of 100 %."""
    fr = numbers["fig10"]
    curled = {k: v for k, v in fr.items() if v["ei_below_full_reduction_short_of_100"]}
    if not curled:
        return []
    q_curled = [q for v in curled.values() for q in v["q_below_full_reduction_short_of_100"]]
    return [
        t(
            "curled_pads",
            q_min=min(q_curled),
            q_max=max(q_curled),
            curled="; ".join(
                t(
                    "item.curled",
                    freq=k,
                    eis=", ".join(sci(e) for e in v["ei_below_full_reduction_short_of_100"]),
                )
                for k, v in curled.items()
            ),
            paper_rule=", ".join(
                t(
                    "item.paper_rule",
                    w_w=w[0],
                    w_g=w[1],
                    ei=numbers["paper_rule_minimisers"][weight_key(w)],
                )
                for w in WEIGHTINGS
            ),
        )
    ]


def verdicts(numbers: dict[str, Any], curves: np.ndarray) -> dict[str, verdict.Verdict]:
    """The verdict of each row of the report's table, by its key, in the table's order: the
    report's ``numbers`` and Fig. 10's smooth ``curves`` (``[water f][rising EI]``, %)."""
    V = verdict.Verdict
    lo, hi = PAPER_OPTIMUM_EI
    plo, phi = PAPER_RUNNING_FREQS_HZ
    out = {}
    for w in WEIGHTINGS:
        m = numbers["minimisers"][weight_key(w)]
        out[f"minimised_{weight_key(w)}"] = V(
            f"Fig. 11: Ψ minimiser, weights ({w[0]:g}, {w[1]:g})",
            f"{sci(lo)} … {sci(hi)}",
            sci(m["ei"]),
            verdict.in_range(m["ei"], lo, hi),
            "range",
        )
    fr = numbers["fig10"]
    largest = {k: v["max_reduction_at_or_above_no_reduction_ei"] for k, v in fr.items()}
    smallest = {k: v["min_reduction_at_or_below_full_reduction_ei"] for k, v in fr.items()}
    out["no_reduction"] = V(
        f"Fig. 10: reduction ≈ 0 % for EI ≥ {sci(PAPER_NO_REDUCTION_EI)}",
        f"< {NEAR_ZERO_PERCENT:g} %",
        f"at most {_pct(max(largest.values()))}",
        verdict.cases(v < NEAR_ZERO_PERCENT for v in largest.values()),
        "cases",
    )
    out["full_reduction"] = V(
        f"Fig. 10: reduction 100 % for EI ≤ {sci(PAPER_FULL_REDUCTION_EI)}",
        f"> {FULL_PERCENT:g} %",
        f"at least {_pct(min(smallest.values()))}",
        verdict.cases(v > FULL_PERCENT for v in smallest.values()),
        "cases",
    )
    rises = sum(bool((np.diff(c) > 0.0).any()) for c in curves)
    out["stiffer"] = V(
        "Fig. 10: stiffer pads lose less lift",
        "reduction falls as EI rises",
        f"never rises at {len(curves) - rises}/{len(curves)} f",
        verdict.trend(list(curves)),
        "trend",
    )
    f_min = numbers["robot"]["min_running_frequency_hz"]
    out["running_freq"] = V(
        "§III-B: running frequencies on water (lowest that stays up)",
        f"{plo:g}–{phi:g} Hz",
        _hz(f_min),
        verdict.in_range(f_min, plo, phi),
        "range",
    )
    for r in numbers["stay_up"]:
        sinks = r["freq_hz"] < plo
        out[f"stay_up_{r['freq_hz']:g}"] = V(
            f"{r['freq_hz']:g} Hz on water, EI {sci(r['ei'])}",
            "sinks" if sinks else "stays up",
            "sank" if r["sank"] else "stayed up",
            verdict.cases([bool(r["sank"]) == sinks]),
            "cases",
        )
    return out
