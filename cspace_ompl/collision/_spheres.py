"""Sphere sets that bound a shape from outside and from inside.

The fast checker decides most (shape, obstacle) pairs without FCL:

* **outer spheres** cover the shape -- for meshes, its surface, which is all
  FCL tests -- so if none of them reaches an obstacle, the pair is provably
  free;
* **inner spheres** lie inside the shape (primitives only), so if one of them
  reaches clearly into an obstacle, the pair provably collides.

Only the pairs neither test decides go to FCL's narrow phase, whose verdict is
then final. The covers (shape frame, ``(centres (k, 3), radii (k,))``):

========= ================================================ =====================
shape     outer                                            inner
========= ================================================ =====================
sphere    itself                                           itself
box       bounding spheres of a grid of near-cubic cells   spheres of radius
                                                           ``min(h)`` along the box
cylinder  spheres of radius ``√(r² + (l/2n)²)`` on the     spheres of radius
          axis, one per slice of height ``l/n``            ``min(r, l/2)`` on the axis
capsule   spheres of radius ``r + s/2`` at the midpoints   spheres of radius ``r``
          of ``n`` axis pieces of length ``s``             on the axis
cone      one sphere per axial slice                       none
mesh      one sphere per cluster of triangles (k-means on  spread surface vertices
          centroids), radius = its farthest vertex         (radius 0), against
                                                           obstacles only
========= ================================================ =====================
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["inner_spheres", "mesh_clusters", "outer_spheres", "surface_probes"]


def _box_grid(h: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    n = np.clip(np.ceil(np.minimum(2 * h / cell, 64) - 1e-9), 1, 64).astype(int)
    axes = [np.linspace(-hi + hi / ni, hi - hi / ni, ni) for hi, ni in zip(h, n)]
    centres = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    half_cell = h / n
    return centres, np.full(len(centres), float(np.linalg.norm(half_cell)))


def outer_spheres(kind: str, params, vertices=None, faces=None, max_spheres: int = 16):
    """Spheres covering a shape (its surface, for meshes).

    Parameters
    ----------
    kind : {"sphere", "box", "cylinder", "capsule", "cone", "mesh"}
    params : tuple
        sphere (r,); box (x, y, z) full edges; cylinder, capsule and cone
        (radius, length) along z.
    vertices, faces : ndarray, for meshes.
    """
    if kind == "sphere":
        return np.zeros((1, 3)), np.array([float(params[0])])
    if kind == "box":
        h = np.asarray(params, dtype=float) / 2
        return _box_grid(h, cell=max(2 * float(h.min()), float(np.max(h)) * 2 / 3))
    if kind in ("cylinder", "capsule", "cone"):
        r, hl = float(params[0]), float(params[1]) / 2
        ratio = hl / max(r, 1e-9)
        n = max(1, min(max_spheres, math.ceil(ratio) if math.isfinite(ratio) else max_spheres))
        s = 2 * hl / n
        z = -hl + s * (np.arange(n) + 0.5)
        centres = np.stack([np.zeros(n), np.zeros(n), z], -1)
        if kind == "capsule":
            # the capsule is the union of balls of radius r centred on its axis
            return centres, np.full(n, r + s / 2)
        if kind == "cylinder":
            return centres, np.full(n, math.hypot(r, s / 2))
        # cone, apex at +hl: slice radius shrinks linearly; cover each slice's frustum
        r_bottom = r * (hl - (z - s / 2)) / (2 * hl)
        return centres, np.hypot(r_bottom, s / 2)
    if kind == "mesh":
        centres, radii, _ = mesh_clusters(vertices, faces, max_spheres)
        return centres, radii
    raise ValueError(kind)


def mesh_clusters(vertices, faces, max_spheres: int = 16):
    """Outer spheres of a mesh and the cluster of every triangle.

    Returns ``(centres (k, 3), radii (k,), labels (F,))``: triangle ``f`` lies in
    sphere ``labels[f]`` (every point of a triangle is a convex combination of its
    vertices, so a ball holding the vertices holds the triangle).
    """
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    tri = v[f]  # (F, 3, 3)
    k = min(max_spheres, len(f))
    labels = _kmeans(tri.mean(axis=1), k)
    keep = [j for j in range(k) if np.any(labels == j)]
    remap = {j: i for i, j in enumerate(keep)}
    labels = np.array([remap[j] for j in labels], dtype=np.int64)
    centres, radii = [], []
    for j in range(len(keep)):
        sel = tri[labels == j].reshape(-1, 3)
        c = 0.5 * (sel.min(axis=0) + sel.max(axis=0))
        centres.append(c)
        radii.append(float(np.max(np.linalg.norm(sel - c, axis=1))))
    return np.array(centres), np.array(radii) * (1 + 1e-9) + 1e-12, labels


def inner_spheres(kind: str, params, max_spheres: int = 16):
    """Spheres inside a primitive shape (empty for cones and meshes)."""
    if kind == "sphere":
        return np.zeros((1, 3)), np.array([float(params[0])])
    if kind == "box":
        h = np.asarray(params, dtype=float) / 2
        r = float(h.min())
        n = np.clip(np.ceil(np.minimum(h / r, max_spheres) - 1e-9), 1, max_spheres).astype(int)
        axes = [
            np.linspace(-(hi - r), hi - r, ni) if ni > 1 else np.zeros(1) for hi, ni in zip(h, n)
        ]
        centres = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        return centres, np.full(len(centres), r)
    if kind in ("cylinder", "capsule"):
        r, hl = float(params[0]), float(params[1]) / 2
        rad = r if kind == "capsule" else min(r, hl)
        reach = hl if kind == "capsule" else hl - rad
        ratio = reach / max(rad, 1e-9)
        n = max(
            1, min(max_spheres, (math.ceil(ratio) + 1) if math.isfinite(ratio) else max_spheres)
        )
        z = np.linspace(-reach, reach, n) if n > 1 else np.zeros(1)
        return np.stack([np.zeros(n), np.zeros(n), z], -1), np.full(n, rad)
    return np.zeros((0, 3)), np.zeros(0)


def _kmeans(x: np.ndarray, k: int, iters: int = 20) -> np.ndarray:
    """Deterministic k-means labels (farthest-point initialisation)."""
    centres = [x[0]]
    d = np.linalg.norm(x - x[0], axis=1)
    for _ in range(1, k):
        centres.append(x[int(np.argmax(d))])
        d = np.minimum(d, np.linalg.norm(x - centres[-1], axis=1))
    c = np.array(centres)
    labels = np.zeros(len(x), dtype=int)
    for _ in range(iters):
        labels = np.argmin(((x[:, None, :] - c[None]) ** 2).sum(-1), axis=1)
        new = np.array(
            [x[labels == j].mean(axis=0) if np.any(labels == j) else c[j] for j in range(k)]
        )
        if np.allclose(new, c):
            break
        c = new
    return labels


def surface_probes(vertices, k: int = 24) -> np.ndarray:
    """``k`` mesh vertices spread over the mesh (farthest-point sampling).

    A vertex lies on the mesh surface, so one found inside an obstacle proves
    that a triangle touches it -- which is exactly what FCL tests for meshes.
    """
    v = np.asarray(vertices, dtype=float)
    k = min(k, len(v))
    chosen = [0]
    d = np.linalg.norm(v - v[0], axis=1)
    for _ in range(1, k):
        i = int(np.argmax(d))
        chosen.append(i)
        d = np.minimum(d, np.linalg.norm(v - v[i], axis=1))
    return v[chosen]
