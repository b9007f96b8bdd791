"""The ``waterrunner tune`` command: a hyperparameter search on Ray Tune with ASHA.

::

    waterrunner tune [--samples N] [--space NAME=JSON ...] [--grace-period N]
                     [--reduction-factor K] [--cpus-per-trial K] [--ray [ADDRESS]]
                     [--search-seed S] [the flags of waterrunner train ...]

Every trial is a ``waterrunner train`` run with the train flags given here and hyperparameters
drawn from the search space (:data:`waterrunner.tune.DEFAULT_SPACE`; ``--space`` replaces an
entry or adds one, e.g. ``--space 'n_epochs={"choice": [4, 8]}'``), evaluated on the
validation seeds; see :mod:`waterrunner.tune`. Prints the trials, best first, and the
``best.yml`` written. Needs the ``cluster`` and ``rl`` extras.
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from typing import Any

from waterrunner import runs
from waterrunner.cli._args import UsageError, api_errors, positive_int

__all__ = ["add_tune"]

_FLAGS = {
    "samples": "--samples",
    "space": "--space",
    "grace_period": "--grace-period",
    "reduction_factor": "--reduction-factor",
    "cpus_per_trial": "--cpus-per-trial",
    "address": "--ray",
    "search_seed": "--search-seed",
}


def add_tune(sub: Any) -> None:
    """Add ``tune`` to the top-level subparsers."""
    from waterrunner.tune import DEFAULT_SPACE, SPACE_KINDS

    space = ", ".join(f"{k} {v}" for k, v in DEFAULT_SPACE.items())
    p = sub.add_parser(
        "tune",
        help="search PPO's hyperparameters on Ray Tune (ASHA), write the best as YAML",
        description="Search the hyperparameters of training/hyperparams/<algo>.yml on Ray Tune: "
        "each trial a training run (the train flags below) evaluated on the validation seeds "
        f"(from {runs.VALIDATION_SEED}), the trailing ones stopped by ASHA; writes "
        "<out>/tune__<algo>__<time>/ with best.yml (a --hyperparams file), trials.csv and "
        f"Ray Tune's folder. Default space: {space}.",
    )
    p.add_argument("--samples", type=positive_int, default=8, metavar="N", help="trials in all")
    p.add_argument(
        "--space",
        action="append",
        type=runs.key_json,
        default=[],
        metavar="NAME=JSON",
        help=f"a search-space entry over the default ones (repeatable): {{kind: arguments}}, "
        f"kind one of {', '.join(SPACE_KINDS)}, e.g. 'n_epochs={{\"choice\": [4, 8]}}'; "
        '"--space NAME=null" drops NAME',
    )
    p.add_argument(
        "--grace-period",
        type=positive_int,
        default=None,
        metavar="N",
        help="steps a trial runs before ASHA may stop it (default: an eighth of --timesteps, "
        "at least --eval-freq)",
    )
    p.add_argument(
        "--reduction-factor",
        type=positive_int,
        default=3,
        metavar="K",
        help="ASHA keeps 1 trial in K at each rung",
    )
    p.add_argument(
        "--cpus-per-trial",
        type=positive_int,
        default=1,
        metavar="K",
        help="CPUs of each trial (its env threads)",
    )
    p.add_argument(
        "--ray",
        nargs="?",
        const="",
        default=None,
        metavar="ADDRESS",
        help="the Ray cluster (HOST:PORT or ray://HOST:PORT); default $RAY_ADDRESS, else a "
        "local Ray instance (started if none runs)",
    )
    p.add_argument(
        "--search-seed", type=int, default=0, metavar="S", help="seed of the search's draws"
    )
    runs.add_config_arguments(p)
    p.set_defaults(handler=_cmd_tune)


def _value(v: Any) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def _cmd_tune(args: argparse.Namespace) -> int:
    from waterrunner.tune import DEFAULT_SPACE, tune

    if args.timesteps is None:
        raise UsageError(args.prog, "give the steps of a trial: --timesteps N")
    space: dict[str, Any] = dict(DEFAULT_SPACE)
    for name, spec in args.space:
        if spec is None:
            space.pop(name, None)
        else:
            space[name] = spec
    with api_errors(args, {**runs.flags_of(), **_FLAGS}):
        config = runs.config_from_args(args)
        result = tune(
            config,
            samples=args.samples,
            space=space,
            grace_period=args.grace_period,
            reduction_factor=args.reduction_factor,
            cpus_per_trial=args.cpus_per_trial,
            address=args.ray or None,
            search_seed=args.search_seed,
            command=shlex.join(sys.orig_argv),
            progress=config.progress,
        )
    names = list(result.best)

    def key(t: dict[str, Any]) -> tuple[bool, float]:
        s = t["score"]
        return (not t["stopped_early"], s if math.isfinite(s) else -math.inf)

    print(f"{'steps':>9} {'score':>8} {'success':>8} {'COT':>6}  " + "  ".join(names))
    for t in sorted(result.trials, key=key, reverse=True):
        values = "  ".join(f"{_value(t[k]):>{len(k)}}" for k in names)
        print(
            f"{t['timesteps']:>9} {t['score']:>8.4f} {100 * t['success_rate']:>7.1f}% "
            f"{t['cot']:>6.2f}  {values}{'  (stopped by ASHA)' if t['stopped_early'] else ''}"
        )
    print(f"best: {result.best_file}")
    print(f"trials: {result.folder / 'trials.csv'}")
    return 0
