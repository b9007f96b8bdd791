"""Fuzz of the environment's accepted inputs: no accepted physics step ``dt``, control step
``control_dt``, track, randomisation or action sequence ends an episode ``diverged`` or yields
a non-finite number, and a long run over random configurations keeps its memory flat.

    .venv/bin/python benchmarks/fuzz_inputs.py [--episodes 1000] [--seed 0] [--at-bound] [--json]
    .venv/bin/python benchmarks/fuzz_inputs.py --long [--steps 10000000] [--seed 0] [--json]

**Episodes** (the default): ``--episodes`` episodes of at most ``--duration`` simulated seconds
(default 20 s, the registered time limit's) and at most ``--max-steps`` control steps (default
1000: shorter episodes for control steps under 20 ms, whose cost is Python's per step), in
batches of ``--num-envs`` robots (default 16) that share a random configuration and differ by
their seeds (so by their tracks and randomised parameters):

- physics step ``dt``: a quarter of the configurations at the bound ``_core.MAX_DT``, the rest
  log-uniform in [MAX_DT / 4, MAX_DT] (``--at-bound``: every one at the bound);
- control step: a whole number of physics steps, log-uniform from one step to
  ``_core.MAX_CONTROL_DT`` (1 s); a fifth of the configurations exactly 1 s, with ``dt`` = 1 s
  over a whole number of steps;
- the mixed track with random segment ranges and a random chance of starting on water;
- domain randomisation of a random subset of EI, K_d, μ_k, the robot's mass, C_D* and the
  shore angle over random ranges; random reset noise, start frequency and start speed;
- per configuration, a fixed gait (trot, pace, bound or pronk at 1-12 Hz, held) or random
  actions (uniform, resampled every step; some scaled far beyond [-1, 1], which the env clips).

Every step checks the observations, the rewards and every float info for finiteness; an
episode that ends ``diverged`` is a failure.

**Long** (``--long``): ``--steps`` env steps (control steps summed over the robots) over random
configurations drawn as above but with control steps up to ``--max-control-dt`` (default
0.05 s, the env's default, so that 10⁷ steps take minutes rather than hours), each a batch of
``--num-envs`` robots (default 64) stepped ``--steps-per-config`` times with autoreset under
random actions. The process's resident memory (``VmRSS``, /proc/self/status) is sampled after
every configuration; after the warm-up (the first tenth of the steps) it must not grow by more
than ``--rss-margin-mb`` (default 16 MB; it holds about 55 MB in all).

The exit status is 1 on any failure. On 2 cores 1000 episodes take about 1.5 minutes and the
long fuzz's 10⁷ steps about half an hour.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import resource
import sys
import time
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from waterrunner import _core
from waterrunner.envs import WaterRunnerVectorEnv
from waterrunner.viz.policies import GAITS, FixedGait

#: Ranges the randomised parameters' own ranges are drawn from (SI units): the robots the env's
#: tests and training vary over, wider than the paper's; the shore over every accepted angle
#: but the vertical bank's (default 10°, "a gentle slope").
PARAM_SPANS: dict[str, tuple[float, float]] = {
    "ei": (2e-4, 6e-3),
    "k_d": (5e-4, 1e-2),
    "mu_k": (0.2, 0.8),
    "robot_mass": (0.05, 0.2),
    "c_d_star": (0.4, 1.0),
    "shore_angle": (0.05, 1.55),
}

#: Episode ends, by the info flag that says each.
ENDS = ("diverged", "flipped", "sank", "is_success")


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _sub_range(rng: np.random.Generator, lo: float, hi: float) -> tuple[float, float]:
    a, b = sorted(rng.uniform(lo, hi, 2))
    return float(a), float(b)


def random_steps(
    rng: np.random.Generator, at_bound: bool, max_control_dt: float
) -> tuple[float, float]:
    """A physics step up to the bound and a control step that is a whole number of them."""
    max_dt = _core.MAX_DT
    if max_control_dt >= _core.MAX_CONTROL_DT and rng.random() < 0.2:
        # Exactly the longest control step: dt divides it.
        m = math.ceil(_core.MAX_CONTROL_DT / max_dt)
        k = m if at_bound else int(rng.integers(m, 4 * m + 1))
        return _core.MAX_CONTROL_DT / k, _core.MAX_CONTROL_DT
    dt = max_dt if at_bound or rng.random() < 0.25 else _log_uniform(rng, max_dt / 4, max_dt)
    most = max(1, math.floor(max_control_dt / dt * (1 - 1e-12)))
    k = min(most, max(1, round(_log_uniform(rng, 1.0, most + 0.49))))
    return dt, k * dt


def random_config(
    rng: np.random.Generator, at_bound: bool, max_control_dt: float = 1.0
) -> dict[str, Any]:
    """The keyword arguments of one random configuration of the env."""
    dt, control_dt = random_steps(rng, at_bound, max_control_dt)
    fields = [name for name in PARAM_SPANS if rng.random() < 0.5]
    randomization: dict[str, Any] = {name: _sub_range(rng, *PARAM_SPANS[name]) for name in fields}
    return {
        "dt": dt,
        "control_dt": control_dt,
        "terrain": "mixed",
        "mixed_track": {
            "first_ground": _sub_range(rng, 0.2, 2.0),
            "water": _sub_range(rng, 0.3, 4.0),
            "last_ground": _sub_range(rng, 0.2, 2.0),
            "water_first": float(rng.choice([0.0, 0.5, 1.0])),
        },
        "randomization": randomization,
        "reset_noise": {
            "crank_phase": math.pi,
            "crank_jitter": float(rng.uniform(0, 0.3)),
            "yaw": float(rng.uniform(0, 0.5)),
            "velocity": float(rng.uniform(0, 0.5)),
            "height": float(rng.uniform(0, 0.02)),
        },
        "initial_freq_hz": float(rng.uniform(0, 15)),
        "start_speed": float(rng.uniform(0, 2)),
    }


class Policy:
    """A fixed gait held for the whole batch, or random actions resampled every step (a scale
    of 1, 1.5 or 1e30: the env clips the out-of-range ones)."""

    def __init__(self, rng: np.random.Generator, num_envs: int) -> None:
        self.rng, self.num_envs = rng, num_envs
        self.gait: FixedGait | None = None
        if rng.random() < 0.5:
            name = str(rng.choice(sorted(GAITS)))
            self.gait = FixedGait(name, float(rng.uniform(_core.FREQ_MIN_HZ, _core.FREQ_MAX_HZ)))

    def __call__(self) -> np.ndarray:
        if self.gait is not None:
            return np.tile(self.gait.action, (self.num_envs, 1))
        scale = self.rng.choice([1.0, 1.0, 1.5, 1e30])
        return (self.rng.uniform(-1, 1, (self.num_envs, 4)) * scale).astype(np.float32)

    def __str__(self) -> str:
        return "random actions" if self.gait is None else str(self.gait)


def non_finite(obs: np.ndarray, reward: np.ndarray, infos: dict[str, Any]) -> list[str]:
    """The outputs of a step that hold a non-finite number."""
    bad = [name for name, a in (("obs", obs), ("reward", reward)) if not np.isfinite(a).all()]
    for key, value in infos.items():
        a = np.asarray(value)
        if a.dtype.kind == "f" and not np.isfinite(a).all():
            bad.append(f"info[{key!r}]")
    return bad


def rss_bytes() -> int:
    """Resident memory of this process now (VmRSS), or its peak where /proc is missing."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def episodes(
    count: int,
    seed: int,
    num_envs: int,
    duration: float,
    max_steps: int,
    at_bound: bool,
    quiet: bool,
) -> dict[str, Any]:
    """Run ``count`` random episodes (see the module docs); their ends and any failure."""
    rng = np.random.default_rng(seed)
    ends = dict.fromkeys((*ENDS, "timeout"), 0)
    failures: list[str] = []
    done_total, configs, sim_s, physics_steps = 0, 0, 0.0, 0
    start = time.perf_counter()
    while done_total < count:
        n = min(num_envs, count - done_total)
        config = random_config(rng, at_bound)
        policy = Policy(rng, n)
        limit = min(max_steps, max(1, math.ceil(duration / config["control_dt"] - 1e-9)))
        envs = WaterRunnerVectorEnv(
            n, max_episode_steps=limit, autoreset_mode=AutoresetMode.DISABLED, **config
        )
        obs, _ = envs.reset(seed=int(rng.integers(2**62)))
        finished = np.zeros(n, dtype=bool)
        steps = 0
        while not finished.all():
            obs, reward, terminated, truncated, infos = envs.step(policy())
            steps += 1
            bad = non_finite(obs, reward, infos)
            if bad:
                failures.append(f"config {configs} step {steps}: non-finite {', '.join(bad)}")
            new = (terminated | truncated) & ~finished
            for i in np.flatnonzero(new):
                end = next((k for k in ENDS if infos[k][i]), "timeout")
                ends[end] += 1
                sim_s += steps * config["control_dt"]
                physics_steps += steps * round(config["control_dt"] / config["dt"])
                if end == "diverged":
                    failures.append(
                        f"config {configs} robot {i}: diverged at step {steps} "
                        f"(dt {config['dt']:.4g} s, control_dt {config['control_dt']:.4g} s, "
                        f"{policy})"
                    )
            finished |= new
        envs.close()
        done_total += n
        configs += 1
        if not quiet:
            wall = time.perf_counter() - start
            print(
                f"\r{done_total}/{count} episodes, {ends['diverged']} diverged, {wall:.0f} s",
                end="",
                file=sys.stderr,
                flush=True,
            )
    if not quiet:
        print(file=sys.stderr)
    wall = time.perf_counter() - start
    return {
        "mode": "episodes",
        "episodes": done_total,
        "configurations": configs,
        "at_bound": at_bound,
        "max_dt": _core.MAX_DT,
        "ends": ends,
        "simulated_s": sim_s,
        "physics_steps": physics_steps,
        "wall_s": wall,
        "failures": failures,
        "ok": not failures,
    }


def long_run(
    total: int,
    seed: int,
    num_envs: int,
    steps_per_config: int,
    max_control_dt: float,
    margin_mb: float,
    quiet: bool,
) -> dict[str, Any]:
    """``total`` env steps over random configurations with autoreset; finiteness and a flat
    resident memory after the warm-up (see the module docs)."""
    rng = np.random.default_rng(seed)
    failures: list[str] = []
    done, configs, diverged = 0, 0, 0
    warm_rss: int | None = None
    samples: list[tuple[int, int]] = []
    start = time.perf_counter()
    while done < total:
        config = random_config(rng, at_bound=False, max_control_dt=max_control_dt)
        policy = Policy(rng, num_envs)
        envs = WaterRunnerVectorEnv(num_envs, max_episode_steps=400, **config)
        envs.reset(seed=int(rng.integers(2**62)))
        for _ in range(min(steps_per_config, math.ceil((total - done) / num_envs))):
            obs, reward, _, _, infos = envs.step(policy())
            bad = non_finite(obs, reward, infos)
            if bad:
                failures.append(f"config {configs}: non-finite {', '.join(bad)}")
            hit = np.flatnonzero(infos["diverged"])
            if hit.size:
                diverged += int(hit.size)
                failures.append(
                    f"config {configs}, robots {hit.tolist()} diverged (policy "
                    f"{policy.gait or 'random'}): {json.dumps(config)}"
                )
            done += num_envs
        envs.close()
        del envs
        gc.collect()
        configs += 1
        rss = rss_bytes()
        samples.append((done, rss))
        if warm_rss is None and done >= total / 10:
            warm_rss = rss
        if warm_rss is not None and rss - warm_rss > margin_mb * 1e6:
            failures.append(
                f"after {done} steps the resident memory is {rss / 1e6:.1f} MB, "
                f"{(rss - warm_rss) / 1e6:.1f} MB above its {warm_rss / 1e6:.1f} MB "
                "after the warm-up"
            )
            break
        if not quiet:
            wall = time.perf_counter() - start
            eta = wall / done * (total - done)
            print(
                f"\r{done:.3e}/{total:.0e} env steps, RSS {rss / 1e6:.0f} MB, "
                f"{wall:.0f} s, ETA {eta:.0f} s",
                end="",
                file=sys.stderr,
                flush=True,
            )
    if not quiet:
        print(file=sys.stderr)
    if diverged:
        failures.append(f"{diverged} steps reported a diverged robot in all")
    rss = [r for _, r in samples]
    return {
        "mode": "long",
        "env_steps": done,
        "configurations": configs,
        "max_control_dt": max_control_dt,
        "rss_mb": {
            "first": rss[0] / 1e6,
            "after_warm_up": None if warm_rss is None else warm_rss / 1e6,
            "max": max(rss) / 1e6,
            "last": rss[-1] / 1e6,
        },
        "wall_s": time.perf_counter() - start,
        "failures": failures,
        "ok": not failures,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=1000, help="episodes (default 1000)")
    p.add_argument("--duration", type=float, default=20.0, help="longest episode, s")
    p.add_argument("--max-steps", type=int, default=1000, help="longest episode, control steps")
    p.add_argument("--at-bound", action="store_true", help="every dt at the bound MAX_DT")
    p.add_argument("--long", action="store_true", help="the long fuzz instead (see --steps)")
    p.add_argument("--steps", type=int, default=10_000_000, help="--long: env steps")
    p.add_argument("--steps-per-config", type=int, default=400, help="--long: vector steps")
    p.add_argument("--max-control-dt", type=float, default=0.05, help="--long: control step, s")
    p.add_argument("--rss-margin-mb", type=float, default=16.0, help="--long: growth allowed")
    p.add_argument("--num-envs", type=int, help="robots per configuration (default 16; --long: 64)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    args = p.parse_args(argv)
    if args.num_envs is None:
        args.num_envs = 64 if args.long else 16
    if args.long:
        result = long_run(
            args.steps,
            args.seed,
            args.num_envs,
            args.steps_per_config,
            args.max_control_dt,
            args.rss_margin_mb,
            args.quiet,
        )
    else:
        result = episodes(
            args.episodes,
            args.seed,
            args.num_envs,
            args.duration,
            args.max_steps,
            args.at_bound,
            args.quiet,
        )
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for key, value in result.items():
            if key != "failures":
                print(f"{key}: {value}")
        for line in result["failures"][:20]:
            print(f"FAILED: {line}")
    return 0 if result["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
