"""The Minkowski page: two editable convex polygons, their sum, the reflected C-obstacle.

Drag a vertex of the robot :math:`A` (orange, reference point at the origin
cross) or of the obstacle :math:`B` (blue). The page draws

* the sum :math:`A \\oplus B = \\{a + b\\}` (green outline), and
* the C-obstacle :math:`B \\oplus (-A)` (purple, filled): the reference
  points where the translated robot touches :math:`B`. Its shape is the sum
  with the *reflected* robot, which is why it differs from :math:`A \\oplus B`
  unless :math:`A` is centrally symmetric.

Both come from :func:`~cspace_ompl.geometry2d.minkowski_sum_convex` (the
linear merge of edge directions). A drag that would make a polygon
non-convex is refused (the vertex stays where it was).
"""

from __future__ import annotations

import numpy as np

from ._planar import add_polygon, drag_point, outline_segments, top_down_camera
from ._server import ViewServer

__all__ = ["MinkowskiPage"]

_A = (235, 140, 30)
_B = (52, 101, 164)
_SUM = (40, 150, 60)
_COBS = (120, 60, 160)


class MinkowskiPage:
    """Serve the Minkowski page.

    Attributes
    ----------
    a, b : ndarray, shape (n, 2)
        The robot and the obstacle (convex, CCW).
    sum, cobstacle : ndarray
        :math:`A \\oplus B` and :math:`B \\oplus (-A)` as drawn now.
    """

    def __init__(self, a=None, b=None, *, host: str = "127.0.0.1", port: int = 0) -> None:
        self.a = np.array(
            [[0.0, 0.0], [0.5, -0.1], [0.7, 0.4], [0.1, 0.5]] if a is None else a, dtype=float
        )
        self.b = np.array(
            [[1.2, 0.6], [2.0, 0.8], [1.7, 1.6], [1.1, 1.3]] if b is None else b, dtype=float
        )
        self.view = ViewServer(host, port, "cspace_ompl Minkowski sums")
        self.url = self.view.url
        self.server = self.view.server
        self.server.gui.main_panel.dock_right()
        # Flat drawings seen from above: shadows add nothing but a render pass.
        self.server.scene.configure_default_lights(cast_shadow=False)
        self.refused = 0
        try:
            self._build()
        except BaseException:
            self.view.stop()
            raise

    def _build(self) -> None:
        scene, gui = self.server.scene, self.server.gui
        scene.add_grid(
            "/grid", width=8.0, height=6.0, cell_size=0.5, plane="xy", position=(0.5, 0.5, -0.05)
        )
        cross = np.array([[[-0.1, 0, 0.03], [0.1, 0, 0.03]], [[0, -0.1, 0.03], [0, 0.1, 0.03]]])
        scene.add_line_segments(
            "/origin",
            cross.astype(np.float32),
            colors=(20, 20, 20),
            thickness=2.0,
            thickness_units="screen",
        )
        self._handles = {"a": [], "b": []}
        for which, poly, colour in (("a", self.a, _A), ("b", self.b, _B)):
            for i, v in enumerate(poly):
                h = scene.add_icosphere(
                    f"/{which}/v{i}",
                    radius=0.06,
                    color=colour,
                    position=(float(v[0]), float(v[1]), 0.05),
                )
                h.on_drag(lambda e, w=which, i=i: self._on_drag(w, i, e))
                self._handles[which].append(h)
        self.status = gui.add_markdown("")
        gui.add_markdown(
            "<span style='color:#eb8c1e'>■</span> robot A · "
            "<span style='color:#3465a4'>■</span> obstacle B · "
            "<span style='color:#28963c'>□</span> A ⊕ B · "
            "<span style='color:#783ca0'>■</span> C-obstacle B ⊕ (−A)"
        )
        self.camera = top_down_camera(self.view, (-2.0, -1.5), (3.0, 2.5))
        self._redraw()

    def _on_drag(self, which: str, i: int, event) -> None:
        self.move_vertex(which, i, *drag_point(event, 0.05))

    def move_vertex(self, which: str, i: int, x: float, y: float) -> bool:
        """Move vertex ``i`` of polygon ``which`` ("a" or "b"); False if refused."""
        from ..geometry2d import is_convex, polygon_from_vertices

        with self.view.lock:
            poly = getattr(self, which).copy()
            poly[i] = (x, y)
            try:
                ok = is_convex(polygon_from_vertices(poly))
            except ValueError:  # degenerate (GeometryError is a ValueError)
                ok = False
            if not ok:
                self.refused += 1
                v = getattr(self, which)[i]
                self._handles[which][i].position = (float(v[0]), float(v[1]), 0.05)
                self.status.content = f"that move would make {which.upper()} non-convex: refused"
                return False
            setattr(self, which, poly)
            self._handles[which][i].position = (float(x), float(y), 0.05)
            self._redraw()
            return True

    def _redraw(self) -> None:
        from ..geometry2d import minkowski_sum_convex, negated_polygon

        scene = self.server.scene
        self.sum = minkowski_sum_convex(self.a, self.b)
        self.cobstacle = minkowski_sum_convex(self.b, negated_polygon(self.a))
        add_polygon(scene, "/cobstacle", self.cobstacle, _COBS, z=0.0, opacity=0.45, outline=_COBS)
        scene.add_line_segments(
            "/sum",
            outline_segments(self.sum, 0.01),
            colors=_SUM,
            thickness=3.0,
            thickness_units="screen",
        )
        add_polygon(scene, "/a_fill", self.a, _A, z=0.02, outline=(150, 80, 10))
        add_polygon(scene, "/b_fill", self.b, _B, z=0.02, outline=(20, 50, 100))
        self.status.content = (
            f"A: {len(self.a)} vertices, B: {len(self.b)} · A ⊕ B: {len(self.sum)} vertices · "
            f"B ⊕ (−A): {len(self.cobstacle)} vertices"
        )

    def stop(self) -> None:
        self.view.stop()

    def __enter__(self) -> MinkowskiPage:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
