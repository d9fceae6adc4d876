"""The viewer's controls beyond the timeline: joint sliders, ghosts, collisions on the timeline.

Added to a :class:`~cspace_ompl.webview.PathViewer` after its scene and
panel exist (kept here, apart from the viewer's scene code):

* **start and goal ghosts**: translucent copies of the robot at the path's
  first (green) and last (purple) waypoint, from the same visual meshes,
  with a checkbox; a ghost is hidden while the robot stands where it is
  (at the first or last state), where it would only tint the robot;
* **colliding stretches** on a bar under the timeline slider, red where
  :func:`~cspace_ompl.scene.validate_path` finds a collision between two
  animation states (:mod:`._path_collisions`); found in a background thread
  after the page is up, so the viewer starts as fast as before;
* **step to next collision**: shows the first colliding configuration of the
  next stretch after the state shown (after the last, the first again), and
  moves the timeline there;
* **joint sliders** (:mod:`._joint_sliders`): put the robot at any
  configuration; the timeline moves them, and they move the robot off the
  timeline until the timeline is moved again.
"""

from __future__ import annotations

import threading

import numpy as np

from ._joint_sliders import JointSliders
from ._path_collisions import CollidingStretch, colliding_stretches, timeline_html
from ._text import node_name

__all__ = ["GHOST_GOAL", "GHOST_OPACITY", "GHOST_START", "ViewerControls"]

GHOST_START = (40, 175, 70)
GHOST_GOAL = (150, 70, 215)
GHOST_OPACITY = 0.35


class ViewerControls:
    """Ghosts, colliding stretches, "step to next collision" and joint sliders of a viewer.

    Parameters
    ----------
    viewer : PathViewer
        Its scene, panel, ``states``, ``path`` and ``metric`` are read; it is
        driven through ``show`` and ``show_config``.
    parts : list of MeshPart
        The robot's visual parts (for the ghosts).
    index : ndarray of int, shape (N,)
        Where each waypoint of ``viewer.path`` is among ``viewer.states``.

    Attributes
    ----------
    stretches : list of CollidingStretch or None
        None until the background check is done (see :attr:`ready`).
    ready : threading.Event
    current : int or None
        The stretch "step to next collision" showed last.
    ghosts : dict
        ``{"start": [handles], "goal": [handles]}``.
    """

    def __init__(self, viewer, parts, index: np.ndarray) -> None:
        self.v = viewer
        self.index_of_waypoints = np.asarray(index, dtype=np.int64)
        self.stretches: list[CollidingStretch] | None = None
        self.current: int | None = None
        self.free_label: str | None = None  # set while the robot is off the timeline
        self.error = ""
        self.ready = threading.Event()
        gui = viewer.server.gui
        order = float(viewer.slider.order)
        n = len(viewer.states)
        self.bar = gui.add_html(self._bar_html(), order=order + 0.1)
        self.step_button = gui.add_button(
            "step to next collision", disabled=True, order=order + 0.2
        )
        self.step_button.on_click(lambda _e: self.step_to_next_collision())
        self.ghosts = self._add_ghosts(parts)
        self.show_ghosts = gui.add_checkbox("start and goal ghosts", initial_value=True)
        self.show_ghosts.on_update(lambda _e: self._update_ghosts())
        model = viewer.checker.model
        types = {j.name: j.type for j in model.joints}
        self.joints = JointSliders(gui, viewer.spec, types, viewer.states[0], self._from_sliders)
        if n >= 2 and viewer.path is not None:
            threading.Thread(target=self._check, name="view-check", daemon=True).start()
        else:  # a robot standing still: its one state is checked now
            self._finish(colliding_stretches(viewer.checker, viewer.states, viewer.metric, index))

    # -- ghosts --------------------------------------------------------------------
    def _add_ghosts(self, parts) -> dict[str, list]:
        """Translucent robots at the path's first and last waypoint (none without a path)."""
        v = self.v
        out: dict[str, list] = {"start": [], "goal": []}
        self.ghost_q: dict[str, np.ndarray] = {}
        if v.path is None or len(v.path) < 2:
            return out
        ends = {"start": (v.path[0], GHOST_START), "goal": (v.path[-1], GHOST_GOAL)}
        self.ghost_q = {w: np.asarray(q, dtype=float) for w, (q, _) in ends.items()}
        links = v.checker.kin.link_names
        for which, (q, color) in ends.items():
            poses = v._link_poses(np.asarray(q, dtype=float)[None])[0]
            pose_of = {link: poses[k] for k, link in enumerate(links)}
            for part in parts:
                pose = pose_of.get(part.link)
                if pose is None:
                    continue
                verts = part.vertices @ pose[:3, :3].T + pose[:3, 3]
                out[which].append(
                    v.server.scene.add_mesh_simple(
                        f"/ghosts/{which}/{node_name(part.link)}/{node_name(part.name)}",
                        verts.astype(np.float32),
                        part.faces,
                        color=color,
                        opacity=GHOST_OPACITY,
                        cast_shadow=False,
                        receive_shadow=False,
                    )
                )
        return out

    def ghost_visible(self, which: str) -> bool:
        """Is ghost ``which`` ("start", "goal") shown: the checkbox is on, the robot elsewhere."""
        q = self.ghost_q.get(which)
        if q is None or not bool(self.show_ghosts.value):
            return False
        return float(self.v.spec.distance(self.v.q, q, "wrapped")) > 1e-6

    def _update_ghosts(self) -> None:
        for which, handles in self.ghosts.items():
            visible = self.ghost_visible(which)
            for h in handles:
                if h.visible != visible:
                    h.visible = visible

    # -- colliding stretches ---------------------------------------------------------
    def _check(self) -> None:
        v = self.v
        try:
            found = colliding_stretches(
                v.checker, v.states, v.metric, self.index_of_waypoints, stop=v._stop
            )
        except Exception as exc:  # our bug: said on the bar and on stderr; the viewer goes on
            import sys

            self.error = f"internal error while checking the path: {type(exc).__name__}: {exc}"
            print(f"cspace-ompl: {self.error}", file=sys.stderr)
            found = []
        self._finish(found)

    def _finish(self, found: list[CollidingStretch]) -> None:
        with self.v.view.lock:
            self.stretches = found
            if not self.v._stop.is_set():  # else the viewer was closed meanwhile
                self.step_button.disabled = not found
                self.bar.content = self._bar_html()
        self.ready.set()

    def _bar_html(self) -> str:
        v = self.v
        if self.error:
            return timeline_html(len(v.states), [], v.index).replace(
                "no collision along the path", "not checked (an internal error, see stderr)"
            )
        if self.stretches is None:
            return timeline_html(len(v.states), [], v.index).replace(
                "no collision along the path", "checking the path for collisions…"
            )
        return timeline_html(len(v.states), self.stretches, v.index)

    def step_to_next_collision(self) -> CollidingStretch | None:
        """Show the first colliding configuration of the next stretch; returns it.

        "Next" is the first stretch that starts after the state shown (or,
        right after a step, after the stretch shown); after the last one,
        the first again. None when the path has no colliding stretch.
        """
        v = self.v
        with v.view.lock:
            if not self.stretches:
                return None
            if self.current is not None and self.free_label is not None:
                k = (self.current + 1) % len(self.stretches)
            else:
                after = [i for i, s in enumerate(self.stretches) if s.first > v.index]
                k = after[0] if after else 0
            s = self.stretches[k]
            v.show(s.first)
            self.current = k
            label = (
                f"colliding stretch {k + 1} / {len(self.stretches)}: segment {s.segment} "
                f"at t = {s.t0:.3f}, the first collision validate_path finds"
            )
            v.show_config(s.q, label)
            return s

    # -- hooks the viewer calls ------------------------------------------------------
    def _from_sliders(self, q: np.ndarray) -> None:
        self.v.show_config(q, "joint sliders (off the timeline)", from_sliders=True)

    def shown(self, q: np.ndarray, label: str | None, from_sliders: bool = False) -> None:
        """The viewer shows ``q`` now (``label`` None: a timeline state)."""
        self.free_label = label
        if label is None:
            self.current = None
        if not from_sliders:
            self.joints.set_config(q)
        self.bar.content = self._bar_html()
        if hasattr(self, "show_ghosts"):
            self._update_ghosts()
