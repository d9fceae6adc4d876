"""Obstacles stored as compact arrays (a struct of arrays), read as :class:`Obstacle` objects.

A scene of 1e5 obstacles held as a list of :class:`~cspace_ompl.collision.Obstacle`
dataclasses costs about 600 bytes per obstacle (an instance dict, a (4, 4) array
object, a tuple of floats). An :class:`ObstacleTable` keeps, per obstacle:

=========  ================  ====================================================
field      storage           bytes
=========  ================  ====================================================
name       ``list[str]``     8 (the string itself is shared with the parsed file)
kind       int8 code         1
size       3 float64         24 (unused trailing values are 0)
pose       16 float64        128 (the full 4×4 matrix, as given)
=========  ================  ====================================================

Mesh obstacles, point clouds and octomaps (few, and each carries its own
arrays) are kept whole, by index (:data:`WHOLE_KINDS`).

The table is a read-only :class:`~collections.abc.Sequence` of ``Obstacle`` for
everyone but the :class:`~cspace_ompl.collision.World` that owns it, which edits it
in place through the ``_owner_*`` methods (rows in capacity buffers, so an add is
amortised O(1) and a removal moves the last row into the gap):
``table[i]`` builds a fresh ``Obstacle`` (without re-validating it) whose pose
is a copy, so it cannot change the stored one. Readers append obstacles one at
a time (:meth:`append`), so no list of ``Obstacle`` objects is ever held.
"""

from __future__ import annotations

from array import array
from collections.abc import Iterable, Iterator, Sequence

import numpy as np

__all__ = ["KIND_CODES", "KIND_NAMES", "WHOLE_KINDS", "ObstacleTable"]

#: Kind codes of the table, in this order.
KIND_NAMES = ("box", "sphere", "cylinder", "capsule", "cone", "mesh", "pointcloud", "octomap")
KIND_CODES = {k: i for i, k in enumerate(KIND_NAMES)}
#: Kinds stored as whole Obstacle objects (their arrays are their own).
WHOLE_KINDS = ("mesh", "pointcloud", "octomap")
_N_SIZE = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2, "cone": 2, "mesh": 3,
           "pointcloud": 1, "octomap": 1}  # fmt: skip


class ObstacleTable(Sequence):
    """A growable, compact sequence of obstacles.

    Parameters
    ----------
    obstacles : iterable of Obstacle, optional
        Appended in order.

    Attributes
    ----------
    names : list of str
        Length M.
    """

    def __init__(self, obstacles: Iterable = ()) -> None:
        self.names: list[str] = []
        self._kind = array("b")
        self._size = array("d")
        self._pose = array("d")
        self._meshes: dict[int, object] = {}
        self._frozen: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._store: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._sealed = False
        self.extend(obstacles)

    # -- building ------------------------------------------------------------------
    def append(self, ob) -> None:
        """Store one validated :class:`Obstacle` (its fields are copied).

        Raises
        ------
        InputError
            The table belongs to a :class:`World` (it is read-only from then on).
        """
        if self._sealed:
            from ..errors import InputError

            raise InputError(
                "this obstacle table belongs to a World and is read-only",
                hint="build a new World from list(world.obstacles) + [...]",
            )
        self._thaw()
        i = len(self.names)
        self.names.append(ob.name)
        self._kind.append(KIND_CODES[ob.kind])
        size = tuple(ob.size)
        self._size.extend((*size, *(0.0,) * (3 - len(size))))
        self._pose.extend(np.asarray(ob.pose, dtype=float).ravel().tolist())
        if ob.kind in WHOLE_KINDS:
            self._meshes[i] = ob

    def extend(self, obstacles: Iterable) -> None:
        for ob in obstacles:
            self.append(ob)

    def seal(self) -> None:
        """Make the table read-only (a :class:`World` seals the table it is given)."""
        self.arrays()
        self._sealed = True

    def _thaw(self) -> None:
        if self._frozen is not None:  # appending after arrays() was read
            kind, size, pose = self._frozen
            self._kind = array("b", kind.tobytes())
            self._size = array("d", size.tobytes())
            self._pose = array("d", pose.tobytes())
            self._frozen = self._store = None

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(kind (M,) int8, size (M, 3), pose (M, 4, 4))``, read-only views.

        The growable buffers are converted once and released; a later
        :meth:`append` converts back. The views are those of the table's current
        length: read them again after its :class:`World` was edited.
        """
        if self._frozen is None:
            M = len(self.names)
            kind = np.frombuffer(self._kind, dtype=np.int8).copy()
            size = np.frombuffer(self._size, dtype=float).copy().reshape(M, 3)
            pose = np.frombuffer(self._pose, dtype=float).copy().reshape(M, 4, 4)
            self._kind, self._size, self._pose = array("b"), array("d"), array("d")
            self._store = (kind, size, pose)  # capacity buffers (writable by the world)
            self._frozen = self._views(M)
        return self._frozen

    def _views(self, M: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = tuple(a[:M] for a in self._store)
        for a in out:
            a.setflags(write=False)
        return out

    # -- edits, by the World that owns the table (see World.add/remove/move) ----------
    def _owner_put(self, i: int, ob) -> None:
        """Row ``i`` := obstacle ``ob`` (``i == len(self)`` appends; capacity doubles)."""
        self.arrays()
        M = len(self.names)
        if i == M:
            kind, size, pose = self._store
            if M == len(kind):  # full: grow by half (at least 16 rows)
                cap = M + max(16, M // 2)
                self._store = tuple(
                    np.concatenate([a, np.zeros((cap - M, *a.shape[1:]), a.dtype)])
                    for a in self._store
                )
            self.names.append(ob.name)
            M += 1
        else:
            self.names[i] = ob.name
        kind, size, pose = self._store
        kind[i] = KIND_CODES[ob.kind]
        sz = tuple(ob.size)
        size[i] = (*sz, *(0.0,) * (3 - len(sz)))
        pose[i] = np.asarray(ob.pose, dtype=float)
        self._meshes.pop(i, None)
        if ob.kind in WHOLE_KINDS:
            self._meshes[i] = ob
        self._frozen = self._views(M)

    def _owner_set_pose(self, i: int, pose: np.ndarray) -> None:
        """Obstacle ``i``'s pose := ``pose`` (a mesh's stored Obstacle gets a copy of it)."""
        self.arrays()
        self._store[2][i] = pose
        mesh = self._meshes.get(i)
        if mesh is not None:
            import copy

            mesh = copy.copy(mesh)  # not replace(): that would scale its vertices again
            mesh.pose = np.array(pose, dtype=float)
            self._meshes[i] = mesh

    def _owner_swap_remove(self, i: int) -> None:
        """Drop row ``i``: the last row moves into it (O(1); the order changes)."""
        self.arrays()
        last = len(self.names) - 1
        if i != last:
            for a in self._store:
                a[i] = a[last]
            self.names[i] = self.names[last]
            mesh = self._meshes.pop(last, None)
            self._meshes.pop(i, None)
            if mesh is not None:
                self._meshes[i] = mesh
        else:
            self._meshes.pop(i, None)
        self.names.pop()
        self._frozen = self._views(last)

    # -- reading -------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.names)

    def kind(self, i: int) -> str:
        """The kind of obstacle ``i``, without building it."""
        return KIND_NAMES[self.arrays()[0][i]]

    def sizes_of(self, i: int) -> tuple[float, ...]:
        """The size tuple of obstacle ``i`` (as :attr:`Obstacle.size`), without building it."""
        kind, size, _ = self.arrays()
        return tuple(size[i, : _N_SIZE[KIND_NAMES[kind[i]]]].tolist())

    def mesh(self, i: int):
        """The stored mesh :class:`Obstacle` ``i`` (None if ``i`` is not a mesh)."""
        return self._meshes.get(i)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        n = len(self)
        i = int(i)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError("obstacle index out of range")
        from ._obstacle import Obstacle

        if i in self._meshes:
            return self._meshes[i]
        kind, _, pose = self.arrays()
        k = KIND_NAMES[kind[i]]
        ob = object.__new__(Obstacle)  # the stored values were validated on append
        ob.name = self.names[i]
        ob.kind = k
        ob.size = self.sizes_of(i)
        ob.pose = pose[i].copy()
        ob.filename = None
        ob.vertices = None
        ob.faces = None
        return ob

    def __iter__(self) -> Iterator:
        for i in range(len(self)):
            yield self[i]

    def __repr__(self) -> str:
        return f"ObstacleTable({len(self)} obstacles)"


def as_table(obstacles: Sequence) -> ObstacleTable:
    """``obstacles`` as a table (a table is returned as is)."""
    return obstacles if isinstance(obstacles, ObstacleTable) else ObstacleTable(obstacles)
