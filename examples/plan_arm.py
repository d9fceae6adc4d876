"""Plan the mobile manipulator (SE(2) × S¹ × I³) around boxes.

The base turns from yaw 2.9 to yaw -2.9 and the continuous wrist from 3.0 to
-3.0: both goals are a short turn *across* ±π. The wrapped space takes those
short turns; the printout shows each joint's net motion along the path
(unwrapped), so you can see yaw and wrist pass through ±π instead of sweeping
almost a full turn back through 0.

Run:  python examples/plan_arm.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import cspace_ompl as co
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.robot import load_robot

ROBOT = Path(__file__).resolve().parents[1] / "robots" / "mobile_manipulator.urdf"


def box(name, size, x, y, z):
    pose = np.eye(4)
    pose[:3, 3] = [x, y, z]
    return Obstacle(name, "box", size, pose)


def main() -> dict[str, float]:
    model = load_robot(ROBOT, workspace=[[-3.0, -3.0, 0.0], [3.0, 3.0, 2.0]])
    world = World(
        [
            box("crate_a", (0.6, 0.6, 0.8), 1.2, 0.0, 0.4),
            box("crate_b", (0.6, 0.6, 0.8), -1.2, 0.3, 0.4),
            box("shelf", (1.6, 0.3, 1.2), 0.0, -1.6, 0.6),
        ]
    )
    checker = RobotChecker(model, world)
    cols = list(checker.spec.columns)
    start = np.array([0.3, 0.1, 2.9, 0.4, 0.3, -0.6, 3.0])  # crate_a is in the way
    goal = np.array([2.1, 0.1, -2.9, -0.4, 0.2, -0.8, -3.0])
    print(f"robot {model.name}: {model.topology}, columns {cols}")
    res = co.plan(checker, start, goal, planner="RRTConnect", time=5.0, seed=4)
    print(
        f"solved={res.solved} length={res.length:.3f} waypoints={len(res.path)} "
        f"validity checks={res.validity_checks} edge checks={res.motion_checks} "
        f"time={res.total_time_s:.2f}s"
    )
    net = res.unwrapped(0.01)
    motion = net[-1] - net[0]
    for name in ("base.yaw", "wrist"):
        i = cols.index(name)
        crossed = np.any(np.abs(np.diff(res.densify(0.01)[:, i])) > np.pi)
        print(
            f"  {name:8s}: {start[i]:+.2f} -> {goal[i]:+.2f}  net turn {motion[i]:+.3f} rad"
            f"  crossed ±π: {'yes' if crossed else 'no'}"
        )
    return {
        "yaw_turn": float(motion[cols.index("base.yaw")]),
        "wrist_turn": float(motion[cols.index("wrist")]),
        "solved": res.solved,
    }


if __name__ == "__main__":
    main()
