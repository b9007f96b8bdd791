"""Gymnasium environments: ``WaterRunner-v0`` (single env and native vector env).

``import waterrunner`` registers the id, so ``gymnasium.make("WaterRunner-v0", ...)`` and
``gymnasium.make_vec("WaterRunner-v0", num_envs=N, ...)`` work (and so does the
``"waterrunner:WaterRunner-v0"`` form, which imports the package first).
"""

from __future__ import annotations

import gymnasium

from waterrunner.envs.vector import WaterRunnerVectorEnv
from waterrunner.envs.water_runner_v0 import WaterRunnerEnv

__all__ = ["ENV_ID", "MAX_EPISODE_STEPS", "WaterRunnerEnv", "WaterRunnerVectorEnv", "register_envs"]

#: The registered id.
ENV_ID = "WaterRunner-v0"
#: The registered time limit (control steps): 20 s at the default control step of 0.05 s.
MAX_EPISODE_STEPS = 400


def register_envs() -> None:
    """Register ``WaterRunner-v0`` with Gymnasium (once; later calls do nothing)."""
    if ENV_ID in gymnasium.registry:
        return
    gymnasium.register(
        id=ENV_ID,
        entry_point="waterrunner.envs.water_runner_v0:WaterRunnerEnv",
        vector_entry_point="waterrunner.envs.vector:WaterRunnerVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
