"""The exceptions of waterrunner: one hierarchy rooted at :class:`WaterrunnerError`.

The native core (``waterrunner._core``) raises these; they are defined here so that the
bad-input error can be both a ``WaterrunnerError`` and a ``ValueError``.
"""

from __future__ import annotations

__all__ = ["InvalidParameterError", "SimulationDivergedError", "WaterrunnerError"]


class WaterrunnerError(Exception):
    """Base class of every error waterrunner raises on purpose."""


class InvalidParameterError(WaterrunnerError, ValueError):
    """A parameter, option or argument has an invalid value; the message names it, and
    :attr:`name` holds that name as data (``"ei"``, ``"reward.energy"``, ``"actions"``; None when
    the error is about no single field), so that a caller can map it to its own argument."""

    def __init__(self, message: str, name: str | None = None) -> None:
        super().__init__(message)
        self.name = name

    def __reduce__(self) -> tuple[type, tuple[str, str | None]]:
        return type(self), (str(self), self.name)


class SimulationDivergedError(WaterrunnerError, RuntimeError):
    """The simulated state became non-finite; the message gives the time and the quantity."""
