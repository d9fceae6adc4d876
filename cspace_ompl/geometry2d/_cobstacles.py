"""C-obstacles of a rigid polygonal robot among polygonal obstacles.

The robot polygon :math:`A` is given in its own frame; its *reference point*
is the local origin. At pose :math:`(x, y, \\theta)` it occupies
:math:`R_\\theta A + p`, :math:`p = (x, y)`, and it collides with an obstacle
:math:`B` iff some :math:`a \\in A` has :math:`R_\\theta a + p \\in B`, i.e.

.. math::

    p \\in \\mathcal{C}_{obs}(\\theta) = B \\oplus (-R_\\theta A).

Translation only is the slice :math:`\\theta = 0`. With rotation the C-space
is :math:`\\mathbb{R}^2 \\times S^1` and is sampled in :math:`K` slices
:math:`\\theta_k = 2\\pi k / K` (:func:`cobstacle_slices`).

Grid convention of :class:`SE2SliceGrid` -- ``occupancy[i, j, k]`` is True
iff the point :math:`(x_i, y_j)` lies in the closed set
:math:`\\mathcal{C}_{obs}(\\theta_k)`, where

.. math::

    x_i = x_{min} + (i + \\tfrac12)\\Delta x, \\quad
    y_j = y_{min} + (j + \\tfrac12)\\Delta y, \\quad
    \\theta_k = 2\\pi k / K,

:math:`\\Delta x = (x_{max} - x_{min}) / n_x` and likewise for y. So
``(i, j)`` are cell *centres* of the rectangle and ``k`` are slice angles;
the θ axis is periodic and slice ``k`` stands for
:math:`\\theta \\in [\\theta_k - \\pi/K, \\theta_k + \\pi/K)` (nearest slice).
Occupancy is point-sampled, not conservative. Between slices the C-obstacle
moves by at most :math:`r_{max}\\pi/K` (Hausdorff distance), with
:math:`r_{max} = \\max_{a \\in A} |a|`, which bounds the band where the
nearest-slice answer can differ from the exact one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cspace_ompl._checks import check_array, check_int, check_real, check_sequence
from cspace_ompl.errors import GeometryError

from ._components import check_grid_shape
from ._minkowski import (
    PolygonWithHoles,
    convex_pieces_from_polygon,
    minkowski_pieces,
    minkowski_sum,
    minkowski_sum_convex,
)
from ._polygon import _vertices, polygon_from_vertices

__all__ = [
    "SE2SliceGrid",
    "cobstacle_pieces",
    "cobstacle_slices",
    "cobstacle_translation",
    "points_in_convex_polygon",
    "points_in_pieces",
    "rotated_polygon",
    "se2_in_collision",
    "slice_index_from_theta",
]

_TWO_PI = 2.0 * np.pi


def rotated_polygon(polygon: ArrayLike, theta: float) -> np.ndarray:
    """Rotate a polygon about the origin, :math:`R_\\theta a` for every vertex.

    Parameters
    ----------
    polygon : array-like, shape (n, 2)
    theta : float
        Angle in radians, counter-clockwise.

    Returns
    -------
    rotated : ndarray, shape (n, 2)
        Same vertex order (so still CCW), not re-rolled.
    """
    v = _vertices(polygon, "polygon")
    theta = check_real(theta, "theta", error=GeometryError)
    c, s = np.cos(theta), np.sin(theta)
    return v @ np.array([[c, s], [-s, c]])


def cobstacle_pieces(robot: ArrayLike, obstacle: ArrayLike, theta: float = 0.0) -> list[np.ndarray]:
    """Convex pieces of :math:`B \\oplus (-R_\\theta A)`.

    Parameters
    ----------
    robot : array-like, shape (n, 2)
        Robot polygon :math:`A` in its frame (reference point = origin).
    obstacle : array-like, shape (m, 2)
        Obstacle polygon :math:`B` in the world frame.
    theta : float, default 0
        Robot orientation.

    Returns
    -------
    pieces : list of ndarray
        Convex polygons (normal form) whose union is the C-obstacle; exact
        membership is "in any piece" (:func:`points_in_pieces`).
    """
    a = polygon_from_vertices(robot, element="robot")
    b = polygon_from_vertices(obstacle, element="obstacle")
    return minkowski_pieces(b, -rotated_polygon(a, theta))


def cobstacle_translation(robot: ArrayLike, obstacle: ArrayLike) -> PolygonWithHoles:
    """C-obstacle of a translating robot, :math:`B \\oplus (-A)`.

    Parameters
    ----------
    robot : array-like, shape (n, 2)
        Robot polygon in its frame; the reference point is the origin, so a
        robot drawn away from its origin gives a shifted C-obstacle.
    obstacle : array-like, shape (m, 2)

    Returns
    -------
    cobs : PolygonWithHoles
        The set of reference-point positions where the robot touches or
        overlaps the obstacle. Non-convex inputs need shapely.
    """
    a = polygon_from_vertices(robot, element="robot")
    b = polygon_from_vertices(obstacle, element="obstacle")
    return minkowski_sum(b, -a)


def points_in_convex_polygon(points: ArrayLike, polygon: ArrayLike) -> np.ndarray:
    """Exact closed point-in-convex-polygon test.

    Parameters
    ----------
    points : array-like, shape (N, 2)
    polygon : array-like, shape (m, 2)
        Convex, counter-clockwise (normal form).

    Returns
    -------
    inside : ndarray of bool, shape (N,)
        True where :math:`(v_{i+1} - v_i) \\times (p - v_i) \\ge 0` for every
        edge, i.e. inside or on the boundary.
    """
    p = _points(points)
    v = _vertices(polygon, "polygon")
    inside = np.ones(len(p), dtype=bool)
    for a, b in zip(v, np.roll(v, -1, axis=0), strict=True):
        inside &= (b[0] - a[0]) * (p[:, 1] - a[1]) - (b[1] - a[1]) * (p[:, 0] - a[0]) >= 0.0
    return inside


def points_in_pieces(points: ArrayLike, pieces: Sequence[np.ndarray]) -> np.ndarray:
    """Whether points lie in the union of convex pieces, shape (N,)."""
    p = _points(points)
    pieces = check_sequence(pieces, "pieces", what="convex polygons", error=GeometryError)
    pieces = [_vertices(piece, "a piece") for piece in pieces]
    inside = np.zeros(len(p), dtype=bool)
    for piece in pieces:
        todo = ~inside
        if not np.any(todo):
            break
        lo, hi = piece.min(axis=0), piece.max(axis=0)
        near = todo & np.all((p >= lo) & (p <= hi), axis=1)
        inside[near] = points_in_convex_polygon(p[near], piece)
    return inside


def slice_index_from_theta(theta: ArrayLike, k: int) -> np.ndarray:
    """Nearest of ``k`` slices :math:`\\theta_k = 2\\pi k/K`.

    Returns :math:`\\operatorname{round}(\\theta K/2\\pi) \\bmod K`, an int array of
    the shape of ``theta``.
    """
    t = check_array(theta, "theta", error=GeometryError)
    k = check_int(k, "k", lo=1, error=GeometryError)
    return np.mod(np.rint(t * k / _TWO_PI).astype(np.int64), k)


@dataclass(frozen=True)
class SE2SliceGrid:
    """C-obstacles of a rotating robot sampled in θ slices and on an (x, y) grid.

    See the module docstring for the cell convention.

    Attributes
    ----------
    occupancy : ndarray of bool, shape (n_x, n_y, K)
        ``occupancy[i, j, k]`` -- cell centre ``(x[i], y[j])`` in
        :math:`\\mathcal{C}_{obs}(\\theta_k)`.
    bounds : tuple of float
        ``(x_min, x_max, y_min, y_max)``.
    pieces : tuple of tuple of ndarray
        ``pieces[k]``: convex pieces of :math:`\\mathcal{C}_{obs}(\\theta_k)`
        over all obstacles, for exact membership within a slice.
    r_max : float
        :math:`\\max |a|` over the robot's vertices.
    """

    occupancy: np.ndarray
    bounds: tuple[float, float, float, float]
    pieces: tuple[tuple[np.ndarray, ...], ...]
    r_max: float

    @property
    def k(self) -> int:
        """Number of θ slices."""
        return int(self.occupancy.shape[2])

    @property
    def x(self) -> np.ndarray:
        """Cell-centre x coordinates, shape (n_x,)."""
        x0, x1 = self.bounds[:2]
        n = self.occupancy.shape[0]
        return x0 + (np.arange(n) + 0.5) * (x1 - x0) / n

    @property
    def y(self) -> np.ndarray:
        """Cell-centre y coordinates, shape (n_y,)."""
        y0, y1 = self.bounds[2:]
        n = self.occupancy.shape[1]
        return y0 + (np.arange(n) + 0.5) * (y1 - y0) / n

    @property
    def theta(self) -> np.ndarray:
        """Slice angles :math:`2\\pi k / K`, shape (K,)."""
        return _TWO_PI * np.arange(self.k) / self.k

    @property
    def band(self) -> float:
        """Bound :math:`r_{max}\\pi/K` on how far a slice answer can be off."""
        return self.r_max * np.pi / self.k

    def in_collision(self, poses: ArrayLike) -> np.ndarray:
        """Nearest-slice collision test at continuous positions.

        Parameters
        ----------
        poses : array-like, shape (N, 3)
            ``(x, y, θ)``; θ is rounded to the nearest slice, ``(x, y)`` is
            tested exactly against that slice's pieces (any position, also
            outside ``bounds``).

        Returns
        -------
        hit : ndarray of bool, shape (N,)
            Exact answer for the slice; differs from the true one only for
            positions within :attr:`band` of the C-obstacle boundary. Reads
            the grid only, so it is thread-safe.
        """
        q = _as_poses(poses)
        slices = slice_index_from_theta(q[:, 2], self.k)
        hit = np.zeros(len(q), dtype=bool)
        for s in np.unique(slices):
            rows = slices == s
            hit[rows] = points_in_pieces(q[rows, :2], self.pieces[s])
        return hit


def cobstacle_slices(
    robot: ArrayLike,
    obstacles: Sequence[ArrayLike],
    k: int,
    *,
    bounds: tuple[float, float, float, float] | None = None,
    resolution: int | tuple[int, int] = 200,
) -> SE2SliceGrid:
    """Sample the SE(2) C-obstacles in ``k`` orientation slices.

    Parameters
    ----------
    robot : array-like, shape (n, 2)
        Robot polygon in its frame (reference point = origin).
    obstacles : sequence of array-like, each shape (m_i, 2)
        Obstacle polygons in the world frame.
    k : int
        Number of slices, :math:`\\theta_k = 2\\pi k / K`.
    bounds : (x_min, x_max, y_min, y_max), optional
        Rectangle of the (x, y) grid. Default: the obstacles' bounding box
        grown by :math:`1.05\\,r_{max}`, which contains every slice's
        C-obstacle since :math:`B \\oplus (-R_\\theta A) \\subset B \\oplus
        D(r_{max})`.
    resolution : int or (n_x, n_y), default 200

    Returns
    -------
    grid : SE2SliceGrid
        Occupancy of shape ``(n_x, n_y, k)``.

    Raises
    ------
    GeometryError
        Degenerate polygons, no obstacles, ``k < 2`` or a grid above
        :data:`~cspace_ompl.geometry2d.MAX_GRID_CELLS` cells.
    """
    a = polygon_from_vertices(robot, element="robot")
    obs = [polygon_from_vertices(b, element=f"obstacles[{i}]") for i, b in enumerate(obstacles)]
    if not obs:
        raise GeometryError(
            "is empty", element="obstacles", hint="give at least one obstacle polygon"
        )
    nx, ny = (resolution, resolution) if np.ndim(resolution) == 0 else tuple(resolution)
    check_grid_shape((nx, ny), element="resolution")
    check_grid_shape((nx, ny, k), element="k x resolution^2")
    r_max = float(np.max(np.hypot(a[:, 0], a[:, 1])))
    if bounds is None:
        allv = np.concatenate(obs)
        lo, hi = allv.min(axis=0) - 1.05 * r_max, allv.max(axis=0) + 1.05 * r_max
        bounds = (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))
    x0, x1, y0, y1 = (float(b) for b in bounds)
    if not (np.isfinite([x0, x1, y0, y1]).all() and x1 > x0 and y1 > y0):
        raise GeometryError(
            f"{bounds} is not a finite rectangle with x_min < x_max, y_min < y_max",
            element="bounds",
            hint="give (x_min, x_max, y_min, y_max)",
        )
    dx, dy = (x1 - x0) / nx, (y1 - y0) / ny
    xs = x0 + (np.arange(nx) + 0.5) * dx
    ys = y0 + (np.arange(ny) + 0.5) * dy
    robot_pieces = convex_pieces_from_polygon(a)
    obstacle_pieces = [p for b in obs for p in convex_pieces_from_polygon(b)]
    occupancy = np.zeros((nx, ny, k), dtype=bool)
    all_pieces = []
    for s in range(k):
        theta = _TWO_PI * s / k
        pieces = tuple(
            minkowski_sum_convex(b, -rotated_polygon(r, theta))
            for r in robot_pieces
            for b in obstacle_pieces
        )
        all_pieces.append(pieces)
        for piece in pieces:
            # Only cells whose centre can lie in the piece's bounding box
            # (one cell of slack for rounding; the exact test decides).
            plo, phi = piece.min(axis=0), piece.max(axis=0)
            i0 = max(int(np.floor((plo[0] - x0) / dx - 0.5)), 0)
            i1 = min(int(np.ceil((phi[0] - x0) / dx - 0.5)) + 1, nx)
            j0 = max(int(np.floor((plo[1] - y0) / dy - 0.5)), 0)
            j1 = min(int(np.ceil((phi[1] - y0) / dy - 0.5)) + 1, ny)
            if i0 >= i1 or j0 >= j1:
                continue
            gx, gy = np.meshgrid(xs[i0:i1], ys[j0:j1], indexing="ij")
            inside = points_in_convex_polygon(np.stack([gx.ravel(), gy.ravel()], axis=1), piece)
            occupancy[i0:i1, j0:j1, s] |= inside.reshape(gx.shape)
    return SE2SliceGrid(occupancy, (x0, x1, y0, y1), tuple(all_pieces), r_max)


def se2_in_collision(
    robot: ArrayLike, obstacles: Sequence[ArrayLike], poses: ArrayLike
) -> np.ndarray:
    """Exact collision test of the robot at arbitrary poses (no slicing).

    Parameters
    ----------
    robot : array-like, shape (n, 2)
        Robot polygon in its frame.
    obstacles : sequence of array-like, each shape (m_i, 2)
    poses : array-like, shape (N, 3) or (3,)
        ``(x, y, θ)``.

    Returns
    -------
    hit : ndarray of bool, shape (N,)
        True when the placed robot :math:`R_\\theta A + p` and some obstacle
        share a point (touching counts). Pure function, thread-safe.

    Notes
    -----
    Separating-axis test between every convex piece of the placed robot and
    every convex piece of every obstacle, vectorised over poses: two convex
    polygons are disjoint iff their projections on some edge normal of
    either polygon are disjoint.
    """
    q = _as_poses(poses)
    robot_pieces = convex_pieces_from_polygon(polygon_from_vertices(robot, element="robot"))
    obstacle_pieces = [
        p
        for i, b in enumerate(obstacles)
        for p in convex_pieces_from_polygon(polygon_from_vertices(b, element=f"obstacles[{i}]"))
    ]
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    hit = np.zeros(len(q), dtype=bool)
    for r in robot_pieces:
        # Placed robot vertices, shape (N, n, 2).
        placed = np.stack(
            [
                c[:, None] * r[None, :, 0] - s[:, None] * r[None, :, 1] + q[:, :1],
                s[:, None] * r[None, :, 0] + c[:, None] * r[None, :, 1] + q[:, 1:2],
            ],
            axis=-1,
        )
        robot_normals = _edge_normals(placed)  # (N, n, 2)
        for b in obstacle_pieces:
            normals = np.concatenate(
                [robot_normals, np.broadcast_to(_edge_normals(b), (len(q), len(b), 2))], axis=1
            )
            pr = np.einsum("nak,nvk->nav", normals, placed)
            pb = np.einsum("nak,vk->nav", normals, b)
            separated = (pr.max(axis=2) < pb.min(axis=2)) | (pb.max(axis=2) < pr.min(axis=2))
            hit |= ~np.any(separated, axis=1)
    return hit


def _edge_normals(v: np.ndarray) -> np.ndarray:
    """Outward (right-hand) normals of the edges of CCW polygons, shape (..., n, 2)."""
    e = np.roll(v, -1, axis=-2) - v
    return np.stack([e[..., 1], -e[..., 0]], axis=-1)


def _points(points) -> np.ndarray:
    """Points as a float (N, 2) array (any array of 2N numbers)."""
    p = points
    if not (type(p) is np.ndarray and p.dtype == np.float64):
        p = check_array(points, "points", finite=False, error=GeometryError)
    if p.size % 2:
        raise GeometryError(f"points of shape {p.shape} are not (x, y) pairs", hint="give (N, 2)")
    return p.reshape(-1, 2)


def _as_poses(poses: ArrayLike) -> np.ndarray:
    q = check_array(poses, "poses", finite=False, error=GeometryError)
    if q.ndim == 1:
        q = q.reshape(1, -1)
    if q.ndim != 2 or q.shape[1] != 3 or not np.all(np.isfinite(q)):
        raise GeometryError(
            f"has shape {np.shape(poses)} or non-finite values, expected finite (N, 3)",
            element="poses",
            hint="give poses as rows (x, y, theta)",
        )
    return q
