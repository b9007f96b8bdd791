"""The fixed gaits (``"trot@9"``: the gait's phase offsets at a frequency) as policies: each maps
an observation (or a batch of them) to an action of ``WaterRunner-v0``. Learned policies are
loaded by :func:`waterrunner.evaluation.load_learned_policy`."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from waterrunner import _core
from waterrunner.errors import InvalidParameterError

__all__ = ["GAITS", "FixedGait"]

#: Phase offsets (rad) of FR, HL, HR relative to FL for each named gait (env-core's
#: ``Command::trot`` etc.).
GAITS: dict[str, tuple[float, float, float]] = {
    "trot": (math.pi, math.pi, 0.0),
    "pace": (math.pi, 0.0, math.pi),
    "bound": (0.0, math.pi, math.pi),
    "pronk": (0.0, 0.0, 0.0),
}


@dataclass(frozen=True)
class FixedGait:
    """The same gait command at every step: ``gait`` (a key of :data:`GAITS`) at ``freq_hz``
    (in ``[FREQ_MIN_HZ, FREQ_MAX_HZ]``)."""

    gait: str
    freq_hz: float

    def __post_init__(self) -> None:
        if self.gait not in GAITS:
            raise InvalidParameterError(f"gait: expected one of {sorted(GAITS)}, got {self.gait!r}")
        lo, hi = _core.FREQ_MIN_HZ, _core.FREQ_MAX_HZ
        if not (math.isfinite(self.freq_hz) and lo <= self.freq_hz <= hi):
            raise InvalidParameterError(
                f"gait frequency must be in [{lo:g}, {hi:g}] Hz, got {self.freq_hz!r}", "gait"
            )

    @classmethod
    def parse(cls, text: str) -> FixedGait:
        """``"trot@9"`` → ``FixedGait("trot", 9.0)``."""
        name, sep, freq = text.partition("@")
        if not sep:
            raise InvalidParameterError(f"expected GAIT@HZ (e.g. trot@9), got {text!r}", "expected")
        try:
            hz = float(freq)
        except ValueError:
            raise InvalidParameterError(
                f"gait frequency: invalid number {freq!r}", "gait"
            ) from None
        return cls(name.strip().lower(), hz)

    @property
    def action(self) -> np.ndarray:
        """The action (float32, 4): frequency and offsets mapped to [-1, 1] as the env's
        Action Space table says (offsets of π map to 1)."""
        lo, hi = _core.FREQ_MIN_HZ, _core.FREQ_MAX_HZ
        a0 = 2.0 * (self.freq_hz - lo) / (hi - lo) - 1.0
        return np.array([a0, *(o / math.pi for o in GAITS[self.gait])], dtype=np.float32)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs)
        if obs.ndim == 2:
            return np.tile(self.action, (obs.shape[0], 1))
        return self.action.copy()

    def __str__(self) -> str:
        return f"{self.gait}@{self.freq_hz:g}"
