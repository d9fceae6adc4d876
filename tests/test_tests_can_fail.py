"""Every test can fail: it asserts, or expects an exception or a warning (issue 28).

The rule, read from each test module with ``ast``: a test function (``test_*`` at
module level, or in a ``Test*`` class) can fail when its body (nested functions
included) holds

* an ``assert`` statement, ``raise AssertionError``, or a call of ``pytest.fail``;
* a call of ``pytest.raises``, ``pytest.warns`` or ``pytest.deprecated_call``;
* a call of an ``assert_*`` function (``np.testing.assert_allclose``,
  ``cspace_ompl.testing.assert_config_equal``...);
* a call of a helper that can fail by this same rule: a function of the test module,
  or one imported from a helper module of ``tests/`` (followed recursively).

A test that only checks that something runs without raising is a smoke test; it says
so with ``@pytest.mark.smoke(reason="...")``, and the reason says why no value can be
checked.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
EXPECTING = {"raises", "warns", "deprecated_call", "fail"}


def _call_name(node: ast.Call) -> tuple[str, str]:
    """(owner, name) of a call: ``pytest.raises(...)`` -> ("pytest", "raises")."""
    f = node.func
    if isinstance(f, ast.Attribute):
        owner = f.value.id if isinstance(f.value, ast.Name) else ""
        return owner, f.attr
    if isinstance(f, ast.Name):
        return "", f.id
    return "", ""


def _direct_checks(fn: ast.AST) -> tuple[bool, set[str]]:
    """(does ``fn`` check something itself, the plain names it calls)."""
    called: set[str] = set()
    for node in ast.walk(fn):
        if isinstance(node, ast.Assert):
            return True, called
        if isinstance(node, ast.Raise) and node.exc is not None:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(exc, ast.Name) and exc.id == "AssertionError":
                return True, called
        if isinstance(node, ast.Call):
            owner, name = _call_name(node)
            if owner == "pytest" and name in EXPECTING:
                return True, called
            if name.startswith("assert"):  # assert_allclose, assertEqual, assert_config_equal
                return True, called
            if not owner:
                called.add(name)
    return False, called


def _functions(tree: ast.Module) -> dict[str, ast.AST]:
    return {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)}


def _helpers(tree: ast.Module, tests_dir: Path) -> dict[str, ast.AST]:
    """The module's own functions and those it imports from helper modules of tests/."""
    out = _functions(tree)
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and not node.level and node.module:
            path = tests_dir / f"{node.module}.py"
            if path.exists():
                theirs = _functions(ast.parse(path.read_text(encoding="utf-8")))
                for a in node.names:
                    if a.name in theirs:
                        out.setdefault(a.asname or a.name, theirs[a.name])
    return out


def _can_fail(fn: ast.AST, helpers: dict[str, ast.AST], seen: set[int]) -> bool:
    if id(fn) in seen:
        return False
    seen.add(id(fn))
    ok, called = _direct_checks(fn)
    return ok or any(_can_fail(helpers[c], helpers, seen) for c in called if c in helpers)


def _smoke_reason(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> str | None:
    for d in fn.decorator_list:
        if isinstance(d, ast.Call) and isinstance(d.func, ast.Attribute) and d.func.attr == "smoke":
            for kw in d.keywords:
                if kw.arg == "reason" and isinstance(kw.value, ast.Constant):
                    return str(kw.value.value)
            return ""
    return None


def _tests(tree: ast.Module):
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.name.startswith(
            "test"
        ):
            yield node.name, node
        elif isinstance(node, ast.ClassDef) and node.name.startswith("Test"):
            for sub in node.body:
                if isinstance(sub, ast.FunctionDef | ast.AsyncFunctionDef) and sub.name.startswith(
                    "test"
                ):
                    yield f"{node.name}.{sub.name}", sub


def vacuous_tests(tests_dir: Path = TESTS) -> list[str]:
    """``file::test`` of every test function that the rule above finds no check in."""
    found = []
    for path in sorted(tests_dir.glob("test_*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        helpers = _helpers(tree, tests_dir)
        for name, fn in _tests(tree):
            reason = _smoke_reason(fn)
            if reason is not None:
                if not reason.strip():
                    found.append(f"{path.name}::{name} (smoke without a reason)")
                continue
            if not _can_fail(fn, helpers, set()):
                found.append(f"{path.name}::{name}")
    return found


def test_every_test_can_fail():
    found = vacuous_tests()
    assert found == [], "tests with no assert, no pytest.raises and no smoke mark:\n" + "\n".join(
        found
    )


def test_the_rule_can_fail(tmp_path):
    (tmp_path / "helper.py").write_text("def check(x):\n    assert x\n")
    (tmp_path / "test_a.py").write_text(
        "import pytest\n"
        "from helper import check\n"
        "def _mine(x):\n    check(x)\n"
        "def test_runs():\n    f = 1 + 1\n"
        "def test_via_helpers():\n    _mine(1)\n"
        "def test_raises():\n    with pytest.raises(ValueError):\n        int('x')\n"
        "def test_numpy():\n    np.testing.assert_allclose(1, 1)\n"
        "@pytest.mark.smoke(reason='draws only')\ndef test_smoke():\n    pass\n"
        "@pytest.mark.smoke()\ndef test_smoke_no_reason():\n    pass\n"
        "class TestK:\n    def test_method(self):\n        print(1)\n"
    )
    assert vacuous_tests(tmp_path) == [
        "test_a.py::test_runs",
        "test_a.py::test_smoke_no_reason (smoke without a reason)",
        "test_a.py::TestK.test_method",
    ]


@pytest.mark.smoke(reason="the marker itself: registered, so --strict-markers accepts it")
def test_the_smoke_marker_is_registered():
    pass
