"""Train a gait on WaterRunner-v0 with stable-baselines3 PPO (or SAC: ``--algo sac``).

    python training/ppo.py [--algo ppo|sac] [--timesteps N] [--seed S] [--num-envs N]
                           [--out runs/] [--hyperparam KEY=JSON ...] [--env-kwarg KEY=JSON ...]

Hyperparameters: training/hyperparams/<algo>.yml. The run goes to
runs/<env>__<algo>__<seed>__<YYYYmmdd-HHMMSS>/ (config.yml, command.txt, model.zip,
vecnormalize.pkl, progress.csv, curves.png); `waterrunner evaluate --policy RUN_DIR` compares
it with the fixed-gait baselines. ``waterrunner train`` is the same command.

The script itself, read top to bottom, is ``py/waterrunner/train.py``: it lives in the
package so that the installed ``waterrunner train`` can run it (this file is not installed).
"""

import sys

from waterrunner.train import main

if __name__ == "__main__":
    sys.exit(main())
