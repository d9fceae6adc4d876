"""A bounded YAML loader (and JSON reader) for files from anywhere.

:class:`BoundedLoader` is a ``yaml.SafeLoader`` -- no tags beyond plain
data, ever -- that also

* refuses **duplicate keys**, giving the lines of both (PyYAML lets the last
  one win silently);
* reads numbers the **YAML 1.2** way: ``1e-3`` is the number 0.001 (PyYAML's
  YAML 1.1 resolver reads it as a string), ``010`` is ten and ``1:30`` a
  string (YAML 1.1's octal and base-60 integers are gone);
* caps the **nesting depth** while composing (a 1,000-deep document would
  otherwise end in ``RecursionError``);
* caps the number of nodes **after alias expansion**. PyYAML builds an alias
  bomb in milliseconds because an alias shares the anchored node; the damage
  comes later from code that walks, copies or prints it. So each alias is
  counted at the expanded size of its anchor, as the document is composed,
  and composing stops as soon as the total passes the cap: a bomb is refused
  after reading a few dozen nodes. Aliases may add at most
  ``max_alias_nodes + 2 × (file size in bytes)`` nodes, and the whole document at most
  ``max_yaml_nodes``, so the memory a scene can ask for stays proportional to
  its file. A recursive alias (an anchor used inside itself) is refused;
* caps the **digits of an integer** (``max_int_digits``): Python refuses to
  convert more than 4,300 digits, and no field needs more than 20.

:func:`load_json` applies the same depth, digit and size rules to JSON.
Limits come from :mod:`cspace_ompl._limits`.
"""

from __future__ import annotations

import re
import sys
from typing import Any

import yaml

from ._limits import LIBYAML_MAX_DEPTH, get_int_limit, limit_hint
from ._yaml_rules import BoundedLoader, YamlLimitError
from ._yaml_stream import stream_load
from .errors import CspaceError

__all__ = ["BoundedLoader", "YamlLimitError", "load_json", "load_yaml"]


def load_yaml(text: str, file, what: str, error: type[CspaceError], sinks=None) -> Any:
    """Load one YAML document with :class:`BoundedLoader`; problems become ``error``.

    Parameters
    ----------
    text : str
        The document.
    file : path
        For messages.
    what : str
        ``"scene"``, ``"planning scene"``..., for messages.
    error : CspaceError subclass
        Raised on every problem, with the line and column.
    sinks : mapping of str to callable, optional
        Top-level list keys streamed item by item (see :mod:`._yaml_stream`).
    """
    try:
        return stream_load(text, sinks)
    except YamlLimitError as exc:
        raise error(
            exc.problem, file=file, element=_where(exc.problem_mark), hint=exc.hint
        ) from None
    except yaml.constructor.ConstructorError as exc:
        raise error(
            f"refused YAML tag: {exc.problem}"
            if "tag" in str(exc.problem)
            else f"refused YAML: {exc.problem}",
            file=file,
            element=f"line {exc.problem_mark.line + 1}" if exc.problem_mark else None,
            hint=f"{what} files hold plain data only (no !!python/... tags, hashable keys)",
        ) from None
    except yaml.MarkedYAMLError as exc:
        if "nesting depth" in str(exc.problem):  # libyaml's own cap (1000) came first
            raise error(
                f"nesting deeper than {LIBYAML_MAX_DEPTH} levels, libyaml's own limit "
                "(max_depth cannot raise it)",
                file=file,
                element=_where(exc.problem_mark),
                hint="flatten the document",
            ) from None
        raise error(
            f"YAML syntax error: {exc.problem}",
            file=file,
            element=_where(exc.problem_mark),
            hint="fix the YAML syntax",
        ) from None
    except yaml.YAMLError as exc:
        raise error(f"YAML error: {exc}", file=file, hint="fix the YAML") from None
    except RecursionError:  # pragma: no cover - the builder has no recursion
        raise error(
            "nesting too deep for the YAML parser (max_depth cannot raise it)",
            file=file,
            hint="flatten the document",
        ) from None


def _where(mark) -> str | None:
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else None


_JSON_STRINGS = re.compile(r'"(?:[^"\\]|\\.)*"', re.S)


def json_guard(text: str, file, error: type[CspaceError]):
    """Refuse JSON nested deeper than ``max_depth``; return a ``parse_int`` with the digit cap.

    The depth is measured before parsing (brackets outside strings), so a
    100,000-deep document costs one linear scan, not a ``RecursionError``.
    Use as ``json.loads(text, parse_int=json_guard(text, file, error))``.
    """
    import numpy as np

    max_depth = get_int_limit("max_depth")
    bare = _JSON_STRINGS.sub("", text)
    codes = np.frombuffer(bare.encode("utf-8", "replace"), dtype=np.uint8)
    step = np.zeros(len(codes), dtype=np.int64)
    step[(codes == ord("[")) | (codes == ord("{"))] = 1
    step[(codes == ord("]")) | (codes == ord("}"))] = -1
    if len(step) and int(np.cumsum(step).max()) > max_depth:
        raise error(
            f"JSON nested deeper than {max_depth} levels (max_depth)",
            file=file,
            hint=limit_hint("max_depth"),
        )
    max_digits = get_int_limit("max_int_digits")

    def parse_int(s: str) -> int:
        if len(s.lstrip("-")) > max_digits:
            raise error(
                f"an integer of {len(s.lstrip('-'))} digits (more than {max_digits}, "
                "max_int_digits)",
                file=file,
                hint=limit_hint("max_int_digits"),
            )
        return int(s)

    return parse_int


def load_json(text: str, file, error: type[CspaceError]) -> Any:
    """``json.loads`` with the depth and integer-digit caps; problems become ``error``.

    The depth is measured before parsing (brackets outside strings), so a
    100,000-deep document costs one linear scan, not a ``RecursionError``.
    JSON lines (one document per line) are read as a list of documents.
    """
    import json

    parse_int = json_guard(text, file, error)
    try:
        return json.loads(text, parse_int=parse_int)
    except json.JSONDecodeError as exc:
        try:  # JSON lines, as `plan --json` prints them
            return [json.loads(ln, parse_int=parse_int) for ln in text.splitlines() if ln.strip()]
        except json.JSONDecodeError:
            raise error(
                f"not JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})",
                file=file,
                hint='give a plan --json row, {"path": [...]}, or a list of waypoints',
            ) from None
    except RecursionError:  # max_depth near Python's recursion limit: the parser's own
        raise error(
            "JSON nested deeper than Python's JSON parser supports (about "
            f"{sys.getrecursionlimit()} levels less the caller's frames; max_depth cannot "
            "raise it)",
            file=file,
            hint="flatten the document",
        ) from None
