"""The lint and typing ratchet: ruff and mypy, with known lists that may only shrink.

``python tools/lint_known.py`` runs the checks CI runs (``.ci/run``, the pre-commit
hooks and ``tests/test_lint.py`` call the same functions):

* ``ruff check .`` and ``ruff format --check .`` with the config of
  ``pyproject.toml``;
* the ruff known list: the ``[tool.ruff.lint.extend-per-file-ignores]`` table of
  ``pyproject.toml``, between the ``ruff-known`` markers, names the files that still
  break ``C901`` (complexity over 15) or ``SLF001`` (a private attribute read across
  classes). It must equal what ruff finds without it: a file that becomes clean
  must leave the table, and a file that is not on it must be clean (ruff itself
  fails then). The permanent exemptions (the kernels, tests and benchmarks) sit in
  ``per-file-ignores`` instead, each with its reason;
* the mypy known list, ``tools/mypy_known_failures.txt``: the modules mypy still
  reports errors in (``[tool.mypy]`` of ``pyproject.toml``). A module off the list
  must be clean, and a listed module that became clean must leave the list.

``--update`` rewrites both known lists from what the tools report now (after a merge,
say); review the diff: the lists should only shrink. ``--only ruff`` or
``--only mypy`` runs one half.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

REPO = Path(__file__).resolve().parents[1]
PYPROJECT = REPO / "pyproject.toml"
MYPY_KNOWN = REPO / "tools" / "mypy_known_failures.txt"
RATCHET_CODES = ("C901", "SLF001")
BEGIN = "# ruff-known: begin"
END = "# ruff-known: end"
_TABLE = "[tool.ruff.lint.extend-per-file-ignores]"


def _run(cmd: list[str], cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False)


# ---------------------------------------------------------------- ruff


def ruff_check() -> tuple[bool, str]:
    """``ruff check .`` and ``ruff format --check .``: (passed, their output)."""
    out = []
    ok = True
    for cmd in (["check", "."], ["format", "--check", "."]):
        res = _run([sys.executable, "-m", "ruff", *cmd])
        ok &= res.returncode == 0
        out.append(f"$ ruff {' '.join(cmd)}\n{res.stdout}{res.stderr}".rstrip())
    return ok, "\n".join(out)


def _ruff_config() -> dict:
    return tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))["tool"]["ruff"]


def ruff_measured(root: Path = REPO) -> dict[str, list[str]]:
    """File -> the ratchet codes it breaks, with the permanent exemptions only.

    ruff runs ``--isolated`` (no config file), given the permanent
    ``per-file-ignores`` and the complexity limit of ``pyproject.toml``, so the
    known table cannot hide anything from the count.
    """
    lint = _ruff_config()["lint"]
    permanent = ", ".join(
        f"{json.dumps(k)} = {json.dumps(v)}" for k, v in lint.get("per-file-ignores", {}).items()
    )
    cmd = [sys.executable, "-m", "ruff", "check", "--isolated", "--no-cache"]
    cmd += ["--output-format", "json", "--select", ",".join(RATCHET_CODES)]
    cmd += ["--config", f"lint.per-file-ignores = {{ {permanent} }}"]
    cmd += ["--config", f"lint.mccabe.max-complexity = {lint['mccabe']['max-complexity']}"]
    cmd += ["--extend-exclude", ",".join(_ruff_config().get("extend-exclude", [])) or "*.md", "."]
    res = _run(cmd, cwd=root)
    if res.returncode not in (0, 1):
        raise RuntimeError(f"ruff failed (exit {res.returncode}): {res.stderr[-2000:]}")
    found: dict[str, set[str]] = {}
    for item in json.loads(res.stdout or "[]"):
        path = Path(item["filename"]).resolve().relative_to(root.resolve()).as_posix()
        found.setdefault(path, set()).add(item["code"])
    return {f: sorted(c) for f, c in sorted(found.items())}


def ruff_known() -> dict[str, list[str]]:
    """The known table of ``pyproject.toml`` (between the markers)."""
    table = _ruff_config()["lint"].get("extend-per-file-ignores", {})
    return {f: sorted(c) for f, c in table.items()}


def render_ruff_known(known: dict[str, list[str]]) -> str:
    lines = [
        f"{BEGIN} (python tools/lint_known.py --update writes this table)",
        "# Files not yet fixed: this list may only shrink (tests/test_lint.py).",
        _TABLE,
    ]
    lines += [f"{json.dumps(f)} = {json.dumps(codes)}" for f, codes in known.items()]
    lines.append(END)
    return "\n".join(lines)


def update_ruff_known() -> dict[str, list[str]]:
    text = PYPROJECT.read_text(encoding="utf-8")
    measured = ruff_measured()
    a, b = text.index(BEGIN), text.index(END) + len(END)
    PYPROJECT.write_text(text[:a] + render_ruff_known(measured) + text[b:], encoding="utf-8")
    return measured


def ruff_known_diff() -> tuple[dict, dict]:
    """(findings off the list, listed entries that are clean now)."""
    measured, known = ruff_measured(), ruff_known()
    new = {f: [c for c in cs if c not in known.get(f, [])] for f, cs in measured.items()}
    gone = {f: [c for c in cs if c not in measured.get(f, [])] for f, cs in known.items()}
    return {f: c for f, c in new.items() if c}, {f: c for f, c in gone.items() if c}


# ---------------------------------------------------------------- mypy


def module_of(path: str) -> str:
    parts = list(Path(path).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def mypy_failing() -> dict[str, int]:
    """Module -> number of mypy errors, over the package (``[tool.mypy]`` config)."""
    cmd = [sys.executable, "-m", "mypy", "--no-error-summary", "--hide-error-context"]
    res = _run([*cmd, "--no-pretty", "--no-color-output"])
    if res.returncode not in (0, 1):
        raise RuntimeError(f"mypy failed to run (exit {res.returncode}): {res.stderr[-2000:]}")
    out: dict[str, int] = {}
    for line in res.stdout.splitlines():
        m = re.match(r"^(\S+\.py):\d+(?::\d+)?: error:", line)
        if m:
            mod = module_of(m.group(1))
            out[mod] = out.get(mod, 0) + 1
    return dict(sorted(out.items()))


def mypy_known() -> list[str]:
    lines = MYPY_KNOWN.read_text(encoding="utf-8").splitlines()
    return [s.strip() for s in lines if s.strip() and not s.startswith("#")]


def write_mypy_known(failing: dict[str, int]) -> None:
    head = [
        "# Modules mypy still reports errors in ([tool.mypy] of pyproject.toml).",
        "# This list may only shrink: a module off it must be clean, and a listed module",
        "# that becomes clean must leave it (tests/test_lint.py, .ci/run).",
        "# Regenerate with: python tools/lint_known.py --update",
    ]
    MYPY_KNOWN.write_text("\n".join([*head, *failing]) + "\n", encoding="utf-8")


def mypy_known_diff(failing: dict[str, int] | None = None) -> tuple[dict[str, int], list[str]]:
    """(failing modules off the list with their error counts, listed modules now clean)."""
    failing = mypy_failing() if failing is None else failing
    known = set(mypy_known())
    return {m: n for m, n in failing.items() if m not in known}, sorted(known - set(failing))


# ---------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--update", action="store_true", help="rewrite the known lists")
    ap.add_argument("--only", choices=("ruff", "mypy"), help="run one half")
    args = ap.parse_args(argv)
    rc = 0
    if args.only in (None, "ruff"):
        if args.update:
            known = update_ruff_known()
            print(f"lint: ruff known list rewritten ({len(known)} files)")
        new, gone = ruff_known_diff()
        if new or gone:
            rc = 1
            for f, c in new.items():
                print(f"lint: {f} breaks {', '.join(c)} and is not on the ruff known list")
            for f, c in gone.items():
                print(f"lint: {f} is clean of {', '.join(c)} now: remove it from the known list")
        ok, out = ruff_check()
        if not ok:
            rc = 1
            print(out)
        print(f"lint: ruff {'clean' if ok and not (new or gone) else 'FAILED'}")
    if args.only in (None, "mypy"):
        failing = mypy_failing()
        if args.update:
            write_mypy_known(failing)
            print(f"lint: mypy known list rewritten ({len(failing)} modules)")
        new_m, clean = mypy_known_diff(failing)
        for m, n in new_m.items():
            print(f"lint: mypy reports {n} errors in {m}, which is not on the known list")
        for m in clean:
            print(f"lint: mypy is clean on {m} now: remove it from {MYPY_KNOWN.name}")
        if new_m or clean:
            rc = 1
        print(
            f"lint: mypy {'FAILED' if new_m or clean else 'ok'} "
            f"({len(failing)} modules with errors, {sum(failing.values())} errors)"
        )
    return rc


if __name__ == "__main__":
    sys.exit(main())
