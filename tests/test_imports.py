"""The import graph of the ``waterrunner`` package has no cycle.

Every module under ``py/waterrunner`` is parsed with :mod:`ast` (nothing is imported), every
``import`` / ``from ... import`` statement found anywhere in it (module level, inside functions,
under ``if TYPE_CHECKING:``) becomes an edge to the ``waterrunner.*`` module it names, and the
graph must be acyclic. A cycle is reported as the chain of modules that closes it.

``from waterrunner.pkg import name`` is an edge to ``waterrunner.pkg.name`` when that is a module
of the package, else to ``waterrunner.pkg``. Importing a submodule also runs its parent
packages' ``__init__``; those implicit edges are left out (every module would otherwise close a
loop with ``waterrunner/__init__.py``), so the graph is the one the code spells out.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = "waterrunner"
ROOT = Path(__file__).resolve().parents[1] / "py" / PACKAGE


def module_name(path: Path, root: Path = ROOT, package: str = PACKAGE) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join([package, *parts])


def modules(root: Path = ROOT, package: str = PACKAGE) -> dict[str, Path]:
    """Module name → source file, for every ``.py`` file of the package, and the stub of
    every native module (a ``.pyi`` without a ``.py``: ``waterrunner._core``)."""
    found = {module_name(p, root, package): p for p in sorted(root.rglob("*.py"))}
    for stub in sorted(root.rglob("*.pyi")):
        found.setdefault(module_name(stub, root, package), stub)
    return found


def _absolute(module: str, is_package: bool, level: int, target: str | None) -> str:
    """The absolute name of a relative import (``from ..x import y`` in ``module``)."""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return ".".join([*base, *([target] if target else [])])


def imports_of(module: str, path: Path, known: set[str], package: str = PACKAGE) -> set[str]:
    """The package's modules that ``module`` (in ``path``) imports, anywhere in its source."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_package = path.name == "__init__.py"
    found: set[str] = set()

    def add(name: str) -> None:
        # the longest prefix of ``name`` that is a module of ours
        parts = name.split(".")
        for n in range(len(parts), 0, -1):
            candidate = ".".join(parts[:n])
            if candidate in known:
                found.add(candidate)
                return

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == package or alias.name.startswith(package + "."):
                    add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = _absolute(module, is_package, node.level, node.module)
            else:
                base = node.module or ""
            if not (base == package or base.startswith(package + ".")):
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                add(sub if sub in known else base)
    found.discard(module)
    return found


def import_graph(root: Path = ROOT, package: str = PACKAGE) -> dict[str, set[str]]:
    mods = modules(root, package)
    known = set(mods)
    return {m: imports_of(m, p, known, package) for m, p in mods.items()}


def _components(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def connect(v: str) -> None:  # recursion: the package is a few dozen modules
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                components.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return sorted(components)


def _shortest_cycle(graph: dict[str, set[str]], start: str, members: set[str]) -> list[str]:
    """The shortest ``[start, ..., start]`` inside ``members`` (breadth-first)."""
    previous: dict[str, str] = {}
    frontier = [start]
    seen = {start}
    while frontier:
        following = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(previous[path[-1]])
                    return [*reversed(path), start]
                if w not in seen:
                    seen.add(w)
                    previous[w] = v
                    following.append(w)
        frontier = following
    raise AssertionError(f"{start} is on no cycle of {sorted(members)}")


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import cycles: per component of mutually importing modules, the shortest cycle
    through each of its modules (each cycle once, as ``[a, b, ..., a]``)."""
    found: list[list[str]] = []
    seen: set[frozenset[tuple[str, str]]] = set()
    for comp in _components(graph):
        members = set(comp)
        for start in comp:
            cycle = _shortest_cycle(graph, start, members)
            edges = frozenset(zip(cycle[:-1], cycle[1:], strict=True))
            if edges not in seen:
                seen.add(edges)
                found.append(cycle)
    return found


def test_the_walk_sees_the_package():
    graph = import_graph()
    assert f"{PACKAGE}.cli" in graph and f"{PACKAGE}.paper.water" in graph
    # a module-level import and a function-local one are both edges
    assert f"{PACKAGE}.errors" in graph[f"{PACKAGE}.planar"]
    assert any(f"{PACKAGE}.paper.water" in deps for m, deps in graph.items() if ".cli" in m)


def test_the_cycle_finder_reports_a_cycle():
    graph = {"a": {"b"}, "b": {"c", "a"}, "c": {"a", "d"}, "d": set(), "e": set()}
    assert cycles(graph) == [["a", "b", "a"], ["c", "a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_relative_imports_resolve(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from . import a\n")
    (pkg / "a.py").write_text("def f():\n    from .sub import b\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("from ..a import f\nfrom .. import a\n")
    graph = import_graph(pkg, "pkg")
    assert graph == {
        "pkg": {"pkg.a"},
        "pkg.a": {"pkg.sub.b"},
        "pkg.sub": set(),
        "pkg.sub.b": {"pkg.a"},
    }
    assert cycles(graph) == [["pkg.a", "pkg.sub.b", "pkg.a"]]


def test_no_import_cycle():
    found = cycles(import_graph())
    assert not found, "import cycles in the package:\n" + "\n".join(
        "  " + " -> ".join(c) for c in found
    )
