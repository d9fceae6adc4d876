"""Cartesian paths: straight-line and screw moves tracked by IK (cspace_ompl.cartesian).

Every pose is checked with an independent FK (yourdfpy), every path with the dense
re-check of ``validate_path``; stops are checked for their reason and for where they
happen (just before the obstacle, at the limit).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yourdfpy
from conftest import ARM7_START, pose_gap, yourdfpy_pose

import cspace_ompl as co
from cspace_ompl.cartesian import CartesianLine, Delta, approach_and_move, cartesian_path
from cspace_ompl.cartesian._checks import absolute_jump, joint_steps, relative_jump
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.errors import InputError
from cspace_ompl.robot import Kinematics, load_robot
from cspace_ompl.scene import validate_path
from cspace_ompl.topology import (
    matrix_from_quaternion,
    quaternion_from_euler,
    quaternion_from_matrix,
    quaternion_slerp,
)

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
READY = ARM7_START.copy()
READY[7] = 0.02
UR_START = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 2.9])
#: (file, link, start, SRDF) of the four robots of the round trips.
ROBOT_CASES = {
    "arm7": ("arm7.urdf", "hand", READY, "arm7.srdf"),
    "arm7_mesh": ("arm7_mesh.urdf", "hand", READY, "arm7_mesh.srdf"),
    "ur6": ("ur6.urdf", "tool0", UR_START, None),
    "ur6_continuous": ("ur6_continuous.urdf", "tool0", UR_START, None),
}
_CACHE: dict = {}


def robot(name: str):
    """``(model, checker, yourdfpy reference)`` of a robot case, built once."""
    if name not in _CACHE:
        file, _, _, srdf = ROBOT_CASES[name]
        model = load_robot(ROBOTS / file, package_roots=[ROBOTS])
        checker = RobotChecker(model, srdf=ROBOTS / srdf if srdf else None)
        ref = yourdfpy.URDF.load(str(ROBOTS / file), load_meshes=False, build_scene_graph=True)
        _CACHE[name] = (model, checker, ref)
    return _CACHE[name]


def ref_tool_pose(model, checker, ref, qg, link, tool=None):
    pose = yourdfpy_pose(model, ref, checker.group.full_from_group(qg), link)
    return pose if tool is None else pose @ tool


def dense_tool_errors(res, model, checker, ref):
    """Tool error (M, 2) at every state of ``densify`` at validate's step, under yourdfpy,
    against the commanded pose at the same line parameter."""
    Q, s = res.dense(0.005)
    want = res.commanded(s)
    return np.array(
        [
            pose_gap(ref_tool_pose(model, checker, ref, q, res.link, res.tool), w)
            for q, w in zip(Q, want)
        ]
    )


# -- round trips ------------------------------------------------------------------------
MOVES = {
    "up_root": [Delta([0, 0, 0.08], frame="root")],
    "sideways_tool": [Delta([0.06, 0, 0])],
    "turn_and_go": [Delta([0.03, 0.0, 0.02], quaternion_from_euler(np.array([0, 0, 0.4])))],
    "two_legs": [Delta([0, 0.05, 0], frame="root"), Delta([0, 0, 0.05], frame="root")],
}


@pytest.mark.parametrize("move", sorted(MOVES))
@pytest.mark.parametrize("name", sorted(ROBOT_CASES))
def test_round_trip_meets_the_end_pose_under_yourdfpy(name, move):
    model, checker, ref = robot(name)
    _, link, start, _ = ROBOT_CASES[name]
    res = cartesian_path(checker, start, MOVES[move], link=link)
    assert res.solved and res.fraction == 1.0 and res.stop_reason is None, res.status
    end = ref_tool_pose(model, checker, ref, res.path[-1], link)
    dp, da = pose_gap(end, res.line.poses[-1])
    assert dp <= 1e-3 and da <= 0.01, (dp, da)
    assert res.pose_error["position"] <= 1e-4 and res.pose_error["orientation"] <= 1e-3
    err = dense_tool_errors(res, model, checker, ref)
    assert err[:, 0].max() <= 1e-3 and err[:, 1].max() <= 0.01, err.max(axis=0)
    assert validate_path(checker, res.path).valid
    # the straight line is straight: every state's tool point lies on the segments
    pts = res.tool_poses(res.path)[:, :3, 3]
    P = res.line.poses[:, :3, 3]
    for p, s in zip(pts, res.s):
        i = min(int(s), len(P) - 2)
        a, b = P[i], P[i + 1]
        u = (b - a) / np.linalg.norm(b - a)
        off = (p - a) - ((p - a) @ u) * u
        assert np.linalg.norm(off) <= 1e-4


def test_steps_respect_max_step_and_max_rotation_step():
    _, checker, _ = robot("arm7")
    turn = quaternion_from_euler(np.array([0, 0, 0.5]))
    res = cartesian_path(
        checker,
        READY,
        [Delta([0.1, 0, 0], turn)],
        link="hand",
        max_step=0.004,
        max_rotation_step=0.02,
    )
    poses = res.tool_poses(res.path)
    dp = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1)
    da = [pose_gap(poses[i], poses[i + 1])[1] for i in range(len(poses) - 1)]
    assert res.solved
    assert dp.max() <= 0.004 + 2e-4 and max(da) <= 0.02 + 2e-3
    assert len(res.path) - 1 == max(np.ceil(0.1 / 0.004), np.ceil(0.5 / 0.02))  # no halving
    # MoveIt 2's default rotation step is 3.5 x max_step
    default = cartesian_path(checker, READY, [Delta([0.0, 0, 0], turn)], link="hand")
    assert len(default.path) - 1 == np.ceil(0.5 / (3.5 * 0.005))


# -- stops ------------------------------------------------------------------------------
def test_unreachable_end_stops_with_ik():
    _, checker, _ = robot("arm7")
    res = cartesian_path(checker, READY, [Delta([1.0, 0, 0], frame="root")], link="hand")
    assert res.stop_reason == "ik" and 0.2 < res.fraction < 0.6
    assert res.approximate and not res.solved
    assert validate_path(checker, res.path).valid
    assert res.pose_error["position"] > 0.3  # far from the unreachable goal


def test_singular_wrist_line_stops_without_a_wild_swing():
    """ur6 between two poses on either side of the wrist singularity (wrist_2 = 0): the
    line passes close to it, where wrist_1 and wrist_3 would spin half a turn over a
    few millimetres. The path stops before that, and no step on it swings."""
    model, checker, ref = robot("ur6")
    a = np.array([0.3, -1.2, 1.5, -1.9, 0.15, 0.5])
    b = a.copy()
    b[4] = -0.15
    kin = Kinematics(model)
    goal = kin.link_pose(checker.group.full_from_group(b), "tool0")
    res = cartesian_path(checker, a, [goal], link="tool0")
    assert res.stop_reason in ("jump", "ik") and res.fraction < 1
    steps = np.abs(joint_steps(checker.spec, res.path))
    assert steps.max() <= 0.1  # 20 rad/m over 5 mm steps
    swing = np.abs(res.unwrapped(0.005)[-1] - res.unwrapped(0.005)[0])
    assert swing.max() < 0.5
    err = dense_tool_errors(res, model, checker, ref)
    assert err[:, 0].max() <= 1e-3 and err[:, 1].max() <= 0.01
    # without the rate guard the tracker spins the wrist by about π to stay on the line
    free = cartesian_path(checker, a, [goal], link="tool0", max_joint_rate=1e4)
    spin = np.abs(free.path[-1] - free.path[0])
    assert free.solved and spin[[3, 5]].max() > 2.5


def table_checker():
    model, _, _ = robot("arm7")
    box = np.eye(4)
    box[:3, 3] = [0.45, 0.0, 0.25]  # top at z = 0.30
    world = World([Obstacle("table", "box", (0.4, 0.8, 0.1), box)])
    return RobotChecker(model, world, srdf=ROBOTS / "arm7.srdf")


def test_line_into_an_obstacle_stops_before_it():
    checker = table_checker()
    down = [Delta([0, 0, -0.35], frame="root")]
    res = cartesian_path(checker, READY, down, link="hand")
    assert res.stop_reason == "collision" and 0 < res.fraction < 1
    assert validate_path(checker, res.path).valid
    blind = cartesian_path(checker, READY, down, link="hand", avoid_collisions=False)
    assert blind.fraction > res.fraction + 0.1  # goes on into the table (to a limit)
    k = len(res.path) - 1  # the same states up to the stop, then the collision
    assert np.allclose(blind.path[: k + 1], res.path, atol=1e-12)
    edge = blind.path[k : k + 2]
    assert not validate_path(checker, edge).valid
    assert "table" in (checker.explain(blind.path[k + 1]) or "table")


def test_joint_limit_stops_at_the_limit_and_the_continuous_twin_crosses_the_seam():
    turn = [Delta([0, 0, 0], quaternion_from_euler(np.array([0, 0, 0.6])))]
    start = UR_START.copy()
    start[5] = 5.9
    _, checker, _ = robot("ur6")
    res = cartesian_path(checker, start, turn, link="tool0")
    assert res.stop_reason == "joint_limit"
    assert res.fraction == pytest.approx((2 * np.pi - 5.9) / 0.6, abs=0.01)
    assert res.path[-1, 5] == pytest.approx(2 * np.pi, abs=1e-6)
    arm = cartesian_path(robot("arm7")[1], READY, [Delta([-0.6, 0, 0], frame="root")], link="hand")
    assert arm.stop_reason == "joint_limit" and arm.path[-1, 1] == pytest.approx(-1.75)


def test_seam_crossing_has_no_2pi_swing_and_passes_the_jump_checks():
    model, checker, ref = robot("ur6_continuous")
    turn = [Delta([0, 0, 0], quaternion_from_euler(np.array([0, 0, 0.6])))]
    res = cartesian_path(
        checker, UR_START, turn, link="tool0", jump_threshold=3.0, revolute_jump_threshold=0.05
    )
    assert res.solved, res.status
    w3 = res.path[:, 5]
    assert w3[0] == pytest.approx(2.9) and w3[-1] == pytest.approx(2.9 + 0.6 - 2 * np.pi, abs=1e-4)
    assert np.all(np.abs(w3) <= np.pi)  # wrapped
    un = res.unwrapped(0.005)[:, 5]
    assert un[-1] - un[0] == pytest.approx(0.6, abs=1e-4)  # the short way, never -5.68
    assert np.abs(np.diff(un)).max() <= 0.005 + 1e-9
    err = dense_tool_errors(res, model, checker, ref)
    assert err[:, 0].max() <= 1e-3 and err[:, 1].max() <= 0.01
    assert validate_path(checker, res.path).valid


# -- jump checks, MoveIt's definitions --------------------------------------------------
def test_jump_checks_on_the_true_metric():
    model, checker, _ = robot("ur6_continuous")
    spec = checker.spec  # wrist_3 (column 5) continuous, elbow (column 2) revolute
    Q = np.tile(UR_START, (5, 1))
    Q[:, 5] = [3.1, -3.1, -3.05, -3.0, -2.95]  # across ±π: 0.083, not -6.2
    Q[:, 2] += [0.0, 0.01, 0.02, 0.5, 0.51]
    d = joint_steps(spec, Q)
    assert d[0, 5] == pytest.approx(2 * np.pi - 6.2)
    assert absolute_jump(spec, model, Q, 0.6, 0.0) is None
    assert absolute_jump(spec, model, Q, 0.07, 0.0) == 1  # the seam step, 0.083
    assert absolute_jump(spec, model, Q, 0.1, 0.0) == 3  # the elbow's 0.48
    assert absolute_jump(spec, model, Q, 0.0, 0.0) is None  # 0 disables
    assert absolute_jump(spec, model, Q, 0.0, 1e-6) is None  # no prismatic joint here
    dist = np.array(spec.distance(Q[:-1], Q[1:]))
    assert relative_jump(spec, Q, 2.0) == 3 and dist[2] > 2 * dist.mean()
    assert relative_jump(spec, Q, 0.0) is None
    arm, arm_checker, _ = robot("arm7")  # finger_joint1 is prismatic
    F = np.tile(READY, (3, 1))
    F[:, 7] = [0.0, 0.01, 0.03]
    assert absolute_jump(arm_checker.spec, arm, F, 0.0, 0.015) == 2
    assert absolute_jump(arm_checker.spec, arm, F, 0.015, 0.0) is None  # revolute only


def test_relative_jump_threshold_truncates_as_moveit():
    """MoveIt: every segment gets at least 10 steps with a relative threshold, and a path
    whose steps vary more than the factor is cut before the first long one."""
    _, checker, _ = robot("arm7")
    res = cartesian_path(
        checker, READY, [Delta([0, 0, 0.02], frame="root")], link="hand", jump_threshold=1.5
    )
    assert len(res.path) == 11 and res.solved
    tight = cartesian_path(
        checker, READY, [Delta([-0.5, 0, 0], frame="root")], link="hand", jump_threshold=1.05
    )
    dist = np.array(checker.spec.distance(tight.path[:-1], tight.path[1:]))
    assert tight.stop_reason == "jump" or dist.max() <= 1.05 * dist.mean() + 1e-12


# -- waypoint forms and variants --------------------------------------------------------
def test_delta_frames_position_waypoints_and_fractions():
    model, checker, _ = robot("arm7")
    kin = Kinematics(model)
    p0 = kin.link_pose(checker.group.full_from_group(READY), "hand")
    res = cartesian_path(checker, READY, [Delta([0, 0, 0.05])], link="hand")  # tool z: down
    end = res.tool_poses(res.path[-1:])[0]
    assert np.allclose(end[:3, 3], p0[:3, 3] + 0.05 * p0[:3, 2], atol=1e-4)
    target = p0[:3, 3] + [0.05, 0.05, 0.0]
    res = cartesian_path(checker, READY, [target], link="hand")  # a position: R kept
    end = res.tool_poses(res.path[-1:])[0]
    assert np.allclose(end[:3, 3], target, atol=1e-4) and pose_gap(end, p0)[1] < 1e-3
    # MoveIt's fraction: two waypoints, the second out of reach -> between 1/2 and 1
    res = cartesian_path(checker, READY, [target, target + np.array([1.0, 0.0, 0.0])], link="hand")
    assert 0.5 < res.fraction < 1.0 and res.s[-1] == pytest.approx(2 * res.fraction)
    # a tool offset: the tool point, not the flange, follows the line
    off = np.array([0.0, 0.0, 0.1])
    res = cartesian_path(
        checker, READY, [Delta([0.05, 0, 0], frame="root")], link="hand", offset=off
    )
    tip = kin.link_poses(checker.group.full_from_group(res.path))[:, kin.link_index["hand"]]
    tips = tip[:, :3, :3] @ off + tip[:, :3, 3]
    assert np.abs(tips[:, 1:] - tips[0, 1:]).max() < 1e-4  # only x moves


def test_position_only_and_free_axis_variants():
    model, checker, ref = robot("ur6")
    kin = Kinematics(model)
    full = checker.group.full_from_group(UR_START)
    p0 = kin.link_pose(full, "tool0")
    # the goal turns the tool about its z by 1 rad: free about z, the turn is not needed
    goal = p0.copy()
    goal[:3, :3] = p0[:3, :3] @ matrix_from_quaternion(quaternion_from_euler(np.array([0, 0, 1])))
    goal[:3, 3] += [0.0, 0.0, 0.05]
    free = cartesian_path(checker, UR_START, [goal], link="tool0", free_axis="z")
    assert free.solved
    end = ref_tool_pose(model, checker, ref, free.path[-1], "tool0")
    assert np.linalg.norm(end[:3, 3] - goal[:3, 3]) < 1e-3
    assert np.degrees(np.arccos(np.clip(end[:3, 2] @ goal[:3, 2], -1, 1))) < 0.6
    assert free.pose_error["orientation"] < 0.01
    pos = cartesian_path(checker, UR_START, [goal], link="tool0", position_only=True)
    assert pos.solved and pos.pose_error["position"] < 1e-4
    # a MoveIt-style per-axis tolerance with z at π is the free-axis variant
    tol = cartesian_path(
        checker, UR_START, [goal], link="tool0", orientation_tolerance=[0.01, 0.01, np.pi]
    )
    assert np.allclose(tol.path, free.path)


def test_screw_interpolation_follows_the_constant_twist():
    model, checker, ref = robot("ur6")
    turn = quaternion_from_euler(np.array([0.0, 0.0, 0.8]))
    wp = [Delta([0.05, 0.0, 0.0], turn)]
    screw = cartesian_path(checker, UR_START, wp, link="tool0", interpolation="screw")
    line = cartesian_path(checker, UR_START, wp, link="tool0")
    assert screw.solved and line.solved
    err = dense_tool_errors(screw, model, checker, ref)
    assert err[:, 0].max() <= 1e-3 and err[:, 1].max() <= 0.01
    pts = screw.tool_poses(screw.path)[:, :3, 3]
    mid = pts[len(pts) // 2]
    chord = line.tool_poses(line.path)[:, :3, 3]
    assert np.linalg.norm(mid - chord[len(chord) // 2]) > 2e-3  # a helix, not the chord
    speed = np.linalg.norm(
        np.diff(screw.commanded(np.linspace(0, 1, 21))[:, :3, 3], axis=0), axis=1
    )
    assert speed.max() - speed.min() < 1e-9  # the tool point moves at a constant speed


def test_line_poses_agree_with_slerp():
    rng = np.random.default_rng(3)
    P = np.tile(np.eye(4), (3, 1, 1))
    q = [quaternion_from_euler(rng.normal(size=3)) for _ in range(3)]
    for i in range(3):
        P[i, :3, :3] = matrix_from_quaternion(q[i])
        P[i, :3, 3] = rng.normal(size=3)
    for mode in ("linear", "screw"):
        line = CartesianLine(P, mode)
        for i in range(3):
            assert np.allclose(line.pose(float(i)), P[i], atol=1e-9)
    line = CartesianLine(P)
    for t in (0.2, 0.5, 0.9):
        want = matrix_from_quaternion(quaternion_slerp(q[1], q[2], t))
        got = line.pose(1 + t)
        assert np.allclose(got[:3, :3], want, atol=1e-9)
        assert np.allclose(got[:3, 3], (1 - t) * P[1, :3, 3] + t * P[2, :3, 3])
    assert np.allclose(
        quaternion_from_matrix(line.pose(2.0)[:3, :3]),
        quaternion_from_matrix(P[2, :3, :3]),
        atol=1e-9,
    )


def test_plan_result_interface_works_unchanged():
    from cspace_ompl.planning import Limits
    from cspace_ompl.testing import trajectory_failures

    _, checker, _ = robot("ur6_continuous")
    res = co.cartesian_path(checker, UR_START, [Delta([0, 0, 0.06])], link="tool0")
    assert isinstance(res, co.PlanResult) and res.solved
    dense = res.densify(0.005)
    assert np.allclose(dense[0], res.path[0]) and np.allclose(dense[-1], res.path[-1])
    assert res.length == pytest.approx(checker.spec.length(res.path))
    row = res.to_dict()
    assert row["fraction"] == 1.0 and row["stop_reason"] is None and "pose_error" in row
    limits = Limits({}, {c: 2.0 for c in checker.spec.columns}, "test")
    traj = res.trajectory(limits=limits)
    assert trajectory_failures(traj, res.path, checker) == []


def test_bad_arguments_are_input_errors():
    _, checker, _ = robot("arm7")
    d = [Delta([0, 0, 0.05])]
    for kw in (
        {"max_step": 0},
        {"max_step": -1.0},
        {"jump_threshold": -1},
        {"interpolation": "spline"},
        {"link": "nowhere"},
        {"frame": "nowhere"},
        {"orientation_tolerance": [0.1, 0.1]},
        {"free_axis": "w"},
    ):
        args = {"link": "hand", **kw}
        with pytest.raises(InputError):
            cartesian_path(checker, READY, d, **args)
    with pytest.raises(InputError):
        cartesian_path(checker, READY, [], link="hand")
    with pytest.raises(InputError):
        cartesian_path(checker, READY, [[0.1, 0.2]], link="hand")
    with pytest.raises(InputError):
        Delta([0, 0], frame="tool")
    with pytest.raises(InputError):
        Delta([0, 0, 0], frame="world")
    with pytest.raises(InputError):
        cartesian_path(checker, READY[:3], d, link="hand")


# -- mixed plans ------------------------------------------------------------------------
def test_approach_and_move_is_one_motion_at_rest_where_the_segments_meet():
    from cspace_ompl.planning import Limits
    from cspace_ompl.testing import trajectory_failures

    checker = table_checker()
    mp = approach_and_move(
        checker,
        READY,
        [0.5, 0.2, 0.5, 1, 0, 0, 0],
        [Delta([0, 0, 0.08])],
        link="hand",
        plan_options={"seed": 1, "time": 5.0},
    )
    assert mp.solved, (mp.approach.status, mp.motion and mp.motion.status)
    assert np.allclose(mp.motion.path[0], mp.approach.path[-1])
    limits = Limits({}, {c: 2.0 for c in checker.spec.columns}, "test")
    traj = mp.trajectory(limits=limits)
    assert trajectory_failures(traj, mp.path, checker) == []
    first = mp.approach.trajectory(limits=limits)
    k = len(first.t) - 1
    assert traj.t[k] == pytest.approx(first.duration)
    assert np.abs(traj.qd[k]).max() == 0.0  # at rest at the junction
    assert np.allclose(traj.q[k], mp.approach.path[-1])
    second = mp.motion.trajectory(limits=limits)
    assert traj.duration == pytest.approx(first.duration + second.duration)
    assert np.allclose(traj.q[k:], second.q)
