"""Batched forward kinematics in numpy.

For N full configurations at once, every link pose in the root frame:

.. math:: T_{child} = T_{parent} \\; O_j \\; M_j(q_j)

with ``O_j`` the joint's fixed origin and ``M_j`` its motion: a rotation about
the axis by ``q`` (Rodrigues, revolute and continuous), a translation
``q·axis`` (prismatic), an SE(2) element in the plane normal to the axis
(planar), or an SE(3) element (floating). Mimic joints use
``multiplier · q_leader + offset``.
"""

from __future__ import annotations

import numpy as np

from .._checks import check_array, check_instance
from ..errors import InputError
from ..topology import matrix_from_quaternion
from ._joint_types import JointType
from ._model import RobotModel

__all__ = ["Kinematics", "rotation_about_axis"]


def rotation_about_axis(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices about a unit ``axis`` (3,) by angles (N,): shape (N, 3, 3).

    .. math:: R = I + \\sin θ\\, K + (1 - \\cos θ) K^2
    """
    axis = check_array(axis, "axis", shape=(3,))
    return _rotation_about_axis(axis, check_array(angle, "angle", ndim=1))


def _rotation_about_axis(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """:func:`rotation_about_axis` without the argument checks (forward kinematics)."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    s = np.sin(angle)[:, None, None]
    c = np.cos(angle)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def _frame_with_z(axis: np.ndarray) -> np.ndarray:
    """A rotation whose third column is ``axis`` (deterministic choice of the other two)."""
    a = axis / np.linalg.norm(axis)
    if abs(a[2]) > 1 - 1e-12:
        return np.diag([1.0, np.sign(a[2]), np.sign(a[2])])
    ref = np.array([0.0, 0.0, 1.0])
    u = np.cross(ref, a)
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    return np.stack([u, v, a], axis=1)


class Kinematics:
    """Forward kinematics of a :class:`RobotModel` for batches of full configurations.

    Attributes
    ----------
    link_names : list of str
        Links in tree order; index ``i`` of :meth:`link_poses` is ``link_names[i]``.
    """

    def __init__(self, model: RobotModel) -> None:
        check_instance(model, RobotModel, "model")
        self.model = model
        self.link_names = [model.root] + [j.child for j in model.joints]
        self.link_index = {n: i for i, n in enumerate(self.link_names)}
        spec = model.spec
        col = {}
        if spec is not None:
            for comp, sl in zip(spec.components, spec.slices):
                col[comp.name] = sl
        self.n_coords = spec.n_coords if spec is not None else 0
        self._steps = []
        for j in model.joints:
            if j.mimic is not None:
                leader, mult, off = model.mimic_resolution(j.name)
                source = (col[leader].start, mult, off)
            elif j.type == JointType.FIXED:
                source = None
            else:
                source = col[j.name]
            planar_frame = _frame_with_z(j.axis) if j.type == JointType.PLANAR else None
            self._steps.append(
                (
                    self.link_index[j.parent],
                    self.link_index[j.child],
                    j.origin,
                    j.type,
                    j.axis,
                    source,
                    planar_frame,
                )
            )

    def link_poses(self, q) -> np.ndarray:
        """Poses of all links in the root frame.

        Parameters
        ----------
        q : array_like, shape (d,) or (N, d)
            Full configurations (the model's ``spec`` layout).

        Returns
        -------
        ndarray, shape (L, 4, 4) or (N, L, 4, 4)
        """
        try:
            Q = np.asarray(q, dtype=float)
        except (TypeError, ValueError, OverflowError):
            Q = np.full((1, 0, 0), np.nan)  # not numbers: refused by the shape check below
        single = Q.ndim == 1
        Q = np.atleast_2d(Q)
        if Q.ndim != 2 or Q.shape[1] != self.n_coords:
            raise InputError(
                f"configuration has {Q.shape[1]} values, the robot has {self.n_coords}",
                hint=f"give the full configuration in the order {list(self.model.spec.columns)}",
            )
        n = len(Q)
        out = np.empty((n, len(self.link_names), 4, 4))
        out[:, 0] = np.eye(4)
        for parent, child, origin, jtype, axis, source, pframe in self._steps:
            t = out[:, parent] @ origin
            if jtype == JointType.FIXED:
                out[:, child] = t
                continue
            if isinstance(source, tuple):  # mimic
                start, mult, off = source
                val = mult * Q[:, start] + off
            else:
                vals = Q[:, source]
                val = vals[:, 0]
            m = np.zeros((n, 4, 4))
            m[:, 3, 3] = 1.0
            if jtype in JointType.ROTATING:
                m[:, :3, :3] = _rotation_about_axis(axis, val)
            elif jtype == JointType.PRISMATIC:
                m[:, :3, :3] = np.eye(3)
                m[:, :3, 3] = val[:, None] * axis
            elif jtype == JointType.PLANAR:
                local = np.zeros((n, 3))
                local[:, 0], local[:, 1] = vals[:, 0], vals[:, 1]
                rot = _rotation_about_axis(np.array([0.0, 0.0, 1.0]), vals[:, 2])
                m[:, :3, :3] = pframe @ rot @ pframe.T
                m[:, :3, 3] = local @ pframe.T
            else:  # floating
                m[:, :3, :3] = matrix_from_quaternion(vals[:, 3:7])
                m[:, :3, 3] = vals[:, :3]
            out[:, child] = t @ m
        return out[0] if single else out

    def link_pose(self, q, link: str) -> np.ndarray:
        """Pose of one link, (4, 4) or (N, 4, 4)."""
        if not isinstance(link, str) or link not in self.link_index:
            raise InputError(
                f"robot '{self.model.name}' has no link {link!r}",
                hint=f"use one of {', '.join(self.link_names[:20])}",
            )
        poses = self.link_poses(q)
        return poses[..., self.link_index[link], :, :]
