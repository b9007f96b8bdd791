"""waterrunner: simulator and gait-learning stack for the basilisk-inspired water runner robot.

The physics lives in the Rust core (``waterrunner._core``); this package converts arrays and
errors and adds analysis, figures, the Gymnasium environment ``WaterRunner-v0`` (registered on
import; :mod:`waterrunner.envs`), a stable-baselines3 adapter (:mod:`waterrunner.sb3`, needs
the ``rl`` extra) and the ``waterrunner`` command line.
"""

from __future__ import annotations

from waterrunner import planar, stability
from waterrunner._core import (
    ACTION_DIM,
    ACTION_NAMES,
    OBS_DIM,
    OBS_NAMES,
    __version__,
    config_schema,
    default_env_config,
    default_params,
)
from waterrunner.envs import ENV_ID, WaterRunnerEnv, WaterRunnerVectorEnv, register_envs
from waterrunner.errors import InvalidParameterError, SimulationDivergedError, WaterrunnerError

register_envs()

__all__ = [
    "ACTION_DIM",
    "ACTION_NAMES",
    "ENV_ID",
    "OBS_DIM",
    "OBS_NAMES",
    "InvalidParameterError",
    "SimulationDivergedError",
    "WaterRunnerEnv",
    "WaterRunnerVectorEnv",
    "WaterrunnerError",
    "__version__",
    "config_schema",
    "default_env_config",
    "default_params",
    "planar",
    "stability",
]
