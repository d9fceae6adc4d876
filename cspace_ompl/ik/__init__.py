"""Inverse kinematics on the project's own (compiled) kinematics.

>>> from cspace_ompl.robot import load_robot
>>> from cspace_ompl.ik import ik
>>> model = load_robot("robots/arm7.urdf")
>>> res = ik(model, "hand", [0.4, 0.1, 0.5], rng=0)   # position only
>>> res.status, res.solutions[0].position_error < 1e-3
('solved', True)
"""

import sys as _sys
import types as _types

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


class _CallableModule(_types.ModuleType):
    """``cspace_ompl.ik`` is both this subpackage and the function :func:`ik`.

    Importing the subpackage (as ``plan()`` does for pose goals) makes Python set
    the attribute ``cspace_ompl.ik`` to the *module*, which then shadows the lazily
    exported function: ``co.ik(...)`` failed with "'module' object is not callable"
    after any pose-goal plan. Calling the module calls the function.
    """

    def __call__(self, *args, **kwargs):
        from .._api_guard import guard_function
        from ._solve import ik

        # the same boundary as cspace_ompl.ik the function; the user's call is two
        # frames up (this method, then the caller)
        return guard_function(ik, "ik", depth=2)(*args, **kwargs)


_sys.modules[__name__].__class__ = _CallableModule
