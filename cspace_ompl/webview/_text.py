"""User text in a viser page: escaped for the panels, and safe as a scene-node name.

Names come from files the user loads (obstacle, link and mesh names, file
names, the messages that quote them), and a scene file is not trusted to be
harmless. viser renders its markdown panels with raw HTML enabled and no
sanitiser, so an obstacle called ``<iframe srcdoc="<script>...">`` would run
its script in the page. Every such string goes through :func:`page_text`
before it is put into markdown.

:func:`page_text` is safe in both contexts of a viser markdown panel:

* markdown text: every ASCII punctuation character is backslash-escaped
  (CommonMark: any of them may be), so no emphasis, link, autolink, code span
  or heading can start, and the reader sees the characters themselves;
* HTML (a raw-HTML block, an attribute value): ``< > & " '`` become character
  references, which both markdown and HTML decode to the literal character
  as text, never as markup.

Control characters (newlines included) become spaces, so a name cannot open
a new markdown block.
"""

from __future__ import annotations

import string
import unicodedata

__all__ = ["node_name", "page_text"]

_ENTITIES = {"<": "&lt;", ">": "&gt;", "&": "&amp;", '"': "&quot;", "'": "&#39;"}
_PUNCT = frozenset(string.punctuation)


def page_text(text) -> str:
    """``text`` as literal characters in viser markdown (and in HTML).

    Parameters
    ----------
    text : object
        Converted with ``str()``.

    Returns
    -------
    str
        ``< > & " '`` as character references, other ASCII punctuation
        backslash-escaped, control characters as spaces. Rendered, it shows
        ``str(text)`` (controls aside) and creates no element.
    """
    out = []
    for ch in str(text):
        if ch in _ENTITIES:
            out.append(_ENTITIES[ch])
        elif ch in _PUNCT:
            out.append("\\" + ch)
        elif unicodedata.category(ch) in ("Cc", "Zl", "Zp"):
            out.append(" ")
        else:
            out.append(ch)
    return "".join(out)


def node_name(text) -> str:
    """``text`` as one component of a viser scene-node path.

    viser nests nodes by ``/``: a link called ``a/b`` would become a child of
    a link called ``a`` and move with it. ``%`` and ``/`` are percent-encoded
    (so distinct names stay distinct).
    """
    return str(text).replace("%", "%25").replace("/", "%2F")
