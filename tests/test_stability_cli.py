"""The stability commands: ``waterrunner stability``, ``stability-map``, ``paper stability`` and
``paper --out DIR``, run in-process through ``waterrunner.cli.main``.

Runs are kept tiny (a few cells at 6-7 Hz, short transients); the full reproduction is
``@pytest.mark.slow``.
"""

from __future__ import annotations

import csv
import json

import pytest

from waterrunner.cli import main
from waterrunner.cli._args import parse_axis
from waterrunner.errors import InvalidParameterError
from waterrunner.paper import report as paper_report
from waterrunner.paper.stability import reproduce_stability

TIP_ONLY = ["--param", "joint_contact=0"]


def run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_axis_syntax():
    assert parse_axis("1:7") == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]
    assert parse_axis("0.001:0.003:0.001") == pytest.approx([0.001, 0.002, 0.003])
    assert parse_axis("7.65e-4,1.22e-3") == [7.65e-4, 1.22e-3]


def test_stability_prints_the_paper_configuration_as_json(capsys):
    rc, out, _ = run(
        capsys, "stability", "--ei", "1.22e-3", "--freq", "5", "--kd", "0.003", *TIP_ONLY, "--json"
    )
    assert rc == 0
    r = json.loads(out)
    assert r["classification"] == "stable_limit_cycle"
    assert len(r["multipliers"]) == 7 and r["max_abs"] < 1
    assert r["params"]["joint_contact"] == 0.0


def test_stability_lstsq_table(capsys):
    rc, out, _ = run(
        capsys,
        "stability",
        "--ei",
        "1.22e-3",
        "--freq",
        "7",
        "--method",
        "lstsq",
        "--state",
        "paper",
        *TIP_ONLY,
    )
    assert rc == 0
    assert "stable limit cycle" in out and "condition number" in out


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["stability", "--ei", "-1", "--freq", "5"], "--ei"),
        (["stability", "--ei", "1e-3", "--freq", "0"], "--freq"),
        (["stability", "--ei", "1e-3", "--freq", "5", "--method", "newton"], "--method"),
        (["stability", "--ei", "1e-3", "--freq", "5", "--param", "k_d=1"], "--param"),
        (["stability-map", "--ei", "1e-3", "--kd", "0.003", "--freq", "7:5"], "--freq"),
        (["paper"], "--out"),
    ],
)
def test_bad_command_lines_exit_2_naming_the_flag(capsys, argv, flag):
    rc, _, err = run(capsys, *argv)
    assert rc == 2
    assert flag in err


def test_stability_map_writes_the_plot_and_csv(capsys, tmp_path):
    rc, out, err = run(
        capsys,
        "stability-map",
        "--ei",
        "7.65e-4",
        "1.22e-3",
        "--kd",
        "0.003",
        "--freq",
        "6:7",
        "--periods",
        "8",
        *TIP_ONLY,
        "--out",
        str(tmp_path),
    )
    assert rc == 0
    assert "4/4 cells" in err  # the progress bar
    assert "stable all f" in out
    for name in ("fig13_stability_map.png", "fig13_by_frequency.png", "fig13_stability_map.csv"):
        assert (tmp_path / name).stat().st_size > 0
    with (tmp_path / "fig13_stability_map.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [(float(r["ei"]), float(r["freq_hz"])) for r in rows] == [
        (7.65e-4, 6.0),
        (7.65e-4, 7.0),
        (1.22e-3, 6.0),
        (1.22e-3, 7.0),
    ]


def test_paper_stability_writes_figures_and_report(capsys, tmp_path):
    rc, out, _ = run(
        capsys,
        "paper",
        "stability",
        "--out",
        str(tmp_path),
        "--ei",
        "1.22e-3",
        "--kd",
        "0.003",
        "--freq",
        "7",
        "--periods",
        "10",
        "--cache",
        str(tmp_path / "cache"),
        "--quiet",
        "--json",
    )
    assert rc == 0
    # the map went through the executor: its one cell is in the cache
    (sweep,) = (tmp_path / "cache").iterdir()
    assert len(list(sweep.iterdir())) == 1
    manifest = json.loads(out)
    for key in ("fig12_png", "fig13_png", "fig13_by_frequency_png", "report_md"):
        assert (tmp_path / manifest["files"][key].split("/")[-1]).exists(), key
    report = (tmp_path / "report.md").read_text()
    assert "| Fig. 12: Floquet multipliers" in report
    assert "-0.2286" in report  # the paper's spectrum beside ours
    assert "![Fig. 12" in report
    assert manifest["numbers"]["shooting"]["classification"] == "stable_limit_cycle"


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"params": {"k_d": 1.0}}, "params"),
        ({"params": {"ei": 1.0}}, "params"),
        ({"params": {"bogus": 1.0}}, "params.bogus"),
        ({"progress": 5}, "progress"),
        ({"out_dir": "file"}, "out_dir"),
        ({"dt": -1.0}, "dt"),
        ({"transient_periods": 2}, "transient_periods"),
        ({"ei": 1.22e-3}, "ei"),  # a number, not an axis (found after the Fig. 12 runs)
    ],
)
def test_paper_stability_errors_carry_the_field_name(tmp_path, kwargs, name):
    (tmp_path / "file").write_text("x")
    out = tmp_path / kwargs.pop("out_dir", "out")
    axes = {"ei": [1.22e-3], "k_d": [0.003], "freq_hz": [7.0], "transient_periods": 6}
    with pytest.raises(InvalidParameterError) as caught:
        reproduce_stability(out, **{**axes, **kwargs})
    assert caught.value.name == name, str(caught.value)


def test_paper_all_combines_the_parts_and_prints_the_verdicts(tmp_path, monkeypatch, capsys):
    """``paper --out``: the rules, one table of every part's anchors with their verdicts, each
    part's figures embedded; ``verdicts.md`` and the printed table: one line per row."""
    verdicts = {
        "ground": {
            "quantity": "steady state",
            "paper": "0.3 s",
            "ours": "1.00 s",
            "verdict": "not",
            "rule": "value",
        },
        "stability": {
            "quantity": "max|λ|",
            "paper": "0.491",
            "ours": "0.579",
            "verdict": "partly",
            "rule": "value",
        },
    }

    executors = {}

    def fake(part):
        def reproduce(out_dir, progress=None, **kwargs):
            executors[part] = kwargs.get("executor")
            out_dir.mkdir(parents=True, exist_ok=True)
            v = verdicts[part]
            (out_dir / "report.md").write_text(
                f"# {part}\n\n| paper statement | paper value | ours | verdict |\n"
                f"|---|---|---|---|\n| {part} anchor | 1 | 2 | {v['verdict']} ({v['rule']}) |\n"
                f"\n![{part} figure](fig.png)\n"
            )
            return {
                "out_dir": str(out_dir),
                "files": {"report_md": str(out_dir / "report.md")},
                "verdicts": [v],
            }

        return None if part == "water" else reproduce

    monkeypatch.setattr(paper_report, "_entry", fake)
    cache = tmp_path / "cache"
    rc, out, _ = run(capsys, "paper", "--out", str(tmp_path), "--cache", str(cache), "--quiet")
    assert rc == 0
    # the stability part's map runs where --ray/--cache say; the others take no executor
    assert executors["stability"].cache == cache and executors["ground"] is None
    text = (tmp_path / "report.md").read_text()
    assert "| part | paper statement | paper value | ours | verdict |" in text
    assert "| ground | ground anchor | 1 | 2 | not (value) |" in text
    assert "| stability | stability anchor | 1 | 2 | partly (value) |" in text
    assert text.count("- *value*: ") == 1 and "- *trend*" not in text  # the rules used, once
    assert "![stability figure](stability/fig.png)" in text
    assert "Not available in this build: water." in text
    md = (tmp_path / "verdicts.md").read_text()
    assert "| part | quantity | paper | ours | verdict |" in md
    assert "| ground | steady state | 0.3 s | 1.00 s | not (value) |" in md
    assert "(0 reproduced, 1 partly, 1 not)" in md
    # printed last: a header, one line per row, the count
    table = out[out.index("part  ") :].splitlines()
    assert table[0].split() == ["part", "quantity", "paper", "ours", "verdict"]
    assert table[1].split() == [
        "ground",
        "steady",
        "state",
        "0.3",
        "s",
        "1.00",
        "s",
        "not",
        "(value)",
    ]
    assert table[2].split()[0] == "stability" and table[2].endswith("partly (value)")
    assert table[-1] == "0 reproduced, 1 partly, 1 not"
    m = json.loads((tmp_path / "manifest.json").read_text())
    assert m["verdicts"] == [{"part": p, **v} for p, v in verdicts.items()]


@pytest.mark.slow
def test_paper_all_runs_every_available_part(capsys, tmp_path):
    rc, out, _ = run(capsys, "paper", "--out", str(tmp_path), "--quiet")
    assert rc == 0
    text = (tmp_path / "report.md").read_text()
    assert "| stability | Fig. 12: Floquet multipliers" in text
    assert "| ground |" in text
    assert "verdicts.md" in out and out.rstrip().splitlines()[-1].endswith(" not")
