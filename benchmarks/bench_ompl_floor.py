"""How fast could ``cspace-ompl perf``'s plans be with a checker that costs nothing?

RRTConnect with a fixed seed is deterministic: the tree it grows depends only on
the seed and on the checker's verdicts, not on how long a check takes. So the
time OMPL spends on its own work (sampling, GNAT nearest-neighbour queries, tree
bookkeeping, the C++ -> Python crossings) until the solution is found is a floor
that no checker, however fast, can get below. This script plans each perf problem
with perf's seeds and default settings, without simplification, with a long time
limit, timing the two callbacks OMPL calls (state and edge checks) and taking
``planning CPU time - callback CPU time`` as OMPL's own share. It then prints, per
problem and seed, the planning time, the callback time and OMPL's own time, and
the best success rate at perf's 1 s limit that a zero-cost checker could reach
(the runs whose OMPL-own time is under the limit).

    python benchmarks/bench_ompl_floor.py [--seeds 3] [--time 40] [--problems cage_1,cage_2]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time", type=float, default=40.0, help="time limit per plan (s)")
    ap.add_argument("--limit", type=float, default=1.0, help="perf's limit (s)")
    ap.add_argument("--problems", default="", help="comma-separated (default: all 14)")
    args = ap.parse_args()

    from cspace_ompl import plan
    from cspace_ompl.bench.perf_startup import _Timer, restore_callbacks, time_callbacks
    from cspace_ompl.scene import ModelCache, load_scene

    names = sorted(p.stem for p in (ROOT / "tests/data/perf").glob("*_[0-9].yaml"))
    if args.problems:
        names = [n for n in names if n in args.problems.split(",")]
    cache = ModelCache()
    rows = []
    print("CPU seconds per plan (no simplification); checks = inside the state and edge "
          "callbacks; OMPL own = the rest of planning")  # fmt: skip
    print(f"{'problem':20s} {'seed':>4s} {'solved':>6s} {'CPU s':>7s} {'checks s':>8s} "
          f"{'OMPL own s':>10s} {'calls':>7s}")  # fmt: skip
    for n in names:
        sc = load_scene(ROOT / "tests/data/perf" / f"{n}.yaml", cache=cache)
        q = sc.queries[0]
        plan(sc.checker, q.start, q.goal, time=0.2, seed=999, goal_tolerance=q.tolerance)
        for seed in range(1, args.seeds + 1):
            timer = _Timer(time.process_time)  # CPU: robust to other load
            patched = time_callbacks(timer)
            c0 = time.process_time()
            try:
                r = plan(sc.checker, q.start, q.goal, time=args.time, seed=seed,
                         goal_tolerance=q.tolerance, simplify=False,
                         params=sc.planner.params or None)  # fmt: skip
            finally:
                restore_callbacks(patched)
            cpu = time.process_time() - c0
            setup = max(r.total_time_s - r.plan_time_s, 0.0)
            own = max(cpu - setup - timer.total, 0.0)  # CPU of planning outside the callbacks
            rows.append((n, seed, r.solved, cpu, timer.total, own))
            print(f"{n:20s} {seed:4d} {r.solved!s:>6s} {cpu:7.2f} {timer.total:8.2f} "
                  f"{own:10.2f} {timer.calls:7d}", flush=True)  # fmt: skip
    under = sum(1 for *_, solved, _p, _c, own in rows if solved and own < args.limit)
    now = sum(1 for *_, solved, p, _c, _o in rows if solved and p < args.limit)
    print(
        f"\nruns: {len(rows)}; solved within {args.limit:g} s of planning CPU now: {now}; "
        f"OMPL's own time under {args.limit:g} s (the most a zero-cost checker could "
        f"solve): {under} -> success rate at most {under / len(rows):.3f}"
    )


if __name__ == "__main__":
    main()
