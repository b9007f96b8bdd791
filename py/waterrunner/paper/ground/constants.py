"""The constants of the ground reproduction: the paper's values, the runs' EI, frequencies and
sampling. Light (no matplotlib)."""

from __future__ import annotations

__all__ = [
    "EI_BASE",
    "FIG_EI",
    "FIG_FREQ_HZ",
    "LOW_EI",
    "MIN_DURATION_S",
    "MODEL_LOOP",
    "PAD_EVERY_DEG",
    "PAPER_STEADY_STATE_S",
    "PAPER_Y_HARMONIC",
    "PLOT_SAMPLE_S",
    "STIFF_EI",
    "SWEEP_FREQS_HZ",
    "SWEEP_THICKNESS_RATIOS",
    "TREND_FREQS_HZ",
    "sweep_ei_values",
]

#: Fig. 9's EI values follow EI = EI_BASE · t³ (a pad of t times the base thickness).
EI_BASE = 2.83e-5
#: Thickness ratios t of the sweep.
SWEEP_THICKNESS_RATIOS = (1.0, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0)
#: Running frequencies of Fig. 9 (Hz): "all running frequencies up to 7 Hz".
SWEEP_FREQS_HZ = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0)
#: EI (N m²) and frequency (Hz) of Figs. 6-8.
FIG_EI = 7.65e-4
FIG_FREQ_HZ = 3.0
#: Paper: "it enters steady state in 0.3 seconds" (Fig. 8).
PAPER_STEADY_STATE_S = 0.3
#: Paper: "Vertical motion gets synchronized with 2ω_ru (trot gait)" (Fig. 8).
PAPER_Y_HARMONIC = 2
#: docs/model.md §2: expected foot-joint loop (m).
MODEL_LOOP = {"x_min": 19.7e-3, "x_max": 75.0e-3, "y_min": -75.0e-3, "y_max": 2.0e-3}
#: EI of the "too low stiffness" statement and of the stiffest pad in the paper's optimum.
LOW_EI = 2.83e-5
STIFF_EI = 1.81e-3
#: Frequencies at which the report checks the trend of Fig. 9.
TREND_FREQS_HZ = (3.0, 5.0, 7.0)
#: Pad drawn every this many degrees of crank progress in Fig. 4.
PAD_EVERY_DEG = 15.0
#: Minimum duration: one whole crank turn at the lowest sweep frequency.
MIN_DURATION_S = 1.0
#: Sampling of the CSV/plotted time series (s); the analysis uses every step.
PLOT_SAMPLE_S = 1e-3


def sweep_ei_values() -> list[tuple[float, float]]:
    """``(thickness ratio t, EI = EI_BASE · t³)`` for each EI of the Fig. 9 sweep."""
    return [(t, EI_BASE * t**3) for t in SWEEP_THICKNESS_RATIOS]
