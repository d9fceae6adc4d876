"""Tracking a commanded line with IK seeded by the previous configuration.

The line's parameter runs over the steps of :meth:`CartesianLine.steps`. From the
last configuration ``q_a`` at ``s_a``, a step to ``s_b`` is one Levenberg–Marquardt
solve (:meth:`IkSolver.solve_pose`) seeded by ``q_a``, and is taken when

1. **the pose is met**: position error ≤ ``step_position`` and orientation error ≤
   ``step_orientation`` under the compiled FK;
2. **the joints do not race the tool**: no coordinate moves more than
   ``max_joint_rate`` times the tool's travel (rad or m per metre; a tool rotation
   counts as ``max_step / max_rotation_step`` metres per radian), angles of continuous
   joints by their shorter arc, so crossing ±π is a small step;
3. **the tool stays on the line between the two**: at the joint-space midpoint
   (the geodesic one) the tool is within ``mid_position`` / ``mid_orientation``
   of the commanded pose at ``(s_a + s_b) / 2``.

A step that fails any of these is halved (the midpoint is tracked first), at most
``halvings`` times: the deviation shrinks with the square of the step, and a seed
closer to the target keeps the solve on its branch. A jump (a branch change, a flip
through a singularity, the joints spinning near one) does not shrink with the step
and is reported as ``"jump"``. When the smallest step still fails on the pose, the
same solve without joint limits tells ``"joint_limit"`` (it meets the pose outside
the limits) from ``"ik"``; joints racing the tool just before a pose that nothing
reaches are the edge of the workspace, ``"ik"`` too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..topology._circle import signed_arc
from ._line import CartesianLine

__all__ = ["Track", "Tracker"]

#: Halvings of a failing step before the tracker stops (5 mm steps end at 20 µm).
HALVINGS = 8
#: Levenberg–Marquardt iterations of one step: a step seeded 5 mm away converges in
#: 2-4; one that crawls on (at a singularity, against a limit) is halved instead of
#: costing the solver's full 100 (they were 75% of the time on random lines).
STEP_ITERATIONS = 20


@dataclass
class Track:
    """What :meth:`Tracker.run` returns.

    Attributes
    ----------
    q : ndarray, shape (N, d)
        Group configurations, ``q[0]`` the start (angles not wrapped).
    s : ndarray, shape (N,)
        The line parameter of each (0 at the start, ``n_segments`` at the end).
    stop_reason : str or None
        ``None`` (the whole line), ``"ik"``, ``"jump"`` or ``"joint_limit"``.
    solves : int
        IK solves made.
    """

    q: np.ndarray
    s: np.ndarray
    stop_reason: str | None
    solves: int


class Tracker:
    """Follows a :class:`CartesianLine` with one :class:`~cspace_ompl.ik.IkSolver`.

    Parameters
    ----------
    solver : IkSolver
        Aimed at the link and tool, in the root frame, with the orientation mode
        (full, free axis, none) and stopping tolerances wanted.
    step_position, step_orientation : float
        Tolerances (m, rad) of every configuration on the path.
    mid_position, mid_orientation : float
        Tolerances at the joint-space midpoint of every step.
    max_joint_rate : float
        Largest coordinate change (rad or m) per metre of tool travel.
    rotation_scale : float
        Metres of travel one radian of tool rotation counts for.
    """

    def __init__(self, solver, *, step_position, step_orientation, mid_position, mid_orientation,
                 max_joint_rate: float, rotation_scale: float,
                 halvings: int = HALVINGS) -> None:  # fmt: skip
        self.solver = solver
        group = solver.group
        self.group = group
        self.spec = group.spec
        self.index = np.asarray(group.index)
        self.wrapped = np.asarray(self.spec.wrapped_mask, dtype=bool)
        self.quat = [
            slice(sl.start + c.quaternion_slice.start, sl.start + c.quaternion_slice.stop)
            for c, sl in zip(self.spec.components, self.spec.slices)
            if c.quaternion_slice is not None
        ]
        self.tol = (float(step_position), float(step_orientation))
        self.mid_tol = (float(mid_position), float(mid_orientation))
        self.max_joint_rate = float(max_joint_rate)
        self.rotation_scale = float(rotation_scale)
        self.travel = 0.0  # metres of tool travel per unit of s on the current segment
        self.halvings = int(halvings)
        self.solves = 0

    # -- one step ---------------------------------------------------------------------
    def _delta(self, ga: np.ndarray, gb: np.ndarray) -> np.ndarray:
        d = gb - ga
        if self.wrapped.any():
            d[self.wrapped] = signed_arc(ga[self.wrapped], gb[self.wrapped])
        return d

    def _midpoint(self, qa_full: np.ndarray, d: np.ndarray) -> np.ndarray:
        qm = qa_full.copy()
        g = qa_full[self.index] + 0.5 * d
        for sl in self.quat:  # the normalised mean of two unit quaternions is their SLERP at ½
            g[sl] /= np.linalg.norm(g[sl])
        qm[self.index] = g
        return qm

    def _try(self, qa_full, s_a: float, s_b: float, pose_b, pose_mid):
        """``(q_full or None, reason)`` of one step from ``(qa_full, s_a)`` to ``s_b``,
        whose commanded pose is ``pose_b`` and the one at ``(s_a + s_b)/2`` ``pose_mid``."""
        self.solves += 1
        q, ep, eo = self.solver.solve_pose(qa_full, pose_b, max_iter=STEP_ITERATIONS)
        if ep > self.tol[0] or eo > self.tol[1]:
            return None, "ik"
        d = self._delta(qa_full[self.index], q[self.index])
        allowed = self.max_joint_rate * self.travel * (s_b - s_a) + 1e-9
        if d.size and float(np.max(np.abs(d))) > allowed:
            return None, "jump"
        qm = self._midpoint(qa_full, d)
        _, ep, eo = self.solver.solve_pose(qm, pose_mid, max_iter=0)
        if ep > self.mid_tol[0] or eo > self.mid_tol[1]:
            return None, "jump"
        return q, None

    def _classify(self, why: str, qa_full, line: CartesianLine, s_b: float, s_ahead: float):
        """The stop reason of a step that failed at the smallest length.

        * a pose not met (``"ik"``) that the solve without joint limits meets outside
          them is ``"joint_limit"``;
        * joints racing the tool (``"jump"``) just before a pose that no configuration
          meets, one regular step ahead, is the edge of the workspace: ``"ik"``
          (the arm stretches out, and its joint rates grow without bound there).
        """
        if why == "ik":
            q, ep, eo = self.solver.solve_pose(qa_full, line.pose(s_b), clamp=False)
            met = ep <= self.tol[0] and eo <= self.tol[1]
            if met and not bool(self.spec.in_bounds(self.spec.wrap(q[self.index]))):
                return "joint_limit"
            return "ik"
        _, ep, eo = self.solver.solve_pose(qa_full, line.pose(s_ahead), clamp=False)
        return "jump" if ep <= self.tol[0] and eo <= self.tol[1] else "ik"

    # -- the whole line -----------------------------------------------------------------
    def run(self, q_start_full: np.ndarray, line: CartesianLine, steps: np.ndarray) -> Track:
        """Track ``line`` from the full configuration ``q_start_full`` with ``steps[i]``
        equal steps on segment ``i``; stop at the first step that cannot be taken."""
        qs = [q_start_full.copy()]
        ss = [0.0]
        q, s = qs[0], 0.0
        reason = None
        for i, n in enumerate(np.asarray(steps, dtype=int)):
            min_len = 1.0 / n / 2**self.halvings
            self.travel = max(line.translation[i], self.rotation_scale * line.rotation[i])
            # the commanded poses of the regular steps and of their midpoints, at once
            grid = i + np.arange(0, 2 * n + 1) / (2 * n)
            grid[-1] = i + 1.0
            cached = line.pose(grid)
            for k in range(1, n + 1):
                begin, goal = float(grid[2 * k - 2]), float(grid[2 * k])
                pending = [goal]
                while pending:
                    target = pending[-1]
                    if target == goal and s == begin:  # a regular step
                        pose_b, pose_m = cached[2 * k], cached[2 * k - 1]
                    else:  # a halved one
                        pose_b, pose_m = line.pose(np.array([target, 0.5 * (s + target)]))
                    q_new, why = self._try(q, s, target, pose_b, pose_m)
                    if q_new is not None:
                        q, s = q_new, target
                        qs.append(q)
                        ss.append(s)
                        pending.pop()
                        continue
                    if target - s > min_len:
                        pending.append(0.5 * (s + target))
                        continue
                    reason = self._classify(why, q, line, target, min(target + 1.0 / n, i + 1.0))
                    break
                if reason is not None:
                    break
            if reason is not None:
                break
        Q = np.array(qs)[:, self.index]
        return Track(Q, np.array(ss), reason, self.solves)
