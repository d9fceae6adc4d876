"""Shared fixtures: seeded generators and the spaces every harness test runs on."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import settings

import cspace_ompl as co

settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("ci")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def harness_specs() -> dict[str, co.Spec]:
    """One of every kind of space, and products of them (names are test ids)."""
    return {
        "S1": co.circle(),
        "T2": co.torus(2),
        "T3-weighted": co.Spec([co.CircleComponent(n) for n in "abc"], [1.0, 0.5, 2.0]),
        "I2": co.interval("u", -1.0, 2.0) * co.interval("v", 0.0, 0.5),
        "R3-box": co.box([-1, -2, -3], [1, 2, 3]),
        "SE2": co.se2((-2, -1), (2, 3), rot_weight=0.7),
        "SE3": co.se3((-1, -1, 0), (1, 2, 3), rot_weight=0.3),
        "SO3": co.so3(),
        "SO3xI2-weighted": co.Spec(
            [co.SO3Component("hand"), co.IntervalComponent("a", -1, 1), co.CircleComponent("b")],
            [0.4, 1.0, 2.0],
        ),
        "SE3xT2xI4": co.se3(name="base")
        * co.torus(2)
        * co.Spec([co.IntervalComponent(f"j{i}", -1.5, 1.5) for i in range(4)]),
        "SE2xS1xI3": co.se2((-3, -3), (3, 3), name="base")
        * co.circle("wrist")
        * co.Spec([co.IntervalComponent(f"j{i}", -2, 2) for i in range(3)]),
    }


def default_sigint() -> None:
    """``preexec_fn`` for CLI subprocesses that a test interrupts: a process started
    from a background job inherits SIGINT ignored (POSIX), and Python then installs no
    KeyboardInterrupt handler, so Ctrl-C would be lost whatever the code does."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


#: The arm7 start ("ready") and a goal beside the box of :func:`arm7_box`.
ARM7_START = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.0])
ARM7_GOAL = np.array([1.2, 0.5, 0.0, -1.5, 0.0, 1.8, 0.5, 0.0])


def arm7_box():
    """``(model, checker, kinematics, yourdfpy reference)``: arm7 with its SRDF beside
    one box (the pose-goal tests' scene)."""
    from pathlib import Path

    import yourdfpy

    from cspace_ompl.collision import Obstacle, RobotChecker, World
    from cspace_ompl.robot import Kinematics, load_robot

    robots = Path(__file__).resolve().parents[1] / "robots"
    model = load_robot(robots / "arm7.urdf")
    box = np.eye(4)
    box[:3, 3] = [0.5, 0.0, 0.25]
    world = World([Obstacle("box", "box", (0.2, 0.6, 0.5), box)])
    checker = RobotChecker(model, world, srdf=robots / "arm7.srdf")
    ref = yourdfpy.URDF.load(str(robots / "arm7.urdf"), load_meshes=False)
    return model, checker, Kinematics(model), ref


def yourdfpy_pose(model, ref, q, link):
    """The pose (4, 4) of ``link`` at the full configuration ``q`` under yourdfpy."""
    ref.update_cfg({n: float(q[i]) for i, n in enumerate(model.dof_joints)})
    return ref.get_transform(link, model.root)


def pose_gap(a, b):
    """``(position error m, rotation angle rad)`` between two poses (4, 4)."""
    from cspace_ompl.topology import quaternion_from_matrix, rotation_angle

    ang = rotation_angle(quaternion_from_matrix(a[:3, :3]), quaternion_from_matrix(b[:3, :3]))
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3])), float(ang)
