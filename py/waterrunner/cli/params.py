"""``waterrunner params``: every model parameter, or with ``--env`` every key of the env's
configuration, with its default, unit, rule and meaning — all read from the core's tables
(``waterrunner.config_schema()``), nothing retyped here."""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Mapping
from typing import Any

from waterrunner import _core
from waterrunner.cli._args import print_json, print_table

__all__ = ["add_params", "env_rows", "param_rows"]


def add_params(sub: Any) -> None:
    """Add ``params`` to the top-level subparsers."""
    p = sub.add_parser(
        "params",
        help="list every model parameter (or env config key) with its default and meaning",
        description=(
            "List every model parameter (SI units) with its default and meaning (Table I and "
            "docs/model.md); with --env, every key of the env's configuration (the keyword "
            "arguments of WaterRunner-v0, nested keys dotted) with its default, unit and rule."
        ),
    )
    p.add_argument(
        "--env", action="store_true", help="the env's configuration keys instead of the parameters"
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print a JSON object: name -> default (with --env: the schema rows)",
    )
    p.set_defaults(handler=_cmd_params)


def _shown(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, tuple):
        return "(" + ", ".join(_shown(v) for v in value) + ")"
    return str(value)


def _first_sentence(doc: str) -> str:
    """The meaning's first sentence, for the table (``--json`` has it whole)."""
    head, sep, _ = doc.partition(". ")
    return head + "." if sep else doc


def param_rows(schema: Iterable[Mapping[str, Any]]) -> list[tuple[str, str, str]]:
    """``(parameter, default, meaning)`` of the ``params.*`` rows of ``schema``, by name."""
    rows = [
        (r["key"].removeprefix("params."), _shown(r["default"]), _first_sentence(r["doc"]))
        for r in schema
        if r["key"].startswith("params.")
    ]
    return sorted(rows)


def env_rows(schema: Iterable[Mapping[str, Any]]) -> list[tuple[str, str, str, str, str]]:
    """``(key, default, unit, rule, meaning)`` of the env config rows of ``schema``, in the
    core's order (the parameters are ``waterrunner params``' own table)."""
    return [
        (r["key"], _shown(r["default"]), r["unit"], r["rule"], _first_sentence(r["doc"]))
        for r in schema
        if not r["key"].startswith("params.")
    ]


def _cmd_params(args: argparse.Namespace) -> int:
    schema = _core.config_schema()
    if args.env:
        rows = [r for r in schema if not r["key"].startswith("params.")]
        if args.json:
            print_json(rows)
        else:
            headers = ("key", "default", "unit", "rule", "meaning")
            print_table(env_rows(schema), headers)
        return 0
    if args.json:
        print_json(dict(sorted(_core.default_params().items())))
    else:
        print_table(param_rows(schema), ("parameter", "default (SI)", "meaning"))
    return 0
