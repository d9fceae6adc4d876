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
from typing import Any

import yaml

from ._limits import get_int_limit, limit_hint
from .errors import CspaceError

__all__ = ["BoundedLoader", "YamlLimitError", "load_json", "load_yaml"]


class YamlLimitError(yaml.MarkedYAMLError):
    """A document broke one of the loader's rules (with the line it happened at)."""

    def __init__(self, problem: str, mark, limit: str | None = None, hint: str | None = None):
        super().__init__(problem=problem, problem_mark=mark)
        self.limit = limit
        self.hint = hint or (limit_hint(limit) if limit else None)


# YAML 1.2 core schema floats (no sexagesimal; "1e-3" and "1E5" are floats).
_FLOAT_12 = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)
# YAML 1.2 core schema integers (PyYAML's underscores kept; no 1.1 sexagesimal "1:30",
# and "010" is ten, not eight).
_INT_12 = re.compile(r"^(?:[-+]?[0-9][0-9_]*|0o[0-7_]+|0x[0-9a-fA-F_]+|0b[01_]+)$")
_FLOAT_TAG = "tag:yaml.org,2002:float"
_INT_TAG = "tag:yaml.org,2002:int"
_MERGE_TAG = "tag:yaml.org,2002:merge"


class BoundedLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with duplicate-key refusal, YAML 1.2 floats and caps.

    Parameters
    ----------
    stream : str
        The document.
    """

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0
        self._alias_nodes = 0
        self._sizes: dict[str, int | None] = {}  # expanded size of each anchor
        self._max_depth = get_int_limit("max_depth")
        self._max_nodes = get_int_limit("max_yaml_nodes")
        n_bytes = len(stream) if isinstance(stream, str) else 0
        self._max_alias = get_int_limit("max_alias_nodes") + 2 * n_bytes
        self._max_digits = get_int_limit("max_int_digits")

    # -- composing: depth and expanded node count --------------------------------
    def compose_node(self, parent, index):
        event = self.peek_event()
        anchor = event.anchor
        if isinstance(event, yaml.AliasEvent):
            if anchor in self._sizes:
                size = self._sizes[anchor]
                if size is None:
                    raise YamlLimitError(
                        f"alias *{anchor} is used inside its own anchor (a recursive "
                        "structure), which is refused",
                        event.start_mark,
                        hint="write the data out without self-reference",
                    )
                self._alias_nodes += size
                self._count(size, event.start_mark, alias=True)
            return super().compose_node(parent, index)
        self._depth += 1
        if self._depth > self._max_depth:
            raise YamlLimitError(
                f"nesting deeper than {self._max_depth} levels (max_depth)",
                event.start_mark,
                limit="max_depth",
            )
        before = self._nodes
        self._count(1, event.start_mark)
        if anchor is not None:
            self._sizes[anchor] = None  # in progress: an alias to it now is recursive
        node = super().compose_node(parent, index)
        if anchor is not None:
            self._sizes[anchor] = self._nodes - before
        self._depth -= 1
        return node

    def _count(self, n: int, mark, alias: bool = False) -> None:
        self._nodes += n
        if alias and self._alias_nodes > self._max_alias:
            raise YamlLimitError(
                f"aliases expand to more than {self._max_alias:,} nodes (a YAML alias "
                "bomb?); aliases may add max_alias_nodes + 2 per byte of the file",
                mark,
                limit="max_alias_nodes",
            )
        if self._nodes > self._max_nodes:
            raise YamlLimitError(
                f"more than {self._max_nodes:,} nodes after alias expansion (max_yaml_nodes)",
                mark,
                limit="max_yaml_nodes",
            )

    # -- constructing: duplicate keys, integer digits ----------------------------
    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == _MERGE_TAG:
                    continue
                try:
                    key = self.construct_object(key_node, deep=True)
                    hash(key)
                except (TypeError, yaml.YAMLError):
                    continue  # the base class reports unhashable keys
                line = key_node.start_mark.line + 1
                if key in seen:
                    raise YamlLimitError(
                        f"duplicate key {_short(key)} (first on line {seen[key]}, again on "
                        f"line {line})",
                        key_node.start_mark,
                        hint="keep one of the two; YAML does not allow repeated keys",
                    )
                seen[key] = line
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node):
        """YAML 1.2 core integers: decimal (leading zeros allowed), 0o, 0x; no sexagesimal."""
        digits = sum(c.isalnum() for c in str(node.value).lower().lstrip("+-0").lstrip("xob"))
        if digits > self._max_digits:
            raise YamlLimitError(
                f"an integer of {digits} digits (more than {self._max_digits}, max_int_digits)",
                node.start_mark,
                limit="max_int_digits",
            )
        text = str(self.construct_scalar(node)).replace("_", "")
        sign = -1 if text.startswith("-") else 1
        body = text.lstrip("+-").lower()
        if body.startswith(("0x", "0o", "0b")):
            return sign * int(body, 0)
        return sign * int(body, 10)


BoundedLoader.add_constructor(_INT_TAG, BoundedLoader.construct_yaml_int)
BoundedLoader.yaml_implicit_resolvers = {
    ch: [(tag, rx) for tag, rx in resolvers if tag not in (_FLOAT_TAG, _INT_TAG)]
    for ch, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
BoundedLoader.add_implicit_resolver(_INT_TAG, _INT_12, list("-+0123456789"))
BoundedLoader.add_implicit_resolver(_FLOAT_TAG, _FLOAT_12, list("-+0123456789."))


def _short(key) -> str:
    text = repr(key)
    return text if len(text) <= 60 else text[:57] + "..."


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
    from ._yaml_stream import stream_load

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
                f"nesting deeper than {get_int_limit('max_depth')} levels (max_depth)",
                file=file,
                element=_where(exc.problem_mark),
                hint=limit_hint("max_depth"),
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
        raise error("nesting too deep", file=file, hint=limit_hint("max_depth")) from None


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
    except RecursionError:  # pragma: no cover - the depth scan comes first
        raise error("JSON nested too deep", file=file, hint=limit_hint("max_depth")) from None
