"""The live planning scene: world edits, attach and detach at run time, edits during a query.

References are independent: a fresh ``World`` and ``RobotChecker`` built from scratch
with exact FCL checks (``mode="fcl"``) on the same obstacles (and, for attached
objects, a robot model derived with the object as a link), and ``validate_path``.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.collision import Obstacle, RobotChecker, World, WorldBusyError
from cspace_ompl.errors import InputError
from cspace_ompl.robot import AttachedObject, Geometry, Kinematics, derived_model, load_robot
from cspace_ompl.scene import validate_path

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
START = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.0])
GOAL = np.array([1.2, 0.5, 0.0, -1.5, 0.0, 1.8, 0.5, 0.0])
FINGERS = ("finger_left", "finger_right")
ACM = [("link0", "table")]  # the base stands on the table
KW = {"srdf": ROBOTS / "arm7_mesh.srdf", "acm": ACM}


def _box(name, xyz, size=(0.1, 0.1, 0.1)):
    T = np.eye(4)
    T[:3, 3] = xyz
    return Obstacle(name, "box", size, T)


@pytest.fixture(scope="module")
def arm():
    return load_robot(ROBOTS / "arm7_mesh.urdf")


def _random_obstacles(rng, n):
    kinds = ("box", "sphere", "cylinder", "capsule", "cone")
    out = []
    for i in range(n):
        kind = kinds[i % len(kinds)]
        T = np.eye(4)
        T[:3, 3] = rng.uniform([-0.9, -0.9, 0.0], [0.9, 0.9, 1.1])
        if np.linalg.norm(T[:2, 3]) < 0.3:  # keep the arm's base free
            T[:2, 3] += 0.4 * np.sign(T[:2, 3])
        q = rng.normal(size=4)
        T[:3, :3] = co.topology.matrix_from_quaternion(q / np.linalg.norm(q))
        size = {"box": 3, "sphere": 1}.get(kind, 2)
        out.append(Obstacle(f"o{i}", kind, tuple(rng.uniform(0.03, 0.12, size)), T))
    return out


def _states(chk, rng, n):
    lo, hi = chk.spec.coordinate_bounds()
    return rng.uniform(np.maximum(lo, -3.2), np.minimum(hi, 3.2), size=(n, chk.spec.n_coords))


def _reference(model, world, **kw):
    """A fresh world and checker from scratch, exact FCL on every pair."""
    fresh = World(list(world.obstacles), padding=world.padding)
    for name in world.names:
        if world.own_padding(name):
            fresh.set_padding(name, world.own_padding(name))
    return RobotChecker(model, fresh, mode="fcl", **kw)


def _agree(chk, ref, Q, edges=30):
    fast = np.array([chk.is_valid(q) for q in Q])
    assert 0.1 < fast.mean() < 0.9  # both verdicts are tested
    np.testing.assert_array_equal(chk.is_valid_batch(Q), fast)
    np.testing.assert_array_equal(fast, ref.is_valid_batch(Q))
    starts = np.flatnonzero(fast)[:edges]
    for k in starts.tolist():  # short edges (a tenth of a random chord): FCL checks each
        b = Q[k] + 0.1 * (Q[(k + 1) % len(Q)] - Q[k])
        assert chk.check_motion(Q[k], b) == ref.check_motion(Q[k], b), k
    return fast


def test_edits_agree_with_a_checker_built_from_scratch(arm):
    rng = np.random.default_rng(3)
    world = World(_random_obstacles(rng, 12))
    chk = RobotChecker(arm, world)
    Q = _states(chk, rng, 300)
    last = _agree(chk, _reference(arm, world), Q)
    fast, pairs, model = chk._fast, chk._pair_shapes, chk.model
    n = 12
    changed = 0
    for _step in range(8):  # moves, adds, removes, own paddings, mixed between checks
        for _ in range(4):
            op = rng.integers(4)
            name = world.names[int(rng.integers(len(world)))]
            if op == 0:
                T = world.obstacle(name).pose
                T[:3, 3] = _random_obstacles(rng, 1)[0].pose[:3, 3]
                world.move(name, T)
            elif op == 1:
                where = _random_obstacles(rng, 1)[0].pose
                world.add(Obstacle(f"n{n}", "sphere", (float(rng.uniform(0.03, 0.12)),), where))
                n += 1
            elif op == 2 and len(world) > 5:
                world.remove(name)
            else:
                world.set_padding(name, float(rng.uniform(0.0, 0.05)))
        now = _agree(chk, _reference(arm, world), Q, edges=5)
        changed += int(np.sum(now != last))
        last = now
    assert changed > 30  # the edits changed many verdicts
    assert chk.world_version == world.version
    # followed in place: the same robot model, fast path and self pairs (not re-sampled)
    assert chk._fast is fast and chk._pair_shapes is pairs and chk.model is model


def test_growing_past_the_free_rows_and_emptying(arm):
    rng = np.random.default_rng(5)
    world = World([_box("b0", (0.5, 0.0, 0.3))])
    chk = RobotChecker(arm, world)
    Q = _states(chk, rng, 150)
    for i in range(1, 60):  # far beyond the free rows
        world.add(_box(f"b{i}", _random_obstacles(rng, 1)[0].pose[:3, 3], (0.05, 0.05, 0.05)))
        if i % 20 == 0:
            _agree(chk, _reference(arm, world), Q, edges=5)
    for name in list(world.names):
        world.remove(name)
    assert len(world) == 0
    assert chk.is_valid_batch(Q).tolist() == _reference(arm, world).is_valid_batch(Q).tolist()


def test_move_a_box_onto_a_planned_path_and_away(arm):
    world = World([_box("table", (0.0, 0.0, -0.05), (2.0, 2.0, 0.1)), _box("box", (2.0, 2.0, 2.0))])
    chk = RobotChecker(arm, world, srdf=ROBOTS / "arm7_mesh.srdf", acm=ACM)
    res = co.plan(chk, START, GOAL, planner="RRTConnect", time=5.0, seed=1)
    assert res.solved
    assert res.extra["world_version"] == world.version
    rng = np.random.default_rng(0)
    Q = _states(chk, rng, 200)
    before = chk.is_valid_batch(Q)
    assert validate_path(chk, res.path).valid
    # the box onto the path: at the hand's position at a state of the path, where it
    # leaves the start and the goal free
    kin = Kinematics(arm)
    dense = np.concatenate([chk.motion_states(a, b) for a, b in zip(res.path[:-1], res.path[1:])])
    away = world.obstacle("box").pose
    for mid in dense[len(dense) // 4 : 3 * len(dense) // 4 : 5]:
        hand = kin.link_poses(chk._full(mid[None]))[0, kin.link_index["hand"]]
        world.move("box", _box("box", hand[:3, 3]).pose)
        if chk.is_valid(START) and chk.is_valid(GOAL):
            break
    else:
        pytest.fail("no state of the path leaves the start and goal free of the box")
    assert not validate_path(chk, res.path).valid
    assert not chk.is_valid(mid)
    again = co.plan(chk, START, GOAL, planner="RRTConnect", time=5.0, seed=2)
    assert again.solved and again.extra["world_version"] == world.version
    assert validate_path(chk, again.path).valid
    assert validate_path(_reference(arm, world, **KW), again.path).valid
    world.move("box", away)
    assert validate_path(chk, res.path).valid
    np.testing.assert_array_equal(chk.is_valid_batch(Q), before)


def test_attach_a_box_to_the_hand(arm):
    world = World([_box("table", (0.0, 0.0, -0.05), (3.0, 3.0, 0.1))])
    chk = RobotChecker(arm, world, srdf=ROBOTS / "arm7_mesh.srdf", acm=ACM)
    kin = Kinematics(arm)
    rng = np.random.default_rng(1)
    Q = _states(chk, rng, 600)
    free = chk.is_valid_batch(Q)
    in_hand = np.eye(4)
    in_hand[2, 3] = 0.16  # between the fingers and past them: a long part
    part = Obstacle("part", "box", (0.12, 0.12, 0.30), np.eye(4))
    chk.attach(part, "hand", pose_in_link=in_hand, touch_links=FINGERS)
    assert "part" in chk.attached and "part" not in world
    # the reference: the part as a link of a derived model, exact FCL checks
    geom = Geometry("box", (0.12, 0.12, 0.30), in_hand)
    ref_model = derived_model(arm, [AttachedObject("part", "hand", [geom], FINGERS)])
    ref = RobotChecker(ref_model, World(list(world.obstacles)), mode="fcl", **KW)
    held = _agree(chk, ref, Q)
    # a state where only the part hits the table (the arm alone is free)
    hits = np.flatnonzero(free & ~held)
    assert len(hits) > 0
    q_hit = Q[hits[0]]
    assert any("part" in r and "table" in r for r in chk.collisions(q_hit))
    # a state where the part touches the fingers (touch links) and the hand (its link):
    # not a collision; without touch links the same state is one
    q_touch = np.flatnonzero(free & held)
    assert len(q_touch) > 0
    strict = derived_model(arm, [AttachedObject("part", "hand", [geom], ())])
    strict_ref = RobotChecker(strict, World(list(world.obstacles)), mode="fcl", **KW)
    touching = strict_ref.collisions(Q[q_touch[0]])
    assert any("part" in r and "finger" in r for r in touching), touching
    assert chk.is_valid(Q[q_touch[0]]) and chk.collisions(Q[q_touch[0]]) == []
    # detach, dropped: the old verdicts come back
    assert chk.detach("part", back_to_world=False).name == "part"
    np.testing.assert_array_equal(chk.is_valid_batch(Q), free)
    # attach again from the world, at a grasp configuration, then put it back
    q0 = Q[q_touch[0]]
    T_hand = kin.link_poses(chk._full(q0[None]))[0, kin.link_index["hand"]]
    world.add(Obstacle("part", "box", (0.12, 0.12, 0.30), T_hand @ in_hand))
    assert not chk.is_valid(q0)  # in the world, the hand overlaps it
    np.testing.assert_allclose(chk.attach("part", "hand", q=q0, touch_links=FINGERS), in_hand,
                               atol=1e-9)  # fmt: skip
    assert "part" not in world and chk.is_valid(q0)
    np.testing.assert_array_equal(chk.is_valid_batch(Q), held)
    back = chk.detach("part", q=q0)
    np.testing.assert_allclose(back.pose, T_hand @ in_hand, atol=1e-9)
    assert "part" in world and not chk.is_valid(q0)
    np.testing.assert_array_equal(
        chk.is_valid_batch(Q), _reference(arm, world, **KW).is_valid_batch(Q) & free
    )


def test_attach_keeps_the_edge_resolution(arm):
    """The joints above the hand carry the part: the motion bound grows with it."""
    chk = RobotChecker(arm, World())
    r0 = chk.motion_radii.copy()
    T = np.eye(4)
    T[2, 3] = 0.5
    chk.attach(Obstacle("pole", "cylinder", (0.02, 0.6)), "hand", pose_in_link=T)
    r1 = chk.motion_radii
    assert np.all(r1[:7] >= r0[:7]) and np.all(r1[:7] > r0[:7] + 0.3)
    chk.detach("pole", back_to_world=False)
    np.testing.assert_array_equal(chk.motion_radii, r0)


def test_attach_and_edit_errors(arm):
    world = World([_box("b", (0.5, 0, 0.3))])
    chk = RobotChecker(arm, world)
    with pytest.raises(InputError, match="no obstacle named 'nope'"):
        world.move("nope", np.eye(4))
    with pytest.raises(InputError, match="already has an obstacle named 'b'"):
        world.add(_box("b", (0, 0, 0)))
    with pytest.raises(InputError, match="4x4"):
        world.move("b", np.eye(3))
    with pytest.raises(InputError, match="not a link"):
        chk.attach("b", "wrist", q=START)
    with pytest.raises(InputError, match="give exactly one of q"):
        chk.attach("b", "hand")
    with pytest.raises(InputError, match="no object 'b' is attached"):
        chk.detach("b", q=START)
    chk.attach("b", "hand", q=START)
    with pytest.raises(InputError, match="needs q"):
        chk.detach("b")
    with pytest.raises(InputError, match=">= 0"):
        world.add(_box("c", (0, 0, 0)), padding=-1.0)


def test_version_and_change_log():
    world = World([_box(f"b{i}", (i, 0, 0)) for i in range(4)])
    assert world.version == 0 and world.changes_since(0) == set()
    world.move("b1", _box("x", (0, 1, 0)).pose)
    world.remove("b0")  # b3 takes row 0
    assert world.names == ["b3", "b1", "b2"] and world.index("b3") == 0
    assert world.version == 2
    assert world.changes_since(0) == {0, 1, 3} and world.changes_since(1) == {0, 3}
    assert world.changes_since(5) is None
    snap = world.copy()
    world.add(_box("b9", (9, 0, 0)))
    assert "b9" not in snap and snap.names == ["b3", "b1", "b2"]


def test_edits_are_refused_during_a_plan_from_another_thread(arm):
    """PRM* plans (with PRM's second thread checking) while the main thread edits: every
    edit during the plan is refused, and the path is valid against the world of the
    version the result recorded."""
    table = _box("table", (0.0, 0.0, -0.05), (2.0, 2.0, 0.1))
    poses = [_box("box", (0.5, 0.0, 0.3)).pose, _box("box", (0.35, 0.25, 0.45)).pose]
    world = World([table, Obstacle("box", "box", (0.1, 0.1, 0.1), poses[0])])
    chk = RobotChecker(arm, world, srdf=ROBOTS / "arm7_mesh.srdf", acm=ACM)
    pose_at = {0: 0}  # version -> which pose the box has
    out = {}

    def run():
        # PRMstar runs its whole time (it optimises), with PRM's second roadmap thread
        out["res"] = co.plan(chk, START, GOAL, planner="PRMstar", time=0.6, seed=1, simplify=False)

    t = threading.Thread(target=run)
    t.start()
    refused = 0
    deadline = time.monotonic() + 60
    while t.is_alive() and time.monotonic() < deadline:
        k = 1 - pose_at[world.version]
        try:
            world.move("box", poses[k])
        except WorldBusyError as exc:
            assert "plan()" in str(exc)
            refused += 1
        else:  # before the plan pinned the world, or after it returned
            pose_at[world.version] = k
        time.sleep(0.002)
    t.join()
    assert refused > 0
    res = out["res"]
    v = res.extra["world_version"]
    assert v in pose_at
    then = World([table, Obstacle("box", "box", (0.1, 0.1, 0.1), poses[pose_at[v]])])
    if res.solved:
        assert validate_path(
            RobotChecker(arm, then, srdf=ROBOTS / "arm7_mesh.srdf", acm=ACM), res.path
        ).valid
    world.move("box", poses[0])  # edits work again


def test_attached_mesh_and_primitive_agree_with_a_derived_model(arm):
    """Two objects at once (a mesh on the forearm, a box in the hand), then one detached."""
    import trimesh

    rng = np.random.default_rng(7)
    world = World([_box("table", (0.0, 0.0, -0.05), (3.0, 3.0, 0.1)), *_random_obstacles(rng, 6)])
    chk = RobotChecker(arm, world, **KW)
    ico = trimesh.creation.icosphere(subdivisions=2, radius=0.06)
    T_mesh, T_box = np.eye(4), np.eye(4)
    T_mesh[:3, 3] = [0.25, 0.0, 0.0]  # sticking out of the forearm
    T_box[2, 3] = 0.16
    chk.attach(Obstacle("ball", "mesh", (1.0, 1.0, 1.0), vertices=ico.vertices, faces=ico.faces),
               "link5", pose_in_link=T_mesh)  # fmt: skip
    chk.attach(Obstacle("part", "box", (0.12, 0.12, 0.3)), "hand", pose_in_link=T_box,
               touch_links=FINGERS)  # fmt: skip
    objs = [
        AttachedObject("ball", "link5", [Geometry("mesh", (1.0, 1.0, 1.0), T_mesh,
                                                  mesh=(ico.vertices, ico.faces))]),
        AttachedObject("part", "hand", [Geometry("box", (0.12, 0.12, 0.3), T_box)], FINGERS),
    ]  # fmt: skip
    Q = _states(chk, rng, 300)
    ref = RobotChecker(derived_model(arm, objs), World(list(world.obstacles)), mode="fcl", **KW)
    _agree(chk, ref, Q, edges=10)
    chk.detach("ball", back_to_world=False)
    ref = RobotChecker(derived_model(arm, objs[1:]), World(list(world.obstacles)), mode="fcl", **KW)
    _agree(chk, ref, Q, edges=10)


@pytest.mark.parametrize("n", [20, 300])  # 300: past the dense prefilter, FCL's broad phase
def test_numpy_mode_follows_edits(arm, n):
    rng = np.random.default_rng(11)
    obs = _random_obstacles(rng, n)
    for o in obs:
        o.size = tuple(0.3 * s for s in o.size)  # small: most states stay free
    world = World(obs)
    chk = RobotChecker(arm, world, mode="numpy")
    Q = _states(chk, rng, 120)
    chk.is_valid_batch(Q)  # builds the broad phase (n = 300)
    for k in range(10):
        world.move(world.names[k], _random_obstacles(rng, 1)[0].pose)
    world.remove(world.names[3])
    world.add(Obstacle("new", "sphere", (0.15,), _box("x", (0.3, 0.2, 0.6)).pose))
    ref = _reference(arm, world)
    np.testing.assert_array_equal(chk.is_valid_batch(Q), ref.is_valid_batch(Q))
