"""Reach analysis: how far robot points move per unit of each group coordinate.

One walk up the kinematic tree, from every robot point -- each collision
shape's bounding sphere and each link's frame origin -- records, per joint
above the point, a bound on the distance from the joint's child frame to the
point: the point's own offset, plus every joint offset on the way up (and the
stroke of a prismatic joint, infinite for planar and floating ones). From those
chains:

* :func:`motion_radii` -- per group coordinate, ``r_i`` of the edge bound
  ``Σ r_i |Δq_i|``: the largest chain value of the joint over all points (its
  reach), with ``|multiplier|`` times the reach of the joints that mimic it,
  laid out by the component (:meth:`Component.motion_weights
  <cspace_ompl.spaces.Component.motion_weights>`);
* :func:`shape_motion_radii` -- the same bound per robot shape, and per checked
  self pair (a joint that moves both shapes of a pair moves them rigidly
  together and counts 0).

The chain sums are formed as ``(offset + stroke) + below``, the order of the
former recursive reach, so the radii are the same to the bit.
"""

from __future__ import annotations

import math

import numpy as np

from ..robot import JointType

__all__ = ["chain_of", "motion_radii", "point_chains", "shape_motion_radii", "shape_offset"]


def _stroke(j, travel: dict[str, tuple[float, float]]) -> float:
    """How far a joint's child frame can slide from its origin (m): ``max |q|`` over its travel."""
    if j.type == JointType.PRISMATIC:
        lo, hi = travel.get(j.name, (j.lower, j.upper))
        if lo is None or hi is None:  # no limit and no bounds: no finite bound
            return math.inf
        return max(abs(lo), abs(hi))
    if j.type in JointType.BASE:
        return math.inf  # an unbounded joint below: no finite bound
    return 0.0


def _travel(model) -> dict[str, tuple[float, float]]:
    """``(lower, upper)`` of every one-coordinate joint, as the configuration space bounds it.

    A prismatic joint without URDF limits (or with ``lower > upper``, which URDF
    reads as none) gets its travel from ``bounds=`` or the workspace; the URDF's
    ``lower`` and ``upper`` are then None, the space's bounds are the truth. A
    mimic joint travels ``multiplier · leader + offset``.
    """
    out = {}
    for comp in model.spec.components:
        lo, hi = comp.coordinate_bounds()
        if comp.n_coords == 1:
            out[comp.name] = (float(lo[0]), float(hi[0]))
    for name in model.mimic_joints:
        leader, mult, off = model.mimic_resolution(name)
        if leader in out:
            a, b = (mult * v + off for v in out[leader])
            out[name] = (min(a, b), max(a, b))
    return out


def _steps(model) -> tuple[dict, dict]:
    parent_joint = {j.child: j for j in model.joints}
    travel = _travel(model)
    step = {
        j.name: float(np.linalg.norm(j.origin[:3, 3])) + _stroke(j, travel) for j in model.joints
    }
    return parent_joint, step


def chain_of(model, link: str, d: float, steps=None) -> dict[str, float]:
    """The chain of a point ``d`` metres from ``link``'s frame: per joint above it, a
    bound on the distance from that joint's child frame to the point."""
    parent_joint, step = steps if steps is not None else _steps(model)
    out: dict[str, float] = {}
    while link in parent_joint:
        j = parent_joint[link]
        out[j.name] = d
        d = step[j.name] + d
        link = j.parent
    return out


def shape_offset(shape) -> float:
    """How far any point of ``shape`` lies from its link's frame origin (at most)."""
    return float(np.linalg.norm(shape.local[:3, :3] @ shape.center + shape.local[:3, 3])) + (
        shape.radius
    )


def point_chains(checker) -> tuple[list[dict[str, float]], dict[str, float]]:
    """``(per-shape chains, per-joint reach)`` from one walk up from every point.

    A chain maps each joint above a point to the bound on the distance from
    that joint's child frame to the point. A joint's reach is the largest
    value of its chains (0 when nothing lies below it).
    """
    model, kin = checker.model, checker.kin
    steps = _steps(model)
    shape_chains = []
    for g, li in enumerate(checker.shape_link):
        d = shape_offset(checker.shapes[g])
        shape_chains.append(chain_of(model, kin.link_names[li], d, steps))
    reach = {j.name: 0.0 for j in model.joints}
    for c in shape_chains + [chain_of(model, link, 0.0, steps) for link in kin.link_names]:
        for name, d in c.items():
            if d > reach[name]:
                reach[name] = d
    return shape_chains, reach


def _driven(model, name: str) -> list[tuple[str, float]]:
    """The joint ``name`` and the joints that mimic it, with ``|multiplier|`` (1 for itself)."""
    out = [(name, 1.0)]
    for m in model.mimic_joints:
        leader, mult, _ = model.mimic_resolution(m)
        if leader == name:
            out.append((m, abs(mult)))
    return out


def motion_radii(checker, reach: dict[str, float]) -> np.ndarray:
    """Per group coordinate, the bound on robot-point motion per unit of it, (d,).

    Rotational coordinates: the joint's reach (plus the mimics' reach times
    their multipliers; a prismatic mimic counts 1). Translational coordinates
    move points by exactly their own change: 1. Quaternion coordinates get 0:
    the rotation angle carries the bound (see ``Spec.reach_bound``).
    """
    model, spec = checker.model, checker.spec
    radii = np.zeros(spec.n_coords)
    for comp, sl in zip(spec.components, spec.slices):
        j = model.joint_by_name[comp.name]
        r = reach[j.name]
        for m, mult in _driven(model, j.name)[1:]:
            mj = model.joint_by_name[m]
            r += mult * (reach[m] if mj.type != JointType.PRISMATIC else 1.0)
        radii[sl] = comp.motion_weights(r, j.type == JointType.PRISMATIC)
    return radii


def shape_motion_radii(checker, shape_chains, pairs=None) -> tuple[np.ndarray, np.ndarray]:
    """The motion bound per robot shape ``Rg`` (G, d), and per checked self pair ``Rp`` (P, d).

    ``Rg[g, i]`` bounds how far any point of shape g moves per unit of group
    coordinate i; ``Rp[p, i]`` how fast the gap of self pair p can shrink.
    Joints driven through mimics add ``|multiplier|`` times theirs. ``pairs``
    (default: the checker's self pairs) are shape index pairs into ``shape_chains``.
    """
    model, spec = checker.model, checker.spec
    pairs = checker._pair_shapes.tolist() if pairs is None else [tuple(p) for p in pairs]
    G, P = len(shape_chains), len(pairs)
    Rg = np.zeros((G, spec.n_coords))
    Rp = np.zeros((P, spec.n_coords))
    for comp, sl in zip(spec.components, spec.slices):
        for jname, mult in _driven(model, comp.name):
            linear = model.joint_by_name[jname].type == JointType.PRISMATIC
            w = [
                comp.motion_weights(c[jname], linear) if jname in c else None for c in shape_chains
            ]
            for g in range(G):
                if w[g] is not None:
                    Rg[g, sl] += mult * w[g]
            for p, (a, b) in enumerate(pairs):
                if (w[a] is None) != (w[b] is None):
                    Rp[p, sl] += mult * (w[a] if w[a] is not None else w[b])
    return Rg, Rp
