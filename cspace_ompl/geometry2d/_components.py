"""Grids on the torus :math:`T^n = [0, 2\\pi)^n`: cells, size checks, connectivity.

Cell convention (shared by every grid in :mod:`cspace_ompl.geometry2d`):
along an angular axis of resolution :math:`R`, cell :math:`i` is the sample
angle :math:`2\\pi i / R`; an angle :math:`q` maps to its nearest cell

.. math::

    i(q) = \\operatorname{round}(q R / 2\\pi) \\bmod R ,

so cell :math:`i` stands for the arc :math:`[2\\pi (i - \\tfrac12)/R,
2\\pi (i + \\tfrac12)/R)` and cells :math:`0` and :math:`R - 1` are
neighbours (the wrap-around identification of the torus).

Free-space connectivity uses face neighbours only (4-neighbourhood in 2-D,
2n in n-D): a diagonal step between two free cells can cut the corner of an
obstacle cell, so it is not a certified move at grid resolution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cspace_ompl._checks import check_array, check_sequence
from cspace_ompl.errors import GeometryError

__all__ = [
    "MAX_GRID_CELLS",
    "TorusComponents",
    "can_reach",
    "cell_from_config",
    "check_grid_shape",
    "config_from_cell",
    "torus_components",
    "torus_grid_path",
]

#: Largest grid (number of cells) any function here agrees to allocate.
MAX_GRID_CELLS = 200_000_000

_TWO_PI = 2.0 * np.pi


def check_grid_shape(
    shape: tuple[int, ...],
    *,
    bytes_per_cell: float = 1.0,
    element: str = "resolution",
    max_cells: int = MAX_GRID_CELLS,
) -> int:
    """Refuse grids that are too coarse or too large to allocate.

    Parameters
    ----------
    shape : tuple of int
        Grid shape, one entry per axis.
    bytes_per_cell : float, default 1
        Bytes the caller will hold per cell (1 for a boolean grid), used in
        the memory figure of the error.
    element : str, default "resolution"
        Name of the offending parameter in errors.
    max_cells : int, default :data:`MAX_GRID_CELLS`

    Returns
    -------
    cells : int
        :math:`\\prod_k` ``shape[k]``.

    Raises
    ------
    GeometryError
        An axis below 2 cells, or more than ``max_cells`` cells; the message
        gives the memory the grid would need.
    """
    shape = check_sequence(shape, "grid shape", what="cell counts", error=GeometryError)
    for k, r in enumerate(shape):
        if not isinstance(r, int | np.integer) or isinstance(r, bool) or r < 2:
            raise GeometryError(
                f"axis {k} has {r!r} cells; a grid needs an integer of at least 2 per axis",
                element=element,
                hint="use a resolution of 2 or more (e.g. 200)",
            )
    cells = 1
    for r in shape:
        cells *= int(r)
    if cells > max_cells:
        need = int(cells * bytes_per_cell)
        labels = cells * 4
        dims = " x ".join(str(int(r)) for r in shape)
        largest = int(np.floor(max_cells ** (1.0 / len(shape))))
        raise GeometryError(
            f"a {dims} grid has {cells:,} cells and would need {_human_bytes(need)} "
            f"(plus {_human_bytes(labels)} to label its connected components); "
            f"the limit is {max_cells:,} cells",
            element=element,
            hint=f"lower the resolution to at most {largest} per axis",
        )
    return cells


def cell_from_config(q: ArrayLike, resolution: int | tuple[int, ...]) -> np.ndarray:
    """Nearest grid cell of configurations on the torus.

    Parameters
    ----------
    q : array-like, shape (..., n)
        Angles in radians, any range (they are wrapped).
    resolution : int or tuple of n ints
        Cells per axis.

    Returns
    -------
    cell : ndarray of int, shape (..., n)
        :math:`\\operatorname{round}(q_k R_k / 2\\pi) \\bmod R_k`.
    """
    q = check_array(q, "q", error=GeometryError)
    r = _resolution(resolution, q.shape[-1] if q.ndim else 0)
    return np.mod(np.rint(q * r / _TWO_PI).astype(np.int64), r)


def config_from_cell(cell: ArrayLike, resolution: int | tuple[int, ...]) -> np.ndarray:
    """Sample angles of grid cells, :math:`q_k = 2\\pi i_k / R_k`.

    Parameters
    ----------
    cell : array-like of int, shape (..., n)
    resolution : int or tuple of n ints

    Returns
    -------
    q : ndarray, shape (..., n), in :math:`[0, 2\\pi)`
    """
    c = check_array(cell, "cell", error=GeometryError)
    if np.any(c != np.rint(c)) or np.any(np.abs(c) > 2**62):
        raise GeometryError("cell indices must be integers", hint="give whole cell indices")
    c = c.astype(np.int64)
    r = _resolution(resolution, c.shape[-1] if c.ndim else 0)
    return _TWO_PI * np.mod(c, r) / r


def _resolution(resolution, n: int) -> np.ndarray:
    """Cells per axis, broadcast to ``n`` axes: positive integers."""
    if isinstance(resolution, int | np.integer) and not isinstance(resolution, bool):
        r = np.array([int(resolution)])
    else:
        r = np.asarray(check_sequence(resolution, "resolution", error=GeometryError))
        if r.dtype.kind not in "iu":
            raise GeometryError(f"resolution {resolution!r} is not whole numbers", hint="e.g. 200")
    if n == 0 or np.any(r < 1) or r.size not in (1, n):
        raise GeometryError(
            f"resolution {resolution!r} does not give {n} positive cell counts", hint="e.g. 200"
        )
    return np.broadcast_to(r.astype(np.int64), (n,))


@dataclass(frozen=True)
class TorusComponents:
    """Connected components of the free cells of a grid on the torus.

    Attributes
    ----------
    labels : ndarray of int32, shape of the grid
        0 for blocked cells, ``1..count`` for the free components, numbered
        in order of their first cell in C order.
    count : int
        Number of free components.
    """

    labels: np.ndarray
    count: int

    @property
    def resolution(self) -> tuple[int, ...]:
        """Cells per axis."""
        return tuple(int(r) for r in self.labels.shape)

    def label_at(self, q: ArrayLike) -> np.ndarray | int:
        """Component label of the cell nearest to configuration(s) ``q``.

        Parameters
        ----------
        q : array-like, shape (n,) or (N, n)
            Angles (wrapped).

        Returns
        -------
        label : int or ndarray of int, shape (N,)
            0 if the cell is blocked.
        """
        single = np.ndim(q) == 1
        cell = cell_from_config(_as_configs(q, self.labels.ndim), self.resolution)
        out = self.labels[tuple(cell.T)]
        return int(out[0]) if single else out

    def can_reach(self, q_start: ArrayLike, q_goal: ArrayLike) -> bool:
        """Whether ``q_goal`` is reachable from ``q_start`` at grid resolution.

        Both are mapped to their nearest cells; the answer is True when both
        cells are free and in the same component (paths may wrap around).
        """
        a = int(np.asarray(self.label_at(q_start)).ravel()[0])
        b = int(np.asarray(self.label_at(q_goal)).ravel()[0])
        return a != 0 and a == b


def torus_components(free: ArrayLike) -> TorusComponents:
    """Label the connected components of free cells on the torus.

    Parameters
    ----------
    free : array-like of bool, shape (R_1, ..., R_n)
        True where the cell is free. Every axis is periodic.

    Returns
    -------
    components : TorusComponents

    Notes
    -----
    :func:`scipy.ndimage.label` labels the grid as a box (face
    connectivity). The torus then identifies face :math:`i_k = R_k - 1` with
    face :math:`i_k = 0` on every axis: each pair of free cells facing each
    other across a seam joins their two labels. The joins are resolved by a
    union-find over labels, done as connected components of the label graph
    (:func:`scipy.sparse.csgraph.connected_components`), and the labels are
    renumbered consecutively.
    """
    from scipy import ndimage
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    free = np.asarray(free, dtype=bool)
    if free.ndim == 0:
        raise GeometryError("is a scalar", element="free grid", hint="pass an n-D boolean array")
    structure = ndimage.generate_binary_structure(free.ndim, 1)
    labels, count = ndimage.label(free, structure=structure)
    labels = labels.astype(np.int32, copy=False)
    if count == 0:
        return TorusComponents(labels, 0)
    pairs = []
    for axis in range(free.ndim):
        lo = labels.take(0, axis=axis)
        hi = labels.take(-1, axis=axis)
        both = (lo > 0) & (hi > 0)
        pairs.append(np.stack([lo[both], hi[both]]))
    a, b = np.unique(np.concatenate(pairs, axis=1), axis=1)
    graph = coo_matrix((np.ones(a.size, dtype=np.int8), (a, b)), shape=(count + 1, count + 1))
    _, root = connected_components(graph, directed=False)
    # Renumber the merged components 1..m in order of their smallest label,
    # which is the order of their first cell in C order.
    _, first = np.unique(root[1:], return_index=True)
    rank = np.empty(first.size, dtype=np.int32)
    rank[np.argsort(first)] = np.arange(1, first.size + 1, dtype=np.int32)
    _, inverse = np.unique(root[1:], return_inverse=True)
    relabel = np.concatenate([[0], rank[inverse]]).astype(np.int32)
    return TorusComponents(relabel[labels], int(first.size))


def can_reach(free: ArrayLike, q_start: ArrayLike, q_goal: ArrayLike) -> bool:
    """Whether ``q_goal`` can be reached from ``q_start`` through free cells.

    Parameters
    ----------
    free : array-like of bool, shape (R_1, ..., R_n)
        True where free; all axes periodic over :math:`[0, 2\\pi)`.
    q_start, q_goal : array-like, shape (n,)
        Configurations (angles, wrapped) mapped to their nearest cells.

    Returns
    -------
    reachable : bool
        False if either cell is blocked.
    """
    return torus_components(free).can_reach(q_start, q_goal)


def torus_grid_path(free: ArrayLike, q_start: ArrayLike, q_goal: ArrayLike) -> np.ndarray | None:
    """Shortest face-neighbour path between two cells on the torus.

    Parameters
    ----------
    free : array-like of bool, shape (R_1, ..., R_n)
    q_start, q_goal : array-like, shape (n,)
        Configurations mapped to their nearest cells.

    Returns
    -------
    path : ndarray, shape (N, n), or None
        Sample angles :math:`2\\pi i / R` of the cells from start to goal,
        wrapped to :math:`[0, 2\\pi)` (consecutive cells differ by one step
        on one axis, possibly across the seam); None when the goal is
        unreachable or either cell is blocked.

    Notes
    -----
    Breadth-first search (:func:`scipy.sparse.csgraph.breadth_first_order`)
    on the graph of free cells, so the path has the fewest grid steps.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order

    free = np.asarray(free, dtype=bool)
    shape = free.shape
    s = tuple(cell_from_config(_as_configs(q_start, free.ndim)[0], shape))
    g = tuple(cell_from_config(_as_configs(q_goal, free.ndim)[0], shape))
    if not (free[s] and free[g]):
        return None
    node = np.full(free.size, -1, dtype=np.int64)
    flat_free = np.flatnonzero(free)
    node[flat_free] = np.arange(flat_free.size)
    index = np.arange(free.size, dtype=np.int64).reshape(shape)
    rows, cols = [], []
    for axis in range(free.ndim):
        both = free & np.roll(free, -1, axis=axis)
        rows.append(node[index[both]])
        cols.append(node[np.roll(index, -1, axis=axis)[both]])
    r, c = np.concatenate(rows), np.concatenate(cols)
    graph = coo_matrix((np.ones(r.size, dtype=np.int8), (r, c)), shape=(flat_free.size,) * 2)
    start = int(node[np.ravel_multi_index(s, shape)])
    goal = int(node[np.ravel_multi_index(g, shape)])
    _, pred = breadth_first_order(graph.tocsr(), start, directed=False, return_predecessors=True)
    if goal != start and pred[goal] < 0:
        return None
    chain = [goal]
    while chain[-1] != start:
        chain.append(int(pred[chain[-1]]))
    cells = np.stack(np.unravel_index(flat_free[chain[::-1]], shape), axis=-1)
    return config_from_cell(cells, shape)


def _as_configs(q: ArrayLike, n: int) -> np.ndarray:
    q = check_array(q, "configuration", finite=False, error=GeometryError)
    if q.shape[-1:] != (n,) or q.ndim > 2 or not np.all(np.isfinite(q)):
        raise GeometryError(
            f"has shape {q.shape} or non-finite values, expected finite angles of shape "
            f"({n},) or (N, {n})",
            element="configuration",
            hint=f"give {n} finite joint angles in radians",
        )
    return q.reshape(-1, n) if q.ndim == 1 else q


def _human_bytes(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError("unreachable")
