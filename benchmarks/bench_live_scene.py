"""Live planning scene: the cost of one world edit or attachment, against a rebuild.

On the shipped 7-DoF mesh arm (``robots/arm7_mesh.urdf``) among ``--obstacles`` boxes
(default 1,000: small boxes spread around the arm, a few hundred within its reach), in
one process:

* **edit + next check** -- ``World.move`` / ``World.add`` / ``World.remove`` of one box,
  then one ``is_valid`` at a random configuration (the checker takes the edit in at that
  check: the box's fast-path rows, bounds and ACM column). Median over ``--reps``
  edits, each with a fresh random box pose and state;
* **the check alone** -- the same ``is_valid`` with no edit before it;
* **rebuild + check** -- what an edit cost before: a new ``World`` of the same obstacles
  and a new ``RobotChecker`` (robot model and self pairs from the on-disk cache, as a
  second load has them), then the same check. Median over ``--rebuilds``;
* **attach / detach** -- ``RobotChecker.attach`` of a primitive (a box held by the hand,
  ``pose_in_link``) and ``detach`` (dropped), and of a mesh (an icosphere of
  ``--mesh-faces`` faces, about), each followed by one check.

Prints each median (ms), the ratio rebuild / edit and the targets (edit + check <= 1 ms,
ratio >= 20x, attach/detach of a primitive <= 1 ms), with the CPU time of attach and
detach beside the wall time (the machine is shared) and the load average. Verdicts are
compared with a checker built from scratch on the edited world at the end (they must
agree).

Run:  python benchmarks/bench_live_scene.py [--obstacles 1000] [--reps 300] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"


def _boxes(rng, n: int):
    from cspace_ompl.collision import Obstacle

    out = []
    for i in range(n):
        out.append(Obstacle(f"b{i}", "box", (0.04, 0.04, 0.04), _pose(rng)))
    return out


def _pose(rng) -> np.ndarray:
    """A random place around the arm: 0.5-3 m from its base axis, 0-1.5 m high."""
    r = rng.uniform(0.5, 3.0)
    a = rng.uniform(-np.pi, np.pi)
    T = np.eye(4)
    T[:3, 3] = (r * np.cos(a), r * np.sin(a), rng.uniform(0.0, 1.5))
    return T


def _median_ms(ts) -> float:
    return 1e3 * float(np.median(ts))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--obstacles", type=int, default=1000)
    p.add_argument("--reps", type=int, default=300)
    p.add_argument("--rebuilds", type=int, default=15)
    p.add_argument("--mesh-faces", type=int, default=1280)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)

    from cspace_ompl.collision import Obstacle, RobotChecker, World
    from cspace_ompl.robot import load_robot

    rng = np.random.default_rng(0)
    model = load_robot(ROBOTS / "arm7_mesh.urdf")
    srdf = ROBOTS / "arm7_mesh.srdf"
    obstacles = _boxes(rng, args.obstacles)
    world = World(obstacles)
    chk = RobotChecker(model, world, srdf=srdf)
    lo, hi = chk.spec.coordinate_bounds()
    states = rng.uniform(lo, hi, size=(4096, chk.spec.n_coords))
    for q in states[:50]:  # compile / load the kernels, warm the caches
        chk.is_valid(q)
    pick = iter(range(10**9))

    def state():
        return states[next(pick) % len(states)]

    # -- the check alone, and edit + check --------------------------------------------
    alone = []
    for _ in range(args.reps):
        q = state()
        t0 = time.perf_counter()
        chk.is_valid(q)
        alone.append(time.perf_counter() - t0)
    edits = {"move": [], "add": [], "remove": []}
    for k in range(args.reps):
        name = world.names[int(rng.integers(len(world)))]
        T, q = _pose(rng), state()
        t0 = time.perf_counter()
        world.move(name, T)
        chk.is_valid(q)
        edits["move"].append(time.perf_counter() - t0)
        ob = Obstacle(f"new{k}", "box", (0.04, 0.04, 0.04), _pose(rng))
        q = state()
        t0 = time.perf_counter()
        world.add(ob)
        chk.is_valid(q)
        edits["add"].append(time.perf_counter() - t0)
        q = state()
        t0 = time.perf_counter()
        world.remove(f"new{k}")
        chk.is_valid(q)
        edits["remove"].append(time.perf_counter() - t0)
    # -- rebuild + check --------------------------------------------------------------
    rebuild = []
    for _ in range(args.rebuilds):
        q = state()
        t0 = time.perf_counter()
        fresh = RobotChecker(model, World(list(world.obstacles)), srdf=srdf)
        fresh.is_valid(q)
        rebuild.append(time.perf_counter() - t0)
    # -- attach / detach --------------------------------------------------------------
    import trimesh

    in_hand = np.eye(4)
    in_hand[2, 3] = 0.12
    sub = max(1, round(np.log(max(args.mesh_faces, 20) / 20) / np.log(4)))
    ico = trimesh.creation.icosphere(subdivisions=sub, radius=0.04)
    shapes = {
        "primitive": Obstacle("held", "box", (0.04, 0.04, 0.10)),
        "mesh": Obstacle("held", "mesh", (1.0, 1.0, 1.0), vertices=ico.vertices, faces=ico.faces),
    }
    attach, attach_cpu = {}, {}
    for kind, ob in shapes.items():
        ta, td, ca, cd = [], [], [], []
        for _ in range(max(20, args.reps // 5)):
            q = state()
            c0, t0 = time.process_time(), time.perf_counter()
            chk.attach(
                ob, "hand", pose_in_link=in_hand, touch_links=("finger_left", "finger_right")
            )
            chk.is_valid(q)
            ta.append(time.perf_counter() - t0)
            ca.append(time.process_time() - c0)
            q = state()
            c0, t0 = time.process_time(), time.perf_counter()
            chk.detach("held", back_to_world=False)
            chk.is_valid(q)
            td.append(time.perf_counter() - t0)
            cd.append(time.process_time() - c0)
        attach[kind] = (_median_ms(ta), _median_ms(td))
        attach_cpu[kind] = (_median_ms(ca), _median_ms(cd))
    # -- exactness after all these edits ----------------------------------------------
    ref = RobotChecker(model, World(list(world.obstacles)), srdf=srdf, mode="numpy")
    Q = states[:400]
    disagree = int(np.sum(chk.is_valid_batch(Q) != ref.is_valid_batch(Q)))

    med = {k: _median_ms(v) for k, v in edits.items()}
    out = {
        "obstacles": args.obstacles,
        "check_alone_ms": _median_ms(alone),
        "edit_plus_check_ms": med,
        "rebuild_plus_check_ms": _median_ms(rebuild),
        "ratio_rebuild_over_edit": {k: _median_ms(rebuild) / v for k, v in med.items()},
        "attach_ms": {k: v[0] for k, v in attach.items()},
        "detach_ms": {k: v[1] for k, v in attach.items()},
        "attach_cpu_ms": {k: v[0] for k, v in attach_cpu.items()},
        "detach_cpu_ms": {k: v[1] for k, v in attach_cpu.items()},
        "load_average": os.getloadavg()[0],
        "mesh_faces": len(ico.faces),
        "disagreements": disagree,
        "targets": {
            "edit_plus_check_le_1ms": all(v <= 1.0 for v in med.values()),
            "ratio_ge_20": all(_median_ms(rebuild) / v >= 20 for v in med.values()),
            "attach_detach_primitive_le_1ms": max(attach["primitive"]) <= 1.0,
        },
    }
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"arm7_mesh among {args.obstacles} boxes; medians over {args.reps} edits "
          f"(load average {out['load_average']:.1f} on {os.cpu_count()} cores)")  # fmt: skip
    print(f"  check alone                 {out['check_alone_ms']:8.3f} ms")
    for k, v in med.items():
        r = out["ratio_rebuild_over_edit"][k]
        print(f"  {k:<6} + next check          {v:8.3f} ms   rebuild / edit {r:7.0f}x")
    print(f"  rebuild (World + checker) + check {out['rebuild_plus_check_ms']:8.1f} ms")
    for kind in ("primitive", "mesh"):
        extra = f" ({out['mesh_faces']} faces)" if kind == "mesh" else ""
        print(f"  attach {kind}{extra} + check {attach[kind][0]:8.3f} ms "
              f"(CPU {attach_cpu[kind][0]:.3f}), detach + check {attach[kind][1]:8.3f} ms "
              f"(CPU {attach_cpu[kind][1]:.3f})")  # fmt: skip
    print(f"  verdicts against a checker built from scratch: {disagree} disagreements of {len(Q)}")
    print(f"  targets: {out['targets']}")
    return 0 if disagree == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
