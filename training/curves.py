"""Learning curves of several runs side by side: held-out success rate and electrical cost of
transport against env steps, one line per run (e.g. the three training seeds of the README).

    python training/curves.py RUN_DIR [RUN_DIR ...] --out benchmarks/figures/learning_curves.png
                              [--cot-line 7.5 --cot-label "best fixed gait bound@10"]

Each run folder's ``progress.csv`` (written by ``waterrunner train``) holds one row per
evaluation on the held-out seeds.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from matplotlib.figure import Figure

from waterrunner.paper._common import save_figure


def _rows(run: Path) -> list[dict[str, float]]:
    with (run / "progress.csv").open(newline="") as f:
        return [{k: float(v) for k, v in row.items() if v != ""} for row in csv.DictReader(f)]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.png")
    p.add_argument("--cot-line", type=float, help="a reference cost of transport to draw")
    p.add_argument("--cot-label", default="reference", help="its legend entry")
    args = p.parse_args(argv)
    fig = Figure(figsize=(10, 4), layout="constrained")
    success, cot = fig.subplots(1, 2, sharex=True)
    for run in args.runs:
        rows = _rows(run)
        steps = [r["timesteps"] for r in rows]
        label = run.name.split("__")[2] if run.name.count("__") >= 2 else run.name
        success.plot(steps, [100 * r["eval_success_rate"] for r in rows], label=f"seed {label}")
        cot.plot(steps, [r.get("eval_cot", float("nan")) for r in rows], label=f"seed {label}")
    if args.cot_line is not None:
        cot.axhline(args.cot_line, color="k", ls="--", lw=1, label=args.cot_label)
    success.set_ylabel("held-out success, %")
    success.set_ylim(0, 102)
    cot.set_ylabel("electrical cost of transport")
    cot.set_ylim(0, None)
    for ax in (success, cot):
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower right" if ax is success else "upper right")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
