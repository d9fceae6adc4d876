"""Simple polygons: validation, normalisation, orientation and JSON loading.

Every polygon that enters :mod:`cspace_ompl.geometry2d` goes through
:func:`polygon_from_vertices` first. It turns whatever the user wrote (either
orientation, any start vertex, repeated or collinear vertices) into the one
*normal form* the rest of the package relies on:

* an ``(n, 2)`` float64 array, ``n >= 3``, the closing vertex not repeated;
* counter-clockwise (positive signed area);
* no two consecutive vertices equal and no vertex collinear with its
  neighbours (zero-width "spikes" are removed as well);
* starting at the lowest vertex in ``(y, x)`` lexicographic order;
* simple (no two edges meet except consecutive ones at their common vertex).

Anything that cannot be brought into that form -- fewer than three vertices,
zero area, a self-intersection, NaN or infinite coordinates, a malformed file
-- raises :class:`~cspace_ompl.errors.GeometryError` naming the file, the
element and the fix.

Collinearity is decided with a tolerance scaled to the rounding error of the
cross product: a vertex ``b`` between ``a`` and ``c`` is collinear when

.. math::

    |(b - a) \\times (c - b)| \\le 64\\,\\varepsilon\\, M\\,(|b - a| + |c - b|),

where :math:`M` is the largest absolute coordinate and :math:`\\varepsilon`
the float64 machine epsilon. That is the size of the error the subtractions
themselves introduce, so only vertices that are collinear up to rounding are
dropped.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
from numpy.typing import ArrayLike

from cspace_ompl._checks import check_array, check_path
from cspace_ompl.errors import GeometryError

__all__ = [
    "assert_polygon_equal",
    "is_convex",
    "polygon_from_json",
    "polygon_from_vertices",
    "rolled_to_lowest_vertex",
    "signed_area",
]

_EPS = np.finfo(np.float64).eps

# Beyond this many vertices the O(n^2) simplicity test of a non-convex polygon
# is processed in chunks of this many edge pairs to bound the memory.
_PAIR_CHUNK = 1 << 21


def signed_area(vertices: ArrayLike) -> float:
    """Signed area of a closed polygon by the shoelace formula.

    Parameters
    ----------
    vertices : array-like, shape (n, 2)
        Vertices in order; the closing vertex is not repeated.

    Returns
    -------
    area : float
        Positive for counter-clockwise vertex order, negative for clockwise.

    Notes
    -----
    .. math::

        A = \\tfrac12 \\sum_{i=0}^{n-1} (x_i y_{i+1} - x_{i+1} y_i),
        \\qquad (x_n, y_n) = (x_0, y_0).
    """
    v = _vertices(vertices)
    # Shift to the first vertex so the products stay small (less cancellation).
    d = v - v[0]
    x, y = d[:, 0], d[:, 1]
    # Elementwise, not np.dot: BLAS on strided views is slow and threads badly.
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


def rolled_to_lowest_vertex(vertices: ArrayLike) -> np.ndarray:
    """Cyclically shift a polygon so that it starts at its lowest vertex.

    Parameters
    ----------
    vertices : array-like, shape (n, 2)

    Returns
    -------
    rolled : ndarray, shape (n, 2)
        The same cyclic sequence, starting at the vertex that is smallest in
        ``(y, x)`` lexicographic order (lowest, then leftmost).
    """
    v = _vertices(vertices)
    # O(n): the lowest y, then the leftmost among the (few) ties.
    ties = np.flatnonzero(v[:, 1] == v[:, 1].min())
    start = int(ties[np.argmin(v[ties, 0])])
    return np.concatenate([v[start:], v[:start]]) if start else v


def is_convex(polygon: ArrayLike) -> bool:
    """Whether a polygon in normal form is convex.

    Parameters
    ----------
    polygon : array-like, shape (n, 2)
        A polygon as returned by :func:`polygon_from_vertices` (CCW, without
        collinear vertices).

    Returns
    -------
    convex : bool
        True when every turn is a left turn, i.e. the cross product
        :math:`(v_i - v_{i-1}) \\times (v_{i+1} - v_i)` is positive for all
        :math:`i`. For a simple CCW polygon that is equivalent to convexity.
    """
    v = _vertices(polygon, "polygon")
    e_out = _edges(v)
    e_in = _previous(e_out)
    return bool((_cross(e_in, e_out) > 0.0).all())


def polygon_from_vertices(
    vertices: ArrayLike,
    *,
    file: str | os.PathLike[str] | None = None,
    element: str = "vertices",
) -> np.ndarray:
    """Validate a simple polygon and bring it into normal form.

    Parameters
    ----------
    vertices : array-like, shape (n, 2)
        Vertices in either orientation, starting anywhere, possibly with
        repeated or collinear vertices. A closing vertex equal to the first
        one is allowed and dropped.
    file : str or path-like, optional
        The file the vertices came from, named in errors.
    element : str, default "vertices"
        The name of the vertex list, named in errors (``vertices[3]``).

    Returns
    -------
    polygon : ndarray, shape (m, 2), float64
        CCW, ``m >= 3``, no duplicate or collinear vertices, starting at the
        lowest ``(y, x)`` vertex. ``m <= n``.

    Raises
    ------
    GeometryError
        Wrong shape, non-finite coordinates, fewer than 3 vertices, zero
        area, or a self-intersection.

    Notes
    -----
    A convex polygon is recognised, and thereby proven simple, in O(n): all
    turns left and a total turning of exactly :math:`2\\pi`. Any other
    polygon gets the O(n^2) edge-pair intersection test (vectorised; about
    1 s at 2,000 vertices).
    """
    try:
        v = np.asarray(vertices, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise GeometryError(
            f"cannot be read as numbers ({exc})",
            file=file,
            element=element,
            hint="give a list of [x, y] pairs of numbers",
        ) from None
    if v.ndim != 2 or v.shape[1] != 2:
        raise GeometryError(
            f"has shape {v.shape}, expected (n, 2)",
            file=file,
            element=element,
            hint="give a list of [x, y] pairs",
        )
    finite = np.isfinite(v)
    if not finite.all():
        i = int(np.flatnonzero(~finite)[0]) // 2
        raise GeometryError(
            f"coordinate {v[i].tolist()} is not finite",
            file=file,
            element=f"{element}[{i}]",
            hint="replace NaN/inf coordinates by finite numbers",
        )
    if len(v) < 3:
        raise GeometryError(
            f"has {len(v)} vertices; a polygon needs at least 3",
            file=file,
            element=element,
            hint="list at least three non-collinear [x, y] vertices",
        )
    index = np.arange(len(v))
    v, index = _drop_degenerate(v, index)
    if len(v) < 3:
        raise GeometryError(
            "has zero area: all vertices are duplicates or collinear",
            file=file,
            element=element,
            hint="list at least three non-collinear [x, y] vertices",
        )
    area = signed_area(v)
    if area < 0.0:
        v, index = v[::-1].copy(), index[::-1].copy()
        area = -area
    if not _is_convex_simple(v):
        crossing = _first_crossing(v)
        if crossing is not None:
            i, j = crossing
            n = len(v)
            raise GeometryError(
                f"is self-intersecting: edge {index[i]}->{index[(i + 1) % n]} meets "
                f"edge {index[j]}->{index[(j + 1) % n]}",
                file=file,
                element=element,
                hint="reorder the vertices so that the boundary does not cross itself",
            )
    extent = float(np.max(np.ptp(v, axis=0)))
    if area <= 1e-12 * extent * extent:
        raise GeometryError(
            f"has zero area (area {area:.3g} for extent {extent:.3g})",
            file=file,
            element=element,
            hint="list at least three non-collinear [x, y] vertices",
        )
    return rolled_to_lowest_vertex(v)


def polygon_from_json(path: str | os.PathLike[str]) -> np.ndarray:
    """Load a polygon file ``{"vertices": [[x, y], ...]}``.

    Parameters
    ----------
    path : str or path-like
        A UTF-8 JSON file whose top level is an object with a ``"vertices"``
        list of ``[x, y]`` number pairs.

    Returns
    -------
    polygon : ndarray, shape (m, 2)
        The polygon in normal form (see :func:`polygon_from_vertices`).

    Raises
    ------
    GeometryError
        Unreadable file, malformed JSON, a missing or malformed ``vertices``
        list, or a degenerate polygon. The message names the file.
    """
    from .._readers import decode_utf8, read_bounded
    from .._yaml import json_guard

    path = check_path(path, "path", error=GeometryError)
    if not path.exists():
        raise GeometryError(
            "cannot be read (No such file or directory)",
            file=path,
            hint="pass an existing, readable UTF-8 JSON polygon file",
        )
    # a regular UTF-8 file under max_json_mb, nested at most max_depth deep (Hardening II)
    raw_bytes = read_bounded(path, kind="polygon", limit="max_json_mb", error=GeometryError)
    text = decode_utf8(raw_bytes, path, "polygon file", GeometryError)
    try:
        data = json.loads(text, parse_int=json_guard(text, path, GeometryError))
    except json.JSONDecodeError as exc:
        raise GeometryError(
            f"is not valid JSON: {exc.msg}",
            file=path,
            element=f"line {exc.lineno} column {exc.colno}",
            hint='write the polygon as {"vertices": [[x, y], ...]}',
        ) from None
    if not isinstance(data, dict) or "vertices" not in data:
        raise GeometryError(
            'has no top-level "vertices" key',
            file=path,
            hint='write the polygon as {"vertices": [[x, y], ...]}',
        )
    raw = data["vertices"]
    if not isinstance(raw, list):
        raise GeometryError(
            f"is a {type(raw).__name__}, expected a list of [x, y] pairs",
            file=path,
            element="vertices",
            hint='write the polygon as {"vertices": [[x, y], ...]}',
        )
    for i, item in enumerate(raw):
        ok = (
            isinstance(item, list)
            and len(item) == 2
            and all(isinstance(c, int | float) and not isinstance(c, bool) for c in item)
        )
        if not ok:
            raise GeometryError(
                f"is {json.dumps(item)}, expected a pair of numbers [x, y]",
                file=path,
                element=f"vertices[{i}]",
                hint="write every vertex as [x, y] with two numbers",
            )
    return polygon_from_vertices(raw, file=path, element="vertices")


def assert_polygon_equal(
    actual: ArrayLike, desired: ArrayLike, *, atol: float = 1e-9, rtol: float = 1e-9
) -> None:
    """Assert that two polygons are the same point set boundary.

    Both are normalised first (orientation, start vertex, duplicate and
    collinear vertices), then compared vertex by vertex.

    Parameters
    ----------
    actual, desired : array-like, shape (n, 2)
    atol, rtol : float
        Tolerances passed to :func:`numpy.testing.assert_allclose`.

    Raises
    ------
    AssertionError
        Different vertex counts or coordinates.
    """
    a = polygon_from_vertices(actual, element="actual")
    d = polygon_from_vertices(desired, element="desired")
    if a.shape != d.shape:
        raise AssertionError(
            f"polygons differ in vertex count: {len(a)} != {len(d)}\nactual:\n{a}\ndesired:\n{d}"
        )
    np.testing.assert_allclose(a, d, atol=atol, rtol=rtol)


def _vertices(v, name: str = "vertices") -> np.ndarray:
    """``v`` as a float (n, 2) array with n >= 1 (as is when it is one: the hot path)."""
    if not (type(v) is np.ndarray and v.dtype == np.float64 and v.ndim == 2 and v.shape[1] == 2):
        v = check_array(v, name, shape=(None, 2), finite=False, error=GeometryError)
    if not len(v):
        raise GeometryError(f"{name} has no vertices", hint="give a list of [x, y] pairs")
    return v


def _edges(v: np.ndarray) -> np.ndarray:
    """Edge vectors ``v[i+1] - v[i]`` of a closed polygon, shape (n, 2)."""
    e = np.empty_like(v)
    np.subtract(v[1:], v[:-1], out=e[:-1])
    np.subtract(v[0], v[-1], out=e[-1])
    return e


def _previous(a: np.ndarray) -> np.ndarray:
    """``a[i-1]`` for every i (cyclic), faster than ``np.roll`` on small arrays."""
    return np.concatenate([a[-1:], a[:-1]])


def _cross(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Z component of the cross product of ``(..., 2)`` vectors."""
    return u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]


def _drop_degenerate(v: np.ndarray, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Remove repeated and collinear vertices (spikes included) until none is left.

    ``index`` tracks the original position of each kept vertex so that errors
    can name the user's vertex numbers.
    """
    scale = float(max(v.max(initial=0.0), -v.min(initial=0.0)))
    while len(v) >= 3:
        e_out = np.empty_like(v)
        np.subtract(v[1:], v[:-1], out=e_out[:-1])
        np.subtract(v[0], v[-1], out=e_out[-1])
        ex, ey = e_out[:, 0], e_out[:, 1]
        length = np.sqrt(ex * ex + ey * ey)
        keep = length > 8.0 * _EPS * scale
        if not keep.all():
            v, index = v[keep], index[keep]
            continue
        # Edge i-1 is the incoming edge of vertex i.
        cross = np.empty_like(length)
        np.subtract(ex[:-1] * ey[1:], ey[:-1] * ex[1:], out=cross[1:])
        cross[0] = ex[-1] * ey[0] - ey[-1] * ex[0]
        tol = length.copy()
        tol[1:] += length[:-1]
        tol[0] += length[-1]
        tol *= 64.0 * _EPS * scale
        collinear = np.abs(cross) <= tol
        if not collinear.any():
            break
        v, index = v[~collinear], index[~collinear]
    return v, index


def _is_convex_simple(v: np.ndarray) -> bool:
    """All left turns and total turning exactly 2π: a convex simple polygon.

    A pentagram also turns left everywhere but turns 4π in total, so the
    second condition is what rules out self-overlapping "convex" stars.
    """
    e_out = _edges(v)
    e_in = _previous(e_out)
    cross = _cross(e_in, e_out)
    if not np.all(cross > 0.0):
        return False
    dot = np.sum(e_in * e_out, axis=1)
    turning = float(np.sum(np.arctan2(cross, dot)))
    return abs(turning - 2.0 * math.pi) < 1e-6


def _first_crossing(v: np.ndarray) -> tuple[int, int] | None:
    """First pair of edges ``(i, j)``, ``i < j``, that meet illegally, or None.

    Edges ``i`` (from ``v[i]`` to ``v[i+1]``) and ``j`` meet illegally when
    they are not consecutive and share a point (touching counts). O(n^2)
    pairs, vectorised over blocks of rows to bound the memory.
    """
    n = len(v)
    p, q = v, v + _edges(v)
    scale = float(np.max(np.abs(v)))
    rows = max(1, _PAIR_CHUNK // n)
    cols = np.arange(n)
    for start in range(0, n, rows):
        i_block = np.arange(start, min(start + rows, n))
        i, j = np.meshgrid(i_block, cols, indexing="ij")
        # Consecutive edges always share their vertex; after _drop_degenerate
        # they cannot overlap, so only contacts of non-consecutive edges count.
        wanted = (j > i + 1) & ~((i == 0) & (j == n - 1))
        i, j = i[wanted], j[wanted]
        hit = _segments_meet(p[i], q[i], p[j], q[j], scale)
        bad = np.flatnonzero(hit)
        if bad.size:
            k = int(bad[0])
            return int(i[k]), int(j[k])
    return None


def _segments_meet(
    p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray, scale: float
) -> np.ndarray:
    """Whether closed segments ``p1q1`` and ``p2q2`` share a point, shape (N,).

    Orientation signs within rounding error of zero count as zero, so
    touching (a vertex on another edge) is reported as meeting.
    """
    tol = 64.0 * _EPS * scale * scale
    slack = 8.0 * _EPS * scale
    d1 = q1 - p1
    d2 = q2 - p2
    signs = [
        np.where(np.abs(o) <= tol, 0.0, np.sign(o))
        for o in (
            _cross(d1, p2 - p1),
            _cross(d1, q2 - p1),
            _cross(d2, p1 - p2),
            _cross(d2, q1 - p2),
        )
    ]
    s1, s2, s3, s4 = signs
    proper = (s1 * s2 < 0) & (s3 * s4 < 0)

    def on_segment(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
        # c is collinear with ab; is it within the bounding box of ab?
        lo = np.minimum(a, b) - slack
        hi = np.maximum(a, b) + slack
        return np.all((c >= lo) & (c <= hi), axis=-1)

    touch = (
        ((s1 == 0) & on_segment(p1, q1, p2))
        | ((s2 == 0) & on_segment(p1, q1, q2))
        | ((s3 == 0) & on_segment(p2, q2, p1))
        | ((s4 == 0) & on_segment(p2, q2, q1))
    )
    return proper | touch
