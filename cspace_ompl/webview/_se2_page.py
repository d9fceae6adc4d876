"""The SE(2) explorer: a polygon body among polygon obstacles, and its θ slices.

A body :math:`A` at pose :math:`(x, y, θ)` collides with obstacle :math:`B`
iff :math:`(x, y) \\in B \\oplus (-R_θ A)`. The page shows, from above:

* **workspace** (left): the body at its pose, the obstacles (drag them);
* **C-space slice** (right): the union of :math:`B_k \\oplus (-R_θ A)` over
  the obstacles at the θ of the slider, sampled on a grid of the same
  rectangle (the library's :func:`~cspace_ompl.geometry2d.cobstacle_pieces`
  and :func:`~cspace_ompl.geometry2d.points_in_pieces`); click it to move the
  body's reference point there;
* **the θ stack** (below): the K slices of
  :func:`~cspace_ompl.geometry2d.cobstacle_slices` side by side, the 3-D
  C-obstacle of the rotating body cut at θ_k = 2πk/K, the slice nearest to
  the body's θ framed in red.

The workspace and the slice have axes in metres (the slice's are the body's
reference point, where the C-obstacle is drawn); θ is shown and set in
degrees, one arrow-key press = 1° (:mod:`._config_slider`). A click on the
slice comes from viser's scene-wide click event (a click handler on the
image would make viser outline it in yellow while the pointer rests there).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ._arm_cspace import FREE_RGB, PALETTE
from ._config_slider import DEG, ConfigSlider
from ._planar import (
    add_axes,
    add_polygon,
    drag_point,
    outline_segments,
    round_ticks,
    top_down_camera,
)
from ._server import ViewServer

__all__ = ["LBODY", "SE2Explorer", "disc_polygon"]

#: The L-shaped body of ``robots/se2_lbody.urdf`` (metres, reference point at the corner).
LBODY = np.array([[0, 0], [0.6, 0], [0.6, 0.2], [0.2, 0.2], [0.2, 1.0], [0, 1.0]], dtype=float)
_BODY = (235, 140, 30)
_BODY_HIT = (220, 30, 30)
_TWO_PI = 2.0 * np.pi


class SE2Explorer:
    """Serve the SE(2) explorer.

    Parameters
    ----------
    robot : array-like, shape (n, 2)
        The body polygon in its frame.
    obstacles : sequence of array-like, each (m, 2)
        Obstacle polygons in the world frame.
    bounds : (x_min, x_max, y_min, y_max)
        The workspace rectangle (also the C-space slice's).
    pose : (x, y, θ)
    resolution : int
        Cells per side of the slice image.
    slices : int
        K slices of the θ stack (thumbnails in two rows).

    Attributes
    ----------
    pose : ndarray, shape (3,)
    obstacles : list of ndarray
    occupancy : ndarray of bool, shape (n_x, n_y)
        The slice shown: ``occupancy[i, j]`` for the cell centre
        ``(x_i, y_j)`` (the :class:`~cspace_ompl.geometry2d.SE2SliceGrid`
        convention).
    """

    def __init__(
        self,
        robot=LBODY,
        obstacles: Sequence = (),
        *,
        bounds=(-2.5, 2.5, -2.0, 2.0),
        pose=(-1.5, -0.5, 0.0),
        resolution: int = 128,
        slices: int = 8,
        host: str = "127.0.0.1",
        port: int = 0,
    ) -> None:
        from ..geometry2d import polygon_from_vertices

        self.robot = polygon_from_vertices(robot, element="robot")
        self.obstacles = [np.asarray(b, dtype=float) for b in obstacles]
        self.bounds = tuple(float(b) for b in bounds)
        self.pose = np.asarray(pose, dtype=float)
        self.resolution = int(resolution)
        self.slices = int(slices)
        x0, x1, y0, y1 = self.bounds
        self.span = (x1 - x0, y1 - y0)
        self.offset = 1.25 * self.span[0]  # the slice panel sits right of the workspace
        self.view = ViewServer(host, port, "cspace_ompl explore se2")
        self.url = self.view.url
        self.server = self.view.server
        self.server.gui.main_panel.dock_right()
        # Flat drawings seen from above: shadows add nothing but a render pass.
        self.server.scene.configure_default_lights(cast_shadow=False)
        try:
            self._build()
        except BaseException:
            self.view.stop()
            raise

    # -- the library's answers -----------------------------------------------------
    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre x (n,) and y (n,) of the slice grid."""
        x0, x1, y0, y1 = self.bounds
        n = self.resolution
        return (
            x0 + (np.arange(n) + 0.5) * (x1 - x0) / n,
            y0 + (np.arange(n) + 0.5) * (y1 - y0) / n,
        )

    def slice_labels(self, theta: float) -> np.ndarray:
        """Per-cell obstacle label at θ, shape (n, n), 0 free, 1 + k for obstacle k."""
        from ..geometry2d import cobstacle_pieces, points_in_pieces

        xs, ys = self.cell_centres()
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
        lab = np.zeros(len(pts), dtype=np.int16)
        for k in range(len(self.obstacles) - 1, -1, -1):
            inside = points_in_pieces(pts, cobstacle_pieces(self.robot, self.obstacles[k], theta))
            lab[inside] = k + 1
        return lab.reshape(gx.shape)

    def in_collision(self, pose=None) -> list[int]:
        """Obstacles the body touches at ``pose`` (exact, by the C-obstacle pieces)."""
        from ..geometry2d import cobstacle_pieces, points_in_pieces

        x, y, t = self.pose if pose is None else pose
        return [
            k
            for k, b in enumerate(self.obstacles)
            if points_in_pieces([[x, y]], cobstacle_pieces(self.robot, b, t))[0]
        ]

    # -- the scene -----------------------------------------------------------------
    def _build(self) -> None:
        scene, gui = self.server.scene, self.server.gui
        x0, x1, y0, y1 = self.bounds
        plate = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        add_polygon(scene, "/workspace/plate", plate, (236, 238, 242), z=-0.02)
        self._obstacle_nodes = []
        for k, b in enumerate(self.obstacles):
            centre = b.mean(axis=0)
            node = add_polygon(
                scene, f"/workspace/obstacle{k}", b - centre, PALETTE[k % len(PALETTE)]
            )
            node.position = (float(centre[0]), float(centre[1]), 0.0)
            node.on_drag(lambda e, k=k: self._on_drag(k, e))
            self._obstacle_nodes.append(node)
        self._body = add_polygon(scene, "/workspace/body", self.robot, _BODY, z=0.01)
        self._ghost = scene.add_line_segments(
            "/cspace/body_outline",
            outline_segments(self.robot, 0.02),
            colors=(90, 90, 90),
            thickness=1.5,
            thickness_units="screen",
        )
        w, h = self.span
        self._image = scene.add_image(
            "/cspace/slice",
            np.zeros((8, 8, 3), np.uint8),
            w,
            h,
            position=(self.offset + (x0 + x1) / 2, (y0 + y1) / 2, 0.0),
        )
        self.server.scene.on_click()(self._on_click)
        self._marker = scene.add_icosphere("/cspace/marker", radius=0.03 * w, color=(220, 20, 60))
        scene.add_label(
            "/labels/ws", "workspace: drag an obstacle", position=(x0, y1 + 0.08 * h, 0)
        )
        self._slice_label = scene.add_label(
            "/labels/cs", self._slice_title(), position=(self.offset + x0, y1 + 0.08 * h, 0)
        )
        self._add_axes()
        self.status = gui.add_markdown("")
        self.theta = ConfigSlider(
            gui, "θ (°)", 0.0, 360.0, float(self.pose[2]), self._on_theta, wraps=True
        )
        gui.add_markdown("θ in degrees: one arrow-key press turns the body by 1°.")
        self._stack = []
        lo = (x0, self._stack_cell(self.slices - 1)[1] - self._stack_cell(0)[3] / 2)
        hi = (self.offset + x1, y1 * 1.1)
        self.camera = top_down_camera(self.view, lo, hi)
        self._refresh_slice()
        self._refresh_stack()
        self._refresh_body()

    def _slice_title(self) -> str:
        return f"C-space slice at θ = {self.pose[2] * DEG:.0f}°: reference point (x, y); click"

    def _add_axes(self) -> None:
        """Axes in metres under and left of the workspace and of the slice."""
        x0, x1, y0, y1 = self.bounds
        xs, ys = round_ticks(x0, x1), round_ticks(y0, y1)
        self.axis_labels = []
        for name, dx, what in (("ws", 0.0, ""), ("cs", self.offset, " of the reference point")):
            self.axis_labels += add_axes(
                self.server.scene,
                f"/axes/{name}",
                (x0 + dx, y0),
                (x1 + dx, y1),
                xticks=[(x + dx, f"{x:g}") for x in xs],
                yticks=[(y, f"{y:g}") for y in ys],
                xlabel=f"x (m){what}",
                ylabel="y (m)",
            )

    def _on_theta(self, value: float) -> None:
        self.set_pose((*self.pose[:2], value))

    def _on_drag(self, k: int, event) -> None:
        if event.phase == "start":
            self._grab = drag_point(event) - self._obstacle_centre(k)
            return
        grab = getattr(self, "_grab", np.zeros(2))
        c = drag_point(event) - grab
        self.move_obstacle(k, c[0], c[1], stack=event.phase == "end")

    def _on_click(self, event) -> None:
        o, d = np.asarray(event.ray_origin), np.asarray(event.ray_direction)
        if abs(d[2]) < 1e-12:
            return
        p = o - d * (o[2] / d[2])
        x0, x1, y0, y1 = self.bounds
        x, y = p[0] - self.offset, p[1]
        if x0 <= x <= x1 and y0 <= y <= y1:  # a click on the slice, not elsewhere
            self.set_pose((x, y, self.pose[2]))

    def _obstacle_centre(self, k: int) -> np.ndarray:
        return self.obstacles[k].mean(axis=0)

    # -- actions -------------------------------------------------------------------
    def set_pose(self, pose) -> None:
        """Put the body at ``(x, y, θ)``; a new θ recomputes the slice."""
        with self.view.lock:
            new = np.asarray(pose, dtype=float)
            new[2] = np.mod(new[2], _TWO_PI)
            turned = abs(new[2] - self.pose[2]) > 1e-12
            self.pose = new
            if turned:
                self._refresh_slice()
                self.theta.set_value(float(new[2]))
                self._slice_label.text = self._slice_title()
            self._refresh_body()

    def move_obstacle(self, k: int, cx: float, cy: float, stack: bool = True) -> None:
        """Move obstacle ``k`` so its vertex mean is at ``(cx, cy)``; recompute."""
        with self.view.lock:
            self.obstacles[k] = self.obstacles[k] - self._obstacle_centre(k) + [cx, cy]
            self._obstacle_nodes[k].position = (float(cx), float(cy), 0.0)
            self._refresh_slice()
            if stack:
                self._refresh_stack()
            self._refresh_body()

    # -- drawing -------------------------------------------------------------------
    def _refresh_slice(self) -> None:
        lab = self.slice_labels(float(self.pose[2]))
        self.labels = lab
        self.occupancy = lab > 0
        colours = np.array([FREE_RGB, *PALETTE], dtype=np.uint8)
        idx = np.where(lab > 0, (lab - 1) % len(PALETTE) + 1, 0)
        img = colours[idx.T]  # row = j (y up), col = i (x)
        self._image.image = np.ascontiguousarray(np.repeat(np.repeat(img, 3, 0), 3, 1))

    def _stack_cell(self, k: int) -> tuple[float, float, float, float]:
        """Centre x, y and size w, h of thumbnail ``k`` of the θ stack (2 rows of K/2)."""
        x0, y0 = self.bounds[0], self.bounds[2]
        w, h = self.span
        per_row = (self.slices + 1) // 2
        total = self.offset + w  # width of the two panels together
        tw = total / per_row * 0.92
        th = tw * h / w
        row, col = divmod(k, per_row)
        cx = x0 + (col + 0.5) * total / per_row
        cy = y0 - 0.25 * h - (row + 0.5) * th * 1.2
        return cx, cy, tw, th

    def _refresh_stack(self) -> None:
        """The θ stack: every slice of :func:`cobstacle_slices` as a thumbnail."""
        from ..geometry2d import cobstacle_slices

        if not self.obstacles:
            return
        g = cobstacle_slices(
            self.robot, self.obstacles, self.slices, bounds=self.bounds, resolution=64
        )
        self.stack_grid = g
        scene = self.server.scene
        colours = np.array([FREE_RGB, (52, 101, 164)], dtype=np.uint8)
        for k in range(self.slices):
            cx, cy, tw, th = self._stack_cell(k)
            img = colours[g.occupancy[:, :, k].T.astype(np.int64)]
            img = np.ascontiguousarray(np.repeat(np.repeat(img, 2, 0), 2, 1))
            if len(self._stack) <= k:
                self._stack.append(
                    scene.add_image(f"/stack/slice{k}", img, tw, th, position=(cx, cy, 0.0))
                )
                scene.add_label(
                    f"/stack/label{k}",
                    f"θ = {360 * k / self.slices:g}°",
                    position=(cx - tw / 2, cy + th / 2 + 0.1 * th, 0.0),
                )
            else:
                self._stack[k].image = img

    def _mark_slice(self) -> None:
        from ..geometry2d import slice_index_from_theta

        k = int(slice_index_from_theta(self.pose[2], self.slices))
        cx, cy, tw, th = self._stack_cell(k)
        box = np.array([[-tw / 2, -th / 2], [tw / 2, -th / 2], [tw / 2, th / 2], [-tw / 2, th / 2]])
        self.server.scene.add_line_segments(
            "/stack/current",
            outline_segments(box * 1.04 + [cx, cy], 0.01),
            colors=(220, 20, 60),
            thickness=3.0,
            thickness_units="screen",
        )

    def _refresh_body(self) -> None:
        x, y, t = self.pose
        hit = self.in_collision()
        wxyz = (float(np.cos(t / 2)), 0.0, 0.0, float(np.sin(t / 2)))
        with self.server.atomic():
            self._body.position = (float(x), float(y), 0.0)
            self._body.wxyz = wxyz
            self._body.color = _BODY_HIT if hit else _BODY
            self._ghost.position = (float(x) + self.offset, float(y), 0.0)
            self._ghost.wxyz = wxyz
            self._marker.position = (float(x) + self.offset, float(y), 0.03)
        self._mark_slice()
        state = (
            ("**in collision** with " + ", ".join(f"obstacle {k}" for k in hit)) if hit else "free"
        )
        self.status.content = (
            f"pose x = {x:.3f} m, y = {y:.3f} m, θ = {t * DEG:.1f}° ({t:.3f} rad)\n\n{state}"
        )

    # -- lifetime ------------------------------------------------------------------
    def stop(self) -> None:
        self.view.stop()

    def __enter__(self) -> SE2Explorer:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def disc_polygon(cx: float, cy: float, r: float, n: int = 24) -> np.ndarray:
    a = _TWO_PI * np.arange(n) / n
    return np.stack([cx + r * np.cos(a), cy + r * np.sin(a)], axis=1)
