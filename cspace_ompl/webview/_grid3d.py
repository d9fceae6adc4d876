"""3-D pictures of a C-space grid: the torus T² it lives on, and voxels of a 3-D grid.

Both are drawn for a camera above the scene (the explorer's top-down view),
so each is turned to show its depth: the torus is tilted 58° about x, the
voxel cube turned 35° about z and tipped 55° about x.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TorusView", "VoxelView"]

_TWO_PI = 2.0 * np.pi


def _rot_x(deg: float) -> np.ndarray:
    t = np.radians(deg)
    return np.array([[1, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])


def _rot_z(deg: float) -> np.ndarray:
    t = np.radians(deg)
    return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])


class TorusView:
    """The grid of (θ₁, θ₂) cells on a torus centred at ``(cx, cy)``, of size ``w``.

    One coloured square point per cell, on a grey core a little thinner than
    the tube (it hides the cells on the far side), and the two seam circles.
    """

    def __init__(self, cx: float, cy: float, w: float) -> None:
        self.centre = np.array([cx, cy, 0.0])
        self.w = float(w)
        self._points = None
        self._shade = None

    def point(self, q, tube: float = 1.0) -> np.ndarray:
        """World point of ``q`` (θ₁ around the ring, θ₂ around the tube), shape (..., 3).

        .. math:: p = ((a + b\\cos θ_2)\\cos θ_1', (a + b\\cos θ_2)\\sin θ_1', b\\sin θ_2)

        with ``a = 0.62 w``, ``b = 0.3 w · tube`` and θ₁' = θ₁ − π/2, then
        tilted 58° about x: the camera above looks at the tube around θ₁ = π
        (the middle of the square) and sees its side.
        """
        q = np.asarray(q, dtype=float)
        big, small = 0.62 * self.w, 0.3 * self.w * tube
        t1, t2 = q[..., 0] - np.pi / 2, q[..., 1]
        ring = big + small * np.cos(t2)
        p = np.stack([ring * np.cos(t1), ring * np.sin(t1), small * np.sin(t2)], -1)
        return p @ _rot_x(58.0).T + self.centre

    def build(self, scene, resolution: int) -> None:
        """Add the core, the seams and the cell points (uncoloured) to ``scene``."""
        r = int(resolution)
        t = _TWO_PI * np.arange(r) / r
        grid = np.stack(np.meshgrid(t, t, indexing="ij"), -1)  # (R, R, 2) by (i1, i2)
        cells = self.point(grid).reshape(-1, 3)
        # Lambert shading (light from the camera side) so the tube reads as 3-D.
        normal = self.point(grid, tube=1.01).reshape(-1, 3) - cells
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        light = np.array([0.3, 0.4, 0.87])
        self._shade = (0.45 + 0.55 * np.clip(normal @ light, 0.0, 1.0))[:, None]
        m = 48
        s = _TWO_PI * np.arange(m) / m
        core = self.point(np.stack(np.meshgrid(s, s, indexing="ij"), -1), tube=0.93)
        i, j = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
        v00, v10 = (i * m + j).ravel(), (((i + 1) % m) * m + j).ravel()
        v01, v11 = (i * m + (j + 1) % m).ravel(), (((i + 1) % m) * m + (j + 1) % m).ravel()
        faces = np.concatenate([np.stack([v00, v10, v11], 1), np.stack([v00, v11, v01], 1)])
        scene.add_mesh_simple(
            "/torus/core", core.reshape(-1, 3), faces, color=(200, 200, 205), side="double"
        )
        # The seams: the square's left/right edges are the circle θ₁ = 0, its
        # bottom/top edges the circle θ₂ = 0.
        u = np.linspace(0.0, _TWO_PI, 129)
        zero = np.zeros_like(u)
        for name, q in (("seam1", np.stack([zero, u], -1)), ("seam2", np.stack([u, zero], -1))):
            pts = self.point(q, tube=1.08)
            scene.add_line_segments(
                f"/torus/{name}",
                np.stack([pts[:-1], pts[1:]], 1),
                colors=(90, 90, 100),
                thickness=1.5,
                thickness_units="screen",
            )
        self._points = scene.add_point_cloud(
            "/torus/cells",
            cells.astype(np.float32),
            colors=np.zeros((r * r, 3), np.uint8),
            point_size=1.25 * _TWO_PI * 0.92 * self.w / r,
            point_shape="square",
            precision="float32",
            point_shading="flat",
        )

    def set_colors(self, rgb: np.ndarray) -> None:
        """Colour the cells: ``rgb[i1, i2]`` (R, R, 3) uint8, shaded by the light."""
        cells = np.asarray(rgb, dtype=float).reshape(-1, 3) * self._shade
        self._points.colors = np.ascontiguousarray(cells.astype(np.uint8))


class VoxelView:
    """The blocked cells of a 3-D grid as voxels in a cube centred at ``(cx, cy)``.

    The cube [0, 2π)³ of side ``1.1 w`` is subsampled to at most 24³ cells and
    seen obliquely, so the θ₃ axis shows; colour goes from blue (θ₃ = 0) to
    pink (θ₃ near 2π).
    """

    def __init__(self, cx: float, cy: float, w: float) -> None:
        self.centre = np.array([cx, cy, 0.0])
        self.w = float(w)
        self._node = None

    def draw(self, scene, occupancy: np.ndarray) -> None:
        """Replace the voxels by those of ``occupancy`` (R, R, R) bool."""
        step = max(1, occupancy.shape[0] // 24)
        sub = occupancy[::step, ::step, ::step]
        idx = np.argwhere(sub)
        m = sub.shape[0]
        pts = (idx + 0.5) / m * (1.1 * self.w) - 0.55 * self.w
        pts = pts @ (_rot_x(-55.0) @ _rot_z(35.0)).T + self.centre
        colours = np.tile(np.array([[52, 101, 164]], np.uint8), (len(idx), 1))
        colours[:, 0] = (60 + 150 * idx[:, 2] / max(m - 1, 1)).astype(np.uint8)
        if self._node is not None:
            self._node.remove()
        self._node = scene.add_point_cloud(
            "/voxels/cells",
            pts.astype(np.float32).reshape(-1, 3),
            colors=colours,
            point_size=1.1 * self.w / m * 0.9,
            point_shape="square",
            precision="float32",
        )
