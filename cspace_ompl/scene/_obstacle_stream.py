"""Obstacle lists of parsed scene files, consumed into a compact :class:`ObstacleTable`.

A parsed YAML obstacle (a mapping of lists of numbers) costs several hundred
bytes of Python objects; a built :class:`~cspace_ompl.collision.Obstacle` as
many again. The readers therefore never hold either list whole:

* the project format streams its top-level ``obstacles:`` list: an
  :class:`ObstacleSink` given to the YAML loader builds each obstacle as soon
  as its mapping is parsed and copies it into the table, so the parsed list
  never exists (:mod:`cspace_ompl._yaml_stream`);
* whatever is left in a parsed list (a list given by an alias; the MoveIt
  format, whose objects need the robot state's frames first) is consumed:
  each item is dropped from its list as soon as it is read (:func:`consume`).

``benchmarks/bench_scene_memory.py`` measures the peak memory per byte of file.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Any

from .._limits import get_int_limit, limit_hint
from ..collision._obstacle_table import ObstacleTable
from ..errors import SceneError
from ._fields import as_list

__all__ = ["ObstacleSink", "ObstacleTable", "consume", "read_obstacles"]


class ObstacleSink:
    """A YAML sink (``sink(item, index)``) that builds each obstacle into a table.

    Parameters
    ----------
    build : callable ``(item, index) -> Obstacle``
    file : str
        For errors.
    key : str
        The list's key, for errors.
    """

    def __init__(self, build: Callable[[Any, int], Any], file, key: str = "obstacles") -> None:
        self.build, self.file, self.key = build, file, key
        self.table = ObstacleTable()
        self.cap = get_int_limit("max_obstacles")

    def __call__(self, item, i: int) -> None:
        if i >= self.cap:
            _too_many(self.cap, self.file, self.key)
        self.table.append(self.build(item, i))


def _too_many(cap: int, file, where: str):
    raise SceneError(
        f"more than {cap:,} obstacles (max_obstacles)",
        file=file,
        element=where,
        hint=limit_hint("max_obstacles"),
    )


def consume(items: list, *originals) -> Iterator[tuple[int, Any]]:
    """``(i, item)`` of ``items``, each item dropped from ``items`` once handed out.

    ``originals``: further lists holding the same items (the parsed document's
    own list when ``items`` is a checked copy), cleared the same way. A list
    that is not a ``list`` (a tuple) is read without being cleared.
    """
    lists = [x for x in (items, *originals) if isinstance(x, list)]
    for i in range(len(items)):
        v = items[i]
        for x in lists:
            if i < len(x):
                x[i] = None
        yield i, v
        del v


def read_obstacles(
    data: Mapping,
    key: str,
    file,
    build: Callable[[Any, int], Any],
    path: str | None = None,
    sink: ObstacleSink | None = None,
) -> ObstacleTable:
    """The obstacles of ``data[key]`` (a list; missing is empty) as a table.

    Parameters
    ----------
    data : mapping
        The parsed document (or block); its ``key`` list is consumed (its items
        become None).
    key : str
    file : str
        For errors.
    build : callable ``(item, index) -> Obstacle``
        Validates one parsed item.
    path : str, optional
        The list's key path in errors (default ``key``).
    sink : ObstacleSink, optional
        The sink the file was read with: its table, then any items left.

    Raises
    ------
    SceneError
        Not a list, more than ``max_obstacles`` items, or what ``build`` raises.
    """
    raw = data.get(key, [])
    items = raw if isinstance(raw, list) else as_list(raw, path or key, file)
    table = sink.table if sink is not None else ObstacleTable()
    cap = get_int_limit("max_obstacles")
    if len(table) + len(items) > cap:
        _too_many(cap, file, path or key)
    start = len(table)
    for i, item in consume(items):
        table.append(build(item, start + i))
    return table
