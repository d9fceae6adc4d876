"""Pick and place on the 7-DoF mesh arm in a world that changes between plans.

Run: ``python examples/pick_and_place.py [--view] [--time T] [--seed S]``. Needs the traj
extra (TOPP-RA timing; ``--view`` the view extra): ``pip install -e ".[traj]"``.

A part stands on a table; the arm moves to a pre-grasp pose above it (a pose goal),
approaches, attaches the part to the hand (``checker.attach``, no rebuild), lifts it,
carries it to a shelf past clutter that appears in the world just before that move,
places it, lets go (``checker.detach``: the part is a world obstacle again, on the
shelf) and retreats. Every segment is planned against the world as it is then, timed
(``PlanResult.trajectory()``) and re-checked densely (``validate_path``) -- its path
and its timed samples -- before the world changes again. The table of timings per
segment is printed; ``--view`` opens the viewer on the whole motion.

The approach, lift and retreat are short joint-space plans to pose goals here
(straight Cartesian moves are the next issue's). The clutter is a sensed point cloud
(see ``SENSED CLUTTER`` below): its points in the sensor's frame, the robot's own
points filtered out, one world row.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import cspace_ompl as co
from cspace_ompl.collision import (
    Obstacle,
    PointCloud,
    RobotChecker,
    World,
    self_filter,
    surface_points,
)
from cspace_ompl.robot import load_robot
from cspace_ompl.scene import validate_path

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
ARM = [f"joint{i}" for i in range(1, 8)]
FINGERS = ("finger_left", "finger_right")
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
DOWN = [1.0, 0.0, 0.0, 0.0]  # the hand's z axis pointing down (x, y, z, w)
GRASP_DEPTH = 0.12  # hand frame above the part's centre when the fingers hold it
PART = (0.04, 0.04, 0.10)
PICK = np.array([0.50, -0.30, 0.30 + PART[2] / 2 + 0.002])  # on the table, 2 mm above
PLACE = np.array([0.05, 0.50, 0.46 + PART[2] / 2 + 0.003])  # on the shelf board
# accelerations: URDFs give none (velocities come from the URDF)
LIMITS = {j: {"max_acceleration": 3.0} for j in ARM}


#: The sensor that sees the clutter: 1 m above the table, looking down.
SENSOR = np.array([[1.0, 0, 0, 0.4], [0, -1.0, 0, 0.1], [0, 0, -1.0, 1.6], [0, 0, 0, 1.0]])


def sensed_clutter(n: int = 6000, seed: int = 0) -> PointCloud:
    """The clutter as a depth sensor sees it: ``n`` points on the surfaces of a
    14 cm box between the table and the shelf, in the sensor's frame, 1 cm spheres."""
    box = _box("clutter", (0.38, 0.12, 0.62), (0.14, 0.14, 0.14))
    world_pts = surface_points([box], n, np.random.default_rng(seed))
    local = (world_pts - SENSOR[:3, 3]) @ SENSOR[:3, :3]
    return PointCloud("clutter", local, radius=0.01, pose=SENSOR)


def _box(name, xyz, size):
    T = np.eye(4)
    T[:3, 3] = xyz
    return Obstacle(name, "box", size, T)


def make_world() -> World:
    return World(
        [
            _box("table", (0.50, -0.30, 0.28), (0.40, 0.40, 0.04)),
            _box("shelf", (0.05, 0.50, 0.45), (0.30, 0.24, 0.02)),
            _box("shelf_back", (0.05, 0.63, 0.60), (0.30, 0.02, 0.32)),
            _box("part", PICK, PART),
        ]
    )


def hand_goal(at: np.ndarray, up: float = 0.0) -> co.PoseGoal:
    """The hand pointing down, ``up`` metres above holding a part centred at ``at``."""
    xyz = np.asarray(at) + np.array([0.0, 0.0, GRASP_DEPTH + up])
    return co.PoseGoal("hand", xyz.tolist(), DOWN, orientation_tolerance=[0.01, 0.01, np.pi])


def segment(checker, name, q, goal, args, rows, motion):
    """Plan, time and re-check one segment; returns its last configuration.

    The timing re-checks its curve more densely than the planner's 1 cm edge states
    (``PlanResult.trajectory``); a path it finds clipping an obstacle between those
    states is planned again with the next seed (counted in the ``replans`` column).
    """
    from cspace_ompl.errors import TrajectoryError

    t_plan = t_time = 0.0
    for attempt in range(5):
        t0 = time.perf_counter()
        res = co.plan(checker, q, goal, time=args.time, seed=args.seed + attempt)
        t_plan += time.perf_counter() - t0
        if not res.solved:
            raise SystemExit(f"{name}: not solved ({res.status})")
        t0 = time.perf_counter()
        try:
            traj = res.trajectory(limits=LIMITS)
        except TrajectoryError:
            continue
        finally:
            t_time += time.perf_counter() - t0
        break
    else:
        raise SystemExit(f"{name}: no path survived the timed re-check in 5 plans")
    t0 = time.perf_counter()
    ok = validate_path(checker, res.path).valid and validate_path(checker, traj.q).valid
    t_check = time.perf_counter() - t0
    rows.append(
        {
            "segment": name,
            "valid": ok,
            "world_version": res.extra["world_version"],
            "attached": sorted(checker.attached),
            "plan_ms": 1e3 * t_plan,
            "time_ms": 1e3 * t_time,
            "check_ms": 1e3 * t_check,
            "duration_s": traj.duration,
            "waypoints": len(res.path),
            "replans": attempt,
            "path": res.path,
            "samples": traj.q,
        }
    )
    motion.append(traj.q)
    return res.path[-1]


def run(args) -> list[dict]:
    model = load_robot(ROBOTS / "arm7_mesh.urdf")
    world = make_world()
    checker = RobotChecker(
        model, world, joints=ARM, fixed={"finger_joint1": 0.04}, srdf=ROBOTS / "arm7_mesh.srdf"
    )
    rows: list[dict] = []
    motion: list[np.ndarray] = []
    t_edit = {}
    q = segment(checker, "pre-grasp", READY, hand_goal(PICK, up=0.10), args, rows, motion)
    q = segment(checker, "approach", q, hand_goal(PICK), args, rows, motion)
    t0 = time.perf_counter()
    checker.attach("part", "hand", q=q, touch_links=FINGERS)  # the gripper closes
    t_edit["attach"] = time.perf_counter() - t0
    q = segment(checker, "lift", q, hand_goal(PICK, up=0.12), args, rows, motion)
    # -- SENSED CLUTTER ------------------------------------------------------------------
    # Something appears between the table and the shelf: a depth sensor sees it as a
    # point cloud (in the sensor's frame). The robot's own points are filtered out at
    # the current state (the held part included), and the cloud goes into the world.
    t0 = time.perf_counter()
    cloud, dropped = self_filter(sensed_clutter(), checker, q, margin=0.02)
    world.add(cloud)
    t_edit["add clutter"] = time.perf_counter() - t0
    print(f"sensed clutter: {len(cloud):,} points of radius {cloud.radius} m "
          f"({dropped} on the robot dropped)")  # fmt: skip
    # ---------------------------------------------------------------------------------
    q = segment(checker, "to shelf", q, hand_goal(PLACE, up=0.10), args, rows, motion)
    q = segment(checker, "place", q, hand_goal(PLACE), args, rows, motion)
    t0 = time.perf_counter()
    checker.detach("part", q=q)  # the gripper opens: the part stays on the shelf
    t_edit["detach"] = time.perf_counter() - t0
    q = segment(checker, "retreat", q, hand_goal(PLACE, up=0.12), args, rows, motion)
    part = world.obstacle("part").pose[:3, 3]
    print(f"{'segment':<10} {'valid':>5} {'world':>5} {'plan ms':>8} {'time ms':>8} "
          f"{'check ms':>8} {'motion s':>8} {'replans':>7}  attached")  # fmt: skip
    for r in rows:
        print(
            f"{r['segment']:<10} {r['valid']!s:>5} {r['world_version']:>5} "
            f"{r['plan_ms']:8.1f} {r['time_ms']:8.1f} {r['check_ms']:8.1f} "
            f"{r['duration_s']:8.2f} {r['replans']:>7}  {','.join(r['attached']) or '-'}"
        )
    edits = ", ".join(f"{k} {1e3 * v:.2f} ms" for k, v in t_edit.items())
    print(f"edits: {edits}")
    print(f"part placed at {np.round(part, 3).tolist()} (target {np.round(PLACE, 3).tolist()})")
    if args.view:
        co.view(checker, path=np.concatenate(motion))
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--view", action="store_true", help="open the viewer on the motion")
    p.add_argument("--time", type=float, default=2.0, help="seconds per segment plan")
    p.add_argument("--seed", type=int, default=1)
    rows = run(p.parse_args(argv))
    return 0 if all(r["valid"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
