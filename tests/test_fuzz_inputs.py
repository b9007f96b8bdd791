"""A small sample of ``benchmarks/fuzz_inputs.py``: 50 randomised episodes with the physics
step at its bound (``_core.MAX_DT``) and random control steps up to 1 s end none ``diverged``
and yield nothing non-finite; and its long mode runs (finite outputs, flat memory)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "fuzz_inputs.py"


def fuzz(*args: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-W", "error", str(SCRIPT), "--quiet", "--json", *args],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert out.returncode in (0, 1), out.stderr
    return json.loads(out.stdout)


def test_fifty_episodes_at_the_bound_of_dt_none_diverged():
    result = fuzz("--episodes", "50", "--at-bound", "--seed", "1")
    assert result["episodes"] == 50 and result["at_bound"]
    assert result["ends"]["diverged"] == 0, result["failures"]
    assert result["ok"], result["failures"]
    assert sum(result["ends"].values()) == 50


def test_the_long_fuzz_runs_and_keeps_its_memory():
    result = fuzz("--long", "--steps", "20000", "--num-envs", "16", "--steps-per-config", "100")
    assert result["env_steps"] >= 20000 and result["configurations"] >= 10
    assert result["ok"], result["failures"]
