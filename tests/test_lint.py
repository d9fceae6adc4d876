"""The lint and typing ratchet (issue 28): ruff clean, mypy clean off its known list.

The checks live in ``tools/lint_known.py`` (``.ci/run`` and the pre-commit hooks run
the same functions). Its known lists may only shrink: a listed file or module that
became clean fails here until it leaves the list (``python tools/lint_known.py
--update`` rewrites them), and anything off the lists must be clean.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _tool(name: str):
    spec = importlib.util.spec_from_file_location(name, REPO / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


lint = _tool("lint_known")


def test_ruff_check_and_format_are_clean():
    ok, out = lint.ruff_check()
    assert ok, out


def test_ruff_known_list_is_exactly_what_ruff_finds():
    new, gone = lint.ruff_known_diff()
    assert new == {}, f"C901/SLF001 findings in files off the known list: {new}"
    assert gone == {}, f"clean now, remove from pyproject's ruff-known table: {gone}"


def test_ruff_known_list_holds_library_and_test_files_only():
    """The kernels' exemption is permanent and stated; nothing else hides there."""
    known = lint.ruff_known()
    permanent = lint._ruff_config()["lint"]["per-file-ignores"]
    assert all(not set(codes) & set(permanent.get(f, [])) for f, codes in known.items())
    assert all(set(codes) <= set(lint.RATCHET_CODES) for codes in known.values())
    slf_exempt = {f for f, codes in permanent.items() if "SLF001" in codes}
    assert slf_exempt == {"benchmarks/*", "tests/*", "cspace_ompl/collision/_kernels.py"}


@pytest.mark.slow
def test_mypy_known_list_is_exactly_the_failing_modules():
    new, clean = lint.mypy_known_diff()
    assert new == {}, f"mypy errors in modules off tools/mypy_known_failures.txt: {new}"
    assert clean == [], f"mypy is clean on these now, remove them from the list: {clean}"


def test_mypy_known_list_is_under_half_the_modules():
    """Target of issue 28: mypy clean on at least half of the package's modules."""
    modules = [
        lint.module_of(p.relative_to(REPO).as_posix()) for p in REPO.glob("cspace_ompl/**/*.py")
    ]
    known = lint.mypy_known()
    assert set(known) <= set(modules), sorted(set(known) - set(modules))
    assert len(known) <= len(modules) / 2, (len(known), len(modules))


def test_the_guards_can_fail(tmp_path):
    """An unlisted failing module, a listed clean one, and ruff's two ratchet rules."""
    listed = lint.mypy_known()
    new, clean = lint.mypy_known_diff({"cspace_ompl.not_listed": 2, **dict.fromkeys(listed[1:], 1)})
    assert new == {"cspace_ompl.not_listed": 2}
    assert clean == [listed[0]]

    branches = "\n".join(f"    if x == {i}:\n        x += {i}" for i in range(20))
    (tmp_path / "bad.py").write_text(f"def f(x, other):\n{branches}\n    return other._secret\n")
    assert lint.ruff_measured(tmp_path) == {"bad.py": ["C901", "SLF001"]}


def test_ci_and_pre_commit_run_the_ratchet():
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    hooks = (REPO / ".pre-commit-config.yaml").read_text(encoding="utf-8")
    for text in (ci, hooks):
        assert "tools/lint_known.py" in text
    assert "ruff check ." in ci and "ruff format --check ." in ci
    assert "tests/test_duplicates.py" in hooks
