"""The paper reports' templates (``waterrunner/paper/templates/*.md``) and how they are filled.

The reports' text itself is checked by the reproductions' tests (``test_cli.py``,
``test_cli_water.py``, ``test_stability_cli.py``) and was compared with the text of the
functions the templates replaced.
"""

from __future__ import annotations

import ast
import importlib
import re
from importlib import resources
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from waterrunner.paper import _template, verdict
from waterrunner.paper._template import Template
from waterrunner.paper.stability import report as stability_report
from waterrunner.paper.stability.numbers import paper_numbers
from waterrunner.stability import PAPER_MULTIPLIERS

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
    verdicts = stability_report.verdicts(numbers, smap)
    text = stability_report.render_report(
        files, numbers, smap, 5e-5, {"joint_contact": joint_contact}, verdicts
    )
    assert text.startswith("# Stability") and text.endswith(".*\n\n")
    assert "\n\n\n" not in text and "{" not in text
    paragraph = (
        "`joint_contact = 0` is the paper's contact model (only the pad tip touches the ground)."
        " With our default (`joint_contact = 1`, contact points at the foot joint too) the "
        "paper's configuration is **chaotic** (max|λ| of the period-T orbit Newton finds: 6.50)."
    )
    assert (paragraph in text) == (joint_contact == 0.0)
    assert ".\n\n**Verdicts** (" in text
    assert (
        ".\n\n| paper statement | paper value | ours | verdict |\n|---|---|---|---|\n| Fig. 12:"
        in text
    )
    assert "0.5000, 0.1000+0.2000i, 0.1000-0.2000i" in text
    assert "condition ∞" in text and "measured from rest —; from a small perturbation" in text
    designs = "(1e-3, 2) |" if joint_contact else "K_d mN m s): none |"
    assert designs in text
    assert "by f 5 Hz 75% |" in text and "unstable periodic 0, chaotic 1 |" in text
    # no stable design: the paper's stable region is not there
    assert f"{designs} {'reproduced' if joint_contact else 'not'} (cases) |" in text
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


# --------------------------------------------------------------------------------------------
# verdicts


def test_the_value_rule_bands():
    """±10 % reproduced, within a factor of 2 partly, beyond (or missing, or the other sign)
    not; a range's worse end decides."""
    assert verdict.value(0.3, 0.3) == verdict.value(0.329, 0.3) == "reproduced"
    assert verdict.value(0.271, 0.3) == "reproduced"
    assert verdict.value(0.34, 0.3) == verdict.value(0.579, 0.491) == "partly"
    assert verdict.value(0.6, 0.3) == verdict.value(0.15, 0.3) == "partly"
    assert verdict.value(1.0, 0.3) == verdict.value(2.4, 0.8) == "not"  # the 3x of the issue
    assert verdict.value(0.14, 0.3) == verdict.value(-0.3, 0.3) == "not"
    assert verdict.value(None, 0.3) == verdict.value(float("nan"), 0.3) == "not"
    assert verdict.value((19.47, 75.05), (19.7, 75.0)) == "reproduced"
    assert verdict.value((19.47, 120.0), (19.7, 75.0)) == "partly"
    with pytest.raises(ValueError, match="2 values of ours against 1"):
        verdict.value((1.0, 2.0), 1.0)


def test_the_range_trend_cases_and_spectrum_rules():
    assert verdict.in_range(1.81e-3, 7.65e-4, 1.81e-3) == "reproduced"
    assert (
        verdict.in_range(5.48, 7.0, 11.0)
        == verdict.in_range(3.6e-3, 7.65e-4, 1.81e-3)
        == ("partly")
    )
    assert verdict.in_range(4.6e-3, 7.65e-4, 1.81e-3) == verdict.in_range(None, 7, 11) == "not"
    # the Fig. 9 rows of the shipped report: 7 Hz falls at every step, 5 Hz and 3 Hz overall
    assert verdict.trend([[153.2, 113.4, 96.9, 92.4, 90.3, 88.7, 84.1, 62.3]]) == "reproduced"
    assert verdict.trend([[157.4, 111.2, 98.8, 94.5, 91.8, 88.4, 88.2, 94.5]]) == "partly"
    assert verdict.trend([[197.7, 96.1, 93.5, 93.0, 93.8, 95.3, 93.1, 93.3]]) == "partly"
    assert verdict.trend([[1.0, 2.0, 3.0]]) == verdict.trend([[1.0, 1.0]]) == "not"
    assert verdict.trend([[100.0, 100.0, 40.0, 0.0], [3.0, 2.0, 1.0]]) == "reproduced"
    assert verdict.trend([[3.0, 2.0, 1.0], [1.0, 3.0, 2.0]]) == "not"  # the worst decides
    assert verdict.cases([True, True]) == "reproduced"
    assert verdict.cases([False, True, False]) == "partly"
    assert verdict.cases([False]) == "not"
    paper = np.array(PAPER_MULTIPLIERS)
    assert verdict.spectrum(list(paper + 0.05), list(paper)) == ("reproduced", 6)
    ours = [0.5787, 0.1786, 0.0039, 0.0, 0.0, 0.0, 0.0]  # the shipped report's shooting
    assert verdict.spectrum(ours, list(paper)) == ("partly", 3)
    assert verdict.spectrum([0.9, 0.8], list(paper)) == ("not", 0)
    assert verdict.spectrum([0.49], [0.49, 0.4905]) == ("partly", 1)  # each of ours used once


# ground, water and stability reports made of made-up numbers: every row carries a verdict


def _ground_report(steady_state: float | None) -> tuple[str, dict]:
    from waterrunner.paper.ground import numbers as ground_numbers
    from waterrunner.paper.ground import report as ground_report
    from waterrunner.paper.ground.constants import SWEEP_FREQS_HZ, sweep_ei_values

    rows = []
    for f in SWEEP_FREQS_HZ:
        for k, (t, ei) in enumerate(sweep_ei_values()):
            rows.append(
                {
                    "freq_hz": f,
                    "thickness_ratio": t,
                    "ei": ei,
                    "distance_per_step": 0.2 - 0.01 * k if f != 3.0 else 0.1 + 0.01 * (k % 2),
                    "mean_speed": 0.3,
                    "contact_fraction": 0.5,
                    "double_support_fraction": 0.02 if (f == 2.0 and k == 0) else 0.0,
                    "steady_state_time": 1.0,
                    "window_start": 1.0,
                    "window_end": 3.0,
                    "max_abs_theta_t_deg": 70.0 if k == 0 else 30.0,
                    "prbm_exceeded_fraction": 0.1 if k == 0 else 0.0,
                }
            )
    pair = {
        "stance_fraction_theta_ct_negative": 0.89,
        "min_theta_ct_stance_deg": -22.0,
        "contact_fraction": 0.4,
        "mean_stance_duration_s": 0.1,
        "max_abs_theta_t_deg": 37.0,
    }
    fig = {
        "ei": 7.65e-4,
        "freq_hz": 3.0,
        "steady_state_time": steady_state,
        "window_start": 1.0,
        "window_end": 3.0,
        "distance_per_step": 0.093,
        "mean_speed": 0.28,
        "contact_fraction": 0.4,
        "double_support_fraction": 0.0,
        "flight_fraction": 0.2,
        "y_min": 0.07,
        "y_max": 0.095,
        "y_dominant_frequency_hz": 6.0,
        "y_dominant_frequency_ratio": 2.0,
        "y_amplitude_at_f": 1e-4,
        "y_amplitude_at_2f": 0.012,
        "min_theta_ct_deg": -22.0,
        "min_theta_ct_stance_deg": -22.0,
        "stance_fraction_theta_ct_negative": 0.89,
        "pairs": [pair, {**pair, "stance_fraction_theta_ct_negative": 0.3}],
    }
    sweep = ground_numbers.sweep_numbers(rows)
    loop = {"x_min": 19.47e-3, "x_max": 75.05e-3, "y_min": -74.99e-3, "y_max": 1.99e-3}
    verdicts = ground_report.verdicts(fig, sweep, rows, loop)
    files = {k: Path(f"/out/{k}") for k in ground_report.FIGURES}
    files |= {k.replace("_png", "_csv"): Path(f"/out/{k}.csv") for k in ground_report.FIGURES}
    text = ground_report.render_report(
        files,
        fig,
        sweep,
        rows,
        loop,
        0.34,
        3.0,
        "regularized",
        2e-4,
        {"joint_contact": 0.0},
        verdicts,
    )
    return text, verdicts


def _water_report(minimiser: float) -> tuple[str, dict]:
    from waterrunner.optimize import footpad_cost
    from waterrunner.paper.water import numbers as water_numbers
    from waterrunner.paper.water import report as water_report

    cost = footpad_cost(water_numbers.ei_grid(2), ground_duration=1.0, water_duration=0.5)
    curve_ei, curves = water_numbers.fig10_curves(cost)
    raw = water_numbers.unclipped_length_ratio(cost)
    water_rows = [
        {
            "ei": float(e),
            "min_running_frequency_hz": None if e < 1e-4 else 5.48,
            "lift_freq_hz": 9.0,
            "sank": e < 1e-4,
            "sank_time": 0.9 if e < 1e-4 else None,
            "lift_to_weight": 1.0,
            "mean_lift": 1.06,
            "peak_pressure": 1800.0,
            "max_abs_theta_t_deg": 10.0,
        }
        for e in cost.ei
    ]
    stay_up = [
        {
            "ei": 1.22e-3,
            "freq_hz": f,
            "duration": 3.0,
            "sank": f < 7,
            "sank_time": 0.16 if f < 7 else None,
            "lift_to_weight": 1.0,
            "peak_pressure": 1800.0,
        }
        for f in (3.0, 11.0)
    ]
    numbers = water_numbers.report_numbers(cost, curve_ei, curves, raw, water_rows, stay_up)
    numbers["robot"] |= {"long_duration": 10.0, "min_running_frequency_long_hz": 5.65}
    numbers["minimisers"]["w2_g1"]["ei"] = minimiser
    verdicts = water_report.verdicts(numbers, curves)
    files = {
        k: Path(f"/out/{k}")
        for k in (
            *water_report.FIGURES,
            "fig10_csv",
            "fig11_csv",
            "water_min_frequency_csv",
            "ground_csv",
            "pressure_csv",
        )
    }
    settings = {"params": {"joint_contact": 0.0}, "ei_count": 2}
    text = water_report.render_report(files, cost, numbers, settings, verdicts)
    return text, verdicts


def _stability_report(measured_settling: float) -> tuple[str, dict]:
    files = {key: Path(f"/out/{key}.png") for key in stability_report.FIGURES}
    smap = SimpleNamespace(ei=np.array([1e-3]), k_d=np.array([1e-3, 2e-3]), freq_hz=np.array([5.0]))
    numbers = _stability_numbers([[1e-3, 2e-3]])
    numbers["shooting"] = {**numbers["shooting"], "measured_settling_time": measured_settling}
    verdicts = stability_report.verdicts(numbers, smap)
    text = stability_report.render_report(
        files, numbers, smap, 5e-5, {"joint_contact": 0.0}, verdicts
    )
    return text, verdicts


_CELL = re.compile(r"^(reproduced|partly|not) \((value|range|trend|cases|spectrum)\)$")


def _table(text: str) -> tuple[list[str], list[list[str]]]:
    """The header and the rows (cells) of the report's first table."""
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("| paper statement"))
    cells = lambda line: [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]  # noqa: E731
    body = []
    for line in lines[i + 2 :]:
        if not line.startswith("|"):
            break
        body.append(cells(line))
    return cells(lines[i]), body


@pytest.mark.parametrize(
    "render",
    [
        lambda: _ground_report(1.0),
        lambda: _water_report(4.6e-3),
        lambda: _stability_report(2.4),
    ],
    ids=["ground", "water", "stability"],
)
def test_every_row_of_every_report_has_a_verdict_and_its_rule_is_stated_once(render):
    text, verdicts = render()
    header, rows = _table(text)
    assert header == ["paper statement", "paper value", "ours", "verdict"]
    assert len(rows) == len(verdicts) > 5
    assert all(len(r) == 4 for r in rows), [r for r in rows if len(r) != 4]
    cells = [r[-1] for r in rows]
    assert all(_CELL.match(c) for c in cells), cells
    assert cells == [v.cell for v in verdicts.values()]  # in the table's order
    top = text[: text.index("| paper statement")]
    used = {_CELL.match(c).group(2) for c in cells}
    for rule in verdict.RULES:
        assert top.count(f"- *{rule}*: ") == (rule in used), rule
    counts = verdict.summary(verdicts.values())
    assert f"**Verdicts** ({counts})" in top
    assert "{" not in text


def test_the_reports_apply_the_rules_to_their_numbers():
    """A synthetic row through each report: the cell says what the rule says of its number."""
    for steady, expected in ((0.3, "reproduced"), (0.5, "partly"), (1.0, "not"), (None, "not")):
        _, v = _ground_report(steady)
        assert v["steady_state"].verdict == expected, steady
    _, v = _ground_report(1.0)
    assert v["harmonic"].verdict == "reproduced"  # 6.00 Hz at 3 Hz
    assert v["trend_7"].verdict == "reproduced" and v["trend_3"].verdict == "not"
    assert v["double_support"].verdict == "partly"  # only at 2 Hz
    assert v["double_support"].ours == "at 2 Hz only (1/7 f)"
    assert v["theta_ct"].verdict == "partly"  # one pair in surface contact, one not
    assert v["prbm"].verdict == "partly" and v["prbm"].ours == "49/56 sweep runs (max 70°)"
    assert v["loop_x"].verdict == v["loop_y"].verdict == "reproduced"

    text, v = _water_report(4.6e-3)
    assert v["minimised_w2_g1"].verdict == "not" and v["minimised_w2_g1"].ours == "4.6e-3"
    assert "| not (range) |" in text
    _, v = _water_report(1.81e-3)
    assert v["minimised_w2_g1"].verdict == "reproduced"
    assert v["running_freq"].verdict == "partly"  # 5.48 Hz below 7-11 Hz
    assert v["stay_up_3"].verdict == v["stay_up_11"].verdict == "reproduced"

    for measured, expected in ((0.8, "reproduced"), (1.2, "partly"), (2.4, "not")):
        _, v = _stability_report(measured)
        assert v["settling"].verdict == expected, measured
    assert v["max_abs"].verdict == "reproduced"  # 0.5 made up, the paper's 0.491
    assert v["inside"].verdict == "reproduced"
