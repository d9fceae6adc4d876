"""Measure the Targets of issue 28 ("Architecture II") on the package.

Run ``python tools/arch_metrics.py`` from the repository root (``--no-mypy`` skips
the slowest measure, ``--details`` lists every finding). Each Target is printed
with its rule; the rules are below, and ``tests/test_lint.py`` and
``tests/test_duplicates.py`` import this module so the tests and the report
count the same things.

Rules
-----
kernel
    A function decorated with numba's ``njit``/``jit``/``intrinsic`` (or nested in
    one). A *kernel module* is a module that imports ``njit`` from numba at module
    level (``collision/_kernels.py``, ``ik/_kernel.py``, ``planning/_rrtc_kernels.py``):
    ruff's C901 exemption is per file, so the lint config exempts kernel modules.
private attribute reads across classes
    ruff's ``SLF001`` (``x._name`` where ``x`` is not ``self``/``cls``/``super()``;
    dunders excluded), counted in ``collision/`` and package-wide.
long files
    ``.py`` files of the package over 800 lines. Generated data (a module whose
    first line says "generated") is left out; there is none today.
long functions
    ``def`` line to last line (``ast`` ``end_lineno``), decorators excluded, nested
    functions counted on their own as well; over 80 and over 120 lines, with and
    without kernels.
kind-dispatch sites (outside ``spaces/`` and ``topology/``)
    an ``isinstance``/``issubclass`` whose class argument names a component class
    (``*Component`` of ``spaces._components``, or a short deprecated name); a dict
    literal keyed by such classes; a comparison (``==``, ``!=``, ``in``, ``not in``)
    of anything with a URDF joint-type string literal ("revolute", "continuous",
    "prismatic", "planar", "floating", "fixed") or a tuple/set/list of them. One
    site per ``ast`` node.
identical duplicate pairs
    lines normalised (stripped; blank lines, comment-only lines, docstrings,
    import statements, ``def`` signatures and ``__all__`` dropped, as pylint's
    R0801 does by default); every maximal run of >= 6 consecutive normalised lines that occurs
    twice (in one file or two) is one pair. Runs made only of lines of closing
    brackets are ignored.
mypy-clean share
    ``mypy cspace_ompl`` with the ``[tool.mypy]`` config of ``pyproject.toml``; a
    module is clean when mypy reports no error in its file.
C901 > 15
    ``ruff check --select C901`` with ``max-complexity = 15``, split by kernel module.
privacy (item 5; ``tests/test_layering.py`` checks it)
    a *unit* is a top-level subpackage, or a base module at the root (each its
    own). Every ``import``/``from ... import`` (lazy ones included) of a module of
    another unit is a cross import of one name. *Private*: the name starts with
    ``_`` (dunders aside), or it is a private module of a subpackage taken as an
    object. *Past an __init__*: the name comes from a private module of another
    subpackage (``from ..robot._model import ...``); that is *against the rule*
    when the package exports the name (its ``__init__``'s ``__all__``) or the
    module's ``__all__`` does not list it. Public modules (``bench.compare``) and
    base modules do not count. Before this rule (commit 8d7dafa): 31 private,
    218 names in 170 statements past an ``__init__``, 138 against the rule.
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import re
import subprocess
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PKG = REPO / "cspace_ompl"

KERNEL_DECORATORS = {"njit", "jit", "intrinsic", "generated_jit", "vectorize"}
JOINT_TYPES = {"revolute", "continuous", "prismatic", "planar", "floating", "fixed"}
COMPONENT_SHORT = {"Circle", "Interval", "Box", "SE2", "SE3", "SO3"}
DISPATCH_FREE = ("spaces", "topology")  # where kind dispatch belongs
MIN_RUN = 6


def py_files(root: Path = PKG) -> list[Path]:
    return sorted(p for p in root.rglob("*.py") if ".venv" not in p.parts)


def rel(path: Path) -> str:
    path = path.resolve()
    return path.relative_to(REPO).as_posix() if path.is_relative_to(REPO) else path.as_posix()


def _parse(path: Path) -> ast.Module:
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


# ---------------------------------------------------------------- kernels


def _decorator_name(node: ast.expr) -> str:
    if isinstance(node, ast.Call):
        node = node.func
    if isinstance(node, ast.Attribute):
        return node.attr
    if isinstance(node, ast.Name):
        return node.id
    return ""


def is_kernel_module(path: Path) -> bool:
    """A module that imports ``njit`` from numba at module level."""
    for node in _parse(path).body:
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("numba"):
            if any(a.name == "njit" for a in node.names):
                return True
    return False


def kernel_modules(root: Path = PKG) -> list[str]:
    return [rel(p) for p in py_files(root) if is_kernel_module(p)]


@dataclass(frozen=True)
class Function:
    path: str
    name: str
    line: int
    length: int
    kernel: bool


def functions(root: Path = PKG) -> list[Function]:
    """Every function of the package with its length in lines (``def`` to its end)."""
    out: list[Function] = []

    def visit(node: ast.AST, path: str, in_kernel: bool) -> None:
        for child in ast.iter_child_nodes(node):
            kernel = in_kernel
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                kernel = in_kernel or any(
                    _decorator_name(d) in KERNEL_DECORATORS for d in child.decorator_list
                )
                length = child.end_lineno - child.lineno + 1
                out.append(Function(path, child.name, child.lineno, length, kernel))
            visit(child, path, kernel)

    for p in py_files(root):
        visit(_parse(p), rel(p), False)
    return out


# ---------------------------------------------------------------- files


def long_files(root: Path = PKG, limit: int = 800) -> list[tuple[str, int]]:
    out = []
    for p in py_files(root):
        lines = p.read_text(encoding="utf-8").splitlines()
        if lines and "generated" in lines[0].lower():
            continue
        if len(lines) > limit:
            out.append((rel(p), len(lines)))
    return sorted(out, key=lambda t: -t[1])


# ---------------------------------------------------------------- kind dispatch


def _component_names(root: Path = PKG) -> set[str]:
    names = set(COMPONENT_SHORT)
    comp = root / "spaces" / "_components.py"
    if comp.exists():
        for node in _parse(comp).body:
            if isinstance(node, ast.ClassDef) and node.name.endswith("Component"):
                names.add(node.name)
    return names


def _names_in(node: ast.expr) -> set[str]:
    if isinstance(node, ast.Tuple | ast.List | ast.Set):
        return set().union(*(_names_in(e) for e in node.elts)) if node.elts else set()
    if isinstance(node, ast.Attribute):
        return {node.attr}
    if isinstance(node, ast.Name):
        return {node.id}
    return set()


def _joint_literals(node: ast.expr) -> bool:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value in JOINT_TYPES
    if isinstance(node, ast.Tuple | ast.List | ast.Set | ast.Dict):
        elts = node.keys if isinstance(node, ast.Dict) else node.elts
        return any(e is not None and _joint_literals(e) for e in elts)
    return False


def kind_dispatch_sites(root: Path = PKG) -> list[tuple[str, int, str]]:
    """(file, line, what) of every kind-dispatch site outside spaces/ and topology/."""
    components = _component_names(root)
    out = []
    for p in py_files(root):
        parts = p.relative_to(root).parts
        if parts[0] in DISPATCH_FREE:
            continue
        for node in ast.walk(_parse(p)):
            what = None
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id in ("isinstance", "issubclass")
                and len(node.args) == 2
                and _names_in(node.args[1]) & components
            ):
                what = f"{node.func.id}(..., {sorted(_names_in(node.args[1]) & components)})"
            elif isinstance(node, ast.Dict) and any(
                k is not None and _names_in(k) & components for k in node.keys
            ):
                what = "table keyed by component classes"
            elif isinstance(node, ast.Compare) and any(
                isinstance(op, ast.Eq | ast.NotEq | ast.In | ast.NotIn) for op in node.ops
            ):
                if any(_joint_literals(e) for e in [node.left, *node.comparators]):
                    what = "joint-type string comparison"
            if what:
                out.append((rel(p), node.lineno, what))
    return sorted(out)


# ---------------------------------------------------------------- duplicates


def _ignored_lines(tree: ast.Module) -> set[int]:
    """Docstrings, imports, signatures and ``__all__`` (pylint R0801's ``ignore-*``)."""
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            lines.update(range(node.lineno, node.end_lineno + 1))
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.body:
            lines.update(range(node.lineno, node.body[0].lineno))
        elif isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
        ):
            lines.update(range(node.lineno, node.end_lineno + 1))
        if (
            isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
            and node.body
        ):
            first = node.body[0]
            if (
                isinstance(first, ast.Expr)
                and isinstance(first.value, ast.Constant)
                and isinstance(first.value.value, str)
            ):
                lines.update(range(first.lineno, first.end_lineno + 1))
    return lines


_CLOSERS = re.compile(r"^[\)\]\}:,]*$")


def normalised_lines(path: Path) -> list[tuple[int, str]]:
    """(line number, stripped text) of the code lines of ``path``."""
    text = path.read_text(encoding="utf-8")
    doc = _ignored_lines(ast.parse(text))
    out = []
    for i, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s.startswith("#") or i in doc:
            continue
        out.append((i, s))
    return out


@dataclass(frozen=True)
class Duplicate:
    a: tuple[str, int, int]  # file, first line, last line
    b: tuple[str, int, int]
    lines: int

    def __str__(self) -> str:
        (fa, a0, a1), (fb, b0, b1) = self.a, self.b
        return f"{self.lines} lines: {fa}:{a0}-{a1} == {fb}:{b0}-{b1}"


def duplicates(root: Path = PKG, min_run: int = MIN_RUN) -> list[Duplicate]:
    """Maximal identical runs of ``min_run`` or more normalised lines, as pairs."""
    files = {rel(p): normalised_lines(p) for p in py_files(root)}
    windows: dict[str, list[tuple[str, int]]] = defaultdict(list)
    for f, lines in files.items():
        for k in range(len(lines) - min_run + 1):
            chunk = [s for _, s in lines[k : k + min_run]]
            if all(_CLOSERS.match(s) for s in chunk):
                continue
            h = hashlib.blake2b("\n".join(chunk).encode(), digest_size=12).hexdigest()
            windows[h].append((f, k))
    # pairs of window starts -> grow each into a maximal run (skip starts inside a run)
    starts = set()
    for occ in windows.values():
        for i in range(len(occ)):
            for j in range(i + 1, len(occ)):
                starts.add((occ[i], occ[j]))
    out = []
    for (fa, ka), (fb, kb) in sorted(starts):
        if ((fa, ka - 1), (fb, kb - 1)) in starts:
            continue  # not the start of its run
        if fa == fb and kb < ka + min_run and ka < kb + min_run:
            continue  # a run overlapping itself (a repeated line)
        n = min_run
        la, lb = files[fa], files[fb]
        while ka + n < len(la) and kb + n < len(lb) and la[ka + n][1] == lb[kb + n][1]:
            if fa == fb and ka + n >= kb:
                break
            n += 1
        out.append(
            Duplicate((fa, la[ka][0], la[ka + n - 1][0]), (fb, lb[kb][0], lb[kb + n - 1][0]), n)
        )
    return out


# ---------------------------------------------------------------- ruff, mypy


def ruff_findings(select: str, paths: list[str], *extra: str) -> list[str]:
    """``path:line:col: CODE message`` lines of ``ruff check`` with only ``select``."""
    cmd = [sys.executable, "-m", "ruff", "check", "--select", select, "--output-format",
           "concise", "--no-cache", "--isolated", *extra, *paths]  # fmt: skip
    res = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, check=False)
    return [ln for ln in res.stdout.splitlines() if re.match(r"^\S+\.py:\d+:\d+: ", ln)]


def slf001(paths: list[str]) -> list[str]:
    return ruff_findings("SLF001", paths)


def c901(paths: list[str], limit: int = 15) -> list[str]:
    return ruff_findings("C901", paths, "--config", f"lint.mccabe.max-complexity={limit}")


def mypy_errors(target: str = "cspace_ompl") -> dict[str, int]:
    """File -> number of mypy errors, with the pyproject's ``[tool.mypy]`` config."""
    cmd = [sys.executable, "-m", "mypy", "--no-error-summary", "--hide-error-context",
           "--no-pretty", target]  # fmt: skip
    res = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, check=False)
    if res.returncode not in (0, 1):
        raise RuntimeError(f"mypy failed to run (exit {res.returncode}): {res.stderr[-2000:]}")
    counts: dict[str, int] = defaultdict(int)
    for ln in res.stdout.splitlines():
        m = re.match(r"^(\S+\.py):\d+(?::\d+)?: error:", ln)
        if m:
            counts[Path(m.group(1)).as_posix()] += 1
    return dict(counts)


def module_name(path: str) -> str:
    parts = list(Path(path).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


# ---------------------------------------------------------------- extras (items 5, 6)


@dataclass(frozen=True)
class CrossImport:
    """One name imported by module ``importer`` from module ``source`` of another unit."""

    path: str  # the importing file
    line: int
    importer: str  # dotted module names
    source: str
    name: str  # "" for ``import cspace_ompl.a._b``

    def __str__(self) -> str:
        what = f"{self.source}.{self.name}" if self.name else self.source
        return f"{self.path}:{self.line} {what}"


def _package_modules(root: Path) -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (file, is a package) for the package at ``root``."""
    out = {}
    for f in py_files(root):
        parts = list(f.relative_to(root.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (f, is_pkg)
    return out


def unit_of(module: str) -> str:
    """A module's unit: its top-level subpackage, or the module itself at the root
    (every base module is a unit of its own; the facade is ``""``)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def module_all(path: Path) -> set[str] | None:
    """The names of a module's literal ``__all__`` (``None`` when it has none)."""
    for node in _parse(path).body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
        ):
            try:
                return set(ast.literal_eval(node.value))
            except ValueError:
                return None
    return None


def cross_imports(root: Path = PKG) -> list[CrossImport]:
    """Every name imported from a module of another unit (lazy imports included)."""
    modules = _package_modules(root)
    top = root.name
    out = []
    for mod, (path, is_pkg) in sorted(modules.items()):
        pkg = mod if is_pkg else mod.rsplit(".", 1)[0]
        for node in ast.walk(_parse(path)):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.split(".")[0] == top and unit_of(a.name) != unit_of(mod):
                        out.append(CrossImport(rel(path), node.lineno, mod, a.name, ""))
                continue
            if not isinstance(node, ast.ImportFrom):
                continue
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != top:
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                source, name = (sub, "") if sub in modules else (target, a.name)
                if unit_of(source) != unit_of(mod):
                    out.append(CrossImport(rel(path), node.lineno, mod, source, name))
    return out


def _is_private(part: str) -> bool:
    return part.startswith("_") and not part.startswith("__")


def private_cross_imports(root: Path = PKG) -> list[CrossImport]:
    """Private names (``_x``, dunders aside) imported across units: a private function,
    class or constant, or a private module of a subpackage taken as an object
    (``from ..planning import _plan``). A base module (``cspace_ompl._limits``) is
    a unit of its own and may be imported; its private names may not."""
    out = []
    for c in cross_imports(root):
        inner = c.source.split(".")[2:]  # below the unit
        if _is_private(c.name) or (not c.name and any(_is_private(p) for p in inner)):
            out.append(c)
    return out


def past_init_imports(root: Path = PKG) -> list[tuple[CrossImport, str]]:
    """Imports that reach past another subpackage's ``__init__`` against the rule.

    A name from a private module of another subpackage (``from ..robot._model
    import RobotModel``) is allowed only when the package does not export it (its
    ``__init__``'s ``__all__``; then it is imported from the package) and the module
    lists it in its own ``__all__`` (a module's ``__all__`` is its documented
    interface to the rest of the library). Public modules (``bench.compare``) and
    base modules are the package's API and are not counted. Private names are
    :func:`private_cross_imports`' and are not counted twice.
    """
    modules = _package_modules(root)
    exports = {m: module_all(p) or set() for m, (p, is_pkg) in modules.items() if is_pkg}
    out = []
    for c in cross_imports(root):
        inner = c.source.split(".")[2:]
        if not c.name or _is_private(c.name) or not any(_is_private(p) for p in inner):
            continue
        package = ".".join(c.source.split(".")[:2])
        if c.name in exports.get(package, set()):
            out.append((c, f"exported by {package}: import it from there"))
        elif c.name not in (module_all(modules[c.source][0]) or set()):
            out.append((c, f"not in {c.source}.__all__"))
    return out


def deep_imports(root: Path = PKG) -> list[CrossImport]:
    """Every name imported from a private module of another subpackage (the count of
    imports that reach past an ``__init__``, allowed ones included)."""
    return [c for c in cross_imports(root) if any(_is_private(p) for p in c.source.split(".")[2:])]


def wide_signatures(root: Path = PKG, limit: int = 7) -> list[tuple[str, int, str, int]]:
    """Non-kernel functions with more than ``limit`` parameters that may be positional."""
    out = []
    kernels = {(f.path, f.line) for f in functions(root) if f.kernel}
    for p in py_files(root):
        for node in ast.walk(_parse(p)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                a = node.args
                params = [*a.posonlyargs, *a.args]
                if params and params[0].arg in ("self", "cls"):
                    params = params[1:]
                if len(params) > limit and (rel(p), node.lineno) not in kernels:
                    out.append((rel(p), node.lineno, node.name, len(params)))
    return sorted(out)


# ---------------------------------------------------------------- report


def report(run_mypy: bool = True, details: bool = False) -> str:
    lines: list[str] = []
    say = lines.append

    def detail(items) -> None:
        if details:
            lines.extend(f"    {x}" for x in items)

    kmods = kernel_modules()
    say(f"kernel modules (import numba's njit): {', '.join(kmods)}")

    coll = slf001(["cspace_ompl/collision"])
    allp = slf001(["cspace_ompl"])
    say("")
    say("T1 private attribute reads across classes (ruff SLF001); target 0 in collision/")
    say(f"  collision/: {len(coll)}    package: {len(allp)}")
    detail(coll if not details else allp)

    lf = long_files()
    say("")
    say("T2 files over 800 lines (package, generated data aside); target 0")
    say(f"  {len(lf)}: " + ", ".join(f"{f} ({n})" for f, n in lf))

    fns = functions()
    say("")
    say("T3 functions over 80 / over 120 lines (def to end); target <= 8 / 0, kernels aside")
    for label, keep in (("kernels aside", False), ("kernels only", True)):
        o80 = [f for f in fns if f.length > 80 and f.kernel == keep]
        o120 = [f for f in fns if f.length > 120 and f.kernel == keep]
        say(f"  {label}: over 80: {len(o80)}    over 120: {len(o120)}")
        o80.sort(key=lambda f: -f.length)
        detail(f"{f.path}:{f.line} {f.name} ({f.length})" for f in o80)

    kd = kind_dispatch_sites()
    say("")
    say("T4 kind-dispatch sites outside spaces/ and topology/; target 0")
    per = defaultdict(int)
    for _, _, what in kd:
        per[what.split("(")[0]] += 1
    say(f"  {len(kd)} in {len({f for f, _, _ in kd})} files (" + ", ".join(
        f"{k}: {v}" for k, v in sorted(per.items())) + ")")  # fmt: skip
    detail(f"{f}:{n} {w}" for f, n, w in kd)

    dups = duplicates()
    say("")
    say(f"T5 identical duplicate pairs (runs >= {MIN_RUN} normalised lines); target <= 1")
    say(f"  {len(dups)} pairs")
    lines.extend(f"    {d}" for d in dups)

    say("")
    say("T6 mypy-clean modules ([tool.mypy] of pyproject.toml); target >= 50%")
    if run_mypy:
        errs = mypy_errors()
        mods = py_files()
        dirty = [p for p in mods if rel(p) in errs]
        share = 100.0 * (len(mods) - len(dirty)) / len(mods)
        say(f"  clean {len(mods) - len(dirty)} of {len(mods)} modules ({share:.0f}%); "
            f"{sum(errs.values())} errors in {len(dirty)} files")  # fmt: skip
        detail(f"{f}: {n}" for f, n in sorted(errs.items(), key=lambda t: -t[1]))
    else:
        say("  (skipped: --no-mypy)")

    cx = c901(["cspace_ompl"])
    inside = [f for f in cx if f.split(":")[0] in kmods]
    say("")
    say("T7 ruff C901 > 15 findings; target 0 outside the kernels")
    say(f"  outside kernels: {len(cx) - len(inside)}    inside kernels: {len(inside)}")
    lines.extend(f"    {f}" for f in cx)

    pci = private_cross_imports()
    deep = deep_imports()
    bad = past_init_imports()
    ws = wide_signatures()
    say("")
    say("item 5: private names imported across units; names from another subpackage's "
        "private module: all / against the rule (exported by the package, or not in "
        "the module's __all__); target 0 and 0")  # fmt: skip
    stmts = len({(c.path, c.line) for c in deep})
    say(f"  private cross imports: {len(pci)}    past an __init__: {len(deep)} names in "
        f"{stmts} statements, against the rule: {len(bad)}")  # fmt: skip
    detail(str(c) for c in pci)
    detail(f"{c}: {why}" for c, why in bad)
    say("")
    say("item 6: non-kernel functions with > 7 positional parameters")
    say(f"  wide positional signatures: {len(ws)}")
    detail(f"{f}:{n} {w} ({k})" for f, n, w, k in ws)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--no-mypy", action="store_true", help="skip mypy (the slow measure)")
    ap.add_argument("--details", action="store_true", help="list every finding")
    args = ap.parse_args(argv)
    print(report(run_mypy=not args.no_mypy, details=args.details))
    return 0


if __name__ == "__main__":
    sys.exit(main())
