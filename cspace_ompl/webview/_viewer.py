"""The 3-D viewer: a URDF robot, its scene and a path, in the browser (viser).

What the page shows:

* the robot from its URDF ``<visual>`` meshes (collision shapes on a toggle);
* the scene's obstacles, in grey; point clouds as teal points, octomap cells as
  purple cubes, objects attached to the robot (``checker.attach``) in amber;
* a path as an animation: a timeline slider over the densified path, a
  play/pause button, and the end effector's trace drawn as a blue line;
* at a state in collision, the links in contact turn red and the panel says
  which link hits what (:meth:`RobotChecker.collisions`; the links are taken
  from its structured reasons, never parsed out of the sentence, and every
  name is escaped before it reaches the page, see :mod:`._text`);
* joint sliders, start and goal ghosts, the colliding stretches on a bar
  under the timeline and a "step to next collision" button
  (:mod:`._viewer_controls`).

The state the page shows is also held here (:attr:`PathViewer.index`,
:attr:`PathViewer.q`, :attr:`PathViewer.colliding`), so tests can compare
what the browser shows with what the library computes.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from ._meshes import attached_parts, cloud_parts, collision_parts, obstacle_parts, visual_parts
from ._server import ViewServer
from ._text import node_name, page_text

__all__ = ["PathViewer", "colliding_links", "view"]

_HIT = (230, 40, 40)
_TRACE = (30, 150, 230)  # not the orange of the robots' materials
_SENSOR = ("pointcloud", "octomap")


def colliding_links(checker, q) -> dict[str, list[str]]:
    """Links of ``checker``'s robot in contact at ``q``, with what each one hits.

    Parameters
    ----------
    checker : RobotChecker
    q : array-like, shape (d,)
        A group configuration.

    Returns
    -------
    dict
        ``{link: [reason, ...]}`` from :meth:`RobotChecker.collisions` (FCL,
        exact narrow phase); empty when ``q`` is valid. A link is listed from
        the reason's ``links`` (both links of a self-collision), so an
        obstacle named ``"crate near link 'link2'"`` marks no ``link2``.
        Out-of-bounds and non-finite reasons are listed under the key ``""``.
    """
    out: dict[str, list[str]] = {}
    for reason in checker.collisions(np.asarray(q, dtype=float)):
        for link in reason.links or ("",):
            out.setdefault(link, []).append(str(reason))
    return out


def _wxyz(m: np.ndarray) -> tuple[float, float, float, float]:
    from ..topology import quaternion_from_matrix

    x, y, z, w = (float(v) for v in quaternion_from_matrix(m[:3, :3]))
    return (w, x, y, z)


class PathViewer:
    """A robot, its scene and an optional path, served to the browser.

    Parameters
    ----------
    checker : RobotChecker
        The robot, its joint group and the world.
    path : array-like, shape (N, d), optional
        Waypoints in the group's columns (``res.path``). Without one the
        robot stands at ``start`` (or its default configuration).
    metric : {"wrapped", "naive"}
        How waypoints are joined for the animation (a naive path sweeps the
        long way round).
    host, port : str, int
        Where to listen; port 0 picks a free one.
    frames : int
        About how many animation states the densified path gets.
    note : str, optional
        One line shown under the state in the panel (escaped), e.g. why
        there is no path.

    Attributes
    ----------
    url : str
    states : ndarray, shape (M, d)
        The animation states (the path densified along ``metric``; its first
        and last rows are the path's first and last waypoints).
    index : int
        The state shown now.
    colliding : dict
        :func:`colliding_links` at the shown state.
    """

    def __init__(
        self,
        checker,
        path=None,
        *,
        start=None,
        metric: str = "wrapped",
        host: str = "127.0.0.1",
        port: int = 0,
        frames: int = 240,
        title: str = "cspace_ompl view",
        note: str | None = None,
    ) -> None:
        self.checker = checker
        self.note = note
        self.spec = checker.spec
        self.metric = metric
        self.states = self._animation_states(path, start, frames)
        self.path = None if path is None else np.atleast_2d(np.asarray(path, dtype=float))
        self.view = ViewServer(host, port, title)
        self.url = self.view.url
        self.server = self.view.server
        self.index = 0
        self._free: np.ndarray | None = None  # a configuration off the timeline
        self._free_label: str | None = None
        self.playing = False
        self.colliding: dict[str, list[str]] = {}
        self._stop = threading.Event()
        try:
            self._build_scene()
            self._build_gui()
            from ._viewer_controls import ViewerControls

            self.controls = ViewerControls(self, self._visual_parts, self._waypoint_index)
            self.show(0)
        except BaseException:
            self.view.stop()
            raise
        self._player = threading.Thread(target=self._play_loop, name="view-play", daemon=True)
        self._player.start()

    # -- set-up --------------------------------------------------------------------
    def _animation_states(self, path, start, frames: int) -> np.ndarray:
        if path is not None and np.asarray(path, dtype=float).size == 0:
            path = None
        self._waypoint_index = np.zeros(1, dtype=np.int64)
        if path is None:
            if start is None:
                start = self.checker.group.group_from_full(self.checker.model.default_config())
            return self.spec.wrap(np.atleast_2d(np.asarray(start, dtype=float)))
        p = np.atleast_2d(np.asarray(path, dtype=float))
        self._waypoint_index = np.arange(len(p), dtype=np.int64)
        if len(p) < 2:
            return self.spec.wrap(p)
        length = float(self.spec.length(p, self.metric))
        if not length > 0:
            return self.spec.wrap(p)
        from ._path_collisions import waypoint_states

        self._waypoint_index = waypoint_states(self.spec, p, length / max(frames, 2), self.metric)
        return self.spec.densify(p, length / max(frames, 2), self.metric)

    @property
    def q(self) -> np.ndarray:
        """The configuration shown now, shape (d,): a timeline state, or one set off it."""
        return (self.states[self.index] if self._free is None else self._free).copy()

    def _link_poses(self, states: np.ndarray) -> np.ndarray:
        full = self.checker.group.full_from_group(np.atleast_2d(states))
        return self.checker.kin.link_poses(full)

    def _build_scene(self) -> None:
        scene = self.server.scene
        kin = self.checker.kin
        self._frames = {}
        for link in kin.link_names:
            self._frames[link] = scene.add_frame(f"/robot/{node_name(link)}", show_axes=False)
        self._visuals: dict[str, list] = {}
        self._colors = {}
        self._visual_parts = visual_parts(self.checker.model)
        for part in self._visual_parts:
            h = scene.add_mesh_simple(
                f"/robot/{node_name(part.link)}/{node_name(part.name)}",
                part.vertices,
                part.faces,
                color=part.color,
            )
            self._visuals.setdefault(part.link, []).append(h)
            self._colors[id(h)] = part.color
        self._collision = []
        for part in collision_parts(self.checker):
            self._collision.append(
                scene.add_mesh_simple(
                    f"/robot/{node_name(part.link)}/collision/{node_name(part.name)}",
                    part.vertices,
                    part.faces,
                    color=part.color,
                    opacity=0.55,
                    visible=False,
                )
            )
        for part in obstacle_parts(self.checker.world):
            scene.add_mesh_simple(
                f"/scene/{node_name(part.name)}",
                part.vertices,
                part.faces,
                color=part.color,
                flat_shading=True,
            )
        self._build_clouds(scene)
        self.attached = []
        for part in attached_parts(self.checker):
            self.attached.append(
                scene.add_mesh_simple(
                    f"/robot/{part.link}/attached/{part.name}",
                    part.vertices,
                    part.faces,
                    color=part.color,
                )
            )
        poses = self._link_poses(self.states)  # (M, L, 4, 4)
        tip = poses[:, -1, :3, 3]
        self.trace = tip
        if len(tip) >= 2:
            seg = np.stack([tip[:-1], tip[1:]], axis=1).astype(np.float32)
            scene.add_line_segments(
                "/path/trace", seg, colors=_TRACE, thickness=3.0, thickness_units="screen"
            )
            scene.add_icosphere("/path/goal", radius=0.02, color=_TRACE, position=tuple(tip[-1]))
        scene.add_grid(
            "/ground",
            width=4.0,
            height=4.0,
            cell_size=0.25,
            plane="xy",
            cell_color=(210, 210, 215),
            section_color=(170, 170, 180),
        )
        self._set_camera(poses)

    def _build_clouds(self, scene) -> None:
        """Point clouds as points of their sphere's diameter; octomap cells as one
        batch of cubes (instanced) of the cell size, turned with the map."""
        from ._meshes import mesh_from_primitive

        self.clouds = {}
        for name, kind, pts, rot, size, color in cloud_parts(self.checker.world):
            if not len(pts):
                continue
            if kind == "pointcloud":
                h = scene.add_point_cloud(
                    f"/scene/{name}",
                    pts.astype(np.float32),
                    color,
                    point_size=2.0 * float(size),
                    point_shape="circle",
                    precision="float32",
                )
            else:
                v, f = mesh_from_primitive("box", (2.0 * size,) * 3)
                m = np.eye(4)
                m[:3, :3] = rot
                q = np.tile(np.array(_wxyz(m), dtype=np.float32), (len(pts), 1))
                h = scene.add_batched_meshes_simple(
                    f"/scene/{name}",
                    v.astype(np.float32),
                    f.astype(np.uint32),
                    batched_wxyzs=q,
                    batched_positions=pts.astype(np.float32),
                    batched_colors=color,
                    flat_shading=True,
                )
            self.clouds[name] = (kind, len(pts), h)

    def _set_camera(self, poses: np.ndarray) -> None:
        """A fixed three-quarter view from behind the robot, towards its obstacles.

        Horizontally the camera looks along the line from the robot's base to
        the obstacles' centroid, turned 35° (so a shelf open towards the robot
        is seen from its open side); it is raised by about 30°.
        """
        robot = poses[:, :, :3, 3].reshape(-1, 3)
        obstacles = np.array(
            [
                ob.world_points().mean(axis=0) if ob.kind in _SENSOR and len(ob) else ob.pose[:3, 3]
                for ob in self.checker.world.obstacles
            ]
        ).reshape(-1, 3)
        pts = np.concatenate([robot, obstacles])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre = (lo + hi) / 2.0
        extent = max(float(np.max(hi - lo)), 0.5)
        away = poses[0, 0, :2, 3] - (obstacles[:, :2].mean(axis=0) if len(obstacles) else 0.0)
        if not np.linalg.norm(away) > 1e-6:
            away = np.array([1.0, -1.4])
        a = np.arctan2(away[1], away[0]) - np.radians(35.0)
        eye = centre + extent * np.array([1.7 * np.cos(a), 1.7 * np.sin(a), 1.0])
        self.view.set_camera(eye, centre, up=(0.0, 0.0, 1.0), fov_deg=45.0)

    def _build_gui(self) -> None:
        gui = self.server.gui
        n = len(self.states)
        self.status = gui.add_markdown("")
        self.slider = gui.add_slider(
            "state", min=0, max=max(n - 1, 1), step=1, initial_value=0, disabled=n < 2
        )
        self.play_button = gui.add_button("Play", disabled=n < 2)
        self.speed = gui.add_slider("speed (states/s)", min=5, max=120, step=5, initial_value=40)
        self.show_collision = gui.add_checkbox("collision geometry", initial_value=False)
        self.show_visual = gui.add_checkbox("visual meshes", initial_value=True)

        @self.slider.on_update
        def _(_event) -> None:
            if int(self.slider.value) != self.index or self._free is not None:
                self.show(int(self.slider.value))

        @self.play_button.on_click
        def _(_event) -> None:
            self.set_playing(not self.playing)

        @self.show_collision.on_update
        def _(_event) -> None:
            for h in self._collision:
                h.visible = bool(self.show_collision.value)

        @self.show_visual.on_update
        def _(_event) -> None:
            for hs in self._visuals.values():
                for h in hs:
                    h.visible = bool(self.show_visual.value)

    # -- state ---------------------------------------------------------------------
    def show(self, index: int) -> None:
        """Show animation state ``index``: move the links, highlight contacts."""
        with self.view.lock:
            i = int(np.clip(index, 0, len(self.states) - 1))
            self.index = i
            self._free = self._free_label = None
            self._display(self.states[i])
            if int(self.slider.value) != i:
                self.slider.value = i
            if hasattr(self, "controls"):
                self.controls.shown(self.states[i], None)
            self.status.content = self._status_text()

    def show_config(self, q, label: str, *, from_sliders: bool = False) -> None:
        """Show configuration ``q`` off the timeline (``label``: our own text, why).

        The joint sliders and "step to next collision" put the robot here;
        :attr:`index` keeps the timeline state, and :attr:`q` is ``q``.
        """
        with self.view.lock:
            self._free = np.asarray(self.spec.wrap(np.asarray(q, dtype=float)), dtype=float)
            self._free_label = label
            self._display(self._free)
            self.controls.shown(self._free, label, from_sliders)
            self.status.content = self._status_text()

    def _display(self, q: np.ndarray) -> None:
        """Move the links to ``q`` and paint the ones in contact red."""
        with self.view.lock:
            poses = self._link_poses(q[None])[0]
            with self.server.atomic():
                for k, link in enumerate(self.checker.kin.link_names):
                    h = self._frames[link]
                    h.position = tuple(float(v) for v in poses[k, :3, 3])
                    h.wxyz = _wxyz(poses[k])
                self.colliding = colliding_links(self.checker, q)
                for link, hs in self._visuals.items():
                    hit = link in self.colliding
                    for h in hs:
                        h.color = _HIT if hit else self._colors[id(h)]

    def _status_text(self) -> str:
        """The panel's markdown; every name in it comes from a file, so it is escaped."""
        n = len(self.states)
        head = f"**state {self.index + 1} / {n}**"
        if self._free_label is not None:
            head = f"**{self._free_label}** (timeline at state {self.index + 1} / {n})"
        note = f"\n\n{page_text(self.note)}" if self.note else ""
        if not self.colliding:
            return head + " · valid" + note
        reasons = sorted({r for rs in self.colliding.values() for r in rs})
        lines = "\n".join(f"- {page_text(r)}" for r in reasons[:6])
        return f"{head} · **in collision**{note}\n\n{lines}"

    def set_playing(self, playing: bool) -> None:
        """Start or pause the animation."""
        self.playing = bool(playing) and len(self.states) > 1
        self.play_button.label = "Pause" if self.playing else "Play"

    def _play_loop(self) -> None:
        last = time.monotonic()
        while not self._stop.wait(1.0 / 30.0):
            now = time.monotonic()
            if not self.playing:
                last = now
                continue
            step = int((now - last) * float(self.speed.value))
            if step < 1:
                continue
            last = now
            nxt = self.index + step
            if nxt >= len(self.states) - 1:
                nxt = len(self.states) - 1
                self.show(nxt)
                self.set_playing(False)
            else:
                self.show(nxt)

    # -- lifetime ------------------------------------------------------------------
    def stop(self) -> None:
        """Stop the animation thread and the server."""
        with self.view.lock:  # a background check of the path sees this before it updates
            self._stop.set()
        self._player.join(timeout=2.0)
        self.view.stop()

    def __enter__(self) -> PathViewer:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def view(checker, path=None, *, block: bool = True, **kwargs) -> PathViewer:
    """Show ``checker``'s robot and world, and ``path`` if given, in the browser.

    ``co.view(checker, path=res.path)`` prints the URL (``http://127.0.0.1:N``)
    and serves until Ctrl-C when ``block`` is True; with ``block=False`` it
    returns the running :class:`PathViewer` (call ``.stop()`` when done).
    Other keyword arguments go to :class:`PathViewer`.
    """
    from .._checks import check_bool, check_configs, check_instance
    from ..collision import RobotChecker

    check_instance(checker, RobotChecker, "checker")
    if path is not None:
        check_configs(path, checker.spec.n_coords, "path")
    check_bool(block, "block")
    v = PathViewer(checker, path, **kwargs)
    print(v.url, flush=True)
    if not block:
        return v
    from ._server import serve_until_interrupt

    serve_until_interrupt(v)
    return v
