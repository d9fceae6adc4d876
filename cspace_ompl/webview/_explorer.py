"""The C-space explorer of planar 2R and 3R arms, in the browser (viser).

One 3-D scene seen from above holds three panels:

* **workspace** (left, centred on the arm's base): the arm and its
  obstacles; drag an obstacle with the mouse and its C-obstacle is
  recomputed;
* **C-space** (right): the torus cut open into the square
  :math:`[0, 2\\pi)^2` (θ₁ along x, θ₂ along y, axes in degrees), every
  C-obstacle in its obstacle's colour; click or drag on it and the arm goes
  there. For the 3R arm it shows the slice at the arm's θ₃ (a slider), and a
  voxel view of the whole 3-D grid sits under the workspace;
* **the true torus** (under the square): the same cells on a torus surface.

A query's wrapped path (the geodesic, which may leave the square on one edge
and come back on the other) and its naive path (a straight line inside the
square) are planned with OMPL and drawn in every panel. The panel says how
each plan went: both lengths side by side when both are solved, and for a
plan that failed, "no solution" with the metric and the reason (OMPL's
status, or why the query was refused). An edit that makes the paths stale
(dragging an obstacle) clears them and says so; they are replanned when the
obstacle is let go.

The joint sliders are in degrees, one arrow-key press = 1°, and wrap
(:mod:`._config_slider`). A click on the C-space square is taken from
viser's scene-wide click event, not from a click handler on the image: viser
outlines a clickable node under the pointer in yellow, and for a flat image
seen from above that outline covered the whole square and stayed there
while the pointer rested on it. The square is only draggable, and viser
draws no outline for a node that is only draggable.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._arm_cspace import PALETTE, ArmCspace, MovableObstacle
from ._config_slider import DEG, ConfigSlider
from ._grid3d import TorusView, VoxelView
from ._meshes import mesh_from_primitive
from ._planar import add_axes, drag_point, top_down_camera
from ._server import ViewServer
from ._text import page_text

__all__ = ["ArmExplorer", "PlanOutcome"]

_TWO_PI = 2.0 * np.pi
_ARM = (235, 140, 30)
_ARM_HIT = (220, 30, 30)
_WRAPPED = (230, 100, 0)
_NAIVE = (130, 40, 170)
_MARK = (220, 20, 60)


@dataclass(frozen=True)
class PlanOutcome:
    """How one plan of the explorer's query went.

    Attributes
    ----------
    metric : str
    solved : bool
        An exact solution.
    length : float or None
        Its length in the true (wrapped) metric, radians; None when unsolved.
    reason : str
        Why there is no path (OMPL's status, or the error that refused the
        query); empty when solved.
    """

    metric: str
    solved: bool
    length: float | None = None
    reason: str = ""


class ArmExplorer:
    """Serve the explorer of a planar arm.

    Parameters
    ----------
    lengths : sequence of float
        Link lengths, 2 or 3 of them.
    obstacles : sequence of MovableObstacle
    link_radius : float
    resolution : int, optional
        Cells per joint (default 128 for 2R, 48 for 3R).
    start, goal : array-like, optional
        A query; its wrapped and naive paths are planned and drawn.
    host, port : str, int

    Attributes
    ----------
    cspace : ArmCspace
        The state the page shows (obstacles, grids, the arm's ``q``).
    paths : dict
        ``{"wrapped": (N, n), "naive": (M, n)}`` planned paths (may be empty).
    plans : dict
        ``{metric: PlanOutcome}``: how the last plan of each metric went
        (empty before the first plan, and while the paths are cleared).
    note : str
        The last note about the paths (why they were cleared or replanned).
    layout : dict
        Panel geometry in world coordinates: ``"cspace"`` is
        ``(x0, y0, side)`` of the square.
    """

    def __init__(
        self,
        lengths: Sequence[float],
        obstacles: Sequence[MovableObstacle],
        *,
        link_radius: float = 0.0,
        resolution: int | None = None,
        start=None,
        goal=None,
        host: str = "127.0.0.1",
        port: int = 0,
        plan_time: float = 0.5,
    ) -> None:
        n = len(lengths)
        res = resolution or (128 if n == 2 else 48)
        q0 = start if start is not None else np.full(n, 0.3)
        self.cspace = ArmCspace(lengths, obstacles, link_radius=link_radius, resolution=res, q=q0)
        self.n = n
        self.start = None if start is None else np.asarray(start, dtype=float)
        self.goal = None if goal is None else np.asarray(goal, dtype=float)
        self.plan_time = float(plan_time)
        self.paths: dict[str, np.ndarray] = {}
        self.plans: dict[str, PlanOutcome] = {}
        self.note = ""
        self.updates = 0  # C-space recomputations pushed to the page
        reach = float(np.sum(self.cspace.lengths)) + link_radius
        self.W = w = 1.15 * reach
        gap = 0.3 * w
        self.layout = {
            "workspace": (0.0, 0.0, w),
            "cspace": (w + gap, -w, 2.0 * w),
            # For 2R the torus sits under the middle of both panels; for 3R the
            # voxel view takes the left and the torus the right.
            "torus": ((2.0 * w + gap) if n == 3 else (w + gap / 2), -(2.0 * w + gap), w),
            "voxels": (0.0, -(2.0 * w + gap), w),
        }
        self.torus = TorusView(*self.layout["torus"])
        self.view = ViewServer(host, port, "cspace_ompl explore")
        self.url = self.view.url
        self.server = self.view.server
        self.server.gui.main_panel.dock_right()  # the panels stay clear of the controls
        # Flat drawings seen from above: shadows add nothing but a render pass.
        self.server.scene.configure_default_lights(cast_shadow=False)
        try:
            self._build()
            if self.start is not None and self.goal is not None:
                self.plan_paths()
            self._refresh_cspace()
            self._refresh_arm()
        except BaseException:
            self.view.stop()
            raise

    # -- geometry of the panels ----------------------------------------------------
    def cspace_point(self, q) -> np.ndarray:
        """World (x, y) of configuration ``q`` (θ₁, θ₂) in the C-space square.

        Cell i covers the arc ``[2π(i − ½)/R, 2π(i + ½)/R)``, so the square
        spans θ from ``−π/R`` to ``2π − π/R``.
        """
        x0, y0, side = self.layout["cspace"]
        h = np.pi / self.cspace.resolution
        t = np.mod(np.asarray(q, dtype=float)[..., :2] + h, _TWO_PI) - h
        return np.stack(
            [x0 + (t[..., 0] + h) / _TWO_PI * side, y0 + (t[..., 1] + h) / _TWO_PI * side], -1
        )

    def config_from_point(self, x: float, y: float) -> np.ndarray:
        """The (θ₁, θ₂) of world point ``(x, y)`` on the C-space square."""
        x0, y0, side = self.layout["cspace"]
        h = np.pi / self.cspace.resolution
        return np.mod(np.array([(x - x0) / side, (y - y0) / side]) * _TWO_PI - h, _TWO_PI)

    def torus_point(self, q, tube: float = 1.0) -> np.ndarray:
        """World point of ``q`` on the torus panel (see :meth:`TorusView.point`)."""
        return self.torus.point(q, tube)

    # -- the scene -----------------------------------------------------------------
    def _build(self) -> None:
        scene = self.server.scene
        w = self.W
        x0, y0, side = self.layout["cspace"]
        scene.add_mesh_simple(
            "/workspace/plate",
            np.array([[-w, -w, -0.02], [w, -w, -0.02], [w, w, -0.02], [-w, w, -0.02]]),
            np.array([[0, 1, 2], [0, 2, 3]]),
            color=(236, 238, 242),
        )
        reach = float(np.sum(self.cspace.lengths))
        ring = np.stack(
            [np.cos(np.linspace(0, _TWO_PI, 97)), np.sin(np.linspace(0, _TWO_PI, 97))], 1
        )
        pts = np.concatenate([reach * ring, np.zeros((97, 1))], 1)
        scene.add_line_segments(
            "/workspace/reach",
            np.stack([pts[:-1], pts[1:]], 1),
            colors=(190, 195, 205),
            thickness=1.5,
            thickness_units="screen",
        )
        self._obstacle_nodes = []
        for k, ob in enumerate(self.cspace.obstacles):
            self._obstacle_nodes.append(self._add_obstacle(k, ob))
        self._links = []
        for k, length in enumerate(self.cspace.lengths):
            thick = max(2.0 * self.cspace.link_radius, 0.03 * reach)
            v, f = mesh_from_primitive("box", (length, thick, 0.02))
            v = v + np.array([length / 2, 0.0, 0.02])
            self._links.append(scene.add_mesh_simple(f"/workspace/arm/link{k}", v, f, color=_ARM))
        scene.add_icosphere(
            "/workspace/arm/base",
            radius=0.05 * reach,
            color=(60, 60, 70),
            position=(0.0, 0.0, 0.04),
        )
        self._tip = scene.add_icosphere(
            "/workspace/arm/tip", radius=0.025 * reach, color=(60, 60, 70)
        )
        # The C-space square: an image on z = 0, clickable and draggable.
        self._image = scene.add_image(
            "/cspace/image",
            self.cspace.image(),
            side,
            side,
            position=(x0 + side / 2, y0 + side / 2, 0.0),
        )
        # Drag-only (no click handler, so viser draws no yellow outline over
        # the square); clicks come from the scene-wide event.
        self._image.on_drag(self._on_cspace_drag)
        self.server.scene.on_click()(self._on_scene_click)
        self._marker = scene.add_icosphere("/cspace/marker", radius=0.025 * side, color=_MARK)
        self._torus_marker = scene.add_icosphere("/torus/marker", radius=0.025 * side, color=_MARK)
        self.torus.build(scene, self.cspace.resolution)
        self.voxels = VoxelView(*self.layout["voxels"]) if self.n == 3 else None
        self._add_labels()
        self._add_cspace_axes()
        self._build_gui()
        bottom = self.layout["torus"][1] - w
        self.camera = top_down_camera(self.view, (-w, bottom), (x0 + side, w * 1.06))

    def _add_obstacle(self, k: int, ob: MovableObstacle):
        scene = self.server.scene
        color = PALETTE[k % len(PALETTE)]
        if ob.polygon is None:
            node = scene.add_cylinder(
                f"/workspace/obstacle{k}",
                radius=ob.r,
                height=0.02,
                color=color,
                position=(ob.cx, ob.cy, 0.0),
                wxyz=(0.7071068, 0.7071068, 0.0, 0.0),
            )
            node.wxyz = (1.0, 0.0, 0.0, 0.0)  # viser's cylinder axis is z already
        else:
            poly = np.asarray(ob.polygon, dtype=float)
            m = len(poly)
            v = np.concatenate([np.column_stack([poly, np.zeros(m)]), [[0.0, 0.0, 0.0]]])
            f = np.array([[m, i, (i + 1) % m] for i in range(m)])
            node = scene.add_mesh_simple(
                f"/workspace/obstacle{k}",
                v,
                f,
                color=color,
                side="double",
                position=(ob.cx, ob.cy, 0.0),
            )

        @node.on_drag
        def _(event, k=k) -> None:
            x, y = drag_point(event)
            if event.phase == "start":
                self._grab = (k, x - self.cspace.obstacles[k].cx, y - self.cspace.obstacles[k].cy)
                return
            grab = getattr(self, "_grab", None)
            dx, dy = (grab[1], grab[2]) if grab and grab[0] == k else (0.0, 0.0)
            self.move_obstacle(k, x - dx, y - dy, replan=event.phase == "end")

        return node

    def _add_labels(self) -> None:
        scene = self.server.scene
        w = self.W
        x0, y0, side = self.layout["cspace"]
        tx, ty, _ = self.layout["torus"]
        scene.add_label(
            "/labels/workspace", "workspace: drag an obstacle", position=(-w, w * 1.08, 0)
        )
        scene.add_label(
            "/labels/cspace",
            "C-space θ₁ → , θ₂ ↑ (click or drag)",
            position=(x0 + 0.12 * side, y0 + side * 1.06, 0),
        )
        scene.add_label(
            "/labels/torus", "the same grid on the torus", position=(tx - w, ty + w * 1.08, 0)
        )
        if self.n == 3:
            scene.add_label(
                "/labels/voxels",
                "3R: every θ₃ slice (voxels)",
                position=(-w, self.layout["voxels"][1] + w * 1.08, 0),
            )

    def _add_cspace_axes(self) -> None:
        """Degrees on both edges of the square (a tick at each quarter turn)."""
        x0, y0, side = self.layout["cspace"]
        h = np.pi / self.cspace.resolution
        ticks = [0.0, np.pi / 2, np.pi, 1.5 * np.pi]
        xs = [(x0 + (t + h) / _TWO_PI * side, f"{round(t * DEG)}°") for t in ticks]
        ys = [(y0 + (t + h) / _TWO_PI * side, f"{round(t * DEG)}°") for t in ticks]
        self.axis_labels = add_axes(
            self.server.scene,
            "/cspace/axes",
            (x0, y0),
            (x0 + side, y0 + side),
            xticks=xs,
            yticks=ys,
            xlabel="θ₁ (°)",
            ylabel="θ₂ (°)",
            xlabel_at_end=True,  # the torus' label sits close below the square
        )

    def _build_gui(self) -> None:
        gui = self.server.gui
        self.status = gui.add_markdown("")
        self.sliders = [
            ConfigSlider(
                gui,
                f"θ{k + 1} (°)",
                0.0,
                360.0,
                float(self.cspace.q[k]),
                lambda v, k=k: self._on_slider(k, v),
                wraps=True,
            )
            for k in range(self.n)
        ]
        self.start_button = gui.add_button("set start here")
        self.goal_button = gui.add_button("set goal here")
        self.plan_button = gui.add_button("plan wrapped and naive")
        self.start_button.on_click(lambda _e: self._set_end("start"))
        self.goal_button.on_click(lambda _e: self._set_end("goal"))
        self.plan_button.on_click(lambda _e: self.plan_paths())
        self.plan_panel = gui.add_markdown("")
        self.legend = gui.add_markdown(
            "<span style='color:#e66400'>■</span> wrapped path (geodesic, crosses the seam) · "
            "<span style='color:#8228aa'>■</span> naive path (straight in the square)\n\n"
            "Sliders in degrees: one arrow-key press turns a joint by 1°."
        )
        self._show_plans()

    # -- events --------------------------------------------------------------------
    def _on_scene_click(self, event) -> None:
        """A click anywhere in the scene: on the C-space square it moves the arm."""
        o, d = np.asarray(event.ray_origin), np.asarray(event.ray_direction)
        if abs(d[2]) < 1e-12:
            return
        p = o - d * (o[2] / d[2])
        x0, y0, side = self.layout["cspace"]
        if x0 <= p[0] <= x0 + side and y0 <= p[1] <= y0 + side:
            self._move_arm_2d(p[0], p[1])

    def _on_cspace_drag(self, event) -> None:
        self._move_arm_2d(*drag_point(event))

    def _move_arm_2d(self, x: float, y: float) -> None:
        q = self.cspace.q.copy()
        q[:2] = self.config_from_point(x, y)
        self.set_config(q)

    def _on_slider(self, k: int, value: float) -> None:
        q = self.cspace.q.copy()
        q[k] = value
        self.set_config(q)

    def _set_end(self, which: str) -> None:
        setattr(self, which, self.cspace.q.copy())
        if self.start is not None and self.goal is not None:
            self.plan_paths(note=f"new {which}: both paths were planned again.")

    # -- actions (also the API the tests drive) --------------------------------------
    def set_config(self, q) -> None:
        """Put the arm at ``q``; the page follows (arm, markers, 3R slice)."""
        with self.view.lock:
            old_slice = self.cspace.slice_index()
            self.cspace.set_config(q)
            self._refresh_arm()
            if self.n == 3 and self.cspace.slice_index() != old_slice:
                self._refresh_cspace()

    def move_obstacle(self, k: int, cx: float, cy: float, replan: bool = True) -> None:
        """Move obstacle ``k`` to ``(cx, cy)``; recompute and redraw its C-obstacle.

        The paths planned before are stale now: with ``replan`` they are
        planned again at once, otherwise (the obstacle is still being
        dragged) they are cleared, and the panel says which.
        """
        with self.view.lock:
            self.cspace.move_obstacle(k, cx, cy)
            self._obstacle_nodes[k].position = (float(cx), float(cy), 0.0)
            self._refresh_cspace()
            self._refresh_arm()
            if self.start is None or self.goal is None:
                return
            if replan:
                self.plan_paths(note=f"obstacle {k} moved: both paths were planned again.")
            elif self.paths or self.plans:
                self.clear_paths(
                    f"obstacle {k} is moving: the paths were cleared; "
                    "they are planned again when you let go."
                )

    def clear_paths(self, note: str) -> None:
        """Remove both paths from every panel, and say why (``note``, our own text)."""
        with self.view.lock:
            self.paths = {}
            self.plans = {}
            self.note = note
            self._draw_paths()
            self._show_plans()

    def plan_paths(self, note: str = "") -> dict[str, np.ndarray]:
        """Plan the query with the wrapped and the naive metric (OMPL), and draw both.

        Each outcome is kept in :attr:`plans` and shown in the panel: the
        length of a solved path, or why there is none (OMPL's status, or the
        error that refused the query, e.g. a start in collision).
        """
        from .. import plan, torus
        from ..errors import CspaceError
        from ..geometry2d import arm_is_valid

        if self.start is None or self.goal is None:
            return self.paths
        cs = self.cspace
        spec = torus(self.n)
        shapes = cs.shapes

        def valid(q) -> bool:
            return bool(
                arm_is_valid(np.asarray(q, dtype=float), cs.lengths, shapes, cs.link_radius)
            )

        out, outcomes = {}, {}
        for metric in ("wrapped", "naive"):
            out[metric] = np.zeros((0, self.n))
            try:
                res = plan(
                    spec, self.start, self.goal, valid, metric=metric, time=self.plan_time, seed=1
                )
            except CspaceError as exc:  # e.g. a start or goal in collision: the query is refused
                outcomes[metric] = PlanOutcome(metric, False, reason=str(exc))
                continue
            if res.solved:
                out[metric] = res.densify(0.02)
                outcomes[metric] = PlanOutcome(metric, True, length=float(res.length))
            else:
                outcomes[metric] = PlanOutcome(
                    metric,
                    False,
                    reason=f"{res.planner} found no exact path in {self.plan_time:g} s "
                    f"(OMPL: {res.status})",
                )
        with self.view.lock:
            self.paths = out
            self.plans = outcomes
            self.note = note
            self._draw_paths()
            self._show_plans()
        return out

    def plan_text(self) -> str:
        """The panel's markdown about the plans (shown under the buttons)."""
        if self.start is None or self.goal is None:
            return "No query: set a start and a goal."
        lines = []
        ok = {m: p for m, p in self.plans.items() if p.solved}
        if len(ok) == 2:
            w, n = ok["wrapped"].length, ok["naive"].length
            ratio = f" ({n / w:.2f}× the wrapped length)" if w > 0 else ""
            lines.append(f"**lengths**: wrapped {w:.3f} rad · naive {n:.3f} rad{ratio}")
        else:
            for metric in ("wrapped", "naive"):
                p = self.plans.get(metric)
                if p is None:
                    continue
                if p.solved:
                    lines.append(f"**{metric}**: length {p.length:.3f} rad")
                else:
                    lines.append(f"**{metric}: no solution**: {page_text(p.reason)}")
        if self.note:
            lines.append(f"*{page_text(self.note)}*")
        if not self.plans and not self.note:
            lines.append("Not planned yet: press *plan wrapped and naive*.")
        return "\n\n".join(lines)

    def _show_plans(self) -> None:
        if hasattr(self, "plan_panel"):
            self.plan_panel.content = self.plan_text()

    # -- drawing -------------------------------------------------------------------
    def _refresh_cspace(self) -> None:
        cs = self.cspace
        img = cs.image()
        self._image.image = img
        lab = cs.labels(cs.slice_index() if self.n == 3 else None)
        self.torus.set_colors(img[::4, ::4].transpose(1, 0, 2))  # (R, R, 3) by (i1, i2)
        if self.voxels is not None:
            self.voxels.draw(self.server.scene, cs.occupancy)
        self.updates += 1
        self._blocked_cells = int(np.count_nonzero(lab))

    def _refresh_arm(self) -> None:
        cs = self.cspace
        joints = cs.joints()
        phi = np.cumsum(cs.q)
        hit = cs.hit_by()
        with self.server.atomic():
            for k, node in enumerate(self._links):
                node.position = (float(joints[k, 0]), float(joints[k, 1]), 0.0)
                node.wxyz = (float(np.cos(phi[k] / 2)), 0.0, 0.0, float(np.sin(phi[k] / 2)))
                node.color = _ARM_HIT if hit else _ARM
            self._tip.position = (float(joints[-1, 0]), float(joints[-1, 1]), 0.04)
            p = self.cspace_point(cs.q)
            self._marker.position = (float(p[0]), float(p[1]), 0.03)
            self._torus_marker.position = tuple(float(v) for v in self.torus_point(cs.q[:2], 1.12))
        for k, s in enumerate(self.sliders):
            s.set_value(float(cs.q[k]))
        qs = ", ".join(f"{v * DEG:.1f}°" for v in cs.q)
        cell = ", ".join(str(c) for c in cs.cell())
        if hit:
            state = "**in collision** with " + ", ".join(f"obstacle {k}" for k in hit)
        else:
            state = "free"
        extra = f" · slice θ₃ cell {cs.slice_index()}" if self.n == 3 else ""
        rad = ", ".join(f"{v:.3f}" for v in cs.q)
        self.status.content = f"q = ({qs}) = ({rad}) rad · cell ({cell}){extra}\n\n{state}"

    def _draw_paths(self) -> None:
        scene = self.server.scene
        for metric, colour in (("wrapped", _WRAPPED), ("naive", _NAIVE)):
            path = self.paths.get(metric)
            for node in ("cspace", "workspace", "torus"):
                name = f"/{node}/path_{metric}"
                if path is None or len(path) < 2:
                    scene.add_line_segments(name, np.zeros((0, 2, 3), np.float32), colors=colour)
                    continue
                if node == "cspace":
                    pts = np.concatenate(
                        [self.cspace_point(path), np.full((len(path), 1), 0.02)], 1
                    )
                    t = np.mod(path[:, :2] + np.pi / self.cspace.resolution, _TWO_PI)
                    jump = np.any(np.abs(np.diff(t, axis=0)) > np.pi, axis=1)
                elif node == "workspace":
                    tip = self.cspace.joints(path)[:, -1]
                    pts = np.concatenate([tip, np.full((len(path), 1), 0.05)], 1)
                    jump = np.zeros(len(path) - 1, dtype=bool)
                else:
                    pts = self.torus_point(path[:, :2], tube=1.12)
                    jump = np.zeros(len(path) - 1, dtype=bool)
                seg = np.stack([pts[:-1], pts[1:]], 1)[~jump].astype(np.float32)
                scene.add_line_segments(
                    name, seg, colors=colour, thickness=3.0, thickness_units="screen"
                )

    # -- lifetime ------------------------------------------------------------------
    def stop(self) -> None:
        """Stop the server."""
        self.view.stop()

    def __enter__(self) -> ArmExplorer:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def serve_forever(self) -> None:
        """Block until Ctrl-C, then stop."""
        from ._server import serve_until_interrupt

        serve_until_interrupt(self)
