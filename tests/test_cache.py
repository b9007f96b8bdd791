"""The sweep cache of waterrunner.execution: its files are plain data (waterrunner._plain) that
read back bit for bit, a file of anything else (a pickle above all) is never run but taken for
a missing unit and computed again, and the key changes with the code that computes a unit (the
package's sources, the native module).

Runs locally (no Ray); the sweeps are tiny (two map cells, a 2-gait grid of a few steps).
"""

from __future__ import annotations

import io
import math
import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest

import waterrunner
from waterrunner import _plain, execution, stability
from waterrunner.baselines import _RESULT_CODEC, BaselineResult, evaluate, grid
from waterrunner.execution import CacheWarning, Executor, sweep_key
from waterrunner.stability import PAPER_PARAMS, stability_map
from waterrunner.train import _packed_from_plain

#: Two map cells (1 EI × 1 K_d × 2 f), short transients.
AXES = ([1.22e-3], [0.003], [6.0, 7.0])
KWARGS = {"transient_periods": 6, **PAPER_PARAMS}
GRID = {
    "gaits": ("trot", "pronk"),
    "freqs": (9,),
    "terrains": ("water",),
    "episodes": 2,
    "seed": 3,
    "max_episode_steps": 6,
    "switching": False,
}


def _same_map(a: stability.StabilityMap, b: stability.StabilityMap) -> None:
    for name, x in vars(a).items():
        y = getattr(b, name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), name
        else:
            assert x == y, name


def _same_result(x: BaselineResult, y: BaselineResult) -> None:
    for name, value in vars(x).items():
        other = getattr(y, name)
        assert type(value) is type(other), name
        if isinstance(value, np.ndarray):
            assert value.dtype == other.dtype and value.tobytes() == other.tobytes(), name
        else:
            assert value == other, name


def _files(folder: Path, name: str) -> list[Path]:
    return sorted(folder.glob(f"{name}-*/unit-*.npz"))


# --------------------------------------------------------------------------------------------
# the plain-data format


def test_plain_data_reads_back_with_every_type_dtype_and_bit():
    tree = {
        "floats": [0.1, -0.0, 1e300, 5e-324, math.inf, -math.inf, math.nan, 2**80, True, None],
        "tuple": (1, "two", (3.0,), []),
        (1, "key"): b"\x00\xffbytes",
        "$not a tag": {"": {}},
        "complex": [1 + 2j, complex(math.nan, -math.inf)],
        "arrays": [
            np.arange(6.0).reshape(2, 3),
            np.array([1 + 1j, complex(np.nan, np.nan)]),
            np.array(["a", "bcd"]),
            np.zeros((2, 0, 3), np.float32),
            np.array([np.nan, -np.nan]),
            np.array([True, False]),
            np.array(7, np.uint16),
        ],
        "scalars": [np.float64(np.nan), np.int64(-3), np.str_("x"), np.bool_(True)],
    }
    back = _plain.loads(_plain.dumps(tree))
    assert list(back) == list(tree)
    assert back["tuple"] == tree["tuple"] and type(back["tuple"][2]) is tuple
    assert back[(1, "key")] == tree[(1, "key")] and back["$not a tag"] == {"": {}}
    for x, y in zip(tree["floats"], back["floats"], strict=True):
        assert type(x) is type(y) and (x == y or (x != x and y != y))
    assert math.copysign(1.0, back["floats"][1]) == -1.0
    assert back["complex"][0] == 1 + 2j and math.isnan(back["complex"][1].real)
    ours, theirs = tree["arrays"] + tree["scalars"], back["arrays"] + back["scalars"]
    for x, y in zip(ours, theirs, strict=True):
        assert type(x) is type(y) and x.dtype == y.dtype and x.shape == y.shape
        assert x.tobytes() == y.tobytes()


@pytest.mark.parametrize(
    "value",
    [object(), np.array([1], dtype=object), {"a": [Path(".")]}, np.zeros(2, [("a", "f8")])],
)
def test_what_is_not_plain_data_is_refused(value):
    with pytest.raises(_plain.PlainDataError, match="not plain data"):
        _plain.dumps(value)


class _Marker:
    """Unpickled, writes the file ``path`` (what a hostile pickle could do)."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __reduce__(self):
        return self.path.write_text, ("written by a pickle",)


def _object_npz(payload: object) -> bytes:
    """An .npz whose tree refers to an object array holding ``payload`` (a pickle inside)."""
    buffer = io.BytesIO()
    tree = np.frombuffer(b'{"unit": "0", "result": {"$array": "a0"}}', dtype=np.uint8)
    np.savez(buffer, **{"plain.json": tree, "a0": np.array([payload], dtype=object)})
    return buffer.getvalue()


def test_a_pickle_never_loads_as_plain_data(tmp_path):
    live = tmp_path / "live"
    pickle.loads(pickle.dumps(_Marker(live)))  # the payload works when unpickled...
    assert live.exists()
    marker = tmp_path / "marker"
    for data in (pickle.dumps(_Marker(marker)), _object_npz(_Marker(marker)), b"", b"PK\x03\x04"):
        with pytest.raises(_plain.PlainDataError):
            _plain.loads(data)
    assert not marker.exists()  # ...but not here


# --------------------------------------------------------------------------------------------
# the cache


def test_a_cached_map_reads_back_bit_identical_to_an_uncached_one(tmp_path):
    plain = stability_map(*AXES, **KWARGS)
    ex = Executor(cache=tmp_path)
    first = stability_map(*AXES, executor=ex, **KWARGS)
    assert ex.last.computed == [0, 1] and ex.last.cached == []
    assert [f.name for f in _files(tmp_path, "stability-map")] == [
        "unit-000000.npz",
        "unit-000001.npz",
    ]
    again = stability_map(*AXES, executor=ex, **KWARGS)
    assert ex.last.computed == [] and ex.last.cached == [0, 1]
    _same_map(first, plain)
    _same_map(again, plain)
    entry = _plain.loads(_files(tmp_path, "stability-map")[1].read_bytes())
    assert entry["unit"] == "1" and entry["result"]["classification"] in stability.CLASSIFICATIONS


def test_a_cached_grid_reads_back_bit_identical_to_an_uncached_one(tmp_path):
    plain = grid(**GRID)
    ex = Executor(cache=tmp_path)
    grid(executor=ex, **GRID)
    assert ex.last.computed == [0, 1]
    again = grid(executor=ex, **GRID)
    assert ex.last.cached == [0, 1] and ex.last.computed == []
    for key, result in plain.cells["water"].items():
        _same_result(again.cells["water"][key], result)


def test_a_baseline_result_on_a_segment_list_round_trips():
    track = [("ground", 0.8), ("water", 0.5)]
    r = evaluate("bound@10", episodes=2, terrain=track, max_episode_steps=4)
    back = _RESULT_CODEC.decode(_plain.loads(_plain.dumps(_RESULT_CODEC.encode(r))))
    _same_result(back, r)
    plain = _RESULT_CODEC.encode(r)
    for broken in ({**plain, "steps": [4, 4]}, {**plain, "extra": 1}, {"policy": "x"}, [1]):
        with pytest.raises(ValueError):
            _RESULT_CODEC.decode(broken)


def test_a_packed_training_run_round_trips_and_a_bad_name_is_refused():
    packed = ("ppo__WaterRunner-v0__3__x", b"\x1f\x8b tar.gz bytes")
    assert _packed_from_plain(_plain.loads(_plain.dumps(packed))) == packed
    for bad in (("../up", b""), ("/abs", b""), ("", b""), ("run", "text"), ["run", b""]):
        with pytest.raises(ValueError):
            _packed_from_plain(bad)


def _map_files(tmp_path: Path) -> tuple[Executor, list[Path]]:
    ex = Executor(cache=tmp_path)
    stability_map(*AXES, executor=ex, **KWARGS)
    return ex, _files(tmp_path, "stability-map")


def test_a_pickle_in_the_cache_is_not_run_and_its_unit_is_computed_again(tmp_path):
    plain = stability_map(*AXES, **KWARGS)
    ex, files = _map_files(tmp_path / "cache")
    marker = tmp_path / "marker"
    files[0].write_bytes(pickle.dumps(_Marker(marker)))
    files[1].write_bytes(_object_npz(_Marker(marker)))
    with pytest.warns(CacheWarning, match="cannot be used") as caught:
        again = stability_map(*AXES, executor=ex, **KWARGS)
    assert len(caught) == 2 and str(files[0]) in str(caught[0].message)
    assert not marker.exists()
    assert ex.last.computed == [0, 1] and ex.last.cached == []
    _same_map(again, plain)
    # the files were written again, as plain data
    stability_map(*AXES, executor=ex, **KWARGS)
    assert ex.last.cached == [0, 1]


def test_a_cache_file_of_another_shape_or_unit_is_computed_again(tmp_path):
    plain = stability_map(*AXES, **KWARGS)
    ex, files = _map_files(tmp_path)
    shutil.copy(files[1], files[0])  # unit 1's file under unit 0's name
    with pytest.warns(CacheWarning, match="of another unit"):
        again = stability_map(*AXES, executor=ex, **KWARGS)
    assert ex.last.computed == [0] and ex.last.cached == [1]
    _same_map(again, plain)
    files[0].write_bytes(_plain.dumps({"unit": "0", "result": {"classification": "chaotic"}}))
    files[1].write_bytes(b"PK\x03\x04 truncated")
    with pytest.warns(CacheWarning) as caught:
        again = stability_map(*AXES, executor=ex, **KWARGS)
    assert "not a stability map cell" in str(caught[0].message)
    assert "not a readable .npz" in str(caught[1].message)
    assert ex.last.computed == [0, 1]
    _same_map(again, plain)


def _square(context, units, threads, tick):
    return [context * u * u for u in units]


def _opaque(context, units, threads, tick):
    return [_Marker(Path(str(u))) for u in units]


def test_results_that_are_not_plain_data_are_not_cached(tmp_path):
    ex = Executor(cache=tmp_path)
    assert ex.run(_square, 2, [1, 2, 3], name="squares") == [2, 8, 18]
    assert ex.run(_square, 2, [1, 2, 3], name="squares") == [2, 8, 18]
    assert ex.last.cached == [0, 1, 2]
    with pytest.warns(CacheWarning, match="not plain data.*give Executor.run a codec"):
        ex.run(_opaque, None, [1], name="opaque")
    assert _files(tmp_path, "opaque") == []


# --------------------------------------------------------------------------------------------
# the key


def test_the_key_covers_every_source_of_the_package(tmp_path):
    package = Path(waterrunner.__file__).parent
    copy = tmp_path / "waterrunner"
    shutil.copytree(package, copy, ignore=shutil.ignore_patterns("*.so", "data", "__pycache__"))
    digest = execution._sources_digest(copy)
    assert digest == execution._sources_digest(package)  # the .py files only
    assert execution._package_digest.__wrapped__() == digest  # of the package's folder
    source = copy / "paper" / "water" / "numbers.py"
    text = source.read_text()
    source.write_text(text + "\n# an edit\n")
    assert execution._sources_digest(copy) != digest
    source.write_text(text)
    assert execution._sources_digest(copy) == digest
    source.rename(source.with_name("renamed.py"))
    assert execution._sources_digest(copy) != digest


def test_the_key_changes_with_the_package_and_the_native_module(monkeypatch):
    args = ("stability-map", {"seed": 0}, [0, 1], stability._map_cells)
    key = sweep_key(*args)
    assert sweep_key(*args) == key
    info = execution._package_digest.cache_info()
    assert info.currsize == 1  # hashed once per process
    monkeypatch.setattr(execution, "_package_digest", lambda: "an edited checkout")
    assert sweep_key(*args) != key
    monkeypatch.undo()
    monkeypatch.setattr(execution, "_core_digest", lambda: "a rebuilt native module")
    assert sweep_key(*args) != key
    monkeypatch.undo()
    assert sweep_key(*args) == key
    assert sweep_key("stability-map", {"seed": 1}, [0, 1], stability._map_cells) != key


def test_the_native_module_is_hashed_from_its_file():
    from waterrunner import _core

    assert execution._core_digest() == execution._file_digest(_core.__file__) != ""


def test_the_plain_module_example_runs():
    import doctest

    result = doctest.testmod(_plain)
    assert result.failed == 0 and result.attempted > 0
