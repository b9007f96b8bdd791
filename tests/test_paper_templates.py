"""The paper reports' templates (``waterrunner/paper/templates/*.md``) and how they are filled.

The reports' text itself is checked by the reproductions' tests (``test_cli.py``,
``test_cli_water.py``) and was compared with the text of the functions the templates replaced.
"""

from __future__ import annotations

import ast
import importlib
from importlib import resources
from pathlib import Path

import pytest

from waterrunner.paper import _template
from waterrunner.paper._template import Template

TEMPLATES = ("ground", "water")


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
