"""Small spheres over a robot shape's surface, grouped under its outer spheres.

Against an obstacle, a mesh link's outer spheres (16 of them, 5-18 cm on the
shipped arm) are tight enough: one signed distance each. Against a point
cloud they are not: a ball of 10 cm near a scanned surface holds hundreds of
points. So each robot shape also carries a **surface cover** for clouds:

* meshes: the triangles split (midpoints) until no edge exceeds ``rho``, the
  pieces grouped by the cube of edge ``rho`` their centroid falls in, by the
  outer sphere their parent triangle lies in, and by the convex part (connected
  component) it belongs to; one sphere per group, through the group's farthest
  vertex (a ball holding a triangle's vertices holds the triangle, which is all
  FCL tests for meshes), with one point of the surface inside it (the
  centroid of one of its pieces: a proof of a hit when it lies inside an
  element);
* primitives (solids to FCL): their outer spheres themselves.

A mesh's surface sphere also keeps its triangle pieces, so an element found
near it is decided exactly against them (a sphere meets a triangle iff its
centre lies within its radius of it).

Rows (shape frame): centre (3), radius, convex part (index among the shape's
parts), a surface point (3) and whether it is one (1.0; primitives 0.0). Under
each outer sphere the surface spheres are grouped again by cubes of ``MID ·
rho`` under **middle spheres** (each holding its surface spheres), so a cloud
check skips every sphere under an outer or middle sphere it proved free.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PC_WIDTH", "SS_WIDTH", "build_surface_cover", "surface_cover"]

SS_C, SS_R, SS_PART, SS_P, SS_HASP, SS_WIDTH = 0, 3, 4, 5, 8, 9
#: Columns of a triangle piece: its three vertices (9), the centre (3) and radius (1)
#: of a ball holding it (the kernels skip a piece that ball proves too far).
PC_V, PC_C, PC_R, PC_WIDTH = 0, 9, 12, 13

#: Largest edge (m) of the triangle pieces, and the edge of the grouping cubes.
RHO = 0.012
#: The middle spheres group the surface spheres in cubes of this many ``RHO``.
MID = 4


def _split(tri: np.ndarray, parent: np.ndarray, rho: float):
    """Midpoint subdivision of triangles (n, 3, 3) until every edge is at most rho."""
    done_t, done_p = [], []
    while len(tri):
        e = np.linalg.norm(tri[:, [1, 2, 0]] - tri, axis=2).max(axis=1)
        small = e <= rho
        done_t.append(tri[small])
        done_p.append(parent[small])
        big, par = tri[~small], parent[~small]
        if not len(big):
            break
        a, b, c = big[:, 0], big[:, 1], big[:, 2]
        ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
        tri = np.concatenate(
            [np.stack(t, axis=1) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))]
        )
        parent = np.tile(par, 4)
    return np.concatenate(done_t), np.concatenate(done_p)


_CACHE: dict = {}


def surface_cover(shape, outer: np.ndarray, parts: list, rho: float = RHO):
    """:func:`build_surface_cover`, kept per process by the shape's content (checkers
    of one robot share it)."""
    import hashlib

    h = hashlib.blake2b(digest_size=16)
    h.update(f"{shape.kind}|{tuple(shape.size)}|{rho!r}|{len(parts)}".encode())
    for a in (shape.vertices, shape.faces, outer):
        if a is not None:
            h.update(np.ascontiguousarray(a).tobytes())
    key = h.hexdigest()
    out = _CACHE.get(key)
    if out is None:
        out = build_surface_cover(shape, outer, parts, rho)
        for a in out:
            a.setflags(write=False)
        if len(_CACHE) > 512:
            _CACHE.clear()
        _CACHE[key] = out
    return out


def build_surface_cover(shape, outer: np.ndarray, parts: list, rho: float = RHO):
    """The surface cover of a shape with outer spheres ``outer`` (k, 4) and convex
    parts ``parts`` (a mesh's vertex sets): ``(rows (n, SS_WIDTH), mids (w, 4), mid
    ranges (k + 1,), row ranges (w + 1,), pieces (t, PC_WIDTH), piece ranges (n + 1,))``
    -- the surface spheres, grouped under middle spheres, which are grouped under the
    outer spheres, and each surface sphere's triangle pieces (three vertices in the
    shape frame, then a ball around them: centroid ``c`` and ``max_i |v_i - c|``,
    rounded up; none for primitives)."""
    k = len(outer)
    if shape.kind != "mesh":
        rows = np.zeros((k, SS_WIDTH))
        rows[:, SS_C : SS_C + 3] = outer[:, :3]
        rows[:, SS_R] = outer[:, 3]
        steps = np.arange(k + 1, dtype=np.int64)
        none = np.zeros((0, PC_WIDTH)), np.zeros(k + 1, dtype=np.int64)
        return rows, np.array(outer[:, :4], dtype=float), steps, steps.copy(), *none
    v = np.asarray(shape.vertices, dtype=float)
    f = np.asarray(shape.faces, dtype=np.int64)
    tri = v[f]
    # the outer sphere each triangle lies in (its vertices inside: so is the triangle)
    d = np.linalg.norm(tri[:, :, None, :] - outer[None, None, :, :3], axis=3)  # (F, 3, k)
    inside = (d <= outer[None, None, :, 3] * (1 + 1e-9) + 1e-12).all(axis=1)
    q_of = np.where(inside.any(axis=1), inside.argmax(axis=1), -1)
    if np.any(q_of < 0):  # cannot happen with a valid cover: say so rather than miss one
        raise RuntimeError("a triangle lies in no outer sphere of its shape")
    part_of = _part_of_faces(v, f, parts)
    pieces, parent = _split(tri, np.arange(len(f)), rho)
    cen = pieces.mean(axis=1)
    cell = np.floor(cen / rho).astype(np.int64)
    key = np.column_stack([q_of[parent], part_of[parent], cell])
    order = np.lexsort(key.T[::-1])
    key, pieces, cen = key[order], pieces[order], cen[order]
    new = np.ones(len(key), dtype=bool)
    new[1:] = np.any(key[1:] != key[:-1], axis=1)
    first = np.flatnonzero(new)
    group = np.cumsum(new) - 1
    n = len(first)
    pts = pieces.reshape(-1, 3)  # sorted by group: reduce over consecutive runs
    g3 = np.repeat(group, 3)
    at = 3 * first
    lo = np.minimum.reduceat(pts, at, axis=0)
    hi = np.maximum.reduceat(pts, at, axis=0)
    centre = 0.5 * (lo + hi)
    r = np.maximum.reduceat(np.linalg.norm(pts - centre[g3], axis=1), at)
    rows = np.zeros((n, SS_WIDTH))
    rows[:, SS_C : SS_C + 3] = centre
    rows[:, SS_R] = r * (1 + 1e-9) + 1e-12
    rows[:, SS_PART] = key[first, 1]
    rows[:, SS_P : SS_P + 3] = cen[first]
    rows[:, SS_HASP] = 1.0
    rows, mids, mid_ranges, row_ranges, order = _grouped(rows, key[first, 0], k, rho)
    # the pieces, row by row in the new row order (a row's pieces are consecutive)
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    by_row = np.argsort(rank[group], kind="stable")
    tris = np.zeros((len(pieces), PC_WIDTH))
    tris[:, PC_V : PC_V + 9] = pieces[by_row].reshape(-1, 9)
    c = pieces[by_row].mean(axis=1)
    tris[:, PC_C : PC_C + 3] = c
    rad = np.linalg.norm(pieces[by_row] - c[:, None, :], axis=2).max(axis=1)
    tris[:, PC_R] = rad * (1 + 1e-9) + 1e-12  # rounding can only grow the ball
    piece_ranges = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(rank[group], minlength=n), out=piece_ranges[1:])
    return rows, mids, mid_ranges, row_ranges, tris, piece_ranges


def _grouped(rows: np.ndarray, outer_of: np.ndarray, k: int, rho: float):
    """Group surface spheres (of outer sphere ``outer_of``) under middle spheres,
    cubes of edge ``MID · rho`` per outer sphere. Returns ``(rows, mids (w, 4),
    mid ranges per outer sphere (k + 1,), row ranges per middle sphere (w + 1,))``,
    rows sorted by middle sphere."""
    cell = np.floor(rows[:, SS_C : SS_C + 3] / (MID * rho)).astype(np.int64)
    key = np.column_stack([outer_of, cell])
    order = np.lexsort(key.T[::-1])
    rows, key = rows[order], key[order]
    new = np.ones(len(key), dtype=bool)
    new[1:] = np.any(key[1:] != key[:-1], axis=1)
    group = np.cumsum(new) - 1
    w = int(group[-1]) + 1 if len(group) else 0
    c = rows[:, SS_C : SS_C + 3]
    at = np.flatnonzero(new)
    mids = np.zeros((w, 4))
    mids[:, :3] = 0.5 * (np.minimum.reduceat(c, at, axis=0) + np.maximum.reduceat(c, at, axis=0))
    r = np.maximum.reduceat(np.linalg.norm(c - mids[group, :3], axis=1) + rows[:, SS_R], at)
    mids[:, 3] = r * (1 + 1e-9) + 1e-12
    mid_ranges = np.zeros(k + 1, dtype=np.int64)
    np.cumsum(np.bincount(key[new, 0], minlength=k), out=mid_ranges[1:])
    row_ranges = np.zeros(w + 1, dtype=np.int64)
    np.cumsum(np.bincount(group, minlength=w), out=row_ranges[1:])
    return rows, mids, mid_ranges, row_ranges, order


def _part_of_faces(v: np.ndarray, f: np.ndarray, parts: list) -> np.ndarray:
    """The convex part (index into ``parts``) of every face: the part holding its
    first vertex (parts are connected components, so all three agree)."""
    if len(parts) <= 1:
        return np.zeros(len(f), dtype=np.int64)
    keys = {}
    for i, p in enumerate(parts):
        for row in np.round(np.asarray(p) / 1e-9).astype(np.int64):
            keys[tuple(row)] = i
    vk = np.round(v / 1e-9).astype(np.int64)
    out = np.zeros(len(f), dtype=np.int64)
    for j, face in enumerate(f):
        for idx in face:
            hit = keys.get(tuple(vk[idx]))
            if hit is not None:
                out[j] = hit
                break
    return out
