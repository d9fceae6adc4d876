"""Safe XML reading for URDF and SRDF files.

Robot description files come from anywhere, so they are parsed with a strict,
locked-down lxml parser before anything else sees them:

* no DTD loading, no network access, no entity expansion -- and a document
  that *declares* entities (``<!ENTITY ...>``) is refused outright, which stops
  both external-entity file reads and "billion laughs" bombs;
* no recovery mode: malformed XML is an error with its line number;
* UTF-8 (or ASCII) only, as urdfdom requires; other encodings are refused
  by name before parsing;
* regular files only, with a size cap (``max_xml_mb``, 64 MiB by default;
  see :mod:`cspace_ompl._limits`).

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

__all__ = ["parse_xml_bytes", "read_xml"]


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
    from .._readers import read_bounded

    p = Path(path)
    data = read_bounded(p, kind=kind, limit="max_xml_mb", error=ModelError)
    data = normalise_declaration(data, p)
    root = parse_xml_bytes(data, p, kind)
    if kind == "URDF":
        _check_link_count(root, p)
    return root, data


def _check_link_count(root, path) -> None:
    """Refuse a robot of more than ``max_links`` links before anything walks it."""
    from .._limits import get_int_limit, limit_hint

    n, cap = len(root.findall("link")), get_int_limit("max_links")
    if n > cap:
        raise ModelError(
            f"the robot has {n:,} links, over the {cap:,} limit (max_links)",
            file=path,
            hint=limit_hint("max_links"),
        )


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
    """Strictly parse XML bytes (see :func:`read_xml`); ``path`` is for messages.

    Anything but UTF-8 (or ASCII) is refused by name first, so an entity
    declaration cannot hide from the byte check below in UTF-16 or UTF-32.
    """
    from .._readers import check_xml_encoding

    check_xml_encoding(data, path, kind, ModelError)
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
