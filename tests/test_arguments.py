"""Argument lists stay short: no function takes more than 7 parameters positionally.

Read with ``ast`` over the package, the benchmarks, the examples and the tests. A
function with more parameters than that takes the rest keyword-only (a ``*`` after
the leading natural positional ones) or an options object. Compiled kernels are
exempt: numba entry points take positional arrays (decorated ``njit``/``jit``...).
``self`` and ``cls`` do not count. Known exceptions are listed with the reason; the
list may only shrink.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DIRS = ("cspace_ompl", "benchmarks", "examples", "tests")
MAX_POSITIONAL = 7
KERNEL_DECORATORS = {"njit", "jit", "vectorize", "guvectorize", "cfunc", "stencil"}

#: ``path:function`` -> why it keeps more positional parameters, and the way out.
KNOWN: dict[str, str] = {}


def _is_kernel(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    for d in fn.decorator_list:
        node = d.func if isinstance(d, ast.Call) else d
        name = node.attr if isinstance(node, ast.Attribute) else getattr(node, "id", "")
        if name in KERNEL_DECORATORS:
            return True
    return False


def positional_count(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Parameters that can be passed positionally, without ``self``/``cls``."""
    args = fn.args.posonlyargs + fn.args.args
    skip = 1 if args and args[0].arg in ("self", "cls") else 0
    return len(args) - skip


def long_positional(root: Path = ROOT, dirs=DIRS) -> dict[str, int]:
    """``path:function`` -> positional parameters, for non-kernel functions over the cap."""
    out = {}
    for d in dirs:
        for f in sorted((root / d).rglob("*.py")):
            tree = ast.parse(f.read_text(encoding="utf-8"))
            for node in ast.walk(tree):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    n = positional_count(node)
                    if n > MAX_POSITIONAL and not _is_kernel(node):
                        out[f"{f.relative_to(root).as_posix()}:{node.name}"] = n
    return out


def test_no_long_positional_argument_lists():
    found = long_positional()
    new = {k: v for k, v in found.items() if k not in KNOWN}
    assert new == {}, f"take these keyword-only (a '*' after the natural positionals): {new}"
    assert set(KNOWN) <= set(found), f"fixed, drop from KNOWN: {set(KNOWN) - set(found)}"


def test_the_scan_counts_what_it_forbids(tmp_path):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "m.py").write_text(
        "from numba import njit\n"
        "def long(a, b, c, d, e, f, g, h): ...\n"
        "def fine(a, b, c, d, e, f, g, *, h, i): ...\n"
        "class C:\n"
        "    def meth(self, a, b, c, d, e, f, g): ...\n"  # self does not count
        "    def over(self, a, b, c, d, e, f, g, h, /): ...\n"
        "@njit(cache=True)\n"
        "def kernel(a, b, c, d, e, f, g, h, i): ...\n",
        encoding="utf-8",
    )
    assert long_positional(tmp_path, ("pkg",)) == {"pkg/m.py:long": 8, "pkg/m.py:over": 8}
