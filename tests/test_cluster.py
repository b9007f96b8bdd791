"""Sweeps wherever they run (waterrunner.execution): a stability map and a baselines grid on a
real Ray cluster give the local numbers bit for bit, an interrupted sweep resumes from its cache
without computing a finished cell again, a worker killed mid-sweep costs nothing but time, and
a cluster that cannot run the sweep is a clear error within a bounded time.

The cluster is started once for the session by :func:`cluster`: ``ray start --head`` on
127.0.0.1 with one CPU and a second node of one CPU, their session files in a temporary folder;
at the end every process of that cluster (found by that folder in its command line) is ended
by its id. The Ray tests skip when the ``cluster`` extra is not installed.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from tiny_run import TINY_RUN

from waterrunner import _core, _plain, stability
from waterrunner.baselines import grid
from waterrunner.cli import main
from waterrunner.errors import InvalidParameterError
from waterrunner.execution import ClusterError, Executor, _chunks, connect
from waterrunner.stability import PAPER_PARAMS, _boxes, stability_map

#: A small map: 2 EI × 2 K_d × 2 f (8 cells), short transients.
MAP_AXES = ([7.65e-4, 1.22e-3], [0.002, 0.003], [6.0, 7.0])
MAP_KWARGS = {"transient_periods": 8, **PAPER_PARAMS}
MAP_FIELDS = (
    "classification",
    "max_abs",
    "multipliers",
    "settling_time",
    "measured_settling_time",
    "perturbed_settling_time",
    "tail_period",
)
#: A small baselines grid: 2 gaits × 2 f on the mixed track, ground and water for the
#: switching gaits' selection (12 evaluations), then switching on mixed.
GRID_KWARGS = {
    "gaits": ("trot", "pronk"),
    "freqs": (2, 9),
    "terrains": ("mixed",),
    "episodes": 3,
    "seed": 4,
    "max_episode_steps": 15,
}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _processes_of(folder: str) -> list[int]:
    """Ids of the processes whose command line names ``folder``, and of their descendants
    (Ray's agents and workers rename themselves)."""
    import psutil

    found: dict[int, None] = {}
    for p in psutil.process_iter(["pid", "cmdline"]):
        try:
            if p.pid != os.getpid() and any(folder in a for a in p.info["cmdline"] or ()):
                found[p.pid] = None
                found.update((c.pid, None) for c in p.children(recursive=True))
        except psutil.Error:
            continue
    return list(found)


def _end(pids: list[int]) -> None:
    """SIGTERM each process, SIGKILL what still runs after 3 s (a zombie has ended)."""
    import psutil

    procs = []
    for pid in pids:
        try:
            p = psutil.Process(pid)
            p.terminate()
            procs.append(p)
        except psutil.Error:
            continue

    def running(p: psutil.Process) -> bool:
        try:
            return p.status() != psutil.STATUS_ZOMBIE
        except psutil.Error:
            return False

    deadline = time.monotonic() + 3
    while any(running(p) for p in procs) and time.monotonic() < deadline:
        time.sleep(0.1)
    for p in filter(running, procs):
        try:
            p.kill()
        except psutil.Error:
            continue


#: The clusters' token: one per test process, which Ray reads once.
_TOKEN = secrets.token_hex(32)


@contextmanager
def _ray_cluster(nodes: int, pythonpath: str | None = None) -> Iterator[str]:
    """A local Ray cluster of ``nodes`` one-CPU nodes on 127.0.0.1, with its own token and
    session folder (``pythonpath``: put first on its workers' import path); yields its
    address and ends its processes at the end."""
    ray = pytest.importorskip("ray", reason="the cluster extra (Ray) is not installed")
    ray_cli = str(Path(sys.executable).with_name("ray"))
    folder = tempfile.mkdtemp(prefix="wr-ray-", dir="/tmp")  # short: Ray's socket paths
    token = Path(folder) / "token"
    token.write_text(_TOKEN)
    # this process is the cluster's driver: it needs the token too
    settings = {"RAY_AUTH_TOKEN_PATH": str(token), "RAY_USAGE_STATS_ENABLED": "0"}
    saved = {k: os.environ.get(k) for k in (*settings, "RAY_ADDRESS")}
    os.environ.pop("RAY_ADDRESS", None)
    os.environ.update(settings)
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = pythonpath
    address = f"127.0.0.1:{_free_port()}"
    common = ["--node-ip-address=127.0.0.1", "--num-cpus=1", "--object-store-memory=100000000"]
    head = [ray_cli, "start", "--head", f"--port={address.split(':')[1]}", *common]
    head += [f"--temp-dir={folder}", "--include-dashboard=false", "--disable-usage-stats"]
    node = [ray_cli, "start", f"--address={address}", *common]
    try:
        for cmd in (head, *[node] * (nodes - 1)):
            done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=180)
            assert done.returncode == 0, f"{' '.join(cmd)}:\n{done.stdout}\n{done.stderr}"
        yield address
    finally:
        if ray.is_initialized():
            ray.shutdown()
        _end(_processes_of(folder))
        shutil.rmtree(folder, ignore_errors=True)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@pytest.fixture(scope="session")
def cluster() -> Iterator[str]:
    """The address of a two-node local Ray cluster (one CPU each)."""
    with _ray_cluster(2) as address:
        yield address


def _same_map(a: stability.StabilityMap, b: stability.StabilityMap) -> None:
    for name in MAP_FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), name


def _same_grid(a, b) -> None:
    da, db = a.to_dict(), b.to_dict()
    da.pop("elapsed_s"), db.pop("elapsed_s")
    assert da == db
    pairs = [(a.cells[t][k], b.cells[t][k]) for t in a.cells for k in a.cells[t]]
    pairs += [(a.switching_results[t], b.switching_results[t]) for t in a.switching_results]
    for x, y in pairs:
        for name, value in vars(x).items():
            if isinstance(value, np.ndarray):
                assert value.tobytes() == getattr(y, name).tobytes(), name


# --------------------------------------------------------------------------------------------
# the executor's own logic (no Ray)


def test_boxes_cover_a_flat_range_in_the_maps_order():
    nk, nf = 3, 4
    flat = [(i, j, k) for i in range(5) for j in range(nk) for k in range(nf)]
    for a, b in [(0, 60), (5, 6), (3, 41), (12, 36), (13, 59), (0, 1), (47, 48)]:
        cells = []
        for i0, i1, j0, j1, k0, k1 in _boxes(a, b, nk, nf):
            box = [(i, j, k) for i in range(i0, i1) for j in range(j0, j1) for k in range(k0, k1)]
            # the box's own order is the map's, so seed + first + n is each cell's seed
            assert box == flat[flat.index(box[0]) : flat.index(box[0]) + len(box)]
            cells += box
        assert cells == flat[a:b]
    assert len(_boxes(0, 60, nk, nf)) == 1  # the whole map is one core call


def test_chunks_keep_the_order_and_reach_the_weight():
    assert _chunks([0, 1, 2, 5, 6], [2] * 7, 3) == [[0, 1], [2, 5], [6]]
    assert _chunks([3], [1] * 4, 10) == [[3]]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"backend": "slurm"}, "backend"),
        ({"backend": "local", "address": "127.0.0.1:6379"}, "address"),
        ({"backend": "ray", "address": "no-port"}, "address"),
        ({"backend": "ray", "address": "ray://host:99999"}, "address"),
        ({"cpus_per_task": 0}, "cpus_per_task"),
        ({"max_retries": -1}, "max_retries"),
        ({"connect_timeout_s": 0}, "connect_timeout_s"),
    ],
)
def test_bad_executor_arguments_name_themselves(kwargs, name):
    with pytest.raises(InvalidParameterError, match=name) as caught:
        Executor(**kwargs)
    assert caught.value.name == name


def test_a_file_as_cache_and_a_bad_ray_address_on_the_command_line(tmp_path, capsys):
    file = tmp_path / "f"
    file.write_text("x")
    argv = ["stability-map", "--ei", "1e-3", "--kd", "0.003", "--freq", "7", "--quiet"]
    assert main([*argv, "--cache", str(file)]) == 2
    assert "argument --cache: cache" in capsys.readouterr().err
    assert main([*argv, "--ray", "localhost"]) == 2
    assert "argument --ray: address must be HOST:PORT" in capsys.readouterr().err


def test_without_ray_the_ray_backend_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    argv = ["stability-map", "--ei", "1e-3", "--kd", "0.003", "--freq", "7", "--quiet", "--ray"]
    assert main(argv) == 1
    assert "needs Ray, which is not installed here: pip install 'waterrunner[cluster]'" in (
        capsys.readouterr().err
    )


def test_an_interrupted_local_map_resumes_without_computing_a_cell_again(tmp_path, monkeypatch):
    computed: list[int] = []
    real = _core.stability_map

    def counting(params, friction, ei, k_d, freq_hz, *rest):
        computed.append(len(ei) * len(k_d) * len(freq_hz))
        return real(params, friction, ei, k_d, freq_hz, *rest)

    monkeypatch.setattr(stability, "_LOCAL_CHUNK_CELLS", 2)  # chunks of 2 cells
    monkeypatch.setattr(_core, "stability_map", counting)
    whole = stability_map(*MAP_AXES, **MAP_KWARGS)
    assert computed == [8]  # no cache: the whole map in one core call, as ever

    class Stop(Exception):
        pass

    def stop_at_4(done, total, label):
        if done == 4:
            raise Stop

    ex = Executor(cache=tmp_path)
    computed.clear()
    with pytest.raises(Stop):
        stability_map(*MAP_AXES, progress=stop_at_4, executor=ex, **MAP_KWARGS)
    files = sorted(tmp_path.glob("stability-map-*/unit-*.npz"))
    # the first chunk (cells 0, 1) was written; the second stopped at its last cell
    assert [f.name for f in files] == ["unit-000000.npz", "unit-000001.npz"]
    before = {f: f.stat().st_mtime_ns for f in files}
    computed.clear()
    again = stability_map(*MAP_AXES, executor=ex, **MAP_KWARGS)
    assert sum(computed) == 6 and ex.last.cached == [0, 1] and ex.last.computed == list(range(2, 8))
    assert {f: f.stat().st_mtime_ns for f in files} == before  # not written again
    _same_map(again, whole)
    computed.clear()
    third = stability_map(*MAP_AXES, executor=ex, **MAP_KWARGS)
    assert computed == [] and ex.last.cached == list(range(8))
    _same_map(third, whole)
    # another sweep (one more transient period) is another cache entry
    stability_map(*MAP_AXES, executor=ex, **{**MAP_KWARGS, "transient_periods": 9})
    assert sum(computed) == 8
    assert len(list(tmp_path.glob("stability-map-*"))) == 2


def test_a_cached_grid_resumes_and_gives_the_same_numbers(tmp_path):
    kwargs = {**GRID_KWARGS, "max_episode_steps": 6}
    plain = grid(**kwargs)
    ex = Executor(cache=tmp_path)
    first = grid(executor=ex, **kwargs)
    assert ex.last.computed == [0] and ex.last.cached == []  # the switching evaluation
    folders = {len(list(d.glob("unit-*.npz"))): d for d in tmp_path.glob("baselines-*")}
    assert sorted(folders) == [1, 12]  # 12 grid evaluations, then 1 switching
    files = sorted(folders[12].glob("unit-*.npz"))
    files[3].unlink()
    kept = {f: f.stat().st_mtime_ns for f in files if f != files[3]}
    second = grid(executor=ex, **kwargs)
    assert files[3].exists() and {f: f.stat().st_mtime_ns for f in kept} == kept
    assert ex.last.cached == [0] and ex.last.computed == []  # the switching one was kept
    _same_grid(first, plain)
    _same_grid(second, plain)


# --------------------------------------------------------------------------------------------
# on a Ray cluster


def test_a_map_on_ray_is_bit_identical_to_the_local_map(cluster, capsys):
    local = stability_map(*MAP_AXES, **MAP_KWARGS)
    calls = []
    ex = Executor("ray", address=cluster)
    on_ray = stability_map(
        *MAP_AXES, executor=ex, progress=lambda *a: calls.append(a[:2]), **MAP_KWARGS
    )
    assert ex.last.chunks == 8  # 8 cells over 2 one-CPU slots: a chunk per cell
    _same_map(on_ray, local)
    assert calls[0] == (0, 8) and calls[-1] == (8, 8)
    assert [d for d, _ in calls] == sorted({d for d, _ in calls})  # each count once, rising

    argv = ["stability-map", "--ei", "7.65e-4,1.22e-3", "--kd", "0.002,0.003", "--freq", "6,7"]
    argv += ["--periods", "8", "--param", "joint_contact=0", "--json"]
    assert main(argv) == 0
    plain = capsys.readouterr().out
    assert main([*argv, "--ray", cluster]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out) == json.loads(plain)
    assert "stability map: 8/8 cells, done in" in err  # the progress lines under Ray


#: Imported by every Python process of a cluster: a chunk's or probe's worker (its runtime env
#: sets RAYON_NUM_THREADS) writes to its stdout, with print and on fd 1, and leaves a mark.
_NOISY_WORKERS = """
import os
if os.environ.get("RAYON_NUM_THREADS"):
    print("noise from a Ray worker", flush=True)
    os.write(1, b"noise from a Ray worker's fd 1\\n")
    open(os.path.join({folder!r}, f"worker-{{os.getpid()}}"), "w").close()
"""


def test_json_on_ray_is_valid_whatever_the_workers_print(tmp_path):
    (tmp_path / "sitecustomize.py").write_text(_NOISY_WORKERS.format(folder=str(tmp_path)))
    argv = ["stability-map", "--ei", "1.22e-3", "--kd", "0.003", "--freq", "6,7"]
    argv += ["--periods", "4", "--param", "joint_contact=0", "--json"]
    with _ray_cluster(1, pythonpath=str(tmp_path)) as address:
        done = subprocess.run(
            [sys.executable, "-m", "waterrunner", *argv, "--ray", address],
            capture_output=True,
            text=True,
            timeout=180,
        )
    assert done.returncode == 0, done.stderr
    assert len(json.loads(done.stdout)["cells"]) == 2
    assert "noise" not in done.stdout
    assert list(tmp_path.glob("worker-*"))  # the workers did write to their stdout


def test_a_grid_on_ray_is_bit_identical_to_the_local_grid(cluster, capsys):
    local = grid(**GRID_KWARGS)
    ex = Executor("ray", address=cluster)
    on_ray = grid(executor=ex, **GRID_KWARGS)
    _same_grid(on_ray, local)
    assert on_ray.switching is not None and on_ray.switching == local.switching

    argv = ["baselines", "--terrain", "water", "--episodes", "2", "--gaits", "trot,pronk"]
    argv += ["--freqs", "2,7", "--max-steps", "8", "--json"]
    outputs = []
    for extra in ([], ["--ray", cluster]):
        assert main([*argv, *extra]) == 0
        data = json.loads(capsys.readouterr().out)
        data.pop("elapsed_s")
        outputs.append(data)
    assert outputs[0] == outputs[1]


def test_an_interrupted_ray_map_resumes_without_computing_a_cell_again(cluster, tmp_path):
    local = stability_map(*MAP_AXES, **MAP_KWARGS)
    ex = Executor("ray", address=cluster, cache=tmp_path)

    class Stop(Exception):
        pass

    def stop(done, total, label):
        if done > 0:
            raise Stop

    with pytest.raises(Stop):
        stability_map(*MAP_AXES, progress=stop, executor=ex, **MAP_KWARGS)
    files = sorted(tmp_path.glob("stability-map-*/unit-*.npz"))
    written = [int(f.stem.split("-")[1]) for f in files]
    assert 1 <= len(written) < 8
    before = {f: f.stat().st_mtime_ns for f in files}
    again = stability_map(*MAP_AXES, executor=ex, **MAP_KWARGS)
    assert ex.last.cached == written
    assert ex.last.computed == [i for i in range(8) if i not in written]
    assert {f: f.stat().st_mtime_ns for f in files} == before
    _same_map(again, local)
    entry = _plain.loads(files[0].read_bytes())
    assert entry["unit"] == str(written[0])
    assert entry["result"]["classification"] in stability.CLASSIFICATIONS


def test_an_unreachable_address_is_a_clear_error_within_a_bounded_time(capsys):
    pytest.importorskip("ray", reason="the cluster extra (Ray) is not installed")
    address = f"127.0.0.1:{_free_port()}"  # nothing listens there
    t0 = time.perf_counter()
    with pytest.raises(ClusterError, match=f"no Ray cluster answers at {address}.*ray start"):
        stability_map(*MAP_AXES, executor=Executor("ray", address=address), **MAP_KWARGS)
    argv = ["stability-map", "--ei", "1e-3", "--kd", "0.003", "--freq", "7", "--quiet"]
    assert main([*argv, "--ray", address]) == 1
    assert f"error: no Ray cluster answers at {address}" in capsys.readouterr().err
    assert time.perf_counter() - t0 < 30


def test_a_version_mismatch_says_which_versions_differ(monkeypatch):
    ray = pytest.importorskip("ray", reason="the cluster extra (Ray) is not installed")
    said = "Version mismatch: The cluster was started with:\n    Ray: 2.0.0\n    Python: 3.9.1\n"

    def init(**kwargs):
        raise RuntimeError(said)

    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    monkeypatch.setattr(ray, "init", init)
    with pytest.raises(ClusterError, match="another Ray or Python version") as caught:
        connect("local")
    assert f"Ray {ray.__version__}" in str(caught.value) and "Ray: 2.0.0" in str(caught.value)


def _kill_first_chunk_worker(killed: list[int], stop: threading.Event) -> None:
    """Kill (SIGKILL) the first Ray worker seen running a chunk."""
    import psutil

    while not stop.is_set():
        for p in psutil.process_iter(["pid", "cmdline"]):
            cmd = " ".join(p.info["cmdline"] or ())
            if cmd.startswith("ray::_run_chunk"):
                os.kill(p.pid, signal.SIGKILL)
                killed.append(p.pid)
                return
        time.sleep(0.05)


@pytest.mark.slow
def test_a_worker_killed_mid_map_is_retried_and_changes_nothing(cluster):
    axes = ([1.22e-3], [0.002, 0.003], [5.0, 6.0, 7.0])
    kwargs = {"transient_periods": 30, **PAPER_PARAMS}
    local = stability_map(*axes, **kwargs)
    killed: list[int] = []
    stop = threading.Event()
    killer = threading.Thread(target=_kill_first_chunk_worker, args=(killed, stop))
    killer.start()
    try:
        ex = Executor("ray", address=cluster)
        on_ray = stability_map(*axes, executor=ex, **kwargs)
    finally:
        stop.set()
        killer.join()
    assert len(killed) == 1
    import psutil

    assert not psutil.pid_exists(killed[0]) or psutil.Process(killed[0]).status() == "zombie"
    assert sorted(ex.last.computed) == list(range(6))
    _same_map(on_ray, local)


@pytest.mark.slow
def test_a_node_without_waterrunner_is_a_clear_error(tmp_path):
    fake = tmp_path / "waterrunner"  # first on the node's path: an install that fails
    fake.mkdir()
    (fake / "__init__.py").write_text(
        "raise ModuleNotFoundError(\"No module named 'waterrunner'\")"
    )
    with _ray_cluster(1, pythonpath=str(tmp_path)) as address:
        t0 = time.perf_counter()
        with pytest.raises(ClusterError, match="waterrunner does not import on the Ray node"):
            stability_map(*MAP_AXES, executor=Executor("ray", address=address), **MAP_KWARGS)
        assert time.perf_counter() - t0 < 60


# --------------------------------------------------------------------------------------------
# training seeds and the hyperparameter search

#: The tests' tiny training run, without checkpoints.
TINY_TRAIN = [*TINY_RUN, "--checkpoint-freq", "0"]
#: What a run's learning curve says, without its timings.
_TIMINGS = ("wall_s", "rollout_s", "update_s", "eval_s")


def _curve(run_dir: Path) -> list[dict[str, str]]:
    import csv

    with (run_dir / "progress.csv").open() as f:
        return [{k: v for k, v in row.items() if k not in _TIMINGS} for row in csv.DictReader(f)]


def _train(capsys, *argv: str) -> list[Path]:
    assert main(["train", *TINY_TRAIN, *argv]) == 0
    return [Path(line) for line in capsys.readouterr().out.split()]


def test_training_seeds_on_ray_are_the_runs_each_seed_trains_alone(cluster, tmp_path, capsys):
    pytest.importorskip("stable_baselines3", reason="the rl extra is not installed")
    from waterrunner import runs

    (alone,) = _train(capsys, "--seed", "4", "--out", str(tmp_path / "alone"))
    on_ray = _train(capsys, "--seed", "3", "--seeds", "2", "--ray", cluster, "--out", str(tmp_path))
    assert [p.parent for p in on_ray] == [tmp_path, tmp_path]
    assert [p.name.split("__")[2] for p in on_ray] == ["3", "4"]
    for run_dir in on_ray:
        assert runs.missing_files(run_dir) == []
        config = runs.read_config(run_dir / "config.yml")
        assert config["run_dir"] == str(run_dir) and config["out"] == str(tmp_path)
        seed = config["seed"]
        assert (
            f"the run of seed {seed} (--seed {seed} alone" in (run_dir / "command.txt").read_text()
        )
    assert _curve(on_ray[1]) == _curve(alone)
    assert _curve(on_ray[0]) != _curve(alone)  # another seed, another run


def test_trained_seeds_resume_from_the_cache_without_training_again(tmp_path, capsys, monkeypatch):
    pytest.importorskip("stable_baselines3", reason="the rl extra is not installed")
    import waterrunner.train

    cache = ["--cache", str(tmp_path / "cache"), "--out", str(tmp_path / "runs")]
    first = _train(capsys, "--seed", "5", "--seeds", "2", *cache)

    def no_training(*args, **kwargs):
        raise AssertionError("a cached seed was trained again")

    monkeypatch.setattr(waterrunner.train, "train", no_training)
    assert _train(capsys, "--seed", "5", "--seeds", "2", *cache) == first
    # the folders come back from the cache even where they were deleted
    shutil.rmtree(first[0])
    assert _train(capsys, "--seed", "5", "--seeds", "2", *cache) == first
    assert (first[0] / "model.zip").is_file()


@pytest.mark.parametrize(
    ("space", "match"),
    [
        ({}, "empty"),
        ({"n_epochs": [2, 4]}, "one {kind: arguments}"),
        ({"n_epochs": {"grid": [2, 4]}}, "kind must be one of"),
        ({"learning_rate": {"loguniform": [0.0, 1e-3]}}, "low > 0"),
        ({"learning_rate": {"uniform": [1e-3, 1e-4]}}, "low < high"),
        ({"n_envs": {"choice": [8, 16]}}, "belongs to the run"),
    ],
)
def test_a_bad_search_space_names_itself(space, match):
    from waterrunner import runs
    from waterrunner.tune import tune

    with pytest.raises(InvalidParameterError, match=match) as caught:
        tune(runs.TrainConfig(timesteps=256), space=space)
    assert caught.value.name == "space"


def test_the_search_objective_puts_success_first_then_the_cost_of_transport():
    from waterrunner.tune import score

    assert score(1.0, 6.3) > score(1.0, 7.5) > score(0.98, 6.3)
    assert score(0.99, 6.3) > score(0.98, 6.3)
    assert score(0.5, float("nan")) == 0.5 - 1.0  # nothing crossed: COT counts as 100


@pytest.mark.slow
def test_tune_on_ray_writes_the_best_trial_as_a_hyperparameter_file(cluster, tmp_path, capsys):
    """Four trials of 256 steps under ASHA (grace 128): every trial reports its evaluations,
    the best of those that ran to the end is written back as a file that trains that trial."""
    pytest.importorskip("ray.tune", reason="Ray Tune (the cluster extra) is not installed")
    pytest.importorskip("stable_baselines3", reason="the rl extra is not installed")
    import csv

    from waterrunner import runs

    space = [
        "--space",
        'n_epochs={"choice": [1, 2]}',
        "--space",
        'learning_rate={"loguniform": [1e-4, 1e-3]}',
        "--space",
        "n_steps=null",
        "--space",
        "batch_size=null",
    ]
    argv = ["tune", "--samples", "4", "--grace-period", "128", "--reduction-factor", "2"]
    code = main([*argv, "--ray", cluster, *space, *TINY_TRAIN, "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0, out
    (folder,) = tmp_path.glob("tune__ppo__*")
    with (folder / "trials.csv").open() as f:
        trials = list(csv.DictReader(f))
    assert len(trials) == 4
    for t in trials:
        assert int(t["timesteps"]) >= 128 and not t["error"]
        assert (t["stopped_early"] == "True") == (int(t["timesteps"]) < 256)
    done = [t for t in trials if t["stopped_early"] == "False"]
    winner = max(done, key=lambda t: float(t["score"]))
    hp = runs.load_hyperparams(folder / "best.yml", "WaterRunner-v0")
    assert (hp.n_envs, hp.n_timesteps) == (2, 256)
    assert hp.algo_kwargs["n_steps"] == 64 and hp.algo_kwargs["batch_size"] == 64
    assert hp.algo_kwargs["n_epochs"] == int(winner["n_epochs"])
    assert hp.algo_kwargs["learning_rate"] == float(winner["learning_rate"])
    assert hp.env_kwargs["max_episode_steps"] == 20
    assert f"best: {folder / 'best.yml'}" in out
