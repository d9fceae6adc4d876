"""The rules of the bounded YAML loader: :class:`BoundedLoader` and its error.

See :mod:`cspace_ompl._yaml` for what the rules are. They live here so that the
event-stream loader (:mod:`._yaml_stream`), which subclasses the loader, and
:func:`cspace_ompl._yaml.load_yaml`, which calls that stream loader, do not import
each other.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from ._limits import get_int_limit, limit_hint

__all__ = ["MERGE_TAG", "BoundedLoader", "YamlLimitError"]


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
MERGE_TAG = "tag:yaml.org,2002:merge"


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
                if key_node.tag == MERGE_TAG:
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
