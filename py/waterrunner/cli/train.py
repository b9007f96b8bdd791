"""The ``waterrunner train`` command: gait learning, the same run as ``python training/ppo.py``.

::

    waterrunner train [--algo ppo|sac] [--timesteps N] [--seed S] [--num-envs N] [--out runs/]
                      [--hyperparams FILE.yml] [--hyperparam KEY=JSON ...]
                      [--env-kwarg KEY=JSON ...] [--eval-freq N] [--eval-episodes N] ...
                      [--seeds N] [--ray [ADDRESS]] [--cache DIR]

The flags are the fields of :class:`waterrunner.runs.TrainConfig`; the run is
:func:`waterrunner.train.train` (see there for what it does and the run folder it writes).
``--seeds N`` trains seeds S … S+N-1 (:func:`waterrunner.train.train_seeds`), here one after
the other or, with ``--ray``, one Ray task per seed. Prints the run folder(s). Torch and
stable-baselines3 (the ``rl`` extra) are imported only by the handler.
"""

from __future__ import annotations

import argparse
from typing import Any

from waterrunner import runs
from waterrunner.cli._args import (
    EXECUTION_FLAGS,
    UsageError,
    add_execution_options,
    api_errors,
    executor_from,
    positive_int,
)

__all__ = ["add_train"]


def add_train(sub: Any) -> None:
    """Add ``train`` to the top-level subparsers."""
    p = sub.add_parser(
        "train",
        help="learn a gait with stable-baselines3 PPO or SAC (a run folder under --out)",
        description="Train a policy on WaterRunner-v0 with stable-baselines3 (PPO, or SAC), "
        "hyperparameters from training/hyperparams/<algo>.yml, evaluated on held-out seeds "
        f"(from {runs.EVAL_SEED}) during training; writes "
        "<out>/<env>__<algo>__<seed>__<time>/ with config.yml, command.txt, model.zip, "
        "vecnormalize.pkl, progress.csv and curves.png.",
    )
    runs.add_config_arguments(p)
    p.add_argument(
        "--seeds",
        type=positive_int,
        default=1,
        metavar="N",
        help="train N runs, seeds S … S+N-1 (--seed S), each as it would train alone",
    )
    add_execution_options(p, "training run")
    p.set_defaults(handler=_cmd_train)


def _cmd_train(args: argparse.Namespace) -> int:
    try:
        from waterrunner.train import train
    except ImportError as err:  # the rl extra is missing
        message = f"needs the rl extra (pip install 'waterrunner[rl]'): {err}"
        raise UsageError(args.prog, message) from None
    with api_errors(args, {**runs.flags_of(), "seeds": "--seeds", **EXECUTION_FLAGS}):
        config = runs.config_from_args(args)
        if args.seeds == 1 and args.ray is None and args.cache is None:
            run_dirs = [train(config)]
        else:
            from waterrunner.train import train_seeds

            run_dirs = train_seeds(config, args.seeds, executor_from(args))
    for run_dir in run_dirs:
        print(run_dir)
    return 0
