"""The planar model's commands: ``waterrunner simulate`` (on ground), ``water`` and
``min-freq`` (on water)."""

from __future__ import annotations

import argparse
import csv
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from waterrunner import _core, water
from waterrunner.cli._args import (
    UsageError,
    add_json_option,
    add_param_option,
    api_errors,
    finite_float,
    overrides,
    positive_int,
    print_json,
    print_table,
)
from waterrunner.planar import FRICTION_MODES, PlanarResult, simulate

__all__ = ["add_min_freq", "add_simulate", "add_water", "write_trajectory_csv"]


# --------------------------------------------------------------------------------------------
# output


#: One row of a printed summary: key, unit, meaning, and what a None value reads as.
Field = tuple[str, str, str, str]


def _print_summary(title: str, summary: dict[str, Any], fields: Sequence[Field]) -> None:
    """``title`` and a table of ``fields`` of ``summary``: numbers with their unit, yes / no,
    and a None value in the field's own words ("never sank")."""
    print(title)
    rows = []
    for key, unit, desc, if_none in fields:
        v = summary[key]
        if v is None:
            text = if_none
        elif isinstance(v, bool):
            text = "yes" if v else "no"
        else:
            text = f"{v if isinstance(v, int) else f'{v:.6g}'} {unit}".rstrip()
        rows.append((key, text, desc))
    print_table(rows, ("summary", "value", "meaning"))


# --------------------------------------------------------------------------------------------
# simulate

#: The damping flag's default: the core's (Table I), not retyped.
_KD_DEFAULT = _core.default_params()["k_d"]
_KD_HELP = "PRBM joint damping K_d, N m s"

#: API argument names → the simulate command's flags, for error messages.

_SIMULATE_FLAGS = {
    "ei": "--ei",
    "freq_hz": "--freq",
    "k_d": "--kd",
    "duration": "--duration",
    "dt": "--dt",
    "friction": "--friction",
    "record_every": "--record-every",
}

#: What the ground and the water summaries share: the window and the pads' largest deflection.
_WINDOW_FIELDS: tuple[Field, ...] = (
    ("window_start", "s", "start of the summary window", "none"),
    ("window_end", "s", "end of the summary window", "none"),
    ("max_abs_theta_t", "rad", "largest |theta_t|", "none"),
)
_DT_FIELD: Field = ("dt", "s", "integration step used", "none")

#: The summaries, in print order.
_SUMMARY_FIELDS: tuple[Field, ...] = (
    ("distance_per_step", "m", "distance per step (one footfall of a pair)", "none"),
    ("mean_speed", "m/s", "mean forward speed", "none"),
    ("contact_fraction", "", "fraction of time a pair is on the ground", "none"),
    ("double_support_fraction", "", "fraction of time both pairs are on the ground", "none"),
    (
        "steady_state_time",
        "s",
        "time to steady state (2 % criterion)",
        "not reached (no steady state in the run)",
    ),
    *_WINDOW_FIELDS,
    ("prbm_exceeded_fraction", "", "fraction of steps with |theta_t| > 60 deg", "none"),
    _DT_FIELD,
    ("steps_per_period", "", "integration steps per crank period", "none"),
)

_CSV_COLUMNS: tuple[tuple[str, Callable[[PlanarResult], np.ndarray]], ...] = (
    ("t_s", lambda r: r.t),
    ("x_m", lambda r: r.x),
    ("y_m", lambda r: r.y),
    ("vx_m_s", lambda r: r.vx),
    ("vy_m_s", lambda r: r.vy),
    *(
        item
        for j in (0, 1)
        for item in (
            (f"theta_t{j}_rad", lambda r, j=j: r.theta_t[:, j]),
            (f"theta_dot_t{j}_rad_s", lambda r, j=j: r.theta_dot_t[:, j]),
            (f"theta_ct{j}_rad", lambda r, j=j: r.theta_ct[:, j]),
            (f"leg_orientation{j}_rad", lambda r, j=j: r.leg_orientation[:, j]),
            (f"crank_angle{j}_rad", lambda r, j=j: r.crank_angle[:, j]),
            (f"fx{j}_N", lambda r, j=j: r.fx[:, j]),
            (f"fy{j}_N", lambda r, j=j: r.fy[:, j]),
            (f"contact{j}", lambda r, j=j: r.contact[:, j].astype(int)),
        )
    ),
    ("energy_J", lambda r: r.energy),
)


def write_trajectory_csv(run: PlanarResult, path: str | Path) -> None:
    """Write a run's arrays, one row per recorded step (SI units; pair index in the name)."""
    cols = [fn(run) for _, fn in _CSV_COLUMNS]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow([name for name, _ in _CSV_COLUMNS])
        for i in range(run.t.size):
            w.writerow([f"{c[i]:.9g}" if c.dtype.kind == "f" else str(c[i]) for c in cols])


def add_simulate(sub: Any) -> None:
    """Add ``simulate`` to the top-level subparsers."""
    p = sub.add_parser(
        "simulate",
        help="run the planar model on ground and print its summaries",
        description="Run the paper's planar model (trot, compliant PRBM pads, level ground).",
    )
    p.add_argument("--ei", required=True, type=finite_float, help="pad flexural rigidity, N m^2")
    p.add_argument("--freq", required=True, type=finite_float, metavar="HZ", help="crank Hz")
    p.add_argument("--kd", type=finite_float, default=_KD_DEFAULT, help=_KD_HELP)
    p.add_argument(
        "--duration", type=finite_float, default=2.0, metavar="S", help="simulated time, s"
    )
    p.add_argument(
        "--friction", choices=FRICTION_MODES, default="regularized", help="ground friction law"
    )
    p.add_argument(
        "--dt",
        type=finite_float,
        default=None,
        help="largest integration step, s; the step used divides the crank period (default: "
        f"{_core.PLANAR_DEFAULT_DT:g}, from the convergence study)",
    )
    add_param_option(p, "override any other parameter (repeatable; see `waterrunner params`)")
    p.add_argument(
        "--record-every",
        type=positive_int,
        default=1,
        metavar="N",
        help="keep every N-th step in the CSV (summaries use every step)",
    )
    add_json_option(p, "print the summaries as JSON")
    p.add_argument("--csv", metavar="FILE", help="write the trajectory to FILE")
    p.set_defaults(handler=_cmd_simulate)


def _cmd_simulate(args: argparse.Namespace) -> int:
    params = overrides(args, ("ei", "k_d"))
    if args.csv:
        folder = Path(args.csv).resolve().parent
        if not folder.is_dir():
            raise UsageError(args.prog, f"argument --csv: no such directory: {str(folder)!r}")
        if Path(args.csv).is_dir():
            raise UsageError(args.prog, f"argument --csv: {args.csv!r} is a directory")
    with api_errors(args, _SIMULATE_FLAGS, params):
        run = simulate(
            args.ei,
            args.freq,
            k_d=args.kd,
            duration=args.duration,
            friction=args.friction,
            dt=args.dt,
            record_every=args.record_every,
            **params,
        )
    summary = {
        "inputs": {
            "ei": args.ei,
            "freq_hz": args.freq,
            "k_d": args.kd,
            "duration": args.duration,
            "friction": args.friction,
            "dt": args.dt,
            "params": params,
        },
        **{key: getattr(run, key) for key, *_ in _SUMMARY_FIELDS},
        "samples": int(run.t.size),
        "params": dict(sorted(run.params.items())),
    }
    if args.csv:
        write_trajectory_csv(run, args.csv)
        summary["csv"] = str(Path(args.csv).resolve())
    if args.json:
        print_json(summary)
        return 0
    _print_summary(
        f"planar run: EI = {args.ei:g} N m^2, f = {args.freq:g} Hz, K_d = {args.kd:g} N m s, "
        f"{args.duration:g} s, {args.friction} friction",
        summary,
        _SUMMARY_FIELDS,
    )
    if args.csv:
        print(f"trajectory: {summary['csv']} ({summary['samples']} rows)")
    return 0


# --------------------------------------------------------------------------------------------
# water

_WATER_FLAGS = {k: _SIMULATE_FLAGS[k] for k in ("ei", "freq_hz", "k_d", "duration")}

#: The water summary, in print order.
_WATER_FIELDS: tuple[Field, ...] = (
    ("sank", "", "whether the body met the water (the run ends there)", "none"),
    ("sank_time", "s", "when it did", "never sank"),
    ("lift_to_weight", "", "mean water lift on the legs / weight M g, steady window", "none"),
    ("mean_lift", "N", "mean water lift on the legs, steady window", "none"),
    ("peak_pressure", "Pa", "largest pad pressure D (Eq. 14) in the window", "none"),
    *_WINDOW_FIELDS,
    _DT_FIELD,
)


def add_water(sub: Any) -> None:
    """Add ``water`` to the top-level subparsers."""
    p = sub.add_parser(
        "water",
        help="run the planar model on water and print whether it stays up",
        description="Run the paper's planar model on water (Eq. 14 drag on the pads, slap, "
        "air cavity) and print whether it sank, its lift / weight and the peak pad pressure.",
    )
    p.add_argument("--ei", required=True, type=finite_float, help="pad flexural rigidity, N m^2")
    p.add_argument("--freq", required=True, type=finite_float, metavar="HZ", help="crank Hz")
    p.add_argument("--kd", type=finite_float, default=_KD_DEFAULT, help=_KD_HELP)
    p.add_argument(
        "--duration", type=finite_float, default=3.0, metavar="S", help="simulated time, s"
    )
    add_param_option(p, "override any other parameter (repeatable; see `waterrunner params`)")
    add_json_option(p, "print the summary as JSON")
    p.set_defaults(handler=_cmd_water)


def _cmd_water(args: argparse.Namespace) -> int:
    params = overrides(args, ("ei", "k_d"))
    with api_errors(args, _WATER_FLAGS, params):
        run = simulate(
            args.ei,
            args.freq,
            k_d=args.kd,
            duration=args.duration,
            terrain="water",
            **params,
        )
    summary = {
        "inputs": {
            "ei": args.ei,
            "freq_hz": args.freq,
            "k_d": args.kd,
            "duration": args.duration,
            "params": params,
        },
        "sank": run.sank,
        "sank_time": run.sank_time,
        "lift_to_weight": run.lift_to_weight,
        "mean_lift": run.mean_lift,
        "peak_pressure": run.peak_pressure,
        "window_start": run.window_start,
        "window_end": run.window_end,
        "max_abs_theta_t": run.max_abs_theta_t,
        "dt": run.dt,
        "params": dict(sorted(run.params.items())),
    }
    if args.json:
        print_json(summary)
        return 0
    _print_summary(
        f"planar run on water: EI = {args.ei:g} N m^2, f = {args.freq:g} Hz, "
        f"K_d = {args.kd:g} N m s, {args.duration:g} s",
        summary,
        _WATER_FIELDS,
    )
    return 0


# --------------------------------------------------------------------------------------------
# min-freq

_MIN_FREQ_FLAGS = {
    "ei": "--ei",
    "lo_hz": "--lo",
    "hi_hz": "--hi",
    "tol_hz": "--tol",
    "duration": "--duration",
}


def add_min_freq(sub: Any) -> None:
    """Add ``min-freq`` to the top-level subparsers."""
    p = sub.add_parser(
        "min-freq",
        help="lowest crank frequency at which the planar robot stays up on water",
        description="Bisect on the crank frequency for the lowest one at which the planar "
        "robot's body stays out of the water for the whole run.",
    )
    p.add_argument(
        "--ei",
        type=finite_float,
        default=None,
        help="pad flexural rigidity, N m^2 (default: the parameter's, "
        f"{_core.default_params()['ei']:g})",
    )
    p.add_argument(
        "--lo", type=finite_float, default=1.0, metavar="HZ", help="bracket's low end, Hz"
    )
    p.add_argument("--hi", type=finite_float, default=15.0, metavar="HZ", help="bracket's top, Hz")
    p.add_argument("--tol", type=finite_float, default=0.1, metavar="HZ", help="tolerance, Hz")
    p.add_argument(
        "--duration",
        type=finite_float,
        default=water.MIN_FREQ_DURATION_S,
        metavar="S",
        help="how long the robot must stay up, s",
    )
    add_param_option(p, "override any other parameter (repeatable)")
    add_json_option(p, "print the result as JSON")
    p.set_defaults(handler=_cmd_min_freq)


def _cmd_min_freq(args: argparse.Namespace) -> int:
    params = overrides(args, ("ei",))
    with api_errors(args, _MIN_FREQ_FLAGS, params):
        f_min = water.min_running_frequency(
            args.ei,
            lo_hz=args.lo,
            hi_hz=args.hi,
            tol_hz=args.tol,
            duration=args.duration,
            **params,
        )
    ei = _core.default_params()["ei"] if args.ei is None else args.ei
    result = {
        "inputs": {
            "ei": ei,
            "lo_hz": args.lo,
            "hi_hz": args.hi,
            "tol_hz": args.tol,
            "duration": args.duration,
            "params": params,
        },
        "min_running_frequency_hz": f_min,
    }
    if args.json:
        print_json(result)
        return 0
    if f_min is None:
        print(
            f"EI = {ei:g} N m^2: the robot sinks within {args.duration:g} s even at {args.hi:g} Hz"
        )
    else:
        print(
            f"EI = {ei:g} N m^2: lowest crank frequency that stays up on water for "
            f"{args.duration:g} s: {f_min:.3f} Hz (bisection on {args.lo:g}-{args.hi:g} Hz, "
            f"tolerance {args.tol:g} Hz)"
        )
    return 0
