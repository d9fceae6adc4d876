"""Checks on a tracked path, each giving the index where the path must be cut.

* :func:`first_colliding_edge` -- collisions, at the states
  :func:`~cspace_ompl.scene.validate_path` re-checks (``n = max(⌈max_i |Δq_i| /
  joint_step⌉, ⌈motion bound / resolution⌉)`` states ``k/n`` per edge, the same as
  :meth:`RobotChecker.check_motion_dense`), all edges in one batch;
* :func:`relative_jump` -- MoveIt 2's ``jump_threshold``: a step longer than the
  factor times the mean step (``RobotState::distance``: the sum of joint distances,
  here the true metric :meth:`Spec.distance`);
* :func:`absolute_jump` -- MoveIt 2's ``revolute_jump_threshold`` and
  ``prismatic_jump_threshold``: a revolute (or continuous) joint turning more than
  the first, or a prismatic joint sliding more than the second, in one step. Joint
  distances are the true metric's, so a continuous joint crossing ±π moves by its
  short arc, never by 2π. Planar and floating joints are not checked (as in MoveIt).
"""

from __future__ import annotations

import math

import numpy as np

from ..robot import JointType
from ..topology._circle import signed_arc

__all__ = ["absolute_jump", "first_colliding_edge", "joint_steps", "relative_jump"]


def joint_steps(spec, Q: np.ndarray) -> np.ndarray:
    """Per-coordinate change between consecutive rows of ``Q`` (N, d) → (N − 1, d),
    angles of wrapped coordinates by their signed shorter arc."""
    d = np.diff(Q, axis=0)
    mask = np.asarray(spec.wrapped_mask, dtype=bool)
    if mask.any() and len(Q) > 1:
        d[:, mask] = signed_arc(Q[:-1, mask], Q[1:, mask])
    return d


def first_colliding_edge(checker, Q: np.ndarray, joint_step: float = 0.005) -> int | None:
    """Index ``i`` of the first edge ``Q[i] → Q[i+1]`` with an invalid state (at the
    dense re-check's states), or None when every edge is free. ``Q[0]`` is assumed
    valid."""
    if len(Q) < 2:
        return None
    spec = checker.spec
    steps = np.abs(joint_steps(spec, Q))
    coord = np.max(steps, axis=1)
    scalar = all(c.n_coords == 1 for c in spec.components)  # joints of one coordinate
    if scalar:  # the motion bound Σ r_i |Δq_i| of every edge at once (arcs for angles)
        work = steps @ checker.motion_radii / checker.resolution
    else:
        work = [checker.motion_bound(Q[i], Q[i + 1]) / checker.resolution
                for i in range(len(Q) - 1)]  # fmt: skip
    counts = np.empty(len(Q) - 1, dtype=np.int64)
    for i in range(len(Q) - 1):
        counts[i] = max(1, math.ceil(max(coord[i] / joint_step, work[i])))
    owner = np.repeat(np.arange(len(counts)), counts)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    k = np.arange(int(counts.sum())) - np.repeat(starts, counts) + 1
    t = k / counts[owner]
    states = spec.interpolate(Q[owner], Q[owner + 1], t).reshape(len(t), -1)
    ok = checker.is_valid_batch(states)
    if ok.all():
        return None
    return int(owner[int(np.argmin(ok))])


def relative_jump(spec, Q: np.ndarray, factor: float) -> int | None:
    """Index ``i`` of the first step ``Q[i-1] → Q[i]`` longer than ``factor`` times the
    mean step (the path is cut before ``Q[i]``), or None. ``factor <= 0`` disables."""
    if factor <= 0 or len(Q) < 2:
        return None
    dist = np.atleast_1d(spec.distance(Q[:-1], Q[1:]))
    thr = factor * float(np.mean(dist))
    over = np.nonzero(dist > thr)[0]
    return int(over[0]) + 1 if over.size else None


def _joint_kinds(spec, model) -> np.ndarray:
    """Per column: 1 revolute or continuous, 2 prismatic, 0 not checked (the
    coordinates of planar and floating bases)."""
    out = np.zeros(spec.n_coords, dtype=np.int64)
    for comp, sl in zip(spec.components, spec.slices):
        if comp.n_coords == 1:
            joint = model.joint_by_name.get(comp.name)
            out[sl] = 2 if joint is not None and joint.type == JointType.PRISMATIC else 1
    return out


def absolute_jump(spec, model, Q: np.ndarray, revolute: float, prismatic: float) -> int | None:
    """Index ``i`` of the first step ``Q[i-1] → Q[i]`` where a revolute joint turns more
    than ``revolute`` rad or a prismatic joint slides more than ``prismatic`` m (0
    disables either), or None."""
    if (revolute <= 0 and prismatic <= 0) or len(Q) < 2:
        return None
    kinds = _joint_kinds(spec, model)
    d = np.abs(joint_steps(spec, Q))
    over = np.zeros(len(d), dtype=bool)
    if revolute > 0:
        over |= np.any(d[:, kinds == 1] > revolute, axis=1)
    if prismatic > 0:
        over |= np.any(d[:, kinds == 2] > prismatic, axis=1)
    hits = np.nonzero(over)[0]
    return int(hits[0]) + 1 if hits.size else None
