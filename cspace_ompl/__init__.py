"""cspace_ompl: configuration spaces with the right topology, planned with OMPL.

Quick tour::

    import numpy as np
    import cspace_ompl as co

    spec = co.torus(2)                       # T², two continuous joints
    res = co.plan(spec, [0.1, 0.0], [2 * np.pi - 0.1, 0.0], seed=1)
    res.solved, res.length                   # True, ≈ 0.2 (across the ±π seam)

Subpackages: :mod:`~cspace_ompl.topology` (numpy reference maths per manifold),
:mod:`~cspace_ompl.spaces` (specs and OMPL spaces), :mod:`~cspace_ompl.planning`.
Heavy modules (OMPL, FCL, yourdfpy, matplotlib) are imported on first use.
"""

from __future__ import annotations

from ._quirks import QuirkWarning
from .errors import (
    CliError,
    CspaceError,
    GeometryError,
    InputError,
    ModelError,
    PlanningError,
    SceneError,
)
from .spaces import SE2, SE3, Box, Circle, Interval, Spec, box, circle, interval, se2, se3, torus

__version__ = "0.1.0"

__all__ = [
    "SE2",
    "SE3",
    "AnyGoal",
    "Box",
    "Circle",
    "CliError",
    "CspaceError",
    "GeometryError",
    "InputError",
    "Interval",
    "JointGoal",
    "ModelError",
    "OmplSpace",
    "PathConstraint",
    "PlanResult",
    "PlanningError",
    "PoseGoal",
    "QuirkWarning",
    "SceneError",
    "Spec",
    "__version__",
    "box",
    "circle",
    "ik",
    "interval",
    "plan",
    "planner_names",
    "se2",
    "se3",
    "set_ompl_log",
    "torus",
    "view",
]

from ._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # wrong argument types -> InputError

_LAZY = {
    "plan": ("planning", "plan"),
    "PoseGoal": ("planning", "PoseGoal"),
    "JointGoal": ("planning", "JointGoal"),
    "AnyGoal": ("planning", "AnyGoal"),
    "PathConstraint": ("planning", "PathConstraint"),
    "ik": ("ik", "ik"),
    "PlanResult": ("planning", "PlanResult"),
    "planner_names": ("planning", "planner_names"),
    "OmplSpace": ("spaces._ompl_space", "OmplSpace"),
    "set_ompl_log": ("_ompl", "set_ompl_log"),
    "view": ("webview._viewer", "view"),
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        mod, attr = _LAZY[name]
        ns = {name: getattr(importlib.import_module(f".{mod}", __name__), attr)}
        guard_namespace(ns, [name])
        value = globals()[name] = ns[name]
        return value
    raise AttributeError(f"module 'cspace_ompl' has no attribute {name!r}")
