"""The uncertainty of the results: 95 % intervals of a success rate and of a pooled cost of
transport, and how the reports print them.

- :func:`wilson`: the Wilson score interval of a binomial proportion (successes of n
  episodes). Unlike the normal ("Wald") interval it stays inside [0, 1] and does not collapse
  to a point at 0/n or n/n, where the fixed gaits often sit: 64 of 64 crossings is
  94.3–100 %, not "100 ± 0".
- :func:`bootstrap_ratio`: a percentile bootstrap over episodes of a ratio of sums, here the
  pooled cost of transport ``Σ energy / (m g Σ forward distance)`` of
  :meth:`waterrunner.baselines.BaselineResult.summary`. Why a bootstrap rather than a t
  interval: the pooled COT is a ratio of two sums over the same episodes, not a mean of
  per-episode values (those are unbounded for an episode that barely moved, ``inf`` for one
  that went backwards), so the t interval has no standard error to use without the delta
  method's linearisation, and the episodes' energies and distances are skewed (failures end
  early and short). Resampling whole episodes keeps each energy with its distance and needs no
  distributional assumption. The generator is NumPy's ``default_rng`` with a fixed seed
  (:data:`BOOTSTRAP_SEED`): PCG64 draws the same integer resampling indices on every machine,
  and the statistic is plain sums of the resampled values, so the same episodes give the same
  interval everywhere, bit for bit (the README's committed numbers rely on it). With
  :data:`BOOTSTRAP_RESAMPLES` = 2000 resamples the Monte Carlo error of each end is about 1.5 %
  of the interval's width (a 2.5 % quantile of a normal statistic: √(0.025·0.975/2000) / φ(1.96)
  = 0.06 σ, of a width of 3.92 σ).

Both are computed once per result, in the summary, and printed by :func:`rate_cell` and
:func:`value_cell`.

>>> [round(x, 4) for x in wilson(81, 100)]
[0.7222, 0.8749]
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "BOOTSTRAP_RESAMPLES",
    "BOOTSTRAP_SEED",
    "Z95",
    "bootstrap_ratio",
    "rate_cell",
    "value_cell",
    "wilson",
]

#: The standard normal quantile of 0.975: a two-sided 95 % interval.
Z95 = 1.959963984540054
#: The seed of the bootstrap's generator: fixed, so that an interval is a function of the data.
BOOTSTRAP_SEED = 20240601
#: Resamples of the bootstrap.
BOOTSTRAP_RESAMPLES = 2000


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval ``(lo, hi)`` of the proportion ``successes / n``: the
    proportions p for which ``|successes/n − p| ≤ z √(p (1 − p) / n)``. ``n = 0`` (no data)
    gives ``(0, 1)``; 0 and n successes give exactly 0 and 1 at their end.

    Raises:
        ValueError: ``n < 0``, ``successes`` outside [0, n] or ``z <= 0``.
    """
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"wilson: need 0 <= successes <= n, got {successes} of {n}")
    if not z > 0:
        raise ValueError(f"wilson: z must be > 0, got {z}")
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


def bootstrap_ratio(
    numerator: Sequence[float] | np.ndarray,
    denominator: Sequence[float] | np.ndarray,
    confidence: float = 0.95,
    resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """The percentile bootstrap interval of ``Σ numerator / Σ denominator`` over the items
    (episodes) of the two arrays, resampled together with replacement ``resamples`` times from
    ``default_rng(seed)``: the ``(1 − confidence)/2`` and ``(1 + confidence)/2`` quantiles of
    the resampled ratios, each an actual resampled value (NumPy's ``inverted_cdf``, no
    interpolation). A resample whose denominator sum is not positive has ratio ``inf``; the
    interval is ``(nan, nan)`` without items. With ``denominator`` all ones it is the interval
    of the mean of ``numerator``.

    Raises:
        ValueError: arrays of different lengths, ``confidence`` outside (0, 1) or
            ``resamples < 1``.
    """
    num = np.asarray(numerator, dtype=np.float64)
    den = np.asarray(denominator, dtype=np.float64)
    if num.shape != den.shape or num.ndim != 1:
        raise ValueError(
            f"bootstrap_ratio: need two 1-d arrays of one length, got {num.shape}, {den.shape}"
        )
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"bootstrap_ratio: confidence must be in (0, 1), got {confidence}")
    if resamples < 1:
        raise ValueError(f"bootstrap_ratio: resamples must be >= 1, got {resamples}")
    n = num.size
    if n == 0:
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(resamples, n))
    top = num[idx].sum(axis=1)
    bottom = den[idx].sum(axis=1)
    ratio = np.full(resamples, math.inf)
    positive = bottom > 0
    ratio[positive] = top[positive] / bottom[positive]
    alpha = (1.0 - confidence) / 2.0
    lo, hi = np.quantile(ratio, [alpha, 1.0 - alpha], method="inverted_cdf")
    return float(lo), float(hi)


def _pct(x: float) -> str:
    return f"{100 * x:.0f}"


def rate_cell(rate: float, interval: Sequence[float | None] | None, unit: str = "") -> str:
    """A success rate and its interval in percent: ``"98 (92–100)"``, ``unit="%"``:
    ``"98 % (92–100)"``; ``–`` for a missing rate, no interval when none."""
    if rate is None or not math.isfinite(rate):
        return "–"
    text = f"{_pct(rate)}{' ' + unit if unit else ''}"
    if interval is None or any(v is None or not math.isfinite(v) for v in interval):
        return text
    lo, hi = interval
    return f"{text} ({_pct(lo)}–{_pct(hi)})"  # type: ignore[arg-type]


def value_cell(value: float | None, interval: Sequence[float | None] | None, spec: str) -> str:
    """A value and its interval, each formatted with ``spec``: ``"7.5 (7.1–8.0)"``; ``–`` for
    a missing or infinite value. An infinite end, or None (JSON's ``inf``), is ``∞``; an
    interval without a finite end is left out."""
    if value is None or not math.isfinite(value):
        return "–"
    text = f"{value:{spec}}"
    ends = [math.inf if v is None else float(v) for v in (interval or ())]
    if len(ends) != 2 or not any(math.isfinite(v) for v in ends):
        return text
    shown = [f"{v:{spec}}" if math.isfinite(v) else "∞" for v in ends]
    return f"{text} ({shown[0]}–{shown[1]})"
