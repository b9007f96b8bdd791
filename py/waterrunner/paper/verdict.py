"""Verdicts: whether each row of a paper report reproduces the paper's statement.

Every row of a report's "paper statement | paper value | ours" table gets one of
:data:`VERDICTS` (``reproduced``, ``partly``, ``not``) by one of the rules of :data:`RULES`,
whose text each report writes once at its top; the row names its rule beside its verdict. The
functions below are the rules; :class:`Verdict` is one row's outcome, kept in the manifests,
printed by ``waterrunner paper`` and written to ``verdicts.md`` by
:func:`waterrunner.paper.report.reproduce_all`.

The rules are deliberately plain: a number off by a factor of 3 is ``not``, a trend that holds
only roughly is ``partly``, a statement that holds at some of the frequencies a row lists is
``partly``. Light (no matplotlib).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from waterrunner.analysis import spearman_rho

__all__ = [
    "NOT",
    "PARTLY",
    "PARTLY_FACTOR",
    "REPRODUCED",
    "RULES",
    "SPECTRUM_MATCH",
    "TREND_RHO",
    "VALUE_TOLERANCE",
    "VERDICTS",
    "Verdict",
    "cases",
    "in_range",
    "rules_section",
    "spectrum",
    "summary",
    "table",
    "trend",
    "value",
]

REPRODUCED, PARTLY, NOT = "reproduced", "partly", "not"
#: The verdicts, best first.
VERDICTS = (REPRODUCED, PARTLY, NOT)

#: ``value``: the relative difference within which a number is reproduced.
VALUE_TOLERANCE = 0.10
#: ``value`` and ``range``: the factor within which a number is partly reproduced.
PARTLY_FACTOR = 2.0
#: ``trend``: a sweep that does not fall at every step but has Spearman ρ at or below this
#: falls overall (partly).
TREND_RHO = -0.5
#: ``spectrum``: the distance in the complex plane within which a multiplier matches.
SPECTRUM_MATCH = 0.1

#: Rule name → how it decides (the text each report writes once at its top).
RULES: dict[str, str] = {
    "value": (
        f"a number against the paper's: reproduced within ±{VALUE_TOLERANCE:.0%} of it, "
        f"partly within a factor of {PARTLY_FACTOR:g} (same sign), not beyond; for a range "
        "(two ends) the worse end decides"
    ),
    "range": (
        "a number against a range the paper gives: reproduced inside it, partly outside but "
        f"within a factor of {PARTLY_FACTOR:g} of its nearer end, not beyond"
    ),
    "trend": (
        "the paper's trend along the EI sweep: reproduced if ours never goes the other way "
        "at any step (ties allowed) and moves at some, partly if it only moves that way "
        f"overall (Spearman ρ ≤ {TREND_RHO:g} for a fall), not otherwise; for several "
        "frequencies the worst decides"
    ),
    "cases": (
        "a yes/no statement, checked in each case the row lists (each frequency, pad pair, "
        "run, axis, or the one case): reproduced if it holds in every case, partly if in "
        "some, not if in none"
    ),
    "spectrum": (
        "the Floquet multipliers: each of the paper's matched to a distinct one of ours "
        f"within {SPECTRUM_MATCH:g} in the complex plane: reproduced if all match, partly "
        "if at least half, not otherwise"
    ),
}


@dataclass(frozen=True)
class Verdict:
    """One row's outcome: the quantity, the paper's and our value in short, the verdict and
    the rule (a key of :data:`RULES`) that gave it."""

    quantity: str
    paper: str
    ours: str
    verdict: str
    rule: str

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")
        if self.rule not in RULES:
            raise ValueError(f"rule must be one of {tuple(RULES)}, got {self.rule!r}")

    @property
    def cell(self) -> str:
        """The report's verdict cell: ``not (value)``."""
        return f"{self.verdict} ({self.rule})"

    def to_dict(self) -> dict[str, str]:
        return asdict(self)


def _worst(verdicts: Iterable[str]) -> str:
    return max(verdicts, key=VERDICTS.index, default=NOT)


def _finite(v: float | None) -> bool:
    return v is not None and math.isfinite(v)


def _value(ours: float | None, paper: float) -> str:
    if not _finite(ours):
        return NOT
    assert ours is not None
    if paper == 0.0:
        return REPRODUCED if ours == 0.0 else NOT
    if abs(ours - paper) <= VALUE_TOLERANCE * abs(paper):
        return REPRODUCED
    if 1.0 / PARTLY_FACTOR <= ours / paper <= PARTLY_FACTOR:
        return PARTLY
    return NOT


def value(ours: float | None | Sequence[float | None], paper: float | Sequence[float]) -> str:
    """The ``value`` rule: ``ours`` against ``paper``, numbers or the two ends of a range each
    (the worse end decides); None or non-finite is ``not``."""
    o = list(ours) if isinstance(ours, (list, tuple)) else [ours]
    p = list(paper) if isinstance(paper, (list, tuple)) else [paper]
    if len(o) != len(p):
        raise ValueError(f"value: {len(o)} values of ours against {len(p)} of the paper's")
    return _worst(_value(a, b) for a, b in zip(o, p, strict=True))


def in_range(ours: float | None, lo: float, hi: float) -> str:
    """The ``range`` rule: ``ours`` against [``lo``, ``hi``] (both > 0)."""
    if not (0.0 < lo <= hi):
        raise ValueError(f"in_range: need 0 < lo <= hi, got {lo}, {hi}")
    if not _finite(ours):
        return NOT
    assert ours is not None
    if lo <= ours <= hi:
        return REPRODUCED
    if lo / PARTLY_FACTOR <= ours <= hi * PARTLY_FACTOR:
        return PARTLY
    return NOT


def trend(series: Sequence[Sequence[float]], falls: bool = True) -> str:
    """The ``trend`` rule on each series (values in the order of rising EI; the paper says
    they fall, or rise with ``falls=False``): the worst of them."""
    out = []
    for values in series:
        v = np.asarray(values, dtype=float)
        if v.size < 2 or not np.isfinite(v).all():
            out.append(NOT)
            continue
        d = np.diff(v) if falls else -np.diff(v)
        rho = spearman_rho(np.arange(v.size), v if falls else -v)
        if (d <= 0.0).all() and (d < 0.0).any():
            out.append(REPRODUCED)
        elif math.isfinite(rho) and rho <= TREND_RHO:
            out.append(PARTLY)
        else:
            out.append(NOT)
    return _worst(out)


def cases(holds: Iterable[bool]) -> str:
    """The ``cases`` rule: whether the statement holds in each case."""
    h = [bool(x) for x in holds]
    if not h:
        raise ValueError("cases: need at least one case")
    if all(h):
        return REPRODUCED
    return PARTLY if any(h) else NOT


def spectrum(ours: Sequence[complex], paper: Sequence[complex]) -> tuple[str, int]:
    """The ``spectrum`` rule and how many of ``paper``'s multipliers matched: each is paired,
    closest pairs first, with a distinct one of ``ours`` within :data:`SPECTRUM_MATCH`."""
    if len(paper) == 0:
        raise ValueError("spectrum: the paper's multipliers are empty")
    pairs = sorted(
        (abs(complex(o) - complex(p)), i, j)
        for i, p in enumerate(paper)
        for j, o in enumerate(ours)
        if np.isfinite(complex(o))
    )
    used_p: set[int] = set()
    used_o: set[int] = set()
    for dist, i, j in pairs:
        if dist > SPECTRUM_MATCH:
            break
        if i not in used_p and j not in used_o:
            used_p.add(i)
            used_o.add(j)
    matched = len(used_p)
    if matched == len(paper):
        return REPRODUCED, matched
    return (PARTLY if 2 * matched >= len(paper) else NOT), matched


def summary(verdicts: Iterable[Verdict]) -> str:
    """``"5 reproduced, 3 partly, 2 not"``."""
    found = [v.verdict for v in verdicts]
    return ", ".join(f"{found.count(k)} {k}" for k in VERDICTS)


def rules_section(verdicts: Sequence[Verdict]) -> list[str]:
    """The lines a report opens its verdicts with: the count, then each rule its rows use,
    once, in the order of :data:`RULES`."""
    used = {v.rule for v in verdicts}
    lines = [
        f"**Verdicts** ({summary(verdicts)}): the last column says whether each row "
        "reproduces the paper, by the rule named beside it:",
        "",
    ]
    lines += [f"- *{name}*: {text}." for name, text in RULES.items() if name in used]
    return lines


def table(rows: Sequence[tuple[str, Verdict]], markdown: bool = False) -> str:
    """The verdicts of ``(part, verdict)`` rows: a markdown table, or plain text with one
    line per row (part, quantity, paper, ours, verdict) in aligned columns."""
    head = ("part", "quantity", "paper", "ours", "verdict")
    body = [(part, v.quantity, v.paper, v.ours, v.cell) for part, v in rows]
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in body]
        return "\n".join(lines)
    widths = [max(len(r[k]) for r in [head, *body]) for k in range(len(head))]
    return "\n".join(
        "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
        for r in [head, *body]
    )
