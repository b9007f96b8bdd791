"""Golden checksums: a few fixed episodes hash to the committed SHA-256 of their bytes on every
machine (README, "Reproducibility").

Each episode's checksum covers every number it produced, bit for bit: the planar run's arrays
(float64), and for the spatial robot each control step's observation (float32), reward,
flags and info columns (float64). The physics calls no platform math library (env-core's
`math` module) and the shipped policy runs the core's float64 forward pass, so a machine that
disagrees has found a real difference — a compiler, a dependency or a change of the code — not
noise. After a change that is meant to alter the numbers, regenerate with

    python tests/test_golden.py --write

and say why in the commit.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from waterrunner import planar, runs
from waterrunner.envs.vector import WaterRunnerVectorEnv
from waterrunner.viz.policies import FixedGait

GOLDEN = Path(__file__).with_name("golden.json")
#: Control steps of each spatial episode (10 s at the env's 0.05 s).
STEPS = 200


def _digest(parts: list[np.ndarray]) -> str:
    h = hashlib.sha256()
    for a in parts:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _planar_trot() -> str:
    run = planar.simulate(ei=7.65e-4, freq_hz=3.0, duration=2.0, friction="paper")
    fields = ("t", "x", "y", "vx", "vy", "theta_t", "theta_dot_t", "crank_angle", "fx", "fy")
    return _digest([getattr(run, f) for f in fields])


def _spatial(policy: Callable[[np.ndarray], np.ndarray], terrain: str, seeds: int = 2) -> str:
    env = WaterRunnerVectorEnv(
        seeds, terrain=terrain, autoreset_mode=AutoresetMode.DISABLED, num_threads=1
    )
    try:
        obs, _ = env.reset(seed=runs.EVAL_SEED)
        parts = [obs]
        for _ in range(STEPS):
            obs, reward, terminated, truncated, info = env.step(policy(obs))
            parts += [obs, np.asarray(reward, np.float64), terminated, truncated]
            for key in sorted(info):
                value = np.asarray(info[key])
                if value.dtype.kind in "fiub" and not key.startswith("_"):
                    parts.append(value)
            if np.all(terminated | truncated):
                break
        return _digest(parts)
    finally:
        env.close()


def _pretrained(terrain: str) -> str:
    from waterrunner.evaluation import load_learned_policy

    return _spatial(load_learned_policy("pretrained").policy, terrain)


#: name → what computes its checksum.
EPISODES: dict[str, Callable[[], str]] = {
    "planar trot 3 Hz, EI 7.65e-4, stick/slip, 2 s": _planar_trot,
    "spatial ground, trot@7": lambda: _spatial(FixedGait("trot", 7.0), "ground"),
    "spatial water, trot@11": lambda: _spatial(FixedGait("trot", 11.0), "water"),
    "spatial mixed, bound@10": lambda: _spatial(FixedGait("bound", 10.0), "mixed"),
    "pretrained, mixed, held-out seeds 1000000-1000001": lambda: _pretrained("mixed"),
}


def test_every_episode_has_a_committed_checksum():
    assert set(json.loads(GOLDEN.read_text())["sha256"]) == set(EPISODES)


@pytest.mark.parametrize("name", list(EPISODES))
def test_the_episode_hashes_to_its_golden_checksum(name):
    want = json.loads(GOLDEN.read_text())["sha256"][name]
    assert EPISODES[name]() == want, (
        f"{name}: the numbers differ from the committed ones on this machine (see the module "
        "docstring)"
    )


#: A CPU without AVX, AVX2 or FMA, emulated (qemu-user): where glibc's libm takes other code
#: paths than on a current x86-64 (its FMA variants), and with them the old core's numbers
#: differed in three of the four fixed-gait episodes.
OLD_CPU = "Nehalem"


@pytest.mark.skipif(
    shutil.which("qemu-x86_64") is None, reason="needs qemu-user (.ci/run installs it)"
)
def test_the_checksums_hold_on_an_emulated_cpu_without_avx_or_fma():
    done = subprocess.run(
        ["qemu-x86_64", "-cpu", OLD_CPU, sys.executable, __file__, "--check"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_checksum_sees_a_last_bit():
    a = np.zeros(3)
    b = a.copy()
    b[1] = np.nextafter(0.0, 1.0)
    assert _digest([a]) != _digest([b])


if __name__ == "__main__":
    if sys.argv[1:] not in (["--write"], ["--check"]):
        sys.exit("usage: python tests/test_golden.py --write | --check")
    sums = {name: compute() for name, compute in EPISODES.items()}
    if sys.argv[1] == "--write":
        GOLDEN.write_text(json.dumps({"sha256": sums}, indent=1) + "\n")
        print(json.dumps(sums, indent=1))
    else:
        want = json.loads(GOLDEN.read_text())["sha256"]
        bad = [name for name in EPISODES if sums[name] != want[name]]
        print("\n".join(f"differs: {name}" for name in bad) or "all checksums hold")
        sys.exit(1 if bad else 0)
