"""Flat arrays of one kinematic chain and of a group's tangent layout, for the IK kernel.

The kernel works on *full* configurations (the model's ``spec`` layout) and moves
only the group's coordinates. Tangent layout (the Jacobian's columns), one block
per group component in the group's order, of the component's
:attr:`~cspace_ompl.spaces.Component.tangent_dim`. The retraction ``q ⊕ δ`` adds
``δ`` to the component's :attr:`~cspace_ompl.spaces.Component.vector_columns`
and turns a quaternion after them on the right:

==================== ======= =====================================================
component            tangent retraction ``q ⊕ δ``
==================== ======= =====================================================
IntervalComponent    1       ``q + δ``, clamped to the limits
CircleComponent      1       ``q + δ`` (wrapped to ``[-π, π)`` at the end)
SE2Component         3       ``(x, y, yaw) + δ``, ``x, y`` clamped to the bounds
SO3Component         3       ``quat ⊗ exp(δ_ω)``
SE3Component         6       ``t + δ_t`` clamped, ``quat ⊗ exp(δ_ω)`` (child frame)
==================== ======= =====================================================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robot import JointType
from ..robot._kinematics import _frame_with_z
from ..robot._model import RobotModel
from ._kernel import FIXED, FLOATING, PLANAR, ROTATE, SLIDE

__all__ = ["Layout", "chain_arrays", "layout_for"]

_CODE = {
    JointType.FIXED: FIXED,
    JointType.REVOLUTE: ROTATE,
    JointType.CONTINUOUS: ROTATE,
    JointType.PRISMATIC: SLIDE,
    JointType.PLANAR: PLANAR,
    JointType.FLOATING: FLOATING,
}


@dataclass(frozen=True)
class Layout:
    """How a group's coordinates sit in the full configuration, for the kernel.

    Attributes
    ----------
    ntan : int
        Tangent dimension (Jacobian columns).
    tcol : dict of str to int
        First tangent column of each group joint.
    cvec, cquat, cq, ct : ndarray of int
        Per group component: the vector coordinates a step adds to, 1 when a
        unit quaternion follows them, the first full coordinate, the first
        tangent column.
    lo, hi : ndarray, shape (D,)
        Clamp bounds per full coordinate (±inf for angles of circles and
        rotations, and for coordinates outside the group).
    wrapped : ndarray of bool, shape (D,)
        Full coordinates that are circle angles or SE(2) yaws.
    """

    ntan: int
    tcol: dict
    cvec: np.ndarray
    cquat: np.ndarray
    cq: np.ndarray
    ct: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    wrapped: np.ndarray


def layout_for(model: RobotModel, joints) -> Layout:
    """The kernel layout of the group ``joints`` (names of independent joints)."""
    full = model.spec
    chosen = set(joints)
    d = full.n_coords
    lo, hi = np.full(d, -np.inf), np.full(d, np.inf)
    wrapped = np.zeros(d, dtype=bool)
    cvec, cquat, cq, ct, tcol = [], [], [], [], {}
    ntan = 0
    for comp, sl in zip(full.components, full.slices):
        wrapped[sl] = comp.wrapped_mask  # the components say which columns wrap
        if comp.name not in chosen:
            continue
        lo[sl], hi[sl] = comp.coordinate_bounds()  # ±inf for angles and quaternion parts
        cvec.append(comp.vector_columns)
        cquat.append(int(comp.quaternion_slice is not None))
        cq.append(sl.start)
        ct.append(ntan)
        tcol[comp.name] = ntan
        ntan += comp.tangent_dim
    as_int = lambda v: np.asarray(v, dtype=np.int64)  # noqa: E731
    return Layout(ntan, tcol, as_int(cvec), as_int(cquat), as_int(cq), as_int(ct), lo, hi, wrapped)


def _path_to(model: RobotModel, link: str) -> list:
    by_child = {j.child: j for j in model.joints}
    path = []
    cur = link
    while cur != model.root:
        j = by_child[cur]
        path.append(j)
        cur = j.parent
    return path[::-1]


def chain_arrays(model: RobotModel, link: str | None, layout: Layout) -> tuple:
    """The kernel's chain tuple for root → ``link`` (``None``: the empty chain, the root).

    Returns ``(jtype, origin, axis, qidx, mult, off, tcol, pframe)`` with shapes
    (K,), (K, 4, 4), (K, 3), (K,), (K,), (K,), (K,), (K, 3, 3).
    """
    joints = [] if link is None or link == model.root else _path_to(model, link)
    col = {c.name: sl.start for c, sl in zip(model.spec.components, model.spec.slices)}
    k = len(joints)
    jtype = np.zeros(k, dtype=np.int64)
    origin = np.zeros((k, 4, 4))
    axis = np.zeros((k, 3))
    qidx = np.zeros(k, dtype=np.int64)
    mult = np.ones(k)
    off = np.zeros(k)
    tcol = np.full(k, -1, dtype=np.int64)
    pframe = np.tile(np.eye(3), (k, 1, 1))
    for i, j in enumerate(joints):
        jtype[i] = _CODE[j.type]
        origin[i] = j.origin
        axis[i] = j.axis
        if j.type == JointType.FIXED:
            continue
        leader = j.name
        if j.mimic is not None:
            leader, mult[i], off[i] = model.mimic_resolution(j.name)
        qidx[i] = col[leader]
        tcol[i] = layout.tcol.get(leader, -1)
        if j.type == JointType.PLANAR:
            pframe[i] = _frame_with_z(np.asarray(j.axis, dtype=float))
    return (jtype, origin, axis, qidx, mult, off, tcol, pframe)
