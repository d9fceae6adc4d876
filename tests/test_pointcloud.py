"""Point clouds and octomaps as obstacles: verdicts against FCL references near contact.

The references are built here from the raw data, without the checker's grid or
narrow phase: a cloud is FCL's broad phase over one ``fcl.Sphere`` per point, an
octomap is ``fcl.OcTree`` read from the map's binary stream. States are kept
near contact (the reference distance from the robot to the point centres within
0 to 2 radii), where the compiled proofs have the least room.
"""

from __future__ import annotations

import itertools

import fcl
import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl._octomap_format import binary_from_leaves, keys_from_points, leaves_from_binary
from cspace_ompl.collision import (
    Obstacle,
    OctoMap,
    PointCloud,
    RobotChecker,
    World,
    self_filter,
    surface_points,
)
from cspace_ompl.collision._shapes import fcl_transform

R = 0.01


@pytest.fixture(scope="module")
def arm():
    return co.load_robot("robots/arm7_mesh.urdf")


def _table():
    """A table top and a crate in front of the arm (the perf scenes' kind of world)."""
    top, crate = np.eye(4), np.eye(4)
    top[:3, 3] = (0.6, 0.0, 0.23)
    crate[:3, 3] = (0.5, 0.0, 0.35)
    return [
        Obstacle("top", "box", (0.5, 1.0, 0.04), top),
        Obstacle("crate", "box", (0.12, 0.2, 0.2), crate),
    ]


class _Reference:
    """FCL's verdict on robot shapes against a set of FCL objects, from scratch."""

    def __init__(self, model, objects):
        self.chk = RobotChecker(model, World([]), self_collision=False, mode="fcl")
        self.man = fcl.DynamicAABBTreeCollisionManager()
        self.man.registerObjects(objects)
        self.man.setup()
        self.objects = objects

    def _placed(self, q):
        poses = self.chk.shape_poses(np.atleast_2d(q))[0]
        for g, o in enumerate(self.chk.objects):
            o.setTransform(fcl_transform(poses[g]))
        return self.chk.objects

    def valid(self, q) -> bool:
        for o in self._placed(q):
            cd = fcl.CollisionData(fcl.CollisionRequest(), fcl.CollisionResult())
            self.man.collide(o, cd, fcl.defaultCollisionCallback)
            if cd.result.is_collision:
                return False
        return True


def _near_contact(chk, ref, thin, thick, rng, n):
    """n random states near contact, half free and half not: free ones that collide
    with ``thick`` (the elements grown), colliding ones that are free of ``thin`` (the
    elements shrunk: a shallow penetration). Collision queries only (FCL's distance
    over thousands of spheres is slow)."""
    free, hit = [], []
    while len(free) < n // 2 or len(hit) < n - n // 2:
        for q in chk.spec.sample(rng, 200):
            if ref.valid(q):
                if len(free) < n // 2 and not thick.valid(q):
                    free.append(q)
            elif len(hit) < n - n // 2 and thin.valid(q):
                hit.append(q)
    out = np.array(free + hit)
    return out[rng.permutation(len(out))]


def _cloud_reference(model, cloud, pad=0.0, radius=None):
    geom = fcl.Sphere((cloud.radius if radius is None else radius) + pad)
    pts = cloud.world_points()
    return _Reference(model, [fcl.CollisionObject(geom, fcl.Transform(p)) for p in pts])


def test_cloud_against_fcl_spheres_near_contact(arm):
    rng = np.random.default_rng(3)
    pts = surface_points(_table(), 6000, rng)
    pose = np.eye(4)
    pose[:3, 3] = (0.02, -0.03, 0.01)  # a sensor pose: points are given in its frame
    cloud = PointCloud("scan", pts - pose[:3, 3], R, pose)
    chk = RobotChecker(arm, World([cloud]), self_collision=False)
    ref = _cloud_reference(arm, cloud)
    # the robot's surface within 0-2 radii of a point centre: free but within R of the
    # spheres, or touching them while clear of the centres (sphere radius 1 mm)
    thin = _cloud_reference(arm, cloud, radius=0.001)
    thick = _cloud_reference(arm, cloud, radius=2 * R)
    Q = _near_contact(chk, ref, thin, thick, rng, 150)
    want = np.array([ref.valid(q) for q in Q])
    assert want.sum() == 75
    assert np.array_equal(chk.is_valid_batch(Q), want)
    assert np.array_equal(np.array([chk.is_valid(q) for q in Q]), want)
    # edges between near-contact states: the checked states are the reference's
    for a, b in itertools.pairwise(Q[:41]):
        states = chk.motion_states(a, b)
        assert chk.check_motion(a, b) == all(ref.valid(s) for s in states)


def test_cloud_short_edges_along_the_surface_against_fcl(arm):
    """The planner's and the shortener's kind of edge: short moves from free states
    within a radius of the spheres, where the edge check skips states on the cloud's
    gap bounds (refined through the surface cover) -- every verdict is the
    reference's on every checked state, at the planner's and at the dense
    resolution."""
    rng = np.random.default_rng(11)
    cloud = PointCloud("scan", surface_points(_table(), 6000, rng), R)
    chk = RobotChecker(arm, World([cloud]), self_collision=False)
    ref = _cloud_reference(arm, cloud)
    thin = _cloud_reference(arm, cloud, radius=0.001)
    thick = _cloud_reference(arm, cloud, radius=2 * R)
    Q = _near_contact(chk, ref, thin, thick, rng, 80)
    starts = [q for q in Q if ref.valid(q)]
    lo, hi = (np.asarray(v, dtype=float) for v in chk.spec.coordinate_bounds())
    n_free = n_hit = 0
    for a in starts:
        for _ in range(3):
            b = np.clip(a + rng.normal(size=a.shape) * 0.06, lo, hi)
            ok = all(ref.valid(s) for s in chk.motion_states(a, b))
            assert chk.check_motion(a, b) == ok
            n_free += ok
            n_hit += not ok
    for a in starts[:12]:
        b = np.clip(a + rng.normal(size=a.shape) * 0.04, lo, hi)
        n = max(
            int(np.ceil(np.max(np.abs(b - a)) / 0.005)),
            int(np.ceil(chk.motion_bound(a, b) / chk.resolution)),
        )
        states = a + (b - a) * (np.arange(1, n + 1) / n)[:, None]
        assert chk.check_motion_dense(a, b) == all(ref.valid(s) for s in states)
    assert n_free > 10 and n_hit > 10  # both verdicts are exercised


def test_cloud_clearance_bound_is_a_lower_bound(arm):
    """The cloud's gap bound (the surface cover's gap-only pass: pruned by the best
    so far) never exceeds FCL's distance from a link to the nearest sphere."""
    rng = np.random.default_rng(12)
    cloud = PointCloud("scan", surface_points(_table(), 4000, rng), R)
    chk = RobotChecker(arm, World([cloud]), self_collision=False)
    pts = cloud.world_points()
    Q = chk.spec.sample(rng, 40)
    _, wb, _ = chk._fast.clearance_bound(Q)
    fcl_chk = RobotChecker(arm, World([]), self_collision=False, mode="fcl")
    checked = 0
    for s, q in enumerate(Q):
        poses = fcl_chk.shape_poses(q[None])[0]
        for g, o in enumerate(fcl_chk.objects):
            o.setTransform(fcl_transform(poses[g]))
            bound = wb[s, g, 0]
            if not np.isfinite(bound) or bound > 0.05:
                continue
            near = pts[np.linalg.norm(pts - poses[g][:3, 3], axis=1) < 0.6]
            best = np.inf
            for p in near:
                res = fcl.DistanceResult()
                d = fcl.distance(o, fcl.CollisionObject(fcl.Sphere(R), fcl.Transform(p)),
                                 fcl.DistanceRequest(), res)  # fmt: skip
                best = min(best, d)
            assert bound <= max(best, 0.0) + 1e-6, (s, g, bound, best)
            checked += 1
    assert checked >= 20


def test_octomap_against_fcl_octree_near_contact(arm):
    rng = np.random.default_rng(4)
    res = 0.02
    pts = surface_points(_table(), 20000, rng)
    keys = np.unique(keys_from_points(pts, res), axis=0)
    data = leaves_from_binary(binary_from_leaves(keys), res)
    origin = np.eye(4)
    origin[:3, 3] = (0.01, 0.0, -0.005)
    m = OctoMap("map", data, origin)
    chk = RobotChecker(arm, World([m]), self_collision=False)
    tree = fcl.OcTree(res, np.frombuffer(data.binary, np.int8).tolist())
    ref = _Reference(arm, [fcl.CollisionObject(tree, fcl_transform(origin))])
    centres = _Reference(
        arm, [fcl.CollisionObject(fcl.Sphere(0.001), fcl.Transform(p)) for p in m.world_points()]
    )
    half = res / 2  # the cells' half edge: a ball of radius res * 1.5 reaches past them
    thick = _Reference(
        arm, [fcl.CollisionObject(fcl.Sphere(3 * half), fcl.Transform(p)) for p in m.world_points()]
    )
    Q = _near_contact(chk, ref, centres, thick, rng, 120)
    want = np.array([ref.valid(q) for q in Q])
    assert want.sum() == 60
    assert np.array_equal(chk.is_valid_batch(Q), want)
    for a, b in itertools.pairwise(Q[:31]):
        assert chk.check_motion(a, b) == all(ref.valid(s) for s in chk.motion_states(a, b))


def test_cloud_edits_follow(arm):
    """Moving, padding and removing a cloud row: verdicts equal a checker built anew."""
    rng = np.random.default_rng(5)
    cloud = PointCloud("scan", surface_points(_table(), 3000, rng), R)
    world = World([cloud])
    chk = RobotChecker(arm, world, self_collision=False)
    Q = chk.spec.sample(rng, 300)
    before = chk.is_valid_batch(Q)
    shift = np.eye(4)
    shift[:3, 3] = (0.0, 0.15, 0.05)
    world.move("scan", shift)
    world.set_padding("scan", 0.01)
    fresh = RobotChecker(arm, world.copy(), self_collision=False)
    after = chk.is_valid_batch(Q)
    assert np.array_equal(after, fresh.is_valid_batch(Q))
    ref = _cloud_reference(arm, world.obstacle("scan"), pad=0.01)
    assert np.array_equal(after[:60], [ref.valid(q) for q in Q[:60]])
    assert not np.array_equal(before, after)
    world.remove("scan")
    assert chk.is_valid_batch(Q).all()
    world.add(cloud)
    assert np.array_equal(chk.is_valid_batch(Q), before)


def test_self_filter_removes_the_robot_points_only(arm):
    rng = np.random.default_rng(6)
    chk = RobotChecker(arm, World([]), self_collision=False)
    q = chk.spec.sample(rng, 1)[0]
    poses = chk.shape_poses(q[None])[0]
    on_robot = []
    for shape, T in zip(chk.shapes, poses):
        v, f = shape.vertices, shape.faces
        if v is None:
            continue
        ob = Obstacle("link", "mesh", (1, 1, 1), T, vertices=v, faces=f)
        on_robot.append(surface_points([ob], 100, rng))
    on_robot = np.concatenate(on_robot)
    far = rng.uniform(-2, 2, (2000, 3))
    keep = np.array([_clear_of_robot(chk, q, p, 0.05) for p in far])
    cloud = PointCloud("scan", np.concatenate([on_robot, far[keep]]), R)
    out, dropped = self_filter(cloud, chk, q, margin=0.02)
    assert dropped == len(on_robot) == out.dropped
    np.testing.assert_array_equal(out.points, far[keep])


def _clear_of_robot(chk, q, p, margin):
    ref = _Reference(chk.model, [fcl.CollisionObject(fcl.Sphere(margin), fcl.Transform(p))])
    return ref.valid(q)


def test_empty_cloud_is_valid_everywhere(arm):
    with pytest.warns(UserWarning, match="empty"):
        cloud = PointCloud("nothing", np.zeros((0, 3)))
    chk = RobotChecker(arm, World([cloud]), self_collision=False)
    Q = chk.spec.sample(np.random.default_rng(1), 50)
    assert chk.is_valid_batch(Q).all()
