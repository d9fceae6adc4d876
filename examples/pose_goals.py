"""Pose goals, IK and a constrained path on the 7-DoF arm (the README's snippet).

Run: ``python examples/pose_goals.py``. Prints the IK status, the pose error of a
planned pose goal, and the largest tilt of the hand along a path that keeps it
pointing down.
"""

import numpy as np

import cspace_ompl as co
from cspace_ompl.collision import RobotChecker
from cspace_ompl.robot import Kinematics, load_robot

model = load_robot("robots/arm7.urdf")
res = co.ik(model, "hand", [0.4, 0.1, 0.5, 1, 0, 0, 0], n_solutions=3, rng=0)  # xyz + quat
print("ik:", res.status, len(res.solutions), f"{res.solutions[0].position_error:.1e} m")

checker = RobotChecker(model)
ready = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.02])  # hand pointing down
goal = co.PoseGoal(
    "hand", [0.3, -0.4, 0.5], [1, 0, 0, 0], orientation_tolerance=[0.01, 0.01, np.pi]
)
plan = co.plan(checker, ready, goal, seed=1)
print("pose goal:", plan.solved, plan.extra["pose_error"])

level = co.PathConstraint(
    "hand", orientation=[1, 0, 0, 0], orientation_tolerance=[0.03, 0.03, np.pi]
)
kept = co.plan(checker, ready, goal, path_constraints=level, time=5.0, seed=1)
kin = Kinematics(model)
tilt = np.arccos(np.clip(-kin.link_poses(kept.path)[:, kin.link_index["hand"], 2, 2], -1, 1))
print("constrained:", kept.solved, len(kept.path), f"max tilt {tilt.max():.4f} rad")
