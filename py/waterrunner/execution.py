"""Where a sweep's work runs: in this process (``local``, rayon over the cores, the default) or
on a Ray cluster (``ray``), with an optional on-disk cache that a restarted sweep resumes from.

A sweep (the stability map, the baselines grid) cuts its work into *units* (a map cell, one
gait's evaluation) and hands them to :meth:`Executor.run` with a *compute* function, a
module-level ``compute(context, units, threads, tick) -> results`` (one result per unit, in
order; ``tick(done, position)`` reports the weight done so far within the call and, when a unit
has just finished, its position in ``units``). The executor groups the units into chunks, runs
the chunks and returns the results in unit order, whatever order the chunks finished in: a
unit's result depends only on the context and the unit, so both backends give bit-identical
numbers.

- ``local``: without a cache every unit goes to one compute call (the sweep's own rayon path);
  with a cache, chunks of at least ``grain`` weight, each written as it finishes.
- ``ray``: :func:`connect` joins the cluster at ``address`` (``host:port`` or
  ``ray://host:port``), else at ``$RAY_ADDRESS``, else Ray's own lookup of a local instance,
  starting one if there is none. A chunk of about ``total / (CHUNKS_PER_SLOT × slots)`` weight
  is one Ray task of ``cpus_per_task`` CPUs (its rayon pool that size); a task whose worker
  dies is retried ``max_retries`` times (Ray's task retries). Connecting is bounded: the
  address must accept a TCP connection within ``connect_timeout_s``, Ray's version check
  becomes a :class:`ClusterError` saying which versions differ, and every node must run a task
  that imports ``waterrunner`` (of this version) within :data:`PROBE_TIMEOUT_S`. What the
  workers print stays in the cluster's log files (``log_to_driver`` off), so that the
  driver's stdout is its own (a ``--json`` command also sends whatever Ray writes there to
  stderr: :func:`waterrunner.cli._args.json_output`).
- ``cache``: one file per finished unit under ``cache/NAME-KEY/``, KEY a hash of the sweep's
  name, context and units, the package version, the bytes of the native core's module file,
  of every ``.py`` file of the ``waterrunner`` package (this process's: a node of a cluster
  is checked for the version only) and of the compute function's source file, so that a
  rebuilt or edited checkout computes everything again. Units found there are not computed
  again; the driver writes each file (atomically) as its chunk comes back, so an interrupted
  sweep loses only its running chunks. The files hold plain data, never pickles:
  ``unit-000042.npz`` is an ``.npz`` archive of JSON and numpy arrays
  (:mod:`waterrunner._plain`, read with ``allow_pickle=False``) that the sweep's
  :class:`Codec` turns its result into and back, bit for bit. Reading one cannot run code: a
  file that does not parse, or holds data of another shape or unit, is taken for a missing
  unit (computed again) with a :class:`CacheWarning`.

:attr:`Executor.last` says what the last :meth:`~Executor.run` computed and what it read back.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import json
import logging
import math
import os
import socket
import sys
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from waterrunner import _plain
from waterrunner.errors import InvalidParameterError, WaterrunnerError

__all__ = [
    "ADDRESS_ENV",
    "BACKENDS",
    "CHUNKS_PER_SLOT",
    "PLAIN",
    "PROBE_TIMEOUT_S",
    "CacheWarning",
    "ClusterError",
    "Codec",
    "Executor",
    "RunStats",
    "Tick",
    "connect",
]

#: The execution backends.
BACKENDS = ("local", "ray")
#: The environment variable Ray reads a cluster's address from.
ADDRESS_ENV = "RAY_ADDRESS"
#: Ray: chunks per task slot (a slot is ``cpus_per_task`` CPUs), so that the last chunks to
#: finish leave the cluster idle for a small part of the sweep.
CHUNKS_PER_SLOT = 32
#: Ray: how long every node gets to start a worker and import waterrunner (s).
PROBE_TIMEOUT_S = 120.0
#: Ray: how often the driver looks at the running chunks (s); also how quickly Ctrl-C acts.
_POLL_S = 0.25

Tick = Callable[[int, "int | None"], None]
"""``tick(done, position)``: the weight done so far within a compute call; ``position`` is the
index in its ``units`` of a unit that has just finished, or None."""

Compute = Callable[[Any, Sequence[Any], "int | None", "Tick | None"], list[Any]]
"""``compute(context, units, threads, tick) -> results``: see the module docs."""

Report = Callable[[int, "int | None"], None]
"""``report(done, unit)``: the sweep's weight done so far (cached units included); ``unit`` is
the index of a unit that has just finished, or None."""


class ClusterError(WaterrunnerError, RuntimeError):
    """The Ray cluster cannot run the sweep: Ray is missing here, the address does not answer,
    versions differ, a node lacks waterrunner, or a chunk failed for good. The message says
    what to do."""


class CacheWarning(RuntimeWarning):
    """A cache file cannot be used (its unit is computed again), or a result cannot be
    cached."""


def _same(value: Any) -> Any:
    return value


@dataclass(frozen=True)
class Codec:
    """How a sweep's results are kept in its cache: ``encode(result)`` gives plain data (see
    :mod:`waterrunner._plain`: numbers, strings, bytes, lists, tuples, dicts, numpy arrays
    and scalars), ``decode(plain)`` the result back, equal to the one encoded, and raises
    (``ValueError``, ``TypeError``, ``KeyError``, ...) on data of another shape, which the
    cache then takes for a missing unit. Both run on the driver only."""

    encode: Callable[[Any], Any] = _same
    decode: Callable[[Any], Any] = _same


#: The codec of results that are plain data themselves (kept as they are).
PLAIN = Codec()


@dataclass
class RunStats:
    """What one :meth:`Executor.run` did."""

    units: int
    """Units of the sweep."""
    computed: list[int] = field(default_factory=list)
    """Indices of the units computed by this run (sorted once it ends)."""
    cached: list[int] = field(default_factory=list)
    """Indices of the units read back from the cache."""
    chunks: int = 0
    """Chunks the computed units were cut into."""


# --------------------------------------------------------------------------------------------
# the cache


def _file_digest(path: str | None) -> str:
    if not path:
        return ""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return ""


def _sources_digest(root: Path) -> str:
    """A hash of the ``.py`` files under ``root``: their relative paths, sorted, and bytes."""
    digest = hashlib.sha256()
    files = sorted((p.relative_to(root).as_posix(), p) for p in root.rglob("*.py"))
    for rel, path in files:
        try:
            data = path.read_bytes()
        except OSError as err:  # e.g. an editor's dangling lock link: its name counts
            data = f"unreadable: {err.strerror}".encode()
        name = rel.encode("utf-8", "surrogateescape")
        digest.update(b"%d:%s:%d:" % (len(name), name, len(data)))
        digest.update(data)
    return digest.hexdigest()


@functools.cache
def _package_digest() -> str:
    """:func:`_sources_digest` of the ``waterrunner`` package (once per process)."""
    return _sources_digest(Path(__file__).resolve().parent)


@functools.cache
def _core_digest() -> str:
    """A hash of the native core's module file (once per process)."""
    from waterrunner import _core

    return _file_digest(getattr(_core, "__file__", None))


#: The version of the cache files' layout (part of the key).
_CACHE_FORMAT = 2


def sweep_key(name: str, context: Any, units: Sequence[Any], compute: Compute) -> str:
    """The cache key of a sweep: a hash of its name, context and units, the package version,
    the native core's module file, the package's ``.py`` files and ``compute``'s source
    file."""
    from waterrunner import _core

    payload = {
        "name": name,
        "context": context,
        "units": list(units),
        "format": _CACHE_FORMAT,
        "version": _core.__version__,
        "core": _core_digest(),
        "package": _package_digest(),
        "code": _file_digest(inspect.getsourcefile(compute)),
    }
    text = json.dumps(payload, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:20]


def _unit_text(unit: Any) -> str:
    """What a cache file records of its unit (checked when it is read)."""
    return json.dumps(unit, sort_keys=True, default=repr)


class _Cache:
    """One file per finished unit, ``unit-000042.npz``: plain data (:mod:`waterrunner._plain`)
    ``{"unit": the unit's text, "result": codec.encode(result)}``."""

    def __init__(self, folder: Path, codec: Codec) -> None:
        self.folder = folder
        self.codec = codec
        folder.mkdir(parents=True, exist_ok=True)

    def path(self, index: int) -> Path:
        return self.folder / f"unit-{index:06d}.npz"

    def load(self, index: int, unit: Any) -> tuple[bool, Any]:
        """(found, result); a missing file is not found, and nor (with a warning) is one that
        does not parse, is of another unit or whose result the codec does not take."""
        path = self.path(index)
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            return False, None
        except OSError as err:
            self._warn(path, f"unreadable: {err.strerror or err}")
            return False, None
        try:
            entry = _plain.loads(data)
            if type(entry) is not dict or sorted(entry) != ["result", "unit"]:
                raise _plain.PlainDataError("not a cache entry")
            if entry["unit"] != _unit_text(unit):
                raise _plain.PlainDataError(f"of another unit, {entry['unit']!r}")
            return True, self.codec.decode(entry["result"])
        except Exception as err:  # whatever the file holds, it is only not found
            self._warn(path, f"{type(err).__name__}: {err}")
            return False, None

    @staticmethod
    def _warn(path: Path, why: str) -> None:
        warnings.warn(
            f"the cache file {path} cannot be used ({why}); its unit is computed again",
            CacheWarning,
            stacklevel=4,
        )

    def store(self, index: int, unit: Any, result: Any) -> None:
        try:
            data = _plain.dumps({"unit": _unit_text(unit), "result": self.codec.encode(result)})
        except _plain.PlainDataError as err:
            warnings.warn(
                f"a result of {self.folder.name} is not cached, not being plain data ({err}): "
                "give Executor.run a codec",
                CacheWarning,
                stacklevel=4,
            )
            return
        final = self.path(index)
        tmp = final.with_name(f".{final.name}.{os.getpid()}.tmp")
        tmp.write_bytes(data)
        os.replace(tmp, final)


# --------------------------------------------------------------------------------------------
# Ray


def _host_port(address: str) -> tuple[str, int]:
    """``host:port`` of ``address`` (``ray://`` stripped); a bad one names ``address``."""
    text = address.removeprefix("ray://")
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InvalidParameterError(
            f"address must be HOST:PORT or ray://HOST:PORT, got {address!r}", "address"
        )
    return host.strip("[]"), int(port)


def _check_reachable(address: str, timeout_s: float) -> None:
    host, port = _host_port(address)
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            pass
    except OSError as err:
        raise ClusterError(
            f"no Ray cluster answers at {address} ({err.strerror or err}, waited at most "
            f"{timeout_s:g} s): start one there with `ray start --head --port={port}`, or give "
            f"the address `ray start` printed (--ray HOST:PORT or ${ADDRESS_ENV})"
        ) from None


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise ClusterError(
            "the ray backend needs Ray, which is not installed here: "
            "pip install 'waterrunner[cluster]'"
        ) from None
    return ray


def _probe_function() -> Callable[[], dict[str, Any]]:
    """A function run on every node: a nested function, so that Ray ships it by value and it
    runs where waterrunner does not import."""

    def probe() -> dict[str, Any]:
        import platform
        import socket as sock

        info: dict[str, Any] = {"host": sock.gethostname(), "python": platform.python_version()}
        try:
            from waterrunner import _core as core

            info["waterrunner"] = core.__version__
        except Exception as err:  # any failure to import is the answer
            info["waterrunner"] = None
            info["error"] = f"{type(err).__name__}: {err}"
        return info

    return probe


#: The cluster this process is connected to (the address given, "" for Ray's own lookup).
_connected: str | None = None


def connect(
    address: str | None = None,
    *,
    connect_timeout_s: float = 10.0,
    runtime_env: dict[str, Any] | None = None,
) -> Any:
    """Join the Ray cluster at ``address`` (see the module docs) and check every node (with a
    task in ``runtime_env``, so that its worker can run the chunks next); returns the ``ray``
    module. Joining the cluster this process is connected to already is a no-op.

    Raises:
        ClusterError: Ray is not installed, nothing answers at the address, Ray or Python
            versions differ, a node cannot import waterrunner or runs another version of it.
        InvalidParameterError: ``address`` is not ``host:port``.
    """
    global _connected
    ray = _import_ray()
    target = address or os.environ.get(ADDRESS_ENV) or ""
    if ray.is_initialized() and _connected == target:
        return ray
    if target not in ("", "auto", "local"):
        if not address:
            try:
                _host_port(target)
            except InvalidParameterError as err:
                raise InvalidParameterError(f"${ADDRESS_ENV}: {err}", "address") from None
        _check_reachable(target, connect_timeout_s)
    if ray.is_initialized():
        ray.shutdown()
        _connected = None
    where = target or "a local Ray instance"
    try:
        ray.init(address=target or None, logging_level=logging.WARNING, log_to_driver=False)
    except RuntimeError as err:
        if "Version mismatch" in str(err):
            raise ClusterError(
                f"the Ray cluster at {where} runs another Ray or Python version than this "
                f"process (Ray {ray.__version__}, Python {sys.version.split()[0]}); install "
                "the cluster's versions here, or restart the cluster from this environment. "
                f"Ray says: {err}"
            ) from None
        raise ClusterError(f"could not join {where}: {err}") from None
    except ray.exceptions.AuthenticationError as err:  # its message says what to do
        raise ClusterError(f"could not join {where}: {err}") from None
    except ConnectionError as err:
        raise ClusterError(
            f"could not join {where}: {err} (start a cluster with `ray start --head`)"
        ) from None
    _connected = target
    try:
        _check_nodes(ray, runtime_env)
    except BaseException:
        ray.shutdown()
        _connected = None
        raise
    return ray


def _check_nodes(ray: Any, runtime_env: dict[str, Any] | None) -> None:
    """Every alive node imports waterrunner, of this version, within PROBE_TIMEOUT_S."""
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    from waterrunner import _core

    nodes = [n for n in ray.nodes() if n.get("Alive")]
    probe = ray.remote(num_cpus=0, max_retries=0, runtime_env=runtime_env)(_probe_function())
    refs = {
        probe.options(
            scheduling_strategy=NodeAffinitySchedulingStrategy(n["NodeID"], soft=False)
        ).remote(): n
        for n in nodes
    }
    ready, missing = ray.wait(list(refs), num_returns=len(refs), timeout=PROBE_TIMEOUT_S)
    if missing:
        late = ", ".join(refs[r]["NodeManagerAddress"] for r in missing)
        raise ClusterError(
            f"Ray node(s) {late} did not run a task within {PROBE_TIMEOUT_S:g} s: check "
            "that their workers can start (`ray status`, the node's logs)"
        )
    for ref in ready:
        info = ray.get(ref)
        node = refs[ref]["NodeManagerAddress"]
        if info["waterrunner"] is None:
            raise ClusterError(
                f"waterrunner does not import on the Ray node {node} ({info['error']}): "
                "install it in the Python environment the node's `ray start` runs in "
                "(pip install 'waterrunner[cluster]')"
            )
        if info["waterrunner"] != _core.__version__:
            raise ClusterError(
                f"the Ray node {node} has waterrunner {info['waterrunner']}, this process "
                f"{_core.__version__}: install the same version on every node"
            )


def _run_chunk(compute: Compute, context: Any, units: Sequence[Any], threads: int) -> list[Any]:
    """A Ray task: one chunk, on ``threads`` threads."""
    return compute(context, units, threads, None)


# --------------------------------------------------------------------------------------------
# the executor


def _chunks(indices: Sequence[int], weights: Sequence[int], size: float) -> list[list[int]]:
    """``indices`` in order, cut into runs of at least ``size`` weight (the last may be less)."""
    out: list[list[int]] = []
    run: list[int] = []
    weight = 0
    for i in indices:
        run.append(i)
        weight += weights[i]
        if weight >= size:
            out.append(run)
            run, weight = [], 0
    if run:
        out.append(run)
    return out


class Executor:
    """Runs a sweep's units here or on Ray (see the module docs).

    Args:
        backend: ``"local"`` or ``"ray"``.
        address: Ray: the cluster (``host:port``, ``ray://host:port``); None: ``$RAY_ADDRESS``
            or a local instance.
        cache: A folder to keep finished units in and resume from; None: no cache.
        cpus_per_task: Ray: CPUs (and rayon threads) of each chunk's task.
        max_retries: Ray: retries of a chunk whose worker died.
        connect_timeout_s: Ray: how long the address gets to accept a connection (s).
    """

    def __init__(
        self,
        backend: str = "local",
        *,
        address: str | None = None,
        cache: str | os.PathLike[str] | None = None,
        cpus_per_task: int = 1,
        max_retries: int = 3,
        connect_timeout_s: float = 10.0,
    ) -> None:
        if backend not in BACKENDS:
            raise InvalidParameterError(
                f"backend must be one of {BACKENDS}, got {backend!r}", "backend"
            )
        if address is not None and backend != "ray":
            raise InvalidParameterError("address needs the ray backend", "address")
        if address:
            _host_port(address)
        for name, value, low in (
            ("cpus_per_task", cpus_per_task, 1),
            ("max_retries", max_retries, 0),
        ):
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise InvalidParameterError(f"{name} must be an int >= {low}, got {value!r}", name)
        if not (isinstance(connect_timeout_s, int | float) and connect_timeout_s > 0):
            raise InvalidParameterError(
                f"connect_timeout_s must be > 0, got {connect_timeout_s!r}", "connect_timeout_s"
            )
        self.backend = backend
        self.address = address
        self.cache = None if cache is None else Path(cache)
        if self.cache is not None and self.cache.exists() and not self.cache.is_dir():
            raise InvalidParameterError(f"cache {str(cache)!r} is not a directory", "cache")
        self.cpus_per_task = cpus_per_task
        self.max_retries = max_retries
        self.connect_timeout_s = float(connect_timeout_s)
        self.last: RunStats | None = None

    def __repr__(self) -> str:
        where = f", address={self.address!r}" if self.address else ""
        cache = f", cache={str(self.cache)!r}" if self.cache is not None else ""
        return f"Executor({self.backend!r}{where}{cache})"

    def run(
        self,
        compute: Compute,
        context: Any,
        units: Sequence[Any],
        *,
        name: str,
        weights: Sequence[int] | None = None,
        grain: int = 1,
        threads: int | None = None,
        report: Report | None = None,
        codec: Codec | None = None,
    ) -> list[Any]:
        """``compute``'s result for every unit of ``units``, in order.

        Args:
            compute: A module-level function (Ray imports it by name on the workers).
            context: What every unit shares (picklable; part of the cache key).
            units: The units (picklable, comparable; part of the cache key).
            name: The sweep's name (the cache folder's prefix).
            weights: Each unit's weight in ``report`` (default 1).
            grain: Local with a cache: the least weight of a chunk.
            threads: Local: the threads passed to ``compute`` (Ray passes ``cpus_per_task``).
            report: Called with the weight done so far (first with what the cache held), and
                then as units finish; never twice with the same weight.
            codec: With a cache: how a result is kept there as plain data (:class:`Codec`);
                None: :data:`PLAIN` (results that are plain data themselves).
        """
        if codec is not None and not isinstance(codec, Codec):
            raise InvalidParameterError(f"codec must be a Codec, got {codec!r}", "codec")
        n = len(units)
        w = [1] * n if weights is None else [int(x) for x in weights]
        results: list[Any] = [None] * n
        stats = RunStats(units=n)
        self.last = stats
        cache = None
        if self.cache is not None:
            key = sweep_key(name, context, units, compute)
            cache = _Cache(self.cache / f"{name}-{key}", PLAIN if codec is None else codec)
            for i, unit in enumerate(units):
                found, value = cache.load(i, unit)
                if found:
                    results[i] = value
                    stats.cached.append(i)
        cached = set(stats.cached)
        pending = [i for i in range(n) if i not in cached]
        done = sum(w[i] for i in stats.cached)
        last = [-1]

        def say(value: int, unit: int | None) -> None:
            if report is not None and value != last[0]:
                last[0] = value
                report(value, unit)

        say(done, None)
        if not pending:
            return results

        def finish(chunk: list[int], values: list[Any]) -> None:
            for i, value in zip(chunk, values, strict=True):
                results[i] = value
                stats.computed.append(i)
                if cache is not None:
                    cache.store(i, units[i], value)

        if self.backend == "local":
            chunks = [pending] if cache is None else _chunks(pending, w, grain)
            stats.chunks = len(chunks)
            for chunk in chunks:
                base = done

                def tick(
                    value: int, position: int | None, chunk: list[int] = chunk, base: int = base
                ) -> None:
                    say(base + value, None if position is None else chunk[position])

                finish(chunk, compute(context, [units[i] for i in chunk], threads, tick))
                done = base + sum(w[i] for i in chunk)
                say(done, chunk[-1])
        else:
            self._run_ray(compute, context, units, pending, w, done, say, finish, stats)
        stats.computed.sort()
        return results

    def _run_ray(
        self,
        compute: Compute,
        context: Any,
        units: Sequence[Any],
        pending: list[int],
        w: list[int],
        done: int,
        say: Report,
        finish: Callable[[list[int], list[Any]], None],
        stats: RunStats,
    ) -> None:
        cpus = self.cpus_per_task
        runtime_env = {"env_vars": {"RAYON_NUM_THREADS": str(cpus)}}
        ray = connect(
            self.address, connect_timeout_s=self.connect_timeout_s, runtime_env=runtime_env
        )
        nodes = [n for n in ray.nodes() if n.get("Alive")]
        slots = sum(int(n.get("Resources", {}).get("CPU", 0) // cpus) for n in nodes)
        if slots < 1:
            raise ClusterError(
                f"no node of the Ray cluster has {cpus} CPU(s) for a chunk: add nodes with "
                "more CPUs (`ray start --num-cpus`) or ask for fewer CPUs per task"
            )
        size = math.ceil(sum(w[i] for i in pending) / (CHUNKS_PER_SLOT * slots))
        chunks = _chunks(pending, w, max(1, size))
        stats.chunks = len(chunks)
        task = ray.remote(_run_chunk).options(
            num_cpus=cpus,
            max_retries=self.max_retries,
            retry_exceptions=False,
            runtime_env=runtime_env,
        )
        context_ref = ray.put(context)
        running = {
            task.remote(compute, context_ref, [units[i] for i in chunk], cpus): chunk
            for chunk in chunks
        }
        try:
            while running:
                ready, _ = ray.wait(list(running), num_returns=1, timeout=_POLL_S)
                for ref in ready:
                    chunk = running.pop(ref)
                    finish(chunk, self._get(ray, ref, chunk))
                    done += sum(w[i] for i in chunk)
                    say(done, chunk[-1])
        except BaseException:
            for ref in running:
                ray.cancel(ref, force=True)
            raise

    def _get(self, ray: Any, ref: Any, chunk: list[int]) -> list[Any]:
        from ray import exceptions as rex

        what = f"units {chunk[0]}-{chunk[-1]}"
        try:
            return list(ray.get(ref))
        except rex.RayTaskError as err:
            cause = err.cause
            if isinstance(cause, ModuleNotFoundError):
                raise ClusterError(
                    f"a Ray worker could not import {cause.name or 'a module'} for {what}: "
                    "install waterrunner on every node (pip install 'waterrunner[cluster]')"
                ) from None
            if isinstance(cause, BaseException):
                raise cause from None
            raise
        except (rex.WorkerCrashedError, rex.NodeDiedError, rex.ObjectLostError) as err:
            raise ClusterError(
                f"Ray could not finish {what} after {self.max_retries} retries "
                f"({type(err).__name__}): {err}"
            ) from None
