"""IK success rate and time on random reachable poses, per robot.

A reachable pose is the FK of a random configuration that is free of
self-collision (``RobotChecker`` without obstacles). Each pose is solved with
:func:`cspace_ompl.ik.ik` from the robot's default configuration (plus random
restarts), and the answer is checked with an independent FK: yourdfpy for
fixed-base robots, and for planar/floating bases (which yourdfpy holds fixed)
yourdfpy composed with the base's SE(2)/SE(3) group element. Success means the
checked pose is within 1 mm and 0.01 rad.

Robots: the 7-DoF arm, the UR-style 6R arm (±2π joints), its continuous twin,
and the mobile manipulator (SE(2) base). Times include building the solver for
each call, as a user calling ``ik()`` pays it.

Usage::

    python benchmarks/bench_ik.py [--poses 1000] [--out benchmarks/out]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import yourdfpy

from cspace_ompl.collision import RobotChecker
from cspace_ompl.ik import IkSolver, PoseTarget, ik
from cspace_ompl.robot import Kinematics, load_robot
from cspace_ompl.topology import matrix_from_se3, quaternion_from_matrix, rotation_angle

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
WS = [[-2.0, -2.0, 0.0], [2.0, 2.0, 2.0]]
CASES = [  # (label, file, link, load keywords)
    ("arm7 (I^8)", "arm7.urdf", "hand", {}),
    ("ur6 (I^6, ±2π)", "ur6.urdf", "tool0", {}),
    ("ur6_continuous (T^5 × I)", "ur6_continuous.urdf", "tool0", {}),
    ("mobile_manipulator (SE(2) × S¹ × I³)", "mobile_manipulator.urdf", "gripper",
     {"workspace": WS}),
]  # fmt: skip
POS_TOL, ORI_TOL = 1e-3, 0.01


def _se2(x, y, yaw):
    m = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:2, 3] = x, y
    return m


def reference_pose(model, ref, q_full, link):
    base, cfg = np.eye(4), {}
    for comp, sl in zip(model.spec.components, model.spec.slices):
        j = model.joint_by_name[comp.name]
        v = q_full[sl]
        if j.type == "planar":
            base = j.origin @ _se2(*v) @ np.linalg.inv(j.origin)
        elif j.type == "floating":
            base = j.origin @ matrix_from_se3(v) @ np.linalg.inv(j.origin)
        else:
            cfg[comp.name] = float(v[0])
    ref.update_cfg(cfg)
    return base @ ref.get_transform(link, model.root)


def run_case(file, link, kw, n, rng):
    model = load_robot(ROBOTS / file, **kw)
    checker = RobotChecker(model)
    kin = Kinematics(model)
    ref = yourdfpy.URDF.load(str(ROBOTS / file), build_scene_graph=True, load_meshes=False)
    ik(model, link, kin.link_pose(model.default_config(), link), rng=0)  # load the kernels
    times, reuse, ok, attempts = [], [], 0, []
    solver = None  # one IkSolver re-aimed with set_target (the reusable path)
    done = 0
    while done < n:
        q = model.spec.sample(rng)
        if not checker.is_valid(q):
            continue
        goal = kin.link_pose(q, link)
        t0 = time.perf_counter()
        res = ik(model, link, goal, rng=done)
        times.append(time.perf_counter() - t0)
        attempts.append(res.attempts)
        target = PoseTarget(link, goal[:3, 3], quaternion_from_matrix(goal[:3, :3]))
        t0 = time.perf_counter()
        if solver is None:
            solver = IkSolver(model, target)
        else:
            solver.set_target(target)
        res2 = solver.solve(rng=np.random.default_rng(done))
        reuse.append(time.perf_counter() - t0)
        assert res2.success == res.success  # same seeds, same answer
        if res.success:
            got = reference_pose(model, ref, res.solutions[0].q_full, link)
            dp = np.linalg.norm(got[:3, 3] - goal[:3, 3])
            do = rotation_angle(
                quaternion_from_matrix(got[:3, :3]), quaternion_from_matrix(goal[:3, :3])
            )
            ok += bool(dp <= POS_TOL and do <= ORI_TOL)
        done += 1
        if done % 200 == 0:
            print(f"  {file}: {done}/{n}", file=sys.stderr)
    return np.array(times), ok, np.array(attempts), np.array(reuse)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "out"),
                    help="directory for the PNG of the time distributions (created)")  # fmt: skip
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    rows, data = [], []
    for label, file, link, kw in CASES:
        times, ok, att, reuse = run_case(file, link, kw, args.poses, rng)
        rows.append((label, ok / len(times), np.median(times) * 1e3, np.percentile(times, 95) * 1e3,
                     times.max() * 1e3, np.mean(att), np.median(reuse) * 1e3))  # fmt: skip
        data.append((label, times))
    print(f"IK on {args.poses} random reachable poses per robot (success: 1 mm / 0.01 rad "
          "under yourdfpy / group-product FK)")  # fmt: skip
    print("reuse: one IkSolver re-aimed with set_target, same seeds (ik() builds one per call)")
    print(f"{'robot':40s} {'success':>8s} {'median ms':>10s} {'p95 ms':>8s} {'max ms':>8s} "
          f"{'seeds':>6s} {'reuse ms':>9s} {'ratio':>6s}")  # fmt: skip
    for label, rate, med, p95, mx, att, reu in rows:
        print(f"{label:40s} {rate:8.1%} {med:10.2f} {p95:8.2f} {mx:8.1f} {att:6.2f} "
              f"{reu:9.2f} {reu / med:6.2f}")  # fmt: skip
    verdict = "met" if all(r[1] >= 0.99 and r[2] <= 5.0 for r in rows) else "NOT met"
    print(f"targets (>= 99% success, median <= 5 ms on every robot): {verdict}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    bins = np.logspace(-1, 2.5, 50)
    for label, times in data:
        ax.hist(times * 1e3, bins=bins, histtype="step", label=label)
    ax.set_xscale("log")
    ax.set_xlabel("time per pose (ms)")
    ax.set_ylabel("poses")
    ax.axvline(5.0, color="k", ls=":", lw=1)
    ax.legend(fontsize=8)
    ax.set_title("cspace_ompl IK: time per reachable pose")
    fig.tight_layout()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "ik_times.png", dpi=120)
    print(f"figure: {out / 'ik_times.png'}")


if __name__ == "__main__":
    main()
