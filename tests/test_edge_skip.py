"""The clearance-skipping edge check: sound motion bounds, FCL's verdicts, fewer states.

``check_motion`` (fast mode) evaluates only some of an edge's states: a free
state's pair gaps, divided by each shape's (or pair's) motion per step, prove
its neighbours free. These tests check the two facts that argument rests on --
no point of a shape moves more per step than its bound, no pair gap shrinks
faster than its bound -- by measuring real displacements, and then that the
verdicts equal a state-by-state FCL check on robots with an SE(2) base, mimic
joints and meshes.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.collision._kernels import _per_step
from cspace_ompl.robot import load_robot
from cspace_ompl.scene import ModelCache, load_scene

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
PERF = ROOT / "tests" / "data" / "perf"
CACHE = ModelCache()


def pose(x, y, z=0.0):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def checkers():
    """An arm with meshes and mimic fingers in its group, a mobile manipulator (SE(2)
    base), and a planar 3R arm."""
    arm = load_robot(ROBOTS / "arm7_mesh.urdf", package_roots=[ROBOTS])
    world = World(
        [
            Obstacle("shelf", "box", (0.3, 0.6, 0.02), pose(0.55, 0.0, 0.3)),
            Obstacle("post", "cylinder", (0.03, 0.8), pose(0.45, 0.3, 0.4)),
        ]
    )
    joints = [f"joint{i}" for i in range(1, 8)] + ["finger_joint1"]
    out = [RobotChecker(arm, world, joints=joints, srdf=ROBOTS / "arm7_mesh.srdf")]
    mm = load_robot(ROBOTS / "mobile_manipulator.urdf", workspace=[[-2, -2, 0], [2, 2, 1.5]])
    out.append(
        RobotChecker(
            mm,
            World(
                [
                    Obstacle("b", "box", (0.6, 0.6, 1.0), pose(0.9, 0.0, 0.5)),
                    Obstacle("s", "sphere", (0.3,), pose(-0.8, 0.6, 0.4)),
                ]
            ),
        )
    )
    p3 = load_robot(ROBOTS / "planar_3r.urdf")
    out.append(RobotChecker(p3, World([Obstacle("c", "cylinder", (0.2, 1.0), pose(1.2, 0.4))])))
    return out


@pytest.fixture(scope="module", params=range(3), ids=["arm7_mesh", "mobile_manip", "planar_3r"])
def chk(request):
    return checkers()[request.param]


def surface_points(chk, g, rng, k=24):
    """Points of robot shape g in its link frame: mesh vertices, or points of the
    bounding sphere's surface (which hold the primitive's extreme points too)."""
    s = chk.shapes[g]
    if s.kind == "mesh":
        v = np.asarray(s.vertices)
        pts = v[rng.choice(len(v), size=min(k, len(v)), replace=False)]
    else:
        d = rng.normal(size=(k, 3))
        pts = s.center + s.radius * d / np.linalg.norm(d, axis=1, keepdims=True)
    return (s.local[:3, :3] @ pts.T).T + s.local[:3, 3]


def world_points(chk, Q, local_pts):
    """World positions (N, G, k, 3) of each shape's points at the states Q."""
    links = chk.kin.link_poses(chk.group.full_from_group(Q))[:, chk._link_idx]
    return np.stack(
        [
            np.einsum("nij,kj->nki", links[:, g, :3, :3], local_pts[g]) + links[:, g, None, :3, 3]
            for g in range(len(local_pts))
        ],
        axis=1,
    )


def test_per_shape_and_per_pair_bounds_hold(chk):
    """Between consecutive states of an edge, every sampled point of a shape moves at
    most its shape's per-step bound, and every point-to-point distance across a
    checked self pair changes at most the pair's bound."""
    rng = np.random.default_rng(11)
    fast = chk._fast
    local = [surface_points(chk, g, rng) for g in range(len(chk.shapes))]
    worst_shape = worst_pair = 0.0
    for _ in range(40):
        a, b = chk.spec.sample(rng, 2)
        n = max(1, math.ceil(chk.motion_bound(a, b) / chk.resolution - 1e-9))
        states = chk.spec.interpolate(a, b, np.arange(n + 1) / n).reshape(n + 1, -1)
        d = states[1] - states[0]
        d[chk.spec.wrapped_mask] = (d[chk.spec.wrapped_mask] + np.pi) % (2 * np.pi) - np.pi
        dg = np.empty(fast.G)
        dp = np.empty(fast.P)
        _per_step(d * n, fast.rg, fast.pair_with, n, dg)
        _per_step(d * n, fast.rp, fast.pair_with, n, dp)
        k = rng.choice(n, size=min(n, 12), replace=False)  # steps k -> k + 1
        W0, W1 = world_points(chk, states[k], local), world_points(chk, states[k + 1], local)
        step = np.linalg.norm(W1 - W0, axis=-1).max(axis=(0, 2))  # per shape
        worst_shape = max(worst_shape, float(np.max(step / np.maximum(dg, 1e-300))))
        assert np.all(step <= dg * (1 + 1e-9) + 1e-12)
        for p, (ga, gb) in enumerate(fast.pairs.tolist()):
            d0 = np.linalg.norm(W0[:, ga, :, None] - W0[:, gb, None, :], axis=-1)
            d1 = np.linalg.norm(W1[:, ga, :, None] - W1[:, gb, None, :], axis=-1)
            change = np.abs(d1 - d0).max()
            assert change <= dp[p] * (1 + 1e-9) + 1e-12, (p, change, dp[p])
            if dp[p] > 0:
                worst_pair = max(worst_pair, change / dp[p])
    # the bounds are not vacuous: real motion reaches a good part of them
    assert 0.5 < worst_shape <= 1.0
    if fast.P:
        assert 0.5 < worst_pair <= 1.0


def test_skipping_edges_equal_state_by_state_fcl(chk):
    """Random edges, short and long: the same verdicts as FCL at every state."""
    rng = np.random.default_rng(5)
    ref = RobotChecker(chk.model, chk.world, joints=chk.group, acm=list(chk.allowed), mode="fcl")
    ref._pair_shapes = chk._pair_shapes  # the same checked self pairs
    bad = invalid = edges = 0
    while edges < 150:
        a = chk.spec.sample(rng)
        if not chk.is_valid(a):
            continue
        b = chk.spec.sample(rng) if edges % 2 else a + rng.normal(0, 0.3, chk.spec.n_coords)
        b = np.clip(b, chk._lo, chk._hi)
        states = chk.motion_states(a, b)
        truth = bool(ref._in_bounds(states).all() and ref._decide(states, True).all())
        bad += int(chk.check_motion(a, b) != truth)
        invalid += int(not truth)
        edges += 1
    assert 10 < invalid < 140
    assert bad == 0


def test_free_edges_evaluate_few_of_their_states():
    """On the table scene, valid edges are decided from a fraction of their states."""
    sc = load_scene(PERF / "table_objects_1.yaml", cache=CACHE)
    chk = sc.checker
    rng = np.random.default_rng(3)
    chk.reset_counters()
    valid = 0
    while valid < 40:
        a, b = chk.spec.sample(rng, 2)
        b = a + (b - a) * 0.5
        if chk.is_valid(a) and chk.check_motion(a, b):
            valid += 1
    checked, evaluated = chk.state_checks, chk.state_evals
    assert evaluated < 0.35 * checked, (evaluated, checked)
