"""The analysis helpers behind the paper reports (``waterrunner.analysis``), on known signals."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from waterrunner import analysis
from waterrunner.errors import InvalidParameterError

DATA = Path(__file__).parent / "data"


def test_dominant_frequency_and_harmonics_of_a_two_tone_signal():
    t = np.arange(0.0, 2.0, 1e-3)  # whole periods of 3 and 6 Hz
    y = 0.5 + 0.002 * np.sin(2 * np.pi * 3.0 * t) + 0.010 * np.cos(2 * np.pi * 6.0 * t)
    assert analysis.dominant_frequency(t, y) == pytest.approx(6.0)
    amps = analysis.harmonic_amplitudes(t, y, 3.0, (1, 2))
    assert amps[1] == pytest.approx(0.002, rel=1e-6)
    assert amps[2] == pytest.approx(0.010, rel=1e-6)
    assert analysis.dominant_frequency(t, np.full_like(t, 3.0)) == 0.0


def test_spectrum_rejects_uneven_sampling():
    t = np.array([0.0, 0.1, 0.3, 0.4, 0.5])
    with pytest.raises(InvalidParameterError):
        analysis.dominant_frequency(t, np.sin(t))


def test_stance_intervals_and_window_mask():
    t = np.arange(10) * 0.1
    contact = np.array([1, 1, 0, 0, 1, 0, 0, 1, 1, 1], dtype=bool)
    spans = analysis.stance_intervals(t, contact)
    np.testing.assert_allclose(spans, [(0.0, 0.1), (0.4, 0.4), (0.7, 0.9)])
    assert analysis.window_mask(t, 0.3, 0.6).nonzero()[0].tolist() == [3, 4, 5, 6]


def test_trend_measures():
    assert analysis.count_decreases([5, 4, 4, 1]) == (2, 3)
    assert analysis.is_monotone_decreasing([3.0, 2.0, 1.0])
    assert not analysis.is_monotone_decreasing([3.0, 3.0, 1.0])
    assert analysis.spearman_rho([1, 2, 3, 4], [9, 7, 5, 1]) == pytest.approx(-1.0)
    assert analysis.spearman_rho([1, 2, 3, 4], [1, 3, 2, 4]) == pytest.approx(0.8)
    assert math.isnan(analysis.spearman_rho([1, 2, 3], [2, 2, 2]))


def test_foot_loop_matches_the_reference_table():
    table = np.genfromtxt(DATA / "foot_trajectory.csv", delimiter=",", skip_header=1)
    loop = analysis.foot_loop(n=len(table))  # every 10 degrees of crank progress, 0 ... 360
    np.testing.assert_allclose(-np.degrees(loop.crank_angle), table[:, 0], atol=1e-9)
    np.testing.assert_allclose(loop.p * 1e3, table[:, 2:4], atol=1e-3)
    np.testing.assert_allclose(np.degrees(loop.phi), table[:, 5], atol=1e-3)
    dense = analysis.foot_loop().extents()
    assert dense["x_min"] <= table[:, 2].min() * 1e-3 + 1e-9
    assert dense["y_max"] >= table[:, 3].max() * 1e-3 - 1e-9
    assert analysis.foot_loop().peak_speed_per_hz() == pytest.approx(0.34, abs=0.01)
