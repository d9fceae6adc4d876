"""C-space maps of planar n-R arms on the torus :math:`T^n`, computed analytically.

The arm's base is at the origin. Joint angles are relative (each link's
angle is measured from the previous link), so with absolute link angles
:math:`\\varphi_k = \\theta_1 + \\dots + \\theta_k` the joints are

.. math::

    p_0 = 0, \\qquad
    p_k = p_{k-1} + L_k (\\cos\\varphi_k, \\sin\\varphi_k),

which for the 2R arm is elbow :math:`L_1(\\cos\\theta_1, \\sin\\theta_1)` and
tip = elbow + :math:`L_2(\\cos(\\theta_1+\\theta_2), \\sin(\\theta_1+\\theta_2))`.
Link :math:`k` is the segment :math:`p_{k-1} p_k`, or, with a link radius
:math:`\\rho > 0`, the capsule of points within :math:`\\rho` of it.

Obstacles are closed discs (:class:`CircleObstacle`) and closed simple polygons. A
configuration is in collision when some link's distance to some obstacle is
:math:`\\le \\rho` (touching counts). Links do not collide with each other
(a planar arm's links are stacked in height).

Grid convention (see :mod:`~cspace_ompl.geometry2d._components`):
``occupancy[i_1, ..., i_n]`` is the configuration :math:`\\theta_k = 2\\pi
i_k / R`; True means in collision.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike

from cspace_ompl._checks import check_array, check_real, check_sequence
from cspace_ompl.errors import GeometryError

from ._components import MAX_GRID_CELLS, check_grid_shape
from ._polygon import polygon_from_vertices

__all__ = [
    "ArmGrid",
    "CircleObstacle",
    "arm_cspace_grid",
    "arm_in_collision",
    "arm_is_valid",
    "base_blocking_obstacles",
    "joint_positions_from_angles",
]

_TWO_PI = 2.0 * np.pi
# Cells (prefix rows x R directions) per vectorised batch.
_BATCH_ELEMENTS = 1 << 18


@dataclass(frozen=True)
class CircleObstacle:
    """A closed disc obstacle of centre ``(cx, cy)`` and radius ``r >= 0``."""

    cx: float
    cy: float
    r: float


Obstacle = CircleObstacle | ArrayLike


@dataclass(frozen=True)
class ArmGrid:
    """Boolean C-space map of a planar arm.

    Attributes
    ----------
    occupancy : ndarray of bool, shape (R,) * n
        True where the configuration :math:`(2\\pi i_1/R, \\dots)` collides.
    lengths : ndarray, shape (n,)
    link_radius : float
    base_blocked_by : tuple of int
        Indices of the obstacles that cover the base (the origin lies within
        obstacle + link radius). Non-empty means every configuration is
        blocked, whatever the joint angles.
    """

    occupancy: np.ndarray
    lengths: np.ndarray
    link_radius: float
    base_blocked_by: tuple[int, ...] = ()

    @property
    def base_blocked(self) -> bool:
        """Whether an obstacle covers the base, blocking the whole C-space."""
        return bool(self.base_blocked_by)

    @property
    def message(self) -> str | None:
        """Human-readable warning when the whole space is blocked, else None."""
        if not self.base_blocked:
            return None
        which = ", ".join(f"obstacles[{i}]" for i in self.base_blocked_by)
        return (
            f"{which} cover(s) the arm base at the origin (within obstacle + link radius "
            f"{self.link_radius:g}): every configuration is in collision"
        )

    @property
    def resolution(self) -> int:
        """Cells per axis, R."""
        return int(self.occupancy.shape[0])

    @property
    def n_joints(self) -> int:
        """Number of revolute joints, n."""
        return int(self.occupancy.ndim)

    @property
    def angles(self) -> np.ndarray:
        """Sample angles :math:`2\\pi i / R` of one axis, shape (R,)."""
        return _TWO_PI * np.arange(self.resolution) / self.resolution

    @property
    def free(self) -> np.ndarray:
        """``~occupancy``: True where collision-free."""
        return ~self.occupancy


def joint_positions_from_angles(theta: ArrayLike, lengths: ArrayLike) -> np.ndarray:
    """Forward kinematics of the planar arm.

    Parameters
    ----------
    theta : array-like, shape (..., n)
        Relative joint angles.
    lengths : array-like, shape (n,)

    Returns
    -------
    joints : ndarray, shape (..., n + 1, 2)
        :math:`p_0 = 0, \\dots, p_n` (the tip).
    """
    t = check_array(theta, "theta", finite=False, error=GeometryError)
    lengths = check_array(lengths, "lengths", ndim=1, finite=False, error=GeometryError)
    if t.ndim == 0 or t.shape[-1] != len(lengths):
        raise GeometryError(
            f"theta has shape {t.shape}, expected (..., {len(lengths)}): one angle per link",
            element="theta",
        )
    phi = np.cumsum(t, axis=-1)
    steps = lengths[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    joints = np.cumsum(steps, axis=-2)
    zero = np.zeros((*t.shape[:-1], 1, 2))
    return np.concatenate([zero, joints], axis=-2)


def base_blocking_obstacles(
    obstacles: Sequence[Obstacle], link_radius: float = 0.0
) -> tuple[int, ...]:
    """Indices of obstacles within ``link_radius`` of the base (the origin)."""
    circles, polygons = _obstacles_from_spec(obstacles)
    rho = _check_radius(link_radius)
    origin = np.zeros((1, 1))
    out = []
    for idx, cx, cy, r in circles:
        if np.hypot(cx, cy) <= r + rho:
            out.append(idx)
    for idx, poly in polygons:
        if _polygon_hits(origin, origin, origin, origin, poly, rho)[0, 0]:
            out.append(idx)
    return tuple(sorted(out))


def arm_in_collision(
    theta: ArrayLike,
    lengths: ArrayLike = (1.0, 1.0),
    obstacles: Sequence[Obstacle] = (),
    link_radius: float = 0.0,
) -> np.ndarray | bool:
    """Collision test of arm configurations (vectorised).

    Parameters
    ----------
    theta : array-like, shape (n,) or (N, n)
        Relative joint angles in radians.
    lengths : array-like, shape (n,), default (1, 1)
    obstacles : sequence of CircleObstacle or (m, 2) polygons
        A plain ``(cx, cy, r)`` triple is read as a circle.
    link_radius : float, default 0
        Capsule radius of every link.

    Returns
    -------
    hit : bool or ndarray of bool, shape (N,)
        True when some link is within ``link_radius`` of some obstacle.
        Exact up to floating-point rounding; pure and thread-safe.
    """
    lengths = _check_lengths(lengths)
    q = check_array(theta, "theta", finite=False, error=GeometryError)
    single = q.ndim == 1
    q2 = q.reshape(1, -1) if single else q
    if q2.ndim != 2 or q2.shape[1] != len(lengths) or not np.all(np.isfinite(q2)):
        raise GeometryError(
            f"has shape {q.shape} or non-finite values, expected ({len(lengths)},) or "
            f"(N, {len(lengths)}) finite angles",
            element="theta",
            hint="give one angle per link length",
        )
    circles, polygons = _obstacles_from_spec(obstacles)
    rho = _check_radius(link_radius)
    joints = joint_positions_from_angles(q2, lengths)
    hit = np.zeros(len(q2), dtype=bool)
    for k in range(len(lengths)):
        hit |= _segments_hit(joints[:, k], joints[:, k + 1], circles, polygons, rho)
    return bool(hit[0]) if single else hit


def arm_is_valid(
    theta: ArrayLike,
    lengths: ArrayLike = (1.0, 1.0),
    obstacles: Sequence[Obstacle] = (),
    link_radius: float = 0.0,
) -> np.ndarray | bool:
    """Validity checker for planners: ``not arm_in_collision(...)``.

    Parameters and exactness are those of :func:`arm_in_collision`; returns
    True where the configuration is collision-free. Pure and thread-safe.
    """
    hit = arm_in_collision(theta, lengths, obstacles, link_radius)
    return (not hit) if isinstance(hit, bool) else ~hit


def arm_cspace_grid(
    obstacles: Sequence[Obstacle],
    resolution: int = 200,
    *,
    lengths: ArrayLike = (1.0, 1.0),
    link_radius: float = 0.0,
    max_cells: int = MAX_GRID_CELLS,
) -> ArmGrid:
    """C-space map of a planar n-R arm on the grid :math:`R^n`.

    Parameters
    ----------
    obstacles : sequence of CircleObstacle or (m, 2) polygons
    resolution : int, default 200
        Cells per joint, R >= 2.
    lengths : array-like, shape (n,), default (1, 1)
        Link lengths; n = len(lengths) joints.
    link_radius : float, default 0
    max_cells : int, default :data:`~cspace_ompl.geometry2d.MAX_GRID_CELLS`

    Returns
    -------
    grid : ArmGrid
        ``occupancy`` of shape ``(R,) * n``. If an obstacle covers the base,
        ``grid.base_blocked`` is True and the grid is all True.

    Raises
    ------
    GeometryError
        Bad lengths, radius or obstacles, R < 2, or :math:`R^n >` ``max_cells``
        (the message gives the memory needed).

    Notes
    -----
    Link k only depends on :math:`\\theta_1..\\theta_k`, so the map is built
    link by link on the prefix grids :math:`R^k`: for every prefix cell whose
    earlier links are free, link k is tested from its start joint along all R
    grid directions at once (one dot product per cell and disc), then rotated
    from absolute to relative angle. A prefix already in collision stays in
    collision for every continuation and is skipped. On the grid every
    absolute angle :math:`\\varphi_k` is again a grid angle, index
    :math:`(i_1 + \\dots + i_k) \\bmod R`, so cosines and sines are table
    look-ups. The cost is :math:`O(R^n)`, in batches of bounded memory.
    """
    lengths = _check_lengths(lengths)
    n = len(lengths)
    if not isinstance(resolution, int | np.integer) or isinstance(resolution, bool):
        raise GeometryError(
            f"is {resolution!r}, expected an integer",
            element="resolution",
            hint="use an integer of at least 2 (e.g. 200)",
        )
    r = int(resolution)
    # The bool grid plus the joint table of the last prefix (24 bytes per prefix cell).
    check_grid_shape((r,) * n, bytes_per_cell=1.0 + 24.0 / max(r, 1), max_cells=max_cells)
    circles, polygons = _obstacles_from_spec(obstacles)
    rho = _check_radius(link_radius)
    blocked = base_blocking_obstacles(obstacles, rho)
    if blocked:
        return ArmGrid(np.ones((r,) * n, dtype=bool), lengths, rho, blocked)
    angle = _TWO_PI * np.arange(r) / r
    cos_sin = (np.cos(angle)[None, :], np.sin(angle)[None, :])  # (1, R) each
    cols = np.arange(r)
    start = np.zeros((1, 2))  # joint p_{k-1} of every prefix cell
    phi = np.zeros(1, dtype=np.int64)  # grid index of phi_{k-1} of every prefix cell
    blocked_prefix = np.zeros(1, dtype=bool)  # an earlier link already collides
    rows_per_batch = max(1, _BATCH_ELEMENTS // r)
    for k in range(n):
        count = len(start)
        hit = np.ones((count, r), dtype=bool)
        for lo in range(0, count, rows_per_batch):
            rows = np.arange(lo, min(lo + rows_per_batch, count))
            rows = rows[~blocked_prefix[rows]]
            if rows.size == 0:
                continue
            # by_direction[p, m]: link k from start[p] along grid angle m collides.
            by_direction = _link_hits(start[rows], lengths[k], cos_sin, circles, polygons, rho)
            # Relative angle i_k gives absolute angle m = (phi_{k-1} + i_k) mod R:
            # row p is by_direction[p] rotated left by phi_p, i.e. the length-R
            # window at offset phi_p of the row written twice (a row copy, no
            # per-cell gather).
            doubled = np.concatenate([by_direction, by_direction], axis=1)
            windows = sliding_window_view(doubled, r, axis=1)  # (P, R + 1, R) view
            hit[rows] = windows[np.arange(rows.size), phi[rows]]
        if k == n - 1:
            break
        phi_next = np.mod(phi[:, None] + cols[None, :], r)  # (count, R)
        start = (
            start[:, None, :]
            + lengths[k] * np.stack([cos_sin[0][0][phi_next], cos_sin[1][0][phi_next]], axis=-1)
        ).reshape(-1, 2)
        phi = phi_next.reshape(-1)
        blocked_prefix = hit.reshape(-1)
    occupancy = hit.reshape((r,) * n)
    return ArmGrid(occupancy, lengths, rho, ())


def _link_hits(
    start: np.ndarray,
    length: float,
    cos_sin: tuple[np.ndarray, np.ndarray],
    circles: list[tuple[int, float, float, float]],
    polygons: list[tuple[int, np.ndarray]],
    rho: float,
) -> np.ndarray:
    """Collisions of links from ``start`` (P, 2) along every grid direction, (P, R).

    The link from :math:`a =` ``start[p]`` along :math:`u_m = (\\cos, \\sin)
    (2\\pi m/R)` is the segment :math:`a + t u_m`, :math:`t \\in [0, L]`.
    Against a disc of centre c and radius :math:`r' = r + \\rho`, with
    :math:`w = c - a`, :math:`d = |w| > r'` and :math:`\\tau = \\sqrt{d^2 - r'^2}`
    (the tangent length), the directions that hit form one arc around
    :math:`w`:

    .. math::

        w \\cdot u_m \\ge \\begin{cases}
            \\tau & L \\ge \\tau \\text{ (the ray's tangent cone)}\\\\
            (d^2 + L^2 - r'^2) / 2L & d - r' \\le L < \\tau
                \\text{ (the tip reaches the disc)}\\\\
            +\\infty & L < d - r'
        \\end{cases}

    and every direction hits when :math:`d \\le r'`. So one threshold per
    row (the square roots are per row) and one dot product per cell.
    """
    cos_m, sin_m = cos_sin
    ax, ay = start[:, :1], start[:, 1:]  # (P, 1)
    shape = (len(start), cos_m.shape[1])
    hit = np.zeros(shape, dtype=bool)
    # Reused buffers: (P, R) temporaries are large enough that fresh
    # allocations would be page-faulted in on every obstacle.
    dot, tmp, test = np.empty(shape), np.empty(shape), np.empty(shape, dtype=bool)
    for _, cx, cy, rad in circles:
        wx, wy = cx - ax, cy - ay
        reach = rad + rho
        d2 = wx * wx + wy * wy
        tau2 = d2 - reach * reach
        with np.errstate(invalid="ignore", divide="ignore"):
            tau = np.sqrt(np.maximum(tau2, 0.0))
            tip = (d2 + length * length - reach * reach) / (2.0 * length)
            d = np.sqrt(d2)
        threshold = np.where(length >= tau, tau, np.where(length >= d - reach, tip, np.inf))
        threshold = np.where(tau2 <= 0.0, -np.inf, threshold)
        partial = np.isfinite(threshold[:, 0])
        hit[threshold[:, 0] == -np.inf] = True  # the link starts inside the disc
        if partial.all():
            np.multiply(wx, cos_m, out=dot)
            np.multiply(wy, sin_m, out=tmp)
            dot += tmp
            np.greater_equal(dot, threshold, out=test)
            hit |= test
        elif partial.any():
            # Only rows from which the disc is within reach need the dot products.
            sel = np.flatnonzero(partial)
            hit[sel] |= wx[sel] * cos_m + wy[sel] * sin_m >= threshold[sel]
    for _, poly in polygons:
        # Rows whose link cannot reach the polygon's bounding disc are skipped.
        centre = 0.5 * (poly.min(axis=0) + poly.max(axis=0))
        radius = float(np.max(np.hypot(*(poly - centre).T)))
        near = np.hypot(ax[:, 0] - centre[0], ay[:, 0] - centre[1]) <= length + rho + radius
        sel = np.flatnonzero(near & ~hit.all(axis=1))
        if sel.size:
            sx, sy = ax[sel], ay[sel]
            hit[sel] |= _polygon_hits(sx, sy, sx + length * cos_m, sy + length * sin_m, poly, rho)
    return hit


def _polygon_hits(
    ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray, poly: np.ndarray, rho: float
) -> np.ndarray:
    """Segments from ``a`` (P, 1) to ``b`` (P, R) within ``rho`` of a closed polygon, (P, R).

    The distance is 0 when ``a`` is inside (crossing number of the ray
    towards +x) or the segment properly crosses an edge; otherwise it is the
    least of the four endpoint-to-segment distances over all edges. One
    polygon edge at a time, so that terms depending on ``a`` alone stay
    (P, 1).
    """
    nxt = np.roll(poly, -1, axis=0)
    inside = np.zeros(ax.shape, dtype=bool)
    crossing = np.zeros(bx.shape, dtype=bool)
    d2 = np.full(bx.shape, np.inf)
    dx, dy = bx - ax, by - ay
    for (ux, uy), (vx, vy) in zip(poly.tolist(), nxt.tolist(), strict=True):
        # Crossing number of a with the ray towards +x, (P, 1).
        straddle = (uy > ay) != (vy > ay)
        slope = (vx - ux) / (vy - uy) if vy != uy else 0.0
        inside ^= straddle & (ux + (ay - uy) * slope > ax)
        fx, fy = vx - ux, vy - uy
        s1 = dx * (uy - ay) - dy * (ux - ax)
        s2 = dx * (vy - ay) - dy * (vx - ax)
        s3 = fx * (ay - uy) - fy * (ax - ux)  # (P, 1)
        s4 = fx * (by - uy) - fy * (bx - ux)
        crossing |= (s1 * s2 < 0) & (s3 * s4 < 0)
        d2 = np.minimum(d2, _point_segment_dist2(ax, ay, ux, uy, vx, vy))
        d2 = np.minimum(d2, _point_segment_dist2(bx, by, ux, uy, vx, vy))
        d2 = np.minimum(d2, _point_segment_dist2(ux, uy, ax, ay, bx, by))
        d2 = np.minimum(d2, _point_segment_dist2(vx, vy, ax, ay, bx, by))
    return inside | crossing | (d2 <= rho * rho)


def _check_lengths(lengths: ArrayLike) -> np.ndarray:
    try:
        arr = np.asarray(lengths, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        arr = np.array([np.nan])
    if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise GeometryError(
            f"{lengths!r} are not positive finite link lengths",
            element="lengths",
            hint="give one positive length per link, e.g. 1,1",
        )
    return arr


def _check_radius(link_radius: float) -> float:
    try:
        rho = check_real(link_radius, "link_radius", finite=False, error=GeometryError)
    except GeometryError:
        rho = float("nan")
    if not np.isfinite(rho) or rho < 0:
        raise GeometryError(
            f"is {link_radius!r}, expected a finite number >= 0",
            element="link_radius",
            hint="use 0 for segment links or a positive capsule radius",
        )
    return rho


def _obstacles_from_spec(
    obstacles: Sequence[Obstacle],
) -> tuple[list[tuple[int, float, float, float]], list[tuple[int, np.ndarray]]]:
    """Split obstacles into ``(index, cx, cy, r)`` circles and ``(index, polygon)``."""
    circles: list[tuple[int, float, float, float]] = []
    polygons: list[tuple[int, np.ndarray]] = []
    obstacles = check_sequence(obstacles, "obstacles", error=GeometryError)
    for i, ob in enumerate(obstacles):
        if isinstance(ob, CircleObstacle):
            values = (ob.cx, ob.cy, ob.r)
        else:
            try:
                arr = np.asarray(ob, dtype=np.float64)
            except (TypeError, ValueError):
                arr = np.array(np.nan)
            if arr.ndim == 2:
                polygons.append((i, polygon_from_vertices(arr, element=f"obstacles[{i}]")))
                continue
            if arr.shape != (3,):
                raise GeometryError(
                    f"has shape {arr.shape}; expected a circle (cx, cy, r) or an (m, 2) polygon",
                    element=f"obstacles[{i}]",
                    hint="use CircleObstacle(cx, cy, r) or a list of [x, y] vertices",
                )
            values = tuple(float(x) for x in arr)
        cx, cy, r = (float(x) for x in values)
        if not np.all(np.isfinite([cx, cy, r])) or r < 0:
            raise GeometryError(
                f"circle ({cx:g}, {cy:g}, {r:g}) needs a finite centre and radius >= 0",
                element=f"obstacles[{i}]",
                hint="give cx,cy,r with r >= 0",
            )
        circles.append((i, cx, cy, r))
    return circles, polygons


def _segments_hit(
    p0: np.ndarray,
    p1: np.ndarray,
    circles: list[tuple[int, float, float, float]],
    polygons: list[tuple[int, np.ndarray]],
    rho: float,
) -> np.ndarray:
    """Whether segments ``p0 p1`` (N, 2) are within ``rho`` of any obstacle, (N,)."""
    hit = np.zeros(len(p0), dtype=bool)
    if circles:
        c = np.array([[cx, cy] for _, cx, cy, _ in circles])  # (M, 2)
        reach = np.array([r for *_, r in circles]) + rho  # (M,)
        ax, ay = p0[:, :1], p0[:, 1:]
        bx, by = p1[:, :1], p1[:, 1:]
        d2 = _point_segment_dist2(c[:, 0], c[:, 1], ax, ay, bx, by)  # (N, M)
        hit |= np.any(d2 <= reach * reach, axis=1)
    for _, poly in polygons:
        todo = np.flatnonzero(~hit)
        if todo.size:
            a, b = p0[todo], p1[todo]
            hit[todo] = _polygon_hits(a[:, :1], a[:, 1:], b[:, :1], b[:, 1:], poly, rho)[:, 0]
    return hit


def _point_segment_dist2(
    cx: np.ndarray, cy: np.ndarray, ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray
) -> np.ndarray:
    """Squared distance from points ``c`` to segments ``ab``, all broadcast.

    .. math:: t = \\operatorname{clip}\\left(\\frac{(c - a)\\cdot(b - a)}{|b - a|^2}, 0, 1\\right),
        \\quad d^2 = |c - a - t(b - a)|^2
    """
    dx, dy = bx - ax, by - ay
    wx, wy = cx - ax, cy - ay
    dd = dx * dx + dy * dy
    t = np.clip((wx * dx + wy * dy) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    ex, ey = wx - t * dx, wy - t * dy
    return ex * ex + ey * ey
