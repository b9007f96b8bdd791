"""The stability reproduction's ``report.md``: the numbers of
:mod:`waterrunner.paper.stability.numbers` in the prose of ``paper/templates/stability.md``, and
the verdict of each row of its table (:func:`verdicts`, by the rules of
:mod:`waterrunner.paper.verdict`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from waterrunner.paper import verdict
from waterrunner.paper._common import sci
from waterrunner.paper._template import Template
from waterrunner.paper.stability.numbers import (
    inside_unit_circle,
    multipliers,
    predicted_settling_time,
)
from waterrunner.stability import PAPER_CONFIG, StabilityMap

__all__ = ["DEPENDENCE", "FIGURES", "ZERO_MULTIPLIER", "render_report", "verdicts"]

#: "A multiplier ≈ 0" read as one with |λ| below this.
ZERO_MULTIPLIER = 0.01
#: "Stability depends on" an axis read as: the stable fraction changes by at least this along it.
DEPENDENCE = 0.10

#: The figures of the report, in order (keys of the files).
FIGURES = ("fig12_png", "fig13_png", "fig13_by_frequency_png")


def _lam(values: np.ndarray, digits: int = 4) -> str:
    """Multipliers as ``0.4910, 0.0792+0.3017i``: real ones without their (tiny) imaginary part."""
    out = []
    for c in values:
        if abs(c.imag) < 10 ** (-digits):
            out.append(f"{c.real:.{digits}f}")
        else:
            out.append(f"{c.real:.{digits}f}{c.imag:+.{digits}f}i")
    return ", ".join(out)


def _opt(v: float | None, fmt: str = ".2f", unit: str = " s") -> str:
    """``v`` formatted with its unit, or ``—`` for None or a non-finite value."""
    return "—" if v is None or not math.isfinite(v) else f"{v:{fmt}}{unit}"


def _cond(v: float | None) -> str:
    if v is None:
        return "—"
    return "∞" if math.isinf(v) else f"{v:.2g}"


_SPECS = {
    "sci": sci,
    "lam": _lam,
    "cls": lambda c: c.replace("_", " "),
    "yn": lambda b: "yes" if b else "no",
    "cond": _cond,
    "sec": _opt,
    "opt.1e": lambda v: _opt(v, ".1e", ""),
    "opt.2f": lambda v: _opt(v, ".2f", ""),
}


def render_report(
    files: dict[str, Path],
    n: dict[str, Any],
    m: StabilityMap,
    dt: float,
    overrides: dict[str, float],
    verdicts: dict[str, verdict.Verdict],
) -> str:
    """The text of ``report.md``: ``files`` (name → path), the ``numbers`` of the manifest
    (``n``), the map ``m``, the run settings of
    :func:`~waterrunner.paper.stability.reproduce_stability` and the rows' :func:`verdicts`."""
    t = Template("stability", _SPECS)
    jc = n["joint_contact_1"]
    values = {
        "verdict_rules": verdict.rules_section(list(verdicts.values())),
        "v": {k: v.cell for k, v in verdicts.items()},
        "zero_multiplier": ZERO_MULTIPLIER,
        "dependence": DEPENDENCE,
        "dt": dt,
        "overrides": ", ".join(f"`{k} = {v:g}`" for k, v in overrides.items()),
        "paper_contact": [
            t("paper_contact", classification=jc["classification"], max_abs=jc["max_abs"])
        ]
        if overrides.get("joint_contact") == 0.0
        else [],
        **_fig12_statements(n),
        **_fig13_statements(t, n["map"], m),
        "figures": [_figure(t, files, key) for key in FIGURES],
    }
    return t("report", **values)


def _fig12_statements(n: dict[str, Any]) -> dict[str, Any]:
    """The values of the Fig. 12 and settling-time rows: the paper's configuration analysed by
    shooting on z, least squares on z and least squares on the paper's X, beside the paper's
    own values."""
    sh, lz, lx, paper = n["shooting"], n["lstsq_closed"], n["lstsq_paper"], n["paper"]
    period = 1.0 / PAPER_CONFIG["freq_hz"]
    return {
        "paper_ei": PAPER_CONFIG["ei"],
        "paper_freq": PAPER_CONFIG["freq_hz"],
        "paper_k_d": PAPER_CONFIG["k_d"],
        "paper_multipliers": multipliers(paper),
        "shooting_multipliers": multipliers(sh),
        "lstsq_paper_multipliers": multipliers(lx),
        "paper_max_abs": paper["max_abs"],
        "shooting_max_abs": sh["max_abs"],
        "lstsq_closed_max_abs": lz["max_abs"],
        "lstsq_paper_max_abs": lx["max_abs"],
        "inside_unit_circle": inside_unit_circle(sh, lz),
        "classification": sh["classification"],
        "lstsq_paper_rank": lx["rank"],
        "lstsq_paper_condition": lx["condition"],
        "paper_settling_time": paper["settling_time"],
        "measured_settling_time": sh["measured_settling_time"],
        "perturbed_settling_time": sh["perturbed_settling_time"],
        "settling_time": sh["settling_time"],
        "paper_predicted_settling_time": predicted_settling_time(paper["max_abs"], period),
        "residual": sh["residual"],
        "iterations": sh["iterations"],
        "fd_sensitivity": sh["fd_sensitivity"],
    }


def _fig13_statements(t: Template, mp: dict[str, Any], m: StabilityMap) -> dict[str, Any]:
    """The values of the Fig. 13 rows: the designs stable at every frequency, the stable
    fractions along each axis and the classes of the unstable cells."""
    stable_all = mp["stable_all_frequencies"]
    designs = [t("item.design", ei=ei, k_d_mn=k_d * 1e3) for ei, k_d in stable_all]
    by_freq = [
        t("item.freq_fraction", freq=f, fraction=v)
        for f, v in zip(m.freq_hz, mp["stable_fraction_by_freq"], strict=True)
    ]
    classes = mp["unstable_classes"]
    return {
        "freq_min": m.freq_hz.min(),
        "freq_max": m.freq_hz.max(),
        "n_stable_designs": len(stable_all),
        "n_designs": m.ei.size * m.k_d.size,
        "stable_designs": ", ".join(designs) if designs else t("no_designs"),
        "fraction_by_ei": ", ".join(f"{v:.0%}" for v in mp["stable_fraction_by_ei"]),
        "fraction_by_k_d": ", ".join(f"{v:.0%}" for v in mp["stable_fraction_by_k_d"]),
        "fraction_by_freq": ", ".join(by_freq),
        "n_unstable": sum(classes.values()),
        "unstable_classes": ", ".join(
            t("item.class_count", classification=k, count=v) for k, v in classes.items()
        ),
    }


def _figure(t: Template, files: dict[str, Path], key: str) -> str:
    return t("figure", caption=t(f"caption.{key}"), png=files[key].name)


def verdicts(n: dict[str, Any], m: StabilityMap) -> dict[str, verdict.Verdict]:
    """The verdict of each row of the report's table, by its key, in the table's order: the
    ``numbers`` of the manifest (``n``) and the map ``m``."""
    V = verdict.Verdict
    sh, lz, paper = n["shooting"], n["lstsq_closed"], n["paper"]
    ours, theirs = multipliers(sh), multipliers(paper)
    spectrum, matched = verdict.spectrum(list(ours), list(theirs))
    mp = n["map"]
    inside = inside_unit_circle(sh, lz)
    measured = sh["measured_settling_time"]
    measured = None if measured is None or not math.isfinite(measured) else measured
    fractions = {
        name: mp[f"stable_fraction_by_{axis}"]
        for axis, name in (("ei", "EI"), ("k_d", "K_d"), ("freq", "f"))
    }
    varies = {a: max(f) - min(f) >= DEPENDENCE - 1e-12 for a, f in fractions.items()}
    classes = mp["unstable_classes"]
    n_unstable = sum(classes.values())
    chaotic = classes.get("chaotic", 0)
    n_designs = m.ei.size * m.k_d.size
    n_stable = len(mp["stable_all_frequencies"])
    return {
        "multipliers": V(
            "Fig. 12: Floquet multipliers",
            f"{len(theirs)} multipliers",
            f"{matched}/{len(theirs)} matched (shooting on z)",
            spectrum,
            "spectrum",
        ),
        "max_abs": V(
            "Fig. 12: max|λ|",
            f"{paper['max_abs']:.3f}",
            f"{sh['max_abs']:.3f}",
            verdict.value(sh["max_abs"], paper["max_abs"]),
            "value",
        ),
        "inside": V(
            "Fig. 12: every multiplier inside the unit circle",
            "yes",
            "yes" if inside else "no",
            verdict.cases([inside]),
            "cases",
        ),
        "zero": V(
            "Fig. 12: a multiplier ≈ 0",
            "0.003",
            f"min |λ| {np.abs(ours).min():.2g}" if ours.size else "none",
            verdict.cases([bool(ours.size) and float(np.abs(ours).min()) < ZERO_MULTIPLIER]),
            "cases",
        ),
        "settling": V(
            "§IV-B: settling time (2 %, from rest)",
            f"{paper['settling_time']:g} s",
            "none" if measured is None else f"{measured:.2f} s",
            verdict.value(measured, paper["settling_time"]),
            "value",
        ),
        "converges": V(
            "Fig. 12: converges to a limit cycle",
            "yes",
            sh["classification"].replace("_", " "),
            verdict.cases([sh["classification"] == "stable_limit_cycle"]),
            "cases",
        ),
        "stable_region": V(
            "Fig. 13: designs stable at every frequency",
            "a stable region",
            f"{n_stable}/{n_designs} designs",
            verdict.cases([n_stable > 0]),
            "cases",
        ),
        "depends": V(
            "Fig. 13: stability depends on EI, K_d and f",
            "yes",
            "varies with " + (", ".join(a for a, v in varies.items() if v) or "none"),
            verdict.cases(varies.values()),
            "cases",
        ),
        "chaotic": V(
            "§IV-B: unstable cells mostly chaotic, not diverging",
            "yes",
            f"{chaotic}/{n_unstable} chaotic, {classes.get('diverged', 0)} diverged",
            verdict.cases([2 * chaotic > n_unstable and chaotic > classes.get("diverged", 0)]),
            "cases",
        ),
    }
