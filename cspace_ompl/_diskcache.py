"""The on-disk model cache: arrays computed once per robot model, kept between runs.

Entries are plain ``.npz`` archives (numpy arrays only, never pickle), so a
cache file can never run code. Each entry is named by a SHA-256 key over
everything its content depends on -- the bytes of the URDF and of every mesh it
uses, the parameters of the computation, and the library version -- so a stale
entry is never found, only left behind. An entry that fails any check below is
treated as missing: the caller recomputes it and stores it again.

The cache lives in ``$CSPACE_OMPL_CACHE_DIR`` if set, else
``$XDG_CACHE_HOME/cspace_ompl``, else ``~/.cache/cspace_ompl``. Setting
``CSPACE_OMPL_CACHE_DIR`` to an empty string, or ``off``, disables it. A
missing or unwritable directory is never an error: the work is just redone.

**Trust.** The cache accepts only what this user's installation wrote:

* **A stamp bound to the entry's key.** Each archive stores
  ``HMAC-SHA256(K, kind | key | format | its arrays' names, dtypes, shapes and
  bytes)``, where ``K`` is a random 32-byte key made on the first write and kept
  in ``<cache dir>/cache.key`` (mode 0600; it is trusted only as a regular file
  owned by this user that nobody else can read or write; any other file there is
  replaced by a new key, which turns every entry into a miss). An entry copied
  under another key -- another robot's, whose arrays would give that robot's
  verdicts -- fails its stamp, and so does an entry written without ``K``.
  The key is a content hash of the model, so the stamp binds the model's
  identity too.
* **Files we wrote, read within bounds.** An entry is read only as a regular
  file (no symlink is followed, a FIFO or device is never opened for a blocking
  read) owned by this user, not writable by group or others, of at most
  :func:`entry_cap_bytes`. Its members must be stored uncompressed (as
  :func:`save_arrays` writes them) and declare no more bytes in all than the
  archive holds, so no entry inflates: a 4 MB archive whose member claims 4 GB
  is refused from its zip directory, before a byte is inflated. Every member
  is a ``.npy`` array of a numeric, boolean or string dtype whose header matches
  its size.
* **Consumers check what they get.** :func:`load_arrays` takes the expected
  names, dtypes and shapes of an entry (``expect``); an entry with a valid stamp
  but another layout is a miss, never an error further on.

What this does not defend against: code that runs as this user can read ``K``
and stamp anything, as it can edit the installed package itself. Copying a
whole cache folder, ``cache.key`` included, means trusting whoever wrote it.
"""

from __future__ import annotations

import hashlib
import hmac
import io
import os
import stat
import tempfile
import zipfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import BinaryIO

import numpy as np

__all__ = [
    "cache_dir", "content_key", "entry_cap_bytes", "file_digest", "load_arrays",
    "open_trusted", "save_arrays", "secret_key", "trusted_dir",
]  # fmt: skip

#: Bumped when the layout of any cached entry changes (2: stamps bound to the key, HMAC).
CACHE_FORMAT = 2
_CHECKSUM = "__checksum__"
_KEY_FILE = "cache.key"
_KEY_BYTES = 32
#: dtype kinds an entry may hold: bool, integers, floats, complex, strings.
_KINDS = "biufcUS"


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


def entry_cap_bytes() -> int:
    """Largest entry (bytes) read or written: a mesh at the vertex and face caps.

    ``24 (max_mesh_vertices + max_mesh_faces) + 64 MiB`` (float64 vertices and
    int64 faces, three each, and room for the covers): 424 MiB by default. It
    follows ``--limit`` on those two caps.
    """
    from ._limits import get_limit

    return int(24 * (get_limit("max_mesh_vertices") + get_limit("max_mesh_faces"))) + (64 << 20)


def _mine(st: os.stat_result, private: bool) -> bool:
    """Owned by this user, and writable (``private``: readable too) by nobody else."""
    euid = getattr(os, "geteuid", None)
    if euid is not None and st.st_uid != euid():
        return False
    return not st.st_mode & (0o077 if private else 0o022)


def trusted_dir(path: str | os.PathLike[str]) -> bool:
    """Is ``path`` a directory (not a symlink) owned by this user, writable by nobody else?"""
    try:
        st = os.lstat(path)
    except OSError:
        return False
    return stat.S_ISDIR(st.st_mode) and _mine(st, private=False)


def open_trusted(
    path: str | os.PathLike[str], max_bytes: int, *, private: bool = False
) -> BinaryIO | None:
    """``path`` opened for reading, or None unless it is a file this user wrote.

    Accepted: a regular file (the last component is not followed if it is a
    symlink; a FIFO or device is opened non-blocking and refused) of at most
    ``max_bytes``, owned by this user and not writable by group or others (with
    ``private``, not readable by them either). The checks run on the open
    descriptor, so the file cannot be swapped between check and read.
    """
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags)
    except OSError:
        return None
    try:
        st = os.fstat(fd)
        if stat.S_ISREG(st.st_mode) and st.st_size <= max_bytes and _mine(st, private):
            return os.fdopen(fd, "rb")
    except OSError:
        pass
    os.close(fd)
    return None


def secret_key(create: bool = False) -> bytes | None:
    """This user's cache key ``K`` (32 random bytes in ``<cache dir>/cache.key``).

    None when the cache is disabled, or the key is missing or untrusted and
    ``create`` is false (then nothing can be loaded). With ``create``, a missing
    or untrusted key file is replaced by a new key (mode 0600), which leaves
    every existing entry a miss. Concurrent creators agree on one key: the new
    file is linked into place only if none appeared meanwhile.
    """
    root = cache_dir()
    if root is None:
        return None
    path = root / _KEY_FILE
    key = _read_key(path)
    if key is not None or not create:
        return key
    try:
        root.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd, tmp = tempfile.mkstemp(dir=root, prefix=".cache.key.")  # mode 0600
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(os.urandom(_KEY_BYTES))
            try:
                os.link(tmp, path)  # fails if another process made one meanwhile
            except FileExistsError:
                if _read_key(path) is None:  # an untrusted file: replace it
                    os.replace(tmp, path)
        finally:
            if os.path.lexists(tmp):
                os.unlink(tmp)
    except OSError:
        return None
    return _read_key(path)


def _read_key(path: Path) -> bytes | None:
    fh = open_trusted(path, _KEY_BYTES, private=True)
    if fh is None:
        return None
    with fh:
        key = fh.read(_KEY_BYTES + 1)
    return key if len(key) == _KEY_BYTES else None


def file_digest(path: str | os.PathLike[str]) -> str:
    """SHA-256 of a file's bytes (``"missing"`` when it cannot be read).

    Only a regular file within the readers' size caps is read (Hardening II): a
    FIFO would block and ``/dev/zero`` never end, and a file over the caps is
    refused by its bounded reader anyway, so such files get a digest of their
    type, or of their size and modification time, instead of their bytes.
    """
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


def _stamp(secret: bytes, kind: str, key: str, arrays: Mapping[str, np.ndarray]) -> str:
    """``HMAC-SHA256(K, kind | key | format | every array's name, dtype, shape, bytes)``."""
    h = hmac.new(secret, f"cspace_ompl cache|{kind}|{key}|{CACHE_FORMAT}".encode(), "sha256")
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"|{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _entry(kind: str, key: str) -> Path | None:
    root = cache_dir()
    if root is None:
        return None
    return root / kind / f"{key[:40]}.npz"


def _read_member(zf: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    """One ``.npy`` member, its header checked against its size before any read."""
    fmt = np.lib.format
    with zf.open(info) as fh:
        version = fmt.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = fmt.read_array_header_1_0(fh)
        elif version == (2, 0):
            shape, fortran, dtype = fmt.read_array_header_2_0(fh)
        else:
            raise ValueError(f"npy version {version}")
        count = int(np.prod(shape, dtype=np.int64)) if len(shape) else 1
        nbytes = count * dtype.itemsize
        if dtype.hasobject or dtype.kind not in _KINDS or nbytes != info.file_size - fh.tell():
            raise ValueError("member header does not match its data")
        out = np.empty(count, dtype=dtype)
        view = memoryview(out.view(np.uint8)) if nbytes else memoryview(b"")
        got = 0
        while got < nbytes:
            n = fh.readinto(view[got:])
            if not n:
                raise ValueError("member ends early")
            got += n
    return out.reshape(shape, order="F" if fortran else "C")


def _read_entry(fh: BinaryIO, size: int) -> dict[str, np.ndarray]:
    """The arrays of an archive whose zip directory promises no inflation."""
    with zipfile.ZipFile(fh) as zf:
        infos = zf.infolist()
        declared = sum(i.file_size for i in infos)
        if declared > size or any(
            i.compress_type != zipfile.ZIP_STORED
            or i.file_size != i.compress_size
            or not i.filename.endswith(".npy")
            or "/" in i.filename
            for i in infos
        ):
            raise ValueError("not an archive save_arrays wrote")
        return {i.filename[:-4]: _read_member(zf, i) for i in infos}


def _conforms(arrays: Mapping[str, np.ndarray], expect: Mapping[str, tuple]) -> bool:
    """Exactly the names of ``expect``, each of a dtype kind in ``kinds`` and a shape
    matching ``pattern`` (an int fixes that axis, None leaves it free)."""
    if set(arrays) != set(expect):
        return False
    for name, (kinds, pattern) in expect.items():
        a = arrays[name]
        if a.dtype.kind not in kinds or a.ndim != len(pattern):
            return False
        if any(p is not None and n != p for n, p in zip(a.shape, pattern)):
            return False
    return True


def load_arrays(
    kind: str, key: str, expect: Mapping[str, tuple[str, tuple]] | None = None
) -> dict[str, np.ndarray] | None:
    """The arrays stored under ``key``, or ``None`` if missing, untrusted or malformed.

    Parameters
    ----------
    kind, key : str
        The entry (see :func:`content_key`).
    expect : mapping, optional
        ``{name: (dtype kinds, shape pattern)}``, e.g. ``{"faces": ("iu", (None,
        3))}``: the entry must hold exactly these arrays, each with a dtype kind
        among ``kinds`` and a shape matching the pattern (None: any length).
    """
    path = _entry(kind, key)
    secret = secret_key()
    if path is None or secret is None:
        return None
    fh = open_trusted(path, entry_cap_bytes())
    if fh is None:
        return None
    try:
        with fh:
            arrays = _read_entry(fh, os.fstat(fh.fileno()).st_size)
    except Exception:  # a damaged archive of any kind is a miss
        return None
    stored = arrays.pop(_CHECKSUM, None)
    if stored is None or stored.dtype.kind != "U" or stored.shape != ():
        return None
    if not hmac.compare_digest(str(stored), _stamp(secret, kind, key, arrays)):
        return None
    if expect is not None and not _conforms(arrays, expect):
        return None
    return arrays


def save_arrays(kind: str, key: str, arrays: Mapping[str, np.ndarray]) -> bool:
    """Store ``arrays`` under ``key`` atomically; ``False`` if the cache is unwritable,
    or the entry would exceed :func:`entry_cap_bytes` (it would never be loaded)."""
    path = _entry(kind, key)
    if path is None:
        return False
    arrays = {name: np.asarray(a) for name, a in arrays.items()}
    if any(a.dtype.hasobject or a.dtype.kind not in _KINDS for a in arrays.values()):
        raise ValueError("the model cache stores numeric and string arrays only")
    if sum(a.nbytes for a in arrays.values()) + (1 << 20) > entry_cap_bytes():
        return False
    secret = secret_key(create=True)
    if secret is None:
        return False
    buf = io.BytesIO()
    np.savez(buf, **arrays, **{_CHECKSUM: np.array(_stamp(secret, kind, key, arrays))})
    try:
        path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")  # mode 0600
        with os.fdopen(fd, "wb") as fh:
            fh.write(buf.getvalue())
        os.replace(tmp, path)
    except OSError:
        return False
    return True
