"""The README's result tables: computed by one command, kept as plain JSON, checked by a test.

Every table of README.md whose numbers a command computes sits between two marker comments,
invisible on GitHub::

    <!-- generated: NAME (make readme; docs/results/SOURCE.json: the command it stands for) -->
    | ... |
    <!-- end generated: NAME -->

:func:`render` makes each block (markers included) from the raw results kept in
``docs/results/SOURCE.json``, one file per :data:`SOURCES` entry: plain JSON (the summaries of
:meth:`waterrunner.baselines.BaselineResult.summary`, intervals included, the baselines' picks,
:meth:`waterrunner.gait_stability.GaitStability.summary`, and the inputs that gave them), never
a pickle. :func:`compute` recomputes a source's JSON
with the same calls as the command it names; :func:`replace_blocks` puts rendered blocks into
a text in place of the old ones. ``waterrunner readme-tables`` prints the blocks;
``--compute`` recomputes the JSON first (every source, or those named), ``--write README.md``
replaces the README's blocks and ``--check README.md`` fails where they differ; ``make readme``
is ``--compute --write README.md``.

The physics is deterministic (a seed's episode is the same bit for bit whatever ran beside it
and on any thread count) and the intervals are seeded (:mod:`waterrunner.stats`), so the
committed JSON is exactly what the command computes: ``tests/test_readme_tables.py`` checks
that the README's blocks are what the committed JSON renders, that a few of its entries are
what a recomputation gives, bit for bit, and (slow) that all of them are.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from waterrunner._json import jsonable
from waterrunner._progress import ProgressFn
from waterrunner.stats import rate_cell, value_cell

__all__ = [
    "BLOCKS",
    "DATA_DIR",
    "DEMO_FREQS",
    "DEMO_GAITS",
    "SOURCES",
    "Source",
    "blocks_of",
    "compute",
    "dumps",
    "ends",
    "find_blocks",
    "load",
    "render",
    "replace_blocks",
    "save",
]

#: Where the committed results live, relative to the repository's root.
DATA_DIR = Path("docs") / "results"
#: The command that regenerates everything, named in each block's opening marker.
REGENERATE = "make readme"
#: The episodes and first seed of the baselines grid (``waterrunner baselines``' defaults).
BASELINE_EPISODES, BASELINE_SEED = 64, 0
#: The episodes of the shipped policy's evaluation (``waterrunner evaluate``'s default; its
#: seeds are the held-out :data:`waterrunner.runs.EVAL_SEED` + i).
POLICY_EPISODES = 100
#: The grid ``make demo`` searches the baselines over: the shipped policy's block says whether
#: it picks the gaits the whole grid picks.
DEMO_GAITS = ("trot", "bound")
DEMO_FREQS = (8.0, 9.0, 10.0, 11.0, 12.0)
#: The columns of the mixed-track summary: (gait, Hz), then the switching baseline.
MIXED_COLUMNS = (("trot", 7.0), ("trot", 9.0), ("trot", 11.0), ("trot", 12.0), ("bound", 10.0))

_OPEN = re.compile(r"<!-- generated: ([\w.-]+)(?: \(([^)]*)\))? -->")
_CLOSE = re.compile(r"<!-- end generated: ([\w.-]+) -->")


# --------------------------------------------------------------------------------------------
# computing the sources


def _grid_dict(g: Any) -> dict[str, Any]:
    """A grid's JSON without its wall time (the only number that is not reproducible)."""
    d = g.to_dict(episodes=False)
    d.pop("elapsed_s", None)
    return d


def _compute_baselines(progress: ProgressFn | bool | None, threads: int | None) -> dict[str, Any]:
    from waterrunner.baselines import TERRAINS, grid

    g = grid(
        terrains=TERRAINS,
        episodes=BASELINE_EPISODES,
        seed=BASELINE_SEED,
        num_threads=threads,
        progress=progress,
    )
    return _grid_dict(g)


def ends(result: Any) -> dict[str, dict[str, int]]:
    """Where the episodes of ``result`` that did not succeed ended: outcome → track segment
    name → count, in the order of the outcomes and of the track."""
    from waterrunner.baselines import OUTCOMES

    found: dict[str, dict[int, tuple[str, int]]] = {}
    for i, outcome in enumerate(result.outcome.tolist()):
        if outcome == "success":
            continue
        k = int(result.end_segment[i])
        name = result.segment_names[i][k]
        seen = found.setdefault(outcome, {})
        seen[k] = (name, seen.get(k, (name, 0))[1] + 1)
    return {o: dict(found[o][k] for k in sorted(found[o])) for o in OUTCOMES if o in found}


def _compute_pretrained(progress: ProgressFn | bool | None, threads: int | None) -> dict[str, Any]:
    from waterrunner import runs
    from waterrunner.baselines import (
        DEFAULT_FREQS,
        DEFAULT_GAITS,
        SurfaceSwitching,
        best_gait,
        grid,
    )
    from waterrunner.envs import MAX_EPISODE_STEPS
    from waterrunner.evaluation import PRETRAINED, PRETRAINED_DIR, compare, load_learned_policy

    loaded = load_learned_policy(PRETRAINED)
    config = runs.read_config(PRETRAINED_DIR / "config.yml")
    terrain = loaded.env_kwargs.get("terrain", "mixed")
    limit = loaded.env_kwargs.get("max_episode_steps", MAX_EPISODE_STEPS)
    common: dict[str, Any] = {
        "episodes": POLICY_EPISODES,
        "seed": runs.EVAL_SEED,
        "num_threads": threads,
        "max_episode_steps": limit,
        "env_kwargs": runs.episode_kwargs(loaded.env_kwargs),
    }
    # The search of `waterrunner evaluate` (compare's), kept so that the demo grid's picks can
    # be read off the same cells.
    g = grid(DEFAULT_GAITS, DEFAULT_FREQS, [terrain], switching=True, progress=progress, **common)
    assert g.switching is not None
    best = best_gait(g.cells[terrain])
    c = compare(
        loaded,
        episodes=POLICY_EPISODES,
        terrain=terrain,
        seed=runs.EVAL_SEED,
        best=best,
        switching=g.switching,
        max_episode_steps=limit,
        num_threads=threads,
        trace_episodes=0,
    )
    again = c.results["best_gait"].to_dict(episodes=False)
    if again != g.cells[terrain][(best.gait, best.freq_hz)].to_dict(episodes=False):
        raise RuntimeError(f"{best} gave other numbers on the same seeds: not deterministic")

    def demo(cells: Mapping[tuple[str, float], Any]) -> Any:
        return best_gait(
            {k: r for k, r in cells.items() if k[0] in DEMO_GAITS and k[1] in DEMO_FREQS}
        )

    demo_switching = SurfaceSwitching(demo(g.cells["ground"]), demo(g.cells["water"]))
    return {
        "policy": {
            "spec": PRETRAINED,
            "label": loaded.label,
            "algo": config.get("algo"),
            "timesteps": config.get("timesteps"),
            "training_seed": config.get("seed"),
        },
        "terrain": terrain,
        "episodes": POLICY_EPISODES,
        "seed": runs.EVAL_SEED,
        "max_episode_steps": limit,
        "grid": {"gaits": list(g.gaits), "freqs_hz": list(g.freqs)},
        "best_gait": str(best),
        "switching": {"ground": str(g.switching.ground), "water": str(g.switching.water)},
        "demo_grid": {
            "gaits": list(DEMO_GAITS),
            "freqs_hz": list(DEMO_FREQS),
            "best_gait": str(demo(g.cells[terrain])),
            "switching": {
                "ground": str(demo_switching.ground),
                "water": str(demo_switching.water),
            },
        },
        "results": {
            key: {**r.to_dict(episodes=False), "ends": ends(r)} for key, r in c.results.items()
        },
        "commands": c.commands,
    }


def _compute_gait_stability(
    progress: ProgressFn | bool | None, threads: int | None
) -> dict[str, Any]:
    from waterrunner._progress import track
    from waterrunner.evaluation import PRETRAINED, load_learned_policy
    from waterrunner.gait_stability import GAIT_TERRAINS, gait_floquet

    loaded = load_learned_policy(PRETRAINED)
    terrains = track(GAIT_TERRAINS, progress, "gait stability", "surfaces")
    return {
        "policy": PRETRAINED,
        "terrains": {t: gait_floquet(loaded, t).summary() for t in terrains},
    }


@dataclass(frozen=True)
class Source:
    """One file of ``docs/results/``: what computes it and the command it stands for."""

    name: str
    command: str
    compute: Callable[[ProgressFn | bool | None, int | None], dict[str, Any]]

    @property
    def file(self) -> str:
        return f"{self.name}.json"


#: The computed results, by name.
SOURCES: dict[str, Source] = {
    s.name: s
    for s in (
        Source(
            "baselines",
            f"waterrunner baselines --terrain all --episodes {BASELINE_EPISODES} "
            f"--seed {BASELINE_SEED}",
            _compute_baselines,
        ),
        Source(
            "pretrained",
            f"waterrunner evaluate --policy pretrained --episodes {POLICY_EPISODES}",
            _compute_pretrained,
        ),
        Source(
            "gait-stability",
            "waterrunner stability --policy pretrained --terrain ground|water",
            _compute_gait_stability,
        ),
    )
}


def compute(
    name: str, progress: ProgressFn | bool | None = None, threads: int | None = None
) -> dict[str, Any]:
    """Source ``name``'s results, computed now (JSON-ready: what :func:`save` writes)."""
    source = SOURCES[name]
    data = {"command": source.command, **source.compute(progress, threads)}
    return json.loads(dumps(data))  # exactly what a reader of the file gets


def dumps(data: Mapping[str, Any]) -> str:
    return json.dumps(jsonable(data), indent=1, ensure_ascii=False, allow_nan=False) + "\n"


def save(data: Mapping[str, Any], name: str, directory: str | Path = DATA_DIR) -> Path:
    """Write source ``name``'s ``data`` to ``directory/NAME.json``."""
    path = Path(directory) / SOURCES[name].file
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps(data), encoding="utf-8")
    return path


def load(directory: str | Path = DATA_DIR) -> dict[str, dict[str, Any]]:
    """Every source's committed results from ``directory``.

    Raises:
        FileNotFoundError: naming the missing file.
    """
    out = {}
    for name, source in SOURCES.items():
        path = Path(directory) / source.file
        if not path.is_file():
            raise FileNotFoundError(
                f"no {path} (make it with `waterrunner readme-tables --compute {name}`)"
            )
        out[name] = json.loads(path.read_text(encoding="utf-8"))
    return out


# --------------------------------------------------------------------------------------------
# rendering


def _row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    return [_row(head), "|" + "---|" * len(head), *(_row(r) for r in rows)]


def _cells(data: Mapping[str, Any], terrain: str) -> dict[tuple[str, float], dict[str, Any]]:
    return {(c["gait"], float(c["freq_hz"])): c for c in data["results"][terrain]}


def _seconds(cell: Mapping[str, Any]) -> float:
    return cell["max_episode_steps"] * cell["control_dt"]


def _baselines_success(data: Mapping[str, Any]) -> list[str]:
    inputs = data["inputs"]
    freqs = [float(f) for f in inputs["freqs_hz"]]
    rows = []
    for terrain in inputs["terrains"]:
        cells = _cells(data, terrain)
        for gait in inputs["gaits"]:
            row = [cells[(gait, f)] for f in freqs]
            rows.append(
                [f"{terrain} {gait}", *(rate_cell(c["success_rate"], c["success_ci"]) for c in row)]
            )
    first = data["results"][inputs["terrains"][0]][0]
    head = f"success % of {inputs['episodes']} ({_seconds(first):g} s), 95 % CI"
    return _table([head, *(f"{f:g}" for f in freqs)], rows)


def _baselines_mixed(data: Mapping[str, Any]) -> list[str]:
    cells = _cells(data, "mixed")
    columns = [(f"{g} {f:g} Hz", cells[(g, f)]) for g, f in MIXED_COLUMNS]
    sw = data["switching"]
    name = f"switching: ground {sw['ground']}, water {sw['water']}"
    columns.append((name, sw["results"]["mixed"]))
    kinds = ["flipped", "sank", "diverged", "timeout"]
    if not any(c["fractions"]["diverged"] for _, c in columns):
        kinds.remove("diverged")
    rows = [
        [
            "crosses (95 % CI)",
            *(rate_cell(c["success_rate"], c["success_ci"], "%") for _, c in columns),
        ],
        ["mean speed (m/s)", *(f"{c['speed_mean']:.2f}" for _, c in columns)],
        [
            "electrical COT, pooled (95 % CI)",
            *(value_cell(c["cot"], c["cot_ci"], ".1f") for _, c in columns),
        ],
        [
            f"failures: {' / '.join(kinds)}",
            *(
                " / ".join(f"{100 * c['fractions'][k]:.0f}" for k in kinds) + " %"
                for _, c in columns
            ),
        ],
    ]
    head = f"mixed track, {columns[0][1]['episodes']} starts"
    return _table([head, *(name for name, _ in columns)], rows)


_PLURAL = {"timeout": "timeouts"}


def _failures(cell: Mapping[str, Any]) -> str:
    """``"4 timeouts on the first ground"``, ``"1 flipped (water 1), 2 timeouts (...)"``."""
    parts = []
    for outcome, where in cell["ends"].items():
        count = sum(where.values())
        word = _PLURAL.get(outcome, outcome) if count > 1 else outcome
        names = {k: k.replace("_", " ") for k in where}
        if len(where) == 1:
            parts.append(f"{count} {word} on the {names[next(iter(where))]}")
        else:
            inner = ", ".join(f"{names[k]} {v}" for k, v in where.items())
            parts.append(f"{count} {word} ({inner})")
    return ", ".join(parts) or "–"


_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def _steps(n: int | None) -> str:
    """``3000000`` → ``3·10⁶``."""
    if not n:
        return "?"
    k = int(math.floor(math.log10(n)))
    m = n / 10**k
    if k >= 3 and m == int(m):
        return f"{int(m)}·10{str(k).translate(_SUPERSCRIPT)}"
    return f"{n:,}"


def _pretrained(data: Mapping[str, Any]) -> list[str]:
    r = data["results"]
    p, best, sw = r["policy"], r["best_gait"], r["switching"]
    info = data["policy"]
    algo = str(info["algo"] or "model").upper()
    rows = []
    for name, cell, bold in (
        (f"**{info['spec']}** ({algo}, {_steps(info['timesteps'])} steps)", p, True),
        (f"best fixed gait, {data['best_gait']}", best, False),
        (
            f"switching, {data['switching']['ground']} on ground / "
            f"{data['switching']['water']} on water",
            sw,
            False,
        ),
    ):
        success = rate_cell(cell["success_rate"], cell["success_ci"], "%")
        cot = value_cell(cell["cot"], cell["cot_ci"], ".2f")
        if bold:
            success, cot = f"**{success}**", f"**{cot}**"
        rows.append([name, success, cot, f"{cell['speed_mean']:.2f} m/s", _failures(cell)])
    head = ["policy", "success (95 % CI)", "electrical COT, pooled (95 % CI)", "speed", "failures"]
    lines = _table(head, rows)
    demo = data["demo_grid"]
    same = demo["best_gait"] == data["best_gait"] and demo["switching"] == data["switching"]
    gaits = " and ".join(demo["gaits"])
    freqs = f"{demo['freqs_hz'][0]:g}–{demo['freqs_hz'][-1]:g} Hz"
    if same:
        demo_text = f"over {gaits} at {freqs} (as `make demo` searches) it picks the same gaits"
    else:
        demo_text = (
            f"over {gaits} at {freqs} (as `make demo` searches) it picks {demo['best_gait']} "
            f"and switching {demo['switching']['ground']} / {demo['switching']['water']}"
        )
    grid = data["grid"]
    lo, hi = grid["freqs_hz"][0], grid["freqs_hz"][-1]
    change = 100 * (1 - p["cot"] / best["cot"]) if p["cot"] and best["cot"] else math.nan
    direction = "lower" if change >= 0 else "higher"
    lines += [
        "",
        f"{data['episodes']} held-out seeds ({data['seed']} + i); the baselines searched on the "
        f"same seeds over {', '.join(grid['gaits'])} at {lo:g}–{hi:g} Hz, in hindsight; "
        f"{demo_text}. Against the best fixed gait: success {100 * p['success_rate']:.0f} % "
        f"against {100 * best['success_rate']:.0f} %, a cost of transport "
        f"{abs(change):.0f} % {direction}, {p['speed_mean']:.2f} against "
        f"{best['speed_mean']:.2f} m/s.",
    ]
    return lines


_ORDINALS = {2: "second", 3: "third", 4: "fourth", 5: "fifth"}


def _sci(x: float | None, spec: str = ".1e") -> str:
    """``2.8e-4``, not ``2.8e-04``; ``–`` for None."""
    if x is None:
        return "–"
    return re.sub(r"e([+-])0*(\d)", lambda m: f"e{m[1].replace('+', '')}{m[2]}", f"{x:{spec}}")


def _signed(x: float, spec: str) -> str:
    """``x`` with a typographic minus; a value that rounds to zero is ``+0.0``, not ``−0.0``."""
    text = f"{x:{spec}}"
    if float(text) == 0.0:
        text = f"{0.0:{spec}}"
    return text.replace("-", "−")


def _stability_row(terrain: str, g: Mapping[str, Any]) -> list[str]:
    command = g["command"]
    offsets = ", ".join(
        f"{name} {_signed(v / math.pi, '+.2f')}π"
        for name, v in zip(("FR", "HL", "HR"), command["offsets"], strict=True)
    )
    c, s, q = g["closed_loop"], g["held_shooting"], g["held_lstsq"]

    def modulus(v: float | None, spec: str) -> str:
        return "–" if v is None else f"{v:{spec}}"

    if c["end"]:
        fit = f"the robot {c['end']}"
    else:
        nth = _ORDINALS.get(c["stride"], f"{c['stride']}th")
        every = (
            f" of every {nth} section: the loop's period is {c['stride']} T"
            if c["stride"] > 1
            else ""
        )
        fit = (
            f"residual {modulus(c['relative_residual'], '.2f')}, {c['pairs']} pairs{every}, "
            f"growth {modulus(c['growth'], '.2f')}, {_signed(c['drift_sigmas'] or 0.0, '+.1f')} σ"
        )
    closed = f"{c['classification'].replace('_', ' ')}, max\\|λ\\| {modulus(c['max_abs'], '.3f')}"
    if g["stable"]:
        closed = f"**{closed}**"
    orbit = "" if s["fd_sensitivity"] is not None else ": no period-T orbit"
    held_max = "" if s["max_abs"] is None else f", max\\|λ\\| {s['max_abs']:.3g}"
    shooting = (
        f"{s['classification'].replace('_', ' ')}{orbit} (Newton residual "
        f"{_sci(s['residual'])}{held_max})"
    )
    lstsq = f"{q['classification'].replace('_', ' ')}, max\\|λ\\| {modulus(q['max_abs'], '.3g')}"
    return [
        terrain,
        f"{command['freq_hz']:.2f} Hz, {offsets}",
        f"{closed} ({fit})",
        shooting,
        lstsq,
    ]


def _decay(terrain: str, g: Mapping[str, Any]) -> str | None:
    """``"in 22 crank periods on ground (1.9 s at 0.838 per period)"``: how long the closed
    loop's slowest mode takes to fall to 2 %, for a stable loop."""
    c = g["closed_loop"]
    lam, stride = c["max_abs"], c["stride"]
    if not g["stable"] or lam is None or not 0.0 < lam < 1.0:
        return None
    steps = math.log(0.02) / math.log(lam)  # steps of the fitted map, each `stride` periods
    seconds = steps * stride / g["command"]["freq_hz"]
    unit, per = (
        ("crank periods", "period") if stride == 1 else (f"periods of {stride} T", f"{stride} T")
    )
    time = f"{seconds:.1f}" if seconds < 10 else f"{seconds:.0f}"
    return f"in {steps:.0f} {unit} on {terrain} ({time} s at {lam:.3f} per {per})"


def _gait_stability(data: Mapping[str, Any]) -> list[str]:
    head = [
        "surface",
        "settled command",
        "closed loop (least squares)",
        "held command: shooting",
        "held command: least squares",
    ]
    rows = [_stability_row(t, g) for t, g in data["terrains"].items()]
    first = next(iter(data["terrains"].values()))
    stable = [t for t, g in data["terrains"].items() if g["stable"]]
    unstable = [t for t in data["terrains"] if t not in stable]
    verdict = " and ".join(stable) and f"Floquet-stable on {' and '.join(stable)}"
    if unstable:
        verdict += f"{'; ' if verdict else ''}not shown stable on {' and '.join(unstable)}"
    decays = [d for t, g in data["terrains"].items() if (d := _decay(t, g))]
    decay = f": a perturbation decays to 2 % {' and '.join(decays)}" if decays else ""
    return [
        *_table(head, rows),
        "",
        f"{verdict}{decay}.",
        f"{data['policy']} on the first held-out seed ({first['seed']}): {first['duration_s']:g} "
        f"s of closed loop, the first {first['settle_s']:g} s left out of the fits; the held "
        f"command's step {_sci(first['dt'], '.2g')} s.",
    ]


def _pretrained_commands(data: Mapping[str, Any]) -> list[str]:
    """What the policy commands per surface: the table of ``waterrunner evaluate``'s report."""
    head = [
        "surface under the body",
        "control steps",
        "frequency Hz (mean ± sd)",
        "mean \\|Δf\\| per step Hz",
        "FR offset (R)",
        "HL offset (R)",
        "HR offset (R)",
    ]
    rows = []
    for surface, c in data["commands"].items():
        if not c.get("steps"):
            rows.append([surface, "0", *["–"] * 5])
            continue
        step = c.get("freq_change_hz_mean")
        offsets = [
            f"{_signed(c[f'offset_{o}_mean'] / math.pi, '+.2f')}π "
            f"({c[f'offset_{o}_resultant']:.2f})"
            for o in ("fr", "hl", "hr")
        ]
        rows.append(
            [
                surface,
                str(c["steps"]),
                f"{c['freq_hz_mean']:.2f} ± {c['freq_hz_std']:.2f}",
                "–" if step is None else f"{step:.2f}",
                *offsets,
            ]
        )
    return _table(head, rows)


#: The blocks of the README: name → (source, renderer of the source's data to lines).
BLOCKS: dict[str, tuple[str, Callable[[Mapping[str, Any]], list[str]]]] = {
    "baselines-success": ("baselines", _baselines_success),
    "baselines-mixed": ("baselines", _baselines_mixed),
    "pretrained": ("pretrained", _pretrained),
    "pretrained-commands": ("pretrained", _pretrained_commands),
    "gait-stability": ("gait-stability", _gait_stability),
}


def render(
    data: Mapping[str, Mapping[str, Any]], names: Sequence[str] | None = None
) -> dict[str, str]:
    """Each block (name → its text, both markers included, no final newline) rendered from
    ``data`` (source → its JSON, as :func:`load` gives)."""
    out = {}
    for name in BLOCKS if names is None else names:
        source, renderer = BLOCKS[name]
        command = data[source]["command"]
        origin = f"{REGENERATE}; docs/results/{SOURCES[source].file}: {command}"
        opener = f"<!-- generated: {name} ({origin}) -->"
        out[name] = "\n".join([opener, *renderer(data[source]), f"<!-- end generated: {name} -->"])
    return out


# --------------------------------------------------------------------------------------------
# the blocks in a text


def find_blocks(text: str) -> dict[str, tuple[int, int]]:
    """Each generated block of ``text``: name → (index of its opening line, index of its
    closing line), lines counted from 0.

    Raises:
        ValueError: a block opened twice, inside another, never closed, or a closing marker
            without its opening one (naming the line).
    """
    found: dict[str, tuple[int, int]] = {}
    current: tuple[str, int] | None = None
    for i, line in enumerate(text.splitlines()):
        opening, closing = _OPEN.fullmatch(line.strip()), _CLOSE.fullmatch(line.strip())
        if opening:
            if current is not None:
                raise ValueError(f"line {i + 1}: block {opening[1]!r} opens inside {current[0]!r}")
            if opening[1] in found:
                raise ValueError(f"line {i + 1}: block {opening[1]!r} appears twice")
            current = (opening[1], i)
        elif closing:
            if current is None or closing[1] != current[0]:
                raise ValueError(f"line {i + 1}: block {closing[1]!r} closes but is not open")
            found[current[0]] = (current[1], i)
            current = None
    if current is not None:
        raise ValueError(f"line {current[1] + 1}: block {current[0]!r} is never closed")
    return found


def blocks_of(text: str) -> dict[str, str]:
    """Each generated block of ``text``: name → its lines, markers included (as :func:`render`
    gives them)."""
    lines = text.splitlines()
    return {name: "\n".join(lines[a : b + 1]) for name, (a, b) in find_blocks(text).items()}


def replace_blocks(text: str, rendered: Mapping[str, str]) -> str:
    """``text`` with each of its generated blocks replaced by ``rendered``'s.

    Raises:
        ValueError: a block of ``text`` that ``rendered`` does not have, one of ``rendered``
            that ``text`` lacks (its markers must be placed by hand once), or bad markers.
    """
    where = find_blocks(text)
    unknown = sorted(set(where) - set(rendered))
    if unknown:
        raise ValueError(
            f"unknown generated block(s) {', '.join(unknown)} (known: {', '.join(rendered)})"
        )
    missing = [name for name in rendered if name not in where]
    if missing:
        raise ValueError(
            f"no block {', '.join(missing)}: put '<!-- generated: NAME -->' and "
            "'<!-- end generated: NAME -->' lines where it belongs"
        )
    lines = text.splitlines()
    for name, (a, b) in sorted(where.items(), key=lambda item: -item[1][0]):
        lines[a : b + 1] = rendered[name].split("\n")
    return "\n".join(lines) + ("\n" if text.endswith("\n") else "")
