"""The water studies' Python API: Fig. 10's cantilever (``waterrunner.water``), the planar robot
on water, the minimum running frequency, and the footpad cost Ψ (``waterrunner.optimize``)."""

from __future__ import annotations

import dataclasses
import doctest
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from waterrunner import optimize, water
from waterrunner.errors import InvalidParameterError
from waterrunner.planar import simulate

L = W = 0.04  # the default pad: 40 mm long, 2 r_f = 40 mm wide
ROBOT_EI = 1.22e-3


def pressure_for(q: float, ei: float) -> float:
    """The pressure (Pa) that puts the load number q = w L³/EI, w = pressure × W, on the pad."""
    return q * ei / (W * L**3)


# --------------------------------------------------------------------------------------------
# Fig. 10: the cantilever


@pytest.mark.parametrize(
    ("q", "expected", "tol"),
    [(1.0, 0.991, 0.002), (3.0, 0.922, 0.003), (7.0, 0.630, 0.005), (10.0, 0.355, 0.005)]
    + [(14.33, 0.0, 0.01)],
)
def test_follower_load_matches_the_elastica_checkpoints(q, expected, tol):
    for ei in (1e-4, ROBOT_EI):  # only q matters
        got = water.projected_length_ratio(ei, pressure_for(q, ei))
        assert isinstance(got, float)
        assert got == pytest.approx(expected, abs=tol), (q, ei)


def test_follower_load_curls_past_the_clamp_and_the_reduction_clips_at_100():
    ei = ROBOT_EI
    assert water.projected_length_ratio(ei, pressure_for(20.0, ei)) < 0.0
    assert water.lift_reduction_percent(ei, pressure_for(20.0, ei)) == 100.0
    assert water.lift_reduction_percent(ei, 0.0) == pytest.approx(0.0, abs=1e-9)
    assert water.projected_length_ratio(ei, 0.0) == pytest.approx(1.0, abs=1e-12)


def test_dead_load_never_reaches_zero():
    ei = ROBOT_EI
    qs = [3.0, 10.0, 14.33, 100.0, 1000.0]
    dead = [water.projected_length_ratio(ei, pressure_for(q, ei), load="dead") for q in qs]
    assert all(r > 0.0 for r in dead), dead
    assert all(b < a for a, b in zip(dead, dead[1:], strict=False)), dead
    follower = water.projected_length_ratio(ei, pressure_for(14.33, ei), load="follower")
    assert dead[2] > follower + 0.3  # the follower load bends it much further


def test_projected_length_ratio_broadcasts_over_arrays():
    eis = np.array([1e-4, 1e-3, 1e-2])
    got = water.projected_length_ratio(eis, 1500.0)
    assert isinstance(got, np.ndarray) and got.shape == (3,)
    for e, g in zip(eis, got, strict=True):
        assert g == water.projected_length_ratio(float(e), 1500.0)
    grid = water.lift_reduction_percent(eis[:, None], np.array([1000.0, 2000.0]))
    assert grid.shape == (3, 2)
    assert np.all((grid >= 0.0) & (grid <= 100.0))
    assert np.all(np.diff(grid, axis=0) <= 0.0)  # stiffer: less reduction
    assert np.all(np.diff(grid, axis=1) >= 0.0)  # more pressure: more reduction


@pytest.fixture(scope="module")
def pressure_11hz() -> float:
    return water.peak_pressure(11.0)


def test_fig10_claims_at_the_11hz_pressure(pressure_11hz):
    # "Stiffness higher than 0.006 Pa m^4 shows almost 0 % reduction"
    stiff = water.lift_reduction_percent(np.array([6e-3, 6.11e-3, 1e-2]), pressure_11hz)
    assert np.all(stiff < 1.0), stiff
    # "lower than EI < 2.27e-4 ... the reduction is set to be 100 %"
    soft = water.lift_reduction_percent(np.geomspace(6.6e-5, 2.27e-4, 6), pressure_11hz)
    assert np.all(soft == 100.0), soft


def test_fig10_softest_pad_loses_all_lift(pressure_11hz):
    """At q >> 14.33 the follower elastica winds into a spiral whose tip projects forward again;
    folded back past its clamp, it still carries no lift (paper: 100 %)."""
    assert water.lift_reduction_percent(2.83e-5, pressure_11hz) == 100.0


# --------------------------------------------------------------------------------------------
# the planar robot on water


def test_peak_pressure_scalar_and_vector_agree_and_rise_with_frequency():
    freqs = [7.0, 9.0, 11.0]
    vec = water.peak_pressure(freqs, duration=1.0)
    assert isinstance(vec, np.ndarray) and vec.shape == (3,)
    assert np.all(np.diff(vec) > 0.0) and np.all(vec > 0.0)
    one = water.peak_pressure(11.0, duration=1.0)
    assert isinstance(one, float) and one == vec[-1]


def test_robot_sinks_at_3hz_and_stays_up_at_11hz():
    low = simulate(ROBOT_EI, 3.0, duration=3.0, terrain="water")
    high = simulate(ROBOT_EI, 11.0, duration=3.0, terrain="water")
    assert low.sank and low.sank_time < 3.0
    assert not high.sank and high.sank_time is None
    assert high.lift_to_weight == pytest.approx(1.0, abs=0.05)


def test_min_running_frequency_brackets_the_sinking_threshold():
    f_min = water.min_running_frequency(ROBOT_EI)
    assert isinstance(f_min, float) and 3.0 < f_min < 11.0
    assert water.min_running_frequency() == f_min  # EI defaults to the robot's 1.22e-3

    def sank(f: float) -> bool:
        return simulate(ROBOT_EI, f, duration=water.MIN_FREQ_DURATION_S, terrain="water").sank

    assert not sank(f_min)
    assert not sank(f_min + 0.1)
    assert sank(f_min - 0.2)


def test_min_running_frequency_is_none_when_it_sinks_even_at_the_top():
    assert water.min_running_frequency(ROBOT_EI, lo_hz=1.0, hi_hz=3.0) is None


# --------------------------------------------------------------------------------------------
# bad arguments


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: water.projected_length_ratio(0.0, 100.0), "ei"),
        (lambda: water.projected_length_ratio("abc", 100.0), "ei"),
        (lambda: water.projected_length_ratio([1e-3, -1.0], 100.0), "ei"),
        (lambda: water.projected_length_ratio(1e-3, -1.0), "pressure_pa"),
        (lambda: water.projected_length_ratio(1e-3, 100.0, length=0.0), "length"),
        (lambda: water.projected_length_ratio(1e-3, 100.0, width=math.nan), "width"),
        (lambda: water.projected_length_ratio(1e-3, 100.0, load="wind"), "load"),
        (lambda: water.projected_length_ratio([1e-3, 2e-3], [1.0, 2.0, 3.0]), "pressure_pa"),
        (lambda: water.lift_reduction_percent(1e-3, math.inf), "pressure_pa"),
        (lambda: water.peak_pressure(-7.0), "freq_hz"),
        (lambda: water.peak_pressure([7.0, 0.0]), "freq_hz[1]"),
        (lambda: water.peak_pressure([]), "freq_hz"),
        (lambda: water.peak_pressure(7.0, pressure_ei=0.0), "pressure_ei"),
        (lambda: water.peak_pressure(7.0, duration=0.0), "duration"),
        (lambda: water.peak_pressure(7.0, bogus=1.0), "bogus"),
        (lambda: water.peak_pressure(7.0, ei=1.0), "pressure_ei"),
        (lambda: water.peak_pressure(7.0, rho_water="wet"), "rho_water"),
        (lambda: water.min_running_frequency(-1.0), "ei"),
        (lambda: water.min_running_frequency(lo_hz=0.0), "lo_hz"),
        (lambda: water.min_running_frequency(lo_hz=5.0, hi_hz=2.0), "hi_hz"),
        (lambda: water.min_running_frequency(tol_hz=0.0), "tol_hz"),
        (lambda: water.min_running_frequency(duration=-1.0), "duration"),
        (lambda: water.min_running_frequency(bogus=1.0), "bogus"),
        (lambda: optimize.footpad_cost([]), "ei_values"),
        (lambda: optimize.footpad_cost([1e-3, -1e-3]), "ei_values[1]"),
        (lambda: optimize.footpad_cost(1e-3), "ei_values"),
        (lambda: optimize.footpad_cost([1e-3], weights=(0.0, 0.0)), "weights"),
        (lambda: optimize.footpad_cost([1e-3], weights=(1.0,)), "weights"),
        (lambda: optimize.footpad_cost([1e-3], weights=(-1.0, 1.0)), "w_w"),
        (lambda: optimize.footpad_cost([1e-3], ground_freqs_hz=[0.0]), "ground_freqs_hz[0]"),
        (lambda: optimize.footpad_cost([1e-3], water_freqs_hz=[]), "water_freqs_hz"),
        (lambda: optimize.footpad_cost([1e-3], ground_duration=0.0), "ground_duration"),
        (lambda: optimize.footpad_cost([1e-3], water_duration=-1.0), "water_duration"),
        (lambda: optimize.footpad_cost([1e-3], pressure_ei=0.0), "pressure_ei"),
        (lambda: optimize.footpad_cost([1e-3], friction="ice"), "friction"),
        (lambda: optimize.footpad_cost([1e-3], ei=1.0), "ei_values"),
        (lambda: optimize.footpad_cost([1e-3], bogus=1.0), "bogus"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(call, name):
    with pytest.raises(ValueError, match=rf"(^|\W){re.escape(name)}(\W|$)") as info:
        call()
    assert isinstance(info.value, InvalidParameterError)


# --------------------------------------------------------------------------------------------
# Ψ (Eq. 15)

COST_EI = [1e-4, 5e-4, ROBOT_EI, 4e-3]
COST_GROUND_F = [2.0, 4.0, 6.0]
COST_WATER_F = [7.0, 11.0]


@pytest.fixture(scope="module")
def cost() -> optimize.FootpadCost:
    return optimize.footpad_cost(
        COST_EI,
        ground_freqs_hz=COST_GROUND_F,
        water_freqs_hz=COST_WATER_F,
        ground_duration=1.5,
        water_duration=1.0,
    )


def test_footpad_cost_shapes_and_settings(cost):
    n, g, w = len(COST_EI), len(COST_GROUND_F), len(COST_WATER_F)
    assert cost.ei.tolist() == COST_EI
    assert cost.psi.shape == cost.water_term.shape == cost.ground_term.shape == (n,)
    assert cost.distance_per_step.shape == (n, g) and cost.s_max.shape == (g,)
    assert cost.length_ratio.shape == cost.lift_reduction_percent.shape == (n, w)
    assert cost.peak_pressure.shape == (w,)
    assert cost.weights == (1.0, 1.0)
    assert cost.params["joint_contact"] == 0.0  # the paper's tip-only ground contact
    assert cost.pressure_ei == 1.0 and cost.friction == "regularized"


def test_psi_is_the_eq15_combination_of_its_terms(cost):
    s = cost.distance_per_step
    s_max = s.max(axis=0)
    np.testing.assert_allclose(cost.s_max, s_max, rtol=0, atol=0)
    ground = np.sum((1.0 - s / s_max) ** 2, axis=1)
    water_term = np.sum((1.0 - cost.length_ratio) ** 2, axis=1)
    np.testing.assert_allclose(cost.ground_term, ground, rtol=1e-12)
    np.testing.assert_allclose(cost.water_term, water_term, rtol=1e-12)
    np.testing.assert_allclose(cost.psi, (water_term + ground) / 2.0, rtol=1e-12)
    np.testing.assert_allclose(cost.psi_for((2, 1)), (2 * water_term + ground) / 3.0, rtol=1e-12)
    np.testing.assert_allclose(cost.psi_for((0, 1)), ground, rtol=1e-12)
    assert cost.minimiser == cost.ei[np.argmin(cost.psi)]
    assert cost.minimiser_for((2, 1)) == cost.ei[np.argmin((2 * water_term + ground) / 3.0)]
    assert cost.psi_min == cost.psi.min()


def test_psi_weights_given_to_footpad_cost_match_psi_for(cost):
    again = optimize.footpad_cost(
        COST_EI,
        (2.0, 1.0),
        ground_freqs_hz=COST_GROUND_F,
        water_freqs_hz=COST_WATER_F,
        ground_duration=1.5,
        water_duration=1.0,
    )
    np.testing.assert_array_equal(again.distance_per_step, cost.distance_per_step)  # deterministic
    np.testing.assert_allclose(again.psi, cost.psi_for((2.0, 1.0)), rtol=1e-12)


def test_footpad_cost_terms_agree_with_the_single_runs(cost):
    # the water term: each frequency's peak pressure on the elastica, clipped
    np.testing.assert_array_equal(
        cost.peak_pressure, water.peak_pressure(COST_WATER_F, duration=1.0)
    )
    ratio = np.clip(water.projected_length_ratio(cost.ei[:, None], cost.peak_pressure), 0, 1)
    np.testing.assert_allclose(cost.length_ratio, ratio, rtol=1e-12)
    np.testing.assert_allclose(
        cost.lift_reduction_percent,
        water.lift_reduction_percent(cost.ei[:, None], cost.peak_pressure),
        rtol=1e-12,
        atol=1e-12,
    )
    # the ground term: a planar run with the paper's tip-only contact
    run = simulate(ROBOT_EI, 4.0, duration=1.5, joint_contact=0.0)
    assert cost.distance_per_step[2, 1] == pytest.approx(run.distance_per_step, rel=1e-12)


def test_footpad_cost_is_frozen(cost):
    with pytest.raises(dataclasses.FrozenInstanceError):
        cost.weights = (2.0, 1.0)  # type: ignore[misc]
    with pytest.raises(ValueError):
        cost.psi[0] = 0.0


# --------------------------------------------------------------------------------------------
# docs and imports


@pytest.mark.parametrize("module", [water, optimize])
def test_module_doctests_pass(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_the_library_modules_do_not_load_matplotlib():
    code = (
        "import sys, waterrunner.optimize, waterrunner.water, waterrunner.paper; "
        "assert 'matplotlib' not in sys.modules, 'matplotlib loaded'"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
