"""Ahead-of-time builds of the kernels, kept in the model cache.

``import numba`` and its first dispatch (typing registries, the cached code's
loading) cost about a second per process -- most of a ``cspace-ompl plan``
start-up. :func:`build` compiles the entry points of :mod:`._kernels` once
with numba's ahead-of-time compiler (``numba.pycc``) into a plain extension
module; :func:`load` imports it without numba in a few milliseconds.

* **Key.** The module's name and file are keyed by the SHA-256 of the kernel
  sources (``_kernels.py``, ``_codes.py``), the numba and Python versions, the
  platform and the host CPU (the code is built for it): a stale build is never
  found, only left behind.
* **Integrity.** Beside ``<name>.so`` lies ``<name>.sha256``; a file whose hash
  does not match is not loaded (a truncated library could crash the process).
* **Where.** ``<cache dir>/kernels/`` (see :mod:`cspace_ompl._diskcache`); with
  the cache disabled (``CSPACE_OMPL_CACHE_DIR=off``) nothing is built or loaded,
  and numba's JIT runs the same source.
* **When.** ``cspace-ompl perf`` builds it in the foreground; the ``cspace-ompl``
  command line starts one detached, low-priority build in the background when
  it finds none (``CSPACE_OMPL_AOT=off`` disables both). Library use never
  builds on its own; call :func:`build` (or ``python -m
  cspace_ompl.collision._aot``) to do it explicitly. A build takes about 30 s.

The exported signatures are fixed: the fast path always passes C-contiguous
arrays of these dtypes (see :class:`._fast.FastPath`).
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["build", "build_in_background", "load", "module_path"]

_HERE = Path(__file__).resolve().parent
_SOURCES = ("_kernels.py", "_codes.py")

_A1, _A2 = "f8[::1]", "f8[:, ::1]"
_PACK = "f8[::1], i8[::1], b1[::1]"  # F, I (slot table at its head), B
#: name -> (function in _kernels, signature)
SIGNATURES = {
    "check_edge": ("check_edge", f"i8({_A1}, {_A1}, f8, b1, i8, {_PACK}, b1[::1])"),
    "check_state": ("check_state", f"i8({_A1}, {_PACK})"),
    "classify": (
        "classify",
        f"i8({_A2}, b1, {_PACK}, i1[::1], b1[:, :, ::1], b1[:, ::1], f8[:, :, ::1], f8[:, :, ::1])",
    ),
    "clearance_bound": (
        "clearance_bound",
        f"void({_A2}, {_PACK}, f8[::1], f8[:, :, ::1], f8[:, ::1])",
    ),
    "edge_bound": ("edge_bound", f"f8({_A1}, {_A1}, {_A1}, b1[::1], i8[::1], b1)"),
    "interpolate_edge": ("interpolate_edge", f"f8[:, ::1]({_A1}, {_A1}, {_A1}, b1[::1], b1)"),
    "bisection_order": ("bisection_order", "i8[::1](i8)"),
    "motion": ("_motion", f"void({_A1}, i8, {_A1}, i8, {_A1})"),
    "pair_tables": ("pair_tables", f"void({_A1}, {_PACK})"),
}


def _host_cpu() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.startswith(("model name", "flags")):
                    return hashlib.sha256(line.encode()).hexdigest()[:16] + platform.machine()
    except OSError:
        pass
    return platform.machine() + platform.processor()


def _key() -> str:
    h = hashlib.sha256()
    for name in _SOURCES:
        h.update((_HERE / name).read_bytes())
    try:
        from importlib.metadata import version

        numba_version = version("numba")
    except Exception:  # pragma: no cover - numba is a dependency
        numba_version = "none"
    h.update(f"|{numba_version}|{sys.version}|{platform.platform()}|{_host_cpu()}".encode())
    return h.hexdigest()[:20]


def module_path() -> Path | None:
    """Where this source's AOT module lives (None when the cache is disabled)."""
    from .._diskcache import cache_dir

    root = cache_dir()
    if root is None:
        return None
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    return root / "kernels" / f"cspace_ompl_kernels_{_key()}{suffix}"


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load():
    """The AOT module for this source, or None (missing, corrupt, or cache off)."""
    if os.environ.get("CSPACE_OMPL_AOT", "").strip().lower() in ("off", "0", "no"):
        return None
    path = module_path()
    if path is None or not path.is_file():
        return None
    stamp = path.with_suffix(".sha256")
    try:
        if stamp.read_text().strip() != _digest(path):
            return None
        name = path.name.split(".")[0]
        spec = importlib.util.spec_from_file_location(name, path)
        if spec is None or spec.loader is None:
            return None
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    except Exception:
        return None
    if not all(hasattr(mod, n) for n in SIGNATURES):
        return None
    return mod


def build(quiet: bool = True) -> Path | None:
    """Compile the entry points ahead of time into the cache; returns the module path.

    None when the cache is disabled or unwritable, or the compiler is missing
    (numba's JIT then stays in use). Atomic: the module appears complete or
    not at all.
    """
    path = module_path()
    if path is None:
        return None
    if load() is not None:
        return path
    import warnings

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pycc is "pending deprecation" in numba 0.57+
            from numba.pycc import CC

        from . import _kernels as K
    except ImportError:  # pragma: no cover - numba is a dependency
        return None
    name = path.name.split(".")[0]
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=path.parent) as tmp:
            cc = CC(name)
            cc.output_dir = tmp
            cc.verbose = not quiet
            cc.target_cpu = "host"
            for export, (fname, sig) in SIGNATURES.items():
                cc.export(export, sig)(getattr(K, fname).py_func)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cc.compile()
            built = next(Path(tmp).glob(f"{name}*"))
            stamp = Path(tmp) / "stamp"
            stamp.write_text(_digest(built))
            os.replace(built, path)
            os.replace(stamp, path.with_suffix(".sha256"))
    except Exception:
        return None
    return path if load() is not None else None


def build_in_background() -> bool:
    """Start one detached, low-priority :func:`build` unless one is fresh or done.

    A lock file (``<module>.lock``, younger than 15 minutes) keeps concurrent
    commands from starting several. Returns whether a build was started.
    """
    if os.environ.get("CSPACE_OMPL_AOT", "").strip().lower() in ("off", "0", "no"):
        return False
    path = module_path()
    if path is None or path.is_file():
        return False
    lock = path.with_suffix(".lock")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if lock.exists() and time.time() - lock.stat().st_mtime < 900:
            return False
        lock.write_text(str(os.getpid()))
        cmd = [sys.executable, "-m", "cspace_ompl.collision._aot"]
        if shutil.which("nice"):
            cmd = ["nice", "-n", "19", *cmd]
        subprocess.Popen(
            cmd,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
    except OSError:
        return False
    return True


if __name__ == "__main__":  # pragma: no cover - run by build_in_background
    out = build(quiet=True)
    try:
        p = module_path()
        if p is not None:
            p.with_suffix(".lock").unlink(missing_ok=True)
    except OSError:
        pass
    sys.exit(0 if out is not None else 1)
