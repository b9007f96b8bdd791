"""The ``waterrunner baselines`` command: the fixed-gait baselines of ``WaterRunner-v0``.

::

    waterrunner baselines [--terrain ground|water|mixed|all] [--episodes N] [--seed S]
                          [--gaits GAIT ...] [--freqs 1:12] [--threads K] [--max-steps N]
                          [--switch auto|none|GROUND@HZ,WATER@HZ] [--param NAME=VALUE ...]
                          [--ray [ADDRESS]] [--cache DIR] [--out DIR] [--quiet] [--json]

Every gait of ``--gaits`` at every frequency of ``--freqs`` runs ``--episodes`` episodes on
each terrain (env i seeded ``--seed`` + i: the same tracks for every gait), then the
surface-switching baseline (the best ground gait while the body is over ground, the best water
gait over water; :data:`waterrunner.baselines.SELECTION_RULE`). Prints one markdown table per
terrain (``--json``: everything as JSON, per-episode numbers included); ``--out DIR`` also
writes ``baselines.md``, ``baselines.json`` and the heat map ``baselines.png``. A progress bar
goes to stderr unless ``--quiet``. ``--ray`` runs the evaluations on Ray, ``--cache DIR``
resumes an interrupted grid (:mod:`waterrunner.execution`). The definitions are those of
:mod:`waterrunner.baselines`.

Matplotlib is imported only when ``--out`` is given.
"""

from __future__ import annotations

import argparse
from typing import Any

from waterrunner.baselines import DEFAULT_FREQS, DEFAULT_GAITS, TERRAINS, SurfaceSwitching
from waterrunner.cli._args import (
    EXECUTION_FLAGS,
    add_execution_options,
    add_param_option,
    add_report_options,
    api_errors,
    executor_from,
    freq_list,
    gait_list,
    out_dir,
    positive_int,
    report,
    seed_value,
)
from waterrunner.errors import InvalidParameterError
from waterrunner.viz.policies import FixedGait

__all__ = ["add_baselines"]

#: API argument names → this command's flags, for error messages.
_FLAGS = {
    "episodes": "--episodes",
    "seed": "--seed",
    "gaits": "--gaits",
    "freqs": "--freqs",
    "terrains": "--terrain",
    "num_threads": "--threads",
    "max_episode_steps": "--max-steps",
    "out_dir": "--out",
}


def add_grid_options(p: argparse.ArgumentParser, purpose: str) -> None:
    """``--gaits`` and ``--freqs``: the fixed-gait grid (``purpose`` ends each help line)."""
    p.add_argument(
        "--gaits",
        type=gait_list,
        nargs="+",
        default=[list(DEFAULT_GAITS)],
        metavar="GAIT",
        help=f"gaits{purpose}, space or comma separated (default: trot pace bound pronk)",
    )
    p.add_argument(
        "--freqs",
        type=freq_list,
        nargs="+",
        default=[list(DEFAULT_FREQS)],
        metavar="HZ",
        help=f"running frequencies{purpose}, Hz: START:STOP[:STEP] or a,b,c, within 1-12 "
        "(default: 1:12)",
    )


def _switch(text: str) -> str | SurfaceSwitching:
    if text in ("auto", "none"):
        return text
    ground, sep, water = text.partition(",")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected auto, none or GROUND@HZ,WATER@HZ, got {text!r}")
    try:
        return SurfaceSwitching(FixedGait.parse(ground.strip()), FixedGait.parse(water.strip()))
    except InvalidParameterError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def add_baselines(sub: Any) -> None:
    """Add ``baselines`` to the top-level subparsers."""
    from waterrunner.envs import MAX_EPISODE_STEPS

    p = sub.add_parser(
        "baselines",
        help="fixed-gait baselines: gait x frequency x terrain, and surface switching",
        description="Evaluate trot, pace, bound and pronk at fixed frequencies, and a policy "
        "switching between the best ground and the best water gait on the observed surface, "
        "on the same seeded tracks: success rate, progress, speed, electrical cost of "
        "transport, failure modes and where they happen.",
    )
    p.add_argument(
        "--terrain",
        choices=(*TERRAINS, "all"),
        default="all",
        help="track(s) to evaluate on (mixed: ground, water, ground with lengths drawn per "
        "episode; default: all)",
    )
    p.add_argument(
        "--episodes",
        type=positive_int,
        default=64,
        metavar="N",
        help="episodes per policy (default: 64)",
    )
    p.add_argument(
        "--seed",
        type=seed_value,
        default=0,
        metavar="S",
        help="env i is reset with SEED + i (default: 0)",
    )
    add_grid_options(p, "")
    p.add_argument(
        "--threads",
        type=positive_int,
        default=None,
        metavar="K",
        help="threads of each batch (default: one per core; results do not depend on it)",
    )
    p.add_argument(
        "--max-steps",
        type=positive_int,
        default=MAX_EPISODE_STEPS,
        metavar="N",
        help=f"time limit in control steps of 0.05 s (default: {MAX_EPISODE_STEPS}, 20 s)",
    )
    p.add_argument(
        "--switch",
        type=_switch,
        default="auto",
        metavar="auto|none|GROUND@HZ,WATER@HZ",
        help="surface-switching baseline: auto picks its gaits from the ground and water "
        "results (running those terrains too), none skips it, or give them (default: auto)",
    )
    add_param_option(p, "override a robot parameter (repeatable; see `waterrunner params`)")
    add_execution_options(p, "evaluation")
    add_report_options(p, "baselines")
    p.set_defaults(handler=_cmd_baselines)


def _cmd_baselines(args: argparse.Namespace) -> int:
    from pathlib import Path

    from waterrunner.baselines import grid

    out = out_dir(args)
    terrains = TERRAINS if args.terrain == "all" else (args.terrain,)
    switching: bool | SurfaceSwitching = (
        args.switch if isinstance(args.switch, SurfaceSwitching) else args.switch == "auto"
    )
    params = dict(args.param or [])
    with api_errors(args, {**_FLAGS, **EXECUTION_FLAGS}, params):
        result = grid(
            gaits=[g for group in args.gaits for g in group],
            freqs=[f for group in args.freqs for f in group],
            terrains=terrains,
            episodes=args.episodes,
            seed=args.seed,
            switching=switching,
            num_threads=args.threads,
            max_episode_steps=args.max_steps,
            env_kwargs={"params": params} if params else None,
            progress=not args.quiet,
            executor=executor_from(args),
        )

    def plot(path: Path) -> None:
        from waterrunner.baselines import plot_heatmap

        plot_heatmap(result, path)

    return report(args, "baselines", result.to_dict(), result.markdown(), out, plot)
