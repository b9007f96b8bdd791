"""``waterrunner params``: every model parameter and its default."""

from __future__ import annotations

import argparse
from typing import Any

from waterrunner import _core
from waterrunner.cli._args import print_json, print_table

__all__ = ["add_params"]


def add_params(sub: Any) -> None:
    """Add ``params`` to the top-level subparsers."""
    p = sub.add_parser(
        "params",
        help="list every model parameter and its default",
        description="List every model parameter (SI units) and its default value.",
    )
    p.add_argument("--json", action="store_true", help="print a JSON object name -> value")
    p.set_defaults(handler=_cmd_params)


def _cmd_params(args: argparse.Namespace) -> int:
    params = dict(sorted(_core.default_params().items()))
    if args.json:
        print_json(params)
    else:
        print_table([(k, f"{v:.6g}") for k, v in params.items()], ("parameter", "default (SI)"))
    return 0
