"""The result of one planning query."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import check_bool
from ..spaces._spec import Spec

__all__ = ["PlanResult"]

#: Keys of :meth:`PlanResult.to_dict` that depend on wall time.
TIMING_KEYS = ("plan_time_s", "simplify_time_s", "total_time_s")


@dataclass
class PlanResult:
    """What :func:`~cspace_ompl.plan` returns.

    Attributes
    ----------
    solved : bool
        True only for an **exact** solution (the goal region was reached).
    approximate : bool
        True when OMPL returned an approximate solution; ``solved`` is then False.
    status : str
        OMPL's status string ("Exact solution", "Approximate solution", "Timeout", ...).
    path : ndarray, shape (N, d)
        Waypoints in the spec's column order, angles in ``[-π, π)``. Empty (0, d)
        when there is no path. For an approximate solution this is the
        approximate path.
    columns : tuple of str
        Column names of ``path``.
    length : float
        Length of the path under the **true** (wrapped) metric. For a naive
        plan, the true length of the motion the naive interpolation traces
        (see :meth:`Spec.length`). ``inf`` when there is no path.
    plan_time_s, simplify_time_s, total_time_s : float
        Wall times; planning includes OMPL's setup.
    validity_checks, motion_checks : int
        Calls made to the state validity checker and the motion validator.
    planner, metric : str
    seed : int or None
    """

    solved: bool
    approximate: bool
    status: str
    path: np.ndarray
    columns: tuple[str, ...]
    length: float
    plan_time_s: float
    simplify_time_s: float
    total_time_s: float
    validity_checks: int
    motion_checks: int
    planner: str
    metric: str
    seed: int | None
    spec: Spec = field(repr=False)
    extra: dict[str, Any] = field(default_factory=dict, repr=False)

    def densify(self, resolution: float) -> np.ndarray:
        """The path with states inserted so consecutive ones are at most ``resolution``
        apart, following the planning metric's interpolation (the true geodesic for
        ``wrapped``, the naive straight line for ``naive``)."""
        if len(self.path) == 0:
            return self.path.copy()
        return self.spec.densify(self.path, resolution, self.metric)

    def unwrapped(self, resolution: float = 0.05) -> np.ndarray:
        """The densified path with angles unwrapped: continuous, no ±π jumps.

        This shows the motion as it happens: a wrapped path crossing the seam
        goes from ``π − ε`` to ``π + ε``; a naive path sweeps the long way.
        """
        return self.spec.unwrap(self.densify(resolution))

    def trajectory(
        self,
        limits=None,
        scaling=None,
        dt: float = 0.01,
        *,
        checker=None,
        blend: bool = True,
    ):
        """Time the path: ``t, q, qd, qdd`` sampled every ``dt`` (a :class:`Trajectory`).

        Velocity limits come from the checker's URDF, accelerations (and any
        overrides) from ``limits``: a :class:`~cspace_ompl.planning.Limits`, a
        MoveIt ``joint_limits.yaml`` path, a ``{NAME: {max_velocity,
        max_acceleration}}`` mapping, or a list of these (later ones win).
        ``scaling`` is a velocity/acceleration factor or pair (0 means 1). The
        timed motion is re-checked with the planning checker (or ``checker``);
        see :func:`~cspace_ompl.planning.retime`. An unsolved result raises
        :class:`~cspace_ompl.errors.TrajectoryError`.
        """
        from ..errors import TrajectoryError
        from ._limits import as_limits
        from ._trajectory import retime

        if not self.solved:
            raise TrajectoryError(
                f"there is no solved path to time ({self.status})", hint="plan until solved"
            )
        return retime(
            self.spec,
            self.path,
            checker=checker if checker is not None else self.extra.get("checker"),
            limits=as_limits(limits),
            scaling=scaling,
            dt=dt,
            metric=self.metric,
            blend=blend,
        )

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        """A JSON-ready dict. ``timing=False`` leaves out the wall-time fields."""
        timing = check_bool(timing, "timing")
        out: dict[str, Any] = {
            "solved": self.solved,
            "exact": self.solved,
            "approximate": self.approximate,
            "status": self.status,
            "planner": self.planner,
            "metric": self.metric,
            "seed": self.seed,
            "joint_names": list(self.columns),
            "path": [[float(x) for x in row] for row in self.path],
            "length": float(self.length) if np.isfinite(self.length) else None,
            "validity_checks": int(self.validity_checks),
            "motion_checks": int(self.motion_checks),
        }
        for key in ("goal_state", "pose_error"):  # pose goals (planning/_goals.py)
            if key in self.extra:
                out[key] = self.extra[key]
        if timing:
            out.update(
                plan_time_s=self.plan_time_s,
                simplify_time_s=self.simplify_time_s,
                total_time_s=self.total_time_s,
            )
        return out
