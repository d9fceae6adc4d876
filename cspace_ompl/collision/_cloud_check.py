"""FCL's verdicts for a robot shape against one world row, point clouds included.

A point cloud row has no single FCL object (its ``world.objects[m]`` is a
:class:`~._world.CloudRow`): its elements near the shape are tested one by
one (see :meth:`~._cloud.CloudShape.collides`), selected by the shape's sphere
cover as the fast path packs it (its outer spheres, placed where FCL's object
is), or by its bounding sphere without a fast path. Every other row is one
``fcl.collide`` / ``fcl.distance`` call, as before.
"""

from __future__ import annotations

import numpy as np

from ._world import CloudRow

__all__ = ["cloud_rows", "collides_row", "cover", "distance_row"]


def cover(chk, g: int) -> tuple[np.ndarray, np.ndarray]:
    """World balls (k, 3), (k,) covering robot shape g where its FCL object is."""
    obj = chk.objects[g]
    R = np.asarray(obj.getRotation(), dtype=float)
    t = np.asarray(obj.getTranslation(), dtype=float)
    fast = chk._fast
    if fast is not None and g < fast.G:
        a, b = int(fast.starts[0, g]), int(fast.starts[0, g + 1])
        so = fast.so[a:b]
        if len(so):
            return so[:, :3] @ R.T + t, so[:, 3] * (1 + 1e-9) + 1e-9
    shape = chk.shapes[g]
    return (R @ shape.center + t)[None], np.array([shape.radius * (1 + 1e-9) + 1e-9])


def collides_row(chk, g: int, m: int) -> bool:
    """Does placed robot shape g touch world row m (FCL's verdict)?"""
    world = chk.world
    if world.cloud_shape(m) is None:
        fcl = chk._fcl
        return bool(
            fcl.collide(chk.objects[g], world.objects[m], chk._request, fcl.CollisionResult())
        )
    fast = chk._fast
    hits = fast.cloud_hits(g, m) if fast is not None else None
    if hits is not None:  # the elements the fast path could not separate: FCL on those
        return world.cloud_shape(m).collides_elements(chk.objects[g], hits, chk._request)
    centres, radii = cover(chk, g)
    return world.collides(m, chk.objects[g], chk._request, centres, radii)


def distance_row(chk, g: int, m: int, request) -> float:
    """FCL's distance from placed robot shape g to world row m (<= 0: touching)."""
    world = chk.world
    centres, radii = cover(chk, g)
    c = centres.mean(axis=0)
    r = float(np.max(np.linalg.norm(centres - c, axis=1) + radii))
    return world.distance(m, chk.objects[g], request, c, r)


def cloud_rows(world) -> list[int]:
    """The rows whose objects are :class:`CloudRow` (not in the world's broad phase)."""
    return [m for m in range(len(world)) if isinstance(world.objects[m], CloudRow)]
