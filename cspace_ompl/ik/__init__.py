"""Inverse kinematics on the project's own (compiled) kinematics.

>>> from cspace_ompl.robot import load_robot
>>> from cspace_ompl.ik import ik
>>> model = load_robot("robots/arm7.urdf")
>>> res = ik(model, "hand", [0.4, 0.1, 0.5], rng=0)   # position only
>>> res.status, res.solutions[0].position_error < 1e-3
('solved', True)
"""

from ._target import PoseTarget, pose_errors

__all__ = ["IkResult", "IkSolution", "IkSolver", "PoseTarget", "ik", "pose_errors"]


def __getattr__(name: str):
    # The solver loads numba and its compiled kernel: only on first use.
    if name in ("IkResult", "IkSolution", "IkSolver", "ik"):
        from . import _solve

        value = getattr(_solve, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'cspace_ompl.ik' has no attribute {name!r}")
