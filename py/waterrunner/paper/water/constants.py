"""The constants of the water reproduction: the paper's values, the study's grid and settings.

Light (no matplotlib): :mod:`waterrunner.paper.water.numbers` and the report use them.
"""

from __future__ import annotations

from waterrunner import water

__all__ = [
    "DEFAULT_EI_COUNT",
    "EI_RANGE",
    "FIG10_CURVE_POINTS",
    "FIG10_CURVE_TOP_FACTOR",
    "FLAT_FRACTION",
    "LIFT_FREQ_HZ",
    "LONG_STAY_UP_DURATION_S",
    "MIN_GROUND_DURATION_S",
    "NEAR_ZERO_PERCENT",
    "PAPER_FULL_REDUCTION_EI",
    "PAPER_NO_REDUCTION_EI",
    "PAPER_RUNNING_FREQS_HZ",
    "ROBOT_EI",
    "STAY_UP_FREQS_HZ",
    "WEIGHTINGS",
    "weight_key",
    "weight_label",
]

#: Ends of the log-spaced EI grid (N m²): Fig. 9's softest pad to its stiffest (t = 6).
EI_RANGE = (2.83e-5, 6.11e-3)
#: Log-spaced values of the grid before the paper's named EIs are merged in.
DEFAULT_EI_COUNT = 20
#: Fig. 10: "When testing with lower than EI < 2.27e-4 Pa m⁴, the reduction is set to be 100 %".
PAPER_FULL_REDUCTION_EI = 2.27e-4
#: Fig. 10: "Stiffness higher than 0.006 Pa m⁴ shows almost 0 % reduction".
PAPER_NO_REDUCTION_EI = 6e-3
#: "Almost 0 %", read as below this (%).
NEAR_ZERO_PERCENT = 1.0
#: §III-B: the running frequencies on water, 7–11 Hz (Hz).
PAPER_RUNNING_FREQS_HZ = (7.0, 11.0)
#: The weightings (w_w, w_g) of Fig. 11.
WEIGHTINGS = ((1.0, 1.0), (1.0, 2.0), (2.0, 1.0))
#: Frequencies of the sink / stay-up check (Hz): below and at the top of the paper's range.
STAY_UP_FREQS_HZ = (3.0, 11.0)
#: A longer "stays up" criterion for the robot's own pad (s): how much the 3 s answer depends on
#: the run length (the robot sinks slowly near the threshold).
LONG_STAY_UP_DURATION_S = 10.0
#: Frequency of the lift-vs-EI runs (Hz), mid of the paper's range.
LIFT_FREQ_HZ = 9.0
#: Shortest ground run: one crank turn at the lowest ground frequency (s).
MIN_GROUND_DURATION_S = 1.0
#: Ψ within this fraction of its minimum counts as "as good as the minimum" in the report.
FLAT_FRACTION = 0.02
#: Points of the smooth Fig. 10 curves (the cantilever is cheap; markers are the study grid).
FIG10_CURVE_POINTS = 241
#: The smooth Fig. 10 curves run up to this multiple of 6e-3 (to show the ≈ 0 % region).
FIG10_CURVE_TOP_FACTOR = 2.0
#: EI of the robot's own pad: the default parameter.
ROBOT_EI = water._DEFAULTS["ei"]


def weight_label(w: tuple[float, float]) -> str:
    return f"w_w = {w[0]:g}, w_g = {w[1]:g}"


def weight_key(w: tuple[float, float]) -> str:
    return f"w{w[0]:g}_g{w[1]:g}"
