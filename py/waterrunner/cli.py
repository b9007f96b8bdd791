"""The ``waterrunner`` command line.

Subcommands::

    waterrunner params [--json]
    waterrunner simulate --ei EI --freq HZ [--kd K_D] [--duration S] [--friction MODE]
                         [--dt DT] [--param NAME=VALUE ...] [--record-every N]
                         [--json] [--csv FILE]
    waterrunner water --ei EI --freq HZ [--kd K_D] [--duration S] [--param NAME=VALUE ...]
                      [--json]
    waterrunner min-freq [--ei EI] [--lo HZ] [--hi HZ] [--tol HZ] [--duration S]
                         [--param NAME=VALUE ...] [--json]
    waterrunner paper ground --out DIR [--duration S] [--friction MODE] [--quiet] [--json]
    waterrunner paper water --out DIR [--ei-count N] [--ground-duration S]
                            [--water-duration S] [--friction MODE] [--quiet] [--json]
    waterrunner stability ..., stability-map ..., paper stability ..., paper --out DIR
        (see waterrunner.stability_cli)
    waterrunner record --policy GAIT@HZ|MODEL.zip [--terrain KIND] [--out FILE.rrd] [--spawn]
                       [--connect [URL]] [--max-steps N] ... (see waterrunner.record_cli)
    waterrunner baselines [--terrain ground|water|mixed|all] [--episodes N] [--seed S]
                          [--gaits GAIT ...] [--freqs 1:12] [--threads K] [--out DIR]
                          [--json] ... (see waterrunner.baselines_cli)

``paper`` is a group: each paper reproduction (``ground``, ``water``, ``stability``) is one
subcommand registered in :data:`PAPER_COMMANDS`. Every subcommand that prints results takes
``--json`` (machine-readable output on stdout; progress and errors go to stderr).

Exit status: 0 on success, 2 for a bad command line or a bad value (a one-line
``waterrunner <cmd>: error: ...`` on stderr, as argparse does), 1 when a run fails (diverged
simulation, unwritable file).

>>> main(["params", "--json"]) == 0  # doctest: +ELLIPSIS
{...
True
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from waterrunner import _core, baselines_cli, record_cli, stability_cli, water
from waterrunner._json import jsonable
from waterrunner.errors import InvalidParameterError, WaterrunnerError
from waterrunner.planar import FRICTION_MODES, PlanarResult, simulate

__all__ = ["PAPER_COMMANDS", "build_parser", "main"]

PROG = "waterrunner"


class _UsageError(Exception):
    """A bad value found after parsing; reported like an argparse error (exit 2)."""

    def __init__(self, prog: str, message: str) -> None:
        super().__init__(message)
        self.prog = prog


# --------------------------------------------------------------------------------------------
# argument types


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _param_assignment(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name, _finite_float(value.strip())


# --------------------------------------------------------------------------------------------
# output helpers


def _print_json(obj: Any) -> None:
    sys.stdout.write(json.dumps(jsonable(obj), indent=2, allow_nan=False) + "\n")


def _print_table(rows: Sequence[Sequence[str]], headers: Sequence[str]) -> None:
    widths = [max(len(r[i]) for r in (headers, *rows)) for i in range(len(headers))]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip()

    print(line(headers))
    print(line(["-" * w for w in widths]))
    for r in rows:
        print(line(r))


# --------------------------------------------------------------------------------------------
# params


def _cmd_params(args: argparse.Namespace) -> int:
    params = dict(sorted(_core.default_params().items()))
    if args.json:
        _print_json(params)
    else:
        _print_table([(k, f"{v:.6g}") for k, v in params.items()], ("parameter", "default (SI)"))
    return 0


# --------------------------------------------------------------------------------------------
# simulate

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

#: (key, unit, description) of the summaries, in print order.
_SUMMARY_FIELDS = (
    ("distance_per_step", "m", "distance per step (one footfall of a pair)"),
    ("mean_speed", "m/s", "mean forward speed"),
    ("contact_fraction", "", "fraction of time a pair is on the ground"),
    ("double_support_fraction", "", "fraction of time both pairs are on the ground"),
    ("steady_state_time", "s", "time to steady state (2 % criterion)"),
    ("window_start", "s", "start of the summary window"),
    ("window_end", "s", "end of the summary window"),
    ("max_abs_theta_t", "rad", "largest |theta_t|"),
    ("prbm_exceeded_fraction", "", "fraction of steps with |theta_t| > 60 deg"),
    ("dt", "s", "integration step used"),
    ("steps_per_period", "", "integration steps per crank period"),
)


def _summary(run: PlanarResult, args: argparse.Namespace) -> dict[str, Any]:
    return {
        "inputs": {
            "ei": args.ei,
            "freq_hz": args.freq,
            "k_d": args.kd,
            "duration": args.duration,
            "friction": args.friction,
            "dt": args.dt,
            "params": dict(args.param or []),
        },
        **{key: getattr(run, key) for key, _, _ in _SUMMARY_FIELDS},
        "samples": int(run.t.size),
        "params": dict(sorted(run.params.items())),
    }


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


def _api_error(prog: str, err: InvalidParameterError, flags: dict[str, str]) -> _UsageError:
    """Name the command-line flag in an API error: ``argument --ei: ei must be > 0 ...``."""
    message = str(err)
    m = re.match(r"(\w+)\b", message)
    if m and m.group(1) in flags:
        message = f"argument {flags[m.group(1)]}: {message}"
    return _UsageError(prog, message)


def _cmd_simulate(args: argparse.Namespace) -> int:
    params = dict(args.param or [])
    clash = sorted({"ei", "k_d"} & params.keys())
    if clash:
        raise _UsageError(args.prog, f"argument --param: set {clash[0]} with its own flag")
    if args.csv:
        folder = Path(args.csv).resolve().parent
        if not folder.is_dir():
            raise _UsageError(args.prog, f"argument --csv: no such directory: {str(folder)!r}")
        if Path(args.csv).is_dir():
            raise _UsageError(args.prog, f"argument --csv: {args.csv!r} is a directory")
    try:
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
    except InvalidParameterError as err:
        raise _api_error(args.prog, err, _SIMULATE_FLAGS) from None
    summary = _summary(run, args)
    if args.csv:
        write_trajectory_csv(run, args.csv)
        summary["csv"] = str(Path(args.csv).resolve())
    if args.json:
        _print_json(summary)
        return 0
    print(
        f"planar run: EI = {args.ei:g} N m^2, f = {args.freq:g} Hz, K_d = {args.kd:g} N m s, "
        f"{args.duration:g} s, {args.friction} friction"
    )
    rows = []
    for key, unit, desc in _SUMMARY_FIELDS:
        v = summary[key]
        text = "never" if v is None else (str(v) if isinstance(v, int) else f"{v:.6g}")
        rows.append((key, f"{text} {unit}".rstrip(), desc))
    _print_table(rows, ("summary", "value", "meaning"))
    if args.csv:
        print(f"trajectory: {summary['csv']} ({summary['samples']} rows)")
    return 0


# --------------------------------------------------------------------------------------------
# water, min-freq

_WATER_FLAGS = {"ei": "--ei", "freq_hz": "--freq", "k_d": "--kd", "duration": "--duration"}

#: (key, unit, description) of the water summary, in print order.
_WATER_FIELDS = (
    ("sank", "", "whether the body met the water (the run ends there)"),
    ("sank_time", "s", "when it did"),
    ("lift_to_weight", "", "mean water lift on the legs / weight M g, steady window"),
    ("mean_lift", "N", "mean water lift on the legs, steady window"),
    ("peak_pressure", "Pa", "largest pad pressure D (Eq. 14) in the window"),
    ("window_start", "s", "start of the summary window"),
    ("window_end", "s", "end of the summary window"),
    ("max_abs_theta_t", "rad", "largest |theta_t|"),
    ("dt", "s", "integration step used"),
)


def _no_clash(args: argparse.Namespace, reserved: set[str]) -> dict[str, float]:
    params = dict(args.param or [])
    clash = sorted(reserved & params.keys())
    if clash:
        raise _UsageError(args.prog, f"argument --param: set {clash[0]} with its own flag")
    return params


def _print_summary(
    title: str, summary: dict[str, Any], fields: Sequence[tuple[str, str, str]]
) -> None:
    print(title)
    rows = []
    for key, unit, desc in fields:
        v = summary[key]
        if v is None:
            text = "never" if key == "sank_time" else "none"
        elif isinstance(v, bool):
            text = "yes" if v else "no"
        else:
            text = str(v) if isinstance(v, int) else f"{v:.6g}"
        rows.append((key, f"{text} {unit}".rstrip(), desc))
    _print_table(rows, ("summary", "value", "meaning"))


def _cmd_water(args: argparse.Namespace) -> int:
    params = _no_clash(args, {"ei", "k_d"})
    try:
        run = simulate(
            args.ei,
            args.freq,
            k_d=args.kd,
            duration=args.duration,
            terrain="water",
            **params,
        )
    except InvalidParameterError as err:
        raise _api_error(args.prog, err, _WATER_FLAGS) from None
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
        _print_json(summary)
        return 0
    _print_summary(
        f"planar run on water: EI = {args.ei:g} N m^2, f = {args.freq:g} Hz, "
        f"K_d = {args.kd:g} N m s, {args.duration:g} s",
        summary,
        _WATER_FIELDS,
    )
    return 0


_MIN_FREQ_FLAGS = {
    "ei": "--ei",
    "lo_hz": "--lo",
    "hi_hz": "--hi",
    "tol_hz": "--tol",
    "duration": "--duration",
}


def _cmd_min_freq(args: argparse.Namespace) -> int:
    params = _no_clash(args, {"ei"})
    try:
        f_min = water.min_running_frequency(
            args.ei,
            lo_hz=args.lo,
            hi_hz=args.hi,
            tol_hz=args.tol,
            duration=args.duration,
            **params,
        )
    except InvalidParameterError as err:
        raise _api_error(args.prog, err, _MIN_FREQ_FLAGS) from None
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
        _print_json(result)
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


# --------------------------------------------------------------------------------------------
# paper


def _add_reproduction_options(p: argparse.ArgumentParser) -> None:
    """The options every paper reproduction shares: friction, overrides, quiet, JSON."""
    p.add_argument(
        "--friction", choices=FRICTION_MODES, default="regularized", help="ground friction law"
    )
    p.add_argument(
        "--param",
        type=_param_assignment,
        action="append",
        metavar="NAME=VALUE",
        help="override a parameter in every run (repeatable; not ei)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.add_argument("--json", action="store_true", help="print the manifest as JSON")


def _add_paper_ground(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ground",
        help="ground locomotion: Figs. 4, 6-9 and report.md",
        description="Reproduce the paper's ground figures (Figs. 4, 6, 7, 8, 9) as PNG + CSV, "
        "with report.md comparing the paper's statements with our numbers.",
    )
    p.add_argument("--out", required=True, type=Path, metavar="DIR", help="output folder")
    p.add_argument(
        "--duration",
        type=_finite_float,
        default=3.0,
        metavar="S",
        help="simulated time of every run, s (default: 3, at least 1)",
    )
    _add_reproduction_options(p)
    p.set_defaults(handler=_cmd_paper_ground)


_PAPER_FLAGS = {"duration": "--duration", "out_dir": "--out", "params": "--param"}


def _cmd_paper_ground(args: argparse.Namespace) -> int:
    from waterrunner.paper.ground import reproduce_ground  # matplotlib only when needed

    try:
        manifest = reproduce_ground(
            args.out,
            duration=args.duration,
            friction=args.friction,
            params=dict(args.param or []),
            progress=not args.quiet,
        )
    except InvalidParameterError as err:
        raise _api_error(args.prog, err, _PAPER_FLAGS) from None
    _print_manifest(args, manifest)
    return 0


def _add_paper_water(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "water",
        help="water locomotion and the footpad cost: Figs. 10, 11 and report.md",
        description="Reproduce the paper's water figures (Fig. 10: lift reduction vs EI; "
        "Fig. 11: the cost Psi of Eq. 15) and the minimum running frequency on water, as "
        "PNG + CSV, with report.md comparing the paper's statements with our numbers.",
    )
    p.add_argument("--out", required=True, type=Path, metavar="DIR", help="output folder")
    p.add_argument(
        "--ei-count",
        type=_positive_int,
        default=20,
        metavar="N",
        help="log-spaced EI values on 2.83e-5 ... 6.11e-3 N m^2, plus the paper's named ones "
        "(default: 20, at least 2)",
    )
    p.add_argument(
        "--ground-duration",
        type=_finite_float,
        default=6.0,
        metavar="S",
        help="simulated time of each ground run of Psi, s (default: 6, at least 1)",
    )
    p.add_argument(
        "--water-duration",
        type=_finite_float,
        default=2.0,
        metavar="S",
        help="simulated time of each pressure run on water, s (default: 2)",
    )
    _add_reproduction_options(p)
    p.set_defaults(handler=_cmd_paper_water)


_PAPER_WATER_FLAGS = {
    "ei_count": "--ei-count",
    "ground_duration": "--ground-duration",
    "water_duration": "--water-duration",
    "out_dir": "--out",
    "params": "--param",
}


def _cmd_paper_water(args: argparse.Namespace) -> int:
    from waterrunner.paper.water import reproduce_water  # matplotlib only when needed

    try:
        manifest = reproduce_water(
            args.out,
            ei_count=args.ei_count,
            ground_duration=args.ground_duration,
            water_duration=args.water_duration,
            friction=args.friction,
            params=dict(args.param or []),
            progress=not args.quiet,
        )
    except InvalidParameterError as err:
        raise _api_error(args.prog, err, _PAPER_WATER_FLAGS) from None
    _print_manifest(args, manifest)
    return 0


def _print_manifest(args: argparse.Namespace, manifest: dict[str, Any]) -> None:
    if args.json:
        _print_json(manifest)
        return
    print(f"wrote {len(manifest['files'])} files to {manifest['out_dir']}:")
    width = max(len(name) for name in manifest["files"])
    for name, path in manifest["files"].items():
        print(f"  {name:<{max(14, width)}} {path}")


#: ``paper`` subcommands: name → function adding its parser (with ``handler`` set) to the
#: ``paper`` subparsers.
PAPER_COMMANDS: dict[str, Callable[[argparse._SubParsersAction], None]] = {
    "ground": _add_paper_ground,
    "water": _add_paper_water,
    "stability": stability_cli.add_paper_stability,
}


# --------------------------------------------------------------------------------------------
# parser


def build_parser() -> argparse.ArgumentParser:
    """The ``waterrunner`` argument parser (subcommands set ``handler`` and ``prog``)."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Simulator of the basilisk-inspired water runner robot (Park & Sitti).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_core.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser(
        "params",
        help="list every model parameter and its default",
        description="List every model parameter (SI units) and its default value.",
    )
    p.add_argument("--json", action="store_true", help="print a JSON object name -> value")
    p.set_defaults(handler=_cmd_params)

    p = sub.add_parser(
        "simulate",
        help="run the planar model on ground and print its summaries",
        description="Run the paper's planar model (trot, compliant PRBM pads, level ground).",
    )
    p.add_argument("--ei", required=True, type=_finite_float, help="pad flexural rigidity, N m^2")
    p.add_argument("--freq", required=True, type=_finite_float, metavar="HZ", help="crank Hz")
    p.add_argument("--kd", type=_finite_float, default=0.003, help="PRBM joint damping K_d, N m s")
    p.add_argument(
        "--duration", type=_finite_float, default=2.0, metavar="S", help="simulated time, s"
    )
    p.add_argument("--friction", choices=FRICTION_MODES, default="regularized")
    p.add_argument("--dt", type=_finite_float, default=None, help="largest integration step, s")
    p.add_argument(
        "--param",
        type=_param_assignment,
        action="append",
        metavar="NAME=VALUE",
        help="override any other parameter (repeatable; see `waterrunner params`)",
    )
    p.add_argument(
        "--record-every",
        type=_positive_int,
        default=1,
        metavar="N",
        help="keep every N-th step in the CSV (summaries use every step)",
    )
    p.add_argument("--json", action="store_true", help="print the summaries as JSON")
    p.add_argument("--csv", metavar="FILE", help="write the trajectory to FILE")
    p.set_defaults(handler=_cmd_simulate)

    stability_cli.add_subparsers(sub)
    record_cli.add_subparsers(sub)
    baselines_cli.add_subparsers(sub)

    p = sub.add_parser(
        "water",
        help="run the planar model on water and print whether it stays up",
        description="Run the paper's planar model on water (Eq. 14 drag on the pads, slap, "
        "air cavity) and print whether it sank, its lift / weight and the peak pad pressure.",
    )
    p.add_argument("--ei", required=True, type=_finite_float, help="pad flexural rigidity, N m^2")
    p.add_argument("--freq", required=True, type=_finite_float, metavar="HZ", help="crank Hz")
    p.add_argument("--kd", type=_finite_float, default=0.003, help="PRBM joint damping K_d, N m s")
    p.add_argument(
        "--duration", type=_finite_float, default=3.0, metavar="S", help="simulated time, s"
    )
    p.add_argument(
        "--param",
        type=_param_assignment,
        action="append",
        metavar="NAME=VALUE",
        help="override any other parameter (repeatable; see `waterrunner params`)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(handler=_cmd_water)

    p = sub.add_parser(
        "min-freq",
        help="lowest crank frequency at which the planar robot stays up on water",
        description="Bisect on the crank frequency for the lowest one at which the planar "
        "robot's body stays out of the water for the whole run.",
    )
    p.add_argument(
        "--ei",
        type=_finite_float,
        default=None,
        help="pad flexural rigidity, N m^2 (default: the default parameter, 1.22e-3)",
    )
    p.add_argument("--lo", type=_finite_float, default=1.0, metavar="HZ", help="bracket low end")
    p.add_argument("--hi", type=_finite_float, default=15.0, metavar="HZ", help="bracket top")
    p.add_argument("--tol", type=_finite_float, default=0.1, metavar="HZ", help="tolerance, Hz")
    p.add_argument(
        "--duration",
        type=_finite_float,
        default=3.0,
        metavar="S",
        help="how long the robot must stay up, s (default: 3)",
    )
    p.add_argument(
        "--param",
        type=_param_assignment,
        action="append",
        metavar="NAME=VALUE",
        help="override any other parameter (repeatable)",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(handler=_cmd_min_freq)

    p = sub.add_parser(
        "paper",
        help="reproduce the paper's figures",
        description="Reproduce the paper's figures; one subcommand per group of figures.",
    )
    paper_sub = p.add_subparsers(dest="figure", metavar="FIGURES", required=True)
    for add in PAPER_COMMANDS.values():
        add(paper_sub)
    stability_cli.configure_paper_group(p, paper_sub)
    return parser


def _prog_of(args: argparse.Namespace) -> str:
    """``waterrunner simulate``, ``waterrunner paper ground``: the subcommand's name."""
    words = [PROG, args.command]
    if getattr(args, "figure", None):
        words.append(args.figure)
    return " ".join(words)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 run failed, 2 usage)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed usage / help / the error
        return exc.code if isinstance(exc.code, int) else 2
    args.prog = _prog_of(args)
    try:
        return int(args.handler(args))
    except _UsageError as err:
        print(f"{err.prog}: error: {err}", file=sys.stderr)
        return 2
    except InvalidParameterError as err:
        print(f"{args.prog}: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `waterrunner params | head`: stop quietly
        try:
            sys.stdout = open(os.devnull, "w")  # silence the flush at exit
        except OSError:
            pass
        return 1
    except (WaterrunnerError, OSError) as err:
        print(f"{args.prog}: error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{args.prog}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
