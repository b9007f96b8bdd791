"""waterrunner: simulator and gait-learning stack for the basilisk-inspired water runner robot.

The physics lives in the Rust core (``waterrunner._core``); this package converts arrays and
errors and adds analysis, figures and the ``waterrunner`` command line.
"""

from __future__ import annotations

from waterrunner import planar, stability
from waterrunner._core import __version__, default_params
from waterrunner.errors import InvalidParameterError, SimulationDivergedError, WaterrunnerError

__all__ = [
    "InvalidParameterError",
    "SimulationDivergedError",
    "WaterrunnerError",
    "__version__",
    "default_params",
    "planar",
    "stability",
]
