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
* **Trust: only modules this user's installation wrote are loaded.** Importing
  an extension module runs its init code, so a module planted in the kernels
  folder would run as the user on the next ``plan``. :func:`load` imports
  ``<name>.so`` only when

  - the folder ``<cache dir>/kernels/`` is a real directory (not a symlink)
    owned by this user and writable by nobody else (:func:`build` creates it
    with mode 0700);
  - the module is a regular file (no symlink followed, no FIFO or device
    opened) owned by this user, writable by nobody else, of at most
    :data:`MAX_MODULE_BYTES` (the build is about 1 MB; it is hashed in 1 MiB
    chunks, never read whole);
  - ``<name>.stamp`` (a small regular file, same rules) holds
    ``HMAC-SHA256(K, name | module bytes)``, where ``K`` is the cache's secret
    key (:func:`cspace_ompl._diskcache.secret_key`: 32 random bytes in
    ``<cache dir>/cache.key``, mode 0600, outside the kernels folder, made on the
    first write). Unlike a plain checksum, a stamp cannot be recomputed for a
    planted module without reading ``K``.

  The descriptor that was hashed is the one imported (through
  ``/proc/self/fd``), so the file cannot be swapped in between. What fails a
  check is not loaded and numba's JIT runs instead. Out of scope, as for any
  installed package: code already running as this user, which can read ``K``
  or edit the package itself.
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
import hmac
import importlib.machinery
import importlib.util
import os
import platform
import shutil
import stat
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["MAX_MODULE_BYTES", "build", "build_in_background", "load", "module_path"]

#: Largest module file :func:`load` reads (bytes); a build is about 1 MB.
MAX_MODULE_BYTES = 64 << 20
#: Largest stamp file read (bytes): 64 hex digits and a newline.
_MAX_STAMP_BYTES = 256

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


def _mac(secret: bytes, name: str, fh) -> str:
    """``HMAC-SHA256(K, name | bytes of fh)``, read in 1 MiB chunks."""
    h = hmac.new(secret, f"cspace_ompl kernels|{name}|".encode(), "sha256")
    for chunk in iter(lambda: fh.read(1 << 20), b""):
        h.update(chunk)
    return h.hexdigest()


def _stamp_path(path: Path) -> Path:
    return path.with_suffix(".stamp")


def _disabled() -> bool:
    return os.environ.get("CSPACE_OMPL_AOT", "").strip().lower() in ("off", "0", "no")


def _open_verified(path: Path):
    """The module file at ``path``, open, if it passes every check of the module
    docstring (folder, file, stamp); else None. Nothing is imported."""
    from .._diskcache import open_trusted, secret_key, trusted_dir

    if not trusted_dir(path.parent):
        return None
    secret = secret_key()
    if secret is None:
        return None
    stamp = open_trusted(_stamp_path(path), _MAX_STAMP_BYTES)
    if stamp is None:
        return None
    with stamp:
        stored = stamp.read(_MAX_STAMP_BYTES).decode("ascii", "replace").strip()
    fh = open_trusted(path, MAX_MODULE_BYTES)
    if fh is None:
        return None
    try:
        if hmac.compare_digest(stored, _mac(secret, path.name.split(".")[0], fh)):
            return fh
    except OSError:
        pass
    fh.close()
    return None


def load():
    """The AOT module for this source, or None (missing, untrusted, corrupt, or cache off).

    See the module docstring for what a module must pass to be imported.
    """
    if _disabled():
        return None
    path = module_path()
    if path is None:
        return None
    fh = _open_verified(path)
    if fh is None:
        return None
    try:
        with fh:
            mod = _import(path.name.split(".")[0], path, fh.fileno())
    except Exception:
        return None
    if not all(hasattr(mod, n) for n in SIGNATURES):
        return None
    return mod


def _import(name: str, path: Path, fd: int):
    """Import the extension module open as ``fd`` -- the very file that was hashed
    (``/proc/self/fd/N`` where it exists, else ``path``)."""
    where = f"/proc/self/fd/{fd}"
    if not os.path.exists(where):  # pragma: no cover - not Linux
        where = str(path)
    loader = importlib.machinery.ExtensionFileLoader(name, where)
    spec = importlib.util.spec_from_file_location(name, where, loader=loader)
    if spec is None:  # pragma: no cover - a loader was given
        return None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _private_dir(folder: Path) -> bool:
    """Create ``folder`` (mode 0700), or close an existing one of ours to others;
    False when it is not a directory of this user's."""
    from .._diskcache import trusted_dir

    folder.mkdir(parents=True, exist_ok=True, mode=0o700)
    st = os.lstat(folder)
    euid = getattr(os, "geteuid", None)
    if not stat.S_ISDIR(st.st_mode) or (euid is not None and st.st_uid != euid()):
        return False
    if st.st_mode & 0o022:
        os.chmod(folder, 0o700)
    return trusted_dir(folder)


def build(quiet: bool = True) -> Path | None:
    """Compile the entry points ahead of time into the cache; returns the module path.

    None when the cache is disabled or unwritable, or the compiler is missing
    (numba's JIT then stays in use). Atomic: the module appears complete or
    not at all.
    """
    from .._diskcache import secret_key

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
        secret = secret_key(create=True)
        if secret is None or not _private_dir(path.parent):
            return None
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
            os.chmod(built, 0o700)
            with open(built, "rb") as fh:
                mac = _mac(secret, name, fh)
            fd, stamp = tempfile.mkstemp(dir=tmp, suffix=".stamp")  # mode 0600
            with os.fdopen(fd, "w") as fh:
                fh.write(mac + "\n")
            os.replace(built, path)
            os.replace(stamp, _stamp_path(path))
    except Exception:
        return None
    return path if load() is not None else None


def build_in_background() -> bool:
    """Start one detached, low-priority :func:`build` unless one is fresh or done (a
    module that passes :func:`load`'s checks).

    A lock file (``<module>.lock``, younger than 15 minutes) keeps concurrent
    commands from starting several. Returns whether a build was started.
    """
    if _disabled():
        return False
    path = module_path()
    if path is None:
        return False
    done = _open_verified(path)  # a module that fails a check is rebuilt, not kept
    if done is not None:
        done.close()
        return False
    lock = path.with_suffix(".lock")
    try:
        path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        if os.path.lexists(lock):
            st = os.lstat(lock)
            # a FIFO or a symlink there is not our lock: never open it (a FIFO blocks)
            if not stat.S_ISREG(st.st_mode) or time.time() - st.st_mtime < 900:
                return False
        flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_NOFOLLOW", 0)
        fd = os.open(lock, flags | getattr(os, "O_NONBLOCK", 0), 0o600)
        with os.fdopen(fd, "w") as fh:
            fh.write(str(os.getpid()))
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
