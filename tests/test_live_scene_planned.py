"""A result remembers the scene it was planned in; the live-scene names of the facade;
the fast path after attach/detach cycles.

References are independent: checkers built from scratch with exact FCL checks
(``mode="fcl"``), ``validate_path`` on the timed samples, and for attached objects a
robot model derived with the object as a link.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.cartesian import Delta, cartesian_path
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.errors import InputError, TrajectoryError
from cspace_ompl.planning import Limits
from cspace_ompl.robot import AttachedObject, Geometry, Kinematics, derived_model, load_robot
from cspace_ompl.scene import validate_path

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
START = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.0])
GOAL = np.array([1.2, 0.5, 0.0, -1.5, 0.0, 1.8, 0.5, 0.0])
ACM = [("link0", "table")]
KW = {"srdf": ROBOTS / "arm7_mesh.srdf", "acm": ACM}
FINGERS = ("finger_left", "finger_right")
NEXT = ("link4", "link6")  # a can on link5 touches its neighbours


def _box(name, xyz, size=(0.1, 0.1, 0.1)):
    T = np.eye(4)
    T[:3, 3] = xyz
    return Obstacle(name, "box", size, T)


@pytest.fixture(scope="module")
def arm():
    return load_robot(ROBOTS / "arm7_mesh.urdf")


def _limits(spec):
    return Limits({c: 1.5 for c in spec.columns}, {c: 3.0 for c in spec.columns}, "test")


def _reference(model, world):
    return RobotChecker(model, World(list(world.obstacles)), mode="fcl", **KW)


def _timed_valid(ref, traj) -> bool:
    """The timed samples and the motion between them, re-checked densely."""
    return validate_path(ref, np.asarray(traj.q), joint_step=0.005).valid


def _box_on_path(chk, res, kin):
    """Move 'box' onto the hand at a state of the path that leaves start and goal free."""
    dense = np.concatenate([chk.motion_states(a, b) for a, b in zip(res.path[:-1], res.path[1:])])
    for mid in dense[len(dense) // 4 : 3 * len(dense) // 4 : 5]:
        hand = kin.link_poses(chk._full(mid[None]))[0, kin.link_index["hand"]]
        chk.world.move("box", _box("box", hand[:3, 3]).pose)
        if chk.is_valid(START) and chk.is_valid(GOAL):
            return mid
    pytest.fail("no state of the path leaves the start and goal free of the box")


def test_trajectory_of_an_old_plan_is_refused_after_an_edit(arm):
    world = World([_box("table", (0.0, 0.0, -0.05), (2.0, 2.0, 0.1)), _box("box", (2.0, 2.0, 2.0))])
    chk = RobotChecker(arm, world, **KW)
    lim = _limits(chk.spec)
    res = co.plan(chk, START, GOAL, planner="RRTConnect", time=5.0, seed=1)
    assert res.solved and res.extra["scene_version"] == chk.scene_version
    # before any edit: timed, and valid against a reference of the world as planned
    traj = res.trajectory(limits=lim)
    planned_world = world.copy()
    assert _timed_valid(_reference(arm, planned_world), traj)
    mid = _box_on_path(chk, res, Kinematics(arm))
    assert not chk.is_valid(mid) and not validate_path(chk, res.path).valid
    with pytest.raises(TrajectoryError) as err:
        res.trajectory(limits=lim)
    text = str(err.value)
    assert "planned in an earlier scene" in text and "the world was edited" in text
    assert "plan again" in text and "checker=" in text  # the fix, named
    # on purpose against the current world: it hits the box, and says so
    with pytest.raises(TrajectoryError) as err:
        res.trajectory(limits=lim, checker=chk)
    assert "planned in an earlier scene" not in str(err.value)
    # against the world as planned (a copy taken before the edit): still fine
    ok = res.trajectory(limits=lim, checker=_reference(arm, planned_world))
    np.testing.assert_allclose(ok.q, traj.q)
    # undoing the edit is still an edit: the result stays refused (versions, not contents)
    world.move("box", planned_world.obstacle("box").pose)
    with pytest.raises(TrajectoryError):
        res.trajectory(limits=lim)
    # a new plan, in the edited world, avoids the box and times against it
    _box_on_path(chk, res, Kinematics(arm))
    again = co.plan(chk, START, GOAL, planner="RRTConnect", time=5.0, seed=2)
    assert again.solved and again.extra["scene_version"] == chk.scene_version
    timed = again.trajectory(limits=lim)
    assert _timed_valid(_reference(arm, world), timed)
    assert not validate_path(_reference(arm, world), res.path).valid


def test_trajectory_is_refused_after_an_attach(arm):
    world = World([_box("table", (0.0, 0.0, -0.05), (2.0, 2.0, 0.1))])
    chk = RobotChecker(arm, world, **KW)
    res = co.plan(chk, START, GOAL, planner="RRTConnect", time=5.0, seed=3)
    assert res.solved
    version = world.version
    T = np.eye(4)
    T[2, 3] = 0.12
    chk.attach(Obstacle("part", "box", (0.04, 0.04, 0.1)), "hand", pose_in_link=T)
    assert world.version == version  # the world is the same; the robot is not
    with pytest.raises(TrajectoryError, match="attached or detached"):
        res.trajectory(limits=_limits(chk.spec))
    chk.detach("part", back_to_world=False)
    with pytest.raises(TrajectoryError, match="attached or detached"):
        res.trajectory(limits=_limits(chk.spec))


def test_cartesian_results_remember_their_scene(arm):
    ready = START.copy()
    ready[7] = 0.02
    world = World([_box("far", (3.0, 3.0, 3.0))])
    chk = RobotChecker(arm, world, **KW)
    res = cartesian_path(chk, ready, [Delta([0.0, 0.0, 0.05])], link="hand")
    assert res.solved and res.extra["scene_version"] == chk.scene_version
    lim = _limits(chk.spec)
    traj = res.trajectory(limits=lim)
    assert _timed_valid(_reference(arm, world), traj)
    # an obstacle across the line: the old result is refused, a new one stops before it
    kin = Kinematics(arm)
    end = kin.link_poses(chk._full(res.path[-1][None]))[0, kin.link_index["hand"]]
    first = kin.link_poses(chk._full(ready[None]))[0, kin.link_index["hand"]]
    d = end[:3, 3] - first[:3, 3]  # the hand's 5 cm move (tool z: down)
    for t in np.linspace(0.0, 4.0, 81):  # a small box ahead of the fingers: the end hits it
        world.move("far", _box("far", end[:3, 3] + t * d, (0.06, 0.06, 0.06)).pose)
        if chk.is_valid(ready) and not chk.is_valid(res.path[-1]):
            break
    else:
        pytest.fail("no box ahead of the hand hits the line's end and not its start")
    with pytest.raises(TrajectoryError, match="planned in an earlier scene"):
        res.trajectory(limits=lim)
    again = cartesian_path(chk, ready, [Delta([0.0, 0.0, 0.05])], link="hand")
    assert again.extra["scene_version"] == chk.scene_version
    assert validate_path(_reference(arm, world), again.path).valid
    assert again.fraction < res.fraction  # it stops at the obstacle


def test_cartesian_path_pins_the_world(arm):
    """An edit from a callback during cartesian_path is refused (the world is pinned)."""
    world = World([_box("far", (3.0, 3.0, 3.0))])
    chk = RobotChecker(arm, world, **KW)
    ready = START.copy()
    ready[7] = 0.02
    seen = []
    inner = chk.is_valid

    def edit_then_check(q):
        if not seen:
            try:
                world.move("far", _box("far", (3.0, 3.0, 2.0)).pose)
            except co.WorldBusyError as e:
                seen.append(e)
        return inner(q)

    chk.is_valid = edit_then_check  # the tracker's first check runs inside the pin
    try:
        cartesian_path(chk, ready, [Delta([0.0, 0.0, -0.02])], link="hand")
    finally:
        del chk.is_valid
    assert len(seen) == 1 and isinstance(seen[0], InputError)
    assert "cartesian_path()" in str(seen[0])


def test_facade_exports_the_live_scene():
    from cspace_ompl.collision import WorldBusyError, self_filter
    from cspace_ompl.scene import DiffReport, apply_planning_scene, load_moveit_problem

    names = {"apply_planning_scene", "DiffReport", "WorldBusyError", "self_filter"}
    assert names <= set(co.__all__)
    assert co.WorldBusyError is WorldBusyError and issubclass(co.WorldBusyError, co.InputError)
    assert co.DiffReport is DiffReport
    assert co.apply_planning_scene.__name__ == apply_planning_scene.__name__
    assert co.self_filter.__name__ == self_filter.__name__
    # through the facade, on a real MoveIt scene: a diff adds a box, a pinned edit refuses
    data = ROOT / "tests" / "data" / "moveit"
    scene = load_moveit_problem(
        data / "table.scene.yaml", data / "table.request.yaml",
        urdf=ROBOTS / "arm7.urdf", srdf=ROBOTS / "arm7.srdf",
    )  # fmt: skip
    unit = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
    pose = {"position": {"x": 0.0, "y": 0.9, "z": 0.5}, "orientation": unit}
    box = {"header": {"frame_id": "link0"}, "id": "wall", "pose": pose, "operation": "ADD",
           "primitives": [{"type": 1, "dimensions": [0.1, 0.2, 0.3]}],
           "primitive_poses": [{"position": {"x": 0, "y": 0, "z": 0},
                                "orientation": unit}]}  # fmt: skip
    rep = co.apply_planning_scene(scene, {"is_diff": True, "world": {"collision_objects": [box]}})
    assert isinstance(rep, co.DiffReport) and rep.world_version == scene.checker.world.version
    world = scene.checker.world
    np.testing.assert_allclose(world.obstacle("wall").pose[:3, 3], (0.0, 0.9, 0.5))
    np.testing.assert_allclose(world.obstacle("wall").size, (0.1, 0.2, 0.3))
    with world.pinned("a test"), pytest.raises(co.WorldBusyError, match="a test"):
        world.remove("wall")
    assert "wall" in world


def test_attached_box_agrees_with_fcl_after_attach_detach_cycles(arm):
    """The refilled fast path (robot-side slots rewritten in place) against exact FCL on a
    derived model, after cycles that grow, shrink and re-order the attached shapes."""
    world = World([_box("table", (0.0, 0.0, -0.05), (3.0, 3.0, 0.1)),
                   _box("post", (0.45, 0.2, 0.4), (0.08, 0.08, 0.8))])  # fmt: skip
    chk = RobotChecker(arm, world, **KW)
    fast = chk._fast
    assert fast is not None
    rng = np.random.default_rng(7)
    lo, hi = chk.spec.coordinate_bounds()
    Q = rng.uniform(np.maximum(lo, -3.2), np.minimum(hi, 3.2), size=(500, chk.spec.n_coords))
    in_hand = np.eye(4)
    in_hand[2, 3] = 0.16
    on_link5 = np.eye(4)
    on_link5[:3, 3] = (0.0, 0.08, 0.0)
    buffers = (fast.F, fast.I, fast.B)
    for cycle in range(4):
        chk.attach(Obstacle("part", "box", (0.12, 0.12, 0.30)), "hand",
                   pose_in_link=in_hand, touch_links=FINGERS)  # fmt: skip
        chk.attach(Obstacle("can", "cylinder", (0.04, 0.12)), "link5", pose_in_link=on_link5,
                   touch_links=NEXT)  # fmt: skip
        chk.detach("can" if cycle % 2 else "part", back_to_world=False)
        chk.detach("part" if cycle % 2 else "can", back_to_world=False)
    # refilled in place, not re-packed
    assert all(a is b for a, b in zip((fast.F, fast.I, fast.B), buffers))
    chk.attach(Obstacle("can", "cylinder", (0.04, 0.12)), "link5", pose_in_link=on_link5,
                   touch_links=NEXT)  # fmt: skip
    chk.attach(Obstacle("part", "box", (0.12, 0.12, 0.30)), "hand",
               pose_in_link=in_hand, touch_links=FINGERS)  # fmt: skip
    assert all(a is b for a, b in zip((fast.F, fast.I, fast.B), buffers))
    objs = [
        AttachedObject("can", "link5", [Geometry("cylinder", (0.04, 0.12), on_link5)], NEXT),
        AttachedObject("part", "hand", [Geometry("box", (0.12, 0.12, 0.30), in_hand)], FINGERS),
    ]
    ref = RobotChecker(derived_model(arm, objs), World(list(world.obstacles)), mode="fcl", **KW)
    got = chk.is_valid_batch(Q)
    assert 0.1 < got.mean() < 0.9
    np.testing.assert_array_equal(got, ref.is_valid_batch(Q))
    one = np.array([chk.is_valid(q) for q in Q[:200]])
    np.testing.assert_array_equal(one, got[:200])
    # the attached shapes themselves decide some verdicts
    bare = RobotChecker(arm, World(list(world.obstacles)), mode="fcl", **KW).is_valid_batch(Q)
    assert np.sum(bare & ~got) > 5
    free = np.flatnonzero(got)[:25]
    for k in free.tolist():  # short edges: the motion check against FCL's
        b = Q[k] + 0.1 * (Q[(k + 1) % len(Q)] - Q[k])
        assert chk.check_motion(Q[k], b) == ref.check_motion(Q[k], b), k


def test_a_result_from_a_worker_process_carries_the_callers_scene():
    """A portfolio's winner planned by a replica in another process records the
    caller's scene (not the replica's), so its trajectory() is not refused until the
    caller's world changes."""
    from cspace_ompl.scene import load_scene

    scene = load_scene(ROOT / "tests" / "data" / "scenes" / "2r_narrow.yaml")
    chk, q = scene.checker, scene.queries[0]
    # FMT with 40 samples fails fast at seed 20, and attempt 1 (a worker) solves
    kw = {"planner": "FMT", "params": {"num_samples": 40, "extended_f_m_t": False}}
    co.plan(chk, q.start, q.goal, portfolio=2, seed=20, time=5.0, **kw)  # the replica
    for _ in range(3):  # three edits here; the replica replays them as one update
        chk.world.move("post_a", chk.world.obstacle("post_a").pose)
    res = co.plan(chk, q.start, q.goal, portfolio=2, seed=20, time=5.0, **kw)
    assert res.solved and res.extra["portfolio"]["winner"] == 1
    assert res.extra["scene_version"] == chk.scene_version
    assert res.extra["world_version"] == chk.world.version
    lim = _limits(chk.spec)
    traj = res.trajectory(limits=lim)
    assert validate_path(chk, np.asarray(traj.q), joint_step=0.005).valid
    chk.world.set_padding("post_a", 0.01)
    with pytest.raises(TrajectoryError, match="planned in an earlier scene"):
        res.trajectory(limits=lim)
