"""A Gymnasium wrapper that records every n-th episode of a ``WaterRunner-v0`` env to Rerun,
e.g. around the evaluation env of a training run::

    env = RecordEpisodes(gym.make("WaterRunner-v0", terrain="water"), "runs/eval", every=10)
    # stable_baselines3.common.callbacks.EvalCallback(env, ...) records episodes 0, 10, 20, ...
    env.close()  # finishes runs/eval/episodes.rrd

All the recorded episodes go into one Rerun recording, opened at the first of them: the file
``{directory}/{filename}`` and/or a stream to a running viewer (``connect``). Its sinks and
blueprint are set up once; each episode is on its own timeline, ``{name_prefix}-{episode:04d}``
(:mod:`waterrunner.viz.recording`), and they follow one another on ``sim_time``. Recording only
reads the env: the episodes are the same as without the wrapper. Needs the ``viz`` extra.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium
import numpy as np
import rerun as rr

from waterrunner.viz.recording import EpisodeRecorder, open_stream

__all__ = ["RecordEpisodes"]


class RecordEpisodes(gymnasium.Wrapper[np.ndarray, np.ndarray, np.ndarray, np.ndarray]):
    """Record the episodes of ``env`` (a single ``WaterRunner-v0`` env, wrapped or not) that
    ``episode_trigger(episode_index)`` picks — by default every ``every``-th, starting with the
    first — into ``directory / filename`` and/or a viewer at the gRPC url ``connect``, one
    recording for them all; :meth:`close` finishes it.

    ``flush_every`` (rows) sends a live viewer what is buffered that often (default: 20 when
    connected, else once per episode). :attr:`path` is the file (or None), :attr:`recorded`
    lists the recorded episodes' timelines.
    """

    def __init__(
        self,
        env: gymnasium.Env,
        directory: str | Path | None = None,
        *,
        every: int = 1,
        episode_trigger: Callable[[int], bool] | None = None,
        connect: str | None = None,
        filename: str = "episodes.rrd",
        name_prefix: str = "episode",
        flush_every: int | None = None,
    ) -> None:
        super().__init__(env)
        if directory is None and connect is None:
            raise ValueError("RecordEpisodes needs a directory, a viewer to connect to, or both")
        if every < 1:
            raise ValueError(f"every must be >= 1, got {every}")
        self.path = None if directory is None else Path(directory) / filename
        self.episode_trigger = episode_trigger or (lambda episode: episode % every == 0)
        self.connect = connect
        self.name_prefix = name_prefix
        self.flush_every = flush_every if flush_every is not None else (20 if connect else None)
        self.episode = -1
        #: The recorded episodes' timelines, in order.
        self.recorded: list[str] = []
        self._stream: rr.RecordingStream | None = None
        self._recorder: EpisodeRecorder | None = None
        self._step = 0
        self._closed = False

    def _finish(self) -> None:
        if self._recorder is not None:
            self._recorder.close()
            self._recorder = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if self._closed:
            raise RuntimeError("RecordEpisodes is closed (its recording is finished)")
        self._finish()
        obs, info = self.env.reset(seed=seed, options=options)
        self.episode += 1
        self._step = 0
        if self.episode_trigger(self.episode):
            if self._stream is None:
                self._stream = open_stream(self.path, connect=self.connect, name=self.name_prefix)
            name = f"{self.name_prefix}-{self.episode:04d}"
            core = self.env.unwrapped
            self._recorder = EpisodeRecorder(
                self._stream, core.track(), episode=name, flush_every=self.flush_every
            )
            self._recorder.add(0, core.render_record(), obs, 0.0, info)
            self.recorded.append(name)
        return obs, info

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._step += 1
        if self._recorder is not None:
            self._recorder.add(
                self._step, self.env.unwrapped.render_record(), obs, float(reward), info
            )
            if terminated or truncated:
                self._finish()
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        """Finish the recording (its file complete) and close the env."""
        self._finish()
        if self._stream is not None:
            self._stream.disconnect()
            self._stream = None
        self._closed = True
        super().close()
