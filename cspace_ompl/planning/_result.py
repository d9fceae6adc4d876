"""The result of one planning query."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import check_bool
from ..spaces import Spec

__all__ = ["PlanResult", "scene_stamp"]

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

        The re-check is against the scene the path was planned in, never a later
        one: when the planning checker's world was edited, or an object attached
        or detached, since the plan (its :attr:`RobotChecker.scene_version` is not
        ``extra["scene_version"]``), this raises
        :class:`~cspace_ompl.errors.TrajectoryError` instead (time a path before
        the next edit, or plan again). A ``checker`` given here is used as it is
        now: the caller chose that world.
        """
        from ..errors import TrajectoryError
        from ._limits import as_limits
        from ._trajectory import retime

        if not self.solved:
            raise TrajectoryError(
                f"there is no solved path to time ({self.status})", hint="plan until solved"
            )
        if checker is None:
            checker = self.extra.get("checker")
            _same_scene(self, checker, "trajectory()")
        return retime(
            self.spec,
            self.path,
            checker=checker,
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


def scene_stamp(checker) -> dict[str, Any]:
    """``{"world_version", "scene_version"}`` of ``checker`` as it is now, for a result
    planned with it (a result planned by a replica in another process gets its
    original's stamp, taken while the original is pinned); ``{}`` without a scene."""
    now = getattr(checker, "scene_version", None)
    if now is None:
        return {}
    return {"world_version": now[0], "scene_version": tuple(now)}


def stale_scene(result, checker) -> str | None:
    """What changed in ``checker``'s scene since ``result`` was planned with it, or None.

    Compares :attr:`RobotChecker.scene_version` with the ``scene_version`` the result
    recorded at planning time (results without one, or checkers without a scene,
    are never stale)."""
    then = result.extra.get("scene_version")
    now = getattr(checker, "scene_version", None)
    if then is None or now is None or tuple(now) == tuple(then):
        return None
    parts = []
    if now[0] != then[0]:
        parts.append(f"the world was edited (version {then[0]} then, {now[0]} now)")
    if now[1] != then[1]:
        parts.append("objects were attached or detached")
    return " and ".join(parts)


def _same_scene(result, checker, what: str) -> None:
    """Refuse (TrajectoryError) to re-check ``result``'s path against a later scene."""
    changed = stale_scene(result, checker)
    if changed is None:
        return
    from ..errors import TrajectoryError

    raise TrajectoryError(
        f"{what}: this path was planned in an earlier scene: since the plan, {changed}; "
        "re-checking it against the scene as it is now would not tell whether it was "
        "valid when planned",
        hint="time the path right after planning, before editing the world (or "
        "attaching), or plan again in the current scene; to check it against the "
        "current scene on purpose, pass checker=",
    )
