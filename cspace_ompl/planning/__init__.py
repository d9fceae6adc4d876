"""Planning: the planner registry, :func:`plan` and :class:`PlanResult`."""

from ._constrained import PathConstraint
from ._goals import AnyGoal, ConstraintGoal, JointGoal, PoseGoal
from ._limits import Limits, read_joint_limits
from ._plan import DEFAULT_GOAL_TOLERANCE, plan
from ._registry import PLANNERS, PlannerInfo, get_planner, planner_names, register_planner
from ._result import TIMING_KEYS, PlanResult
from ._trajectory import Trajectory, retime

__all__ = [
    "DEFAULT_GOAL_TOLERANCE",
    "PLANNERS",
    "TIMING_KEYS",
    "AnyGoal",
    "ConstraintGoal",
    "JointGoal",
    "Limits",
    "PathConstraint",
    "PlanResult",
    "PlannerInfo",
    "PoseGoal",
    "Trajectory",
    "get_planner",
    "plan",
    "planner_names",
    "read_joint_limits",
    "register_planner",
    "retime",
]

from .._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # a call that does not fit a signature -> InputError
