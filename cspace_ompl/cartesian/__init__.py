"""Cartesian motions: straight-line and screw moves of a link, tracked by IK.

* :func:`cartesian_path` -- follow waypoints (poses, positions or :class:`Delta`
  moves) with one seeded IK solve per step, stopping at the first step that cannot
  be tracked (IK, a joint jump, a collision, a joint limit) with the fraction
  achieved, as MoveIt's ``computeCartesianPath`` does;
* :class:`CartesianResult` -- a :class:`~cspace_ompl.PlanResult` with ``fraction``,
  ``stop_reason`` and the commanded line;
* :func:`approach_and_move` -- plan to a pre-pose with OMPL, then a Cartesian move,
  timed as one trajectory that comes to rest where they meet
  (:func:`join_trajectories`).

This package sits at the collision layer: it needs the robot checker and IK.
"""

from ._cartesian import cartesian_path
from ._line import INTERPOLATIONS, CartesianLine
from ._mixed import MixedPlan, approach_and_move, join_trajectories
from ._result import STOP_REASONS, CartesianResult
from ._waypoints import DELTA_FRAMES, Delta

__all__ = [
    "DELTA_FRAMES",
    "INTERPOLATIONS",
    "STOP_REASONS",
    "CartesianLine",
    "CartesianResult",
    "Delta",
    "MixedPlan",
    "approach_and_move",
    "cartesian_path",
    "join_trajectories",
]

from .._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # wrong argument types -> InputError
