"""Points spread uniformly over obstacle surfaces: a simulated scan of a world.

:func:`surface_points` draws ``n`` points on the surfaces of obstacles,
uniformly by area (each obstacle gets points in proportion to its area), in
the world frame. The benchmarks and tests use it to turn a scene's obstacles
into the point cloud a depth sensor would see of them (all sides at once).

=========  ==============================================================
kind       surface (area)
=========  ==============================================================
box        six faces (2 (xy + yz + zx))
sphere     the sphere (4 π r²)
cylinder   side and two discs (2 π r l + 2 π r²)
capsule    side and two hemispheres (2 π r l + 4 π r²)
cone       side and base (π r √(r² + l²) + π r²)
mesh       its triangles, by area
=========  ==============================================================
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["surface_points"]


def _areas(ob) -> float:
    s = ob.size
    if ob.kind == "box":
        return 2.0 * (s[0] * s[1] + s[1] * s[2] + s[2] * s[0])
    if ob.kind == "sphere":
        return 4.0 * np.pi * s[0] ** 2
    if ob.kind == "cylinder":
        return 2.0 * np.pi * s[0] * s[1] + 2.0 * np.pi * s[0] ** 2
    if ob.kind == "capsule":
        return 2.0 * np.pi * s[0] * s[1] + 4.0 * np.pi * s[0] ** 2
    if ob.kind == "cone":
        return np.pi * s[0] * np.hypot(s[0], s[1]) + np.pi * s[0] ** 2
    if ob.kind == "mesh":
        v, f = _mesh(ob)
        t = v[f]
        return float(
            np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum() / 2
        )
    raise InputError(f"surface_points: obstacle '{ob.name}' of kind {ob.kind!r} has no surface")


def _mesh(ob):
    if ob.vertices is not None:
        return np.asarray(ob.vertices), np.asarray(ob.faces)
    from ._shapes import load_mesh

    return load_mesh(ob.filename, ob.size)


def _disc(rng, n, r):
    a = rng.uniform(0, 2 * np.pi, n)
    rad = r * np.sqrt(rng.uniform(0, 1, n))
    return np.column_stack([rad * np.cos(a), rad * np.sin(a)])


def _local(ob, n: int, rng) -> np.ndarray:
    """n points on the surface of ``ob`` in its own frame."""
    s = ob.size
    if ob.kind == "box":
        x, y, z = s
        faces = np.array([y * z, y * z, x * z, x * z, x * y, x * y])
        which = rng.choice(6, n, p=faces / faces.sum())
        p = rng.uniform(-0.5, 0.5, (n, 3)) * np.array(s)
        axis = which // 2
        p[np.arange(n), axis] = np.where(which % 2, 0.5, -0.5) * np.array(s)[axis]
        return p
    if ob.kind == "sphere":
        d = rng.normal(size=(n, 3))
        return s[0] * d / np.linalg.norm(d, axis=1, keepdims=True)
    r, length = s[0], (s[1] if len(s) > 1 else 0.0)
    if ob.kind == "cylinder":
        side, cap = 2 * np.pi * r * length, np.pi * r * r
        which = rng.choice(3, n, p=np.array([side, cap, cap]) / (side + 2 * cap))
        a = rng.uniform(0, 2 * np.pi, n)
        p = np.column_stack([r * np.cos(a), r * np.sin(a), rng.uniform(-length / 2, length / 2, n)])
        caps = which > 0
        p[caps, :2] = _disc(rng, int(caps.sum()), r)
        p[caps, 2] = np.where(which[caps] == 1, -length / 2, length / 2)
        return p
    if ob.kind == "capsule":
        side, ends = 2 * np.pi * r * length, 4 * np.pi * r * r
        on_side = rng.uniform(0, side + ends, n) < side
        a = rng.uniform(0, 2 * np.pi, n)
        p = np.column_stack([r * np.cos(a), r * np.sin(a), rng.uniform(-length / 2, length / 2, n)])
        k = int((~on_side).sum())
        d = rng.normal(size=(k, 3))
        d = r * d / np.linalg.norm(d, axis=1, keepdims=True)
        d[:, 2] += np.where(d[:, 2] >= 0, length / 2, -length / 2)
        p[~on_side] = d
        return p
    if ob.kind == "cone":  # apex at +length/2, base disc at -length/2
        side, base = np.pi * r * np.hypot(r, length), np.pi * r * r
        on_side = rng.uniform(0, side + base, n) < side
        t = np.sqrt(rng.uniform(0, 1, n))  # distance from the apex, as a fraction
        a = rng.uniform(0, 2 * np.pi, n)
        p = np.column_stack([t * r * np.cos(a), t * r * np.sin(a), length / 2 - t * length])
        k = int((~on_side).sum())
        p[~on_side, :2] = _disc(rng, k, r)
        p[~on_side, 2] = -length / 2
        return p
    v, f = _mesh(ob)
    t = v[f]
    area = np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    which = rng.choice(len(f), n, p=area / area.sum())
    u, w = rng.uniform(0, 1, n), rng.uniform(0, 1, n)
    flip = u + w > 1
    u[flip], w[flip] = 1 - u[flip], 1 - w[flip]
    tri = t[which]
    return tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + w[:, None] * (tri[:, 2] - tri[:, 0])


def surface_points(obstacles, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` points (n, 3) on the obstacles' surfaces, uniform by area, world frame.

    Parameters
    ----------
    obstacles : sequence of Obstacle
        Primitives or meshes (their unpadded surfaces).
    n : int
    rng : numpy.random.Generator
    """
    from .._checks import check_int
    from ._obstacle import Obstacle

    n = check_int(n, "surface_points(): n", lo=0)
    if not isinstance(rng, np.random.Generator):
        raise InputError(
            f"surface_points(): rng must be a numpy Generator, not {type(rng).__name__}",
            hint="pass numpy.random.default_rng(seed)",
        )
    if isinstance(obstacles, Obstacle):
        obstacles = [obstacles]
    try:
        obs = list(obstacles)
    except TypeError:
        obs = [obstacles]
    bad = [type(o).__name__ for o in obs if not isinstance(o, Obstacle)]
    if bad:
        raise InputError(
            f"surface_points(): obstacles must be Obstacle objects, not {bad[0]}",
            hint="pass world.obstacles or a list of Obstacle",
        )
    if not obs or n == 0:
        return np.zeros((0, 3))
    area = np.array([_areas(o) for o in obs], dtype=float)
    counts = rng.multinomial(int(n), area / area.sum())
    out = []
    for o, k in zip(obs, counts):
        if k:
            p = _local(o, int(k), rng)
            out.append(p @ o.pose[:3, :3].T + o.pose[:3, 3])
    return np.concatenate(out) if out else np.zeros((0, 3))
