"""Bounded file readers: regular files only, a size cap, a known encoding.

Every file cspace_ompl reads (URDF, SRDF, meshes, scenes, MoveIt YAML, path
JSON) goes through :func:`read_bounded`, which

* refuses anything that is not a regular file -- a FIFO would block the
  reader forever, ``/dev/zero`` never ends, a directory is a mistake -- by
  looking at ``stat`` before opening, and opens with ``O_NONBLOCK`` so that a
  file swapped for a FIFO between the two calls cannot block either;
* refuses a file over its size cap (:mod:`cspace_ompl._limits`) before
  reading, and never reads more than cap + 1 bytes even if the file grows;
* turns ``OSError`` into the caller's error class with the file named.

:func:`check_xml_encoding` refuses XML that is not UTF-8 (or ASCII), as
urdfdom does, *by name and before parsing*: a UTF-16 file hides its
``<!ENTITY`` declarations from a raw-byte check, so nothing but UTF-8 may
reach the parser. :func:`decode_utf8` decodes other text with an error that
gives the byte offset and line.
"""

from __future__ import annotations

import codecs
import os
import re
import stat
from pathlib import Path

from ._limits import get_limit, limit_hint
from .errors import CspaceError

__all__ = ["check_xml_encoding", "decode_utf8", "read_bounded"]


def read_bounded(
    path: str | os.PathLike[str],
    *,
    kind: str,
    limit: str,
    error: type[CspaceError],
) -> bytes:
    """Read a regular file of at most ``get_limit(limit)`` MiB.

    Parameters
    ----------
    path : path
        The file.
    kind : str
        What the file is (``"URDF"``, ``"mesh"``, ``"scene"``), for messages.
    limit : str
        The name of the size limit in MiB (``"max_xml_mb"``...).
    error : CspaceError subclass
        The class raised (``ModelError``, ``SceneError``).

    Returns
    -------
    bytes
    """
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise error(f"{kind} file does not exist", file=p, hint="check the path") from None
    except OSError as exc:
        raise error(f"cannot read the {kind}: {exc.strerror}", file=p) from None
    if not stat.S_ISREG(st.st_mode):
        raise error(
            f"{kind} is {_file_kind(st.st_mode)}, not a regular file",
            file=p,
            hint=f"give the path of a regular {kind} file"
            if "file" not in kind
            else "give the path of a regular file",
        )
    cap = int(get_limit(limit) * 2**20)
    if st.st_size > cap:
        raise error(
            f"{kind} is {st.st_size / 2**20:.1f} MiB, over the {cap / 2**20:g} MiB limit ({limit})",
            file=p,
            hint=limit_hint(limit),
        )
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise error(f"cannot read the {kind}: {exc.strerror}", file=p) from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):  # swapped since the stat above
            raise error(f"{kind} is not a regular file", file=p, hint="give a regular file")
        chunks, total = [], 0
        while total <= cap:
            chunk = os.read(fd, min(1 << 20, cap + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    except OSError as exc:
        raise error(f"cannot read the {kind}: {exc.strerror}", file=p) from None
    finally:
        os.close(fd)
    if total > cap:
        raise error(
            f"{kind} is over the {cap / 2**20:g} MiB limit ({limit})",
            file=p,
            hint=limit_hint(limit),
        )
    return b"".join(chunks)


def _file_kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


_BOMS = (
    (codecs.BOM_UTF32_LE, "UTF-32"),
    (codecs.BOM_UTF32_BE, "UTF-32"),
    (codecs.BOM_UTF16_LE, "UTF-16"),
    (codecs.BOM_UTF16_BE, "UTF-16"),
)
_DECL = re.compile(rb"""^\s*<\?xml[^>]*?encoding\s*=\s*["']([A-Za-z0-9._:-]+)["']""")
_UTF8_NAMES = {"utf-8", "utf8", "us-ascii", "ascii"}


def check_xml_encoding(data: bytes, path, kind: str, error: type[CspaceError]) -> None:
    """Refuse XML that is not UTF-8 (or ASCII), naming the encoding found.

    Checked, in order: a UTF-16/32 byte-order mark, NUL bytes in the first
    bytes (BOM-less UTF-16/32), an ``encoding=`` declaration other than
    UTF-8/ASCII, and finally that the bytes decode as UTF-8.
    """
    hint = f"save the {kind} as UTF-8 (urdfdom reads nothing else)"
    for bom, name in _BOMS:
        if data.startswith(bom):
            raise error(
                f"{kind} is encoded in {name}; only UTF-8 is accepted", file=path, hint=hint
            )
    head = data[:4096]
    if b"\x00" in head:
        name = "UTF-32" if b"\x00\x00\x00" in head else "UTF-16"
        raise error(
            f"{kind} looks {name}-encoded (NUL bytes); only UTF-8 is accepted",
            file=path,
            hint=hint,
        )
    body = head[3:] if head.startswith(codecs.BOM_UTF8) else head
    m = _DECL.match(body)
    if m and m.group(1).decode("ascii").lower() not in _UTF8_NAMES:
        raise error(
            f"{kind} declares encoding {m.group(1).decode('ascii')!r}; only UTF-8 is accepted",
            file=path,
            element="line 1",
            hint=hint,
        )
    decode_utf8(data, path, kind, error)


def decode_utf8(data: bytes, path, kind: str, error: type[CspaceError]) -> str:
    """Decode ``data`` as UTF-8 (a leading BOM is dropped), or raise ``error``."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise error(
            f"{kind} is not valid UTF-8 (byte 0x{data[exc.start]:02x} at offset {exc.start})",
            file=path,
            element=f"line {line}",
            hint=f"save the {kind} as UTF-8",
        ) from None


def read_yaml_file(path: str | os.PathLike[str], what: str, error: type[CspaceError], sinks=None):
    """Read a YAML file through the bounded reader and the bounded loader.

    Only plain YAML data is accepted (``SafeLoader``: no ``!!python/...`` tags);
    the file must be regular UTF-8 under the ``max_yaml_mb`` cap (see
    :mod:`cspace_ompl._yaml`). Every problem is raised as ``error``, naming the file.
    ``sinks`` streams top-level lists item by item (:mod:`cspace_ompl._yaml_stream`).
    """
    from ._yaml import load_yaml

    p = Path(path)
    data = read_bounded(p, kind=what, limit="max_yaml_mb", error=error)
    text = decode_utf8(data, p, what, error)
    return load_yaml(text, p, what, error, sinks)
