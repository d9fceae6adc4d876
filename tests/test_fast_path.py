"""The compiled fast path gives FCL's verdicts exactly, and its bounds are sound."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cspace_ompl.collision import RobotChecker
from cspace_ompl.collision._spheres import inner_spheres, outer_spheres, surface_probes
from cspace_ompl.robot import Kinematics
from cspace_ompl.scene import ModelCache, load_scene

PERF = Path(__file__).parent / "data" / "perf"
CACHE = ModelCache()


@pytest.fixture(scope="module")
def scenes():
    names = ["bookshelf_thin_1", "cage_1", "table_objects_1", "under_table_2"]
    return [load_scene(PERF / f"{n}.yaml", cache=CACHE) for n in names]


def reference(checker, mode="fcl"):
    return RobotChecker(
        checker.model,
        checker.world,
        joints=checker.group,
        srdf=None,
        acm=list(checker.allowed),
        mode=mode,
    )


def test_state_verdicts_equal_fcl_everywhere(scenes):
    """5,000 random states over four perf scenes: identical verdicts, FCL on every pair."""
    rng = np.random.default_rng(2024)
    disagreements = total = 0
    hit = free = 0
    for sc in scenes:
        ref = reference(sc.checker)
        Q = sc.checker.spec.sample(rng, 1250)
        fast = sc.checker.is_valid_batch(Q)
        exact = ref.is_valid_batch(Q)
        disagreements += int(np.sum(fast != exact))
        total += len(Q)
        hit += int(np.sum(~exact))
        free += int(np.sum(exact))
    assert total == 5000
    assert hit > 500 and free > 500  # both verdicts are well represented
    assert disagreements == 0


def test_edge_verdicts_equal_fcl_at_the_same_states(scenes):
    """500 random edges: identical verdicts at the same states. The reference here
    is the numpy-mode checker (a bounding-sphere prefilter written separately in
    numpy, then FCL for every remaining pair), which the test above ties to FCL."""
    rng = np.random.default_rng(7)
    disagreements = edges = invalid = 0
    for sc in scenes:
        chk = sc.checker
        ref = reference(chk, mode="numpy")
        while edges < 125 * (scenes.index(sc) + 1):
            a = chk.spec.sample(rng)
            if not chk.is_valid(a):
                continue
            b = np.clip(a + rng.normal(0, 0.4, chk.spec.n_coords), chk._lo, chk._hi)
            states = chk.motion_states(a, b)
            truth = bool(ref._in_bounds(states).all() and ref._decide(states, True).all())
            disagreements += int(chk.check_motion(a, b) != truth)
            invalid += int(not truth)
            edges += 1
    assert edges == 500 and 50 < invalid < 450
    assert disagreements == 0


def test_single_state_path_equals_batch(scenes):
    chk = scenes[1].checker
    Q = chk.spec.sample(np.random.default_rng(3), 300)
    np.testing.assert_array_equal([chk.is_valid(q) for q in Q], chk.is_valid_batch(Q))


def test_compiled_fk_equals_numpy_fk(scenes):
    chk = scenes[0].checker
    Q = chk.spec.sample(np.random.default_rng(5), 50)
    count, _, _, _, poses = chk._fast.classify(Q)
    assert count == 50
    expected = chk.shape_poses(Q).reshape(50, -1, 16)
    np.testing.assert_allclose(poses[:50], expected, atol=1e-12)
    full = chk.group.full_from_group(Q)
    kin = Kinematics(chk.model)
    np.testing.assert_allclose(
        kin.link_poses(full)[:, kin.link_index["hand"]], chk.kin.link_pose(full, "hand"), atol=1e-12
    )


def inside_box(p, h):
    return np.all(np.abs(p) <= h + 1e-12, axis=-1)


@pytest.mark.parametrize(
    ("kind", "size"),
    [
        ("sphere", (0.3,)),
        ("box", (0.1, 0.4, 0.9)),
        ("cylinder", (0.05, 0.8)),
        ("capsule", (0.07, 0.5)),
        ("box", (1.0, 1.0, 1.0)),
    ],
)
def test_sphere_covers_are_sound(kind, size):
    """Every point of the shape is in some outer sphere; inner spheres lie inside it."""
    rng = np.random.default_rng(0)
    if kind == "sphere":
        half = (size[0],) * 3
    elif kind == "box":
        half = tuple(x / 2 for x in size)
    else:
        half = (size[0], size[0], size[1] / 2 + (size[0] if kind == "capsule" else 0.0))
    pts = rng.uniform(-1.05, 1.05, (40000, 3)) * np.asarray(half)
    if kind == "sphere":
        inside = np.linalg.norm(pts, axis=1) <= size[0]
    elif kind == "box":
        inside = inside_box(pts, np.asarray(size) / 2)
    elif kind == "cylinder":
        inside = (np.hypot(pts[:, 0], pts[:, 1]) <= size[0]) & (np.abs(pts[:, 2]) <= size[1] / 2)
    else:
        zc = np.clip(pts[:, 2], -size[1] / 2, size[1] / 2)
        inside = np.linalg.norm(pts - np.stack([0 * zc, 0 * zc, zc], 1), axis=1) <= size[0]
    c, r = outer_spheres(kind, size)
    covered = np.any(np.linalg.norm(pts[:, None] - c[None], axis=2) <= r[None] + 1e-12, axis=1)
    assert inside.sum() > 10000
    assert np.all(covered[inside])
    ci, ri = inner_spheres(kind, size)
    in_inner = np.any(np.linalg.norm(pts[:, None] - ci[None], axis=2) <= ri[None], axis=1)
    assert in_inner.any() and not np.any(in_inner & ~inside)


def test_mesh_covers_hold_every_triangle(scenes):
    chk = scenes[0].checker
    meshes = [shape for shape in chk.shapes if shape.kind == "mesh"]
    assert len(meshes) >= 5  # 9 of the robot's 11 shapes (the others are primitives)
    for shape in meshes:
        c, r = outer_spheres("mesh", (), shape.vertices, shape.faces)
        tri = shape.vertices[shape.faces]
        w = np.random.default_rng(1).dirichlet([1, 1, 1], size=(len(tri), 4))
        pts = np.einsum("fkj,fjd->fkd", w, tri).reshape(-1, 3)
        d = np.linalg.norm(pts[:, None] - c[None], axis=2) - r[None]
        assert np.all(d.min(axis=1) <= 1e-12)
        probes = surface_probes(shape.vertices)
        assert np.all(
            np.min(np.linalg.norm(probes[:, None] - shape.vertices[None], axis=2), axis=1) == 0
        )


def test_clearance_bound_never_exceeds_fcl_distance(scenes):
    chk = scenes[2].checker
    Q = chk.spec.sample(np.random.default_rng(9), 400)
    Q = Q[chk.is_valid_batch(Q)][:60]
    lb, _, _ = chk._fast.clearance_bound(Q)
    for q, bound in zip(Q, lb):
        assert bound <= chk._fcl_clearance(q) * 2 + 1e-9  # FCL's is halved for self pairs
        assert chk._clearance_lb(q) <= chk._fcl_clearance(q) + 1e-9


def test_exact_motion_mode_is_certified(scenes):
    """The exact mode never accepts an edge a dense check rejects, and it does not
    refuse an edge the discrete check accepted unless the edge really collides
    or passes within its floor."""
    sc = scenes[2]
    chk = sc.checker
    exact = RobotChecker(
        chk.model, chk.world, joints=chk.group, acm=list(chk.allowed), motion="exact"
    )
    exact.self_pairs, exact._pair_shapes = chk.self_pairs, chk._pair_shapes
    exact._fast = chk._fast
    rng = np.random.default_rng(11)
    checked = accepted = refused_colliding = 0
    while checked < 40:
        a = chk.spec.sample(rng)
        if not chk.is_valid(a):
            continue
        step = 0.3 if checked % 2 else 3.0  # short edges are mostly free, long ones not
        b = np.clip(a + rng.normal(0, step, chk.spec.n_coords), chk._lo, chk._hi)
        if not chk.is_valid(b):
            continue
        checked += 1
        e_ok = exact.check_motion(a, b)
        dense_ok = chk.is_valid_batch(chk.spec.densify(np.stack([a, b]), 0.001)).all()
        if e_ok:
            assert dense_ok
            accepted += 1
        elif not dense_ok:
            refused_colliding += 1
        if chk.check_motion(a, b) and not e_ok:
            assert not dense_ok or exact._clearance_lb(a) < 1e-3
    # both verdicts were exercised (35 and 5 with this seed)
    assert accepted >= 20 and refused_colliding >= 2, (accepted, refused_colliding)
