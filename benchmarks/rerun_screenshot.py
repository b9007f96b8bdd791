"""The README's screenshot of a recording in the real Rerun viewer: records ``make demo``'s
episode, the shipped policy from rest on the first held-out mixed track (its first 3 s: across
the ground and the beach, onto the water), opens it in ``rerun`` with the default blueprint set
to show the last step, and has the viewer save a screenshot. The episode is cut at the step of
its second half with the largest water forces (read back from a first recording of the whole
3 s), so that the picture shows them.

    DISPLAY=:99 .venv/bin/python benchmarks/rerun_screenshot.py [--out FILE.png]

Needs an X display: without a screen, Debian's ``xvfb`` and ``mesa-vulkan-drivers``
(``apt-get install xvfb mesa-vulkan-drivers``) and ``Xvfb :99 -screen 0 1280x800x24 &``;
the viewer then renders with software Vulkan (llvmpipe). ``RUST_LOG=error`` keeps the
viewer's start-up notices out of the picture.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import rerun.blueprint as rrb
from PIL import Image
from rerun.chunk import RrdReader

from waterrunner.cli import main as waterrunner
from waterrunner.viz.recording import APPLICATION_ID, default_blueprint

HERE = Path(__file__).resolve().parent


def strongest_water_step(rrd: Path, first: int) -> int:
    """The step, from ``first`` on, at which the water forces' arrows are longest in all."""
    length: dict[int, float] = {}
    for chunk in RrdReader(str(rrd)).stream().to_chunks():
        batch = chunk.to_record_batch()
        if chunk.entity_path == "/world/forces/water" and "step" in batch.schema.names:
            vectors = batch.column("Arrows3D:vectors").to_pylist()
            for step, arrows in zip(batch.column("step").to_pylist(), vectors, strict=True):
                norms = np.linalg.norm(np.array(arrows).reshape(-1, 3), axis=1)
                length[step] = length.get(step, 0.0) + float(norms.sum())
    return max((s for s in length if s >= first), key=lambda s: (length[s], s))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=HERE / "figures" / "rerun_episode.png")
    parser.add_argument("--policy", default="pretrained", help="as `waterrunner record` takes it")
    parser.add_argument("--steps", type=int, default=60, help="control steps (0.05 s each)")
    args = parser.parse_args()
    if not os.environ.get("DISPLAY"):
        sys.exit("rerun_screenshot.py: no DISPLAY (start Xvfb, see the docstring)")
    with tempfile.TemporaryDirectory() as tmp:
        rrd = Path(tmp) / "episode.rrd"
        argv = ["record", "--policy", args.policy, "--terrain", "mixed", "--seed", "1000000"]
        argv += ["--out", str(rrd)]
        if waterrunner([*argv, "--max-steps", str(args.steps)]) != 0:
            sys.exit("rerun_screenshot.py: recording failed")
        last = strongest_water_step(rrd, args.steps // 2)
        if waterrunner([*argv, "--max-steps", str(last)]) != 0:
            sys.exit("rerun_screenshot.py: recording failed")
        # The default blueprint, with the time cursor on the last step.
        blueprint = rrb.Blueprint(
            default_blueprint().root_container,
            rrb.TimePanel(timeline="sim_time", state="collapsed", play_state="following"),
            collapse_panels=True,
        )
        rbl = Path(tmp) / "last_step.rbl"
        blueprint.save(APPLICATION_ID, rbl)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        rerun = Path(sys.executable).with_name("rerun")
        env = {**os.environ, "RUST_LOG": "error", "XDG_RUNTIME_DIR": tmp}
        cmd = [str(rerun), "--port", "9880", "--window-size", "1200x700"]
        cmd += ["--screenshot-to", str(args.out), str(rrd), str(rbl)]
        subprocess.run(cmd, env=env, check=True, timeout=300)
    # The viewer shoots at twice the window size; keep the README's picture small.
    with Image.open(args.out) as shot:
        shot.convert("RGB").resize((1200, 700), Image.LANCZOS).save(args.out, optimize=True)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
