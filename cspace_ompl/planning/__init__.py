"""Planning: the planner registry, :func:`plan` and :class:`PlanResult`."""

from ._constrained import PathConstraint
from ._goals import AnyGoal, ConstraintGoal, JointGoal, PoseGoal
from ._plan import DEFAULT_GOAL_TOLERANCE, plan
from ._registry import PLANNERS, PlannerInfo, get_planner, planner_names, register_planner
from ._result import TIMING_KEYS, PlanResult

__all__ = [
    "DEFAULT_GOAL_TOLERANCE",
    "PLANNERS",
    "TIMING_KEYS",
    "AnyGoal",
    "ConstraintGoal",
    "JointGoal",
    "PathConstraint",
    "PlanResult",
    "PlannerInfo",
    "PoseGoal",
    "get_planner",
    "plan",
    "planner_names",
    "register_planner",
]
