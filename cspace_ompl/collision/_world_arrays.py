"""A world's per-obstacle numbers as arrays: caps, padded sizes and bounds.

The formulas are those of :func:`~cspace_ompl.collision._shapes.primitive_dims`
and :meth:`~cspace_ompl.collision._shapes.Shape.world_aabb`, applied to all M
obstacles at once (``tests/test_hardening_world.py`` checks that the results
are bitwise those of the per-obstacle code):

==========================  ========================================================
kind                        bounds of an obstacle at rotation R, translation t
==========================  ========================================================
box of padded edges d       ``t ± |R| d/2``
sphere of radius r          ``t ± r``
cylinder, capsule, cone     ``min/max(t ± R[:, 2] l/2) ∓ r`` (radius r, length l)
mesh                        bounds of its placed vertices
==========================  ========================================================
"""

from __future__ import annotations

import numpy as np

from .._limits import get_int_limit, get_limit, limit_hint
from ..errors import InputError, SceneError
from ._obstacle_table import KIND_CODES, ObstacleTable

__all__ = ["check_obstacles", "check_table", "padded_arrays", "padded_rows"]


def check_table(table: ObstacleTable) -> ObstacleTable:
    """Apply ``max_obstacles`` and ``max_coordinate`` to a table; return it.

    Raises
    ------
    SceneError
        Too many obstacles, or a size or position beyond ``max_coordinate``
        (the first such obstacle is named, as :func:`check_obstacles`
        does for a list).
    """
    cap_n = get_int_limit("max_obstacles")
    if len(table) > cap_n:
        raise SceneError(
            f"more than {cap_n:,} obstacles (max_obstacles)",
            element="obstacles",
            hint=limit_hint("max_obstacles"),
        )
    if not len(table):
        return table
    cap = get_limit("max_coordinate")
    _, size, pose = table.arrays()
    big_size = np.abs(size).max(axis=1) > cap
    big_pos = np.abs(pose[:, :3, 3]).max(axis=1) > cap
    bad = np.flatnonzero(big_size | big_pos)
    if len(bad):
        i = int(bad[0])
        o = table[i]
        what = f"size {list(o.size)}" if big_size[i] else f"position {o.pose[:3, 3].tolist()}"
        raise SceneError(
            f"{what} is beyond the {cap:g} m limit (max_coordinate)",
            element=f"obstacle '{o.name}'",
            hint="check the units, or " + limit_hint("max_coordinate"),
        )
    return table


def padded_arrays(table: ObstacleTable, padding, mesh_shapes: dict):
    """``(dims (M, 3), aabb_lo (M, 3), aabb_hi (M, 3))`` of a table's padded obstacles.

    ``dims``: box (x, y, z); sphere (r, 0, 0); cylinder, capsule, cone
    (radius, length, 0); meshes 0. ``padding`` is one number or one per
    obstacle (M,). ``mesh_shapes`` maps mesh indices to their padded
    :class:`Shape` (their bounds come from its vertices).
    """
    kind, size, pose = table.arrays()
    pad = np.broadcast_to(np.asarray(padding, dtype=float), (len(table),))
    dims, lo, hi = padded_rows(kind, size, pose, pad)
    for m, shape in mesh_shapes.items():
        lo[m], hi[m] = shape.world_aabb()
    return dims, lo, hi


def padded_rows(kind: np.ndarray, size: np.ndarray, pose: np.ndarray, pad: np.ndarray):
    """:func:`padded_arrays` of some rows: kind (n,), size (n, 3), pose (n, 4, 4),
    padding (n,). Mesh rows are left 0 (their bounds come from their shapes)."""
    M = len(kind)
    dims = np.zeros((M, 3))
    lo = np.zeros((M, 3))
    hi = np.zeros((M, 3))
    rot, t = pose[:, :3, :3], pose[:, :3, 3]
    box = kind == KIND_CODES["box"]
    if box.any():
        d = size[box] + 2 * pad[box, None]
        dims[box] = d
        ext = (np.abs(rot[box]) @ (d / 2)[..., None])[..., 0]
        lo[box], hi[box] = t[box] - ext, t[box] + ext
    sphere = kind == KIND_CODES["sphere"]
    if sphere.any():
        r = size[sphere, 0] + pad[sphere]
        dims[sphere, 0] = r
        lo[sphere], hi[sphere] = t[sphere] - r[:, None], t[sphere] + r[:, None]
    for name, grow in (("cylinder", 2.0), ("cone", 2.0), ("capsule", 0.0)):
        sel = kind == KIND_CODES[name]
        if not sel.any():
            continue
        p = pad[sel]
        r = size[sel, 0] + p
        length = size[sel, 1] + grow * p if grow else size[sel, 1]
        dims[sel, 0], dims[sel, 1] = r, length
        axis = rot[sel][:, :, 2] * (length / 2)[:, None]
        a, b = t[sel] - axis, t[sel] + axis
        lo[sel] = np.minimum(a, b) - r[:, None]
        hi[sel] = np.maximum(a, b) + r[:, None]
    return dims, lo, hi


def check_obstacles(obstacles) -> list:
    """Validate a world's obstacle list; return it as a list.

    Raises
    ------
    InputError
        Not a sequence of Obstacle objects.
    SceneError
        Too many obstacles, or a size or position beyond ``max_coordinate``.
    """
    from ._obstacle import Obstacle

    if isinstance(obstacles, (str, bytes)) or not hasattr(obstacles, "__iter__"):
        raise InputError(
            f"obstacles must be a sequence of Obstacle, got {type(obstacles).__name__}",
            hint="World([Obstacle('box', 'box', (1, 1, 1)), ...])",
        )
    cap_n = get_int_limit("max_obstacles")
    items = []
    for i, o in enumerate(obstacles):
        if i >= cap_n:
            raise SceneError(
                f"more than {cap_n:,} obstacles (max_obstacles)",
                element="obstacles",
                hint=limit_hint("max_obstacles"),
            )
        if not isinstance(o, Obstacle):
            raise InputError(
                f"obstacle {i} is {type(o).__name__}, not an Obstacle",
                element=f"obstacles[{i}]",
                hint="build obstacles with cspace_ompl.collision.Obstacle",
            )
        items.append(o)
    cap = get_limit("max_coordinate")
    for o in items:
        size = np.abs(np.asarray(o.size, dtype=float))
        where = np.abs(np.asarray(o.pose, dtype=float)[:3, 3])
        if size.size and float(size.max()) > cap:
            raise SceneError(
                f"size {list(o.size)} is beyond the {cap:g} m limit (max_coordinate)",
                element=f"obstacle '{o.name}'",
                hint="check the units, or " + limit_hint("max_coordinate"),
            )
        if float(where.max()) > cap:
            raise SceneError(
                f"position {o.pose[:3, 3].tolist()} is beyond the {cap:g} m limit (max_coordinate)",
                element=f"obstacle '{o.name}'",
                hint="check the units, or " + limit_hint("max_coordinate"),
            )
    return items
