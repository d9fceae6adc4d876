"""The result of a Cartesian path: a :class:`PlanResult` with the fraction achieved."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..planning import PlanResult
from ._line import CartesianLine, so3_log

__all__ = ["STOP_REASONS", "CartesianResult", "pose_gap"]

#: Why a path stops short (``None``: it did not).
STOP_REASONS = ("ik", "jump", "collision", "joint_limit")


def pose_gap(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """``(‖p_a − p_b‖, angle of R_aᵀ R_b)`` of two poses (4, 4), in m and rad."""
    return (
        float(np.linalg.norm(a[:3, 3] - b[:3, 3])),
        float(np.linalg.norm(so3_log(a[:3, :3].T @ b[:3, :3]))),
    )


@dataclass
class CartesianResult(PlanResult):
    """What :func:`~cspace_ompl.cartesian_path` returns.

    A :class:`~cspace_ompl.PlanResult` (``densify``, ``unwrapped``, ``trajectory()``
    and ``validate_path`` work on it as on a plan) with ``solved = (fraction == 1)``;
    a line that stops short returns its valid prefix with ``approximate = True``.

    Attributes
    ----------
    fraction : float
        Of the requested motion achieved, as MoveIt's ``computeCartesianPath``
        counts it: every waypoint's segment weighs ``1/n``, and a partial segment
        counts the part of it reached. In ``[0, 1]``.
    stop_reason : str or None
        ``None`` when the whole line was followed; else ``"ik"`` (no configuration
        meets the next pose), ``"jump"`` (the joints would jump: a discontinuity,
        or MoveIt's relative or absolute jump thresholds), ``"collision"`` or
        ``"joint_limit"``.
    link : str
    tool : ndarray, shape (4, 4)
        The tool frame in the link frame (the offset).
    line : CartesianLine
        The commanded motion.
    s : ndarray, shape (N,)
        The line parameter of each row of ``path``.
    pose_error : dict
        ``{position, orientation}`` of the last state against the last waypoint (m,
        rad): the end pose's error when solved, how far the motion stopped from the
        goal otherwise. Under the project's FK.
    """

    fraction: float = 0.0
    stop_reason: str | None = None
    link: str = ""
    tool: np.ndarray = field(default_factory=lambda: np.eye(4), repr=False)
    line: CartesianLine | None = field(default=None, repr=False)
    s: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    pose_error: dict = field(default_factory=dict)

    def commanded(self, s) -> np.ndarray:
        """The commanded tool pose at parameter ``s``: (4, 4), or (N, 4, 4) for (N,)."""
        return self.line.pose(s)

    def dense(self, resolution: float = 0.005) -> tuple[np.ndarray, np.ndarray]:
        """The states of :meth:`densify` at ``resolution`` with their line parameters.

        Returns ``(states (M, d), s (M,))``: inside an edge the parameter grows
        linearly with the interpolation, so "the commanded pose at the same
        parameter" is ``commanded(s)``.
        """
        P = self.path
        if len(P) < 2:
            return P.copy(), self.s.copy()
        seg = np.atleast_1d(self.spec.distance(P[:-1], P[1:], self.metric))
        counts = np.maximum(1, np.ceil(seg / resolution - 1e-12).astype(int))
        qs, ss = [], []
        for i, n in enumerate(counts):
            t = np.arange(n) / n
            qs.append(self.spec.interpolate(P[i], P[i + 1], t, self.metric).reshape(n, -1))
            ss.append(self.s[i] + t * (self.s[i + 1] - self.s[i]))
        qs.append(P[-1:])
        ss.append(self.s[-1:])
        return np.concatenate(qs), np.concatenate(ss)

    def tool_errors(self, resolution: float = 0.005, tool_pose=None) -> np.ndarray:
        """Tool error at every state of :meth:`dense`: ``(M, 2)`` position (m) and angle
        (rad) of the tool frame against the commanded pose at the same parameter.

        ``tool_pose(q)`` (group configuration → 4×4 tool pose in the root frame)
        defaults to the project's own FK; pass an independent one (yourdfpy) to check
        it. Position-only and free-axis paths count the full angle all the same.
        """
        Q, s = self.dense(resolution)
        if tool_pose is None:
            got = self.tool_poses(Q)
        else:
            got = np.array([tool_pose(q) for q in Q])
        want = np.atleast_3d(self.commanded(s)).reshape(-1, 4, 4)
        return np.array([pose_gap(a, b) for a, b in zip(got, want)]).reshape(-1, 2)

    def tool_poses(self, Q) -> np.ndarray:
        """Tool poses (N, 4, 4) of group configurations ``Q`` (N, d), project FK."""
        checker = self.extra["checker"]
        kin, group = checker.kin, checker.group
        poses = kin.link_poses(group.full_from_group(np.atleast_2d(Q)))
        return poses[:, kin.link_index[self.link]] @ self.tool

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        out = super().to_dict(timing)
        out.update(
            fraction=float(self.fraction),
            stop_reason=self.stop_reason,
            pose_error=dict(self.pose_error),
            link=self.link,
        )
        return out
