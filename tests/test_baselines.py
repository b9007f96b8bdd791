"""The fixed-gait baselines (``waterrunner.baselines``, ``waterrunner baselines``): determinism
for a seed and across thread counts, agreement with an independent single-env recomputation,
the surface-switching policy, the command's JSON and files, and bad input.

Every run here is a few episodes with a short time limit; the numbers they give are not
checked against physical expectations (the physics may change), only against each other.
"""

from __future__ import annotations

import doctest
import json
import math
import sys

import gymnasium as gym
import numpy as np
import pytest

import waterrunner
from waterrunner import baselines
from waterrunner.baselines import (
    MIXED_SEGMENTS,
    OUTCOMES,
    SurfaceSwitching,
    evaluate,
    grid,
    robot_mass,
)
from waterrunner.cli import main
from waterrunner.errors import InvalidParameterError
from waterrunner.viz.policies import FixedGait

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SURFACE = waterrunner.OBS_NAMES.index("surface_body")
CMD_FREQ = waterrunner.OBS_NAMES.index("cmd_freq")
#: A track that puts the body over water within a few control steps and back on ground.
SHORT_GROUND = [("ground", 0.05), ("water", 0.6), ("ground", 1.0)]

SUMMARY_KEYS = {
    "policy",
    "terrain",
    "episodes",
    "success_rate",
    "success_ci",
    "progress_mean",
    "progress_median",
    "progress_unit",
    "distance_mean",
    "distance_median",
    "speed_mean",
    "duration_mean",
    "energy_mean",
    "power_mean",
    "cot",
    "cot_ci",
    "cot_median",
    "track_length_mean",
    "counts",
    "fractions",
    "failures",
}
EPISODE_KEYS = {
    "seed",
    "track_length",
    "steps",
    "outcome",
    "distance",
    "progress",
    "speed",
    "energy",
    "power",
    "cot",
    "end_x",
    "end_surface",
    "end_segment",
    "end_transition_distance",
    "end_segment_name",
}


def test_docstring_example():
    result = doctest.testmod(baselines, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


# --------------------------------------------------------------------------------------------
# determinism


def test_same_seed_gives_the_same_numbers_twice_and_on_one_and_two_threads():
    kwargs = {"episodes": 5, "terrain": "mixed", "seed": 11, "max_episode_steps": 40}
    one = evaluate("pronk@4", num_threads=1, **kwargs).to_dict()
    again = evaluate("pronk@4", num_threads=1, **kwargs).to_dict()
    two = evaluate("pronk@4", num_threads=2, **kwargs).to_dict()
    assert one == again == two
    other = evaluate("pronk@4", num_threads=1, **{**kwargs, "seed": 12}).to_dict()
    # seed 12 + i is seed 11 + (i + 1): the episodes shift by one
    assert other["episodes_data"]["track_length"][:-1] == one["episodes_data"]["track_length"][1:]


def test_grid_is_thread_independent_and_every_policy_meets_the_same_tracks():
    kwargs = {
        "gaits": ("trot", "pronk"),
        "freqs": (2, 9),
        "terrains": ("mixed",),
        "episodes": 3,
        "seed": 4,
        "max_episode_steps": 15,
        "switching": SurfaceSwitching(FixedGait("trot", 2), FixedGait("pronk", 7)),
    }
    one = grid(num_threads=1, **kwargs)
    two = grid(num_threads=2, **kwargs)
    d1, d2 = one.to_dict(), two.to_dict()
    d1.pop("elapsed_s"), d2.pop("elapsed_s")
    assert d1 == d2
    lengths = [r.track_length for r in one.cells["mixed"].values()]
    lengths.append(one.switching_results["mixed"].track_length)
    for length in lengths[1:]:
        np.testing.assert_array_equal(length, lengths[0])
    assert len(set(lengths[0].tolist())) == 3  # three different tracks


# --------------------------------------------------------------------------------------------
# agreement with a plain single-env loop


def _single_env_episode(
    gait: FixedGait, terrain: str | list[tuple[str, float]], seed: int, max_steps: int
) -> dict[str, float | int | str]:
    """One episode of ``gymnasium.make("WaterRunner-v0")`` measured by hand."""
    env = gym.make(
        "WaterRunner-v0",
        terrain=terrain,
        initial_freq_hz=gait.freq_hz,
        max_episode_steps=max_steps,
    )
    try:
        obs, info = env.reset(seed=seed)
        base = env.unwrapped
        track = base.track()
        x0 = float(base.render_state()["position"][0])
        mass = robot_mass(base.config["params"])
        dt = base.dt
        steps, energy = 0, 0.0
        while True:
            obs, _, terminated, truncated, info = env.step(gait.action)
            steps += 1
            energy += float(np.float64(info["power"])) * dt
            if terminated or truncated:
                break
    finally:
        env.close()
    length = track[-1][2] - track[0][1]
    endless = math.isinf(length)
    failure = [k for k in ("flipped", "sank", "diverged") if info[k]]
    if failure:
        outcome = failure[0]
    elif info["is_success"] or endless:
        outcome = "success"
    else:
        outcome = "timeout"
    distance = float(info["distance"])
    x = x0 + distance
    segment = next((k for k, s in enumerate(track) if x < s[2]), len(track) - 1)
    inner = [s[2] for s in track[:-1]]
    return {
        "steps": steps,
        "outcome": outcome,
        "distance": distance,
        "energy": energy,
        "speed": distance / (steps * dt),
        "power": energy / (steps * dt),
        "progress": distance if endless else min(max(distance / length, 0.0), 1.0),
        "cot": energy / (mass * 9.81 * distance) if distance > 0 else math.inf,
        "track_length": length,
        "end_surface": int(info["body_surface"]),
        "end_segment": segment,
        "end_transition_distance": min((abs(x - b) for b in inner), default=math.inf),
    }


@pytest.mark.parametrize(
    ("policy", "terrain", "max_steps"),
    [
        ("pronk@4", "mixed", 40),
        ("trot@3", [("ground", 0.5)], 40),
        ("trot@3", "ground", 30),
        ("trot@9", "water", 30),
        ("trot@1", "water", 30),
    ],
)
def test_evaluate_agrees_with_an_independent_single_env_loop(policy, terrain, max_steps):
    episodes, seed = 3, 20
    r = evaluate(policy, episodes=episodes, terrain=terrain, seed=seed, max_episode_steps=max_steps)
    gait = FixedGait.parse(policy)
    mine = [_single_env_episode(gait, terrain, seed + i, max_steps) for i in range(episodes)]
    for i, ep in enumerate(mine):
        for key, value in ep.items():
            got = getattr(r, key)[i]
            if isinstance(value, str):
                assert got == value, (i, key)
            else:
                assert got == pytest.approx(value, rel=1e-12, abs=1e-12), (i, key)
    s = r.summary()
    outcomes = [ep["outcome"] for ep in mine]
    assert s["counts"] == {o: outcomes.count(o) for o in OUTCOMES}
    assert s["success_rate"] == pytest.approx(outcomes.count("success") / episodes)
    assert s["progress_mean"] == pytest.approx(np.mean([ep["progress"] for ep in mine]))
    assert s["speed_mean"] == pytest.approx(np.mean([ep["speed"] for ep in mine]))
    forward = sum(max(ep["distance"], 0.0) for ep in mine)
    energy = sum(ep["energy"] for ep in mine)
    mass = robot_mass(waterrunner.default_env_config()["params"])
    assert s["cot"] == pytest.approx(energy / (mass * 9.81 * forward))
    failed = [ep for ep in mine if ep["outcome"] in ("flipped", "sank", "diverged")]
    assert s["failures"]["count"] == len(failed)
    assert s["failures"]["by_surface"] == {
        "ground": sum(ep["end_surface"] == 0 for ep in failed),
        "water": sum(ep["end_surface"] == 1 for ep in failed),
    }
    if terrain == "mixed":
        assert list(s["failures"]["by_segment"]) == list(MIXED_SEGMENTS)
        assert r.has_end and s["progress_unit"] == "fraction of the track"
    if isinstance(terrain, str) and terrain != "mixed":
        assert not r.has_end and s["counts"]["timeout"] == 0


def test_cot_is_inf_and_none_in_json_when_the_robot_did_not_move_forward():
    r = evaluate("trot@3", episodes=2, terrain="ground", max_episode_steps=3)
    r.distance[:] = [0.0, -0.1]  # as if it had stood still and slid back
    forced = baselines._measure(
        label=r.policy,
        terrain=r.terrain,
        seed=r.seed,
        limit=r.max_episode_steps,
        dt=r.control_dt,
        mass=r.mass,
        tracks=[[("ground", 0.0, math.inf)]] * 2,
        start_x=np.zeros(2),
        steps=r.steps,
        outcome=r.outcome.astype(object),
        distance=r.distance,
        surface=r.end_surface,
        energy=r.energy,
        env_kwargs={},
    )
    assert np.isinf(forced.cot).all()
    d = forced.to_dict()
    assert d["cot"] is None and d["cot_median"] is None
    assert d["episodes_data"]["cot"] == [None, None]
    json.dumps(d, allow_nan=False)


# --------------------------------------------------------------------------------------------
# surface switching


def test_surface_switching_picks_the_gait_of_the_observed_surface():
    policy = SurfaceSwitching(FixedGait("trot", 2), FixedGait("pronk", 7))
    obs = np.zeros((4, waterrunner.OBS_DIM), dtype=np.float32)
    obs[[1, 3], SURFACE] = 1.0
    actions = policy(obs)
    assert actions.dtype == np.float32 and actions.shape == (4, waterrunner.ACTION_DIM)
    np.testing.assert_array_equal(actions[[0, 2]], np.tile(policy.ground.action, (2, 1)))
    np.testing.assert_array_equal(actions[[1, 3]], np.tile(policy.water.action, (2, 1)))
    np.testing.assert_array_equal(policy(obs[1]), policy.water.action)
    assert SurfaceSwitching("trot@2", "pronk@7") == policy
    assert str(policy) == "switching(ground=trot@2, water=pronk@7)"


def test_surface_switching_changes_the_command_when_the_surface_changes_on_a_track():
    policy = SurfaceSwitching(FixedGait("trot", 2), FixedGait("pronk", 7))
    seen: list[tuple[np.ndarray, np.ndarray]] = []

    def recording(obs: np.ndarray) -> np.ndarray:
        actions = policy(obs)
        seen.append((obs.copy(), actions.copy()))
        return actions

    r = evaluate(
        recording,
        episodes=2,
        terrain=SHORT_GROUND,
        max_episode_steps=30,
        env_kwargs={"initial_freq_hz": 2.0},
    )
    assert r.policy == "recording"
    steps = int(r.steps[0])
    surface = np.array([o[0, SURFACE] for o, _ in seen[:steps]])
    commanded_hz = np.array([o[0, CMD_FREQ] for o, _ in seen[:steps]])
    freq = np.array([a[0, 0] for _, a in seen[:steps]])
    assert surface[0] == 0.0 and (surface == 1.0).any(), "the body never got over water"
    np.testing.assert_array_equal(
        freq, np.where(surface == 1.0, policy.water.action[0], policy.ground.action[0])
    )
    first_water = int(np.argmax(surface == 1.0))
    assert commanded_hz[first_water - 1] == pytest.approx(2.0)
    assert first_water + 1 < steps, "the episode ended as the body reached the water"
    # the env holds the new command from the next step on
    assert commanded_hz[first_water + 1] == pytest.approx(7.0)
    # evaluated as a SurfaceSwitching it starts from its ground gait's frequency
    direct = evaluate(policy, episodes=2, terrain=SHORT_GROUND, max_episode_steps=30)
    assert direct.env_kwargs == {"initial_freq_hz": 2.0}
    np.testing.assert_array_equal(direct.distance, r.distance)
    water_start = evaluate(policy, episodes=1, terrain="water", max_episode_steps=1)
    assert water_start.env_kwargs == {"initial_freq_hz": 7.0}


def test_grid_selects_the_switching_gaits_by_the_documented_rule():
    g = grid(
        gaits=("trot", "pronk"),
        freqs=(2, 7),
        terrains=("mixed",),
        episodes=2,
        max_episode_steps=12,
    )
    assert set(g.cells) == {"ground", "water", "mixed"}  # ground and water for the selection
    assert g.terrains == ("mixed",) and set(g.switching_results) == {"mixed"}
    assert g.switching_source == "selected" and g.switching is not None
    for surface, chosen in (("ground", g.switching.ground), ("water", g.switching.water)):
        cells = g.cells[surface]

        def key(item, order=("trot", "pronk")):
            (gait, freq), r = item
            s = r.summary()
            return (-s["success_rate"], -s["distance_mean"], s["cot"], freq, order.index(gait))

        (gait, freq), _ = min(cells.items(), key=key)
        assert (chosen.gait, chosen.freq_hz) == (gait, freq), surface
    md = g.markdown()
    assert "## mixed" in md and "## ground" not in md and "**switching**" in md


# --------------------------------------------------------------------------------------------
# progress


def test_progress_callable_and_the_plain_stderr_line_without_tqdm(monkeypatch, capsys):
    calls = []
    kwargs = {"gaits": ("trot",), "freqs": (2,), "terrains": ("water",), "episodes": 1}
    grid(max_episode_steps=2, progress=lambda *a: calls.append(a), **kwargs)
    # the ground gait is picked on ground, so ground runs too: 2 cells + the switching one
    assert [c[:2] for c in calls] == [(1, 3), (2, 3), (3, 3)]
    assert calls[-1][2] == "switching on water"
    monkeypatch.setitem(sys.modules, "tqdm", None)  # import tqdm now raises ImportError
    grid(max_episode_steps=2, progress=True, **kwargs)
    err = capsys.readouterr().err
    assert "baselines: 3/3 cells" in err and "ETA" in err
    with pytest.raises(InvalidParameterError, match="progress"):
        grid(max_episode_steps=2, progress="yes", **kwargs)  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------------
# the command


def run_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


SMALL = ("--episodes", "2", "--gaits", "trot,pronk", "--freqs", "2", "7", "--max-steps", "8")


def test_cli_json_parses_and_has_the_expected_keys(capsys):
    code, out, err = run_cli(capsys, "baselines", "--terrain", "mixed", *SMALL, "--json")
    assert code == 0, err
    data = json.loads(out)
    assert set(data) == {"inputs", "results", "switching", "elapsed_s"}
    assert data["inputs"] == {
        "terrains": ["mixed"],
        "gaits": ["trot", "pronk"],
        "freqs_hz": [2.0, 7.0],
        "episodes": 2,
        "seed": 0,
        "max_episode_steps": 8,
    }
    assert set(data["results"]) == {"ground", "water", "mixed"}
    cells = data["results"]["mixed"]
    assert [(c["gait"], c["freq_hz"]) for c in cells] == [
        ("trot", 2.0),
        ("trot", 7.0),
        ("pronk", 2.0),
        ("pronk", 7.0),
    ]
    for c in cells:
        assert SUMMARY_KEYS <= set(c)
        assert set(c["episodes_data"]) == EPISODE_KEYS
        assert set(c["counts"]) == set(OUTCOMES)
        assert set(c["failures"]["by_segment"]) == set(MIXED_SEGMENTS)
    sw = data["switching"]
    assert sw["source"] == "selected" and "success rate" in sw["rule"]
    assert set(sw["results"]) == {"mixed"}
    assert "baselines" in err and "13/13" in err  # the progress bar went to stderr


def test_cli_table_and_out_dir(tmp_path, capsys):
    out_dir = tmp_path / "report"
    code, out, err = run_cli(
        capsys,
        "baselines",
        *SMALL,
        "--switch",
        "trot@2,pronk@7",
        "--threads",
        "2",
        "--quiet",
        "--out",
        str(out_dir),
    )
    assert code == 0 and err == ""
    assert "## ground (endless" in out and "## water (endless" in out and "## mixed track" in out
    assert "| trot | 2 |" in out and "**switching** (ground trot@2, water pronk@7)" in out
    assert "| success % (95 % CI) |" in out and "| COT (95 % CI) |" in out
    assert (out_dir / "baselines.png").read_bytes()[:8] == PNG_MAGIC
    assert (out_dir / "baselines.md").read_text(encoding="utf-8") in out
    data = json.loads((out_dir / "baselines.json").read_text(encoding="utf-8"))
    assert data["switching"]["source"] == "given" and data["switching"]["rule"] is None
    assert set(data["files"]) == {"baselines_md", "baselines_json", "baselines_png"}


def assert_one_line_usage_error(code: int, err: str, *words: str) -> None:
    assert code == 2
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("waterrunner baselines") and ": error: " in last, err
    for word in words:
        assert word in last, (word, last)


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (("--gaits", "walk"), ("--gaits", "walk")),
        (("--freqs", "0:12"), ("--freqs", "outside")),
        (("--freqs", "13"), ("--freqs", "13")),
        (("--episodes", "0"), ("--episodes", ">= 1")),
        (("--seed", "-1"), ("--seed",)),
        (("--seed", str(2**64 - 1), "--max-steps", "1"), ("--seed", "episodes")),
        (("--threads", "0"), ("--threads",)),
        (("--terrain", "lava"), ("--terrain",)),
        (("--switch", "trot@2"), ("--switch",)),
        (("--switch", "trot@2,trot@20"), ("--switch", "20")),
        (("--param", "nope=1", "--max-steps", "1", "--episodes", "1"), ("--param", "nope")),
    ],
)
def test_cli_bad_input_names_the_flag(capsys, argv, words):
    code, out, err = run_cli(capsys, "baselines", "--quiet", *argv)
    assert out == ""
    assert_one_line_usage_error(code, err, *words)


def test_cli_out_that_is_a_file_is_refused(tmp_path, capsys):
    path = tmp_path / "file"
    path.write_text("x")
    code, _, err = run_cli(capsys, "baselines", "--quiet", "--out", str(path), *SMALL)
    assert_one_line_usage_error(code, err, "--out")


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: evaluate("trot@9", episodes=0), "episodes"),
        (lambda: evaluate("walk@3", episodes=1), "gait"),
        (lambda: evaluate("trot@13", episodes=1), "frequency"),
        (lambda: evaluate(42, episodes=1), "policy"),  # type: ignore[arg-type]
        (lambda: evaluate("trot@9", 1, max_episode_steps=0), "max_episode_steps"),
        (lambda: evaluate("trot@9", 1, env_kwargs={"terrain": "water"}), "env_kwargs"),
        (lambda: evaluate("trot@9", 1, terrain="lava", max_episode_steps=1), "terrain"),
        (lambda: grid(gaits=("walk",), episodes=1), "gaits"),
        (lambda: grid(freqs=(0.5,), episodes=1), "freqs"),
        (lambda: grid(terrains=("lava",), episodes=1), "terrains"),
    ],
)
def test_api_bad_input_raises_naming_the_argument(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call()


@pytest.mark.slow
def test_full_default_grid_runs_and_serialises(tmp_path, capsys):
    """The whole default grid at 4 episodes (tens of seconds on two cores)."""
    code, out, err = run_cli(
        capsys, "baselines", "--episodes", "4", "--quiet", "--out", str(tmp_path)
    )
    assert code == 0, err
    data = json.loads((tmp_path / "baselines.json").read_text(encoding="utf-8"))
    assert all(len(cells) == 48 for cells in data["results"].values())
    assert set(data["switching"]["results"]) == {"ground", "water", "mixed"}
