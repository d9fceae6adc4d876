"""Certified (exact) motion checks: adaptive bisection on clearance, no resolution.

Schwarzer, Saha and Latombe, "Adaptive dynamic collision checking for single
and multiple articulated robots in complex environments" (IEEE T-RO 2005). The
functions take the :class:`~cspace_ompl.collision.RobotChecker` whose state
they use (shapes, world, FCL objects, the compiled sphere covers); the checker's
``check_motion_exact`` and ``motion="exact"`` call them.
"""

from __future__ import annotations

import math

import numpy as np

from ._cloud_check import distance_row
from ._shapes import fcl_transform

__all__ = ["check_motion_exact", "clearance_lower_bound", "fcl_clearance"]


def check_motion_exact(chk, q1, q2, metric: str = "wrapped", floor: float = 1e-4) -> bool:
    """Certified edge check with no resolution: adaptive bisection on clearance.

    Schwarzer, Saha and Latombe (IEEE T-RO 2005): a segment [a, b] is free
    when the bound on how far any robot point moves along it is smaller
    than ``c(a) + c(b)``, the clearances at its ends; otherwise its
    midpoint is checked exactly and both halves are tried. A point moving
    less than ``c(a) + c(b)`` cannot reach an obstacle from both ends.
    Two links move towards each other at up to twice the bound, so their
    gaps count half. Clearances come from the sphere covers (a lower bound),
    and from FCL distances when those are not positive. An edge that needs
    segments below ``floor`` metres of motion (a near-touching pass) is
    refused: it cannot be certified.

    The start ``q1`` is assumed valid, as OMPL does.
    """
    chk._edge_args(q1, q2)
    chk.motion_checks += 1
    q1 = np.asarray(q1, dtype=float)
    q2 = np.asarray(q2, dtype=float)
    if not chk.is_valid(q2):
        return False
    total = chk.motion_bound(q1, q2, metric)
    if total == 0.0:
        return True

    def at(t: float) -> np.ndarray:
        return np.asarray(chk.spec.interpolate(q1, q2, t, metric), dtype=float)

    stack = [(0.0, 1.0, clearance_lower_bound(chk, q1), clearance_lower_bound(chk, q2))]
    while stack:
        ta, tb, ca, cb = stack.pop()
        bound = total * (tb - ta)
        if bound < ca + cb:
            continue
        if bound < floor:
            return False
        tm = 0.5 * (ta + tb)
        qm = at(tm)
        if not chk.is_valid(qm):
            return False
        cm = clearance_lower_bound(chk, qm)
        stack.append((ta, tm, ca, cm))
        stack.append((tm, tb, cm, cb))
    return True


def clearance_lower_bound(chk, q: np.ndarray, margin: float = 1e-3) -> float:
    """A lower bound on the clearance of a valid state (self gaps count half).

    Per pair: the sphere-cover bound; where it is below ``margin``, FCL's
    exact distance for that pair only.
    """
    if not chk.shapes:
        return math.inf
    if chk._fast is None:
        return fcl_clearance(chk, q)
    _, wb, pb = chk._fast.clearance_bound(q[None])
    wb, pb = wb[0], pb[0]
    near_w = np.argwhere(wb < margin)
    near_p = np.nonzero(pb < margin)[0]
    best = min(
        float(wb.min()) if wb.size else math.inf, float(pb.min()) / 2 if pb.size else math.inf
    )
    if not len(near_w) and not len(near_p):
        return best
    fcl = chk._fcl
    poses = chk.shape_poses(q[None])[0]
    req = fcl.DistanceRequest()
    wb = wb.copy()
    pb = pb.copy()
    placed = set()
    for g, m in near_w.tolist():
        if g not in placed:
            chk.objects[g].setTransform(fcl_transform(poses[g]))
            placed.add(g)
        d = distance_row(chk, g, m, req)
        wb[g, m] = max(d, 0.0)
    for k in near_p.tolist():
        a, b = chk._pair_shapes[k]
        for g in (a, b):
            if g not in placed:
                chk.objects[g].setTransform(fcl_transform(poses[g]))
                placed.add(g)
        d = float(fcl.distance(chk.objects[a], chk.objects[b], req, fcl.DistanceResult()))
        pb[k] = max(d, 0.0)
    return max(
        0.0,
        min(
            float(wb.min()) if wb.size else math.inf,
            float(pb.min()) / 2 if pb.size else math.inf,
        ),
    )


def fcl_clearance(chk, q: np.ndarray) -> float:
    """Exact clearance by FCL distances: obstacles, and checked link pairs halved."""
    fcl = chk._fcl
    poses = chk.shape_poses(q[None])[0]
    for g, obj in enumerate(chk.objects):
        obj.setTransform(fcl_transform(poses[g]))
    best = math.inf
    req = fcl.DistanceRequest()
    for g in range(len(chk.objects)):
        for m in range(len(chk.world)):
            if not chk._world_skip[g, m]:
                best = min(best, distance_row(chk, g, m, req))
    for a, b in chk._pair_shapes.tolist():
        d = float(fcl.distance(chk.objects[a], chk.objects[b], req, fcl.DistanceResult()))
        best = min(best, d / 2)
    return max(best, 0.0)
