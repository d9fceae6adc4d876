"""cspace_ompl: configuration spaces with the right topology, planned with OMPL.

Quick tour::

    import numpy as np
    import cspace_ompl as co

    spec = co.torus(2)                       # T², two continuous joints
    res = co.plan(spec, [0.1, 0.0], [2 * np.pi - 0.1, 0.0], seed=1)
    res.solved, res.length                   # True, ≈ 0.2 (across the ±π seam)

A robot in one import::

    robot = co.load_robot("robots/arm7_mesh.urdf", package_roots=["robots"])
    checker = co.RobotChecker(robot, co.World())
    res = co.plan(checker, start, goal, seed=1)

Subpackages: :mod:`~cspace_ompl.topology` (numpy reference maths per manifold),
:mod:`~cspace_ompl.spaces` (specs and OMPL spaces), :mod:`~cspace_ompl.robot`,
:mod:`~cspace_ompl.collision`, :mod:`~cspace_ompl.scene`, :mod:`~cspace_ompl.planning`.
Heavy modules (OMPL, FCL, yourdfpy, matplotlib) are imported on first use:
``load_robot``, ``load_scene``, ``RobotChecker``, ``World``, ``Obstacle``, ``PointCloud``,
``OctoMap``, ``plan``, ``PoseGoal``, ``cartesian_path`` and the live scene's
``apply_planning_scene``, ``DiffReport``, ``WorldBusyError`` and ``self_filter`` are
exported lazily. The input limits (file sizes, YAML nodes, time) are read with
``get_limit`` and raised with ``set_limit(name, value)``. The component classes are
``CircleComponent``, ``SE2Component``...
"""

from __future__ import annotations

from ._limits import get_limit, reset_limits, set_limit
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
from .spaces import (
    BoxComponent,
    CircleComponent,
    Component,
    IntervalComponent,
    SE2Component,
    SE3Component,
    SO3Component,
    Spec,
    box,
    circle,
    interval,
    se2,
    se3,
    so3,
    torus,
)

__version__ = "0.1.0"

__all__ = [
    "AnyGoal",
    "BoxComponent",
    "CircleComponent",
    "CliError",
    "Component",
    "CspaceError",
    "Delta",
    "DiffReport",
    "GeometryError",
    "InputError",
    "IntervalComponent",
    "JointGoal",
    "ModelError",
    "Obstacle",
    "OctoMap",
    "OmplSpace",
    "PathConstraint",
    "PlanResult",
    "PlanningError",
    "PointCloud",
    "PoseGoal",
    "QuirkWarning",
    "RobotChecker",
    "SE2Component",
    "SE3Component",
    "SO3Component",
    "SceneError",
    "Spec",
    "World",
    "WorldBusyError",
    "__version__",
    "apply_planning_scene",
    "box",
    "cartesian_path",
    "circle",
    "get_limit",
    "ik",
    "interval",
    "load_robot",
    "load_scene",
    "plan",
    "plan_many",
    "planner_names",
    "reset_limits",
    "se2",
    "se3",
    "self_filter",
    "set_limit",
    "set_ompl_log",
    "so3",
    "torus",
    "view",
]

from ._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # a call that does not fit a signature -> InputError


def _portfolio(*args, **kwargs):
    """``plan(..., portfolio=N)``: the attempts run in :mod:`cspace_ompl.parallel`."""
    from .parallel._portfolio import plan_portfolio

    return plan_portfolio(*args, **kwargs)


from ._hooks import register_hook  # noqa: E402

register_hook("portfolio", _portfolio)  # planning may not import parallel (see _hooks.py)

_LAZY = {
    "plan": ("planning", "plan"),
    "plan_many": ("parallel", "plan_many"),
    "PoseGoal": ("planning", "PoseGoal"),
    "JointGoal": ("planning", "JointGoal"),
    "AnyGoal": ("planning", "AnyGoal"),
    "PathConstraint": ("planning", "PathConstraint"),
    "ik": ("ik", "ik"),
    "cartesian_path": ("cartesian", "cartesian_path"),
    "Delta": ("cartesian", "Delta"),
    "PlanResult": ("planning", "PlanResult"),
    "planner_names": ("planning", "planner_names"),
    "OmplSpace": ("spaces._ompl_space", "OmplSpace"),
    "set_ompl_log": ("_ompl", "set_ompl_log"),
    "view": ("webview._viewer", "view"),
    "load_robot": ("robot", "load_robot"),
    "load_scene": ("scene", "load_scene"),
    "RobotChecker": ("collision", "RobotChecker"),
    "World": ("collision", "World"),
    "Obstacle": ("collision", "Obstacle"),
    "PointCloud": ("collision", "PointCloud"),
    "OctoMap": ("collision", "OctoMap"),
    # the live scene: edits refused during a query, MoveIt diffs, the self-filter
    "WorldBusyError": ("collision", "WorldBusyError"),
    "apply_planning_scene": ("scene", "apply_planning_scene"),
    "DiffReport": ("scene", "DiffReport"),
    "self_filter": ("collision", "self_filter"),
}


#: Subpackages reachable as attributes before anything imported them (``co.parallel``).
_SUBPACKAGES = ("parallel",)


def __getattr__(name: str):
    if name in _SUBPACKAGES:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    if name in _LAZY:
        import importlib

        mod, attr = _LAZY[name]
        ns = {name: getattr(importlib.import_module(f".{mod}", __name__), attr)}
        guard_namespace(ns, [name])
        value = globals()[name] = ns[name]
        return value
    raise AttributeError(f"module 'cspace_ompl' has no attribute {name!r}")
