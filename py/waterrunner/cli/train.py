"""The ``waterrunner train`` command: gait learning, the same run as ``python training/ppo.py``.

::

    waterrunner train [--algo ppo|sac] [--timesteps N] [--seed S] [--num-envs N] [--out runs/]
                      [--hyperparams FILE.yml] [--hyperparam KEY=JSON ...]
                      [--env-kwarg KEY=JSON ...] [--eval-freq N] [--eval-episodes N] ...

The flags are the fields of :class:`waterrunner.runs.TrainConfig`; the run is
:func:`waterrunner.train.train` (see there for what it does and the run folder it writes).
Prints the run folder. Torch and stable-baselines3 (the ``rl`` extra) are imported only by the
handler.
"""

from __future__ import annotations

import argparse
from typing import Any

from waterrunner import runs
from waterrunner.cli._args import UsageError, api_errors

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
    p.set_defaults(handler=_cmd_train)


def _cmd_train(args: argparse.Namespace) -> int:
    try:
        from waterrunner.train import train
    except ImportError as err:  # the rl extra is missing
        message = f"needs the rl extra (pip install 'waterrunner[rl]'): {err}"
        raise UsageError(args.prog, message) from None
    with api_errors(args, runs.flags_of()):
        config = runs.config_from_args(args)
        run_dir = train(config)
    print(run_dir)
    return 0
