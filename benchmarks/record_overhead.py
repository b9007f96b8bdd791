"""What recording episodes with Rerun costs: the same episode of ``WaterRunner-v0`` run with and
without :func:`waterrunner.viz.recording.record_episode` writing an ``.rrd``.

    .venv/bin/python benchmarks/record_overhead.py [--quick] [--json]

The episode is a steady 11 Hz trot on water from seed 0 (it runs there; the gait of
``benchmarks/env_speed.py``) for 20 s of simulated time (``--seconds``): the registered
episode's 400 steps at the env's control step (0.05 s, 80 physics steps per row), and the
2000 steps that ``waterrunner record`` takes at the 0.01 s it uses for fixed gaits (50 physics
steps per row). Its end is the same either way (recording only reads the env). "Plain" is the
Gymnasium loop (``reset``, then ``step`` with the fixed action) alone; "recorded" adds the
render-state query after the reset and every step and the columnar ``send_columns`` of the
episode.

- **Per episode** (what a user recording many episodes pays, e.g. ``RecordEpisodes``): one
  stream (file sink and blueprint set up once) takes ``--episodes`` episodes in a row, each
  after a plain run of the same episode (interleaved), each timed until its data is written
  (``stream.flush()``: the SDK's background encoding and writing charged to it). The recorded
  cost per episode is the mean over the episodes after the first, with the stream's closing
  (the file's footer) shared among them; the plain cost is the mean of the plain runs beside
  them. Of ``--repeat`` such sessions the best times are shown, and the overhead is the median
  of the sessions' recorded / plain − 1 (wall-clock, and CPU time of the process's threads).
- **One episode per file** (what ``waterrunner record`` pays): open the stream, one episode,
  close it; best of ``--repeat``, interleaved with plain runs. What it costs beyond the
  per-episode cost is the **one-off** cost of a stream (the sink, the blueprint, the styles, the
  last flush and the file's footer).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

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


class Clock:
    """Wall-clock and CPU seconds (this process, all its threads: the SDK's included) from
    construction to :meth:`stop`."""

    def __init__(self) -> None:
        self.start = (time.perf_counter(), time.process_time())

    def stop(self) -> tuple[float, float]:
        return time.perf_counter() - self.start[0], time.process_time() - self.start[1]


def plain(control_dt: float, steps: int) -> tuple[tuple[float, float], int]:
    """(Wall, CPU) seconds for one episode without recording, and its number of steps."""
    env = _env(control_dt, steps)
    clock = Clock()
    obs, _ = env.reset(seed=0)
    n = 0
    while True:
        obs, _, terminated, truncated, _ = env.step(GAIT(obs))
        n += 1
        if terminated or truncated:
            break
    elapsed = clock.stop()
    env.close()
    return elapsed, n


def recorded(control_dt: float, steps: int, stream: Any) -> tuple[tuple[float, float], int]:
    """(Wall, CPU) seconds for the same episode recorded into ``stream`` until its data is
    written (the SDK's encoding and writing, otherwise in the background, is charged to the
    episode, not to the plain run after it), and its number of steps."""
    env = _env(control_dt, steps)
    clock = Clock()
    summary = record_episode(env, GAIT, stream, seed=0)
    stream.flush()
    elapsed = clock.stop()
    env.close()
    return elapsed, summary.steps


def session(control_dt: float, steps: int, episodes: int, path: Path) -> dict[str, Any]:
    """One stream, ``episodes`` episodes into it, each after a plain run: the means per
    episode after the first, (wall, CPU) seconds."""
    plain_s, rec_s = [], []
    stream = open_stream(path)
    for _ in range(episodes):
        t, n = plain(control_dt, steps)
        plain_s.append(t)
        t, m = recorded(control_dt, steps, stream)
        rec_s.append(t)
        assert m == n, "recording changed the episode's length"
    clock = Clock()
    stream.disconnect()  # the file finished
    closed = clock.stop()
    return {
        "plain": np.mean(plain_s[1:], axis=0),
        "recorded": (np.sum(rec_s[1:], axis=0) + closed) / (episodes - 1),
        "rrd_bytes": path.stat().st_size / episodes,
    }


def single_file(control_dt: float, steps: int, path: Path) -> tuple[float, float]:
    """(Wall, CPU) seconds for one episode recorded to its own file, opening and closing it."""
    env = _env(control_dt, steps)
    clock = Clock()
    stream = open_stream(path)
    record_episode(env, GAIT, stream, seed=0)
    stream.disconnect()
    elapsed = clock.stop()
    env.close()
    return elapsed


def measure(control_dt: float, steps: int, episodes: int, repeat: int) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        sessions, single, single_plain = [], [], []
        for _ in range(repeat):
            sessions.append(session(control_dt, steps, episodes, Path(tmp) / "episodes.rrd"))
            single_plain.append(plain(control_dt, steps)[0])
            single.append(single_file(control_dt, steps, Path(tmp) / "episode.rrd"))
    # Best of each, wall and CPU apart; the overhead is the median over the sessions of each
    # session's recorded / plain (the two measured side by side: robust to the load on the
    # machine changing between sessions, which the ratio of two bests is not).
    best_plain = np.min([s["plain"] for s in sessions], axis=0)
    best_rec = np.min([s["recorded"] for s in sessions], axis=0)
    overhead = np.median([s["recorded"] / s["plain"] for s in sessions], axis=0) - 1.0
    one_file = np.min(single, axis=0)
    return {
        "control_dt": control_dt,
        "steps": steps,
        "episodes": episodes,
        "plain_s": float(best_plain[0]),
        "recorded_s": float(best_rec[0]),
        "overhead": float(overhead[0]),
        "plain_cpu_s": float(best_plain[1]),
        "recorded_cpu_s": float(best_rec[1]),
        "cpu_overhead": float(overhead[1]),
        "per_row_us": float(overhead[0] * best_plain[0] / (steps + 1) * 1e6),
        "one_off_s": float(one_file[0] - best_rec[0]),
        "single_file_s": float(one_file[0]),
        "single_file_overhead": float(one_file[0] / np.min(single_plain, axis=0)[0] - 1.0),
        "rrd_bytes": sessions[0]["rrd_bytes"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="a few steps, once (smoke test)")
    parser.add_argument(
        "--seconds", type=float, default=20.0, help="simulated time per episode (default 20)"
    )
    parser.add_argument("--episodes", type=int, default=6, help="episodes per stream (>= 2)")
    parser.add_argument("--repeat", type=int, default=5, help="sessions (best of)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.episodes < 2:
        parser.error(f"--episodes must be >= 2, got {args.episodes}")
    seconds, episodes, repeat = (
        (0.5, 2, 1) if args.quick else (args.seconds, args.episodes, args.repeat)
    )
    results = [measure(dt, max(1, round(seconds / dt)), episodes, repeat) for dt in (0.05, 0.01)]
    for r in results:
        print(
            f"control_dt {r['control_dt']:g} s, {r['steps']} steps: plain {r['plain_s']:.3f} s, "
            f"recorded {r['recorded_s']:.3f} s per episode -> overhead "
            f"{100 * r['overhead']:+.1f} % (CPU {100 * r['cpu_overhead']:+.1f} %; "
            f"{r['per_row_us']:.0f} us per row, "
            f"{r['rrd_bytes'] / 1e6:.2f} MB); one-off {1e3 * r['one_off_s']:.1f} ms per stream; "
            f"one episode per file {100 * r['single_file_overhead']:+.1f} %"
        )
    if args.json:
        print(json.dumps({"results": results}, indent=2))


if __name__ == "__main__":
    main()
