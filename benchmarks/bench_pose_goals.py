"""Pose-goal planning against joint-goal planning on the perf scenes.

For every problem under ``tests/data/perf/`` (MoveIt format, the mesh arm), the
joint goal's hand pose (our FK) becomes a :class:`cspace_ompl.PoseGoal` within
1 mm / 0.01 rad. Both goals are planned with the problem's planner settings
(RRTConnect, 1 s for planning plus simplification) from the same start, with the
same seeds, interleaved (joint then pose for each seed). Every solved path is
re-checked densely with ``validate_path``, and every pose-goal final state is
checked against the pose with yourdfpy's FK (independent of ours); a failed
check stops the run (:class:`CheckFailed`). Prints success, median total time
and median set-up time (IK included) per problem and in total, and writes a
PNG figure into ``--out``.

Usage::

    python benchmarks/bench_pose_goals.py [--seeds 3] [--out benchmarks/out] [--only NAME ...]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import numpy as np
import yourdfpy

import cspace_ompl as co
from cspace_ompl.robot import Kinematics
from cspace_ompl.scene import ModelCache, load_scene, validate_path
from cspace_ompl.topology import quaternion_from_matrix, rotation_angle

ROOT = Path(__file__).resolve().parents[1]
PERF = sorted((ROOT / "tests" / "data" / "perf").glob("*_[0-9].yaml"))
LINK, POS_TOL, ORI_TOL = "hand", 1e-3, 0.01


class CheckFailed(AssertionError):
    """A solved result whose path is invalid or whose last state misses the pose."""


def _check(chk, model, ref, res, *, target, kind, name, seed) -> None:
    """Assert the result is what it claims: a valid path, and for a pose goal a last
    state within tolerance under yourdfpy's FK (independent of ours)."""
    rep = validate_path(chk, res.path)
    if not rep.valid:
        raise CheckFailed(f"{name} seed {seed} ({kind}): solved path fails validate_path")
    if kind == "pose":
        full = chk.group.full_from_group(res.path[-1])
        ref.update_cfg({n: full[i] for i, n in enumerate(model.dof_joints)})
        got = ref.get_transform(LINK, model.root)
        dp = np.linalg.norm(got[:3, 3] - target[:3, 3])
        do = rotation_angle(quaternion_from_matrix(got[:3, :3]),
                            quaternion_from_matrix(target[:3, :3]))  # fmt: skip
        if not (dp <= POS_TOL and do <= ORI_TOL):
            raise CheckFailed(f"{name} seed {seed}: final pose off by {dp:.2e} m, {do:.2e} rad")


def run(seeds: int, only=()):
    """Rows of per-problem results; each seed runs the joint goal then the pose goal
    (interleaved, so machine load hits both alike)."""
    cache = ModelCache()
    ref = None
    rows = []
    for path in PERF:
        if only and path.stem not in only:
            continue
        scene = load_scene(path, cache=cache)
        q = scene.queries[0]
        chk = scene.checker
        model = scene.model
        if ref is None:
            ref = yourdfpy.URDF.load(model.file, build_scene_graph=True, load_meshes=False)
        kin = Kinematics(model)
        target = kin.link_pose(chk.group.full_from_group(q.goal), LINK)
        goal = co.PoseGoal(LINK, target[:3, 3], quaternion_from_matrix(target[:3, :3]),
                           position_tolerance=POS_TOL, orientation_tolerance=ORI_TOL)  # fmt: skip
        row = {"problem": scene.name, "joint": [], "pose": []}
        for seed in range(1, seeds + 1):
            for kind, g in (("joint", q.goal), ("pose", goal)):
                try:
                    res = co.plan(chk, q.start, g, planner=scene.planner.name,
                                  time=scene.planner.time, seed=seed,
                                  params=scene.planner.params or None,
                                  goal_tolerance=q.tolerance)  # fmt: skip
                except co.PlanningError as exc:  # no collision-free IK solution in time
                    sys.stderr.write(f"  {scene.name} seed {seed} ({kind}): {exc}\n")
                    row[kind].append((False, scene.planner.time, scene.planner.time))
                    continue
                if res.solved:
                    _check(
                        chk, model, ref, res, target=target, kind=kind, name=scene.name, seed=seed
                    )
                setup = res.total_time_s - res.plan_time_s - res.simplify_time_s
                row[kind].append((bool(res.solved), res.total_time_s, setup))
        rows.append(row)
        sys.stderr.write(f"  {scene.name}: joint {sum(r[0] for r in row['joint'])}/{seeds}, "
                         f"pose {sum(r[0] for r in row['pose'])}/{seeds}\n")  # fmt: skip
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "out"),
                    help="directory for the PNG figure (created)")  # fmt: skip
    ap.add_argument("--only", nargs="*", default=(), help="problem names (default: all 14)")
    args = ap.parse_args()
    rows = run(args.seeds, set(args.only))
    print(f"Pose goals vs joint goals on {len(rows)} perf problems x {args.seeds} seeds "
          f"(RRTConnect, 1 s; pose within {POS_TOL * 1e3:g} mm / {ORI_TOL} rad under yourdfpy; "
          "every solved path valid under validate_path)")  # fmt: skip
    print("setup = total - planning - simplification: start/goal checks, IK, OMPL set-up")
    print(f"{'problem':20s} {'joint ok':>9s} {'joint ms':>9s} {'pose ok':>8s} {'pose ms':>8s} "
          f"{'setup j/p ms':>13s}")  # fmt: skip
    tot = {"joint": [], "pose": []}
    for r in rows:
        cells = []
        for kind in ("joint", "pose"):
            ok = sum(x[0] for x in r[kind])
            med = statistics.median(x[1] for x in r[kind]) * 1e3
            cells += [f"{ok}/{len(r[kind])}", f"{med:.1f}"]
            tot[kind] += r[kind]
        su = [statistics.median(x[2] for x in r[k]) * 1e3 for k in ("joint", "pose")]
        print(f"{r['problem']:20s} {cells[0]:>9s} {cells[1]:>9s} {cells[2]:>8s} {cells[3]:>8s} "
              f"{su[0]:6.1f}/{su[1]:<6.1f}")  # fmt: skip
    n = {k: sum(x[0] for x in v) for k, v in tot.items()}
    med = {k: statistics.median(x[1] for x in v) * 1e3 for k, v in tot.items()}
    su = {k: statistics.median(x[2] for x in v) * 1e3 for k, v in tot.items()}
    runs = len(tot["joint"])
    ok_j, ok_p = f"{n['joint']}/{runs}", f"{n['pose']}/{runs}"
    print(f"{'total':20s} {ok_j:>9s} {med['joint']:9.1f} {ok_p:>8s} {med['pose']:8.1f} "
          f"{su['joint']:6.1f}/{su['pose']:<6.1f}")  # fmt: skip
    print(f"success: joint {n['joint'] / runs:.1%}, pose {n['pose'] / runs:.1%}; "
          f"pose/joint median time ratio: {med['pose'] / med['joint']:.2f}; "
          f"target (pose success >= joint success): "
          f"{'met' if n['pose'] >= n['joint'] else 'NOT met'}")  # fmt: skip

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [r["problem"] for r in rows]
    x = np.arange(len(names))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for kind, off in (("joint", -0.2), ("pose", 0.2)):
        a1.bar(x + off, [np.mean([v[0] for v in r[kind]]) for r in rows], 0.4, label=kind)
        a2.bar(x + off, [statistics.median(v[1] for v in r[kind]) * 1e3 for r in rows], 0.4,
               label=kind)  # fmt: skip
    a1.set_ylabel("success rate")
    a2.set_ylabel("median total time (ms)")
    a2.set_xticks(x, names, rotation=45, ha="right", fontsize=8)
    a1.legend()
    a1.set_title("joint goals vs pose goals (FK of the joint goal), perf scenes")
    fig.tight_layout()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    figure = out / "pose_goals.png"
    fig.savefig(figure, dpi=120)
    print(f"figure: {figure}")


if __name__ == "__main__":
    main()
