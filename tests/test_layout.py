"""The packages depend on each other one way only (README, "Layout").

The import graph is read from the sources, nothing is imported: every ``import``
statement (lazy ones inside functions included, relative ones resolved) and every
``importlib.import_module`` of a constant name. Importing ``a.b.c`` runs ``a`` and ``a.b``
first, so an import depends on the packages above its target too. A package's
dependencies are what its modules reach through any chain of imports, not only what they
import themselves. Checked: what each package may depend on (``ALLOWED``; the command line
is a node of its own, the one that imports the reports), no cycle between top-level
packages, and no use of a private module outside its package, nor of a private name
outside the module that defines it (a private name of another module of the same package
included). tests/ is not scanned.
"""

from __future__ import annotations

import ast
import functools
from collections import deque
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: The command line, a node of its own: the one room that imports both the benchmarks and
#: the reports. ``python -m benchmarks`` (benchmarks/__main__.py) is its entry point.
CLI = "benchmarks.cli"
SPLIT = {CLI: ("benchmarks.cli", "benchmarks.__main__")}

#: node -> the nodes it may depend on, directly or through others.
ALLOWED = {
    "bench_common": set(),
    "csm": set(),
    "synthetic": {"bench_common"},
    "baselines": {"bench_common", "csm"},
    "benchmarks": {"bench_common", "csm", "synthetic", "baselines"},
    "reports": {"bench_common"},
    CLI: {"bench_common", "csm", "synthetic", "baselines", "benchmarks", "reports"},
}
PACKAGES = sorted(ALLOWED.keys() - SPLIT.keys())

#: module -> {imported suite module: line of the first such import}
Graph = dict[str, dict[str, int]]


def module_files(root: Path, packages) -> dict[str, Path]:
    """Dotted module name -> source file, for every module of ``packages``."""
    modules = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            parts = path.relative_to(root).with_suffix("").parts
            modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


def _absolute(module: str, path: Path, node: ast.ImportFrom) -> str:
    """The absolute name a ``from ... import`` statement of ``module`` imports from."""
    if not node.level:
        return node.module
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    if node.level > len(package):
        raise ValueError(f"{path}:{node.lineno}: relative import beyond the top-level package")
    base = package[: len(package) - node.level + 1]
    return ".".join([*base, node.module] if node.module else base)


def _imported_names(module: str, path: Path, tree: ast.AST):
    """``(line, absolute name)`` of everything ``module`` imports, its submodules named in
    ``from package import submodule`` included (they may not be suite modules)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(module, path, node)
            yield node.lineno, base
            for alias in node.names:
                yield node.lineno, f"{base}.{alias.name}"
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "import_module"
            and isinstance(node.func.value, ast.Name)
            and node.func.value.id == "importlib"
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            yield node.lineno, node.args[0].value


def import_graph(modules: dict[str, Path]) -> Graph:
    """Which suite modules each module imports (and the packages above them)."""
    graph = {}
    for module, path in modules.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        found = graph[module] = {}
        for line, name in _imported_names(module, path, tree):
            parts = name.split(".")
            for depth in range(1, len(parts) + 1):
                target = ".".join(parts[:depth])
                if target in modules and target != module:
                    found.setdefault(target, line)
    return graph


def node_of(module: str, split=SPLIT) -> str:
    """The node of ``module``: its top-level package, or the split-off part it is in."""
    for node, prefixes in split.items():
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return node
    return module.split(".")[0]


def _chain(graph: Graph, path: list[str]) -> str:
    hops = [f"{a}:{graph[a][b]}" for a, b in zip(path, path[1:])]
    return " -> ".join([*hops, path[-1]])


def _reached(graph: Graph, start: str) -> dict[str, list[str]]:
    """Every module ``start`` reaches, with a shortest import chain to it."""
    paths = {start: [start]}
    queue = deque([start])
    while queue:
        module = queue.popleft()
        for target in graph[module]:
            if target not in paths:
                paths[target] = [*paths[module], target]
                queue.append(target)
    return paths


def _shorter(path: list[str], than: list[str]) -> bool:
    return (len(path), -len(path[-1])) < (len(than), -len(than[-1]))


def violations(graph: Graph, node: str, allowed: set[str], split=SPLIT) -> dict[str, str]:
    """The nodes ``node`` depends on but may not -> a shortest import chain to each."""
    found = {}
    for module in sorted(m for m in graph if node_of(m, split) == node):
        for target, path in _reached(graph, module).items():
            other = node_of(target, split)
            # The shortest chain, to the deepest module (a module, not its package).
            if other != node and other not in allowed:
                if other not in found or _shorter(path, found[other]):
                    found[other] = path
    return {other: _chain(graph, path) for other, path in sorted(found.items())}


def direct_imports(graph: Graph, node: str, others, split=SPLIT) -> list[str]:
    """The imports by modules of ``node`` of modules of ``others``, as ``module:line
    imports target`` (the deepest target of each statement)."""
    found = []
    for module in sorted(m for m in graph if node_of(m, split) == node):
        targets = graph[module]
        for target, line in sorted(targets.items(), key=lambda item: item[1]):
            deeper = any(t.startswith(target + ".") and targets[t] == line for t in targets)
            if node_of(target, split) in others and not deeper:
                found.append(f"{module}:{line} imports {target}")
    return found


def _shortest_cycle(edges: dict[str, set[str]], start: str) -> list[str] | None:
    """A shortest ``[start, ..., start]`` path along ``edges``, or None."""
    paths, queue = {start: [start]}, deque([start])
    while queue:
        here = queue.popleft()
        for there in sorted(edges.get(here, ())):
            if there == start:
                return [*paths[here], start]
            if there not in paths:
                paths[there] = [*paths[here], there]
                queue.append(there)
    return None


def package_cycles(graph: Graph) -> list[str]:
    """A shortest cycle between top-level packages through each package on one, each step
    shown by an import that makes it."""
    witness = {}  # (package, package) -> (module, the module it imports), the deepest
    for module in sorted(graph):
        for target in sorted(graph[module], key=len, reverse=True):
            edge = (module.split(".")[0], target.split(".")[0])
            if edge[0] != edge[1]:
                witness.setdefault(edge, (module, target))
    edges = {}
    for a, b in witness:
        edges.setdefault(a, set()).add(b)
    cycles = set()
    for start in sorted(edges):
        cycle = _shortest_cycle(edges, start)
        if cycle:
            first = cycle.index(min(cycle))  # the same cycle found from each of its packages
            cycle = cycle[first:-1] + cycle[:first] + [cycle[first]]
            cycles.add(
                "; ".join(
                    f"{a} -> {b} ({m}:{graph[m][t]} imports {t})"
                    for a, b in zip(cycle, cycle[1:])
                    for m, t in [witness[a, b]]
                )
            )
    return sorted(cycles)


def _private(name: str) -> bool:
    """Whether a part of a dotted name is private: it starts with "_" and is no dunder."""
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _private_use(module: str, dotted: str, modules) -> str | None:
    """Why ``module`` may not use ``dotted`` (a name of the suite), or None when it may.

    A private module (``a.b._m``) is for its package's modules (``a.b`` and below); a
    private name (``a.b._name``, or an attribute of a private name) is for the module that
    defines it only."""
    parts = dotted.split(".")
    first = next((i for i, part in enumerate(parts) if _private(part)), None)
    if first is None:
        return None
    owner = ".".join(parts[:first])
    if ".".join(parts[: first + 1]) in modules:  # a private module: its package's
        inside = module == owner or module.startswith(owner + ".")
    else:  # a private name of the module ``owner``
        inside = module == owner
    return None if inside else dotted


def private_uses(modules: dict[str, Path]) -> list[str]:
    """Imports of, and attribute accesses to, the private modules and names of the suite
    by the modules they are not for (:func:`_private_use`), as ``module:line: what``."""
    found = set()
    suite_packages = {node_of(m, {}) for m in modules}
    for module, path in modules.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        bound = {}  # local name -> the dotted name of the suite's object it is
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if node_of(alias.name, {}) not in suite_packages:
                        continue
                    if _private_use(module, alias.name, modules):
                        found.add(f"{module}:{node.lineno}: import {alias.name}")
                    top = alias.name.split(".")[0]
                    bound[alias.asname or top] = alias.name if alias.asname else top
            elif isinstance(node, ast.ImportFrom):
                base = _absolute(module, path, node)
                if node_of(base, {}) not in suite_packages:
                    continue
                for alias in node.names:
                    name = f"{base}.{alias.name}"
                    if _private_use(module, name, modules):
                        found.add(f"{module}:{node.lineno}: from {base} import {alias.name}")
                    bound[alias.asname or alias.name] = name
        for node in ast.walk(tree):  # package.module._name, however it was imported
            if not isinstance(node, ast.Attribute) or not _private(node.attr):
                continue
            attrs, value = [node.attr], node.value
            while isinstance(value, ast.Attribute):
                attrs.append(value.attr)
                value = value.value
            if isinstance(value, ast.Name) and value.id in bound:
                dotted = ".".join([bound[value.id], *reversed(attrs)])
                if _private_use(module, dotted, modules):
                    found.add(f"{module}:{node.lineno}: {dotted}")
    return sorted(found)


@functools.cache
def suite() -> tuple[dict[str, Path], Graph]:
    """The suite's modules and import graph, read once (at the first test, so that a file
    that does not parse fails the tests, not their collection)."""
    modules = module_files(ROOT, PACKAGES)
    return modules, import_graph(modules)


def test_every_package_is_in_the_table():
    modules, _ = suite()
    found = {path.parent.name for path in ROOT.glob("*/__init__.py")}
    assert found == set(PACKAGES), f"packages not in ALLOWED: {sorted(found - set(PACKAGES))}"
    for node in ALLOWED:
        assert any(node_of(m) == node for m in modules), f"no modules found for {node}"


def test_the_table_is_one_way_and_closed():
    # Each node may depend on what its allowed nodes depend on, and on nothing that
    # depends on it: so the allowed dependencies form no cycle.
    for node, allowed in ALLOWED.items():
        assert node not in allowed, node
        for other in allowed:
            assert ALLOWED[other] <= allowed, (node, other, sorted(ALLOWED[other] - allowed))
            assert node not in ALLOWED[other], (node, other)


@pytest.mark.parametrize("node", sorted(ALLOWED))
def test_depends_only_on_packages_below(node):
    _, graph = suite()
    wrong = violations(graph, node, ALLOWED[node])
    allowed = ", ".join(sorted(ALLOWED[node])) or "nothing"
    assert not wrong, "\n  ".join(
        [
            f"{node} may depend on {allowed} only. It depends on (a shortest chain to each):",
            *(f"{other}: {chain}" for other, chain in wrong.items()),
            "Its imports of them:",
            *direct_imports(graph, node, wrong),
        ]
    )


def test_no_cycle_between_top_level_packages():
    _, graph = suite()
    cycles = package_cycles(graph)
    assert not cycles, "import cycles between top-level packages:\n" + "\n".join(
        f"  {cycle}" for cycle in cycles
    )


def test_no_module_uses_private_parts_of_another():
    modules, _ = suite()
    uses = private_uses(modules)
    assert not uses, "private modules or names used where they are not for:\n" + "\n".join(
        f"  {use}" for use in uses
    )


# The checker itself, on a tree of its own: it must see what it is there to see.
FAKE_TREE = {
    "core/__init__.py": "__version__ = '1'\n",
    "core/_hidden.py": "",
    "core/api.py": "def f():\n    return 1\n\n\ndef _secret():\n    return 2\n",
    # Its package's private module: allowed; its sibling's private name: not.
    "core/more.py": (
        "from . import _hidden\nfrom .api import _secret\nfrom . import api\n\napi._secret()\n"
    ),
    "low/__init__.py": "",
    "low/util.py": "from . import helpers\n",
    # A lazy import: low -> high, which low may not, and which closes a cycle.
    "low/helpers.py": "def view():\n    from high import view\n\n    return view\n",
    "mid/__init__.py": "from .work import run\n",
    "mid/work.py": "import low.util\nfrom core.api import f\n\nrun = f\n",
    "mid/cli/__init__.py": "import high.view\nfrom ..work import run\n",
    "high/__init__.py": "",
    "high/view.py": "import importlib\n\nwork = importlib.import_module('mid.work')\n",
    "other/__init__.py": (
        "import core._hidden\n"
        "import core.api as api\n"
        "from core.api import _secret\n"
        "from core import api as again\n"
        "import core\n"
        "\n"
        "api._secret()\n"
        "print(core.__version__, again.f, core.api._secret)\n"
    ),
}
#: mid.cli is a node of its own, like benchmarks.cli: it may import high, mid may not.
FAKE_SPLIT = {"mid.cli": ("mid.cli",)}
FAKE_ALLOWED = {
    "core": set(),
    "low": {"core"},
    "mid": {"low", "core"},
    "mid.cli": {"core", "low", "mid", "high"},
    "high": {"low", "core", "mid"},
    "other": {"core"},
}


def _fake_graph(tmp_path, tree):
    for name, text in tree.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    modules = module_files(tmp_path, sorted({name.split("/")[0] for name in tree}))
    return modules, import_graph(modules)


def test_checker_sees_lazy_relative_dynamic_and_transitive_imports(tmp_path):
    modules, graph = _fake_graph(tmp_path, FAKE_TREE)
    assert graph["low.util"] == {"low": 1, "low.helpers": 1}
    assert graph["low.helpers"] == {"high": 2, "high.view": 2}
    assert graph["mid"] == {"mid.work": 1}
    assert graph["mid.cli"] == {"high": 1, "high.view": 1, "mid": 2, "mid.work": 2}
    assert graph["high.view"] == {"mid": 3, "mid.work": 3}

    def wrong(node):
        return violations(graph, node, FAKE_ALLOWED[node], FAKE_SPLIT)

    assert wrong("low") == {
        "high": "low.helpers:2 -> high.view",
        "mid": "low.helpers:2 -> high.view:3 -> mid.work",
    }
    assert direct_imports(graph, "low", {"high", "mid"}, FAKE_SPLIT) == [
        "low.helpers:2 imports high.view"
    ]
    # mid imports no high module itself: only through low.
    assert wrong("mid") == {"high": "mid.work:1 -> low.util:1 -> low.helpers:2 -> high.view"}
    assert direct_imports(graph, "mid", {"high"}, FAKE_SPLIT) == []
    assert wrong("mid.cli") == wrong("core") == wrong("high") == {}
    # mid.cli is part of mid between top-level packages: mid <-> high is a cycle.
    assert package_cycles(graph) == [
        "high -> mid (high.view:3 imports mid.work); mid -> high (mid.cli:1 imports high.view)",
        "high -> mid (high.view:3 imports mid.work); "
        "mid -> low (mid.work:1 imports low.util); "
        "low -> high (low.helpers:2 imports high.view)",
    ]
    assert private_uses(modules) == [
        "core.more:2: from core.api import _secret",
        "core.more:5: core.api._secret",
        "other:1: import core._hidden",
        "other:3: from core.api import _secret",
        "other:7: core.api._secret",
        "other:8: core.api._secret",
    ]


def test_checker_passes_a_one_way_tree(tmp_path):
    tree = {**FAKE_TREE, "low/helpers.py": "", "mid/cli/__init__.py": "from ..work import run\n"}
    tree["core/more.py"] = "from . import _hidden\n\nprint(_hidden.__name__)\n"
    tree["other/__init__.py"] = "import core.api as api\n\nprint(api.f, api.__name__)\n"
    modules, graph = _fake_graph(tmp_path, tree)
    for node, allowed in FAKE_ALLOWED.items():
        assert violations(graph, node, allowed, FAKE_SPLIT) == {}, node
    assert package_cycles(graph) == []
    assert private_uses(modules) == []
