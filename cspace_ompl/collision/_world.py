"""The environment: obstacles, their padded shapes and FCL objects, editable by name.

A world stores its obstacles as compact arrays (:class:`ObstacleTable`) and
computes every obstacle's padded size and world-frame bounds with array
operations. FCL objects are made only when a check asks for one (the fast
path's candidates, a pairwise check, a clearance), and one FCL geometry is
shared by all obstacles of the same kind and padded size. The broad-phase
structure (FCL's dynamic AABB tree, used by the NumPy mode for large worlds)
is built on first use, and again after an edit.

**Edits.** :meth:`World.add`, :meth:`World.remove`, :meth:`World.move` and
:meth:`World.set_padding` change one obstacle by name, in O(1) arrays work:
its row, its bounds, its FCL object. Every edit increments :attr:`World.version`
and logs the rows it touched (:meth:`World.changes_since`), so a
:class:`~cspace_ompl.collision.RobotChecker` built on the world refreshes just
those rows of its compiled fast path at its next check. A removal moves the
last obstacle into the freed row: names are an obstacle's identity, indices
are not stable across edits.

**Edits and queries.** All checkers of a world share the world's lock with its
edits, so an edit from another thread waits for the check in progress and is
seen by the next one. A *query* -- ``plan()``, ``validate_path``, or any block
under :meth:`World.pinned` -- pins the world: an edit while it is pinned is
refused with :class:`WorldBusyError` (from any thread, PRM's planner threads
included), so a plan never sees the world change under it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import threading
from bisect import bisect_right
from collections import Counter
from collections.abc import Iterator, Sequence

import numpy as np

from .._checks import check_int
from ..errors import InputError, SceneError
from ._cloud import CloudShape
from ._obstacle import Obstacle
from ._obstacle_table import KIND_NAMES, WHOLE_KINDS, ObstacleTable
from ._shapes import (
    Shape,
    fcl_transform,
    primitive_dims,
    primitive_geometry,
)
from ._world_arrays import check_obstacles, check_table, padded_arrays, padded_rows

__all__ = ["Obstacle", "ObstacleTable", "World", "WorldBusyError"]

#: Edits a world remembers row by row; a checker further behind refreshes every row.
EDIT_LOG = 4096


class WorldBusyError(InputError):
    """An edit of a world while a query (a plan, a validation) is using it."""


class World:
    """A set of obstacles, editable by name, with FCL objects and a broad phase made on demand.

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
        A read-only sequence of :class:`Obstacle` (edited in place by the world).
    names : list of str
    shapes : sequence of Shape
        The padded shapes, built on access (their FCL geometry on first use).
    objects : sequence of fcl.CollisionObject
        Built on first access of each, then kept (an edit replaces the edited one).
    manager : fcl.DynamicAABBTreeCollisionManager
        Over every object; built on first access (and after an edit).
    aabb_lo, aabb_hi : ndarray (M, 3)
        World-frame axis-aligned bounds of every obstacle (read-only views:
        read them again after an edit).
    version : int
        Incremented by every edit.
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
        self._where = {n: i for i, n in enumerate(names)}
        if len(self._where) != len(names):
            dup = sorted(n for n, c in Counter(names).items() if c > 1)
            raise SceneError(
                f"obstacle names {dup} are used twice", hint="give every obstacle a unique name"
            )
        self.names = names
        self.padding = float(padding)
        M = len(table)
        self._own = np.zeros(M)  # each obstacle's own padding, on top of the world's
        self._mesh_shapes = {i: table.mesh(i).shape(padding) for i in table._meshes}
        self._dims, self._lo, self._hi = padded_arrays(table, padding, self._mesh_shapes)
        self._geoms: dict[tuple, object] = {}
        self._objects: dict[int, object] = {}
        self._index: dict[int, int] = {}
        self._manager = None
        self.shapes = _Shapes(self)
        self.objects = _Objects(self)
        self.version = 0
        self._log_versions: list[int] = []  # (version, row) of recent edits
        self._log_rows: list[int] = []
        self._log_floor = 0  # every edit after this version is in the log
        self._lock = threading.RLock()
        self._pins = 0

    def __len__(self) -> int:
        return len(self.names)

    def __contains__(self, name) -> bool:
        return name in self._where

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state["_lock"] = None
        state["_pins"] = 0
        state["_manager"] = None
        state["_objects"], state["_index"], state["_geoms"] = {}, {}, {}
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._lock = threading.RLock()
        self.shapes, self.objects = _Shapes(self), _Objects(self)

    @property
    def aabb_lo(self) -> np.ndarray:
        return self._ro(self._lo)

    @aabb_lo.setter
    def aabb_lo(self, value) -> None:  # a subclass may set its own bounds
        self._lo = self._rows(value)

    @property
    def aabb_hi(self) -> np.ndarray:
        return self._ro(self._hi)

    @aabb_hi.setter
    def aabb_hi(self, value) -> None:
        self._hi = self._rows(value)

    def _rows(self, value) -> np.ndarray:
        out = np.zeros((len(self._own), 3))
        out[: len(self)] = np.asarray(value, dtype=float).reshape(len(self), 3)
        return out

    def _ro(self, a: np.ndarray) -> np.ndarray:
        v = a[: len(self)]
        v.setflags(write=False)
        return v

    def name_of(self, obj) -> str:
        """The obstacle name of an FCL object of this world."""
        i = self._index.get(id(obj))
        return self.names[i] if i is not None else "?"

    def index(self, name: str) -> int:
        """The row of obstacle ``name`` (rows change when obstacles are removed)."""
        i = self._where.get(name) if isinstance(name, str) else None
        if i is None:
            raise InputError(
                f"the world has no obstacle named {name!r}",
                hint=_names_hint(self.names),
            )
        return i

    def obstacle(self, name: str) -> Obstacle:
        """A copy of obstacle ``name`` (its pose, size and kind as they are now)."""
        return self.obstacles[self.index(name)]

    def own_padding(self, name: str) -> float:
        """Obstacle ``name``'s own padding (m), on top of the world's :attr:`padding`."""
        return float(self._own[self.index(name)])

    @property
    def manager(self):
        """FCL's dynamic AABB tree over every obstacle (built on first access)."""
        with self._lock:
            if self._manager is None:
                import fcl

                manager = fcl.DynamicAABBTreeCollisionManager()
                objs = [o for o in self.objects if not isinstance(o, CloudRow)]
                if objs:  # point clouds are checked by collides() (CloudRow)
                    manager.registerObjects(objs)
                manager.setup()
                self._manager = manager
            return self._manager

    # -- edits -----------------------------------------------------------------------
    def add(self, obstacle: Obstacle, padding: float = 0.0) -> int:
        """Add ``obstacle`` (its own ``padding`` on top of the world's); returns its row.

        Raises
        ------
        InputError
            Not an Obstacle, a name already in the world, a bad padding.
        SceneError
            A size or position beyond ``max_coordinate``, or ``max_obstacles`` reached.
        WorldBusyError
            A query is using the world.
        """
        if not isinstance(obstacle, Obstacle):
            raise InputError(
                f"World.add takes an Obstacle, got {type(obstacle).__name__}",
                hint="World.add(Obstacle('box', 'box', (0.1, 0.1, 0.1), pose))",
            )
        pad = _own_padding(padding)
        with self._lock:
            self._editable("add")
            if obstacle.name in self._where:
                raise InputError(
                    f"the world already has an obstacle named '{obstacle.name}'",
                    hint="remove it first, move it, or give the new one another name",
                )
            check_obstacles([obstacle])
            from .._limits import get_int_limit, limit_hint

            if len(self) + 1 > get_int_limit("max_obstacles"):
                raise SceneError(
                    f"more than {get_int_limit('max_obstacles'):,} obstacles (max_obstacles)",
                    element="obstacles",
                    hint=limit_hint("max_obstacles"),
                )
            m = len(self)
            self.obstacles._owner_put(m, obstacle)
            self._where[obstacle.name] = m
            self._grow(m + 1)
            self._own[m] = pad
            self._refresh_row(m)
            self._edited(m)
            return m

    def remove(self, name: str) -> Obstacle:
        """Remove obstacle ``name``; returns it (the last obstacle takes its row)."""
        with self._lock:
            self._editable("remove")
            m = self.index(name)
            removed = self.obstacles[m]
            last = len(self) - 1
            self._drop_object(m)
            self._drop_object(last)
            self.obstacles._owner_swap_remove(m)
            del self._where[name]
            mesh = self._mesh_shapes.pop(last, None)
            self._mesh_shapes.pop(m, None)
            if m != last:
                self._where[self.names[m]] = m
                for a in (self._own, self._dims, self._lo, self._hi):
                    a[m] = a[last]
                if mesh is not None:
                    self._mesh_shapes[m] = mesh
            self._edited(m, last)
            return removed

    def move(self, name: str, pose) -> None:
        """Set obstacle ``name``'s pose (4, 4) in the world frame."""
        T = _pose_matrix(pose, name)
        with self._lock:
            self._editable("move")
            m = self.index(name)
            self.obstacles._owner_set_pose(m, T)
            shape = self._mesh_shapes.get(m)
            if shape is not None:
                self._mesh_shapes[m] = dataclasses.replace(shape, local=T)
            obj = self._objects.get(m)
            self._refresh_row(m, keep_mesh=True)
            if obj is not None:  # same geometry, new place
                obj.setTransform(fcl_transform(T))
            self._manager = None
            self._edited(m)

    def set_padding(self, name: str, padding: float) -> None:
        """Set obstacle ``name``'s own padding (m, >= 0), added to the world's padding."""
        pad = _own_padding(padding)
        with self._lock:
            self._editable("set_padding")
            m = self.index(name)
            self._own[m] = pad
            self._drop_object(m)
            self._mesh_shapes.pop(m, None)
            self._refresh_row(m)
            self._edited(m)

    @contextlib.contextmanager
    def pinned(self, what: str = "a query"):
        """Refuse edits (:class:`WorldBusyError`) while the block runs; yields the version.

        ``plan()`` and ``validate_path`` pin the world of their checker, so a
        path is planned and checked against one world. Pins nest and may come
        from several threads.
        """
        with self._lock:
            self._pins += 1
            self._pinned_by = what
        try:
            yield self.version
        finally:
            with self._lock:
                self._pins -= 1

    def changes_since(self, version: int):
        """The rows edited after ``version`` (a set; rows may now be past the end),
        or None if the log no longer reaches back that far (refresh every row)."""
        version = check_int(version, "version")
        if version == self.version:
            return set()
        if version > self.version or version < self._log_floor:
            return None
        k = bisect_right(self._log_versions, version)
        return set(self._log_rows[k:])

    def copy(self) -> World:
        """An independent world with the same obstacles and paddings (a snapshot)."""
        with self._lock:
            out = World(ObstacleTable(iter(self.obstacles)), padding=self.padding)
            for name in self.names:
                pad = self._own[self._where[name]]
                if pad:
                    out.set_padding(name, float(pad))
            return out

    # -- edit helpers ------------------------------------------------------------------
    def _editable(self, what: str) -> None:
        if self._pins:
            raise WorldBusyError(
                f"World.{what}: the world is in use by {getattr(self, '_pinned_by', 'a query')}",
                hint="edit the world between queries: after plan() or validate_path() "
                "returns (a planner thread is still running)",
            )

    def _edited(self, *rows: int) -> None:
        self.version += 1
        self._manager = None
        for r in rows:
            self._log_versions.append(self.version)
            self._log_rows.append(r)
        if len(self._log_versions) > 2 * EDIT_LOG:
            cut = len(self._log_versions) - EDIT_LOG
            v = self._log_versions[cut]
            # a version whose rows were cut in two is no longer fully logged
            self._log_floor = v if self._log_versions[cut - 1] == v else v - 1
            del self._log_versions[:cut]
            del self._log_rows[:cut]

    def _grow(self, M: int) -> None:
        if M <= len(self._own):
            return
        cap = M + max(16, M // 2)
        self._own = np.concatenate([self._own, np.zeros(cap - len(self._own))])
        self._dims, self._lo, self._hi = (
            np.concatenate([a, np.zeros((cap - len(a), 3))])
            for a in (self._dims, self._lo, self._hi)
        )

    def _refresh_row(self, m: int, keep_mesh: bool = False) -> None:
        """Row m's padded dims and bounds from the table (and its mesh shape)."""
        kind, size, pose = self.obstacles.arrays()
        pad = self.padding + self._own[m]
        if KIND_NAMES[kind[m]] in WHOLE_KINDS:  # meshes, point clouds, octomaps
            if not keep_mesh or m not in self._mesh_shapes:
                self._mesh_shapes[m] = self.obstacles.mesh(m).shape(pad)
            self._dims[m] = 0.0
            self._lo[m], self._hi[m] = self._mesh_shapes[m].world_aabb()
            return
        dims, lo, hi = padded_rows(
            kind[m : m + 1], size[m : m + 1], pose[m : m + 1], np.array([pad])
        )
        self._dims[m], self._lo[m], self._hi[m] = dims[0], lo[0], hi[0]

    def _drop_object(self, m: int) -> None:
        obj = self._objects.pop(m, None)
        if obj is not None:
            self._index.pop(id(obj), None)

    # -- made on demand ----------------------------------------------------------------
    def _pad(self, m: int) -> float:
        return self.padding + float(self._own[m])

    def _shape(self, m: int) -> Shape:
        if m in self._mesh_shapes:
            return self._mesh_shapes[m]
        kind = KIND_NAMES[self.obstacles.arrays()[0][m]]
        dims, radius = primitive_dims(kind, self.obstacles.sizes_of(m), self._pad(m))
        pose = self.obstacles.arrays()[2][m]
        return _WorldShape(self, m, kind, pose, np.zeros(3), radius, size=dims)

    def _geometry(self, m: int):
        """The FCL geometry of obstacle ``m``, shared between equal kinds and sizes."""
        if m in self._mesh_shapes:
            return self._mesh_shapes[m].geometry
        kind = KIND_NAMES[self.obstacles.arrays()[0][m]]
        dims, _ = primitive_dims(kind, self.obstacles.sizes_of(m), self._pad(m))
        key = (kind, dims)
        geom = self._geoms.get(key)
        if geom is None:
            geom = self._geoms[key] = primitive_geometry(kind, dims)
        return geom

    def _object(self, m: int):
        obj = self._objects.get(m)
        if obj is None:
            import fcl

            pose = self.obstacles.arrays()[2][m]
            shape = self._mesh_shapes.get(m)
            if isinstance(shape, CloudShape) and shape.exact_geometry() is None:
                obj = CloudRow(self, m)  # no one FCL object: see collides()
            else:
                obj = fcl.CollisionObject(self._geometry(m), fcl_transform(pose))
            self._objects[m] = obj
            self._index[id(obj)] = m
        return obj

    # -- checks of one row (point clouds have no single FCL object) -------------------
    def _row_index(self, m, what: str) -> int:
        """``m`` as a row of :attr:`objects` (an InputError names the valid range)."""
        if type(m) is int and 0 <= m < len(self.objects):  # the library's own calls
            return m
        return check_int(m, f"{what}: obstacle row", lo=0, hi=len(self.objects) - 1)

    def _cloud_at(self, m: int):
        shape = self._mesh_shapes.get(m)
        return shape if isinstance(shape, CloudShape) else None

    def cloud_shape(self, m: int):
        """Row ``m``'s :class:`~._cloud.CloudShape` (a point cloud or an octomap), or None."""
        return self._cloud_at(self._row_index(m, "cloud_shape()"))

    def collides(self, m: int, obj, request, centres=None, radii=None) -> bool:
        """FCL's verdict on the placed robot object ``obj`` against obstacle ``m``.

        For a point cloud (or a padded octomap) the elements near ``obj`` are
        tested one by one; ``centres`` (k, 3) and ``radii`` (k,) are world balls
        that cover ``obj`` (its sphere cover, or its bounding sphere), which
        select them.
        """
        import fcl

        m = self._row_index(m, "collides()")
        _check_fcl_query(obj, request, fcl.CollisionRequest, "collides()")
        cloud = self._cloud_at(m)
        if cloud is None:
            return bool(fcl.collide(obj, self.objects[m], request, fcl.CollisionResult()))
        return cloud.collides(obj, centres, radii, request)

    def distance(self, m: int, obj, request, centre=None, radius: float = 0.0) -> float:
        """FCL's distance from the placed ``obj`` (inside the world ball ``centre``,
        ``radius``) to obstacle ``m`` (FCL's -1 or 0 when they touch)."""
        import fcl

        m = self._row_index(m, "distance()")
        _check_fcl_query(obj, request, fcl.DistanceRequest, "distance()")
        cloud = self._cloud_at(m)
        if cloud is None or cloud.exact_geometry() is not None:
            return float(fcl.distance(obj, self.objects[m], request, fcl.DistanceResult()))
        return cloud.distance(obj, centre, radius, request)


def _check_fcl_query(obj, request, request_type, what: str) -> None:
    """``obj`` a placed FCL object and ``request`` an FCL request of ``request_type``."""
    import fcl

    if not isinstance(obj, fcl.CollisionObject):
        raise InputError(
            f"{what}: obj must be an fcl.CollisionObject, not {type(obj).__name__}",
            hint="place the robot's shape as fcl.CollisionObject(geometry, transform)",
        )
    if not isinstance(request, request_type):
        raise InputError(
            f"{what}: request must be an fcl.{request_type.__name__}, not {type(request).__name__}",
            hint=f"pass fcl.{request_type.__name__}()",
        )


class CloudRow:
    """``world.objects[m]`` of a point cloud: not an FCL object (use
    :meth:`World.collides` and :meth:`World.distance`)."""

    def __init__(self, world: World, m: int) -> None:
        self.world, self.m = world, m

    def setTransform(self, tf) -> None:
        pass


def _names_hint(names) -> str:
    if not names:
        return "the world is empty"
    shown = ", ".join(f"'{n}'" for n in list(names)[:8])
    return f"obstacles: {shown}" + (", ..." if len(names) > 8 else "")


def _own_padding(padding) -> float:
    if isinstance(padding, bool) or not isinstance(padding, (int, float, np.number)):
        raise InputError(f"obstacle padding {padding!r} is not a number", hint="give metres, >= 0")
    if not np.isfinite(padding) or padding < 0:
        raise InputError(f"obstacle padding {padding} must be finite and >= 0", hint="give metres")
    return float(padding)


def _pose_matrix(pose, name) -> np.ndarray:
    try:
        T = np.array(pose, dtype=float)
    except (TypeError, ValueError):
        T = None
    if T is None or T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InputError(
            f"the pose of obstacle {name!r} must be a finite 4x4 matrix",
            hint="give a homogeneous transform, e.g. numpy.eye(4) with the position in [:3, 3]",
        )
    from .._limits import get_limit, limit_hint

    cap = get_limit("max_coordinate")
    if float(np.abs(T[:3, 3]).max()) > cap:
        raise SceneError(
            f"position {T[:3, 3].tolist()} is beyond the {cap:g} m limit (max_coordinate)",
            element=f"obstacle '{name}'",
            hint="check the units, or " + limit_hint("max_coordinate"),
        )
    return T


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
