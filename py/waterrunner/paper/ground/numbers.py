"""The computations of the ground reproduction: the Fig. 9 sweep and the numbers the report
quotes. No matplotlib."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from waterrunner import analysis
from waterrunner._json import finite_or_none
from waterrunner._progress import ProgressFn
from waterrunner.paper._common import sci
from waterrunner.paper.ground.constants import LOW_EI, STIFF_EI, SWEEP_FREQS_HZ, sweep_ei_values
from waterrunner.planar import PlanarResult, simulate

__all__ = ["fig_run_numbers", "sweep", "sweep_numbers"]


def sweep(
    duration: float, friction: str, params: dict[str, float], progress: ProgressFn | None
) -> list[dict[str, Any]]:
    eis = sweep_ei_values()
    total = len(eis) * len(SWEEP_FREQS_HZ)
    rows = []
    if progress is not None:
        progress(0, total, "")
    for f in SWEEP_FREQS_HZ:
        for t_ratio, ei in eis:
            r = simulate(ei, f, duration=duration, friction=friction, **params)
            rows.append(
                {
                    "freq_hz": f,
                    "thickness_ratio": t_ratio,
                    "ei": ei,
                    "distance_per_step": r.distance_per_step,
                    "mean_speed": r.mean_speed,
                    "contact_fraction": r.contact_fraction,
                    "double_support_fraction": r.double_support_fraction,
                    "steady_state_time": r.steady_state_time,
                    "window_start": r.window_start,
                    "window_end": r.window_end,
                    "max_abs_theta_t_deg": math.degrees(r.max_abs_theta_t),
                    "prbm_exceeded_fraction": r.prbm_exceeded_fraction,
                }
            )
            if progress is not None:
                progress(len(rows), total, f"f = {f:g} Hz, t = {t_ratio:g} (EI = {sci(ei)} N m²)")
    return rows


def fig_run_numbers(run: PlanarResult) -> dict[str, Any]:
    win = analysis.window_mask(run.t, run.window_start, run.window_end)
    # the FFT wants whole periods: drop the closing sample of the window
    idx = np.flatnonzero(win)[:-1]
    t_w, y_w = run.t[idx], run.y[idx]
    f = run.running_freq_hz
    f_dom = analysis.dominant_frequency(t_w, y_w)
    amps = analysis.harmonic_amplitudes(t_w, y_w, f, (1, 2))

    stance = run.contact[win]
    ct = run.theta_ct[win]
    per_pair = []
    for j in range(2):
        on = stance[:, j]
        frac = float(np.mean(ct[on, j] < 0.0)) if on.any() else None
        min_ct = float(np.degrees(ct[on, j].min())) if on.any() else None
        intervals = analysis.stance_intervals(run.t[win], on)
        durations = [b - a + run.dt for a, b in intervals]
        per_pair.append(
            {
                "stance_fraction_theta_ct_negative": frac,
                "min_theta_ct_stance_deg": min_ct,
                "contact_fraction": float(on.mean()),
                "mean_stance_duration_s": float(np.mean(durations)) if durations else None,
                "max_abs_theta_t_deg": float(np.degrees(np.abs(run.theta_t[win, j]).max())),
            }
        )
    all_on = stance.ravel()
    all_ct = ct.ravel()
    return {
        "ei": run.params["ei"],
        "freq_hz": f,
        "steady_state_time": run.steady_state_time,
        "window_start": run.window_start,
        "window_end": run.window_end,
        "distance_per_step": run.distance_per_step,
        "mean_speed": run.mean_speed,
        "contact_fraction": run.contact_fraction,
        "double_support_fraction": run.double_support_fraction,
        "flight_fraction": float(np.mean(~run.contact[win].any(axis=1))),
        "y_min": float(run.y[win].min()),
        "y_max": float(run.y[win].max()),
        "y_dominant_frequency_hz": f_dom,
        "y_dominant_frequency_ratio": f_dom / f if f > 0 else None,
        "y_amplitude_at_f": amps[1],
        "y_amplitude_at_2f": amps[2],
        "min_theta_ct_deg": float(np.degrees(all_ct.min())),
        "min_theta_ct_stance_deg": float(np.degrees(all_ct[all_on].min()))
        if all_on.any()
        else None,
        "stance_fraction_theta_ct_negative": float(np.mean(all_ct[all_on] < 0.0))
        if all_on.any()
        else None,
        "pairs": per_pair,
    }


def sweep_numbers(rows: list[dict[str, Any]]) -> dict[str, Any]:
    def at(f: float, ei: float, key: str) -> Any:
        best = min(
            (r for r in rows if r["freq_hz"] == f), key=lambda r: abs(math.log(r["ei"] / ei))
        )
        return best[key]

    trend = {}
    for f in SWEEP_FREQS_HZ:
        sub = [r for r in rows if r["freq_hz"] == f]
        s = [r["distance_per_step"] for r in sub]
        ei = [r["ei"] for r in sub]
        dec, pairs = analysis.count_decreases(s)
        trend[f"{f:g}"] = {
            "ei": ei,
            "distance_per_step": s,
            "decreases": dec,
            "pairs": pairs,
            "monotone_decreasing": analysis.is_monotone_decreasing(s),
            "spearman_rho": finite_or_none(analysis.spearman_rho(ei, s)),
            "settled": [r["steady_state_time"] is not None for r in sub],
        }
    double = {
        f"{f:g}": {
            "low_ei": at(f, LOW_EI, "double_support_fraction"),
            "stiff_ei": at(f, STIFF_EI, "double_support_fraction"),
        }
        for f in SWEEP_FREQS_HZ
    }
    return {
        "trend": trend,
        "double_support": double,
        "low_ei": at(SWEEP_FREQS_HZ[0], LOW_EI, "ei"),
        "stiff_ei": at(SWEEP_FREQS_HZ[0], STIFF_EI, "ei"),
        "settled_runs": sum(r["steady_state_time"] is not None for r in rows),
        "runs": len(rows),
    }
