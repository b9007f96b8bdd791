"""The water commands of ``waterrunner``: ``water``, ``min-freq`` and ``paper water``."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from waterrunner.cli import main
from waterrunner.paper._common import sci

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_usage_error(code: int, err: str, *words: str) -> None:
    assert code == 2
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("waterrunner") and ": error: " in last, err
    for word in words:
        assert word in last, (word, last)


def test_water_json_reports_sinking_at_3hz(capsys):
    code, out, err = run_cli(capsys, "water", "--ei", "1.22e-3", "--freq", "3", "--json")
    assert code == 0 and err == ""
    summary = json.loads(out)
    for key in ("sank", "sank_time", "lift_to_weight", "peak_pressure", "mean_lift", "params"):
        assert key in summary, key
    assert summary["sank"] is True and 0.0 < summary["sank_time"] < 3.0
    assert summary["inputs"] == {
        "ei": 1.22e-3,
        "freq_hz": 3.0,
        "k_d": 0.003,
        "duration": 3.0,
        "params": {},
    }


def test_water_table_at_11hz_stays_up(capsys):
    code, out, err = run_cli(capsys, "water", "--ei", "1.22e-3", "--freq", "11")
    assert code == 0 and err == ""
    rows = {line.split()[0]: line.split()[1] for line in out.splitlines()[3:] if line.strip()}
    assert rows["sank"] == "no"
    sank_time = next(line for line in out.splitlines() if line.startswith("sank_time "))
    assert "never sank" in sank_time and " s " not in sank_time  # not "never s"
    assert 0.9 < float(rows["lift_to_weight"]) < 1.1
    assert float(rows["peak_pressure"]) > 0.0


def test_min_freq_json_and_text(capsys):
    code, out, err = run_cli(capsys, "min-freq", "--ei", "1.22e-3", "--json")
    assert code == 0 and err == ""
    result = json.loads(out)
    f_min = result["min_running_frequency_hz"]
    assert 3.0 < f_min < 11.0
    assert result["inputs"]["tol_hz"] == 0.1 and result["inputs"]["duration"] == 3.0
    code, out, _ = run_cli(capsys, "min-freq")  # EI defaults to the robot's pad
    assert code == 0 and f"{f_min:.3f} Hz" in out
    code, out, _ = run_cli(capsys, "min-freq", "--hi", "3", "--json")
    assert code == 0 and json.loads(out)["min_running_frequency_hz"] is None


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["water", "--ei", "-1", "--freq", "3"], ["--ei", "ei"]),
        (["water", "--ei", "1e-3", "--freq", "-3"], ["--freq"]),
        (["water", "--ei", "1e-3", "--freq", "3", "--duration", "0"], ["--duration"]),
        (["water", "--ei", "1e-3", "--freq", "3", "--param", "ei=2"], ["--param", "ei"]),
        (["water", "--ei", "1e-3", "--freq", "3", "--param", "bogus=1"], ["bogus"]),
        (["water", "--freq", "3"], ["--ei"]),
        (["min-freq", "--ei", "0"], ["--ei"]),
        (["min-freq", "--lo", "5", "--hi", "2"], ["--hi"]),
        (["min-freq", "--tol", "0"], ["--tol"]),
        (["min-freq", "--duration", "nan"], ["--duration"]),
        (["paper", "water", "--out", "unused", "--ei-count", "1"], ["--ei-count"]),
        (["paper", "water", "--out", "unused", "--ground-duration", "0.5"], ["--ground-duration"]),
        (["paper", "water", "--out", "unused", "--water-duration", "0"], ["--water-duration"]),
        (["paper", "water", "--out", "unused", "--param", "ei=1"], ["--param", "ei"]),
        (["paper", "water", "--out", "unused", "--friction", "ice"], ["--friction"]),
        (["paper", "water"], ["--out"]),
    ],
)
def test_bad_input_is_a_one_line_usage_error(capsys, tmp_path, monkeypatch, argv, words):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(capsys, *argv)
    assert_one_line_usage_error(code, err, *words)
    assert out == ""
    assert not (tmp_path / "unused").exists()


def test_paper_water_out_must_be_a_directory(capsys, tmp_path):
    target = tmp_path / "file.txt"
    target.write_text("x")
    code, _, err = run_cli(capsys, "paper", "water", "--out", str(target), "--quiet")
    assert_one_line_usage_error(code, err, "--out")


FIGURES = {
    "fig10": ("fig10_lift_reduction", ["freq_hz", "ei_N_m2", "lift_reduction_percent"]),
    "fig11": ("fig11_cost", ["ei_N_m2", "water_term", "ground_term", "psi_w1_g1", "psi_w2_g1"]),
    "water_min_frequency": (
        "water_min_frequency",
        ["ei_N_m2", "min_running_frequency_hz", "lift_to_weight"],
    ),
}
SMALL = ("--ei-count", "3", "--ground-duration", "1.5", "--water-duration", "1")


def test_paper_water_writes_every_figure_and_the_report(capsys, tmp_path):
    out_dir = tmp_path / "water"
    code, out, err = run_cli(capsys, "paper", "water", "--out", str(out_dir), *SMALL, "--json")
    assert code == 0, err
    manifest = json.loads(out)
    n_ei = len(manifest["numbers"]["ei_grid"])
    assert n_ei == 3 + 6 - 1  # 3 log-spaced + the 6 named values, 2.83e-5 in both
    assert f"paper water: {n_ei + 2}/{n_ei + 2} steps" in err  # the progress lines
    assert json.loads((out_dir / "manifest.json").read_text()) == manifest
    files = {k: Path(v) for k, v in manifest["files"].items()}
    for key, (stem, columns) in FIGURES.items():
        png, table = files[f"{key}_png"], files[f"{key}_csv"]
        assert png == (out_dir / f"{stem}.png").resolve()
        assert png.read_bytes()[:8] == PNG_MAGIC
        assert png.stat().st_size > 10_000  # not an empty canvas
        with table.open(newline="") as fh:
            rows = list(csv.reader(fh))
        assert set(columns) <= set(rows[0]), (key, rows[0])
        assert len(rows) > 2
    with files["fig10_csv"].open(newline="") as fh:
        fig10 = list(csv.DictReader(fh))
    assert len(fig10) == 5 * n_ei
    assert {float(r["freq_hz"]) for r in fig10} == {7.0, 8.0, 9.0, 10.0, 11.0}
    assert all(0.0 <= float(r["lift_reduction_percent"]) <= 100.0 for r in fig10)
    for name in ("ground_csv", "pressure_csv", "stay_up_csv"):
        assert files[name].stat().st_size > 0, name

    report = files["report_md"].read_text(encoding="utf-8")
    assert "| paper statement | paper value | ours |" in report
    for _, (stem, _) in FIGURES.items():
        assert f"]({stem}.png)" in report, stem
    numbers = manifest["numbers"]
    for key, m in numbers["minimisers"].items():  # computed, not typed in
        assert f"min at EI = {sci(m['ei'])} (Ψ = {m['psi']:.3f})" in report, key
    f_min = numbers["robot"]["min_running_frequency_hz"]
    assert 3.0 < f_min < 11.0 and f"{f_min:.2f} Hz" in report
    stay = {r["freq_hz"]: r["sank"] for r in numbers["stay_up"]}
    assert stay == {3.0: True, 11.0: False}
    assert numbers["fig10"]["7"]["reduction_at_full_reduction_ei"] == 100.0
    for f, v in numbers["fig10"].items():
        assert f"{v['peak_pressure']:.1f} |" in report, f  # the pressure table


def test_paper_water_quiet_prints_the_file_list(capsys, tmp_path):
    out_dir = tmp_path / "w"
    code, out, err = run_cli(
        capsys, "paper", "water", "--out", str(out_dir), *SMALL, "--ei-count", "2", "--quiet"
    )
    assert code == 0 and err == ""
    assert out.startswith("wrote ") and "report_md" in out
    assert (out_dir / "report.md").is_file()
