"""``benchmarks/env_speed.py --quick`` runs end to end (so the README's command keeps working)
and reports every figure as JSON."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "env_speed.py"


def test_env_speed_quick_run():
    out = subprocess.run(
        [sys.executable, "-W", "error", str(SCRIPT), "--quick", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    ).stdout
    results = json.loads(out[out.index("\n{") :])
    assert [r["num_envs"] for r in results["overhead"]] == [1, 4]
    assert all(r["raw_env_steps_per_s"] > 0 for r in results["overhead"])
    assert results["ppo"] is None or results["ppo"]["fps"] > 0
    assert results["sim_rate"]["waterrunner"] > 0
