"""The on-disk model cache: arrays computed once per robot model, kept between runs.

Entries are plain ``.npz`` archives (numpy arrays only, loaded with
``allow_pickle=False``), so a cache file can never run code. Each entry is
named by a SHA-256 key over everything its content depends on -- the bytes of
the URDF and of every mesh it uses, the parameters of the computation, and the
library version -- so a stale entry is never found, only left behind. Each
archive also stores a checksum of its own arrays; an entry that fails to load
or whose checksum does not match is treated as missing (and rebuilt by the
caller).

The cache lives in ``$CSPACE_OMPL_CACHE_DIR`` if set, else
``$XDG_CACHE_HOME/cspace_ompl``, else ``~/.cache/cspace_ompl``. Setting
``CSPACE_OMPL_CACHE_DIR`` to an empty string, or ``off``, disables it. A
missing or unwritable directory is never an error: the work is just redone.
"""

from __future__ import annotations

import hashlib
import io
import os
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

__all__ = ["cache_dir", "content_key", "file_digest", "load_arrays", "save_arrays"]

#: Bumped when the layout of any cached entry changes.
CACHE_FORMAT = 1
_CHECKSUM = "__checksum__"


def cache_dir() -> Path | None:
    """The cache directory, or ``None`` when caching is disabled."""
    env = os.environ.get("CSPACE_OMPL_CACHE_DIR")
    if env is not None:
        if env.strip() in ("", "off", "0", "none"):
            return None
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "cspace_ompl"


def file_digest(path: str | os.PathLike[str]) -> str:
    """SHA-256 of a file's bytes (``"missing"`` when it cannot be read).

    Only a regular file within the readers' size caps is read (Hardening II): a
    FIFO would block and ``/dev/zero`` never end, and a file over the caps is
    refused by its bounded reader anyway, so such files get a digest of their
    type, or of their size and modification time, instead of their bytes.
    """
    import stat

    from ._limits import get_limit

    try:
        st = os.stat(path)
    except OSError:
        return "missing"
    if not stat.S_ISREG(st.st_mode):
        return f"not-a-regular-file:{stat.S_IFMT(st.st_mode)}"
    cap = max(get_limit("max_mesh_mb"), get_limit("max_xml_mb"), get_limit("max_yaml_mb"))
    if st.st_size > cap * 2**20:
        return f"over-the-caps:{st.st_size}:{st.st_mtime_ns}"
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                h.update(chunk)
    except OSError:
        return "missing"
    return h.hexdigest()


def content_key(kind: str, files: Iterable[str | os.PathLike[str]], **params) -> str:
    """A key over the files' contents, the parameters and the library version.

    Parameters
    ----------
    kind : str
        What is cached (``"self_pairs"``, ``"collision_model"``, ...).
    files : iterable of path
        Every file the result depends on (URDF, meshes); order does not matter.
    **params
        Parameters of the computation; their ``repr`` enters the key.
    """
    from . import __version__

    h = hashlib.sha256()
    h.update(f"{kind}|{__version__}|{CACHE_FORMAT}".encode())
    for digest in sorted(file_digest(f) for f in files):
        h.update(digest.encode())
    for name in sorted(params):
        h.update(f"|{name}={params[name]!r}".encode())
    return h.hexdigest()


def _checksum(arrays: Mapping[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _entry(kind: str, key: str) -> Path | None:
    root = cache_dir()
    if root is None:
        return None
    return root / kind / f"{key[:40]}.npz"


def load_arrays(kind: str, key: str) -> dict[str, np.ndarray] | None:
    """The arrays stored under ``key``, or ``None`` if missing, unreadable or corrupt."""
    path = _entry(kind, key)
    if path is None or not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except Exception:
        return None
    stored = arrays.pop(_CHECKSUM, None)
    if stored is None or str(stored) != _checksum(arrays):
        return None
    return arrays


def save_arrays(kind: str, key: str, arrays: Mapping[str, np.ndarray]) -> bool:
    """Store ``arrays`` under ``key`` atomically; ``False`` if the cache is unwritable."""
    path = _entry(kind, key)
    if path is None:
        return False
    arrays = {name: np.asarray(a) for name, a in arrays.items()}
    if any(a.dtype == object for a in arrays.values()):
        raise ValueError("the model cache stores numeric and string arrays only")
    buf = io.BytesIO()
    np.savez(buf, **arrays, **{_CHECKSUM: np.array(_checksum(arrays))})
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            fh.write(buf.getvalue())
        os.replace(tmp, path)
    except OSError:
        return False
    return True
