"""The paper reports' templates (``waterrunner/paper/templates/*.md``) and how they are filled.

The reports' text itself is checked by the reproductions' tests (``test_cli.py``,
``test_cli_water.py``, ``test_stability_cli.py``) and was compared with the text of the
functions the templates replaced.
"""

from __future__ import annotations

import ast
import importlib
from importlib import resources
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from waterrunner.paper import _template
from waterrunner.paper._template import Template
from waterrunner.paper.stability import report as stability_report
from waterrunner.paper.stability.numbers import paper_numbers

TEMPLATES = ("ground", "stability", "water")


@pytest.mark.parametrize("name", TEMPLATES)
def test_templates_are_package_data(name):
    """Read through importlib.resources, as an installed wheel reads them (maturin ships every
    file of the python-source package)."""
    path = resources.files("waterrunner.paper") / "templates" / f"{name}.md"
    assert path.is_file()
    blocks = _template.blocks(name)
    assert "report" in blocks and len(blocks) > 5
    assert blocks["report"][0].startswith("# ")


def _blocks_rendered(name: str) -> set[str]:
    """The blocks the report module renders: the first argument of each ``t(...)`` call (a
    literal, either branch of ``a if c else b``, or ``f"caption.{key}"`` for its FIGURES)."""
    module = importlib.import_module(f"waterrunner.paper.{name}.report")
    tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))
    found: set[str] = set()

    def add(node: ast.expr) -> None:
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            found.add(node.value)
        elif isinstance(node, ast.IfExp):
            add(node.body)
            add(node.orelse)
        elif isinstance(node, ast.JoinedStr):
            prefix = node.values[0]
            assert isinstance(prefix, ast.Constant) and prefix.value == "caption."
            found.update(f"caption.{key}" for key in module.FIGURES)
        else:
            raise AssertionError(f"unexpected block argument: {ast.unparse(node)}")

    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "t":
            add(node.args[0])
    return found


@pytest.mark.parametrize("name", TEMPLATES)
def test_the_renderer_and_the_template_name_the_same_blocks(name):
    rendered = _blocks_rendered(name)
    assert {"report", "figure"} <= rendered
    assert rendered == set(_template.blocks(name))  # none missing, none left unused


def _stability_numbers(stable_designs: list[list[float]]) -> dict:
    """The ``numbers`` of a stability manifest, made up: what the report reads of them."""
    result = {
        "classification": "stable_limit_cycle",
        "multipliers": [[0.5, 0.0], [0.1, 0.2], [0.1, -0.2]],
        "max_abs": 0.5,
        "settling_time": 1.13,
        "measured_settling_time": None,
        "perturbed_settling_time": float("nan"),
        "condition": float("inf"),
        "rank": 4,
        "iterations": 3,
        "residual": 1e-13,
        "fd_sensitivity": None,
    }
    return {
        "shooting": result,
        "lstsq_closed": result,
        "lstsq_paper": result,
        "joint_contact_1": {**result, "classification": "chaotic", "max_abs": 6.5},
        "map": {
            "stable_all_frequencies": stable_designs,
            "stable_fraction_by_ei": [1.0],
            "stable_fraction_by_k_d": [0.5, 1.0],
            "stable_fraction_by_freq": [0.75],
            "unstable_classes": {"unstable_periodic": 0, "chaotic": 1},
        },
        "paper": paper_numbers(),
    }


@pytest.mark.parametrize("joint_contact", [0.0, 1.0])
def test_the_stability_report_reads_the_same_with_or_without_its_optional_paragraph(
    joint_contact,
):
    """The joint-contact paragraph (paper contact only) brings its own blank line: one blank
    line before the table either way, none doubled; every field is filled."""
    files = {key: Path(f"/out/{key}.png") for key in stability_report.FIGURES}
    smap = SimpleNamespace(ei=np.array([1e-3]), k_d=np.array([1e-3, 2e-3]), freq_hz=np.array([5.0]))
    numbers = _stability_numbers([[1e-3, 2e-3]] if joint_contact else [])
    text = stability_report.render_report(
        files, numbers, smap, 5e-5, {"joint_contact": joint_contact}
    )
    assert text.startswith("# Stability") and text.endswith(".*\n\n")
    assert "\n\n\n" not in text and "{" not in text
    paragraph = (
        "`joint_contact = 0` is the paper's contact model (only the pad tip touches the ground)."
        " With our default (`joint_contact = 1`, contact points at the foot joint too) the "
        "paper's configuration is **chaotic** (max|λ| of the period-T orbit Newton finds: 6.50)."
    )
    assert (paragraph in text) == (joint_contact == 0.0)
    assert ".\n\n| paper statement | paper value | ours |\n|---|---|---|\n| Fig. 12:" in text
    assert "0.5000, 0.1000+0.2000i, 0.1000-0.2000i" in text
    assert "condition ∞" in text and "measured from rest —; from a small perturbation" in text
    designs = "(1e-3, 2) |" if joint_contact else "K_d mN m s): none |"
    assert designs in text
    assert "by f 5 Hz 75% |" in text and "unstable periodic 0, chaotic 1 |" in text
    assert text.count("![") == len(stability_report.FIGURES)


@pytest.fixture
def template(tmp_path, monkeypatch):
    """A template ``demo`` written to a temporary ``templates/`` folder."""
    (tmp_path / "templates").mkdir()
    (tmp_path / "templates" / "demo.md").write_text(
        "A comment before the first block.\n"
        "<!-- report -->\n"
        "# {title}\n"
        "\n"
        "| x | y |\n"
        "{rows}\n"
        "\n"
        "{optional}\n"
        "end: {value:?.2f} {ei:sci}, {{braces}}\n"
        "<!-- row -->\n"
        "| {x:g} | {y:?} |\n"
        "<!-- section -->\n"
        "## More\n"
        "\n",
        encoding="utf-8",
    )
    monkeypatch.setattr(_template.resources, "files", lambda package: tmp_path)
    _template.blocks.cache_clear()
    yield Template("demo", {"sci": lambda v: f"<{v:.1e}>"})
    _template.blocks.cache_clear()


def test_blocks_run_to_the_next_marker(template):
    blocks = _template.blocks("demo")
    assert list(blocks) == ["report", "row", "section"]
    assert blocks["section"] == ("## More", "")


def test_list_lines_specs_and_none(template):
    rows = [template("row", x=1.5, y="a"), template("row", x=2, y=None)]
    text = template("report", title="T", rows=rows, optional=[], value=None, ei=2.5e-4)
    assert text == "# T\n\n| x | y |\n| 1.5 | a |\n| 2 | — |\n\nend: — <2.5e-04>, {braces}"
    text = template("report", title="T", rows=[], optional=[template("section")], value=2, ei=1)
    assert text == "# T\n\n| x | y |\n\n## More\n\nend: 2.00 <1.0e+00>, {braces}"


def test_a_missing_block_or_field_is_an_error(template):
    with pytest.raises(KeyError, match="no block 'nope'"):
        template("nope")
    with pytest.raises(KeyError, match="title"):
        template("report", rows=[], optional=[], value=1, ei=1)
