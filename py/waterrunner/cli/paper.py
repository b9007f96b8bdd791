"""``waterrunner paper``: the paper's reproductions, one subcommand each, and all of them.

::

    waterrunner paper ground --out DIR [--duration S] [--friction MODE] [--quiet] [--json]
    waterrunner paper water --out DIR [--ei-count N] [--ground-duration S]
                            [--water-duration S] [--friction MODE] [--quiet] [--json]
    waterrunner paper stability --out DIR [--ei ...] [--kd ...] [--freq ...] [--dt DT]
                                [--periods N] [--param NAME=VALUE ...] [--quiet] [--json]
    waterrunner paper --out DIR [--quiet] [--json]

Each reproduction (:mod:`waterrunner.paper`) is one entry of :data:`PAPER_COMMANDS`. ``paper
stability`` uses the paper's contact unless told otherwise. ``paper --out DIR`` runs every
reproduction (ground, water, stability) and writes one report
(:mod:`waterrunner.paper.report`). ``--out``, ``--quiet`` and ``--json`` may come before the
part too (``paper --out DIR ground``). Matplotlib is imported only by the handlers.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

from waterrunner import _core
from waterrunner.cli._args import (
    EXECUTION_FLAGS,
    UsageError,
    add_execution_options,
    add_json_option,
    add_param_option,
    add_quiet_option,
    api_errors,
    axis_values,
    executor_from,
    finite_float,
    parse_axis,
    positive_int,
    print_json,
    required_out,
)
from waterrunner.planar import FRICTION_MODES

__all__ = ["PAPER_COMMANDS", "add_paper"]


def _add_reproduction_options(p: argparse.ArgumentParser) -> None:
    """The options every paper reproduction shares: friction, overrides, quiet, JSON."""
    p.add_argument(
        "--friction", choices=FRICTION_MODES, default="regularized", help="ground friction law"
    )
    add_param_option(p, "override a parameter in every run (repeatable; not ei)")
    add_quiet_option(p, "no progress lines on stderr")
    add_json_option(p, "print the manifest as JSON")


def _add_part_out(p: argparse.ArgumentParser) -> None:
    """A part's ``--out``, required but also accepted before the part (``paper --out DIR
    ground``): SUPPRESS keeps the group's value, :func:`required_out` asks for one."""
    p.add_argument(
        "--out",
        type=Path,
        default=argparse.SUPPRESS,
        metavar="DIR",
        help="output folder (required; may also come before the part)",
    )


def _print_manifest(args: argparse.Namespace, manifest: dict[str, Any], width: int) -> None:
    """The manifest as JSON (``--json``), or its files, names padded to ``width``."""
    if args.json:
        print_json(manifest)
        return
    print(f"wrote {len(manifest['files'])} files to {manifest['out_dir']}:")
    for name, path in manifest["files"].items():
        print(f"  {name:<{width}} {path}")


def _names_width(manifest: dict[str, Any]) -> int:
    return max(14, *(len(name) for name in manifest["files"]))


# --------------------------------------------------------------------------------------------
# paper ground

_GROUND_FLAGS = {"duration": "--duration", "friction": "--friction", "out_dir": "--out"}


def _add_paper_ground(sub: Any) -> None:
    p = sub.add_parser(
        "ground",
        help="ground locomotion: Figs. 4, 6-9 and report.md",
        description="Reproduce the paper's ground figures (Figs. 4, 6, 7, 8, 9) as PNG + CSV, "
        "with report.md comparing the paper's statements with our numbers.",
    )
    _add_part_out(p)
    p.add_argument(
        "--duration",
        type=finite_float,
        default=3.0,
        metavar="S",
        help="simulated time of every run, s (default: 3, at least 1)",
    )
    _add_reproduction_options(p)
    p.set_defaults(handler=_cmd_paper_ground)


def _cmd_paper_ground(args: argparse.Namespace) -> int:
    from waterrunner.paper.ground import reproduce_ground  # matplotlib only when needed

    params = dict(args.param or [])
    with api_errors(args, _GROUND_FLAGS, params):
        manifest = reproduce_ground(
            required_out(args),
            duration=args.duration,
            friction=args.friction,
            params=params,
            progress=not args.quiet,
        )
    _print_manifest(args, manifest, _names_width(manifest))
    return 0


# --------------------------------------------------------------------------------------------
# paper water

_WATER_FLAGS = {
    "ei_count": "--ei-count",
    "ground_duration": "--ground-duration",
    "water_duration": "--water-duration",
    "friction": "--friction",
    "out_dir": "--out",
    **EXECUTION_FLAGS,
}


def _add_paper_water(sub: Any) -> None:
    p = sub.add_parser(
        "water",
        help="water locomotion and the footpad cost: Figs. 10, 11 and report.md",
        description="Reproduce the paper's water figures (Fig. 10: lift reduction vs EI; "
        "Fig. 11: the cost Psi of Eq. 15) and the minimum running frequency on water, as "
        "PNG + CSV, with report.md comparing the paper's statements with our numbers.",
    )
    _add_part_out(p)
    p.add_argument(
        "--ei-count",
        type=positive_int,
        default=20,
        metavar="N",
        help="log-spaced EI values on 2.83e-5 ... 6.11e-3 N m^2, plus the paper's named ones "
        "(default: 20, at least 2)",
    )
    p.add_argument(
        "--ground-duration",
        type=finite_float,
        default=6.0,
        metavar="S",
        help="simulated time of each ground run of Psi, s (default: 6, at least 1)",
    )
    p.add_argument(
        "--water-duration",
        type=finite_float,
        default=2.0,
        metavar="S",
        help="simulated time of each pressure run on water, s (default: 2)",
    )
    _add_reproduction_options(p)
    p.set_defaults(handler=_cmd_paper_water)


def _cmd_paper_water(args: argparse.Namespace) -> int:
    from waterrunner.paper.water import reproduce_water  # matplotlib only when needed

    params = dict(args.param or [])
    with api_errors(args, _WATER_FLAGS, params):
        manifest = reproduce_water(
            required_out(args),
            ei_count=args.ei_count,
            ground_duration=args.ground_duration,
            water_duration=args.water_duration,
            friction=args.friction,
            params=params,
            progress=not args.quiet,
        )
    _print_manifest(args, manifest, _names_width(manifest))
    return 0


# --------------------------------------------------------------------------------------------
# paper stability

#: The defaults of waterrunner.paper.stability, repeated to keep matplotlib out of parsing.
_MAP_EI = list(_core.STABILITY_MAP_AXES["ei"])
_MAP_KD = list(_core.STABILITY_MAP_AXES["k_d"])

_STABILITY_FLAGS = {
    "ei": "--ei",
    "k_d": "--kd",
    "freq_hz": "--freq",
    "dt": "--dt",
    "transient_periods": "--periods",
    "out_dir": "--out",
}


def _add_paper_stability(sub: Any) -> None:
    p = sub.add_parser(
        "stability",
        help="stability: Figs. 12-13 and report.md",
        description="Reproduce the paper's stability figures (Fig. 12: phase plots and "
        "Floquet multipliers; Fig. 13: the stability map) as PNG + CSV, with report.md. "
        "Uses the paper's tip-only ground contact (joint_contact = 0) unless --param says "
        "otherwise.",
    )
    _add_part_out(p)
    p.add_argument(
        "--ei",
        type=parse_axis,
        nargs="+",
        default=[_MAP_EI],
        metavar="EI",
        help=f"EI values of the map, N m^2 (default Fig. 13's {', '.join(map(str, _MAP_EI))})",
    )
    p.add_argument(
        "--kd",
        type=parse_axis,
        nargs="+",
        default=[_MAP_KD],
        metavar="K_D",
        help=f"K_d values of the map, N m s (default Fig. 13's {', '.join(map(str, _MAP_KD))})",
    )
    p.add_argument(
        "--freq",
        type=parse_axis,
        nargs="+",
        default=[[float(f) for f in range(1, 8)]],
        metavar="HZ",
        help="running frequencies of the map (default 1:7)",
    )
    p.add_argument(
        "--dt",
        type=finite_float,
        default=None,
        help=f"integration step, s (default: {_core.FLOQUET_DEFAULT_DT:g}, the Floquet step)",
    )
    p.add_argument(
        "--periods",
        type=positive_int,
        default=40,
        metavar="N",
        help="crank periods of each transient from rest (default 40)",
    )
    add_param_option(p, "override a parameter (repeatable; not ei or k_d)")
    add_execution_options(p, "map cell", shared=True)
    add_quiet_option(p, "no progress line on stderr")
    add_json_option(p, "print the manifest as JSON")
    p.set_defaults(handler=_cmd_paper_stability)


def _cmd_paper_stability(args: argparse.Namespace) -> int:
    from waterrunner.paper.stability import reproduce_stability

    params = dict(args.param or [])
    with api_errors(args, _STABILITY_FLAGS, params):
        manifest = reproduce_stability(
            required_out(args),
            ei=axis_values(args.ei),
            k_d=axis_values(args.kd),
            freq_hz=axis_values(args.freq),
            dt=args.dt,
            transient_periods=args.periods,
            params=params,
            progress=not args.quiet,
            executor=executor_from(args),
        )
    _print_manifest(args, manifest, 24)
    return 0


# --------------------------------------------------------------------------------------------
# paper (the group), paper --out DIR

#: ``paper`` subcommands: name → function adding its parser (with ``handler`` set) to the
#: ``paper`` subparsers.
PAPER_COMMANDS: dict[str, Callable[[Any], None]] = {
    "ground": _add_paper_ground,
    "water": _add_paper_water,
    "stability": _add_paper_stability,
}


def add_paper(sub: Any) -> None:
    """Add ``paper`` and its :data:`PAPER_COMMANDS` to the top-level subparsers; ``paper --out
    DIR`` without a subcommand runs every part into one report."""
    p = sub.add_parser(
        "paper",
        help="reproduce the paper's figures",
        description="Reproduce the paper's figures; one subcommand per group of figures.",
    )
    paper_sub = p.add_subparsers(dest="figure", metavar="FIGURES", required=False)
    for add in PAPER_COMMANDS.values():
        add(paper_sub)
    p.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="output folder of all parts (with a part: that part's, as after it)",
    )
    add_execution_options(p, "stability map cell")
    add_quiet_option(p, "no progress lines on stderr")
    add_json_option(p, "print the manifest as JSON")
    p.set_defaults(handler=_cmd_paper_all)


def _cmd_paper_all(args: argparse.Namespace) -> int:
    from waterrunner.paper.report import reproduce_all, verdict_table

    if getattr(args, "ray", None) in PAPER_COMMANDS:
        raise UsageError(
            args.prog,
            f"--ray took {args.ray!r} for its address: put --ray after the part "
            f"(paper {args.ray} ... --ray) or give the address (--ray HOST:PORT)",
        )
    if args.out is None:
        raise UsageError(args.prog, "give a part (ground, water, stability) or --out DIR")
    with api_errors(args, EXECUTION_FLAGS):
        manifest = reproduce_all(args.out, progress=not args.quiet, executor=executor_from(args))
    if args.json:
        print_json(manifest)
        return 0
    for part, m in manifest["parts"].items():
        print(f"{part}: {len(m['files'])} files in {m['out_dir']}")
    for part in manifest["missing"]:
        print(f"{part}: not available in this build")
    print(f"report: {manifest['files']['report_md']}")
    print(f"verdicts: {manifest['files']['verdicts_md']}\n")
    print(verdict_table(manifest))
    return 0
