"""Memory and load time of large scene files, per byte of file (Hardening II target: < 20x).

For each size (``--sizes``, default 1e3, 1e4, 1e5) and each format (``project``:
the project's scene format on the planar 2R robot; ``terse``: the same with
3-decimal positions, no orientations and preset sizes, fewer bytes per obstacle;
``moveit``: a MoveIt PlanningScene + request on ``arm7``), writes a scene of
that many box, sphere and cylinder obstacles (a third each, random sizes,
positions and orientations, seed 0) into a temporary directory, then in a fresh Python process:

1. loads it (``load_scene`` or ``load_moveit_problem``: YAML, obstacles, world,
   checker, fast path);
2. checks ``--states`` random states and ``--edges`` random edges with the real
   checker (so the lazily built FCL objects are counted);

and reports the load time (wall, and CPU: the machine may be shared), the peak RSS of that process
(``getrusage(RUSAGE_SELF).ru_maxrss`` at exit, i.e. what a parent reads from
``RUSAGE_CHILDREN``), the peak above the robot-only baseline (the same problem
with no obstacles, measured the same way in its own fresh process), the file
size and the ratio ``(peak - baseline) / file size``.

Run:  python benchmarks/bench_scene_memory.py [--sizes 1000 10000 100000] [--json]
      python benchmarks/bench_scene_memory.py --breakdown 100000   # tracemalloc, in-process
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
MOVEIT = ROOT / "tests" / "data" / "moveit"
KINDS = ("box", "sphere", "cylinder")
#: The 1e5-obstacle files pass the default ``max_yaml_mb`` (16) and ``max_yaml_nodes``
#: (2e6) caps, which refuse them with the limit named; raised here the documented way.
#: The JIT kernels always (an ahead-of-time build appearing in the shared cache
#: between two runs would change the baseline by the ~40 MB numba costs).
LIMITS = {
    "CSPACE_OMPL_MAX_YAML_MB": "64",
    "CSPACE_OMPL_MAX_YAML_NODES": "10000000",
    "CSPACE_OMPL_AOT": "off",
}


def _obstacle_rows(n: int, seed: int = 0):
    """``(kind, dims, xyz, quat xyzw)`` of ``n`` obstacles away from the robots' bases."""
    rng = np.random.default_rng(seed)
    xyz = rng.uniform([-30, -30, -5], [30, 30, 5], size=(n, 3))
    near = np.linalg.norm(xyz[:, :2], axis=1) < 3  # keep the start and goal free
    xyz[near, :2] += 6 * np.sign(xyz[near, :2] + 1e-9)
    quat = rng.normal(size=(n, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    dims = rng.uniform(0.05, 0.6, size=(n, 3))
    for i in range(n):
        yield KINDS[i % 3], dims[i], xyz[i], quat[i]


def _f(x) -> str:
    return f"{float(x):.6g}"


def write_project_scene(path: Path, n: int, terse: bool = False) -> None:
    """A project-format scene: the planar 2R robot and ``n`` obstacles.

    ``terse``: positions with 3 decimals and no orientation, sizes from three
    presets (fewer bytes per obstacle, so a harder memory-per-byte case).
    """
    lines = [f"robot: {{urdf: {ROBOTS / 'planar_2r.urdf'}}}", "obstacles:"]
    for i, (kind, d, p, q) in enumerate(_obstacle_rows(n)):
        if terse:
            d = np.full(3, (0.1, 0.2, 0.3)[(i // 3) % 3])
            pose = f"pose: {{xyz: [{p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}]}}"
        else:
            q = ", ".join(map(_f, q))
            pose = f"pose: {{xyz: [{_f(p[0])}, {_f(p[1])}, {_f(p[2])}], quat: [{q}]}}"
        if kind == "box":
            shape = f"size: [{_f(d[0])}, {_f(d[1])}, {_f(d[2])}]"
        elif kind == "sphere":
            shape = f"radius: {_f(d[0])}"
        else:
            shape = f"radius: {_f(d[0])}, length: {_f(d[1])}"
        lines.append(f"  - {{name: o{i}, type: {kind}, {shape}, {pose}}}")
    if n == 0:
        lines[-1] = "obstacles: []"
    lines.append("queries:\n  - {name: q, start: [0, 0], goal: [1, 1]}")
    path.write_text("\n".join(lines) + "\n")


def write_moveit_scene(path: Path, n: int) -> None:
    """A MoveIt PlanningScene for ``arm7``: the shipped shelf's header, ``n`` objects."""
    head = (MOVEIT / "shelf.scene.yaml").read_text().split("world:")[0]
    lines = [head.rstrip("\n"), "world:", "  collision_objects:"]
    for i, (kind, d, p, q) in enumerate(_obstacle_rows(n)):
        dims = {"box": d, "sphere": d[:1], "cylinder": d[1::-1]}[kind]  # cylinder: [h, r]
        lines += [
            f"    - id: o{i}",
            "      header: {frame_id: link0}",
            f"      primitives: [{{type: {kind}, dimensions: [{', '.join(map(_f, dims))}]}}]",
            f"      primitive_poses: [{{position: [{', '.join(map(_f, p))}], "
            f"orientation: [{', '.join(map(_f, q))}]}}]",
        ]
    if n == 0:
        lines[-1] = "  collision_objects: []"
    path.write_text("\n".join(lines) + "\n")


_CHILD = r"""
import json, resource, sys, time
import numpy as np
fmt, scene, request, n_states, n_edges = sys.argv[1:6]
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
c0 = cpu()
t0 = time.perf_counter()
if fmt in ("project", "terse"):
    from cspace_ompl.scene import load_scene
    sc = load_scene(scene)
else:
    from cspace_ompl.scene import load_moveit_problem
    sc = load_moveit_problem(scene, request, urdf=sys.argv[6], srdf=sys.argv[7])
t_load = time.perf_counter() - t0
cpu_load = cpu() - c0
chk = sc.checker
rng = np.random.default_rng(1)
Q = chk.spec.sample(rng, int(n_states))
t0 = time.perf_counter()
valid = [chk.is_valid(q) for q in Q]
edges = [chk.check_motion(Q[i], Q[i + 1]) for i in range(min(int(n_edges), len(Q) - 1))]
t_check = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"load_s": t_load, "load_cpu_s": cpu_load, "check_s": t_check, "peak_mb": peak,
                  "obstacles": len(chk.world), "valid": int(sum(valid)),
                  "free_edges": int(sum(edges))}))
"""


def measure(fmt: str, scene: Path, request: Path | None, states: int, edges: int) -> dict:
    """Run the load and the checks in a fresh process; its figures as a dict."""
    cmd = [sys.executable, "-c", _CHILD, fmt, str(scene), str(request), str(states), str(edges)]
    cmd += [str(ROBOTS / "arm7.urdf"), str(ROBOTS / "arm7.srdf")]
    env = {**os.environ, **LIMITS}
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=900, env=env)
    if out.returncode != 0:
        raise SystemExit(f"child failed ({out.returncode}):\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def write(fmt: str, tmp: Path, n: int) -> tuple[Path, Path | None]:
    if fmt in ("project", "terse"):
        p = tmp / f"{fmt}_{n}.yaml"
        write_project_scene(p, n, terse=fmt == "terse")
        return p, None
    p = tmp / f"moveit_{n}.scene.yaml"
    write_moveit_scene(p, n)
    r = tmp / "moveit.request.yaml"
    r.write_text((MOVEIT / "shelf.request.yaml").read_text())
    return p, r


def breakdown(n: int, fmt: str) -> None:
    """tracemalloc snapshot after loading: the largest allocation sites."""
    import tracemalloc

    os.environ.update(LIMITS)
    with tempfile.TemporaryDirectory() as td:
        scene, request = write(fmt, Path(td), n)
        tracemalloc.start(1)
        t0 = time.perf_counter()
        if fmt in ("project", "terse"):
            from cspace_ompl.scene import load_scene

            sc = load_scene(scene)
        else:
            from cspace_ompl.scene import load_moveit_problem

            sc = load_moveit_problem(
                scene, request, urdf=ROBOTS / "arm7.urdf", srdf=ROBOTS / "arm7.srdf"
            )
        cur, peak = tracemalloc.get_traced_memory()
        print(
            f"load {time.perf_counter() - t0:.2f} s; Python heap now {cur / 2**20:.1f} MB, "
            f"peak {peak / 2**20:.1f} MB (file {scene.stat().st_size / 2**20:.2f} MB)"
        )
        for st in tracemalloc.take_snapshot().statistics("lineno")[:15]:
            print(f"  {st.size / 2**20:7.2f} MB  {st.count:8d}  {st.traceback}")
        del sc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 10_000, 100_000])
    ap.add_argument("--formats", nargs="+", default=["project", "terse", "moveit"])
    ap.add_argument("--states", type=int, default=500)
    ap.add_argument("--edges", type=int, default=100)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--breakdown", type=int, metavar="N")
    args = ap.parse_args()
    if args.breakdown:
        for fmt in args.formats:
            breakdown(args.breakdown, fmt)
        return
    rows = []
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        for fmt in args.formats:
            scene, request = write(fmt, tmp, 0)
            measure(fmt, scene, request, args.states, args.edges)  # warm the on-disk caches
            runs = [measure(fmt, scene, request, args.states, args.edges) for _ in range(3)]
            base = sorted(runs, key=lambda r: r["peak_mb"])[1]  # the median of three
            print(
                f"{fmt}: robot-only baseline {base['peak_mb']:.0f} MB, load {base['load_s']:.2f} s",
                file=sys.stderr,
            )
            for n in args.sizes:
                scene, request = write(fmt, tmp, n)
                size_mb = scene.stat().st_size / 2**20
                m = measure(fmt, scene, request, args.states, args.edges)
                above = m["peak_mb"] - base["peak_mb"]
                row = {
                    "format": fmt,
                    "obstacles": n,
                    "file_mb": round(size_mb, 3),
                    "load_s": round(m["load_s"], 2),
                    "load_cpu_s": round(m["load_cpu_s"], 2),
                    "check_s": round(m["check_s"], 2),
                    "peak_mb": round(m["peak_mb"], 1),
                    "baseline_mb": round(base["peak_mb"], 1),
                    "above_mb": round(above, 1),
                    "ratio": round(above / size_mb, 1) if size_mb else math.nan,
                    "valid": m["valid"],
                    "free_edges": m["free_edges"],
                }
                rows.append(row)
                print(
                    f"{fmt:8s} {n:>7,d} obstacles: file {size_mb:6.2f} MB, "
                    f"load {m['load_s']:6.2f} s ({m['load_cpu_s']:6.2f} s CPU), "
                    f"peak {m['peak_mb']:6.0f} MB, {above:6.1f} MB above baseline = "
                    f"{row['ratio']:5.1f}x the file",
                    file=sys.stderr,
                )
    if args.json:
        print(json.dumps(rows, indent=1))
    worst = max(r["ratio"] for r in rows)
    print(f"worst ratio {worst:.1f}x (target < 20x)")


if __name__ == "__main__":
    main()
