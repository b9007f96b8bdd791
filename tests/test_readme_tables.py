"""The README's generated result tables (``waterrunner.results``, ``waterrunner readme-tables``):
the README holds exactly what the committed results in ``docs/results/`` render; a few entries
of those results are what the physics computes today, bit for bit (the full recomputation,
minutes, is ``slow``); the marker grammar; the command's print, check and write modes.

When the physics changes, these fail until the results are regenerated: ``make readme``
(``waterrunner readme-tables --compute --write README.md``).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from waterrunner import results
from waterrunner.baselines import SurfaceSwitching, evaluate
from waterrunner.cli import main
from waterrunner.viz.policies import FixedGait

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DATA = ROOT / results.DATA_DIR
REGENERATE = "make readme (waterrunner readme-tables --compute --write README.md)"


@pytest.fixture(scope="module")
def committed() -> dict:
    return results.load(DATA)


def _plain(obj: object) -> object:
    """As the JSON file holds it."""
    return json.loads(json.dumps(obj, allow_nan=False))


def test_the_readme_holds_what_the_committed_results_render(committed):
    rendered = results.render(committed)
    held = results.blocks_of(README.read_text(encoding="utf-8"))
    assert set(held) == set(results.BLOCKS), "the README's generated blocks"
    stale = [name for name, text in rendered.items() if held[name] != text]
    assert not stale, f"README blocks {stale} are not what docs/results renders: {REGENERATE}"


def test_the_committed_results_are_plain_json_in_their_canonical_form(committed):
    for name, data in committed.items():
        path = DATA / results.SOURCES[name].file
        assert path.read_text(encoding="utf-8") == results.dumps(data), path
        assert data["command"] == results.SOURCES[name].command


# --------------------------------------------------------------------------------------------
# recomputation, bit for bit


@pytest.mark.parametrize(
    ("terrain", "gait", "freq"),
    [
        ("mixed", "trot", 9.0),
        ("mixed", "bound", 10.0),
        ("ground", "pace", 10.0),
        ("water", "trot", 6.0),
    ],
)
def test_baseline_cells_recompute_bit_for_bit(committed, terrain, gait, freq):
    data = committed["baselines"]
    inputs = data["inputs"]
    cell = next(c for c in data["results"][terrain] if (c["gait"], c["freq_hz"]) == (gait, freq))
    r = evaluate(
        FixedGait(gait, freq),
        episodes=inputs["episodes"],
        terrain=terrain,
        seed=inputs["seed"],
        max_episode_steps=inputs["max_episode_steps"],
    )
    got = _plain({"gait": gait, "freq_hz": freq, **r.to_dict(episodes=False)})
    assert got == cell, f"{gait}@{freq:g} on {terrain} changed: {REGENERATE}"


def test_the_switching_baseline_recomputes_bit_for_bit(committed):
    data = committed["baselines"]
    inputs, sw = data["inputs"], data["switching"]
    r = evaluate(
        SurfaceSwitching(sw["ground"], sw["water"]),
        episodes=inputs["episodes"],
        terrain="mixed",
        seed=inputs["seed"],
        max_episode_steps=inputs["max_episode_steps"],
    )
    assert _plain(r.to_dict(episodes=False)) == sw["results"]["mixed"], REGENERATE


def test_the_shipped_policy_recomputes_bit_for_bit(committed):
    from waterrunner.evaluation import compare, load_learned_policy

    data = committed["pretrained"]
    sw = data["switching"]
    c = compare(
        load_learned_policy(data["policy"]["spec"]),
        episodes=data["episodes"],
        terrain=data["terrain"],
        seed=data["seed"],
        best=data["best_gait"],
        switching=SurfaceSwitching(sw["ground"], sw["water"]),
        max_episode_steps=data["max_episode_steps"],
        trace_episodes=0,
    )
    for key, r in c.results.items():
        got = _plain({**r.to_dict(episodes=False), "ends": results.ends(r)})
        assert got == data["results"][key], f"{key} changed: {REGENERATE}"
    assert _plain(c.commands) == data["commands"]


@pytest.mark.slow
@pytest.mark.parametrize("name", list(results.SOURCES))
def test_every_result_recomputes_bit_for_bit(committed, name):
    """The whole of each source (minutes: the baselines grid, the held-out grid)."""
    assert results.compute(name) == committed[name], f"{name} changed: {REGENERATE}"


# --------------------------------------------------------------------------------------------
# the blocks in a text


TEXT = """# A

<!-- generated: one (x) -->
old
<!-- end generated: one -->

prose
<!-- generated: two -->
<!-- end generated: two -->
"""


def test_blocks_are_found_and_replaced_in_place():
    assert results.find_blocks(TEXT) == {"one": (2, 4), "two": (7, 8)}
    new = {"one": "<!-- generated: one (y) -->\na\nb\n<!-- end generated: one -->"}
    new["two"] = "<!-- generated: two -->\n| t |\n<!-- end generated: two -->"
    out = results.replace_blocks(TEXT, new)
    assert out == TEXT.replace(
        "<!-- generated: one (x) -->\nold", "<!-- generated: one (y) -->\na\nb"
    ).replace("<!-- generated: two -->\n", "<!-- generated: two -->\n| t |\n")
    assert results.blocks_of(out) == new
    assert results.replace_blocks(out, new) == out


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("<!-- generated: a -->\n<!-- generated: b -->\n", "opens inside"),
        ("<!-- generated: a -->\n", "never closed"),
        ("<!-- end generated: a -->\n", "not open"),
        ("<!-- generated: a -->\n<!-- end generated: b -->\n", "not open"),
        ("<!-- generated: a -->\n<!-- end generated: a -->\n" * 2, "twice"),
    ],
)
def test_bad_markers_are_named(text, match):
    with pytest.raises(ValueError, match=match):
        results.find_blocks(text)


def test_replace_refuses_unknown_and_missing_blocks():
    only_one = {"one": "<!-- generated: one -->\n<!-- end generated: one -->"}
    with pytest.raises(ValueError, match="unknown generated block"):
        results.replace_blocks(TEXT, only_one)
    extra = {**only_one, "two": "x", "three": "y"}
    with pytest.raises(ValueError, match="no block three"):
        results.replace_blocks(TEXT, extra)


# --------------------------------------------------------------------------------------------
# the command


def test_the_command_prints_checks_and_writes(committed, tmp_path, capsys):
    data = tmp_path / "results"
    shutil.copytree(DATA, data)
    readme = tmp_path / "README.md"
    readme.write_text(README.read_text(encoding="utf-8"), encoding="utf-8")
    rendered = results.render(committed)

    assert main(["readme-tables", "--data", str(data)]) == 0
    assert capsys.readouterr().out == "\n\n".join(rendered.values()) + "\n"
    assert main(["readme-tables", "--data", str(data), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == rendered

    assert main(["readme-tables", "--data", str(data), "--check", str(readme)]) == 0
    stale = readme.read_text(encoding="utf-8").replace("| ground trot |", "| ground trot? |")
    readme.write_text(stale, encoding="utf-8")
    assert main(["readme-tables", "--data", str(data), "--check", str(readme)]) == 1
    err = capsys.readouterr().err
    assert "block baselines-success differs" in err and "--write" in err
    assert main(["readme-tables", "--data", str(data), "--write", str(readme)]) == 0
    assert readme.read_text(encoding="utf-8") == README.read_text(encoding="utf-8")

    assert main(["readme-tables", "--data", str(tmp_path / "nowhere")]) == 2
    assert "--data" in capsys.readouterr().err
    readme.write_text("no blocks\n", encoding="utf-8")
    assert main(["readme-tables", "--data", str(data), "--write", str(readme)]) == 2
    assert "--write" in capsys.readouterr().err and readme.read_text() == "no blocks\n"
