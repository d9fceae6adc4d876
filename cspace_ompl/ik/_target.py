"""Pose targets of a robot link and how far a pose is from one.

A :class:`PoseTarget` asks that the *tool point* of ``link`` (the link frame
times a fixed ``offset``) lies at ``position`` and has ``orientation``, both
given in the frame of ``frame`` (a robot link, or the root/world when None).

Errors, with ``R_t`` the target rotation and ``R`` the tool's, both in the root
frame, and ``D = R_tᵀ R`` the difference seen in the target frame:

* position: ``‖p − p_t‖₂`` (m);
* orientation: the angle of ``D``, ``θ = ‖log D‖`` (rad);
* per axis, as MoveIt's ``absolute_{x,y,z}_axis_tolerance``: the components of
  ``log D`` (``parameterization="rotation_vector"``, MoveIt 2's default) or the
  intrinsic X-Y-Z Euler angles of ``D`` (``"xyz_euler"``, MoveIt 1), each within
  its tolerance;
* with a free axis (``free_axis="z"`` say, a symmetric grasp): only the angle
  between the tool's and the target's z axes counts, and it must be within the
  smallest tolerance of the other two axes.

IK solves toward the centre of the region (the exact pose) and accepts any
result inside the tolerances.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import check_array, check_real, check_str
from ..errors import InputError
from ..topology import matrix_from_quaternion, quaternion_normalize

__all__ = ["AXES", "PoseTarget", "axis_errors", "pose_errors"]

AXES = {"x": 0, "y": 1, "z": 2}
PARAMETERIZATIONS = ("rotation_vector", "xyz_euler")


def _log(r: np.ndarray) -> np.ndarray:
    from ._kernel import rotation_log

    return rotation_log(np.ascontiguousarray(r, dtype=float))


def _euler_xyz(r: np.ndarray) -> np.ndarray:
    """Intrinsic X-Y-Z angles ``(a, b, c)`` with ``r = Rx(a) Ry(b) Rz(c)``."""
    b = np.arcsin(np.clip(r[0, 2], -1.0, 1.0))
    a = np.arctan2(-r[1, 2], r[2, 2])
    c = np.arctan2(-r[0, 1], r[0, 0])
    return np.array([a, b, c])


def _vector(value, n: int, what: str) -> np.ndarray:
    v = check_array(value, what, finite=False).reshape(-1)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise InputError(f"{what} must be {n} finite numbers, got {value!r}")
    return v


@dataclass(frozen=True)
class PoseTarget:
    """A pose (or position) for a robot link, with tolerances.

    Parameters
    ----------
    link : str
        The link whose tool point is placed.
    position : array_like, shape (3,), optional
        None for an orientation-only target.
    orientation : array_like, shape (4,), optional
        Quaternion ``[x, y, z, w]``; None for a position-only target.
    position_tolerance : float
        Radius (m) of the ball around ``position``.
    orientation_tolerance : float or array_like, shape (3,)
        One angle (rad) bounding ``θ``, or per-axis bounds ``[rx, ry, rz]``.
        A per-axis value of π or more makes that axis free.
    free_axis : {"x", "y", "z"}, optional
        Rotation about this axis of the target frame is free.
    frame : str, optional
        The robot link the pose is given in (default: the root / world). It is
        evaluated at each configuration, so it may move with the group.
    offset : array_like, shape (3,) or (4, 4), optional
        The tool point in the link frame (default: the link origin).
    parameterization : {"rotation_vector", "xyz_euler"}
        How per-axis orientation errors are measured (see the module notes).
    """

    link: str
    position: np.ndarray | None
    orientation: np.ndarray | None = None
    position_tolerance: float = 1e-3
    orientation_tolerance: float | np.ndarray = 0.01
    free_axis: str | None = None
    frame: str | None = None
    offset: np.ndarray | None = None
    parameterization: str = "rotation_vector"

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        check_str(self.link, "link")
        if self.frame is not None:
            check_str(self.frame, "frame")
        if self.free_axis is not None:
            check_str(self.free_axis, "free_axis", choices=tuple(AXES))
        check_str(self.parameterization, "parameterization", choices=PARAMETERIZATIONS)
        if self.position is not None:
            set_("position", _vector(self.position, 3, "position"))
        elif self.orientation is None:
            raise InputError("a pose target needs a position, an orientation or both")
        if self.orientation is not None:
            q = _vector(self.orientation, 4, "orientation (quaternion x, y, z, w)")
            if not np.any(q):
                raise InputError(
                    "orientation quaternion is zero: no rotation", hint="give [x, y, z, w]"
                )
            # scaled by its largest component first: [1e300, 1e300, 0, 0] and
            # [1e-300, 1e-300, 0, 0] are valid directions whose norm over- or underflows
            set_("orientation", quaternion_normalize(q))
        tol_p = check_real(self.position_tolerance, "position_tolerance", finite=False)
        if not (np.isfinite(tol_p) and tol_p > 0):
            raise InputError(f"position tolerance {self.position_tolerance!r} must be > 0")
        set_("position_tolerance", tol_p)
        tol_o = check_array(self.orientation_tolerance, "orientation_tolerance", finite=False)
        if tol_o.shape not in ((), (3,)) or not np.all(tol_o > 0) or np.any(np.isnan(tol_o)):
            raise InputError(
                f"orientation tolerance {self.orientation_tolerance!r} must be one angle > 0 "
                "or three [rx, ry, rz]"
            )
        free = self.free_axis
        if free is not None and free not in AXES:
            raise InputError(f"free_axis {free!r} is not one of x, y, z")
        if tol_o.shape == (3,):
            wide = [a for a, t in zip("xyz", tol_o) if t >= np.pi]
            if len(wide) == 1 and free is None:
                free = wide[0]
            elif len(wide) >= 2:
                raise InputError(
                    f"orientation tolerance {tol_o.tolist()} leaves two or more axes free",
                    hint="give a position-only target instead (no orientation)",
                )
        set_("free_axis", free)
        set_("orientation_tolerance", float(tol_o) if tol_o.shape == () else tol_o)
        if self.parameterization not in PARAMETERIZATIONS:
            raise InputError(
                f"unknown orientation parameterization {self.parameterization!r}",
                hint=f"use one of {', '.join(PARAMETERIZATIONS)}",
            )
        if self.offset is not None:
            off = check_array(self.offset, "offset", finite=False)
            if off.shape == (3,):
                m = np.eye(4)
                m[:3, 3] = off
                off = m
            if off.shape != (4, 4) or not np.all(np.isfinite(off)):
                raise InputError("offset must be a point (3,) or a 4x4 transform")
            set_("offset", off)

    # -- derived -------------------------------------------------------------------
    @property
    def matrix(self) -> np.ndarray:
        """The target pose (4, 4) in ``frame`` (identity rotation if position-only)."""
        m = np.eye(4)
        if self.position is not None:
            m[:3, 3] = self.position
        if self.orientation is not None:
            m[:3, :3] = matrix_from_quaternion(self.orientation)
        return m

    @property
    def tool(self) -> np.ndarray:
        return np.eye(4) if self.offset is None else self.offset

    @property
    def angle_tolerance(self) -> float:
        """The bound on the single orientation error reported (rad)."""
        t = self.orientation_tolerance
        if np.ndim(t) == 0:
            return float(t)
        if self.free_axis is not None:
            return float(min(v for i, v in enumerate(t) if i != AXES[self.free_axis]))
        return float(np.min(t))

    def accepts(self, pos_err: float, ori_err: float, per_axis: np.ndarray | None) -> bool:
        """Whether errors (from :func:`pose_errors`) meet the tolerances."""
        if not (isinstance(pos_err, float) and isinstance(ori_err, float)):  # the solver's are
            pos_err, ori_err = check_real(pos_err, "pos_err"), check_real(ori_err, "ori_err")
        if per_axis is not None:
            per_axis = check_array(per_axis, "per_axis", shape=(3,))
        if pos_err > self.position_tolerance:
            return False
        if self.orientation is None:
            return True
        t = self.orientation_tolerance
        if np.ndim(t) == 0 or self.free_axis is not None:
            return ori_err <= self.angle_tolerance
        return bool(np.all(np.abs(per_axis) <= t))


def axis_errors(diff: np.ndarray, parameterization: str) -> np.ndarray:
    """Per-axis orientation errors (3,) of the difference rotation ``D = R_tᵀ R``."""
    if parameterization == "xyz_euler":
        return _euler_xyz(diff)
    return _log(diff)


def pose_errors(
    target: PoseTarget, tool_pose: np.ndarray, frame_pose: np.ndarray
) -> tuple[float, float, np.ndarray | None]:
    """``(position error, orientation error, per-axis errors)`` of a tool pose.

    Parameters
    ----------
    tool_pose, frame_pose : ndarray, shape (4, 4)
        Root-frame poses of the tool point and of the target's frame.
    """
    goal = frame_pose @ target.matrix
    ep = 0.0
    if target.position is not None:
        ep = float(np.linalg.norm(tool_pose[:3, 3] - goal[:3, 3]))
    if target.orientation is None:
        return ep, 0.0, None
    if target.free_axis is not None:
        k = AXES[target.free_axis]
        c = float(np.clip(goal[:3, k] @ tool_pose[:3, k], -1.0, 1.0))
        return ep, float(np.arccos(c)), None
    diff = goal[:3, :3].T @ tool_pose[:3, :3]
    rv = _log(diff)
    return ep, float(np.linalg.norm(rv)), axis_errors(diff, target.parameterization)
