"""The 95 % intervals of the results (``waterrunner.stats``): the Wilson interval against
published values and an independent solution of its quadratic; the bootstrap interval of a
pooled ratio: deterministic, exact in a degenerate case, containing its estimate, shrinking
with n and covering a known mean about 95 % of the time; the table cells; and the intervals in
the baselines' summary."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest

from waterrunner import stats
from waterrunner.stats import Z95, bootstrap_ratio, rate_cell, value_cell, wilson


def test_docstring_example():
    result = doctest.testmod(stats)
    assert result.attempted > 0 and result.failed == 0


def test_z_is_the_normal_quantile_of_0_975():
    # Φ(z) = (1 + erf(z / √2)) / 2
    assert (1 + math.erf(Z95 / math.sqrt(2))) / 2 == pytest.approx(0.975, abs=1e-15)


@pytest.mark.parametrize(
    ("k", "n", "lo", "hi"),
    [
        # Newcombe (1998), Statistics in Medicine 17:857, Table I, method 3 (the score interval)
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0000, 0.1611),
        (1, 29, 0.0061, 0.1718),
        # z² / (n + z²) at the ends
        (0, 10, 0.0, 0.2775),
        (10, 10, 0.7225, 1.0),
        (5, 10, 0.2366, 0.7634),
        (81, 100, 0.7222, 0.8749),
    ],
)
def test_wilson_against_published_values(k, n, lo, hi):
    got = wilson(k, n)
    assert got == pytest.approx((lo, hi), abs=5e-5)


@pytest.mark.parametrize(("k", "n"), [(1, 10), (5, 10), (81, 100), (63, 64), (1, 3)])
def test_wilson_solves_the_score_equation(k, n):
    # The interval's ends are the p with (k/n - p)² = z² p (1 - p) / n: a quadratic in p.
    p, z2 = k / n, Z95 * Z95
    roots = sorted(np.roots([1 + z2 / n, -(2 * p + z2 / n), p * p]).real)
    assert wilson(k, n) == pytest.approx(tuple(roots), rel=1e-12)


def test_wilson_ends_and_no_data():
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == 1.0
    assert wilson(0, 10)[1] == pytest.approx(Z95**2 / (10 + Z95**2), rel=1e-12)
    assert wilson(0, 0) == (0.0, 1.0)
    lo, hi = wilson(32, 64)
    assert lo < 0.5 < hi and 0.5 - lo == pytest.approx(hi - 0.5, rel=1e-12)  # symmetric at 1/2
    assert wilson(320, 640)[1] - wilson(320, 640)[0] < hi - lo  # more data, narrower
    for bad in ((-1, 10), (11, 10), (0, -1)):
        with pytest.raises(ValueError):
            wilson(*bad)
    with pytest.raises(ValueError):
        wilson(1, 2, z=0.0)


def test_bootstrap_is_deterministic_and_contains_its_estimate():
    rng = np.random.default_rng(5)
    energy, distance = rng.gamma(2.0, 3.0, 64), rng.uniform(0.1, 4.0, 64)
    a = bootstrap_ratio(energy, distance)
    assert a == bootstrap_ratio(energy, distance)  # the same data, the same interval
    assert a == bootstrap_ratio(list(energy), list(distance))
    assert a != bootstrap_ratio(energy, distance, seed=1)
    lo, hi = a
    assert lo < energy.sum() / distance.sum() < hi
    narrow = bootstrap_ratio(energy, distance, confidence=0.5)
    assert lo < narrow[0] < narrow[1] < hi


def test_bootstrap_pinned_value():
    # The mean of 1, 2, ..., 10 (5.5; its t interval is 3.33-7.67): the fixed seed's 2000
    # resamples put the 2.5 % and 97.5 % quantiles at the means 3.9 and 7.3 (sums 39 and 73,
    # exact in floating point), on every machine.
    x = [float(i) for i in range(1, 11)]
    lo, hi = bootstrap_ratio(x, [1.0] * 10)
    assert (10 * lo, 10 * hi) == (39.0, 73.0)
    assert bootstrap_ratio(x, [1.0] * 10, seed=0) == (3.7, 7.3)  # another seed, other draws


def test_bootstrap_degenerate_cases_are_exact():
    # Energy proportional to distance: every resample has the same ratio.
    assert bootstrap_ratio([2.5] * 7, [1.0] * 7) == (2.5, 2.5)
    assert bootstrap_ratio([3.0], [2.0]) == (1.5, 1.5)  # one episode
    assert all(math.isnan(v) for v in bootstrap_ratio([], []))
    # An episode that went nowhere: resamples of only it have ratio inf
    lo, hi = bootstrap_ratio([1.0, 1.0], [0.0, 1.0])
    assert lo == 1.0 and hi == math.inf
    with pytest.raises(ValueError):
        bootstrap_ratio([1.0, 2.0], [1.0])
    with pytest.raises(ValueError):
        bootstrap_ratio([1.0], [1.0], confidence=1.0)


def test_bootstrap_shrinks_with_n():
    rng = np.random.default_rng(0)
    widths = []
    for n in (16, 64, 256):
        e, d = rng.gamma(2.0, 3.0, n), rng.uniform(0.5, 2.0, n)
        lo, hi = bootstrap_ratio(e, d)
        widths.append(hi - lo)
    assert widths[0] > widths[1] > widths[2]
    assert widths[0] / widths[2] == pytest.approx(4.0, rel=0.35)  # ~ 1 / √n


def test_bootstrap_covers_a_known_mean_about_95_percent_of_the_time():
    # Exponential data of mean 2 (skewed, as episode energies are), 400 samples of 64.
    rng = np.random.default_rng(1)
    covered = 0
    trials = 400
    for _ in range(trials):
        x = rng.exponential(2.0, 64)
        lo, hi = bootstrap_ratio(x, np.ones_like(x), resamples=1000)
        covered += lo <= 2.0 <= hi
    # The percentile bootstrap undercovers a little on skewed data at this n (~93 %).
    assert 0.89 <= covered / trials <= 0.98, covered


def test_cells():
    assert rate_cell(1.0, (0.9434, 1.0)) == "100 (94–100)"
    assert rate_cell(0.2, [0.12, 0.32], "%") == "20 % (12–32)"
    assert rate_cell(0.5, None) == "50" and rate_cell(math.nan, (0.0, 1.0)) == "–"
    assert value_cell(7.53, (7.1, 8.04), ".1f") == "7.5 (7.1–8.0)"
    assert value_cell(7.53, (7.1, None), ".2f") == "7.53 (7.10–∞)"  # JSON's None is inf
    assert value_cell(7.53, (None, None), ".2f") == "7.53"
    assert value_cell(math.inf, (1.0, 2.0), ".1f") == value_cell(None, None, ".1f") == "–"


def test_the_baselines_summary_carries_both_intervals():
    from waterrunner.baselines import G, evaluate

    r = evaluate("trot@9", episodes=6, terrain="mixed", seed=3, max_episode_steps=60)
    s = r.summary()
    assert s["success_ci"] == list(wilson(s["counts"]["success"], 6))
    lo, hi = bootstrap_ratio(r.energy, np.maximum(r.distance, 0.0))
    assert s["cot_ci"] == [lo / (r.mass * G), hi / (r.mass * G)]
    assert s["cot_ci"][0] <= s["cot"] <= s["cot_ci"][1]
    assert r.to_dict(episodes=False) == r.to_dict(episodes=False)  # cached: the same
    d = r.to_dict(episodes=False)
    assert d["success_ci"] == s["success_ci"] and d["cot_ci"] == s["cot_ci"]
