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
from waterrunner.runs import EVAL_SEED

# 8 s to settle: from some starts the fixed pronk's sections still spread by 1-3e-2 of their scale
# after 4 s (not yet on its orbit, with too few sections to fit); after 8 s by at most 1.5e-3
# (measured on 16 held-out seeds), well under the 1e-2 at which the loop counts as on its orbit.
SHORT = {"duration_s": 16.0, "settle_s": 8.0}
#: Held-out seeds of the closed loops whose outcome is asserted as a rate, not per seed.
SEEDS = [EVAL_SEED + k for k in range(8)]


@pytest.fixture(scope="module")
def pronk():
    return gait_floquet("pronk@3", "ground", **SHORT)


def test_a_fixed_pronk_on_ground_is_floquet_stable(pronk):
    assert pronk.freq_hz == pytest.approx(3.0) and np.allclose(pronk.offsets, 0.0, atol=1e-9)
    s, q = pronk.shooting, pronk.lstsq
    # Not an outcome of this seed: from each of 6 held-out starts the held pronk settled on a
    # stable orbit, forward (max|λ| 0.76-0.78) or, from some, backward (0.34).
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
    assert abs(c.sections.shape[0] - 48) <= 1 and c.sections.shape[1] == len(c.names)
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

    ran = 0
    for seed in SEEDS[:4]:
        r = gait_floquet(policy, "water", duration_s=20.0, settle_s=5.0, seed=seed)
        c = r.closed_loop
        assert c.names[-4:] == ("cmd_freq", "cmd_offset_fr", "cmd_offset_hl", "cmd_offset_hr")
        assert c.commands.shape[1] == 4 and np.ptp(c.commands[:, 0]) > 0, seed
        assert 6.0 < r.freq_hz < 9.0, seed
        if c.end is None:
            assert c.commands.shape[0] == 400, seed
            assert c.pairs > len(c.names) and math.isfinite(c.max_abs), seed
            assert 0.0 <= c.relative_residual <= 1.0, seed
            ran += c.speed > 0.5
    # The water trot runs: 64 of 64 held-out starts ran the 20 s, at 0.88-0.90 m/s.
    assert ran >= 3, ran


def test_a_loop_holding_12_hz_is_fitted_over_its_period_of_three_cycles():
    """At 12 Hz and a 0.05 s control step, 3 crank periods are 5 control steps: the loop is
    3T-periodic, so its map is fitted on every third section (one per period would read the
    loop's 3-cycle as multipliers of modulus 1)."""
    pitch_rate = _core.OBS_INDEX["ang_vel"][0] + 1

    def policy(obs):
        a = np.tile(np.array([1.0, 1.0, 1.0, 0.0], np.float32), (obs.shape[0], 1))
        a[:, 3] += 0.05 * obs[:, pitch_rate]  # HR's offset from the pitch rate
        return a

    stable, swings = [], []
    for seed in SEEDS:
        r = gait_floquet(policy, "water", duration_s=20.0, settle_s=5.0, seed=seed)
        c = r.closed_loop
        assert np.all(c.commands[:, 0] == 12.0) and np.ptp(c.commands[:, 3]) > 0, seed
        swings.append(np.ptp(c.commands[:, 3]))
        if c.end is not None:
            stable.append(False)
            continue
        assert c.stride == 3 and np.allclose(np.diff(c.times), 1 / 12, atol=1e-6), seed
        settled = int(np.sum(c.times < 5.0))
        assert c.pairs == len(range(settled, len(c.times), 3)) - 1, seed
        assert "of every 3 sections (the loop's period 3 T)" in r.rows()[0][3], seed
        stable.append(c.classification == "stable_limit_cycle" and c.max_abs < 1.0)
    # A rate, not one start's fit: 16 of 16 held-out starts fitted a stable loop, but with
    # max|λ| from 0.86 to 0.97 (HR's offset swinging by 0.22-0.69 rad).
    assert sum(stable) >= 6, stable
    assert np.median(swings) > 0.1, swings


def test_a_loop_that_tips_over_is_diverged_not_an_error():
    # FL, FR and HL in phase at 12 Hz with HR half a turn behind, with tip-over limits of 0.1 rad
    # that its rocking crosses within 0.1 s of every start (32 of 32 held-out seeds; at the
    # default 60° it tips over within 6 s from only some starts), before the transient is over.
    def tipping(obs):
        return np.tile(np.array([1.0, 0.0, 0.0, 1.0], np.float32), (obs.shape[0], 1))

    tight = {"termination": {"max_roll": 0.1, "max_pitch": 0.1}}
    r = gait_floquet(tipping, "ground", duration_s=6.0, settle_s=2.0, env_kwargs=tight)
    c = r.closed_loop
    assert (c.classification, c.end, c.multipliers.size) == ("diverged", "flipped", 0)
    assert not r.stable and c.commands.shape[0] < 120
    assert r.freq_hz == pytest.approx(12.0)  # the held command: the run's mean
    assert "the robot flipped at" in r.markdown()
    summary = r.summary()
    assert summary["closed_loop"]["end"] == "flipped" and not summary["stable"]
    json.dumps(summary, allow_nan=False)  # finite or None, never NaN


def test_the_command_reports_both_estimates(capsys):
    argv = ["stability", "--policy", "pronk@3", "--terrain", "ground", "--duration", "16"]
    assert main([*argv, "--settle", "8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["terrain"] == "ground" and out["command"]["freq_hz"] == pytest.approx(3.0)
    assert out["held_shooting"]["classification"] == "stable_limit_cycle"
    assert 0 < out["held_shooting"]["max_abs"] < 1 and out["held_lstsq"]["max_abs"] < 1
    assert main([*argv, "--settle", "8"]) == 0
    text = capsys.readouterr().out
    assert "held command, shooting" in text and "closed loop, least squares" in text


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["--policy", "pronk@3", "--duration", "5", "--settle", "6"], "--settle"),
        (["--policy", "walk@3"], "--policy"),
        (["--policy", "pronk@3", "--dt", "-1"], "--dt"),
        (["--policy", "pronk@3", "--seed", "-1"], "--seed"),
        # 0.3 s after the settling time holds at most one section at 3 Hz: too few to fit, from
        # any start (whether the loop is on its orbit yet or not)
        (["--policy", "pronk@3", "--duration", "4.3", "--settle", "4"], "--duration"),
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
