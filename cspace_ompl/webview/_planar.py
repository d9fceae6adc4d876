"""Drawing planar shapes in a viser scene seen from above (z up, the plane z = h)."""

from __future__ import annotations

import numpy as np

__all__ = [
    "add_axes",
    "add_polygon",
    "drag_point",
    "outline_segments",
    "polygon_mesh",
    "round_ticks",
    "top_down_camera",
]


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


def add_axes(
    scene,
    name: str,
    lo,
    hi,
    *,
    xticks,
    yticks,
    xlabel: str,
    ylabel: str,
    color=(70, 70, 80),
    z: float = 0.0,
    xlabel_at_end: bool = False,
) -> list[str]:
    """Axes along the bottom and left edges of the rectangle ``lo``..``hi`` (x, y).

    Parameters
    ----------
    xticks, yticks : sequence of (float, str)
        Tick positions in world coordinates and their labels.
    xlabel, ylabel : str
        Axis titles, units included (e.g. ``"x (m)"``); they are our own
        text, never a file's.
    xlabel_at_end : bool
        Put the x title at the right end of its axis, level with the tick
        labels (for a panel with another one close below), instead of
        centred under them.

    Returns
    -------
    list of str
        Every label drawn (tick labels, then the two titles), for tests.

    Notes
    -----
    The axis lines sit a little outside the rectangle (3 % of its larger
    side), ticks point outwards, and the labels are viser labels (text drawn
    in WebGL, anchored so they never overlap the rectangle).
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    pad = 0.03 * float(np.max(hi - lo))
    tick = 0.6 * pad
    yb, xl = lo[1] - pad, lo[0] - pad  # the bottom axis' y, the left axis' x
    segs = [
        [[lo[0], yb, z], [hi[0], yb, z]],
        [[xl, lo[1], z], [xl, hi[1], z]],
    ]
    segs += [[[x, yb, z], [x, yb - tick, z]] for x, _ in xticks]
    segs += [[[xl, y, z], [xl - tick, y, z]] for y, _ in yticks]
    scene.add_line_segments(
        f"{name}/lines",
        np.asarray(segs, dtype=np.float32),
        colors=color,
        thickness=1.5,
        thickness_units="screen",
    )
    drawn = []
    for k, (x, text) in enumerate(xticks):
        scene.add_label(f"{name}/x{k}", text, position=(x, yb - 1.5 * tick, z), anchor="top-center")
        drawn.append(text)
    for k, (y, text) in enumerate(yticks):
        scene.add_label(
            f"{name}/y{k}", text, position=(xl - 1.5 * tick, y, z), anchor="center-right"
        )
        drawn.append(text)
    scene.add_label(
        f"{name}/xlabel",
        xlabel,
        position=(hi[0], yb - 1.5 * tick, z)
        if xlabel_at_end
        else ((lo[0] + hi[0]) / 2, yb - 4.5 * tick, z),
        anchor="top-right" if xlabel_at_end else "top-center",
    )
    scene.add_label(
        f"{name}/ylabel",
        ylabel,
        position=(xl - 1.5 * tick, hi[1] + 2.5 * tick, z),
        anchor="bottom-center",
    )
    return [*drawn, xlabel, ylabel]


def round_ticks(lo: float, hi: float, target: int = 5) -> np.ndarray:
    """Tick values in ``[lo, hi]`` at a round step (1, 2 or 5 × 10^k), about ``target`` of them."""
    raw = (hi - lo) / max(target, 1)
    mag = 10.0 ** np.floor(np.log10(raw))
    step = next(m * mag for m in (1.0, 2.0, 5.0, 10.0) if m * mag >= raw)
    first = np.ceil(lo / step - 1e-9) * step
    return np.arange(first, hi + 1e-9 * step, step)


def drag_point(event, z: float = 0.0) -> np.ndarray:
    """Where a viser drag's pointer is on the plane ``z``: (x, y).

    viser gives ``end_position`` on a plane through the grab point facing the
    camera. The pages are seen from above, but a camera set while the page
    is open is not exactly vertical (seen: the plane tilted so ``z`` reached
    −0.8 across the C-space square, and the arm went 11 cells off), so the
    pointer's ray, from the camera through ``end_position``, is intersected
    with the drawing's plane instead.
    """
    p = np.asarray(event.end_position, dtype=float)
    try:
        cam = np.asarray(event.client.camera.position, dtype=float)
    except AttributeError:  # no client camera known: the plane through the grab point
        return p[:2]
    d = p - cam
    if not abs(d[2]) > 1e-12:
        return p[:2]
    return (cam + d * ((z - cam[2]) / d[2]))[:2]
