"""Write the performance scene set: the mesh-link 7-DoF arm in 7 MoveIt-format scenes.

Families like the common benchmark sets: a table with objects on it, reaching under
a table, into a box, three bookshelves (small, tall, thin) and a cage of bars. As in
MotionBenchMaker, every query starts from the arm's neutral "ready" pose (from the
SRDF) and ends at a goal found by seeded sampling: a valid configuration with the
hand in one of the scene's two target regions, such that the straight joint-space
line from the start collides, so planning is needed.

Writes, under tests/data/perf/: ``<scene>.scene.yaml`` (PlanningScene),
``<scene>_<k>.request.yaml`` (MotionPlanRequest) and ``<scene>_<k>.yaml`` (a project
scene with a ``moveit:`` block, for ``cspace-ompl plan`` and ``cspace-ompl perf``).

Run:  python examples/perf/generate_perf_scenes.py [--out DIR] [--scene NAME ...]
(default: every scene, into tests/data/perf/). The files are the same on every run,
so ``--out`` elsewhere and a diff check them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "tests" / "data" / "perf"
URDF = ROOT / "robots" / "arm7_mesh.urdf"
SRDF = ROOT / "robots" / "arm7_mesh.srdf"
JOINTS = [f"joint{i}" for i in range(1, 8)]


def box(name, size, xyz):
    return ("box", name, list(size), list(xyz))


def cyl(name, radius, height, xyz):
    return ("cylinder", name, [height, radius], list(xyz))  # MoveIt: [height, radius]


def table(x0, x1, y0, y1, top, legs=True):
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    parts = [box("top", (x1 - x0, y1 - y0, 0.04), (cx, cy, top - 0.02))]
    if legs:
        for i, (lx, ly) in enumerate(
            [
                (x0 + 0.03, y0 + 0.03),
                (x0 + 0.03, y1 - 0.03),
                (x1 - 0.03, y0 + 0.03),
                (x1 - 0.03, y1 - 0.03),
            ]
        ):
            parts.append(cyl(f"leg{i}", 0.02, top - 0.04, (lx, ly, (top - 0.04) / 2)))
    return parts


def shelf(x_front, width, depth, height, boards, y=0.0):
    xb = x_front + depth
    parts = [
        box("back", (0.02, width, height), (xb, y, height / 2)),
        box("left", (depth, 0.02, height), (x_front + depth / 2, y + width / 2, height / 2)),
        box("right", (depth, 0.02, height), (x_front + depth / 2, y - width / 2, height / 2)),
    ]
    for i, z in enumerate(boards):
        parts.append(box(f"board{i}", (depth, width, 0.02), (x_front + depth / 2, y, z)))
    return parts


SCENES = {
    # name: (objects, [(region A lo, hi), (region B lo, hi)] for the hand position)
    "table_objects": (
        [
            *table(0.35, 0.85, -0.5, 0.5, 0.25),
            box("crate", (0.12, 0.2, 0.2), (0.55, 0.0, 0.35)),
            cyl("bottle", 0.035, 0.25, (0.5, 0.25, 0.375)),
            cyl("can", 0.04, 0.12, (0.65, -0.22, 0.31)),
            box("book", (0.2, 0.15, 0.05), (0.7, 0.15, 0.275)),
        ],
        [((0.45, 0.1, 0.32), (0.65, 0.35, 0.42)), ((0.45, -0.35, 0.32), (0.65, -0.1, 0.42))],
    ),
    "under_table": (
        table(0.38, 0.88, -0.45, 0.45, 0.42),
        [((0.45, -0.2, 0.1), (0.7, 0.2, 0.26)), ((0.45, -0.2, 0.55), (0.7, 0.2, 0.75))],
    ),
    "box": (
        [
            box("bottom", (0.36, 0.36, 0.02), (0.55, 0.0, 0.01)),
            box("wall_n", (0.36, 0.02, 0.28), (0.55, 0.18, 0.14)),
            box("wall_s", (0.36, 0.02, 0.28), (0.55, -0.18, 0.14)),
            box("wall_e", (0.02, 0.36, 0.28), (0.73, 0.0, 0.14)),
            box("wall_w", (0.02, 0.36, 0.28), (0.37, 0.0, 0.14)),
        ],
        [((0.47, -0.08, 0.1), (0.63, 0.08, 0.22)), ((0.2, 0.35, 0.3), (0.5, 0.6, 0.6))],
    ),
    "bookshelf_small": (
        shelf(0.45, 0.6, 0.3, 0.6, [0.02, 0.3, 0.58]),
        [((0.5, -0.2, 0.1), (0.62, 0.2, 0.24)), ((0.5, -0.2, 0.38), (0.62, 0.2, 0.52))],
    ),
    "bookshelf_tall": (
        shelf(0.45, 0.5, 0.28, 1.2, [0.02, 0.3, 0.58, 0.86, 1.18]),
        [((0.5, -0.15, 0.38), (0.6, 0.15, 0.5)), ((0.5, -0.15, 0.66), (0.6, 0.15, 0.8))],
    ),
    "bookshelf_thin": (
        shelf(0.45, 0.3, 0.3, 1.0, [0.02, 0.34, 0.66, 0.98]),
        [((0.5, -0.06, 0.14), (0.62, 0.06, 0.28)), ((0.5, -0.06, 0.46), (0.62, 0.06, 0.6))],
    ),
    "cage": (
        [
            cyl(f"bar{i}", 0.012, 0.6, (0.7 + 0.24 * np.cos(a), 0.24 * np.sin(a), 0.3))
            for i, a in enumerate(np.linspace(0, 2 * np.pi, 9)[:-1] + np.pi / 8)
        ]
        + [
            box("roof", (0.54, 0.54, 0.02), (0.7, 0.0, 0.61)),
            box("floor", (0.54, 0.54, 0.02), (0.7, 0.0, 0.01)),
        ],
        [((0.62, -0.08, 0.15), (0.78, 0.08, 0.45)), ((0.62, -0.08, 0.15), (0.78, 0.08, 0.45))],
    ),
}


def fmt(v) -> str:
    return "[" + ", ".join(f"{float(x):.6g}" for x in v) + "]"


def scene_yaml(name, objects) -> str:
    lines = [
        f"# Performance scene '{name}' for the mesh-link 7-DoF arm (robots/arm7_mesh.urdf).",
        "# Written by examples/perf/generate_perf_scenes.py; MoveIt PlanningScene layout.",
        f"name: {name}",
        "robot_model_name: arm7",
        "world:",
        "  collision_objects:",
    ]
    for kind, oname, dims, xyz in objects:
        lines += [
            f"    - id: {oname}",
            "      header: {frame_id: link0}",
            f"      primitives: [{{type: {kind}, dimensions: {fmt(dims)}}}]",
            f"      primitive_poses: [{{position: {fmt(xyz)}, orientation: [0, 0, 0, 1]}}]",
        ]
    return "\n".join(lines) + "\n"


def request_yaml(name, k, start, goal) -> str:
    lines = [
        f"# Query {k} of '{name}': the straight joint-space line collides.",
        "start_state:",
        "  joint_state:",
        f"    name: [{', '.join(JOINTS)}]",
        f"    position: {fmt(start)}",
        "goal_constraints:",
        "  - joint_constraints:",
    ]
    for j, v in zip(JOINTS, goal):
        lines.append(
            f"      - {{joint_name: {j}, position: {v:.6g}, tolerance_above: 0.001, "
            "tolerance_below: 0.001}"
        )
    lines += ["group_name: arm", "planner_id: RRTConnect", "allowed_planning_time: 1.0"]
    return "\n".join(lines) + "\n"


def wrapper_yaml(name, k) -> str:
    # No planner params: perf measures the defaults a user gets (the robot-derived
    # RRTConnect range of cspace_ompl.planning._defaults); `cspace-ompl perf` adds a
    # `range: 1` run for comparison.
    return (
        f"# Performance problem {name} #{k} (MoveIt format).\n"
        f"name: {name}_{k}\nmoveit:\n  scene: {name}.scene.yaml\n"
        f"  request: {name}_{k}.request.yaml\n  urdf: ../../../robots/arm7_mesh.urdf\n"
        "  srdf: ../../../robots/arm7_mesh.srdf\n  package_roots: [../../../robots]\n"
        "planner: {name: RRTConnect, time: 1.0, seed: 1}\n"
    )


def sample(chk, rng, name, region):
    """A valid configuration with the hand inside ``region`` (lo, hi corners)."""
    lo, hi = map(np.asarray, region)
    for _ in range(200000):
        q = chk.spec.sample(rng)
        hand = chk.kin.link_pose(chk.group.full_from_group(q), "hand")[:3, 3]
        if np.all(hand >= lo) and np.all(hand <= hi) and chk.is_valid(q):
            return q
    raise RuntimeError(f"{name}: no valid configuration with the hand in {region}")


def main(out: Path = OUT, only: list[str] | None = None) -> None:
    from cspace_ompl.collision import RobotChecker, World
    from cspace_ompl.robot import load_robot
    from cspace_ompl.scene._moveit import load_planning_scene

    out.mkdir(parents=True, exist_ok=True)
    model = load_robot(URDF, package_roots=[ROOT / "robots"])
    for name, (objects, regions) in SCENES.items():
        if only and name not in only:
            continue
        path = out / f"{name}.scene.yaml"
        path.write_text(scene_yaml(name, objects))
        ps = load_planning_scene(path, model=model)
        chk = RobotChecker(
            model, World(ps.obstacles), joints=JOINTS, srdf=SRDF, fixed={"finger_joint1": 0.0}
        )
        rng = np.random.default_rng(sum(map(ord, name)))

        from cspace_ompl.robot import parse_srdf

        ready_values = parse_srdf(SRDF).state("arm", "ready")
        ready = np.array([ready_values[j] for j in JOINTS])
        if not chk.is_valid(ready):
            raise RuntimeError(f"{name}: the ready pose collides: {chk.explain(ready)}")
        found = 0
        while found < 2:
            a, b = ready, sample(chk, rng, name, regions[found % 2])
            if chk.check_motion(a, b):
                continue
            found += 1
            (out / f"{name}_{found}.request.yaml").write_text(request_yaml(name, found, a, b))
            (out / f"{name}_{found}.yaml").write_text(wrapper_yaml(name, found))
            print(
                f"{name} #{found}: start {np.round(a, 3).tolist()} goal {np.round(b, 3).tolist()}"
            )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT, help="output folder (created)")
    parser.add_argument(
        "--scene", action="append", choices=sorted(SCENES), help="only this scene (repeatable)"
    )
    args = parser.parse_args()
    main(args.out, args.scene)
