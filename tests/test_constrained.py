"""Constrained paths (OMPL ProjectedStateSpace): the constraint holds at every dense state."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
import yourdfpy

import cspace_ompl as co
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.robot import Kinematics, load_robot
from cspace_ompl.scene._validate import validate_path
from cspace_ompl.topology import quaternion_from_matrix

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
ARM = [f"joint{i}" for i in range(1, 8)]
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def arm():
    model = load_robot(ROBOTS / "arm7.urdf")
    post = np.eye(4)
    post[:3, 3] = [0.45, -0.2, 0.2]
    world = World([Obstacle("post", "box", (0.1, 0.1, 0.4), post)])
    checker = RobotChecker(
        model, world, srdf=ROBOTS / "arm7.srdf", joints=ARM, fixed={"finger_joint1": 0.02}
    )
    ref = yourdfpy.URDF.load(str(ROBOTS / "arm7.urdf"), load_meshes=False)
    return model, checker, ref


def _dense_hand_poses(ref, path, resolution=0.005):
    """yourdfpy poses of the hand at every state of a finer re-interpolation."""
    out = []
    for a, b in itertools.pairwise(path):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / resolution)))
        for t in np.arange(n) / n:
            q = a + t * (b - a)  # interval joints only: straight lines are the geodesic
            ref.update_cfg(dict(zip(ARM, q)) | {"finger_joint1": 0.02})
            out.append(ref.get_transform("hand", "link0"))
    ref.update_cfg(dict(zip(ARM, path[-1])) | {"finger_joint1": 0.02})
    out.append(ref.get_transform("hand", "link0"))
    return np.array(out)


def test_keep_the_hand_level_along_the_path(arm):
    model, checker, ref = arm
    down = Kinematics(model).link_pose(checker.group.full_from_group(READY), "hand")
    assert down[2, 2] < -0.999  # the hand points down at 'ready'
    quat = quaternion_from_matrix(down[:3, :3])
    level = co.PathConstraint("hand", orientation=quat, orientation_tolerance=[0.02, 0.02, np.pi])
    goal = co.PoseGoal("hand", [0.3, -0.45, 0.3], quat, orientation_tolerance=[0.01, 0.01, np.pi])
    res = co.plan(checker, READY, goal, path_constraints=level, time=5.0, seed=1)
    assert res.solved, res.status
    assert len(res.path) > 10 and res.extra["constraint_error"] < 1e-4
    poses = _dense_hand_poses(ref, res.path)
    tilt = np.arccos(np.clip(-poses[:, 2, 2], -1, 1))
    assert tilt.max() <= 0.02  # every dense state, under yourdfpy's FK
    assert np.linalg.norm(poses[-1, :3, 3] - [0.3, -0.45, 0.3]) <= 1e-3
    assert validate_path(checker, res.path).valid


def test_hold_the_height_and_orientation(arm):
    model, checker, ref = arm
    kin = Kinematics(model)
    start_pose = kin.link_pose(checker.group.full_from_group(READY), "hand")
    z0 = start_pose[2, 3]
    quat = quaternion_from_matrix(start_pose[:3, :3])
    pc = co.PathConstraint(
        "hand",
        orientation=quat,
        orientation_tolerance=0.02,
        position=start_pose[:3, 3],
        position_axes=[[0.0, 0.0, 1.0]],
        position_tolerance=1e-3,
    )
    goal = co.PoseGoal("hand", [0.2, 0.4, z0], quat)
    res = co.plan(checker, READY, goal, path_constraints=pc, time=5.0, seed=2)
    assert res.solved, res.status
    poses = _dense_hand_poses(ref, res.path)
    assert np.max(np.abs(poses[:, 2, 3] - z0)) <= 1e-3
    from cspace_ompl.topology import rotation_angle

    ang = [rotation_angle(quaternion_from_matrix(p[:3, :3]), quat) for p in poses]
    assert max(ang) <= 0.02 * np.sqrt(3)
    assert validate_path(checker, res.path).valid


def test_continuous_joints_plan_on_the_window_and_come_back_wrapped():
    model = load_robot(ROBOTS / "ur6_continuous.urdf")
    checker = RobotChecker(model)
    kin = Kinematics(model)
    start = np.array([np.pi - 0.2, -1.2, 1.4, -1.8, -np.pi / 2, 0.0])
    goal = start.copy()
    goal[0] = -np.pi + 0.2  # 0.4 rad away across the seam
    t0 = kin.link_pose(start, "tool0")
    pc = co.PathConstraint(
        "tool0",
        position=t0[:3, 3],
        position_axes=[[0.0, 0.0, 1.0]],  # keep the tool's height
        position_tolerance=1e-3,
    )
    res = co.plan(checker, start, goal, path_constraints=pc, time=5.0, seed=3)
    assert res.solved, res.status
    assert np.all(res.path >= -np.pi) and np.all(res.path < np.pi)
    assert res.length < 2.0  # the short way across the seam, not 2π − 0.4 around
    z = kin.link_poses(res.path)[:, kin.link_index["tool0"], 2, 3]
    assert np.max(np.abs(z - t0[2, 3])) <= 1e-3
    assert validate_path(checker, res.path).valid


def test_refusals(arm):
    _, checker, _ = arm
    level = co.PathConstraint("hand", orientation=[1, 0, 0, 0], orientation_tolerance=0.01)
    with pytest.raises(co.PlanningError, match="violates the path constraint"):
        co.plan(checker, READY, READY + 0.3, path_constraints=level, time=1.0)
    mm = load_robot(ROBOTS / "mobile_manipulator.urdf", workspace=[[-2, -2, 0], [2, 2, 2]])
    with pytest.raises(co.PlanningError, match="SE2"):
        co.plan(RobotChecker(mm), mm.default_config(), mm.default_config(),
                path_constraints=co.PathConstraint("gripper", position=[0, 0, 1]))  # fmt: skip
