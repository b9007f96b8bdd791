"""Floquet stability of the spatial robot's gaits (``waterrunner.gait_stability``,
``waterrunner stability --policy``): a fixed pronk at 3 Hz on ground is a period-T orbit whose
shooting and perturbed least squares agree, its closed loop (the command held) sits on the
orbit; a feedback policy's closed loop is fitted with its command; and every bad input is named.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from waterrunner import _core
from waterrunner.cli import main
from waterrunner.errors import InvalidParameterError
from waterrunner.gait_stability import gait_floquet

SHORT = {"duration_s": 12.0, "settle_s": 4.0}


@pytest.fixture(scope="module")
def pronk():
    return gait_floquet("pronk@3", "ground", **SHORT)


def test_a_fixed_pronk_on_ground_is_floquet_stable(pronk):
    assert pronk.freq_hz == pytest.approx(3.0) and np.allclose(pronk.offsets, 0.0, atol=1e-9)
    s, q = pronk.shooting, pronk.lstsq
    assert s.classification == "stable_limit_cycle" and s.max_abs < 1.0
    # Two estimators, one spectrum: the largest multipliers agree.
    assert abs(q.max_abs - s.max_abs) < 0.1, (q.max_abs, s.max_abs)
    assert q.relative_residual < 0.1
    # The held command's period and step: T = 1/3 s in whole steps <= 5e-5 s.
    assert s.period == pytest.approx(1 / 3)
    assert s.dt <= _core.FLOQUET_DEFAULT_DT and (s.period / s.dt) == pytest.approx(
        round(s.period / s.dt)
    )
    # The closed loop of a fixed command sits on its orbit: settled, nothing to fit.
    c = pronk.closed_loop
    assert c.classification == "stable_limit_cycle" and c.multipliers.size == 0
    assert abs(c.sections.shape[0] - 36) <= 1 and c.sections.shape[1] == len(c.names)
    assert np.allclose(np.diff(c.times), 1 / 3, atol=1e-6)
    # Nothing to fit in the loop: the verdict is the held command's.
    assert pronk.stable and pronk.held_stable


def test_a_feedback_loop_is_fitted_with_its_command():
    # Frequency from the pitch rate: the command varies, so the fit has something to explain.
    pitch_rate = _core.OBS_INDEX["ang_vel"][0] + 1

    def policy(obs):
        a = np.tile(np.array([0.2, 1.0, 1.0, 0.0], np.float32), (obs.shape[0], 1))
        a[:, 0] += 0.05 * obs[:, pitch_rate]
        return a

    r = gait_floquet(policy, "water", duration_s=20.0, settle_s=5.0)
    c = r.closed_loop
    assert c.names[-4:] == ("cmd_freq", "cmd_offset_fr", "cmd_offset_hl", "cmd_offset_hr")
    assert c.commands.shape == (400, 4) and np.ptp(c.commands[:, 0]) > 0
    assert c.pairs > len(c.names) and math.isfinite(c.max_abs)
    assert 0.0 <= c.relative_residual <= 1.0
    assert c.end is None and c.speed > 0.5  # the water trot runs
    assert 6.0 < r.freq_hz < 9.0


def test_a_loop_holding_12_hz_is_fitted_over_its_period_of_three_cycles():
    """At 12 Hz and a 0.05 s control step, 3 crank periods are 5 control steps: the loop is
    3T-periodic, so its map is fitted on every third section (one per period would read the
    loop's 3-cycle as multipliers of modulus 1)."""
    pitch_rate = _core.OBS_INDEX["ang_vel"][0] + 1

    def policy(obs):
        a = np.tile(np.array([1.0, 1.0, 1.0, 0.0], np.float32), (obs.shape[0], 1))
        a[:, 3] += 0.05 * obs[:, pitch_rate]  # HR's offset from the pitch rate
        return a

    r = gait_floquet(policy, "water", duration_s=20.0, settle_s=5.0)
    c = r.closed_loop
    assert np.all(c.commands[:, 0] == 12.0) and np.ptp(c.commands[:, 3]) > 0.1
    assert c.stride == 3 and np.allclose(np.diff(c.times), 1 / 12, atol=1e-6)
    settled = int(np.sum(c.times < 5.0))
    assert c.pairs == len(range(settled, len(c.times), 3)) - 1
    assert c.classification == "stable_limit_cycle" and c.max_abs < 1.0
    assert "of every 3 sections (the loop's period 3 T)" in r.rows()[0][3]


def test_a_loop_that_tips_over_is_diverged_not_an_error():
    # FL, FR and HL in phase at 12 Hz with HR half a turn behind: the robot tips over on ground
    # within 2 s of the first held-out seed, before the transient is over.
    def tipping(obs):
        return np.tile(np.array([1.0, 0.0, 0.0, 1.0], np.float32), (obs.shape[0], 1))

    r = gait_floquet(tipping, "ground", duration_s=6.0, settle_s=2.0)
    c = r.closed_loop
    assert (c.classification, c.end, c.multipliers.size) == ("diverged", "flipped", 0)
    assert not r.stable and c.commands.shape[0] < 120
    assert r.freq_hz == pytest.approx(12.0)  # the held command: the run's mean
    assert "the robot flipped at" in r.markdown()
    summary = r.summary()
    assert summary["closed_loop"]["end"] == "flipped" and not summary["stable"]
    json.dumps(summary, allow_nan=False)  # finite or None, never NaN


def test_the_command_reports_both_estimates(capsys):
    argv = ["stability", "--policy", "pronk@3", "--terrain", "ground", "--duration", "12"]
    assert main([*argv, "--settle", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["terrain"] == "ground" and out["command"]["freq_hz"] == pytest.approx(3.0)
    assert out["held_shooting"]["classification"] == "stable_limit_cycle"
    assert 0 < out["held_shooting"]["max_abs"] < 1 and out["held_lstsq"]["max_abs"] < 1
    assert main([*argv, "--settle", "4"]) == 0
    text = capsys.readouterr().out
    assert "held command, shooting" in text and "closed loop, least squares" in text


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["--policy", "pronk@3", "--duration", "5", "--settle", "6"], "--settle"),
        (["--policy", "walk@3"], "--policy"),
        (["--policy", "pronk@3", "--dt", "-1"], "--dt"),
        (["--policy", "pronk@3", "--seed", "-1"], "--seed"),
        # 8 s at 3 Hz after the settling time: 8 sections of every third, too few to fit
        (
            ["--policy", "pronk@3", "--duration", "12", "--settle", "4", "--seed", "1000001"],
            "--duration",
        ),
        (["--freq", "5"], "--ei"),
    ],
)
def test_bad_input_names_the_flag(argv, flag, capsys):
    assert main(["stability", *argv]) == 2
    assert flag in capsys.readouterr().err


def test_bad_policies_are_named():
    with pytest.raises(InvalidParameterError) as exc:
        gait_floquet(lambda obs: np.zeros((1, 3), np.float32), "ground", **SHORT)
    assert exc.value.name == "action"

    def raises(obs):
        raise RuntimeError("policy exploded")

    with pytest.raises(RuntimeError, match="policy exploded"):
        gait_floquet(raises, "ground", **SHORT)
    with pytest.raises(InvalidParameterError) as exc:
        gait_floquet("pronk@3", "mixed")
    assert exc.value.name == "terrain"
    with pytest.raises(InvalidParameterError) as exc:
        gait_floquet(42, "ground")
    assert exc.value.name == "policy"
