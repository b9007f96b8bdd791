"""The policy shipped in the package (``--policy pretrained``): it is complete and small, says
the command that made it, loads, and on ten held-out seeds crosses at least as often as the
best fixed gait of the held-out grid (the 10 Hz bound) at a lower cost of transport — the
README's result on 100 seeds (equal success, 17 % lower), in miniature; its gait analysis
is Floquet-stable, with finite multipliers, on ground and on water; it records at its control step.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from waterrunner import runs  # noqa: E402
from waterrunner.baselines import evaluate  # noqa: E402
from waterrunner.evaluation import PRETRAINED_DIR, load_learned_policy  # noqa: E402
from waterrunner.gait_stability import gait_floquet  # noqa: E402

#: The best fixed gait on the held-out seeds (`waterrunner evaluate --policy pretrained`
#: searches the whole grid; the README has the table).
BEST_FIXED_GAIT = "bound@10"


def test_the_shipped_run_folder_is_complete_and_small():
    files = {p.name: p.stat().st_size for p in PRETRAINED_DIR.iterdir()}
    assert set(files) >= {"model.zip", "vecnormalize.pkl", "config.yml", "command.txt"}
    assert sum(files.values()) < 2 * 2**20, files
    command = (PRETRAINED_DIR / "command.txt").read_text()
    assert "train" in command.splitlines()[0]
    config = runs.read_config(PRETRAINED_DIR / "config.yml")
    assert config["algo"] == "ppo" and config["seed"] + config["num_envs"] <= runs.EVAL_SEED


def test_the_shipped_policy_beats_the_best_fixed_gait_on_held_out_seeds():
    loaded = load_learned_policy("pretrained")
    assert loaded.kind == "run" and loaded.algo == "ppo"
    kwargs = runs.episode_kwargs(loaded.env_kwargs)
    policy = evaluate(loaded.policy, 10, "mixed", runs.EVAL_SEED, env_kwargs=kwargs)
    best = evaluate(BEST_FIXED_GAIT, 10, "mixed", runs.EVAL_SEED)
    p, b = policy.summary(), best.summary()
    assert policy.success_rate >= best.success_rate, (p, b)
    assert p["cot"] < b["cot"], (p["cot"], b["cot"])


def test_an_action_does_not_depend_on_the_rows_beside_it():
    # torch's batched matmul rounds with the batch size; the closed loop over 20 s turns a
    # last-bit difference into another episode, so a seed's outcome would change with
    # --episodes. Each row is computed alone: bit for bit the same in any batch.
    policy = load_learned_policy("pretrained").policy
    obs = np.random.default_rng(0).normal(size=(300, 47)).astype(np.float32)
    batched = policy(obs)
    alone = np.concatenate([policy(obs[i : i + 1]) for i in range(0, 300, 37)])
    assert batched.dtype == np.float32 and batched.shape == (300, 4)
    np.testing.assert_array_equal(batched[::37], alone)
    np.testing.assert_array_equal(policy(obs[5:40]), batched[5:40])
    np.testing.assert_array_equal(policy(obs[7]), batched[7])  # one observation, normalised once


@pytest.mark.parametrize("terrain", ["ground", "water"])
def test_the_shipped_gait_is_floquet_stable_with_finite_multipliers(terrain):
    r = gait_floquet("pretrained", terrain, duration_s=15.0, settle_s=5.0)
    assert r.closed_loop.multipliers.size and np.isfinite(r.closed_loop.max_abs)
    # The target (README, "Stability of the learned gait"), on a shorter run than the README's.
    assert r.stable and r.closed_loop.max_abs < 1.0, (r.closed_loop.classification, r.closed_loop)
    assert np.isfinite(r.lstsq.max_abs) and r.lstsq.multipliers.size == 25
    assert r.closed_loop.end is None and r.closed_loop.speed > 0.3
    assert 1.0 <= r.freq_hz <= 12.0 and all(math.isfinite(o) for o in r.offsets)


def test_the_shipped_policy_records_at_its_control_step(tmp_path, capsys):
    pytest.importorskip("rerun")
    import json

    from waterrunner.cli import main

    out = tmp_path / "ep.rrd"
    argv = ["record", "--policy", "pretrained", "--out", str(out), "--max-steps", "5", "--json"]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["steps"] == 5 and summary["control_dt"] == 0.05 and out.stat().st_size > 0


def test_a_missing_shipped_policy_is_named(tmp_path, monkeypatch):
    from waterrunner import evaluation
    from waterrunner.errors import InvalidParameterError

    monkeypatch.setattr(evaluation, "PRETRAINED_DIR", tmp_path / "gone")
    with pytest.raises(InvalidParameterError, match="no pretrained policy") as exc:
        load_learned_policy("pretrained")
    assert exc.value.name == "policy"
