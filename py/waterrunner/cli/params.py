"""``waterrunner params``: every model parameter, or with ``--env`` every key of the env's
configuration, with its default, unit, rule and meaning — all read from the core's tables
(``waterrunner.config_schema()``), nothing retyped here."""

from __future__ import annotations

import argparse
import re
from collections.abc import Iterable, Mapping
from typing import Any

from waterrunner import _core
from waterrunner.cli._args import add_json_option, print_json, print_table

__all__ = ["DIMENSIONLESS", "add_params", "env_rows", "param_rows", "split_unit"]

#: How ``waterrunner params`` shows a dimensionless parameter's unit (as docs/model.md does).
DIMENSIONLESS = "–"


def add_params(sub: Any) -> None:
    """Add ``params`` to the top-level subparsers."""
    p = sub.add_parser(
        "params",
        help="list every model parameter (or env config key) with its default, unit and meaning",
        description=(
            "List every model parameter with its default, SI unit ('–': dimensionless) and "
            "meaning (Table I and docs/model.md); with --env, every key of the env's "
            "configuration (the keyword arguments of WaterRunner-v0, nested keys dotted) with "
            "its default, unit and rule."
        ),
    )
    p.add_argument(
        "--env", action="store_true", help="the env's configuration keys instead of the parameters"
    )
    add_json_option(p, "print a JSON object: name -> default (with --env: the schema rows)")
    p.set_defaults(handler=_cmd_params)


def _shown(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, tuple):
        return "(" + ", ".join(_shown(v) for v in value) + ")"
    return str(value)


def _first_sentence(doc: str) -> str:
    """The meaning's first sentence, for the table (``--json`` has it whole): up to the first
    full stop outside parentheses, so that ``(Eq. 14: 0.707)`` does not end it."""
    depth = 0
    for i, ch in enumerate(doc):
        depth += (ch == "(") - (ch == ")")
        if ch == "." and depth == 0 and doc[i + 1 : i + 2] in ("", " "):
            return doc[: i + 1]
    return doc


#: A unit symbol of a doc line (SI, as docs/model.md writes them), with its power.
_SYMBOL = re.compile(r"(?:kg|m|s|N|rad|V|A|Ω|Hz|W|J|Pa)[²³⁴]?")

#: Where a doc line may state its unit: a parenthesis that opens with it (``m_r (kg)``,
#: ``(N m², the paper's ...)``, ``(N m/A = V s/rad)``), or a comma's tail before the source
#: (``..., rad (docs/model.md §2 ...``).
_PLACE = re.compile(r"\((?P<paren>[^(),;:=]+?)(?= =|[),;:])|, (?P<comma>[^(),;:]+?)(?= \()")


def _is_unit(text: str) -> bool:
    """``kg m²``, ``N m s/rad``, ``1/s``: unit symbols separated by spaces and slashes."""
    words = re.split(r" |/", text.strip())
    return all(_SYMBOL.fullmatch(w) or (i == 0 and w == "1") for i, w in enumerate(words))


def split_unit(doc: str) -> tuple[str, str]:
    """``(unit, meaning)`` of a parameter's doc line: the unit it states first
    (:data:`DIMENSIONLESS` if none), and the doc without it.

    >>> split_unit("Robot mass m_r (kg) without the pads (Table I: 0.1).")
    ('kg', 'Robot mass m_r without the pads (Table I: 0.1).')
    >>> split_unit("Rigidity EI (N m², the paper's unit) (default 1.22e-3).")
    ('N m²', "Rigidity EI (the paper's unit) (default 1.22e-3).")
    >>> split_unit("Angle of the pad (joint → tip), rad (docs/model.md §2: 150°).")
    ('rad', 'Angle of the pad (joint → tip) (docs/model.md §2: 150°).')
    >>> split_unit("Drag coefficient C_D* (Eq. 14: 0.707).")
    ('–', 'Drag coefficient C_D* (Eq. 14: 0.707).')
    """
    for m in _PLACE.finditer(doc):
        kind = "paren" if m["paren"] is not None else "comma"
        unit = m[kind].strip()
        if not _is_unit(unit):
            continue
        start, end = m.span(kind)
        if kind == "comma":  # "..., rad (docs" -> "... (docs"
            return unit, doc[: start - 2] + doc[end:]
        rest = doc[end:]
        if rest.startswith(")"):  # "m_r (kg) without" -> "m_r without"
            return unit, doc[: start - 1].rstrip() + rest[1:]
        # "(N m², the paper's" -> "(the paper's"; "(N m/A = V s/rad)" -> "(= V s/rad)"
        return unit, doc[:start] + rest.removeprefix(",").removeprefix(";").lstrip()
    return DIMENSIONLESS, doc


def param_rows(schema: Iterable[Mapping[str, Any]]) -> list[tuple[str, str, str, str]]:
    """``(parameter, default, unit, meaning)`` of the ``params.*`` rows of ``schema``, by name.
    The core's parameter rows state the unit in their doc line (their ``unit`` field is empty):
    :func:`split_unit` takes it from there, unless the row's ``unit`` gives it."""
    rows = []
    for r in schema:
        if r["key"].startswith("params."):
            unit, meaning = split_unit(r["doc"])
            name = r["key"].removeprefix("params.")
            rows.append((name, _shown(r["default"]), r["unit"] or unit, _first_sentence(meaning)))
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
        print_table(param_rows(schema), ("parameter", "default", "unit", "meaning"))
    return 0
