"""Pick and place on the 7-DoF mesh arm in a world that changes between plans.

Run: ``python examples/pick_and_place.py [--view] [--time T] [--seed S]``. Needs the traj
extra (TOPP-RA timing; ``--view`` the view extra): ``pip install -e ".[traj]"``.

A part stands on a table; the arm moves to a pre-grasp pose above it (a pose goal,
planned by OMPL), approaches it on a straight line 10 cm down the hand's z, attaches the
part to the hand (``checker.attach``, no rebuild), lifts it 10 cm straight up, carries it
to a pre-place pose above a shelf past clutter that appears in the world just before
that move, lowers it 10 cm onto the shelf, lets go (``checker.detach``: the part is a
world obstacle again, on the shelf) and retreats 10 cm straight back up the hand's z.
The pose goals are OMPL plans; the approach, lift, place and retreat are Cartesian moves
(``approach_and_move`` and ``cartesian_path``: seeded IK every 5 mm, the hand within
1 mm / 0.01 rad of the line, each edge collision-checked), and each reports its
``fraction`` (1 when the whole line was followed) and its tool error (the largest
deviation of the hand from the commanded line at every state of the dense path). Every
segment is timed (``trajectory()``, TOPP-RA) and re-checked densely (``validate_path``)
-- its path and its timed samples -- against the world as it is then, before the world
changes again. The table of timings per segment is printed, the segments are joined
into one motion that rests where they meet (``join_trajectories``), and ``--view`` opens
the viewer on it.

The clutter is a sensed point cloud (see ``SENSED CLUTTER`` below): its points in the
sensor's frame, the robot's own points filtered out, one world row.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import cspace_ompl as co
from cspace_ompl.cartesian import (
    CartesianResult,
    Delta,
    approach_and_move,
    cartesian_path,
    join_trajectories,
)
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
APPROACH = 0.10  # the straight moves onto the part and the shelf, and back: along the hand's z
LIFT = 0.10  # straight up with the part in the hand
#: The straight moves: 5 mm steps, the hand within 1 mm / 0.01 rad of the line.
LINE = {"max_step": 0.005, "position_tolerance": 1e-3, "orientation_tolerance": 0.01}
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


def _record(checker, name, res, traj, *, t_plan, t_time, replans, rows, trajs):
    """Re-check one timed segment against the world as it is now and add its row."""
    t0 = time.perf_counter()
    ok = validate_path(checker, res.path).valid and validate_path(checker, traj.q).valid
    t_check = time.perf_counter() - t0
    row = {
        "segment": name,
        "kind": "line" if isinstance(res, CartesianResult) else "plan",
        "valid": ok,
        "world_version": checker.world.version,
        "attached": sorted(checker.attached),
        "plan_ms": 1e3 * t_plan,
        "time_ms": 1e3 * t_time,
        "check_ms": 1e3 * t_check,
        "duration_s": traj.duration,
        "waypoints": len(res.path),
        "replans": replans,
        "path": res.path,
        "samples": traj.q,
        "result": res,
    }
    if isinstance(res, CartesianResult):
        # the deviation of the hand from the commanded line (position, angle) at every
        # state of densify at validate's step
        err = res.tool_errors().max(axis=0)
        row.update(fraction=res.fraction, tool_error_m=err[0], tool_error_rad=err[1])
    rows.append(row)
    trajs.append(traj)
    return res.path[-1]


def _timed(*results):
    """Time each result with the same limits; None if a timing re-check refuses one."""
    from cspace_ompl.errors import TrajectoryError

    out = []
    for res in results:
        t0 = time.perf_counter()
        try:
            out.append((res.trajectory(limits=LIMITS), time.perf_counter() - t0))
        except TrajectoryError:
            return None
    return out


def pose_then_line(checker, names, q, pre_pose, move, *, args, rows, trajs):
    """A pose goal by OMPL, then a straight move of the hand (``approach_and_move``).

    The timing re-checks its curve more densely than the planner's 1 cm edge states
    (``PlanResult.trajectory``); a plan it finds clipping an obstacle between those
    states is planned again with the next seed (counted in the ``replans`` column), and
    so is one whose end leaves the line no way through (the hand's turn about its z is
    free at the pre-pose, so the next plan may end on another IK branch).
    """
    for attempt in range(5):
        t0 = time.perf_counter()
        options = {"time": args.time, "seed": args.seed + attempt}
        mixed = approach_and_move(checker, q, pre_pose, [move], link="hand", **LINE,
                                  plan_options=options)  # fmt: skip
        t_all = time.perf_counter() - t0
        if not mixed.approach.solved:
            raise SystemExit(f"{names[0]}: not solved ({mixed.approach.status})")
        if not mixed.motion.solved:
            continue
        timed = _timed(mixed.approach, mixed.motion)
        if timed is not None:
            break
    else:
        raise SystemExit(f"{names[0]}: no plan and line survived the timed re-check in 5 plans")
    (tp, sp), (tl, sl) = timed
    t_line = mixed.motion.total_time_s
    _record(
        checker,
        names[0],
        mixed.approach,
        tp,
        t_plan=t_all - t_line,
        t_time=sp,
        replans=attempt,
        rows=rows,
        trajs=trajs,
    )
    return _record(
        checker,
        names[1],
        mixed.motion,
        tl,
        t_plan=t_line,
        t_time=sl,
        replans=0,
        rows=rows,
        trajs=trajs,
    )


def line(checker, name, q, move, rows, trajs):
    """One straight move of the hand from ``q`` (``cartesian_path``), timed, re-checked."""
    t0 = time.perf_counter()
    res = cartesian_path(checker, q, [move], link="hand", **LINE)
    t_line = time.perf_counter() - t0
    if not res.solved:
        raise SystemExit(f"{name}: the straight move stopped at fraction {res.fraction:.3f} "
                         f"({res.stop_reason})")  # fmt: skip
    timed = _timed(res)
    if timed is None:
        raise SystemExit(f"{name}: the timed straight move failed its re-check")
    ((traj, t_time),) = timed
    return _record(
        checker, name, res, traj, t_plan=t_line, t_time=t_time, replans=0, rows=rows, trajs=trajs
    )


def run(args) -> list[dict]:
    model = load_robot(ROBOTS / "arm7_mesh.urdf")
    world = make_world()
    checker = RobotChecker(
        model, world, joints=ARM, fixed={"finger_joint1": 0.04}, srdf=ROBOTS / "arm7_mesh.srdf"
    )
    rows: list[dict] = []
    trajs: list = []
    t_edit = {}
    down = Delta([0.0, 0.0, APPROACH])  # along the hand's z, which points down
    q = pose_then_line(
        checker,
        ("pre-grasp", "approach"),
        READY,
        hand_goal(PICK, up=APPROACH),
        down,
        args=args,
        rows=rows,
        trajs=trajs,
    )
    t0 = time.perf_counter()
    checker.attach("part", "hand", q=q, touch_links=FINGERS)  # the gripper closes
    t_edit["attach"] = time.perf_counter() - t0
    q = line(checker, "lift", q, Delta([0.0, 0.0, LIFT], frame="root"), rows, trajs)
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
    q = pose_then_line(
        checker,
        ("to shelf", "place"),
        q,
        hand_goal(PLACE, up=APPROACH),
        down,
        args=args,
        rows=rows,
        trajs=trajs,
    )
    t0 = time.perf_counter()
    checker.detach("part", q=q)  # the gripper opens: the part stays on the shelf
    t_edit["detach"] = time.perf_counter() - t0
    q = line(checker, "retreat", q, Delta([0.0, 0.0, -APPROACH]), rows, trajs)
    part = world.obstacle("part").pose[:3, 3]
    print(f"{'segment':<10} {'kind':<4} {'valid':>5} {'world':>5} {'plan ms':>8} "
          f"{'time ms':>8} {'check ms':>8} {'motion s':>8} {'replans':>7} {'fraction':>8} "
          f"{'tool mm':>7} {'tool mrad':>9}  attached")  # fmt: skip
    for r in rows:
        cart = (
            f"{r['fraction']:8.3f} {1e3 * r['tool_error_m']:7.3f} {1e3 * r['tool_error_rad']:9.3f}"
            if r["kind"] == "line"
            else f"{'-':>8} {'-':>7} {'-':>9}"
        )
        print(
            f"{r['segment']:<10} {r['kind']:<4} {r['valid']!s:>5} {r['world_version']:>5} "
            f"{r['plan_ms']:8.1f} {r['time_ms']:8.1f} {r['check_ms']:8.1f} "
            f"{r['duration_s']:8.2f} {r['replans']:>7} {cart}  {','.join(r['attached']) or '-'}"
        )
    motion = join_trajectories(trajs)  # one motion, at rest where the segments meet
    edits = ", ".join(f"{k} {1e3 * v:.2f} ms" for k, v in t_edit.items())
    print(f"edits: {edits}")
    print(f"whole motion: {motion.duration:.2f} s, {len(motion.t)} samples")
    print(f"part placed at {np.round(part, 3).tolist()} (target {np.round(PLACE, 3).tolist()})")
    if args.view:
        co.view(checker, path=motion.q)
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
