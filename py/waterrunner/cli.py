"""The ``waterrunner`` command line.

Subcommands::

    waterrunner params [--json]
    waterrunner simulate --ei EI --freq HZ [--kd K_D] [--duration S] [--friction MODE]
                         [--dt DT] [--param NAME=VALUE ...] [--record-every N]
                         [--json] [--csv FILE]
    waterrunner paper ground --out DIR [--duration S] [--friction MODE] [--quiet] [--json]
    waterrunner stability ..., stability-map ..., paper stability ..., paper --out DIR
        (see waterrunner.stability_cli)

``paper`` is a group: each paper reproduction (``ground`` now; ``water``, ``stability`` later) is
one subcommand registered in :data:`PAPER_COMMANDS`. Every subcommand that prints results takes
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

from waterrunner import _core, stability_cli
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


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        return f if math.isfinite(f) else None
    return obj


def _print_json(obj: Any) -> None:
    sys.stdout.write(json.dumps(_jsonable(obj), indent=2, allow_nan=False) + "\n")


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
# paper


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
    p.add_argument("--quiet", action="store_true", help="no progress line on stderr")
    p.add_argument("--json", action="store_true", help="print the manifest as JSON")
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
    if args.json:
        _print_json(manifest)
        return 0
    print(f"wrote {len(manifest['files'])} files to {manifest['out_dir']}:")
    for name, path in manifest["files"].items():
        print(f"  {name:<14} {path}")
    return 0


#: ``paper`` subcommands: name → function adding its parser (with ``handler`` set) to the
#: ``paper`` subparsers. Add ``water`` and ``stability`` here.
PAPER_COMMANDS: dict[str, Callable[[argparse._SubParsersAction], None]] = {
    "ground": _add_paper_ground,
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
