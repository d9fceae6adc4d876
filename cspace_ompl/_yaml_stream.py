"""Building YAML data straight from parser events: no node graph, C speed when available.

PyYAML's ``load`` composes the whole document into a graph of nodes, each
with two marks, before constructing anything: about 400 bytes per node, so an
8 MB scene of 100,000 obstacles (1.6 million nodes) needed 1.2 GB and, in pure
Python, 110 s on this machine. :class:`StreamLoader` keeps PyYAML's scanner and
parser (libyaml's C ones when installed: ``yaml.CParser``) and its safe scalar
constructors and resolver, but builds the Python containers directly from the
event stream, with an explicit stack (no recursion at any depth), so memory
is that of the data itself.

The rules of :class:`~cspace_ompl._yaml.BoundedLoader` apply unchanged:
duplicate keys (with both lines), YAML 1.2 numbers, the depth cap, the node
cap counting each alias at its anchor's expanded size (checked per event, so
a bomb stops within a few dozen events), recursive aliases, the integer digit
cap, and only the tags of plain data (``str``, ``int``, ``float``, ``bool``,
``null``, ``binary``, ``timestamp``, ``map``, ``seq``). Merge keys (``<<``) keep
their meaning: explicit keys win over merged ones.

**Sinks.** ``stream_load(text, sinks={"obstacles": f})`` hands every item of
the top-level mapping's ``obstacles`` list to ``f(item, index)`` as soon as
the item is complete, and leaves that list empty in the result: a reader can
turn each item into its compact form at once, so the parsed list never exists
whole (a list with an anchor, or given by an alias, is kept as usual).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Any

import yaml
from yaml.nodes import ScalarNode

from ._yaml_rules import MERGE_TAG, BoundedLoader, YamlLimitError

__all__ = ["stream_load"]

_MAP_TAGS = (None, "!", "tag:yaml.org,2002:map")
_SEQ_TAGS = (None, "!", "tag:yaml.org,2002:seq")


class _Frame:
    __slots__ = (
        "anchor",
        "key",
        "key_line",
        "kind",
        "merges",
        "n",
        "seen",
        "sink",
        "start",
        "value",
    )

    def __init__(self, kind: str, value, anchor, start: int) -> None:
        self.kind = kind
        self.value = value
        self.anchor = anchor
        self.start = start
        self.key = _NO_KEY
        self.key_line = 0
        self.seen: dict | None = {} if kind == "map" else None
        self.merges: list | None = None
        self.sink: Callable[[Any, int], None] | None = None
        self.n = 0


_NO_KEY = object()


def _parser_class():
    if not yaml.__with_libyaml__:
        return None
    from yaml.cyaml import CParser

    return CParser


class _Rules(BoundedLoader):
    """BoundedLoader's limits, resolver and constructors, fed by another parser."""

    def __init__(self, text: str) -> None:
        super().__init__(text)
        self._memo: dict[str, Any] = {}
        self._strings: dict[str, str] = {}


def stream_load(text: str, sinks: Mapping[str, Callable[[Any, int], None]] | None = None) -> Any:
    """Load one YAML document under the bounded rules; raises PyYAML errors with marks.

    ``sinks``: top-level keys whose list items go to ``sink(item, index)`` instead
    of into the list (see the module docstring). What a sink raises propagates.
    """
    rules = _Rules(text)
    cparser = _parser_class()
    # Made before the try: a Ctrl-C while it is built must stay a KeyboardInterrupt,
    # not become an UnboundLocalError in the finally clause.
    parser = cparser(text) if cparser is not None else None
    try:
        get_event = parser.get_event if parser is not None else rules.get_event
        return _build(rules, get_event, sinks or {})
    finally:
        if parser is not None:
            parser.dispose()
        rules.dispose()


def _build(rules: _Rules, get_event, sinks: Mapping) -> Any:
    """The single document of the stream as Python data, checked event by event."""
    event = get_event()  # StreamStart
    event = get_event()
    if isinstance(event, yaml.StreamEndEvent):
        return None
    if not isinstance(event, yaml.DocumentStartEvent):  # pragma: no cover - parser guarantees
        raise YamlLimitError("expected a document", event.start_mark)
    anchors: dict[str, Any] = {}
    sizes = rules._sizes
    stack: list[_Frame] = []
    root: list = []
    while True:
        event = get_event()
        mark = event.start_mark
        kind = type(event)
        if kind is yaml.ScalarEvent:  # the common case stays inline
            rules._count(1, mark)
            if event.anchor is not None:
                sizes[event.anchor] = 1
            value = _scalar(rules, event, stack)
            if event.anchor is not None:
                anchors[event.anchor] = value
            _place(stack, root, value, mark, mark.line + 1)
        elif kind is yaml.AliasEvent:
            _place(stack, root, _alias(rules, anchors, event, mark), mark, mark.line + 1)
        elif kind is yaml.MappingStartEvent or kind is yaml.SequenceStartEvent:
            _open(rules, stack, sinks, event, kind is yaml.MappingStartEvent, mark)
        elif kind is yaml.MappingEndEvent or kind is yaml.SequenceEndEvent:
            _place(stack, root, _close(rules, anchors, stack), mark, mark.line + 1)
        elif kind is yaml.DocumentEndEvent:
            break
        else:  # pragma: no cover - nothing else occurs inside a document
            raise YamlLimitError(f"unexpected YAML event {kind.__name__}", mark)
    event = get_event()
    if not isinstance(event, yaml.StreamEndEvent):
        raise yaml.composer.ComposerError(
            "expected a single document in the stream",
            None,
            "but found another document",
            event.start_mark,
        )
    return root[0] if root else None


def _place(stack: list, root: list, value, mark, line: int) -> None:
    """Put a finished value into the open collection (or the document root)."""
    if not stack:
        root.append(value)
        return
    top = stack[-1]
    if top.kind == "seq":
        if top.sink is not None:
            top.sink(value, top.n)
            top.n += 1
            return
        top.value.append(value)
        return
    if top.key is _NO_KEY:
        try:
            hash(value)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping", None, "found unhashable key", mark
            ) from None
        top.key, top.key_line = value, line
        return
    key, top.key = top.key, _NO_KEY
    if isinstance(key, _Merge):
        items = value if isinstance(value, list) else [value]
        if not all(isinstance(m, dict) for m in items):
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping",
                None,
                "expected a mapping or list of mappings for merging",
                mark,
            )
        top.merges = (top.merges or []) + items
        return
    if key in top.seen:
        raise YamlLimitError(
            f"duplicate key {_short(key)} (first on line {top.seen[key]}, again on "
            f"line {top.key_line})",
            mark,
            hint="keep one of the two; YAML does not allow repeated keys",
        )
    top.seen[key] = top.key_line
    top.value[key] = value


def _alias(rules: _Rules, anchors: dict, event, mark):
    """The anchored value, counted at its expanded size (recursion refused)."""
    sizes = rules._sizes
    if event.anchor not in anchors:
        if event.anchor in sizes:  # an anchor still being built
            raise YamlLimitError(
                f"alias *{event.anchor} is used inside its own anchor (a recursive "
                "structure), which is refused",
                mark,
                hint="write the data out without self-reference",
            )
        raise yaml.composer.ComposerError(
            None, None, f"found undefined alias {event.anchor!r}", mark
        )
    size = sizes[event.anchor]
    rules._alias_nodes += size
    rules._count(size, mark, alias=True)
    return anchors[event.anchor]


def _open(rules: _Rules, stack: list, sinks: Mapping, event, is_map: bool, mark) -> None:
    """Start a mapping or sequence: tag, depth and node checks, and the sink of a
    top-level list named in ``sinks``."""
    if event.tag not in (_MAP_TAGS if is_map else _SEQ_TAGS):
        raise yaml.constructor.ConstructorError(
            None,
            None,
            f"could not determine a constructor for the tag {event.tag!r}",
            mark,
        )
    if len(stack) + 1 > rules._max_depth:
        raise YamlLimitError(
            f"nesting deeper than {rules._max_depth} levels (max_depth)",
            mark,
            limit="max_depth",
        )
    rules._count(1, mark)
    if event.anchor is not None:
        rules._sizes[event.anchor] = None  # in progress
    frame = _Frame("map" if is_map else "seq", {} if is_map else [], event.anchor, rules._nodes)
    if (
        sinks
        and not is_map
        and event.anchor is None
        and len(stack) == 1
        and stack[0].kind == "map"
        and isinstance(stack[0].key, str)
    ):
        frame.sink = sinks.get(stack[0].key)
    stack.append(frame)


def _close(rules: _Rules, anchors: dict, stack: list):
    """Finish the innermost collection: apply merges, record its anchor's size."""
    frame = stack.pop()
    value = frame.value
    if frame.merges:
        for merged in frame.merges:
            for k, v in merged.items():
                if k not in frame.seen:
                    frame.seen[k] = 0
                    value[k] = v
    if frame.anchor is not None:
        rules._sizes[frame.anchor] = rules._nodes - frame.start + 1
        anchors[frame.anchor] = value
    return value


class _Merge:
    """The ``<<`` key of a mapping (a merge), distinct from the string ``'<<'``."""

    __slots__ = ()

    def __hash__(self) -> int:
        return id(self)


# Plain decimal numbers, which every implicit resolver before the float and int
# ones refuses, so they resolve to these tags; read with float() / int() directly
# (equal to the YAML 1.2 constructors' result for them: no "_", at most 18 digits).
_PLAIN_FLOAT = re.compile(
    r"[-+]?(?:[0-9]+\.[0-9]*(?:[eE][-+]?[0-9]+)?|[0-9]+[eE][-+]?[0-9]+|\.[0-9]+(?:[eE][-+]?[0-9]+)?)\Z"
)
_PLAIN_INT = re.compile(r"[-+]?[0-9]{1,18}\Z")
#: Resolved plain scalars other than numbers (keys, kinds, names) kept per load,
#: up to this many distinct texts.
_MEMO_MAX = 4096


def _scalar(rules: _Rules, event, stack: list[_Frame]):
    tag = event.tag
    text = event.value
    plain = tag is None and event.implicit[0]
    if plain:
        if _PLAIN_FLOAT.match(text):
            return float(text)
        if _PLAIN_INT.match(text):
            return int(text)
        memo = rules._memo
        if text in memo:
            return memo[text]
    if tag is None or tag == "!":
        tag = rules.resolve(ScalarNode, text, event.implicit)
    if tag == MERGE_TAG and stack and stack[-1].kind == "map" and stack[-1].key is _NO_KEY:
        return _Merge()
    constructor = rules.yaml_constructors.get(tag)
    if constructor is None:
        raise yaml.constructor.ConstructorError(
            None, None, f"could not determine a constructor for the tag {tag!r}", event.start_mark
        )
    node = ScalarNode(tag, text, event.start_mark, event.end_mark, event.style)
    value = constructor(rules, node)
    strings = rules._strings
    if type(value) is str and len(value) <= 64:
        # keys and kinds repeat in every obstacle: one object each (a per-load table,
        # not sys.intern, whose table would keep 1e5 unique names alive)
        if value in strings:
            value = strings[value]
        elif len(strings) < _MEMO_MAX:
            strings[value] = value
    if plain and tag != MERGE_TAG and len(rules._memo) < _MEMO_MAX:
        rules._memo[text] = value  # str, bool, None or a timestamp: immutable
    return value


def _short(key) -> str:
    text = repr(key)
    return text if len(text) <= 60 else text[:57] + "..."
