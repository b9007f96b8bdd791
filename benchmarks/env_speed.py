"""Environment speed: ``gymnasium.make_vec("WaterRunner-v0")`` against the raw native batch
(the binding's overhead), stable-baselines3 PPO end to end, and — when ``mujoco`` is
installed (the ``mujoco`` extra) — Gymnasium's Ant-v5 and raw MuJoCo Ant in the same run.

    .venv/bin/python benchmarks/env_speed.py [--quick] [--json] [--compare-core OTHER.so]

The binding overhead is measured on water with a steady 11 Hz trot (the gait that runs there, so
every step does its full physics); the simulation rate on water, on ground (a 7 Hz trot from
rest) and on the mixed track (a 12 Hz trot and a 10 Hz bound from rest). The raw batch steps
entirely in Rust (``_core.Batch.bench``: step, then reset finished robots); ``make_vec`` goes
through the Python vector env (fresh arrays, infos, autoreset, its own 400-step time limit).
Each pair is measured interleaved, ``--repeat`` times, and the best time of each is kept.
Simulated seconds per wall second per core compare the simulators: ours is run on one thread
for that; Ant-v5 and ``mujoco.mj_step`` are single-threaded.

``--compare-core`` loads another build of the native module (e.g. an older commit's
``target/release/lib_core.so``) beside this one and measures both simulation rates interleaved,
track by track: what a change of the core costs, on the same machine in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from typing import Any

import gymnasium as gym
import numpy as np

import waterrunner  # noqa: F401  (registers WaterRunner-v0)
from waterrunner import _core

TROT = np.array([2 * (11 - 1) / 11 - 1, 1, 1, 0], dtype=np.float32)
CONFIG = {"terrain": "water"}


def _action(gait: tuple[float, float, float], freq_hz: float) -> np.ndarray:
    f = 2 * (freq_hz - 1) / 11 - 1
    return np.array([f, *(o / np.pi for o in gait)], dtype=np.float32)


#: The tracks the simulation rate is measured on, each with a gait that runs there: water
#: (11 Hz trot from the running start), ground (7 Hz trot from rest) and the mixed track from
#: rest with the two fixed gaits that cross it best (``make demo``'s 12 Hz trot and a 10 Hz
#: bound, whose front pads strike the water together: the costliest case).
TRACKS = {
    "water": ({"terrain": "water"}, TROT),
    "ground": ({"terrain": "ground"}, _action((np.pi, np.pi, 0.0), 7.0)),
    "mixed": ({"terrain": "mixed"}, _action((np.pi, np.pi, 0.0), 12.0)),
    "mixed_bound": ({"terrain": "mixed"}, _action((0.0, np.pi, np.pi), 10.0)),
}


def load_core(path: str) -> Any:
    """Another build of the native module, loaded beside ``waterrunner._core``."""
    import importlib.machinery
    import importlib.util

    loader = importlib.machinery.ExtensionFileLoader("_core", path)  # its PyInit__core
    spec = importlib.util.spec_from_file_location("_core", path, loader=loader)
    if spec is None:
        raise SystemExit(f"--compare-core: cannot load {path!r}")
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def raw_batch(
    n: int, steps: int, threads: int | None, track: str = "water", core: Any = _core
) -> float:
    """Seconds for ``steps`` control steps of a raw batch of ``n`` robots on ``track``."""
    config, action = TRACKS[track]
    batch = core.Batch(n, config, threads)
    batch.reset(np.empty((n, _core.OBS_DIM), np.float32), seeds=list(range(n)))
    return batch.bench(np.tile(action, (n, 1)), steps)


def vector_env(n: int, steps: int, threads: int | None) -> float:
    """Seconds for ``steps`` steps of ``make_vec`` with ``n`` envs."""
    envs = gym.make_vec("WaterRunner-v0", num_envs=n, num_threads=threads, **CONFIG)
    envs.reset(seed=0)
    actions = np.tile(TROT, (n, 1))
    start = time.perf_counter()
    for _ in range(steps):
        envs.step(actions)
    elapsed = time.perf_counter() - start
    envs.close()
    return elapsed


def binding_overhead(sizes: list[int], budget: float, repeat: int) -> list[dict[str, Any]]:
    rows = []
    for n in sizes:
        probe = raw_batch(n, 3, None) / 3
        steps = int(min(400, max(5, budget / probe)))
        raw, vec = [], []
        for _ in range(repeat):
            raw.append(raw_batch(n, steps, None))
            vec.append(vector_env(n, steps, None))
        best_raw, best_vec = min(raw), min(vec)
        rows.append(
            {
                "num_envs": n,
                "steps": steps,
                "raw_env_steps_per_s": n * steps / best_raw,
                "make_vec_env_steps_per_s": n * steps / best_vec,
                "overhead_percent": 100.0 * (best_vec / best_raw - 1.0),
                "overhead_us_per_step": 1e6 * (best_vec - best_raw) / steps,
            }
        )
        r = rows[-1]
        print(
            f"  N = {n:3d}: raw {r['raw_env_steps_per_s']:8.0f} env steps/s, make_vec "
            f"{r['make_vec_env_steps_per_s']:8.0f} ({r['overhead_percent']:+.1f} %, "
            f"{r['overhead_us_per_step']:+.0f} µs per step; {steps} steps, best of {repeat})",
            flush=True,
        )
    return rows


def ppo_fps(num_envs: int, timesteps: int) -> dict[str, Any] | None:
    try:
        from stable_baselines3 import PPO
    except ImportError:
        print("  (stable-baselines3 not installed: skipped)")
        return None
    from waterrunner.sb3 import make_vec_env

    venv = make_vec_env(num_envs, seed=0, terrain="mixed")
    n_steps = max(8, timesteps // num_envs // 2)
    batch_size = min(64, n_steps * num_envs)
    model = PPO(
        "MlpPolicy", venv, n_steps=n_steps, batch_size=batch_size, n_epochs=4, device="cpu", seed=0
    )
    start = time.perf_counter()
    model.learn(timesteps)
    elapsed = time.perf_counter() - start
    venv.close()
    done = model.num_timesteps
    out = {"num_envs": num_envs, "timesteps": done, "fps": done / elapsed}
    print(f"  PPO, {num_envs} envs, {model.num_timesteps} timesteps: {out['fps']:.0f} fps")
    return out


def sim_rate_ours(n: int, steps: int, track: str = "water", core: Any = _core) -> float:
    """Simulated s per wall s per core of our batch on one thread."""
    seconds = raw_batch(n, steps, 1, track, core)
    return n * steps * float(_core.default_env_config()["control_dt"]) / seconds


def mujoco_rates(steps: int) -> dict[str, float] | None:
    try:
        import mujoco
    except ImportError:
        print("  (mujoco not installed: `pip install -e '.[mujoco]'` to compare with Ant)")
        return None
    env = gym.make("Ant-v5")
    env.reset(seed=0)
    env.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    ant_v5 = steps * env.unwrapped.dt / (time.perf_counter() - start)
    model = mujoco.MjModel.from_xml_path(env.unwrapped.fullpath)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    physics_steps = steps * env.unwrapped.frame_skip
    data.ctrl[:] = rng.uniform(-1, 1, model.nu)
    start = time.perf_counter()
    for i in range(physics_steps):
        if i % env.unwrapped.frame_skip == 0:
            data.ctrl[:] = rng.uniform(-1, 1, model.nu)
        mujoco.mj_step(model, data)
    raw = physics_steps * model.opt.timestep / (time.perf_counter() - start)
    env.close()
    return {"ant_v5": ant_v5, "raw_mujoco_ant": raw, "mujoco_version": mujoco.__version__}


def compare_cores(path: str, quick: bool, repeat: int) -> dict[str, Any]:
    """This build's simulation rate against the build at ``path``, track by track, one thread,
    interleaved (``repeat`` pairs; the median of the pairs' ratios)."""
    other = load_core(path)
    n, steps = (4, 3) if quick else (64, 40)
    print(f"This core against {path} (simulated s per wall s, 1 thread, median of {repeat}):")
    out = {}
    for track in TRACKS:
        ratios, mine, theirs = [], [], []
        for _ in range(repeat):
            a = sim_rate_ours(n, steps, track)
            b = sim_rate_ours(n, steps, track, other)
            mine.append(a)
            theirs.append(b)
            ratios.append(a / b)
        ratio = sorted(ratios)[len(ratios) // 2]
        out[track] = {"this": max(mine), "other": max(theirs), "ratio": ratio}
        print(
            f"  {track:11s}: {max(mine):7.1f} vs {max(theirs):7.1f}  (this / other "
            f"{ratio:.3f}, pairs {min(ratios):.3f}-{max(ratios):.3f})",
            flush=True,
        )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny sizes (a smoke run)")
    parser.add_argument("--json", action="store_true", help="print the results as JSON too")
    parser.add_argument("--repeat", type=int, default=5, help="interleaved repeats (best kept)")
    parser.add_argument(
        "--compare-core",
        metavar="SO",
        help="another build of the native module: its simulation rate beside this one's",
    )
    parser.add_argument(
        "--only-compare", action="store_true", help="with --compare-core: measure only that"
    )
    args = parser.parse_args()
    if args.compare_core:
        results = compare_cores(args.compare_core, args.quick, args.repeat)
        if args.json:
            print(json.dumps(results, indent=2))
        if args.only_compare:
            return
    sizes = [1, 4] if args.quick else [1, 16, 64, 256]
    budget = 0.05 if args.quick else 1.0
    repeat = 1 if args.quick else args.repeat
    results: dict[str, Any] = {"cores": os.cpu_count()}
    print(f"Binding overhead (water, 11 Hz trot, rayon's global pool, {os.cpu_count()} cores):")
    results["overhead"] = binding_overhead(sizes, budget, repeat)
    print("stable-baselines3 PPO end to end (mixed track):")
    results["ppo"] = ppo_fps(4 if args.quick else 16, 64 if args.quick else 4096)
    print("Simulated seconds per wall second per core:")
    n_rate, steps_rate = (4, 3) if args.quick else (64, 40)
    rates = {t: sim_rate_ours(n_rate, steps_rate, t) for t in TRACKS}
    ant = mujoco_rates(20 if args.quick else 4000)
    for _ in range(repeat - 1):
        # Interleaved with the MuJoCo runs; the best of each is kept (the machine is shared).
        rates = {t: max(r, sim_rate_ours(n_rate, steps_rate, t)) for t, r in rates.items()}
        again = mujoco_rates(4000)
        if ant is not None and again is not None:
            ant = {k: max(v, again[k]) if k != "mujoco_version" else v for k, v in ant.items()}
    ours = rates["water"]
    results["sim_rate"] = {"waterrunner": ours, **{f"waterrunner_{t}": r for t, r in rates.items()}}
    config = waterrunner.default_env_config()
    for track, rate in rates.items():
        per_step = 1e6 * float(config["control_dt"]) / rate
        print(
            f"  waterrunner {track:11s} (dt {config['dt']:g} s, Lawson RK4, 1 thread): {rate:8.1f}"
            f"  ({per_step:.0f} µs per control step)"
        )
    if ant is not None:
        results["sim_rate"].update(ant)
        print(f"  Gymnasium Ant-v5 (MuJoCo {ant['mujoco_version']}): {ant['ant_v5']:8.1f}")
        print(f"  raw MuJoCo Ant (mj_step, dt 0.01 s):     {ant['raw_mujoco_ant']:8.1f}")
        for track, rate in rates.items():
            print(
                f"  ratios, {track:11s}: waterrunner / Ant-v5 = {rate / ant['ant_v5']:.3g}, "
                f"waterrunner / raw MuJoCo Ant = {rate / ant['raw_mujoco_ant']:.3g}"
            )
    print("Threads (raw batch, 1 vs 2 threads, back to back; median of the pairs' ratios):")
    results["threads"] = []
    for n in [4] if args.quick else [64, 256]:
        steps = 3 if args.quick else 40
        # The cores' speed drifts between runs: the ratio of each back-to-back pair, not the
        # best of each, compares like with like.
        ratios = sorted(raw_batch(n, steps, 1) / raw_batch(n, steps, 2) for _ in range(repeat + 2))
        speedup = ratios[len(ratios) // 2]
        results["threads"].append({"num_envs": n, "speedup_2_threads": speedup})
        print(f"  N = {n:3d}: 2 threads {speedup:.2f}x faster than 1")
    if args.json:
        print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
