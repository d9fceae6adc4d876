"""Safe XML reading for URDF and SRDF files.

Robot description files come from anywhere, so they are parsed with a strict,
locked-down lxml parser before anything else sees them:

* no DTD loading, no network access, no entity expansion -- and a document
  that *declares* entities (``<!ENTITY ...>``) is refused outright, which stops
  both external-entity file reads and "billion laughs" bombs;
* no recovery mode: malformed XML is an error with its line number;
* a size cap (64 MiB by default).

yourdfpy parses with ``recover=True`` and crashes with a bare ``TypeError`` on
XML it cannot recover; the bytes it gets from this module are already known to
be well formed and entity-free.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from lxml import etree

from .._quirks import warn_quirk
from ..errors import ModelError

__all__ = ["MAX_XML_BYTES", "read_xml"]

#: Largest robot description accepted, in bytes.
MAX_XML_BYTES = 64 * 1024 * 1024


def _parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        recover=False,
        remove_comments=True,
        remove_pis=True,
    )


def read_xml(path: str | os.PathLike[str], kind: str = "URDF") -> tuple[etree._Element, bytes]:
    """Read and strictly parse an XML robot description.

    Parameters
    ----------
    path : path
        The file.
    kind : str
        ``"URDF"`` or ``"SRDF"``, for error messages.

    Returns
    -------
    root : lxml element
    data : bytes
        The file's bytes, safe to hand to another parser (no entities).

    Raises
    ------
    ModelError
        Missing or unreadable file, too large, entity declarations, malformed XML.
    """
    p = Path(path)
    if not p.is_file():
        raise ModelError(
            f"{kind} file does not exist", file=p, hint=f"check the path to the {kind}"
        )
    size = p.stat().st_size
    if size > MAX_XML_BYTES:
        raise ModelError(
            f"{kind} is {size / 2**20:.0f} MiB, over the {MAX_XML_BYTES // 2**20} MiB limit",
            file=p,
            hint="is this really a robot description?",
        )
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ModelError(f"cannot read the {kind}: {exc.strerror}", file=p) from None
    data = normalise_declaration(data, p)
    return parse_xml_bytes(data, p, kind), data


_DECLARATION = re.compile(rb"""^<\?xml\s+version\s*=\s*(["'])([^"']*)\1""")


def normalise_declaration(data: bytes, path) -> bytes:
    """Accept the XML declaration quirks urdfdom (TinyXML2) accepts, with a warning.

    Blank lines before ``<?xml ...?>`` are dropped, and a version other than
    1.0 (``<?xml version="0.0"?>`` is common) is read as 1.0.
    """
    stripped = data.lstrip(b" \t\r\n")
    if stripped is not data and stripped.startswith(b"<?xml") and stripped != data:
        warn_quirk(
            "blank lines before the XML declaration are ignored", file=path, element="line 1"
        )
        data = stripped
    m = _DECLARATION.match(data)
    if m and m.group(2) != b"1.0":
        warn_quirk(
            f"XML declaration version {m.group(2).decode(errors='replace')!r} is read as '1.0'",
            file=path,
            element="line 1",
        )
        data = data[: m.start(2)] + b"1.0" + data[m.end(2) :]
    return data


def parse_xml_bytes(data: bytes, path: str | os.PathLike[str], kind: str = "URDF"):
    """Strictly parse XML bytes (see :func:`read_xml`); ``path`` is for messages."""
    if b"<!ENTITY" in data or b"<!entity" in data:
        line = data[: data.find(b"<!ENTITY") if b"<!ENTITY" in data else 0].count(b"\n") + 1
        raise ModelError(
            "declares XML entities (<!ENTITY ...>), which are refused: they can read "
            "local files or expand to gigabytes",
            file=path,
            element=f"line {line}",
            hint="write the values out instead of using entities",
        )
    try:
        root = etree.fromstring(data, parser=_parser())
    except etree.XMLSyntaxError as exc:
        line = getattr(exc, "lineno", None) or (exc.position[0] if exc.position else "?")
        msg = str(exc.msg if hasattr(exc, "msg") else exc).split(", line")[0]
        raise ModelError(
            f"malformed XML: {msg}",
            file=path,
            element=f"line {line}",
            hint=f"fix the XML syntax of the {kind}",
        ) from None
    except ValueError as exc:  # e.g. unicode strings with an encoding declaration
        raise ModelError(f"cannot parse the {kind}: {exc}", file=path) from None
    if root is None:
        raise ModelError(f"the {kind} is empty", file=path)
    return root
