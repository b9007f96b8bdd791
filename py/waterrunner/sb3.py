"""stable-baselines3 over the native batch: :class:`Sb3VecEnv` adapts a ``WaterRunner-v0``
vector env to SB3's ``VecEnv`` (SB3 would otherwise wrap it in a ``DummyVecEnv`` of single
envs), and :func:`make_vec_env` builds one. Needs the ``rl`` extra (stable-baselines3).

SB3's conventions are Gymnasium's ``SAME_STEP`` autoreset: ``dones = terminated | truncated``;
for a finished env the returned observation is the first of its next episode, and its info is
the info of the step that ended the episode plus ``"terminal_observation"``;
``info["TimeLimit.truncated"]`` is ``truncated and not terminated``. Two traps are avoided on
purpose (and tested): every step returns a fresh observation array (PPO keeps a reference to
the last one, so a reused buffer would silently shift its rollout buffer), and the rewards are
a writable float32 array (PPO adds the bootstrap value in place on a timeout).

>>> from stable_baselines3 import PPO
>>> from waterrunner.sb3 import make_vec_env
>>> venv = make_vec_env(4, seed=0, terrain="water", control_dt=0.01)
>>> model = PPO("MlpPolicy", venv, n_steps=16, batch_size=32, n_epochs=1, device="cpu")
>>> model = model.learn(64)
>>> venv.close()
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv, VecMonitor
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvStepReturn

from waterrunner.envs import ENV_ID, WaterRunnerVectorEnv
from waterrunner.envs._common import INFO_KEYS
from waterrunner.errors import InvalidParameterError

__all__ = ["Sb3VecEnv", "make_vec_env"]


class Sb3VecEnv(VecEnv):
    """An SB3 ``VecEnv`` over a Gymnasium vector env of ``WaterRunner-v0``.

    Args:
        env: The vector env, e.g. ``gymnasium.make_vec("WaterRunner-v0", num_envs=N, ...)``.
            A bare :class:`~waterrunner.envs.vector.WaterRunnerVectorEnv` is switched to
            ``AutoresetMode.SAME_STEP``; a wrapped one must already use it.

    Raises:
        InvalidParameterError: if ``env`` is wrapped and not in ``SAME_STEP`` mode.
    """

    def __init__(self, env: gymnasium.vector.VectorEnv) -> None:
        if isinstance(env, WaterRunnerVectorEnv):
            if env.autoreset_mode is not AutoresetMode.SAME_STEP:
                env.set_autoreset_mode(AutoresetMode.SAME_STEP)
        elif env.metadata.get("autoreset_mode") is not AutoresetMode.SAME_STEP:
            raise InvalidParameterError(
                "env: a wrapped vector env must use autoreset_mode=AutoresetMode.SAME_STEP, got "
                f"{env.metadata.get('autoreset_mode')!r}"
            )
        self.vector_env = env
        self._actions: np.ndarray | None = None
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)

    def _info_list(self, info: dict[str, Any]) -> list[dict[str, Any]]:
        """Gymnasium's dict of arrays as SB3's list of per-env dicts (masked keys only)."""
        columns = []
        for key, value in info.items():
            if key.startswith("_") or key in ("final_obs", "final_info"):
                continue
            mask = info.get(f"_{key}")
            columns.append((key, np.asarray(value).tolist(), mask))
        out: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for key, values, mask in columns:
            for i, d in enumerate(out):
                if mask is None or mask[i]:
                    d[key] = values[i]
        return out

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        if any(self._options):
            if any(o != self._options[0] for o in self._options):
                raise InvalidParameterError("options: all envs must get the same reset options")
            options: dict[str, Any] | None = dict(self._options[0])
        else:
            options = None
        obs, info = self.vector_env.reset(seed=seeds, options=options)
        self.reset_infos = self._info_list(info)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise gymnasium.error.NoAsyncCallError("step_wait() without step_async()")
        actions, self._actions = self._actions, None
        obs, rewards, terminated, truncated, info = self.vector_env.step(actions)
        dones = np.logical_or(terminated, truncated)
        infos = self._info_list(info)
        if dones.any():
            final = self._info_list(info["final_info"])
            for i in np.flatnonzero(dones):
                self.reset_infos[i] = infos[i]
                infos[i] = {**final[i], "terminal_observation": info["final_obs"][i]}
        for i, d in enumerate(infos):
            d["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        rewards = np.array(rewards, dtype=np.float32)  # a writable copy: PPO adds to it in place
        return obs, rewards, dones, infos

    def close(self) -> None:
        self.vector_env.close()

    def _count(self, indices: VecEnvIndices) -> int:
        return len(list(self._get_indices(indices)))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The vector env's attribute, once per index (the envs share one configuration)."""
        return [getattr(self.vector_env, attr_name)] * self._count(indices)

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set an attribute of the vector env (for all envs at once)."""
        setattr(self.vector_env, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        """Call a method of the vector env once; its result is repeated per index."""
        result = getattr(self.vector_env, method_name)(*method_args, **method_kwargs)
        return [result] * self._count(indices)

    def env_is_wrapped(
        self, wrapper_class: type[gymnasium.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        """Always False: there are no single envs to wrap."""
        return [False] * self._count(indices)

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs


def make_vec_env(
    num_envs: int = 1,
    *,
    seed: int | None = None,
    max_episode_steps: int | None = None,
    num_threads: int | None = None,
    monitor: bool = True,
    info_keywords: Iterable[str] = ("is_success",),
    **env_kwargs: Any,
) -> VecEnv:
    """``num_envs`` robots of ``WaterRunner-v0`` as one SB3 ``VecEnv``, like SB3's own
    ``make_vec_env`` but over the native batch.

    Args:
        num_envs: Number of robots.
        seed: Env i's first reset uses ``seed + i`` (SB3's ``VecEnv.seed``); None: random.
        max_episode_steps: Time limit (control steps); None: the registered 400.
        num_threads: Threads of a dedicated pool for the batch; None: rayon's global pool.
        monitor: Wrap in ``VecMonitor`` (episode return, length and time in
            ``info["episode"]``, what SB3's logger and ``evaluate_policy`` read).
        info_keywords: Keys of the final step's info that ``VecMonitor`` copies into its
            episode record (default: ``is_success``).
        **env_kwargs: The env's arguments (``terrain``, ``reward``, ``params``, …).

    Returns:
        The VecEnv (a ``VecMonitor`` over an :class:`Sb3VecEnv` when ``monitor``).
    """
    extra: dict[str, Any] = {}
    if max_episode_steps is not None:
        extra["max_episode_steps"] = max_episode_steps
    vector = gymnasium.make_vec(
        ENV_ID,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode=AutoresetMode.SAME_STEP,
        num_threads=num_threads,
        **extra,
        **env_kwargs,
    )
    venv: VecEnv = Sb3VecEnv(vector)
    if seed is not None:
        venv.seed(seed)
    if monitor:
        unknown = sorted(set(info_keywords) - set(INFO_KEYS))
        if unknown:
            raise InvalidParameterError(f"info_keywords: unknown info keys {unknown}")
        venv = VecMonitor(venv, info_keywords=tuple(info_keywords))
    return venv
