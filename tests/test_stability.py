"""Floquet multipliers, classification and the stability map through the Python API.

Expectations are independent of the code under test: closed-form multipliers of a forced
linear oscillator (eigenvalues of exp(A T), from NumPy), the paper's statements of §IV, and
NumPy computations on returned arrays. The paper's configuration uses the paper's tip-only
ground contact (``joint_contact=0``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from waterrunner.errors import InvalidParameterError
from waterrunner.planar import simulate
from waterrunner.stability import (
    FLOQUET_DEFAULT_DT,
    PAPER_CONFIG,
    PAPER_PARAMS,
    floquet,
    oscillator_floquet,
    paper_state,
    stability_map,
)

#: ẍ + c ẋ + k x = F cos(2π f t) of the reference tests.
OSC = {"damping": 0.2, "stiffness": 4.0, "force": 1.0, "freq_hz": 0.5}


def exact_multipliers(damping: float, stiffness: float, freq_hz: float) -> np.ndarray:
    """Eigenvalues of exp(A T), A = [[0, 1], [-k, -c]]: exp(μ T) for the eigenvalues μ of A."""
    a = np.array([[0.0, 1.0], [-stiffness, -damping]])
    mu = np.linalg.eigvals(a)
    return np.sort_complex(np.exp(mu / freq_hz))


@pytest.fixture(scope="module")
def paper_runs():
    """Both estimators at the paper's Fig. 12 configuration."""
    return {m: floquet(**PAPER_CONFIG, method=m, **PAPER_PARAMS) for m in ("shooting", "lstsq")}


def test_shooting_matches_the_linear_oscillator_to_1e_6():
    r = oscillator_floquet(**OSC)
    assert r.classification == "stable_limit_cycle"
    want = exact_multipliers(OSC["damping"], OSC["stiffness"], OSC["freq_hz"])
    np.testing.assert_allclose(np.sort_complex(r.multipliers), want, atol=1e-6)
    assert r.max_abs == pytest.approx(np.exp(-OSC["damping"] / 2 / OSC["freq_hz"]), abs=1e-6)


def test_lstsq_on_perturbed_samples_matches_the_linear_oscillator_to_1e_3():
    r = oscillator_floquet(**OSC, method="lstsq", samples="perturbed")
    want = exact_multipliers(OSC["damping"], OSC["stiffness"], OSC["freq_hz"])
    np.testing.assert_allclose(np.sort_complex(r.multipliers), want, atol=1e-3)
    assert r.condition is not None and r.condition < 10


def test_negative_damping_is_unstable_periodic():
    for method in ("shooting", "lstsq"):
        r = oscillator_floquet(damping=-0.3, stiffness=4.0, method=method)
        assert r.max_abs > 1.0, method
        assert r.max_abs == pytest.approx(np.exp(0.3 / 2 / 0.5), rel=1e-3), method
        assert r.classification == "unstable_periodic", method
        assert r.settling_time is None


def test_duffing_chaos_is_chaotic():
    """ẍ + 0.3ẋ - x + x³ = 0.5 cos 1.2t, the textbook strange attractor."""
    r = oscillator_floquet(
        damping=0.3,
        stiffness=-1.0,
        cubic=1.0,
        force=0.5,
        freq_hz=1.2 / (2 * np.pi),
        z0=(1.0, 0.0),
        steps_per_period=500,
        transient_periods=200,
    )
    assert r.classification == "chaotic"
    assert r.tail_period is None
    assert np.all(np.isfinite(r.sections))


def test_paper_configuration_is_stable_for_both_estimators(paper_runs):
    """§IV: at EI 1.22e-3, 5 Hz, K_d 0.003 every multiplier lies inside the unit circle."""
    for method, r in paper_runs.items():
        assert r.classification == "stable_limit_cycle", method
        assert np.all(np.abs(r.multipliers) < 1.0), method
        assert r.multipliers.size == 7 and r.names[-1] == "vx"
    assert abs(paper_runs["shooting"].max_abs - paper_runs["lstsq"].max_abs) < 0.05
    # Both find the same fixed point (the same closed coordinates).
    np.testing.assert_allclose(
        paper_runs["lstsq"].fixed_point, paper_runs["shooting"].fixed_point, rtol=0, atol=1e-5
    )


def test_the_fixed_point_is_a_fixed_point_of_the_run(paper_runs):
    """The transient from rest converges onto shooting's fixed point."""
    r = paper_runs["shooting"]
    scale = np.array([1e-2, 0.1, 0.1, 10.0, 0.1, 10.0, 0.1])
    assert np.max(np.abs(r.sections[-1] - r.fixed_point) / scale) < 1e-6
    assert r.residual is not None and r.residual < 1e-9


def test_shooting_does_not_depend_on_the_difference_step(paper_runs):
    r = paper_runs["shooting"]
    assert r.fd_sensitivity is not None and r.fd_sensitivity < 1e-4
    assert r.fd_max_abs_change is not None and r.fd_max_abs_change < 1e-5
    coarse = floquet(**PAPER_CONFIG, fd_step=1e-4, check_fd_step=False, **PAPER_PARAMS)
    np.testing.assert_allclose(coarse.multipliers, r.multipliers, atol=1e-5)


def test_predicted_settling_matches_the_settling_from_a_perturbation(paper_runs):
    """Settling time T ln 0.02 / ln max|λ| agrees within 30 % with the 2 % criterion measured
    on a run started at a small perturbation of the fixed point."""
    for method, r in paper_runs.items():
        assert r.settling_time == pytest.approx(
            r.period * np.log(0.02) / np.log(r.max_abs), rel=1e-12
        )
        assert r.perturbed_settling_time is not None, method
        assert abs(r.perturbed_settling_time - r.settling_time) < 0.3 * r.settling_time, method


@pytest.mark.xfail(
    strict=True,
    reason="from rest our robot needs ~4 nonlinear periods to touch down and speed up before the "
    "linear decay: measured 2.4 s vs 1.43 s predicted (the paper: 0.8 s measured, 1.1 s predicted)",
)
def test_predicted_settling_matches_the_settling_from_rest(paper_runs):
    r = paper_runs["shooting"]
    assert r.measured_settling_time is not None
    assert abs(r.measured_settling_time - r.settling_time) < 0.3 * r.settling_time


def test_spectrum_converges_with_the_step_at_the_paper_configuration(paper_runs):
    """docs/model.md §10: the Floquet spectrum moves < 1 % against a 4x finer step."""
    fine = floquet(**PAPER_CONFIG, dt=FLOQUET_DEFAULT_DT / 4, check_fd_step=False, **PAPER_PARAMS)
    coarse = paper_runs["shooting"]
    change = np.max(np.abs(fine.multipliers - coarse.multipliers)) / fine.max_abs
    assert change < 0.01, change


def test_the_multipliers_do_not_depend_on_the_section_phase(paper_runs):
    """Floquet multipliers belong to the orbit, not to the section: another reference phase Θ0
    samples the same limit cycle elsewhere and must give the same spectrum."""
    r = paper_runs["shooting"]
    for phase in (1.0, -2.5):
        other = floquet(**PAPER_CONFIG, section_phase=phase, check_fd_step=False, **PAPER_PARAMS)
        assert other.classification == "stable_limit_cycle"
        assert not np.allclose(other.fixed_point, r.fixed_point, atol=1e-3)
        np.testing.assert_allclose(other.multipliers[:3], r.multipliers[:3], atol=2e-3)


def test_the_paper_state_is_rank_deficient_at_a_stroboscopic_section():
    """y_i - y is a constant at a fixed crank phase: the fit of X has an infinite condition
    number, rank 4 and zero multipliers (the paper's 0.003 is such a one)."""
    r = floquet(**PAPER_CONFIG, method="lstsq", state="paper", **PAPER_PARAMS)
    assert r.names == ("y", "vy", "y_i", "vy_i", "theta_t", "dtheta_t")
    assert r.rank == 4 and r.condition > 1e10
    assert np.sum(np.abs(r.multipliers) < 1e-6) >= 2
    offset = r.sections[:, 2] - r.sections[:, 0]
    assert np.ptp(offset) < 1e-12


def test_paper_state_along_a_run_matches_the_section_samples():
    r = floquet(**PAPER_CONFIG, method="lstsq", state="paper", samples="transient", **PAPER_PARAMS)
    run = simulate(
        1.22e-3, 5.0, duration=40 * 0.2, dt=FLOQUET_DEFAULT_DT, k_d=0.003, **PAPER_PARAMS
    )
    x = paper_state(run)
    assert x.shape == (run.t.size, 6)
    np.testing.assert_allclose(x[:: run.steps_per_period], r.sections, atol=1e-12)
    # ẏ_i is the time derivative of y_i.
    np.testing.assert_allclose(np.gradient(x[:, 2], run.t)[1:-1], x[1:-1, 3], atol=1e-3)


def test_our_default_joint_contact_hops_chaotically_at_the_paper_configuration():
    """With the extra contact points at the foot joint (docs/model.md §3, our default) the paper's
    configuration has no stable period-T cycle: the robot hops irregularly."""
    r = floquet(**PAPER_CONFIG)
    assert r.params["joint_contact"] == 1.0
    assert r.classification == "chaotic"


def test_paper_friction_needs_the_transient_least_squares():
    with pytest.raises(InvalidParameterError, match="smooth"):
        floquet(**PAPER_CONFIG, friction="paper", **PAPER_PARAMS)
    r = floquet(
        **PAPER_CONFIG, friction="paper", method="lstsq", samples="transient", **PAPER_PARAMS
    )
    assert r.multipliers.size == 7


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"method": "newton"}, "method"),
        ({"state": "full"}, "state"),
        ({"samples": "random"}, "samples"),
        ({"friction": "sticky"}, "friction"),
        ({"freq_hz": 0.0}, "freq_hz"),
        ({"ei": -1.0}, "ei"),
        ({"k_d": float("nan")}, "k_d"),
        ({"transient_periods": 2}, "transient_periods"),
        ({"skip_periods": 50}, "skip_periods"),
        ({"fd_step": 0.0}, "fd_step"),
        ({"dt": -1e-4}, "dt"),
        ({"section_phase": float("inf")}, "section_phase"),
        ({"no_such_param": 1.0}, "no_such_param"),
        ({"l3": 0.0}, "l3"),
        ({"method": "shooting", "state": "paper"}, "state"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(kwargs, name):
    with pytest.raises(InvalidParameterError, match=name):
        floquet(**{**PAPER_CONFIG, **kwargs})


def _map_fingerprint(threads: int) -> str:
    code = (
        "import json; from waterrunner.stability import stability_map;"
        "m = stability_map([7.65e-4, 1.22e-3], [0.003], [6.0, 7.0], transient_periods=8,"
        " joint_contact=0.0);"
        "print(json.dumps([m.max_abs.tobytes().hex(), m.multipliers.tobytes().hex(),"
        " m.classification.tolist()]))"
    )
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    return out.stdout


def test_the_map_is_independent_of_the_thread_count():
    one, two = _map_fingerprint(1), _map_fingerprint(2)
    assert one == two
    assert len(json.loads(one)[2]) == 2


def test_the_map_has_the_documented_layout_and_progress():
    calls = []
    m = stability_map(
        [7.65e-4, 1.22e-3],
        [0.003],
        [7.0],
        transient_periods=8,
        progress=lambda done, total, label: calls.append((done, total, label)),
        **PAPER_PARAMS,
    )
    assert m.classification.shape == (2, 1, 1) and m.max_abs.shape == (2, 1, 1)
    # once at the start, then once per finished cell (not per EI value)
    assert calls == [(0, 2, "2 EI × 1 K_d × 1 f"), (1, 2, "2 EI × 1 K_d × 1 f")] + [
        (2, 2, "2 EI × 1 K_d × 1 f")
    ]
    single = floquet(
        1.22e-3, 7.0, 0.003, transient_periods=8, check_fd_step=False, seed=1, **PAPER_PARAMS
    )
    assert m.max_abs[1, 0, 0] == single.max_abs
    assert m.stable_all_frequencies.shape == (2, 1)
    rows = m.rows()
    assert [r["ei"] for r in rows] == [7.65e-4, 1.22e-3]
    with pytest.raises(InvalidParameterError, match="no_such_param"):
        stability_map([1e-3], [0.003], [5.0], no_such_param=1e-3)
    with pytest.raises(InvalidParameterError, match="k_d") as caught:
        stability_map([1e-3], [], [5.0])
    assert caught.value.name == "k_d"
    with pytest.raises(InvalidParameterError, match="ei") as caught:
        stability_map(1e-3, [0.003], [5.0])
    assert caught.value.name == "ei"


def test_the_map_reports_every_cell_on_stderr_and_stops_when_progress_raises(capsys):
    axes = ([1.22e-3], [0.003], [6.0, 7.0])
    stability_map(*axes, transient_periods=6, progress=True, **PAPER_PARAMS)
    lines = capsys.readouterr().err.splitlines()  # not a terminal: plain lines
    assert lines[0].startswith("stability map: 0/2 cells, 0 s elapsed, ETA ?")
    assert lines[-1].startswith("stability map: 2/2 cells, done in ")
    assert not any("\r" in line or "\x1b" in line for line in lines)

    calls = []

    def stop(done, total, label):
        calls.append(done)
        if done == 1:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        stability_map([1.22e-3], [0.003], [5.0, 6.0, 7.0], transient_periods=6, progress=stop)
    assert calls == [0, 1]  # not called again once it raised
    with pytest.raises(InvalidParameterError, match="progress") as caught:
        stability_map(*axes, progress=5)
    assert caught.value.name == "progress"


def test_map_csv_round_trips(tmp_path):
    m = stability_map([1.22e-3], [0.003], [7.0], transient_periods=8, **PAPER_PARAMS)
    path = m.write_csv(tmp_path / "map.csv")
    text = path.read_text().splitlines()
    assert text[0].startswith("ei,k_d,freq_hz,classification,max_abs")
    assert len(text) == 2 and "stable_limit_cycle" in text[1]
