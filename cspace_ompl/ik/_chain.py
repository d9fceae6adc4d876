"""Flat arrays of one kinematic chain and of a group's tangent layout, for the IK kernel.

The kernel works on *full* configurations (the model's ``spec`` layout) and moves
only the group's coordinates. Tangent layout (the Jacobian's columns), one block
per group component in the group's order:

============ ============ ===================================================
component    tangent      retraction ``q ⊕ δ``
============ ============ ===================================================
Interval     1            ``q + δ``, clamped to the limits
Circle       1            ``q + δ`` (wrapped to ``[-π, π)`` at the end)
SE2          3            ``(x, y, yaw) + δ``, ``x, y`` clamped to the bounds
SE3          6            ``t + δ_t`` clamped, ``quat ⊗ exp(δ_ω)`` (child frame)
============ ============ ===================================================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..robot import RobotModel
from ..robot._kinematics import frame_with_z
from ..spaces import CircleComponent, IntervalComponent, SE2Component, SE3Component
from ._kernel import FIXED, FLOATING, PLANAR, ROTATE, SLIDE

__all__ = ["Layout", "chain_arrays", "layout_for"]

_CODE = {
    "fixed": FIXED,
    "revolute": ROTATE,
    "continuous": ROTATE,
    "prismatic": SLIDE,
    "planar": PLANAR,
    "floating": FLOATING,
}
_TAN = {IntervalComponent: 1, CircleComponent: 1, SE2Component: 3, SE3Component: 6}
_KIND = {IntervalComponent: 1, CircleComponent: 1, SE2Component: 3, SE3Component: 4}


@dataclass(frozen=True)
class Layout:
    """How a group's coordinates sit in the full configuration, for the kernel.

    Attributes
    ----------
    ntan : int
        Tangent dimension (Jacobian columns).
    tcol : dict of str to int
        First tangent column of each group joint.
    ckind, cq, ct : ndarray of int
        Per group component: kind (1 scalar, 3 SE(2), 4 SE(3)), first full
        coordinate, first tangent column.
    lo, hi : ndarray, shape (D,)
        Clamp bounds per full coordinate (±inf for angles of circles and
        rotations, and for coordinates outside the group).
    wrapped : ndarray of bool, shape (D,)
        Full coordinates that are circle angles or SE(2) yaws.
    """

    ntan: int
    tcol: dict
    ckind: np.ndarray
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
    ckind, cq, ct, tcol = [], [], [], {}
    ntan = 0
    for comp, sl in zip(full.components, full.slices):
        wrapped[sl] = comp.wrapped_mask  # the components say which columns wrap
        if comp.name not in chosen:
            continue
        kind = type(comp)
        if kind not in _TAN:  # pragma: no cover - a model only makes these four
            raise InputError(f"IK cannot move component '{comp.name}' of type {kind.__name__}")
        lo[sl], hi[sl] = comp.coordinate_bounds()  # ±inf for angles and quaternion parts
        ckind.append(_KIND[kind])
        cq.append(sl.start)
        ct.append(ntan)
        tcol[comp.name] = ntan
        ntan += _TAN[kind]
    as_int = lambda v: np.asarray(v, dtype=np.int64)  # noqa: E731
    return Layout(ntan, tcol, as_int(ckind), as_int(cq), as_int(ct), lo, hi, wrapped)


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
        if j.type == "fixed":
            continue
        leader = j.name
        if j.mimic is not None:
            leader, mult[i], off[i] = model.mimic_resolution(j.name)
        qidx[i] = col[leader]
        tcol[i] = layout.tcol.get(leader, -1)
        if j.type == "planar":
            pframe[i] = frame_with_z(np.asarray(j.axis, dtype=float))
    return (jtype, origin, axis, qidx, mult, off, tcol, pframe)
