"""The package's layering, read from its imports with ``ast``.

Layers, lowest first (docs/architecture.md): a module may import from its own
layer and the layers below, never from one above, and the module import graph
(lazy imports inside functions included) has no cycle. Known exceptions are
listed below with the reason and the way out; the lists may only shrink.

Privacy (issue 28 item 5; the rules are ``tools/arch_metrics.py``'s, which counts
them): a *unit* is a subpackage, or a base module at the root. Across units

* no private name is imported: no ``_function``, ``_Class`` or ``_CONSTANT``, and
  no private module of a subpackage taken as an object (``from ..planning import
  _plan``); a base module (``cspace_ompl._limits``) is a unit and may be imported;
* a name the other package exports (its ``__init__``'s ``__all__``) is imported
  from the package: ``from ..robot import RobotModel``;
* a name it does not export (an interface between the library's packages, not
  the user's API) is imported from its module, and that module lists it in its
  ``__all__``: a module's ``__all__`` is its documented interface to the rest of
  the library (``from ..collision._replica import checker_recipe``).
  ``from ..collision._checker import RobotChecker`` is refused (the package
  exports it), and so is a module-level helper the module does not list.
"""

from __future__ import annotations

import ast
import importlib.util
import sys
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "cspace_ompl"
PKG = "cspace_ompl"

_spec = importlib.util.spec_from_file_location(
    "arch_metrics", ROOT.parent / "tools" / "arch_metrics.py"
)
metrics = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("arch_metrics", metrics)
_spec.loader.exec_module(metrics)

#: Layer of each top-level unit of the package (a subpackage or a module).
LAYERS: list[tuple[str, set[str]]] = [
    (
        "base",
        {
            "errors",
            "_limits",
            "_optional",
            "_seeds",
            "_quirks",
            "_api_guard",
            "_checks",
            "_readers",
            "_cloud_files",
            "_octomap_format",
            "_yaml",
            "_yaml_stream",
            "_yaml_rules",
            "_diskcache",
            "_hooks",
            "_ompl",
            "_ranges",
            "_threadsafe",
            "_version",
            "_figure_text",
            "_progress",
        },
    ),
    ("topology", {"topology"}),
    ("spaces", {"spaces"}),
    ("robot/planning", {"robot", "ik", "planning"}),
    ("collision", {"collision", "cartesian"}),  # cartesian: RobotChecker + IK
    ("scene/geometry2d", {"scene", "geometry2d"}),
    ("bench/webview", {"bench", "webview", "testing", "parallel"}),
    ("cli", {"cli", "__main__"}),
    ("facade", {""}),  # cspace_ompl/__init__.py
]

#: Upward imports that remain, each with its way out.
KNOWN_UPWARD: dict[tuple[str, str], str] = {}

#: Import cycles that remain (as sorted module tuples), each with its way out.
KNOWN_CYCLES: dict[tuple[str, ...], str] = {}

#: Private names still imported across units, as (importing file, imported name),
#: each with its reason and way out.
KNOWN_PRIVATE_IMPORTS: dict[tuple[str, str], str] = {
    ("cspace_ompl/bench/perf_startup.py", "cspace_ompl.planning._callbacks"): (
        "the phase profiler wraps the callback classes OMPL calls (the direct ones are "
        "private) in timers, in place; way out: a timing hook in planning._callbacks"
    ),
    ("cspace_ompl/bench/perf_startup.py", "cspace_ompl.planning._plan"): (
        "the phase profiler swaps plan()'s private _dense_verify stage out for one run; "
        "way out: a stage hook in planning._plan"
    ),
    ("cspace_ompl/bench/perf_parallel.py", "cspace_ompl.parallel._portfolio"): (
        "the portfolio benchmark sets the module's HEDGE_CPU_S to 0 for its no-hedge "
        "row; way out: a hedge setting of plan(portfolio=...)"
    ),
}


def _modules(root: Path) -> dict[str, tuple[Path, bool]]:
    out = {}
    for f in root.rglob("*.py"):
        parts = list(f.relative_to(root.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (f, is_pkg)
    return out


def _facade_names(modules) -> dict[str, str]:
    """Names the package root re-exports -> the module that defines them."""
    path, _ = modules[PKG]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = {"__version__": f"{PKG}._version"}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
            for a in node.names:
                names[a.asname or a.name] = f"{PKG}.{node.module}"
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "_LAZY" for t in node.targets
        ):
            for key, value in zip(node.value.keys, node.value.values):
                mod = ast.literal_eval(value)[0]
                names[ast.literal_eval(key)] = f"{PKG}.{mod}"
    return names


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """Module -> the package modules it imports (at module level or inside functions)."""
    modules = _modules(root)
    facade = _facade_names(modules)
    edges: dict[str, set[str]] = defaultdict(set)
    for mod, (path, is_pkg) in modules.items():
        pkg = mod if is_pkg else mod.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                edges[mod] |= {a.name for a in node.names if a.name.split(".")[0] == PKG}
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                if target.split(".")[0] != PKG:
                    continue
                for a in node.names:
                    sub = f"{target}.{a.name}"
                    if sub in modules:
                        edges[mod].add(sub)
                    elif target == PKG:
                        edges[mod].add(facade.get(a.name, PKG))
                    else:
                        edges[mod].add(target)
        edges[mod].discard(mod)
    return dict(edges)


def layer_of(module: str) -> int:
    parts = module.split(".")
    unit = parts[1] if len(parts) > 1 else ""
    for i, (_, units) in enumerate(LAYERS):
        if unit in units:
            return i
    raise AssertionError(f"{module}: its package '{unit}' has no layer; add it to LAYERS")


def upward_imports(edges: dict[str, set[str]]) -> list[tuple[str, str]]:
    """(importer, imported) pairs where the imported module sits in a higher layer."""
    return sorted(
        (a, b) for a, targets in edges.items() for b in targets if layer_of(b) > layer_of(a)
    )


def cycles(edges: dict[str, set[str]]) -> list[tuple[str, ...]]:
    """The import graph's strongly connected components of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[tuple[str, ...]] = []
    counter = 0

    def visit(v: str) -> None:  # Tarjan's algorithm
        nonlocal counter
        index[v] = low[v] = counter
        counter += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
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
                found.append(tuple(sorted(comp)))

    for v in sorted(set(edges) | {w for ws in edges.values() for w in ws}):
        if v not in index:
            visit(v)
    return sorted(found)


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_every_module_has_a_layer(graph):
    for mod in graph:
        layer_of(mod)


def test_no_module_imports_from_a_layer_above(graph):
    found = [pair for pair in upward_imports(graph) if pair not in KNOWN_UPWARD]
    assert found == [], "upward imports: " + ", ".join(f"{a} -> {b}" for a, b in found)


def test_no_import_cycles(graph):
    found = [c for c in cycles(graph) if c not in KNOWN_CYCLES]
    assert found == [], f"import cycles: {found}"


def test_known_exceptions_still_exist(graph):
    """A fixed exception must leave its list, so the lists only shrink."""
    assert set(KNOWN_UPWARD) <= set(upward_imports(graph))
    assert set(KNOWN_CYCLES) <= set(cycles(graph))


def test_the_checks_fail_on_a_bad_graph(tmp_path):
    """The guard can fail: a spaces module importing collision, and a two-module cycle."""
    pkg = tmp_path / PKG
    for sub in ("spaces", "collision", "topology"):
        (pkg / sub).mkdir(parents=True)
        (pkg / sub / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("_LAZY = {'plan': ('planning', 'plan')}\n")
    (pkg / "spaces" / "_a.py").write_text("def f():\n    from ..collision import _b\n")
    (pkg / "collision" / "_b.py").write_text("from ..spaces import _a\n")
    (pkg / "topology" / "_c.py").write_text("from .. import plan\n")
    edges = import_graph(pkg)
    up = upward_imports(edges)
    assert (f"{PKG}.spaces._a", f"{PKG}.collision._b") in up
    assert (f"{PKG}.topology._c", f"{PKG}.planning") in up  # a facade name resolved
    assert cycles(edges) == [(f"{PKG}.collision._b", f"{PKG}.spaces._a")]


def _private_imports(root: Path = ROOT) -> list[tuple[str, str]]:
    return sorted(
        {(c.path, f"{c.source}.{c.name}" if c.name else c.source)
         for c in metrics.private_cross_imports(root)}
    )  # fmt: skip


def test_no_private_name_is_imported_across_units():
    found = [k for k in _private_imports() if k not in KNOWN_PRIVATE_IMPORTS]
    assert found == [], "private names imported across units: " + ", ".join(
        f"{f}: {name}" for f, name in found
    )
    assert set(KNOWN_PRIVATE_IMPORTS) <= set(_private_imports()), "fixed: drop it from the list"


def test_imports_reach_past_an_init_only_for_a_module_interface():
    """A name another package exports comes from the package; one it does not export
    comes from a module whose ``__all__`` lists it."""
    found = metrics.past_init_imports(ROOT)
    assert found == [], "\n".join(f"{c}: {why}" for c, why in found)


def test_the_privacy_checks_fail_on_a_bad_graph(tmp_path):
    """Both checks can fail: a private helper, a private module taken as an object, an
    exported name taken from its module, and a helper its module does not list."""
    pkg = tmp_path / PKG
    for sub in ("robot", "collision"):
        (pkg / sub).mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "_limits.py").write_text("_OVERRIDES = {}\ndef get_limit(n): ...\n")
    (pkg / "robot" / "__init__.py").write_text(
        "from ._model import RobotModel\n__all__ = ['RobotModel']\n"
    )
    (pkg / "robot" / "_model.py").write_text(
        "__all__ = ['RobotModel', 'shared']\n"
        "class RobotModel: ...\ndef shared(): ...\ndef helper(): ...\ndef _private(): ...\n"
    )
    (pkg / "collision" / "__init__.py").write_text("")
    (pkg / "collision" / "_ok.py").write_text(
        "from ..robot import RobotModel\nfrom ..robot._model import shared\n"
        "from .._limits import get_limit\nfrom ._bad import x\n"
    )
    (pkg / "collision" / "_bad.py").write_text(
        "from ..robot._model import RobotModel, _private, helper\n"
        "from .._limits import _OVERRIDES\n"
        "def f():\n    from ..robot import _model\n"
    )
    private = {(c.importer, c.source, c.name) for c in metrics.private_cross_imports(pkg)}
    assert private == {
        (f"{PKG}.collision._bad", f"{PKG}.robot._model", "_private"),
        (f"{PKG}.collision._bad", f"{PKG}._limits", "_OVERRIDES"),
        (f"{PKG}.collision._bad", f"{PKG}.robot._model", ""),
    }
    past = {(c.importer, c.name, why.split()[0]) for c, why in metrics.past_init_imports(pkg)}
    assert past == {
        (f"{PKG}.collision._bad", "RobotModel", "exported"),
        (f"{PKG}.collision._bad", "helper", "not"),
    }


#: Library modules that still use argparse, with the way out.
KNOWN_ARGPARSE: dict[str, str] = {}  # the figure script is examples/geometry_figures.py


def test_library_packages_hold_no_argparse():
    """argparse lives in cspace_ompl/cli/ only (one module per command group)."""
    found = set()
    for mod, (path, _) in _modules(ROOT).items():
        if mod.startswith(f"{PKG}.cli"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level:
                names = [node.module or ""]
            if "argparse" in names:
                found.add(mod)
    assert found == set(KNOWN_ARGPARSE), sorted(found)


def test_cli_error_is_raised_only_in_the_cli():
    """The library raises InputError (and the other CspaceErrors); CliError, for the
    command line's own usage errors, is raised in cspace_ompl/cli/ only."""
    found = []
    for mod, (path, _) in _modules(ROOT).items():
        if mod.startswith(f"{PKG}.cli"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Raise) and node.exc is not None:
                call = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
                if isinstance(call, ast.Name) and call.id == "CliError":
                    found.append(f"{mod}:{node.lineno}")
    assert not found, found
