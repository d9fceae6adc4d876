"""Mixed plans: an OMPL plan to a pre-pose, then a Cartesian move, timed as one motion.

:func:`approach_and_move` plans with :func:`~cspace_ompl.plan` from the start to a
pre-pose of the tool (a :class:`~cspace_ompl.PoseGoal`: "above the part"), then runs
:func:`~cspace_ompl.cartesian_path` from where that plan ends ("down 10 cm").
:meth:`MixedPlan.trajectory` times each segment with the same limits (TOPP-RA, rest
to rest, re-checked: :func:`~cspace_ompl.planning.retime`) and
:func:`join_trajectories` puts them end to end, so the motion comes to rest where
the segments meet: a planned path and a straight line share no tangent there, and a
blend across the junction would leave the line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError, TrajectoryError
from ._cartesian import _as_checker, cartesian_path
from ._result import CartesianResult

__all__ = ["MixedPlan", "approach_and_move", "join_trajectories"]


def join_trajectories(trajectories):
    """One trajectory from several, end to end, each starting where (and at rest as) the
    one before it ends.

    The samples stay ``dt`` apart (every duration is a whole number of ``dt``), the
    shared sample at a junction appears once, and the unwrapped angles of each later
    part are shifted by the multiple of 2π that continues the part before it.

    Raises
    ------
    TrajectoryError
        Parts with different columns, ``dt`` or limits, or that do not meet.
    """
    parts = list(trajectories)
    if not parts:
        raise InputError("join_trajectories() needs at least one trajectory")
    first = parts[0]
    t, q, qd, qdd = [first.t], [first.q], [first.qd], [first.qdd]
    x, xd, xdd = [first.x], [first.xd], [first.xdd]
    wrapped = np.asarray(first.spec.wrapped_mask, dtype=bool)
    end_t, end_q, end_x = first.duration, first.q[-1], first.x[-1]
    stops, blends, states, slow, secs = (
        first.stops,
        first.blends,
        first.states_checked,
        [first.slowdown],
        first.retime_s,
    )
    for k, p in enumerate(parts[1:], 1):
        same = (
            p.columns == first.columns
            and math.isclose(p.dt, first.dt)
            and np.allclose(p.vmax, first.vmax)
            and np.allclose(p.amax, first.amax)
        )
        if not same:
            raise TrajectoryError(f"trajectory {k} has other columns, dt or limits than the first",
                                  hint="time every part with the same limits and dt")  # fmt: skip
        shift = np.zeros(len(end_q))
        shift[wrapped] = 2 * np.pi * np.round((end_q[wrapped] - p.q[0, wrapped]) / (2 * np.pi))
        qp = p.q + shift
        if np.abs(qp[0] - end_q).max() > 1e-6:
            raise TrajectoryError(
                f"trajectory {k} does not start where trajectory {k - 1} ends",
                hint="start each part at the last state of the one before",
            )
        t.append(end_t + p.t[1:])
        q.append(qp[1:])
        qd.append(p.qd[1:])
        qdd.append(p.qdd[1:])
        x.append((p.x + (end_x - p.x[0]))[1:])
        xd.append(p.xd[1:])
        xdd.append(p.xdd[1:])
        end_t, end_q, end_x = end_t + p.duration, qp[-1], x[-1][-1] if len(x[-1]) else end_x
        stops += p.stops + 1
        blends += p.blends
        states += p.states_checked
        slow.append(p.slowdown)
        secs += p.retime_s
    cat = np.concatenate
    T = cat(t)
    T = np.round(T / first.dt) * first.dt  # exactly k·dt: no drift from the sums
    return replace(
        first, t=T, q=cat(q), qd=cat(qd), qdd=cat(qdd), x=cat(x), xd=cat(xd), xdd=cat(xdd),
        duration=float(T[-1]), stops=stops, blends=blends, states_checked=states,
        slowdown=max(slow), retime_s=secs,
    )  # fmt: skip


@dataclass
class MixedPlan:
    """What :func:`approach_and_move` returns.

    Attributes
    ----------
    approach : PlanResult
        The OMPL plan from the start to the pre-pose.
    motion : CartesianResult or None
        The Cartesian move from the plan's last state (None when the plan failed).
    """

    approach: object
    motion: CartesianResult | None

    @property
    def solved(self) -> bool:
        """Both segments complete: the plan solved and the line followed to the end."""
        return bool(self.approach.solved and self.motion is not None and self.motion.solved)

    @property
    def path(self) -> np.ndarray:
        """The two paths end to end (N, d); the junction state appears once."""
        if self.motion is None:
            return self.approach.path.copy()
        return np.concatenate([self.approach.path, self.motion.path[1:]])

    def trajectory(self, limits=None, scaling=None, dt: float = 0.01, *, checker=None):
        """Time both segments with the same limits and join them, at rest at the junction.

        Arguments as :meth:`PlanResult.trajectory`. Raises
        :class:`~cspace_ompl.errors.TrajectoryError` unless :attr:`solved`.
        """
        if not self.solved:
            what = "the approach plan" if not self.approach.solved else "the Cartesian move"
            raise TrajectoryError(f"{what} is not complete, so there is no motion to time",
                                  hint="check approach.status and motion.stop_reason")  # fmt: skip
        parts = [
            r.trajectory(limits=limits, scaling=scaling, dt=dt, checker=checker)
            for r in (self.approach, self.motion)
        ]
        return join_trajectories(parts)


def approach_and_move(
    checker,
    start,
    pre_pose,
    waypoints,
    *,
    link: str,
    offset=None,
    plan_options: dict | None = None,
    **cartesian_options,
) -> MixedPlan:
    """Plan to a pre-pose with OMPL, then move the tool along ``waypoints``.

    Parameters
    ----------
    checker : RobotChecker
    start : array_like, shape (d,)
    pre_pose : PoseGoal, or array_like (4, 4) / (7,) / (3,)
        Where the plan takes the tool (the link frame times ``offset``); a pose or a
        position becomes a :class:`~cspace_ompl.PoseGoal` with the default tolerances.
    waypoints : sequence
        The Cartesian move from there (see :func:`~cspace_ompl.cartesian_path`).
    link : str
    offset : array_like, optional
        The tool point in the link frame, for both segments.
    plan_options : dict, optional
        Keyword arguments of :func:`~cspace_ompl.plan` (planner, time, seed, ...).
    **cartesian_options
        Keyword arguments of :func:`~cspace_ompl.cartesian_path`.

    Returns
    -------
    MixedPlan
        ``motion`` is None when the plan did not reach the pre-pose.
    """
    from ..planning import PoseGoal, plan

    checker = _as_checker(checker)
    goal = pre_pose
    if not isinstance(goal, PoseGoal):
        p = np.asarray(pre_pose, dtype=float)
        if p.shape == (4, 4):
            from ..topology import quaternion_from_matrix

            goal = PoseGoal(link, p[:3, 3], quaternion_from_matrix(p[:3, :3]), offset=offset)
        elif p.shape in ((3,), (7,)):
            goal = PoseGoal(link, p[:3], p[3:] if len(p) == 7 else None, offset=offset)
        else:
            raise InputError(
                f"pre_pose has shape {p.shape}",
                hint="give a PoseGoal, a 4x4 pose, [x, y, z, qx, qy, qz, qw] or [x, y, z]",
            )
    elif goal.link != link:
        raise InputError(f"the pre-pose moves link '{goal.link}', the Cartesian move '{link}'",
                         hint="move the same link in both")  # fmt: skip
    approach = plan(checker, start, goal, **(plan_options or {}))
    if not approach.solved:
        return MixedPlan(approach, None)
    motion = cartesian_path(checker, approach.path[-1], waypoints, link=link,
                            offset=offset if offset is not None else goal.offset,
                            **cartesian_options)  # fmt: skip
    return MixedPlan(approach, motion)
