"""Drawing planar shapes in a viser scene seen from above (z up, the plane z = h)."""

from __future__ import annotations

import numpy as np

__all__ = ["add_polygon", "outline_segments", "polygon_mesh", "top_down_camera"]


def polygon_mesh(polygon, z: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """A flat triangulated polygon (any simple polygon): vertices (n, 3), faces (t, 3).

    The polygon is brought into the library's normal form first
    (:func:`~cspace_ompl.geometry2d.polygon_from_vertices`) and ear-clipped.
    """
    from ..geometry2d import polygon_from_vertices, triangles_from_polygon

    p = polygon_from_vertices(polygon)
    tri = triangles_from_polygon(p)
    v = np.column_stack([p, np.full(len(p), float(z))])
    return v, np.asarray(tri, dtype=np.int64).reshape(-1, 3)


def outline_segments(polygon, z: float = 0.0) -> np.ndarray:
    """Closed outline of a polygon as line segments, shape (n, 2, 3)."""
    p = np.asarray(polygon, dtype=float)
    q = np.column_stack([p, np.full(len(p), float(z))])
    return np.stack([q, np.roll(q, -1, axis=0)], axis=1).astype(np.float32)


def add_polygon(scene, name: str, polygon, color, *, z: float = 0.0, opacity=None, outline=None):
    """A filled polygon (double-sided) plus an optional outline; returns the fill's handle."""
    v, f = polygon_mesh(polygon, z)
    h = scene.add_mesh_simple(
        name,
        v,
        f,
        color=color,
        side="double",
        opacity=opacity,
        cast_shadow=False,
        receive_shadow=False,
    )
    if outline is not None:
        scene.add_line_segments(
            f"{name}_outline",
            outline_segments(polygon, z + 0.001),
            colors=outline,
            thickness=2.0,
            thickness_units="screen",
        )
    return h


def top_down_camera(view, lo, hi, fov_deg: float = 50.0, aspect: float = 956 / 800) -> tuple:
    """Put the camera above the rectangle ``lo``..``hi`` (x, y), looking straight down.

    ``aspect`` is the canvas width over height (the right-docked panel leaves
    about 956 × 800 of a 1280 × 800 window). Returns ``(position, look_at,
    up, fov_deg)``.
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    c = (lo + hi) / 2
    half_h = max((hi[1] - lo[1]) / 2, (hi[0] - lo[0]) / 2 / aspect) * 1.06
    height = half_h / np.tan(np.radians(fov_deg / 2))
    cam = ((c[0], c[1], height), (c[0], c[1], 0.0), (0.0, 1.0, 0.0), fov_deg)
    view.set_camera(*cam)
    return cam
