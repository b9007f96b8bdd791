"""Analysis helpers for simulated runs: spectra, stance phases, trends and the foot loop.

These are plain NumPy functions with no plotting, shared by the paper reproductions
(:mod:`waterrunner.paper`) and the command line.

>>> import numpy as np
>>> t = np.arange(0.0, 2.0, 1e-3)
>>> round(dominant_frequency(t, np.sin(2 * np.pi * 6.0 * t)), 6)
6.0
>>> count_decreases([3.0, 2.0, 2.5, 1.0])
(2, 3)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from waterrunner import _core
from waterrunner.errors import InvalidParameterError

__all__ = [
    "FootLoop",
    "count_decreases",
    "dominant_frequency",
    "foot_loop",
    "harmonic_amplitudes",
    "is_monotone_decreasing",
    "spearman_rho",
    "stance_intervals",
    "window_mask",
]


def window_mask(t: np.ndarray, start: float, end: float) -> np.ndarray:
    """Boolean mask of the samples with ``start <= t <= end`` (a half-step tolerance)."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        return np.ones(t.shape, dtype=bool)
    tol = 0.5 * float(np.min(np.diff(t)))
    return (t >= start - tol) & (t <= end + tol)


def _uniform(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or t.shape != y.shape:
        raise InvalidParameterError("t and y must be 1-D arrays of the same length", "t")
    if t.size < 4:
        raise InvalidParameterError(f"need at least 4 samples for a spectrum, got {t.size}", "t")
    dt = np.diff(t)
    step = float(np.median(dt))
    if step <= 0.0 or np.max(np.abs(dt - step)) > 1e-6 * step + 1e-12:
        raise InvalidParameterError("t must be uniformly spaced and increasing", "t")
    return t, y, step


def _spectrum(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of ``y - mean(y)`` (rectangular window)."""
    t, y, step = _uniform(t, y)
    n = y.size
    amp = np.abs(np.fft.rfft(y - y.mean())) * 2.0 / n
    freq = np.fft.rfftfreq(n, d=step)
    return freq, amp


def dominant_frequency(t: np.ndarray, y: np.ndarray) -> float:
    """Frequency (Hz) of the largest non-DC peak of the amplitude spectrum of ``y(t)``.

    ``t`` must be uniformly spaced. No taper is applied: pass a window spanning a whole number
    of periods (e.g. a run's steady window) so that the harmonics fall on FFT bins. The
    resolution is ``1 / (t[-1] - t[0])``.
    """
    freq, amp = _spectrum(t, y)
    if freq.size < 2 or not np.any(amp[1:] > 0.0):
        return 0.0
    return float(freq[1 + int(np.argmax(amp[1:]))])


def harmonic_amplitudes(
    t: np.ndarray, y: np.ndarray, base_hz: float, harmonics: Sequence[int] = (1, 2)
) -> dict[int, float]:
    """Amplitude of ``y(t)`` at each multiple ``k * base_hz`` (nearest FFT bin), in y's units."""
    freq, amp = _spectrum(t, y)
    out = {}
    for k in harmonics:
        i = int(np.argmin(np.abs(freq - k * base_hz)))
        out[int(k)] = float(amp[i])
    return out


def stance_intervals(t: np.ndarray, contact: np.ndarray) -> list[tuple[float, float]]:
    """``(start, end)`` times of the runs of ``True`` in a 1-D contact mask."""
    t = np.asarray(t, dtype=float)
    c = np.asarray(contact, dtype=bool).astype(np.int8)
    if c.size == 0:
        return []
    edges = np.diff(np.concatenate(([0], c, [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends, strict=True)]


def count_decreases(values: Sequence[float]) -> tuple[int, int]:
    """``(number of consecutive decreases, number of consecutive pairs)`` of a sequence."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return 0, 0
    return int(np.sum(np.diff(v) < 0.0)), int(v.size - 1)


def is_monotone_decreasing(values: Sequence[float]) -> bool:
    """Whether every consecutive step of the sequence decreases strictly."""
    dec, pairs = count_decreases(values)
    return pairs > 0 and dec == pairs


def _ranks(v: np.ndarray) -> np.ndarray:
    order = np.argsort(v, kind="mergesort")
    ranks = np.empty(v.size, dtype=float)
    ranks[order] = np.arange(v.size, dtype=float)
    # average the ranks of ties
    for value in np.unique(v):
        tie = v == value
        if np.count_nonzero(tie) > 1:
            ranks[tie] = ranks[tie].mean()
    return ranks


def spearman_rho(x: Sequence[float], y: Sequence[float]) -> float:
    """Spearman rank correlation of two sequences (−1: y falls whenever x rises); NaN if flat."""
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.shape != ya.shape or xa.ndim != 1:
        raise InvalidParameterError("x and y must be 1-D sequences of the same length", "x")
    if xa.size < 2:
        return float("nan")
    rx, ry = _ranks(xa), _ranks(ya)
    rx -= rx.mean()
    ry -= ry.mean()
    denom = float(np.sqrt(np.sum(rx * rx) * np.sum(ry * ry)))
    return float(np.sum(rx * ry) / denom) if denom > 0.0 else float("nan")


@dataclass(frozen=True)
class FootLoop:
    """The foot joint's path over one crank turn (leg frame: origin at the crank axis)."""

    crank_angle: np.ndarray
    """Crank angle θ2 (rad), from 0 decreasing to −2π (the running direction)."""
    p: np.ndarray
    """Foot joint P (m), shape (n, 2)."""
    dp_dtheta: np.ndarray
    """dP/dθ2 (m/rad), shape (n, 2)."""
    phi: np.ndarray
    """Undeflected pad direction, joint → tip (rad)."""
    r_l: float
    """Pad length (m)."""

    @property
    def tip(self) -> np.ndarray:
        """Undeflected pad tip P + r_l e(φ) (m), shape (n, 2)."""
        return self.p + self.r_l * np.column_stack((np.cos(self.phi), np.sin(self.phi)))

    def extents(self) -> dict[str, float]:
        """Bounding box of the foot joint's loop (m)."""
        return {
            "x_min": float(self.p[:, 0].min()),
            "x_max": float(self.p[:, 0].max()),
            "y_min": float(self.p[:, 1].min()),
            "y_max": float(self.p[:, 1].max()),
        }

    def peak_speed_per_hz(self) -> float:
        """Largest foot-joint speed per Hz of crank frequency (m/s per Hz): max|dP/dθ2| · 2π."""
        return float(np.max(np.hypot(self.dp_dtheta[:, 0], self.dp_dtheta[:, 1])) * 2.0 * np.pi)


def foot_loop(n: int = 3601, params: dict[str, float] | None = None) -> FootLoop:
    """Sample the foot loop at ``n`` crank angles over one clockwise turn (θ2 = 0 … −2π).

    Args:
        n: Number of samples (the first and last coincide).
        params: Overrides of the linkage parameters (``l1`` … ``l5``, ``pad_mount_angle``, ``r_l``).
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 3:
        raise InvalidParameterError(f"n must be an int >= 3, got {n!r}", "n")
    theta = np.linspace(0.0, -2.0 * np.pi, n)
    kin = _core.leg_kinematics(theta, params)
    r_l = float((params or {}).get("r_l", _core.default_params()["r_l"]))
    return FootLoop(
        crank_angle=theta,
        p=np.asarray(kin["p"]),
        dp_dtheta=np.asarray(kin["dp"]),
        phi=np.asarray(kin["phi"]),
        r_l=r_l,
    )
