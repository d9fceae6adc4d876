"""Minkowski sums of polygons.

Convex polygons are summed exactly in linear time by merging their edge
directions (the rotating-calipers construction). Non-convex simple polygons
are cut into convex pieces (ear-clipping triangulation, then Hertel-Mehlhorn
merging of triangles across diagonals), the pieces are summed pairwise, and
the union of those convex sums is taken with shapely (imported only then):

.. math::

    A \\oplus B = \\{a + b : a \\in A, b \\in B\\}
    = \\bigcup_{i, j} A_i \\oplus B_j
    \\quad\\text{for}\\quad A = \\bigcup_i A_i,\\; B = \\bigcup_j B_j .
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cspace_ompl.errors import GeometryError

from ._polygon import (
    _EPS,
    _cross,
    _drop_degenerate,
    _edges,
    is_convex,
    polygon_from_vertices,
    rolled_to_lowest_vertex,
    signed_area,
)

__all__ = [
    "PolygonWithHoles",
    "convex_pieces_from_polygon",
    "minkowski_pieces",
    "minkowski_sum",
    "minkowski_sum_convex",
    "negated_polygon",
    "triangles_from_polygon",
]

_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class PolygonWithHoles:
    """A polygonal region: an outer boundary minus zero or more holes.

    Attributes
    ----------
    exterior : ndarray, shape (n, 2)
        Outer boundary in normal form (CCW, starting at the lowest ``(y, x)``
        vertex, no collinear vertices).
    holes : tuple of ndarray, each shape (m_k, 2)
        Hole boundaries, each in the same normal form (CCW as well; the
        region is ``exterior`` minus the interiors of the holes).
    """

    exterior: np.ndarray
    holes: tuple[np.ndarray, ...] = ()

    @property
    def area(self) -> float:
        """Area of the region, :math:`A_{ext} - \\sum_k A_{hole,k}`."""
        return signed_area(self.exterior) - sum(signed_area(h) for h in self.holes)


def negated_polygon(polygon: ArrayLike) -> np.ndarray:
    """The point reflection :math:`-A = \\{-a : a \\in A\\}` of a polygon.

    Parameters
    ----------
    polygon : array-like, shape (n, 2)

    Returns
    -------
    negated : ndarray, shape (m, 2)
        In normal form. A point reflection is a rotation by π, so the
        orientation is kept and only the start vertex changes.
    """
    return polygon_from_vertices(-polygon_from_vertices(polygon))


def minkowski_sum_convex(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Minkowski sum of two convex polygons in O(|A| + |B|).

    Parameters
    ----------
    a : array-like, shape (n, 2)
    b : array-like, shape (m, 2)
        Convex polygons in any orientation, starting at any vertex, possibly
        with duplicate or collinear vertices.

    Returns
    -------
    s : ndarray, shape (k, 2)
        :math:`A \\oplus B`, CCW, starting at its lowest ``(y, x)`` vertex,
        without collinear vertices; ``k <= n + m``.

    Raises
    ------
    GeometryError
        A degenerate polygon, or one that is not convex (use
        :func:`minkowski_sum`).

    Notes
    -----
    Both polygons are put in normal form, so each starts at its lowest
    vertex and its edge directions :math:`\\varphi = \\operatorname{atan2}
    (\\Delta y, \\Delta x) \\in [0, 2\\pi)` increase strictly around the
    boundary. The boundary of :math:`A \\oplus B` starts at
    :math:`a_0 + b_0` (the lexicographic minimum of a sum is the sum of the
    minima) and is the sequence of all edges of both polygons in order of
    direction -- the rotating-calipers merge. Because both direction lists
    are already sorted, a stable sort of their concatenation *is* that
    two-pointer merge: numpy's ``kind="stable"`` sort of float64 is timsort,
    which finds the two sorted runs and merges them in linear time. Ties
    (parallel edges) put A's edge first and leave a collinear vertex that is
    then dropped.

    Every output vertex is computed as ``a[i] + b[j]`` for the calipers
    indices ``(i, j)``, not as a running sum of edges, so it carries a single
    rounding error however many edges precede it.
    """
    a = _convex_normal_form(a, "A")
    b = _convex_normal_form(b, "B")
    na, nb = len(a), len(b)
    angles = np.concatenate([_edge_angles(a), _edge_angles(b)])
    order = np.argsort(angles, kind="stable")
    from_a = order < na
    # After k merged edges, i edges of A and k - i edges of B have been used.
    taken_a = np.concatenate([[0], np.cumsum(from_a)[:-1]])
    taken_b = np.arange(na + nb) - taken_a
    # Index n means "all edges used", i.e. back at vertex 0: pad instead of modulo.
    s = np.concatenate([a, a[:1]])[taken_a] + np.concatenate([b, b[:1]])[taken_b]
    s, _ = _drop_degenerate(s, np.arange(len(s)))
    return rolled_to_lowest_vertex(s)


def triangles_from_polygon(polygon: ArrayLike) -> np.ndarray:
    """Ear-clipping triangulation of a simple polygon.

    Parameters
    ----------
    polygon : array-like, shape (n, 2)
        A simple polygon; it is put in normal form first.

    Returns
    -------
    triangles : ndarray, shape (t, 3), int
        Indices into the normal-form polygon
        (``polygon_from_vertices(polygon)``), each triple CCW. ``t = n - 2``
        unless clipping made a vertex collinear, in which case it is dropped
        without a (zero-area) triangle. The triangles cover the polygon and
        have disjoint interiors.

    Notes
    -----
    O(n^2) ear tests, each vectorised over the remaining vertices. A vertex
    is an ear when it is a strict left turn and no other remaining vertex
    lies in the *closed* triangle it spans, so a diagonal never touches the
    boundary.
    """
    v = polygon_from_vertices(polygon)
    scale = float(np.max(np.abs(v)))
    idx = list(range(len(v)))
    triangles: list[tuple[int, int, int]] = []
    cursor = 0
    while len(idx) > 3:
        m = len(idx)
        rest = np.array(idx)
        for step in range(m):
            t = (cursor + step) % m
            ip, ic, inx = idx[t - 1], idx[t], idx[(t + 1) % m]
            pa, pb, pc = v[ip], v[ic], v[inx]
            e1, e2 = pb - pa, pc - pb
            tol = 64.0 * _EPS * scale * (np.hypot(*e1) + np.hypot(*e2))
            turn = float(_cross(e1, e2))
            if abs(turn) <= tol and float(np.dot(e1, e2)) > 0.0:
                del idx[t]  # straight vertex left over by clipping: no triangle
                cursor = t % (m - 1)
                break
            if turn <= tol:
                continue
            others = rest[(rest != ip) & (rest != ic) & (rest != inx)]
            if others.size and np.any(_in_closed_triangle(v[others], pa, pb, pc, scale)):
                continue
            triangles.append((ip, ic, inx))
            del idx[t]
            cursor = t % (m - 1)
            break
        else:
            raise GeometryError(
                "ear clipping found no ear (numerically degenerate polygon)",
                element="polygon",
                hint="remove near-touching or near-collinear vertices",
            )
    if len(idx) == 3:
        triangles.append((idx[0], idx[1], idx[2]))
    return np.array(triangles, dtype=np.intp).reshape(-1, 3)


def convex_pieces_from_polygon(polygon: ArrayLike) -> list[np.ndarray]:
    """Decompose a simple polygon into convex pieces.

    Parameters
    ----------
    polygon : array-like, shape (n, 2)

    Returns
    -------
    pieces : list of ndarray, each shape (m_k, 2)
        Convex polygons in normal form with disjoint interiors whose union is
        the polygon. A convex input is returned as the single piece.

    Notes
    -----
    Hertel-Mehlhorn: triangulate (:func:`triangles_from_polygon`), then
    remove every diagonal whose removal keeps the merged piece convex. The
    result has at most four times the minimum number of convex pieces.
    """
    v = polygon_from_vertices(polygon)
    if is_convex(v):
        return [v]
    scale = float(np.max(np.abs(v)))
    pieces: dict[int, list[int]] = {}
    owner: dict[tuple[int, int], int] = {}
    for pid, tri in enumerate(triangles_from_polygon(v).tolist()):
        pieces[pid] = tri
        for k in range(3):
            owner[(tri[k], tri[(k + 1) % 3])] = pid
    diagonals = [(u, w) for (u, w) in owner if u < w and (w, u) in owner]
    for u, w in diagonals:
        p_id, q_id = owner.get((u, w)), owner.get((w, u))
        if p_id is None or q_id is None or p_id == q_id:
            continue
        merged = _splice(pieces[p_id], pieces[q_id], u, w)
        if _turns_left_at(v, merged, u, scale) and _turns_left_at(v, merged, w, scale):
            for k, x in enumerate(pieces[q_id]):
                owner[(x, pieces[q_id][(k + 1) % len(pieces[q_id])])] = p_id
            del owner[(u, w)], owner[(w, u)]
            pieces[p_id] = merged
            del pieces[q_id]
    return [_convex_normal_form(v[p], "piece") for p in pieces.values()]


def minkowski_pieces(a: ArrayLike, b: ArrayLike) -> list[np.ndarray]:
    """Convex pieces whose union is :math:`A \\oplus B`.

    Parameters
    ----------
    a, b : array-like, shapes (n, 2) and (m, 2)
        Simple polygons (convex or not).

    Returns
    -------
    pieces : list of ndarray
        :math:`A_i \\oplus B_j` for all convex pieces of both polygons, each
        convex and in normal form. The pieces overlap; their union is exact.
        Useful for exact point-membership tests without shapely.
    """
    pa = convex_pieces_from_polygon(a)
    pb = convex_pieces_from_polygon(b)
    return [minkowski_sum_convex(x, y) for x in pa for y in pb]


def minkowski_sum(a: ArrayLike, b: ArrayLike) -> PolygonWithHoles:
    """Minkowski sum of two simple polygons.

    Parameters
    ----------
    a, b : array-like, shapes (n, 2) and (m, 2)
        Simple polygons, convex or not, in any orientation.

    Returns
    -------
    s : PolygonWithHoles
        :math:`A \\oplus B`. It is connected (a sum of connected sets) but
        can have holes when the inputs are not convex. Two convex inputs go
        through :func:`minkowski_sum_convex` and need no shapely.

    Raises
    ------
    GeometryError
        A degenerate input polygon.
    """
    pa = polygon_from_vertices(a, element="A")
    pb = polygon_from_vertices(b, element="B")
    if is_convex(pa) and is_convex(pb):
        return PolygonWithHoles(minkowski_sum_convex(pa, pb))
    from .._optional import require

    require("shapely", feature="the Minkowski sum of non-convex polygons")
    from shapely import union_all
    from shapely.geometry import Polygon
    from shapely.geometry.polygon import orient

    union = union_all([Polygon(p) for p in minkowski_pieces(pa, pb)])
    if union.geom_type != "Polygon":
        # The pieces of a connected sum overlap pairwise along shared edges,
        # so anything else means a numerical failure of the union.
        raise GeometryError(
            f"the union of the convex sums is a {union.geom_type}, expected one polygon",
            element="A ⊕ B",
            hint="check the inputs for near-degenerate edges",
        )
    union = orient(union, sign=1.0)
    exterior = polygon_from_vertices(np.asarray(union.exterior.coords)[:-1], element="A ⊕ B")
    min_area = 1e-9 * signed_area(exterior)
    holes = []
    for ring in union.interiors:
        coords = np.asarray(ring.coords)[:-1]
        if len(coords) >= 3 and abs(signed_area(coords)) > min_area:
            holes.append(polygon_from_vertices(coords, element="A ⊕ B hole"))
    return PolygonWithHoles(exterior, tuple(holes))


def _convex_normal_form(polygon: ArrayLike, name: str) -> np.ndarray:
    v = polygon_from_vertices(polygon, element=name)
    if not is_convex(v):
        raise GeometryError(
            "is not convex",
            element=name,
            hint="use minkowski_sum, which decomposes non-convex polygons",
        )
    return v


def _edge_angles(v: np.ndarray) -> np.ndarray:
    """Directions in [0, 2π) of the edges ``v[i] -> v[i+1]``, shape (n,)."""
    e = _edges(v)
    return np.mod(np.arctan2(e[:, 1], e[:, 0]), _TWO_PI)


def _in_closed_triangle(
    p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray, scale: float
) -> np.ndarray:
    """Whether points ``p`` (N, 2) lie in the closed CCW triangle abc, shape (N,)."""
    tol = 64.0 * _EPS * scale * scale
    return (
        (_cross(b - a, p - a) >= -tol)
        & (_cross(c - b, p - b) >= -tol)
        & (_cross(a - c, p - c) >= -tol)
    )


def _splice(p: list[int], q: list[int], u: int, w: int) -> list[int]:
    """Merge CCW piece ``p`` (with edge u->w) and ``q`` (with edge w->u)."""
    i = p.index(w)
    p_rot = p[i:] + p[:i]  # w ... u
    j = q.index(u)
    q_rot = q[j:] + q[:j]  # u ... w
    return p_rot + q_rot[1:-1]


def _turns_left_at(v: np.ndarray, piece: list[int], vertex: int, scale: float) -> bool:
    """Whether the CCW piece is convex (or straight) at ``vertex``."""
    k = piece.index(vertex)
    a = v[piece[k - 1]]
    b = v[vertex]
    c = v[piece[(k + 1) % len(piece)]]
    e1, e2 = b - a, c - b
    tol = 64.0 * _EPS * scale * (np.hypot(*e1) + np.hypot(*e2))
    return float(_cross(e1, e2)) >= -tol
