"""Obstacle lists of parsed scene files, consumed into a compact :class:`ObstacleTable`.

A parsed YAML obstacle (a mapping of lists of numbers) costs several hundred
bytes of Python objects; a built :class:`~cspace_ompl.collision.Obstacle` as
many again. The readers therefore never hold either list whole: each parsed
item is dropped from its list as soon as it is read (:func:`consume`), and each
obstacle built from it is copied into the table at once (:func:`read_obstacles`).
At 1e5 obstacles the peak memory of a load is then that of the parsed file
plus the table, instead of the parsed file plus 1e5 objects plus the world
(``benchmarks/bench_scene_memory.py`` measures it).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Any

from .._limits import get_int_limit, limit_hint
from ..collision._obstacle_table import ObstacleTable
from ..errors import SceneError
from ._fields import as_list

__all__ = ["ObstacleTable", "consume", "read_obstacles"]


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
    data: Mapping, key: str, file, build: Callable[[Any, int], Any], path: str | None = None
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

    Raises
    ------
    SceneError
        Not a list, more than ``max_obstacles`` items, or what ``build`` raises.
    """
    raw = data.get(key, [])
    items = raw if isinstance(raw, list) else as_list(raw, path or key, file)
    cap = get_int_limit("max_obstacles")
    if len(items) > cap:
        raise SceneError(
            f"more than {cap:,} obstacles (max_obstacles)",
            file=file,
            element=path or key,
            hint=limit_hint("max_obstacles"),
        )
    table = ObstacleTable()
    for i, item in consume(items):
        table.append(build(item, i))
    return table
