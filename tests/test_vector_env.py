"""The native vector env against Gymnasium's own semantics: bit for bit the same as N single
envs (by hand and through Gymnasium's ``SyncVectorEnv``, for both autoreset modes, with resets
and truncations), seeding, thread-count independence, the autoreset sequences of Gymnasium's
``tests/vector/test_autoreset_mode.py``, vector wrappers, and the GIL released while stepping."""

from __future__ import annotations

import threading
import time

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers.vector import NormalizeReward, RecordEpisodeStatistics

from waterrunner import _core
from waterrunner.envs import WaterRunnerVectorEnv
from waterrunner.envs._common import INFO_KEYS

N = 4
# Everything random on: the track, four parameters, the start; short episodes (tight tip-over
# limits, which random actions cross in a few steps), and a time limit short enough to truncate
# some.
KWARGS = {
    "terrain": "mixed",
    "control_dt": 0.02,
    "randomization": {"ei": (8e-4, 1.8e-3), "mu_k": (0.4, 0.7), "robot_mass": (0.09, 0.11)},
    "reset_noise": {"crank_phase": 0.3, "yaw": 0.1, "velocity": 0.05, "height": 0.005},
    "termination": {"max_roll": 0.1, "max_pitch": 0.1},
}
MAX_STEPS = 6
NO_NOISE = {"crank_phase": 0.0, "crank_jitter": 0.0, "yaw": 0.0, "height": 0.0}


def actions(seed: int, steps: int, n: int = N) -> np.ndarray:
    """Random actions, a quarter of them beyond [-1, 1] (clipped)."""
    return np.random.default_rng(seed).uniform(-1.3, 1.3, (steps, n, 4)).astype(np.float32)


def bits(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, dtype=np.float32).view(np.uint32)


def assert_same(ours, theirs) -> None:
    """Same observations (bits), rewards, flags, and infos (values and masks, nested)."""
    if isinstance(ours, tuple):
        assert len(ours) == len(theirs)
        for a, b in zip(ours, theirs, strict=True):
            assert_same(a, b)
    elif isinstance(ours, dict):
        assert ours.keys() == theirs.keys()
        for key in ours:
            assert_same(ours[key], theirs[key])
    elif isinstance(ours, np.ndarray) and ours.dtype == object:
        assert len(ours) == len(theirs)
        for a, b in zip(ours, theirs, strict=True):
            assert (a is None and b is None) or np.array_equal(bits(a), bits(b))
    elif isinstance(ours, np.ndarray) and ours.dtype.kind == "f":
        np.testing.assert_array_equal(bits(ours), bits(theirs))
    else:
        np.testing.assert_array_equal(ours, theirs)


def test_vector_is_n_single_envs_bit_for_bit_over_300_steps_with_resets():
    envs = gym.make_vec("WaterRunner-v0", num_envs=N, max_episode_steps=MAX_STEPS, **KWARGS)
    singles = [gym.make("WaterRunner-v0", max_episode_steps=MAX_STEPS, **KWARGS) for _ in range(N)]
    obs, _ = envs.reset(seed=123)
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(bits(obs[i]), bits(env.reset(seed=123 + i)[0]))
    pending = np.zeros(N, dtype=bool)
    ends = {"terminated": 0, "truncated": 0, "both": 0}
    for t, a in enumerate(actions(0, 300)):
        obs, rewards, terminated, truncated, infos = envs.step(a)
        for i, env in enumerate(singles):
            if pending[i]:  # NEXT_STEP: this step resets env i and ignores its action
                o, info = env.reset()
                r, te, tr = 0.0, False, False
            else:
                o, r, te, tr, info = env.step(a[i])
            np.testing.assert_array_equal(bits(obs[i]), bits(o), err_msg=f"step {t}, env {i}")
            assert (rewards[i], terminated[i], truncated[i]) == (np.float32(r), te, tr), (t, i)
            for key in INFO_KEYS:
                assert np.all(infos[key][i] == info[key]) and infos[f"_{key}"][i], (t, i, key)
        pending = terminated | truncated
        ends["terminated"] += int((terminated & ~truncated).sum())
        ends["truncated"] += int((truncated & ~terminated).sum())
        ends["both"] += int((terminated & truncated).sum())
    assert ends["terminated"] > 20 and ends["truncated"] > 5, ends


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_equals_gymnasiums_sync_vector_env(mode):
    common = {"num_envs": N, "max_episode_steps": MAX_STEPS, **KWARGS}
    ours = gym.make_vec("WaterRunner-v0", autoreset_mode=mode, **common)
    vector_kwargs = {"autoreset_mode": mode}
    sync = gym.make_vec(
        "WaterRunner-v0", vectorization_mode="sync", vector_kwargs=vector_kwargs, **common
    )
    assert ours.metadata["autoreset_mode"] == sync.metadata["autoreset_mode"] == mode
    assert_same(ours.reset(seed=7), sync.reset(seed=7))
    done_steps = 0
    for a in actions(1, 150):
        out, ref = ours.step(a), sync.step(a)
        assert_same(out, ref)
        done_steps += bool(out[2].any() or out[3].any())
    assert done_steps > 30
    # A masked reset, with seeds, matches too.
    mask = np.array([True, False, True, False])
    assert_same(
        ours.reset(seed=[5, None, 6, None], options={"reset_mask": mask}),
        sync.reset(seed=[5, None, 6, None], options={"reset_mask": mask}),
    )
    for a in actions(2, 20):
        assert_same(ours.step(a), sync.step(a))


def test_same_seed_same_episodes_and_different_seeds_differ():
    def rollout(seed: int, **kwargs) -> np.ndarray:
        envs = WaterRunnerVectorEnv(N, max_episode_steps=MAX_STEPS, **{**KWARGS, **kwargs})
        out = [envs.reset(seed=seed)[0]]
        out += [envs.step(a)[0] for a in actions(3, 40)]
        return np.stack(out)

    first = rollout(2024)
    np.testing.assert_array_equal(bits(first), bits(rollout(2024)))
    assert not np.array_equal(first, rollout(2025))
    # Each env has its own stream: env 1 of seed s is env 0 of seed s + 1.
    np.testing.assert_array_equal(bits(first[0, 1]), bits(rollout(2025)[0, 0]))


def test_one_and_two_threads_are_bit_identical():
    results = []
    for threads in (1, 2):
        envs = WaterRunnerVectorEnv(8, num_threads=threads, max_episode_steps=MAX_STEPS, **KWARGS)
        assert envs.num_threads == threads
        steps = [envs.reset(seed=99)]
        steps += [envs.step(a) for a in actions(4, 40, n=8)]
        results.append(steps)
    for a, b in zip(*results, strict=True):
        assert_same(a, b)
    assert WaterRunnerVectorEnv(2).num_threads is None  # rayon's global pool


# ------------------------------------------- autoreset sequences (Gymnasium's own test)


def _short_env(mode: AutoresetMode) -> WaterRunnerVectorEnv:
    # Water, a steady trot: no env terminates; env i is truncated by the time limit only. No
    # reset noise, so that every episode starts alike.
    return WaterRunnerVectorEnv(
        2,
        max_episode_steps=3,
        autoreset_mode=mode,
        terrain="water",
        control_dt=0.01,
        reset_noise=NO_NOISE,
    )


TROT = np.tile(np.array([0.82, 1, 1, 0], dtype=np.float32), (2, 1))


def test_next_step_autoreset_sequence():
    envs = _short_env(AutoresetMode.NEXT_STEP)
    reset_obs, _ = envs.reset(seed=0)
    flags = []
    for t in range(8):
        obs, rewards, terminated, truncated, infos = envs.step(TROT)
        flags.append(bool(truncated[0]))
        if t in (3, 7):  # the step after the truncation: reset obs, reward 0, no flags
            np.testing.assert_array_equal(obs, reset_obs)
            np.testing.assert_array_equal(rewards, 0.0)
            assert not terminated.any() and not truncated.any()
            assert (infos["distance"] == 0).all() and "final_obs" not in infos
        else:
            assert (rewards != 0).all() and (infos["distance"] > 0).all()
    assert flags == [False, False, True, False, False, False, True, False]


def test_same_step_autoreset_sequence():
    envs = _short_env(AutoresetMode.SAME_STEP)
    reset_obs, _ = envs.reset(seed=0)
    for t in range(6):
        obs, rewards, terminated, truncated, infos = envs.step(TROT)
        if t in (2, 5):  # the truncating step returns the new episode's first observation
            assert truncated.all() and not terminated.any()
            np.testing.assert_array_equal(obs, reset_obs)
            assert (rewards != 0).all()
            assert infos["_final_obs"].all() and infos["_final_info"].all()
            final = np.stack(infos["final_obs"])
            assert not np.array_equal(final, reset_obs)
            assert (infos["final_info"]["distance"] > 0).all()
            assert (infos["distance"] == 0).all(), "info is the reset's"
        else:
            assert not truncated.any() and "final_obs" not in infos


def test_same_step_final_info_is_masked_per_env():
    envs = WaterRunnerVectorEnv(N, autoreset_mode="same_step", max_episode_steps=50, **KWARGS)
    envs.reset(seed=1)
    for a in actions(5, 60):
        _, _, terminated, truncated, infos = envs.step(a)
        done = terminated | truncated
        if done.any() and not done.all():
            np.testing.assert_array_equal(infos["_final_obs"], done)
            assert all((o is None) != d for o, d in zip(infos["final_obs"], done, strict=True))
            np.testing.assert_array_equal(infos["final_info"]["_flipped"], done)
            assert not infos["final_info"]["flipped"][~done].any()
            return
    pytest.fail("no step with some but not all envs done")


def test_disabled_autoreset_leaves_finished_envs_until_a_masked_reset():
    envs = _short_env(AutoresetMode.DISABLED)
    envs.reset(seed=0)
    for _ in range(3):
        obs, _, _, truncated, _ = envs.step(TROT)
    assert truncated.all()
    obs, _ = envs.reset(options={"reset_mask": np.array([True, False])})
    _, _, _, truncated, infos = envs.step(TROT)
    assert truncated.tolist() == [False, True]
    assert infos["distance"][0] < infos["distance"][1]


def test_step_before_reset_and_after_a_mode_change_needs_a_reset():
    envs = WaterRunnerVectorEnv(2)
    with pytest.raises(gym.error.ResetNeeded):
        envs.step(np.zeros((2, 4), np.float32))
    envs.reset(seed=0)
    envs.set_autoreset_mode(AutoresetMode.SAME_STEP)
    assert envs.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    with pytest.raises(gym.error.ResetNeeded):
        envs.step(np.zeros((2, 4), np.float32))


# --------------------------------------------------------------------------- wrappers


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_record_episode_statistics_and_normalize_reward(mode):
    envs = gym.make_vec("WaterRunner-v0", num_envs=N, autoreset_mode=mode, **KWARGS)
    stats = RecordEpisodeStatistics(envs)
    wrapped = NormalizeReward(stats)
    wrapped.reset(seed=3)
    episodes = 0
    for a in actions(6, 60):
        _, reward, terminated, truncated, infos = wrapped.step(a)
        assert np.isfinite(reward).all()
        if "episode" in infos:
            np.testing.assert_array_equal(infos["_episode"], terminated | truncated)
            assert (infos["episode"]["l"][infos["_episode"]] >= 1).all()
            episodes += int(infos["_episode"].sum())
    assert episodes > 10
    assert len(stats.return_queue) == len(stats.length_queue) == min(episodes, 100)


def test_episode_statistics_are_the_sums_of_the_rewards():
    envs = RecordEpisodeStatistics(
        gym.make_vec("WaterRunner-v0", num_envs=N, autoreset_mode=AutoresetMode.SAME_STEP, **KWARGS)
    )
    envs.reset(seed=8)
    running, checked = np.zeros(N), 0
    lengths = np.zeros(N, dtype=int)
    for a in actions(7, 50):
        _, reward, terminated, truncated, infos = envs.step(a)
        running += reward
        lengths += 1
        done = terminated | truncated
        for i in np.flatnonzero(done):
            assert infos["episode"]["r"][i] == pytest.approx(running[i], rel=1e-5, abs=1e-5)
            assert infos["episode"]["l"][i] == lengths[i]
            running[i], lengths[i] = 0.0, 0
            checked += 1
    assert checked > 10


# ------------------------------------------------------------------------------- GIL


def test_stepping_releases_the_gil():
    """Another Python thread keeps running while Rust steps a big batch."""
    batch = _core.Batch(64, {"terrain": "water"}, 1)
    obs = np.empty((64, 47), np.float32)
    batch.reset(obs, seeds=[0] * 64)
    a = np.tile(np.array([0.82, 1, 1, 0], np.float32), (64, 1))
    out = (np.empty(64, np.float32), np.empty(64, bool), np.empty(64, bool))
    count, stop, started = [0], threading.Event(), threading.Event()

    def spin() -> None:
        started.set()
        while not stop.is_set():
            count[0] += 1

    thread = threading.Thread(target=spin)
    thread.start()
    started.wait()
    try:
        before, t0 = count[0], time.perf_counter()
        batch.step(a, obs, *out)
        elapsed, during = time.perf_counter() - t0, count[0] - before
    finally:
        stop.set()
        thread.join()
    assert elapsed > 0.01, "the step should take a while"
    assert during > 1000, f"the other thread ran only {during} iterations in {elapsed:.3f} s"
