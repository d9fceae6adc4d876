"""The state behind the arm explorer: obstacles, their C-obstacles, the pictures.

No browser here: this is what the page shows, computed by the library's own
grid code (:func:`cspace_ompl.geometry2d.arm_cspace_grid`), one grid per
obstacle so that moving one obstacle recomputes one grid. The union of the
per-obstacle grids is the C-obstacle map of all of them (a configuration
collides when some link touches some obstacle), which the tests compare
with one call of ``arm_cspace_grid`` on every obstacle.

Picture conventions: ``image[row, col]`` with ``col = i_1`` (θ₁ along +x)
and ``row = i_2`` (θ₂ along +y, row 0 at the bottom), which is how viser
lays an image on the plane z = 0 seen from above.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError
from ..geometry2d import CircleObstacle, arm_cspace_grid, arm_in_collision, cell_from_config

__all__ = ["FREE_RGB", "PALETTE", "ArmCspace", "MovableObstacle"]

FREE_RGB = (247, 247, 243)
#: C-obstacle colours, one per obstacle (the workspace disc has the same hue).
#: Never orange: orange is the robot.
PALETTE = (
    (52, 101, 164),
    (78, 154, 6),
    (117, 80, 123),
    (40, 150, 160),
    (143, 89, 2),
    (85, 87, 83),
)
_TWO_PI = 2.0 * np.pi


@dataclass
class MovableObstacle:
    """A disc, or a polygon given around its centre, that can be moved in the plane."""

    cx: float
    cy: float
    r: float = 0.0
    polygon: np.ndarray | None = None  # (m, 2), relative to (cx, cy)

    def shape(self):
        """The obstacle as ``arm_cspace_grid`` takes it."""
        if self.polygon is None:
            return CircleObstacle(self.cx, self.cy, self.r)
        return self.polygon + np.array([self.cx, self.cy])


class ArmCspace:
    """A planar n-R arm (n = 2 or 3) among movable obstacles, and its C-space grid.

    Parameters
    ----------
    lengths : sequence of float, length n
    obstacles : sequence of MovableObstacle
    link_radius : float
    resolution : int
        Cells per joint, R (128 gives the 128 × 128 map of the 2R arm).

    Attributes
    ----------
    grids : list of ndarray of bool, shape (R,) * n
        ``grids[k]``: the C-obstacle of obstacle k alone.
    q : ndarray, shape (n,)
        The arm's configuration, angles in [0, 2π).
    """

    def __init__(
        self,
        lengths: Sequence[float],
        obstacles: Sequence[MovableObstacle],
        *,
        link_radius: float = 0.0,
        resolution: int = 128,
        q=None,
    ) -> None:
        self.lengths = np.asarray(lengths, dtype=float)
        self.n = len(self.lengths)
        if self.n not in (2, 3):
            raise GeometryError(f"has {self.n} links", element="arm", hint="use a 2R or 3R arm")
        self.link_radius = float(link_radius)
        self.resolution = int(resolution)
        self.obstacles = list(obstacles)
        self.grids = [self._grid(ob) for ob in self.obstacles]
        self.q = np.zeros(self.n) if q is None else np.mod(np.asarray(q, dtype=float), _TWO_PI)

    def _grid(self, ob: MovableObstacle) -> np.ndarray:
        return arm_cspace_grid(
            [ob.shape()], self.resolution, lengths=self.lengths, link_radius=self.link_radius
        ).occupancy

    # -- changes -------------------------------------------------------------------
    def move_obstacle(self, k: int, cx: float, cy: float) -> None:
        """Move obstacle ``k`` to ``(cx, cy)`` and recompute its C-obstacle."""
        ob = self.obstacles[k]
        ob.cx, ob.cy = float(cx), float(cy)
        self.grids[k] = self._grid(ob)

    def set_config(self, q) -> None:
        """Put the arm at ``q`` (wrapped to [0, 2π))."""
        q = np.asarray(q, dtype=float).reshape(-1)
        if len(q) != self.n or not np.all(np.isfinite(q)):
            raise GeometryError(f"{q} is not a {self.n}-joint configuration", element="q")
        self.q = np.mod(q, _TWO_PI)

    # -- queries -------------------------------------------------------------------
    @property
    def shapes(self) -> list:
        return [ob.shape() for ob in self.obstacles]

    @property
    def occupancy(self) -> np.ndarray:
        """Union of the per-obstacle grids, shape (R,) * n."""
        if not self.grids:
            return np.zeros((self.resolution,) * self.n, dtype=bool)
        return np.logical_or.reduce(self.grids)

    def in_collision(self, q=None) -> bool:
        """Exact (not gridded) collision test of ``q`` (default: the arm's own)."""
        q = self.q if q is None else np.asarray(q, dtype=float)
        return bool(arm_in_collision(q, self.lengths, self.shapes, self.link_radius))

    def hit_by(self, q=None) -> list[int]:
        """Indices of the obstacles the arm touches at ``q``."""
        q = self.q if q is None else np.asarray(q, dtype=float)
        return [
            k
            for k, s in enumerate(self.shapes)
            if arm_in_collision(q, self.lengths, [s], self.link_radius)
        ]

    def cell(self, q=None) -> tuple[int, ...]:
        """Grid cell of ``q`` (library convention, :func:`cell_from_config`)."""
        q = self.q if q is None else q
        return tuple(int(v) for v in cell_from_config(q, self.resolution))

    def slice_index(self) -> int:
        """For 3R: the θ₃ slice the 2-D picture shows (the arm's own θ₃)."""
        return self.cell()[2] if self.n == 3 else 0

    def labels(self, k3: int | None = None) -> np.ndarray:
        """Per-cell obstacle label of the (θ₁, θ₂) picture, shape (R, R), 0 = free.

        ``labels[i1, i2] = 1 + k`` for the first obstacle k whose C-obstacle
        holds the cell (for 3R: in slice ``k3``).
        """
        r = self.resolution
        out = np.zeros((r, r), dtype=np.int16)
        for k in range(len(self.grids) - 1, -1, -1):
            g = self.grids[k] if self.n == 2 else self.grids[k][:, :, k3]
            out[g] = k + 1
        return out

    def image(self, scale: int = 4) -> np.ndarray:
        """RGB picture of the (θ₁, θ₂) map (for 3R the arm's θ₃ slice), (sR, sR, 3) uint8.

        Row ``s·i_2 + a``, column ``s·i_1 + b`` (0 ≤ a, b < s) is cell
        ``(i_1, i_2)``: free cells in :data:`FREE_RGB`, C-obstacle cells in
        the colour of their obstacle (:data:`PALETTE`).
        """
        lab = self.labels(self.slice_index() if self.n == 3 else None)
        colours = np.array([FREE_RGB, *PALETTE], dtype=np.uint8)
        idx = np.where(lab > 0, (lab - 1) % len(PALETTE) + 1, 0)
        rgb = colours[idx.T]  # (R, R, 3): row = i2, col = i1
        if scale > 1:
            rgb = np.repeat(np.repeat(rgb, scale, axis=0), scale, axis=1)
        return np.ascontiguousarray(rgb)

    def joints(self, q=None) -> np.ndarray:
        """Joint positions p_0..p_n of the arm at ``q``, shape (n + 1, 2)."""
        from ..geometry2d import joint_positions_from_angles

        q = self.q if q is None else q
        return joint_positions_from_angles(np.asarray(q, dtype=float), self.lengths)
