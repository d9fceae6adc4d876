"""The static environment: obstacles, their padded shapes and FCL objects.

A world stores its obstacles as compact arrays (:class:`ObstacleTable`) and
computes every obstacle's padded size and world-frame bounds with array
operations. FCL objects are made only when a check asks for one (the fast
path's candidates, a pairwise check, a clearance), and one FCL geometry is
shared by all obstacles of the same kind and padded size. The broad-phase
structure (FCL's dynamic AABB tree, used by the NumPy mode for large worlds)
is built on first use and then reused, since the obstacles never move.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator, Sequence

import numpy as np

from ..errors import SceneError
from ._obstacle import Obstacle
from ._obstacle_table import KIND_NAMES, ObstacleTable
from ._shapes import (
    Shape,
    fcl_transform,
    primitive_dims,
    primitive_geometry,
)
from ._world_arrays import check_obstacles, check_table, padded_arrays

__all__ = ["Obstacle", "ObstacleTable", "World"]


class World:
    """A set of static obstacles, with FCL objects and a broad phase made on demand.

    Parameters
    ----------
    obstacles : sequence of Obstacle, or ObstacleTable
        May be empty: an empty world collides with nothing. A table is used as
        is (readers build one, so no list of ``Obstacle`` objects is held).
    padding : float
        Inflates every obstacle (see :mod:`cspace_ompl.collision._shapes`).

    Attributes
    ----------
    obstacles : ObstacleTable
        A read-only sequence of :class:`Obstacle`.
    names : list of str
    shapes : sequence of Shape
        The padded shapes, built on access (their FCL geometry on first use).
    objects : sequence of fcl.CollisionObject
        Built on first access of each, then kept.
    manager : fcl.DynamicAABBTreeCollisionManager
        Over every object; built on first access.
    aabb_lo, aabb_hi : ndarray (M, 3)
        World-frame axis-aligned bounds of every obstacle.
    """

    def __init__(self, obstacles: Sequence[Obstacle] = (), padding: float = 0.0) -> None:
        if isinstance(padding, bool) or not isinstance(padding, (int, float, np.number)):
            raise SceneError(f"obstacle padding {padding!r} is not a number")
        if not np.isfinite(padding) or padding < 0:
            raise SceneError(f"obstacle padding {padding} must be >= 0")
        if isinstance(obstacles, ObstacleTable):
            table = check_table(obstacles)  # count and magnitude caps, vectorised
        else:
            table = ObstacleTable(check_obstacles(obstacles))  # types, count, magnitudes
        table.seal()  # its arrays are the world's from now on
        self.obstacles = table
        names = table.names
        if len(set(names)) != len(names):
            dup = sorted(n for n, c in Counter(names).items() if c > 1)
            raise SceneError(
                f"obstacle names {dup} are used twice", hint="give every obstacle a unique name"
            )
        self.names = names
        self.padding = float(padding)

        self._kind, self._pose = table.arrays()[0], table.arrays()[2]
        self._mesh_shapes = {i: table.mesh(i).shape(padding) for i in table._meshes}
        self._dims, self.aabb_lo, self.aabb_hi = padded_arrays(table, padding, self._mesh_shapes)
        self._geoms: dict[tuple, object] = {}
        self._objects: dict[int, object] = {}
        self._index: dict[int, int] = {}
        self._manager = None
        self.shapes = _Shapes(self)
        self.objects = _Objects(self)

    def __len__(self) -> int:
        return len(self.names)

    def name_of(self, obj) -> str:
        """The obstacle name of an FCL object of this world."""
        i = self._index.get(id(obj))
        return self.names[i] if i is not None else "?"

    @property
    def manager(self):
        """FCL's dynamic AABB tree over every obstacle (built on first access)."""
        if self._manager is None:
            import fcl

            manager = fcl.DynamicAABBTreeCollisionManager()
            if len(self):
                manager.registerObjects(list(self.objects))
            manager.setup()
            self._manager = manager
        return self._manager

    # -- made on demand ----------------------------------------------------------------
    def _shape(self, m: int) -> Shape:
        if m in self._mesh_shapes:
            return self._mesh_shapes[m]
        kind = KIND_NAMES[self._kind[m]]
        dims, radius = primitive_dims(kind, self.obstacles.sizes_of(m), self.padding)
        return _WorldShape(self, m, kind, self._pose[m], np.zeros(3), radius, size=dims)

    def _geometry(self, m: int):
        """The FCL geometry of obstacle ``m``, shared between equal kinds and sizes."""
        if m in self._mesh_shapes:
            return self._mesh_shapes[m].geometry
        kind = KIND_NAMES[self._kind[m]]
        dims, _ = primitive_dims(kind, self.obstacles.sizes_of(m), self.padding)
        key = (kind, dims)
        geom = self._geoms.get(key)
        if geom is None:
            geom = self._geoms[key] = primitive_geometry(kind, dims)
        return geom

    def _object(self, m: int):
        obj = self._objects.get(m)
        if obj is None:
            import fcl

            obj = fcl.CollisionObject(self._geometry(m), fcl_transform(self._pose[m]))
            self._objects[m] = obj
            self._index[id(obj)] = m
        return obj


class _WorldShape(Shape):
    """A world :class:`Shape` whose FCL geometry is looked up on first use."""

    def __init__(self, world: World, m: int, *args, **kw) -> None:
        self._world, self._m = world, m
        super().__init__(args[0], None, *args[1:], **kw)

    @property
    def geometry(self):
        if self._geometry is None:
            self._geometry = self._world._geometry(self._m)
        return self._geometry

    @geometry.setter
    def geometry(self, value) -> None:
        self._geometry = value


class _Lazy(Sequence):
    """A read-only sequence whose items a world makes on access."""

    def __init__(self, world: World) -> None:
        self._world = world

    def __len__(self) -> int:
        return len(self._world)

    def __getitem__(self, m):
        if isinstance(m, slice):
            return [self[j] for j in range(*m.indices(len(self)))]
        n = len(self)
        m = int(m)
        if m < 0:
            m += n
        if not 0 <= m < n:
            raise IndexError("obstacle index out of range")
        return self._make(m)

    def __iter__(self) -> Iterator:
        for m in range(len(self)):
            yield self._make(m)


class _Shapes(_Lazy):
    def _make(self, m: int) -> Shape:
        return self._world._shape(m)


class _Objects(_Lazy):
    def _make(self, m: int):
        return self._world._object(m)
