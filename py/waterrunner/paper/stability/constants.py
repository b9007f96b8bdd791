"""The constants of the stability reproduction: the Fig. 13 axes, the classes' colours and the
sampling of the plotted transient. Light (no matplotlib).

The paper's own values (the Fig. 12 configuration, its multipliers and settling time, its
tip-only contact) are library constants of :mod:`waterrunner.stability`.
"""

from __future__ import annotations

from waterrunner import _core

__all__ = [
    "CLASS_COLORS",
    "MAP_EI",
    "MAP_FREQ_HZ",
    "MAP_K_D",
    "PLOT_SAMPLES_PER_PERIOD",
    "SECTION_COLOR_LIMIT",
]

# Fig. 13's grid, the core's default stability map (one definition: env-core's `MapSpec`).
#: Fig. 13's EI axis (N m²): the paper's optimised range 7.65e-4 … 1.81e-3 (§IV).
MAP_EI: tuple[float, ...] = _core.STABILITY_MAP_AXES["ei"]
#: Fig. 13's K_d axis (N m s/rad), around the paper's 0.003 ("various damping coefficients").
MAP_K_D: tuple[float, ...] = _core.STABILITY_MAP_AXES["k_d"]
#: Fig. 13's frequencies (Hz): "through whole running frequency (1-7 Hz)".
MAP_FREQ_HZ: tuple[float, ...] = _core.STABILITY_MAP_AXES["freq_hz"]

#: Colours of the classes in the figures (in the order of
#: :data:`waterrunner.stability.CLASSIFICATIONS`).
CLASS_COLORS = {
    "stable_limit_cycle": "tab:green",
    "unstable_periodic": "tab:orange",
    "subharmonic": "tab:purple",
    "chaotic": "tab:red",
    "diverged": "black",
}

#: Fig. 12 plots the transient from rest with at most about this many samples per period.
PLOT_SAMPLES_PER_PERIOD = 1000
#: Fig. 12 colours the section points by index; this one and later share the last colour.
SECTION_COLOR_LIMIT = 20
