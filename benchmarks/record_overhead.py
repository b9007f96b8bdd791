"""What recording an episode with Rerun costs: the same episode of ``WaterRunner-v0`` run with
and without :func:`waterrunner.viz.recording.record_episode` writing an ``.rrd``.

    .venv/bin/python benchmarks/record_overhead.py [--quick] [--json]

The episode is a steady 11 Hz trot on water from seed 0 (it runs there; the gait of
``benchmarks/env_speed.py``), truncated after ``--steps`` control
steps (its end is the same either way: recording only reads the env). "Plain" is the
Gymnasium loop (``reset``, then ``step`` with the fixed action) alone; "recorded" adds the
render-state query after the reset and every step, the columnar ``send_columns`` of the whole
episode and writing the file (until the file is closed). Each is timed ``--repeat`` times,
interleaved, and the best of each is kept; the overhead is recorded / plain − 1. It is measured
at the env's default control step (0.05 s, 80 physics steps per row) and at the 0.01 s that
``waterrunner record`` uses for fixed gaits (50 physics steps per row).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym

import waterrunner  # noqa: F401  (registers WaterRunner-v0)
from waterrunner.viz.policies import FixedGait
from waterrunner.viz.recording import open_stream, record_episode

GAIT = FixedGait("trot", 11.0)


def _env(control_dt: float, steps: int) -> gym.Env:
    return gym.make(
        "WaterRunner-v0",
        terrain="water",
        control_dt=control_dt,
        initial_freq_hz=GAIT.freq_hz,
        max_episode_steps=steps,
    )


def plain(control_dt: float, steps: int) -> tuple[float, int]:
    """Seconds for one episode without recording, and its number of steps."""
    env = _env(control_dt, steps)
    start = time.perf_counter()
    obs, _ = env.reset(seed=0)
    n = 0
    while True:
        obs, _, terminated, truncated, _ = env.step(GAIT(obs))
        n += 1
        if terminated or truncated:
            break
    elapsed = time.perf_counter() - start
    env.close()
    return elapsed, n


def recorded(control_dt: float, steps: int, directory: Path) -> tuple[float, int]:
    """Seconds for the same episode recorded to an ``.rrd``, and its number of steps."""
    env = _env(control_dt, steps)
    start = time.perf_counter()
    stream = open_stream(directory / "episode.rrd")
    summary = record_episode(env, GAIT, stream, seed=0)
    stream.disconnect()
    elapsed = time.perf_counter() - start
    env.close()
    return elapsed, summary.steps


def measure(control_dt: float, steps: int, repeat: int) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        plain_s, rec_s, n = [], [], 0
        for _ in range(repeat):
            t, n = plain(control_dt, steps)
            plain_s.append(t)
            t, m = recorded(control_dt, steps, Path(tmp))
            rec_s.append(t)
            assert m == n, "recording changed the episode's length"
        size = (Path(tmp) / "episode.rrd").stat().st_size
    best_plain, best_rec = min(plain_s), min(rec_s)
    return {
        "control_dt": control_dt,
        "steps": n,
        "plain_s": best_plain,
        "recorded_s": best_rec,
        "overhead": best_rec / best_plain - 1.0,
        "per_row_us": (best_rec - best_plain) / (n + 1) * 1e6,
        "rrd_bytes": size,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="a few steps, once (smoke test)")
    parser.add_argument("--steps", type=int, default=400, help="control steps (default 400)")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    steps, repeat = (10, 1) if args.quick else (args.steps, args.repeat)
    results = [measure(dt, steps, repeat) for dt in (0.05, 0.01)]
    for r in results:
        print(
            f"control_dt {r['control_dt']:g} s, {r['steps']} steps: plain {r['plain_s']:.3f} s, "
            f"recorded {r['recorded_s']:.3f} s -> overhead {100 * r['overhead']:+.1f} % "
            f"({r['per_row_us']:.0f} us per row, {r['rrd_bytes'] / 1e6:.2f} MB)"
        )
    if args.json:
        print(json.dumps({"results": results}, indent=2))


if __name__ == "__main__":
    main()
