"""Seeing it: a 3-D viewer of robots, scenes and paths, and C-space explorers (viser).

* :class:`PathViewer` / :func:`view` -- a URDF robot, its obstacles and a path,
  animated with a timeline slider; links in collision turn red; joint sliders,
  start and goal ghosts, the colliding stretches on the timeline and "step to
  next collision";
* :class:`ArmExplorer` -- planar 2R / 3R arms: workspace, the C-space square,
  the true torus, wrapped against naive paths (how each plan went, in the
  panel);
* :class:`SE2Explorer` -- a polygon body in the plane: θ slices of its C-obstacles;
* :class:`MinkowskiPage` -- two editable convex polygons, their sum and the
  reflected C-obstacle;
* :func:`screenshot` -- render a served page in headless Chromium to a PNG.

The package is called ``webview`` rather than ``view`` so that the function
``cspace_ompl.view`` (lazily exported) is never shadowed by a submodule.
Everything needs the ``view`` extra (``pip install 'cspace_ompl[view]'``:
viser and playwright); screenshots and the browser tests also need a
Chromium binary (Debian's ``chromium``).
"""

__all__ = [
    "ArmCspace",
    "ArmExplorer",
    "MinkowskiPage",
    "MovableObstacle",
    "PathViewer",
    "SE2Explorer",
    "colliding_links",
    "screenshot",
    "view",
]

_LAZY = {
    "ArmCspace": "_arm_cspace",
    "MovableObstacle": "_arm_cspace",
    "ArmExplorer": "_explorer",
    "MinkowskiPage": "_minkowski_page",
    "screenshot": "_screenshot",
    "SE2Explorer": "_se2_page",
    "PathViewer": "_viewer",
    "colliding_links": "_viewer",
    "view": "_viewer",
}


def __getattr__(name: str):
    # Lazy, so that ``cspace-ompl info`` (which registers the view commands)
    # does not pay for geometry2d, the robot loader or viser.
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'cspace_ompl.webview' has no attribute {name!r}")
