"""A lean install: the core runs without any extra, and a feature whose extra is missing
says which ``pip install`` line adds it (one line, exit status 2).

Missing packages are simulated in a subprocess by an import hook that refuses them (a
``sys.meta_path`` finder raising ``ModuleNotFoundError``), never by uninstalling.
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from cspace_ompl import _optional
from cspace_ompl._optional import EXTRAS, install_line, require
from cspace_ompl.errors import CspaceError, MissingDependencyError

ROOT = Path(__file__).resolve().parents[1]

#: Every optional top-level module (all of them hidden in the "core only" runs).
OPTIONAL = sorted({*EXTRAS, "hypothesis", "cmeel", "example_robot_data"})

_HIDE = textwrap.dedent(
    """
    import importlib.abc, sys
    HIDDEN = set({hidden!r})
    class Hide(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.partition(".")[0] in HIDDEN:
                raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
            return None
    sys.meta_path.insert(0, Hide())
    """
)


def _run_hidden(hidden, body: str, cwd=ROOT, timeout=240) -> subprocess.CompletedProcess:
    code = _HIDE.format(hidden=sorted(hidden)) + textwrap.dedent(body)
    return subprocess.run(
        [sys.executable, "-c", code],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**__import__("os").environ, "MPLBACKEND": "Agg"},
    )


def test_the_core_runs_the_main_example_and_commands_without_any_extra(tmp_path):
    proc = _run_hidden(
        OPTIONAL,
        f"""
        import contextlib, io, json, runpy, sys
        out = {{}}
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            runpy.run_path("examples/torus_seam.py", run_name="__main__")
        out["example"] = buf.getvalue()
        from cspace_ompl.cli import main
        for name, argv in [
            ("info", ["info", "robots/planar_2r.urdf", "--json"]),
            ("plan", ["plan", "examples/scenes/arm_table.yaml", "--json"]),
            ("validate", ["validate", "examples/scenes/arm_table.yaml",
                          "--path", "examples/trajectory/arm_table.path.json", "--json"]),
            ("cobs", ["cobs", "--obstacle=1.2,0.4,0.3", "--resolution", "32",
                      "--npy", {str(tmp_path / "grid.npy")!r}]),
        ]:
            buf, err = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
                rc = main(argv)
            out[name] = [rc, buf.getvalue(), err.getvalue()]
        hidden_loaded = sorted(m for m in HIDDEN if m in sys.modules)
        print(json.dumps({{"out": out, "hidden_loaded": hidden_loaded}}))
        """,
    )
    assert proc.returncode == 0, proc.stderr
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    out = res["out"]
    example = out.pop("example")
    assert re.search(r"wrapped: solved=True\s+length=0\.2000", example), example
    assert re.search(r"naive: solved=True\s+length=6\.0832", example), example
    for name, (rc, _stdout, stderr) in out.items():
        assert rc == 0, (name, stderr)
    assert json.loads(out["info"][1])["dof"] == 2
    rows = [json.loads(line) for line in out["plan"][1].splitlines()]
    assert rows and all(r["solved"] for r in rows)
    assert json.loads(out["validate"][1])["valid"] is True
    assert (tmp_path / "grid.npy").stat().st_size > 32 * 32
    assert res["hidden_loaded"] == []


_L = "robots/se2_lbody_polygon.json"  # an L: not convex
_SWEEP = ["examples/compare/2r_elbow_fold.yaml", "--planners", "RRTConnect", "--runs", "1"]
_PATH = ["--path", "examples/trajectory/arm_table.path.json"]

#: (command line, extra whose install line it must name) with every optional module hidden.
CLI_CASES = [
    (["cobs", "--obstacle=1.2,0.4,0.3", "--png", "{tmp}/c.png"], "viz"),
    (["minkowski", _L, _L], "geometry"),
    (["minkowski", "{tmp}/square.json", "{tmp}/square.json", "--png", "{tmp}/m.png"], "viz"),
    (["slices", _L, "{tmp}/square.json", "--png", "{tmp}/s.png"], "viz"),
    (["compare", *_SWEEP, "--time", "0.2", "--out", "{tmp}/cmp"], "viz"),
    (["compare", *_SWEEP, "--time", "0.2", "--dask", "tcp://127.0.0.1:9"], "dask"),
    (["plan", "examples/scenes/arm_table.yaml", "--trajectory"], "traj"),
    (["cartesian", "tests/data/scenes/arm7_cartesian.yaml", "--trajectory"], "traj"),
    (["retime", "examples/scenes/arm_table.yaml", *_PATH], "traj"),
    (["view", "examples/scenes/arm_table.yaml"], "view"),
    (["explore", "2r"], "view"),
]


def _cli_cases_script(cases, tmp_path) -> str:
    return f"""
        import contextlib, io, json
        from cspace_ompl.cli import main
        rows = []
        for argv in {[[a.format(tmp=tmp_path) for a in argv] for argv, _ in cases]!r}:
            err = io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                rc = main(argv)
            rows.append([rc, err.getvalue()])
        print(json.dumps(rows))
        """


def _check_rows(cases, proc):
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout.strip().splitlines()[-1])
    for (argv, extra), (rc, err) in zip(cases, rows):
        lines = err.splitlines()
        assert rc == 2 and len(lines) == 1, (argv, rc, err)
        # the fix, at the end: pip install -e ".[extra]" from the clone (or the package form)
        assert re.search(rf'\(fix: pip install (-e )?"[^"]*\[{extra}\]"\)$', lines[0]), (argv, err)
        assert "needs '" in lines[0] and "which is not installed" in lines[0], lines[0]


def test_each_command_names_the_install_line_of_its_missing_extra(tmp_path):
    (tmp_path / "square.json").write_text('{"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]]}')
    proc = _run_hidden(OPTIONAL, _cli_cases_script(CLI_CASES, tmp_path))
    _check_rows(CLI_CASES, proc)
    assert not list(tmp_path.glob("*.png")) and not (tmp_path / "cmp").exists()  # refused first


def test_screenshot_without_playwright_names_the_view_extra(tmp_path):
    cases = [(["view", "examples/scenes/arm_table.yaml", "--screenshot", "{tmp}/v.png"], "view")]
    proc = _run_hidden(["playwright"], _cli_cases_script(cases, tmp_path))
    _check_rows(cases, proc)


def test_the_python_api_raises_missing_dependency_errors():
    proc = _run_hidden(
        OPTIONAL,
        """
        import json
        import numpy as np
        from cspace_ompl.errors import MissingDependencyError
        from cspace_ompl.scene import load_scene
        out = {}
        def attempt(name, fn):
            try:
                fn()
            except MissingDependencyError as exc:
                out[name] = [str(exc), isinstance(exc, ImportError)]
        scene = load_scene("examples/scenes/arm_table.yaml")
        res = scene.plan(0)
        attempt("trajectory", lambda: res.trajectory(limits=scene.planner.trajectory))
        from cspace_ompl.geometry2d import figures
        from cspace_ompl.geometry2d._minkowski import minkowski_sum
        sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
        attempt("figure", lambda: figures.figure_minkowski(sq, sq, minkowski_sum(sq, sq)))
        from cspace_ompl.bench.report import figure_boxplots
        attempt("boxplots", lambda: figure_boxplots([], "length", ylabel="m", title="t",
                                                    solved_only=True))
        from cspace_ompl.planning._trajectory_io import figure_formats
        attempt("formats", figure_formats)
        print(json.dumps(out))
        """,
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert sorted(out) == ["boxplots", "figure", "formats", "trajectory"]
    assert "'toppra'" in out["trajectory"][0] and '[traj]"' in out["trajectory"][0]
    for name in ("figure", "boxplots", "formats"):
        assert "'matplotlib'" in out[name][0] and '[viz]"' in out[name][0], out[name]
    assert all(is_import_error for _, is_import_error in out.values())


# -- the helper itself -----------------------------------------------------------------------


def test_require_returns_the_module_and_reads_the_extra_from_the_table():
    import json as json_module

    assert require("json", feature="x", extra="viz") is json_module
    with pytest.raises(MissingDependencyError) as info:
        require("matplotlib_not_a_module", feature="drawing", extra="viz")
    err = info.value
    assert isinstance(err, CspaceError) and isinstance(err, ImportError)
    assert err.message == "drawing needs 'matplotlib_not_a_module', which is not installed"
    assert err.hint == install_line("viz")
    with pytest.raises(ValueError):  # our bug: a module without a known extra
        require("not_a_module_either", feature="x")


def test_require_tells_an_old_release_from_a_missing_package():
    with pytest.raises(MissingDependencyError, match=r"needs a newer 'json' .*'json\.nope'"):
        require("json.nope", feature="x", extra="view")
    with pytest.raises(MissingDependencyError) as info:
        require("json.nope", feature="x", extra="view")
    assert info.value.hint.startswith("pip install -U")


def test_require_reports_a_package_that_fails_to_import(tmp_path, monkeypatch):
    pkg = tmp_path / "brokenpkg_h27"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("import a_dependency_that_is_missing_h27\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(MissingDependencyError) as info:
        require("brokenpkg_h27", feature="x", extra="view")
    assert "installed but cannot be imported" in info.value.message
    assert "a_dependency_that_is_missing_h27" in info.value.message


def test_install_line_follows_the_installation(tmp_path, monkeypatch):
    monkeypatch.setattr(_optional, "_editable_root", lambda: ROOT)
    monkeypatch.chdir(ROOT)
    assert install_line("viz") == 'pip install -e ".[viz]"'
    monkeypatch.chdir(tmp_path)
    assert install_line("view") == f'pip install -e "{ROOT}[view]"'
    assert install_line("view", upgrade=True) == f'pip install -U -e "{ROOT}[view]"'
    monkeypatch.setattr(_optional, "_editable_root", lambda: None)
    assert install_line("dask") == 'pip install "cspace_ompl[dask]"'


def _pyproject() -> dict:
    tomllib = pytest.importorskip("tomllib")
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def _names(requirements) -> set[str]:
    return {re.split(r"[\s<>=!~;\[]", r, maxsplit=1)[0].lower() for r in requirements}


def test_the_extras_hold_what_the_table_says_and_the_core_holds_none():
    project = _pyproject()
    extras = project["optional-dependencies"]
    core = _names(project["dependencies"])
    for module, (extra, dist) in EXTRAS.items():
        assert extra in extras, (module, extra)
        in_extra = _names(extras[extra]) | {
            "distributed" for r in extras[extra] if "distributed" in r
        }  # dask[distributed]
        assert dist.lower() in in_extra, (module, extra, extras[extra])
        assert dist.lower() not in core, f"{dist} is an extra's, not a core dependency"
    # the test line installs what every feature needs, so no test skips for a missing extra
    test = _names(extras["test"]) | {"distributed"}
    for extra in ("viz", "geometry", "dask", "traj", "view", "bench"):
        assert _names(extras[extra]) <= test, extra


#: Third-party modules the library imports freely, and the core dependency that installs
#: each (trimesh comes with yourdfpy, which requires it).
CORE_MODULES = {
    "ompl": "ompl",
    "fcl": "python-fcl",
    "numpy": "numpy",
    "scipy": "scipy",
    "yourdfpy": "yourdfpy",
    "trimesh": "yourdfpy",
    "lxml": "lxml",
    "yaml": "pyyaml",
    "numba": "numba",
}


def test_the_library_imports_only_core_and_optional_packages():
    """A new third-party import in cspace_ompl is either a core dependency or an extra's
    (listed in ``_optional.EXTRAS``, and then imported through ``require``)."""
    core = _names(_pyproject()["dependencies"])
    assert set(CORE_MODULES.values()) <= core
    found = {}
    for path in sorted((ROOT / "cspace_ompl").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods = [node.module]
            else:
                continue
            for m in mods:
                top = m.partition(".")[0]
                if top not in sys.stdlib_module_names and top != "cspace_ompl":
                    found.setdefault(top, f"{path.relative_to(ROOT)}:{node.lineno}")
    unknown = {m: where for m, where in found.items() if m not in CORE_MODULES and m not in EXTRAS}
    assert not unknown, f"declare these in pyproject.toml and _optional.EXTRAS: {unknown}"


def test_every_lazy_import_of_an_optional_package_goes_through_require():
    """Statically: an import of an optional package sits in a function that first calls
    ``require`` (or ``_new_figure``, which does), is decorated with ``@requires``, or
    draws into an ``ax`` or ``fig`` its caller made; or under ``if TYPE_CHECKING``."""
    bad = []
    for path in sorted((ROOT / "cspace_ompl").rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        bad += [f"{path.relative_to(ROOT)}:{line} {what}" for line, what in _unguarded(tree)]
    assert not bad, bad


def _unguarded(tree) -> list[tuple[int, str]]:
    out = []

    def guarded(fn, line: int) -> bool:
        if fn is None:
            return False
        if any(ast.unparse(d).startswith("requires(") for d in fn.decorator_list):
            return True
        if {"ax", "fig"} & {a.arg for a in fn.args.args}:  # drawing into the caller's figure
            return True
        return any(
            isinstance(n, ast.Call)
            and getattr(n.func, "id", getattr(n.func, "attr", None)) in ("require", "_new_figure")
            and n.lineno < line
            for n in ast.walk(fn)
        )

    def visit(node, fn, type_checking: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                visit(child, fn, True)
                continue
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                visit(child, child, type_checking)
                continue
            if isinstance(child, (ast.Import, ast.ImportFrom)) and not type_checking:
                if isinstance(child, ast.Import):
                    mods = [a.name for a in child.names]
                else:
                    mods = [child.module] if child.level == 0 and child.module else []
                for m in mods:
                    if m.partition(".")[0] in EXTRAS and not guarded(fn, child.lineno):
                        out.append(
                            (child.lineno, f"import {m} in {getattr(fn, 'name', '<module>')}")
                        )
            visit(child, fn, type_checking)

    visit(tree, None, False)
    return out


def test_the_static_check_finds_an_unguarded_import():
    tree = ast.parse(
        "def f():\n    import matplotlib\n"
        "def g():\n    require('toppra', feature='x')\n    import toppra\n"
    )
    assert _unguarded(tree) == [(2, "import matplotlib in f")]
