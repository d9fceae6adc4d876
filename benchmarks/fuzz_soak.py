"""Hostile-input soak through the CLI: exit statuses, worst refusal time and memory.

Runs, each in a fresh ``cspace-ompl`` process under a 3 GB address-space cap
(``RLIMIT_AS``) and a wall-clock limit:

1. every case of the Hardening II table (``tests/hardening_cases.py``, the CI
   subset and the soak-only variants);
2. ``--n`` generated hostile inputs (``tests/hostile.py``): scene and MoveIt
   files with one value replaced by an alias bomb, a deep nest, a 5,000-digit
   integer, a huge or non-finite number, a wrong type, a duplicate key or a
   refused tag, and URDF scenes whose mesh is a bad PLY;
3. the scale rows: a real (not aliased) scene of ``--obstacles`` obstacles and
   one of ``--queries`` queries, timed, with the broad-phase build measured
   in-process.

Reports the corpus size, the exit statuses (target: only 0, 1, 2), "internal
error" and traceback counts (target: 0), the worst refusal wall time (target:
< 5 s, start-up included) and peak RSS (target: < 500 MB), and for the scale
scenes the memory per byte of scene file.

Run:  python benchmarks/fuzz_soak.py [--n 300] [--obstacles 100000] [--queries 10000] [--json]
"""

from __future__ import annotations

import argparse
import collections
import json
import random
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from hardening_cases import CASES, ROBOTS, run_cli  # noqa: E402
from hostile import (  # noqa: E402
    MOVEIT,
    bad_mesh_ply,
    hostile_yaml,
    moveit_sources,
    scene_sources,
)


def _generated(n: int, tmp: Path):
    """``(name, argv)`` of ``n`` hostile CLI inputs, reproducible (seed i)."""
    scenes = scene_sources()
    moveit = moveit_sources()
    for i in range(n):
        rng = random.Random(10_000 + i)
        d = tmp / f"g{i}"
        d.mkdir()
        kind = i % 3
        if kind == 0:
            src, doc = scenes[rng.randrange(len(scenes))]
            p = d / "s.yaml"
            p.write_text(hostile_yaml(doc, rng))
            yield f"scene:{src.name}", ["plan", str(p), "--time", "0.2"]
        elif kind == 1:
            which = sorted(moveit)[rng.randrange(len(moveit))]
            p = d / f"{which}.yaml"
            p.write_text(hostile_yaml(moveit[which], rng))
            base = which.split(".")[0]
            scene = p if which.endswith("scene") else MOVEIT / f"{base}.scene.yaml"
            request = p if which.endswith("request") else MOVEIT / f"{base}.request.yaml"
            yield (
                f"moveit:{which}",
                [
                    "plan",
                    f"{scene}:{request}",
                    "--urdf",
                    str(ROBOTS / "arm7.urdf"),
                    "--srdf",
                    str(ROBOTS / "arm7.srdf"),
                    "--time",
                    "0.2",
                ],
            )
        else:
            (d / "m.ply").write_bytes(bad_mesh_ply(rng))
            urdf = d / "r.urdf"
            urdf.write_text(
                '<robot name="r"><link name="base"/><link name="l1"><collision><geometry>'
                '<mesh filename="m.ply"/></geometry></collision></link>'
                '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
                '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/>'
                "</joint></robot>"
            )
            (d / "s.yaml").write_text(
                f"robot: {{urdf: {urdf}}}\nqueries:\n  - {{start: [0], goal: [1]}}\n"
            )
            yield "mesh:ply", ["plan", str(d / "s.yaml"), "--time", "0.2"]


def _scale_scenes(tmp: Path, n_obstacles: int, n_queries: int):
    """A real scene of many obstacles, and one of many queries (2R arm)."""
    rng = random.Random(5)
    lines = [f"robot: {{urdf: {ROBOTS / 'planar_2r.urdf'}}}", "obstacles:"]
    for i in range(n_obstacles):
        x, y = rng.uniform(3, 50), rng.uniform(-50, 50)
        lines.append(
            f"  - {{name: o{i}, type: sphere, radius: 0.05, pose: {{xyz: [{x:.3f}, {y:.3f}, 0]}}}}"
        )
    lines += ["queries:", "  - {start: [0, 0], goal: [1, 1]}"]
    many_obs = tmp / "obstacles.yaml"
    many_obs.write_text("\n".join(lines) + "\n")
    lines = [f"robot: {{urdf: {ROBOTS / 'planar_2r.urdf'}}}", "planner: {time: 0.05}", "queries:"]
    for i in range(n_queries):
        a, b = rng.uniform(-3, 3), rng.uniform(-3, 3)
        lines.append(f"  - {{name: q{i}, start: [0, 0], goal: [{a:.3f}, {b:.3f}]}}")
    many_q = tmp / "queries.yaml"
    many_q.write_text("\n".join(lines) + "\n")
    return many_obs, many_q


def _broad_phase(n: int) -> dict:
    """Build time and one collide query of FCL's dynamic AABB tree at ``n`` obstacles."""
    import numpy as np

    from cspace_ompl.collision import Obstacle, World

    rng = np.random.default_rng(0)
    obs = []
    for i in range(n):
        pose = np.eye(4)
        pose[:3, 3] = rng.uniform(-50, 50, 3)
        obs.append(Obstacle(f"o{i}", "sphere", (0.05,), pose))
    t0 = time.perf_counter()
    world = World(obs)
    build_world = time.perf_counter() - t0
    t0 = time.perf_counter()
    manager = world.manager  # built on first use: FCL objects for all obstacles, the tree
    build = time.perf_counter() - t0
    import fcl

    probe = fcl.CollisionObject(fcl.Sphere(1.0), fcl.Transform())
    t0 = time.perf_counter()
    reps = 1000
    for _ in range(reps):
        manager.collide(probe, fcl.CollisionData(), fcl.defaultCollisionCallback)
    query = (time.perf_counter() - t0) / reps
    return {
        "obstacles": n,
        "world_s": round(build_world, 3),
        "build_s": round(build, 3),
        "collide_us": round(query * 1e6, 2),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300, help="generated hostile inputs")
    ap.add_argument("--obstacles", type=int, default=100_000)
    ap.add_argument("--queries", type=int, default=10_000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="fuzz_soak_"))
    runs = []
    for case in CASES:
        d = tmp / case.name
        d.mkdir()
        o = run_cli(case.build(d), env=case.env, timeout=120)
        runs.append(("table:" + case.name, o, case.exits))
        print(
            f"[table] {case.name}: exit {o.status}, {o.wall_s:.2f} s, {o.peak_rss_mb:.0f} MB",
            file=sys.stderr,
        )
    for k, (name, argv) in enumerate(_generated(args.n, tmp)):
        o = run_cli(argv, timeout=120)
        runs.append((name, o, (0, 1, 2)))
        if k % 25 == 0:
            print(f"[generated] {k}/{args.n}", file=sys.stderr)
    by_status = collections.Counter(o.status for _, o, _ in runs)
    internal = sum("internal error" in (o.stdout + o.stderr) for _, o, _ in runs)
    tracebacks = sum("Traceback" in (o.stdout + o.stderr) for _, o, _ in runs)
    bad_exit = [n for n, o, _ in runs if o.status not in (0, 1, 2)]
    wrong = [n for n, o, ex in runs if o.status not in ex]
    refusals = [(n, o) for n, o, _ in runs if o.status == 2]
    worst_t = max(refusals, key=lambda r: r[1].wall_s)
    worst_m = max(refusals, key=lambda r: r[1].peak_rss_mb)
    over_5s = [n for n, o in refusals if o.wall_s > 5.0]
    over_500 = [n for n, o in refusals if o.peak_rss_mb > 500]

    many_obs, many_q = _scale_scenes(tmp, args.obstacles, args.queries)
    base = run_cli(["plan", str(ROOT / "tests" / "data" / "scenes" / "2r_empty.yaml")])
    scale = {}
    for label, p in (("obstacles", many_obs), ("queries", many_q)):
        o = run_cli(["plan", str(p), "--json"], timeout=900)
        size_mb = p.stat().st_size / 2**20
        extra = o.peak_rss_mb - base.peak_rss_mb
        scale[label] = {
            "count": args.obstacles if label == "obstacles" else args.queries,
            "file_mb": round(size_mb, 2),
            "exit": o.status,
            "wall_s": round(o.wall_s, 2),
            "peak_rss_mb": round(o.peak_rss_mb, 1),
            "rss_over_2r_baseline_mb": round(extra, 1),
            "memory_per_file_byte": round(extra / size_mb, 1) if size_mb else None,
            "last_line": (o.stderr.strip().splitlines() or [""])[-1][:200],
        }
    report = {
        "corpus": len(runs),
        "table_cases": len(CASES),
        "generated": args.n,
        "exit_statuses": dict(sorted(by_status.items())),
        "exits_outside_0_1_2": bad_exit,
        "unexpected_exit": wrong,
        "internal_errors": internal,
        "tracebacks": tracebacks,
        "refusals": len(refusals),
        "worst_refusal_s": {"case": worst_t[0], "wall_s": round(worst_t[1].wall_s, 2)},
        "worst_refusal_rss": {"case": worst_m[0], "peak_rss_mb": round(worst_m[1].peak_rss_mb, 1)},
        "refusals_over_5s": over_5s,
        "refusals_over_500mb": over_500,
        "scale": scale,
        "broad_phase": _broad_phase(args.obstacles),
    }
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for k, v in report.items():
            print(f"{k}: {v}")
    ok = not (bad_exit or wrong or internal or tracebacks)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
