"""The ``waterrunner readme-tables`` command: the README's result tables
(:mod:`waterrunner.results`).

::

    waterrunner readme-tables [--compute [SOURCE ...]] [--data DIR] [--threads K]
                              [--write FILE | --check FILE] [--quiet] [--json]

Renders every generated block of the README (a table between ``<!-- generated: NAME ... -->``
and ``<!-- end generated: NAME -->``) from the committed results in ``--data`` (default
``docs/results``, run from the repository's root) and prints them (``--json``: name → text).
``--compute`` first recomputes the named sources (none named: all of them; on 2 cores busy with
other work 27 min: the baselines grid 11 min, 3.4 min on idle cores; the shipped policy against
the whole grid on the held-out seeds 17 min; its gait's Floquet analysis 11 s) and writes their
JSON to ``--data``. ``--write FILE`` replaces FILE's blocks in
place; ``--check FILE`` exits 1 naming each block of FILE that is not what the results render.
``make readme`` is ``--compute --write README.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from waterrunner.cli._args import (
    UsageError,
    add_json_option,
    add_quiet_option,
    positive_int,
    print_json,
)

__all__ = ["add_readme_tables"]


def add_readme_tables(sub: Any) -> None:
    """Add ``readme-tables`` to the top-level subparsers."""
    from waterrunner.results import DATA_DIR, SOURCES

    p = sub.add_parser(
        "readme-tables",
        help="the README's result tables: recompute them, print them, write them into README.md",
        description="Render the README's generated result tables from the committed results "
        "(plain JSON), after recomputing them with --compute; --write puts them into the "
        "README, --check says whether it holds them.",
    )
    p.add_argument(
        "--compute",
        nargs="*",
        choices=list(SOURCES),
        metavar="SOURCE",
        help=f"recompute these results first and write them to --data ({', '.join(SOURCES)}; "
        "none named: all)",
    )
    p.add_argument(
        "--data",
        type=Path,
        default=DATA_DIR,
        metavar="DIR",
        help="the folder of the results' JSON files",
    )
    p.add_argument(
        "--threads",
        type=positive_int,
        metavar="K",
        help="threads of each batch with --compute (default: all; results do not depend on it)",
    )
    target = p.add_mutually_exclusive_group()
    target.add_argument(
        "--write", type=Path, metavar="FILE", help="replace FILE's generated blocks in place"
    )
    target.add_argument(
        "--check",
        type=Path,
        metavar="FILE",
        help="exit 1 if FILE's generated blocks differ from the rendered ones",
    )
    add_quiet_option(p, "no progress bar on stderr")
    add_json_option(p, "print the blocks as JSON (name -> text)")
    p.set_defaults(handler=_cmd_readme_tables)


def _read(args: argparse.Namespace, path: Path, flag: str) -> str:
    if not path.is_file():
        raise UsageError(args.prog, f"{flag}: no such file {str(path)!r}")
    return path.read_text(encoding="utf-8")


def _cmd_readme_tables(args: argparse.Namespace) -> int:
    from waterrunner import results

    if args.compute is not None:
        for name in args.compute or list(results.SOURCES):
            data = results.compute(name, progress=not args.quiet, threads=args.threads)
            path = results.save(data, name, args.data)
            if not args.quiet:
                print(f"wrote {path}", file=sys.stderr)
    try:
        rendered = results.render(results.load(args.data))
    except FileNotFoundError as err:
        raise UsageError(args.prog, f"--data: {err}") from None
    if args.check is not None:
        held = results.blocks_of(_read(args, args.check, "--check"))
        stale = [name for name, text in rendered.items() if held.get(name) != text]
        unknown = sorted(set(held) - set(rendered))
        for name in stale:
            state = "missing" if name not in held else "differs"
            print(f"{args.check}: block {name} {state}", file=sys.stderr)
        for name in unknown:
            print(f"{args.check}: unknown block {name}", file=sys.stderr)
        if stale or unknown:
            print(
                f"regenerate with `waterrunner readme-tables --write {args.check}`", file=sys.stderr
            )
            return 1
    if args.write is not None:
        text = _read(args, args.write, "--write")
        try:
            new = results.replace_blocks(text, rendered)
        except ValueError as err:
            raise UsageError(args.prog, f"--write: {args.write}: {err}") from None
        if new != text:
            args.write.write_text(new, encoding="utf-8")
        if not args.quiet:
            print(f"{'wrote' if new != text else 'unchanged'}: {args.write}", file=sys.stderr)
    if args.json:
        print_json(rendered)
    elif args.write is None and args.check is None:
        print("\n\n".join(rendered.values()))
    return 0
