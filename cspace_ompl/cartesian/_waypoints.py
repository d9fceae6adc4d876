"""Waypoints of a Cartesian path: absolute poses and relative moves, resolved to the root frame.

A waypoint is one of:

* a pose (4, 4), or ``[x, y, z, qx, qy, qz, qw]`` (7,), of the tool in ``frame``
  (the root/world frame by default, or a robot link *at the start configuration*,
  as MoveIt transforms a request's waypoints once, before the path);
* a position ``[x, y, z]`` (3,): the tool goes there keeping the orientation it has
  at the previous waypoint;
* a :class:`Delta`, relative to the previous waypoint (the start for the first):
  ``frame="tool"`` composes on the right, ``P_k = P_{k−1} D`` ("10 cm along the
  tool's z" is ``Delta([0, 0, 0.1])``); ``frame="root"`` moves the tool point by
  the translation in root axes and turns it about root axes through the tool point,
  ``p_k = p_{k−1} + d``, ``R_k = R_D R_{k−1}``.

The tool is the link frame times the tool offset (a point or a 4×4 transform fixed
to the link).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._checks import check_array
from ..errors import InputError
from ..topology import matrix_from_quaternion

__all__ = ["DELTA_FRAMES", "Delta", "resolve_waypoints", "rotation_matrix"]

DELTA_FRAMES = ("tool", "root")


def rotation_matrix(value, what: str) -> np.ndarray:
    """A (3, 3) rotation from a quaternion ``[x, y, z, w]`` (normalised) or a matrix
    (checked orthonormal with determinant 1, to 1e-6)."""
    r = np.asarray(value, dtype=float)
    if r.shape == (4,):
        n = float(np.linalg.norm(r))
        if not np.all(np.isfinite(r)) or n < 1e-12:
            raise InputError(f"{what}: quaternion {r.tolist()} is not a rotation",
                             hint="give a unit quaternion [x, y, z, w]")  # fmt: skip
        return matrix_from_quaternion(r / n)
    if r.shape != (3, 3) or not np.all(np.isfinite(r)):
        raise InputError(f"{what}: a rotation is a quaternion (4,) or a matrix (3, 3)")
    if np.abs(r.T @ r - np.eye(3)).max() > 1e-6 or abs(np.linalg.det(r) - 1.0) > 1e-6:
        raise InputError(f"{what}: the 3x3 matrix is not a rotation",
                         hint="give an orthonormal matrix with determinant +1")  # fmt: skip
    return r


@dataclass(frozen=True)
class Delta:
    """A waypoint relative to the previous one.

    Parameters
    ----------
    translation : array_like, shape (3,)
        Metres, along the tool's axes (``frame="tool"``) or the root's.
    rotation : array_like, optional
        A quaternion ``[x, y, z, w]`` or a (3, 3) matrix, about the tool's axes or
        the root's (through the tool point). Default: no turn.
    frame : {"tool", "root"}
    """

    translation: Sequence[float] = (0.0, 0.0, 0.0)
    rotation: object = None
    frame: str = "tool"

    def __post_init__(self) -> None:
        t = check_array(self.translation, "Delta translation", finite=False).reshape(-1)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise InputError(f"Delta translation {self.translation!r} must be 3 finite numbers")
        if not isinstance(self.frame, str) or self.frame not in DELTA_FRAMES:
            raise InputError(f"Delta frame {self.frame!r} is not one of {', '.join(DELTA_FRAMES)}")
        object.__setattr__(self, "translation", t)
        if self.rotation is not None:
            object.__setattr__(self, "rotation", rotation_matrix(self.rotation, "Delta rotation"))

    def apply(self, prev: np.ndarray) -> np.ndarray:
        """The pose (4, 4) this move reaches from ``prev`` (4, 4), both in the root frame."""
        r = np.eye(3) if self.rotation is None else self.rotation
        out = np.eye(4)
        if self.frame == "tool":
            out[:3, :3] = prev[:3, :3] @ r
            out[:3, 3] = prev[:3, 3] + prev[:3, :3] @ self.translation
        else:
            out[:3, :3] = r @ prev[:3, :3]
            out[:3, 3] = prev[:3, 3] + self.translation
        return out


def _absolute(w, prev: np.ndarray, frame_pose: np.ndarray, i: int) -> np.ndarray:
    what = f"waypoint {i}"
    try:
        a = np.asarray(w, dtype=float)
    except (TypeError, ValueError):
        raise InputError(
            f"{what} is not numbers ({type(w).__name__})",
            hint="give a 4x4 pose, [x, y, z, qx, qy, qz, qw], [x, y, z] or a Delta",
        ) from None
    if not np.all(np.isfinite(a)):
        raise InputError(f"{what} has a NaN or an infinity", hint="give finite numbers")
    m = np.eye(4)
    if a.shape == (4, 4):
        if np.abs(a[3] - [0, 0, 0, 1]).max() > 1e-9:
            raise InputError(f"{what}: the last row of a 4x4 pose must be [0, 0, 0, 1]")
        m[:3, :3] = rotation_matrix(a[:3, :3], what)
        m[:3, 3] = a[:3, 3]
    elif a.shape == (7,):
        m[:3, 3] = a[:3]
        m[:3, :3] = rotation_matrix(a[3:], what)
    elif a.shape == (3,):  # position only: keep the previous orientation (root frame)
        out = np.eye(4)
        out[:3, :3] = prev[:3, :3]
        out[:3, 3] = frame_pose[:3, :3] @ a + frame_pose[:3, 3]
        return out
    else:
        raise InputError(
            f"{what} has shape {a.shape}",
            hint="give a 4x4 pose, [x, y, z, qx, qy, qz, qw], [x, y, z] or a Delta",
        )
    return frame_pose @ m


def _as_list(waypoints) -> list:
    """One waypoint (a Delta, a pose, a flat list of numbers) or a sequence of them."""
    if isinstance(waypoints, Delta):
        return [waypoints]
    if isinstance(waypoints, np.ndarray):
        single = waypoints.ndim == 1 or waypoints.shape == (4, 4)
        return [waypoints] if single else list(waypoints)
    if not isinstance(waypoints, Sequence) or isinstance(waypoints, str):
        raise InputError(
            f"waypoints must be a list of poses, positions or Delta moves, got "
            f"{type(waypoints).__name__}"
        )
    if waypoints and all(isinstance(x, (int, float)) for x in waypoints):
        return [waypoints]  # one flat [x, y, z(, qx, qy, qz, qw)]
    if len(waypoints) == 4 and all(
        isinstance(r, Sequence) and len(r) == 4 and all(isinstance(x, (int, float)) for x in r)
        for r in waypoints
    ):
        return [waypoints]  # one 4x4 pose as nested lists (4 numbers are no waypoint)
    return list(waypoints)


def resolve_waypoints(waypoints, start_pose: np.ndarray, frame_pose=None) -> np.ndarray:
    """``P_0 … P_n`` (n + 1, 4, 4) in the root frame: the start's tool pose, then each
    waypoint resolved against the one before it (see the module notes).

    Parameters
    ----------
    waypoints : sequence
        Poses, positions or :class:`Delta` moves (at least one).
    start_pose : ndarray, shape (4, 4)
        The tool pose at the start configuration.
    frame_pose : ndarray, shape (4, 4), optional
        Root-frame pose of the frame absolute waypoints are given in.
    """
    waypoints = _as_list(waypoints)
    if len(waypoints) == 0:
        raise InputError("a Cartesian path needs at least one waypoint")
    frame_pose = np.eye(4) if frame_pose is None else np.asarray(frame_pose, dtype=float)
    out = [np.asarray(start_pose, dtype=float)]
    for i, w in enumerate(waypoints):
        prev = out[-1]
        out.append(w.apply(prev) if isinstance(w, Delta) else _absolute(w, prev, frame_pose, i))
    return np.stack(out)
