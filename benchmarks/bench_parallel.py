"""The parallel figures of ``cspace-ompl perf`` alone: portfolio, warm pool, plan_many.

Loads the perf scenes, plans every query once per seed here (the single-attempt
baseline the projection uses), then runs :func:`cspace_ompl.bench.perf_parallel.parallel_figures`:
``plan(..., portfolio=2)`` first-wins and deterministic, the pool overhead over
``portfolio=1`` (paired calls), and ``plan_many`` of the queries x 15 seeds here,
with 2 local workers and on a local Dask cluster of 2 workers. Prints the report
lines and, with ``--json FILE``, keeps every figure. The load average is printed
before and after: on a shared 2-core machine, read the CPU-time figures beside
the wall-clock ones.

    python benchmarks/bench_parallel.py [--seeds 3] [--time 1] [--no-dask] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time", type=float, default=1.0)
    ap.add_argument("--scenes", nargs="*")
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--json", type=str)
    args = ap.parse_args()
    from cspace_ompl import plan
    from cspace_ompl._seeds import rng_from_seed
    from cspace_ompl.bench.perf import DEFAULT_SCENES, _load_problems
    from cspace_ompl.bench.perf_parallel import parallel_figures, parallel_lines

    problems = _load_problems(args.scenes or DEFAULT_SCENES, rng_from_seed(0))
    per_problem, ok = [], []
    for p in problems:
        q = p.scene.queries[0]
        for s in range(1, args.seeds + 1):
            c = time.process_time()
            r = plan(p.fast, q.start, q.goal, planner="RRTConnect", time=args.time, seed=s,
                     goal_tolerance=q.tolerance, params=p.scene.planner.params or None)  # fmt: skip
            per_problem.append({"problem": Path(p.path).stem, "seed": s,
                                "fast_solved": r.solved,
                                "fast_cpu_ms": (time.process_time() - c) * 1e3})  # fmt: skip
            ok.append(r.solved)
    figures = parallel_figures(problems, args.time, args.seeds, per_problem, dask=not args.no_dask)
    figures["plan_time_limit_s"] = args.time
    figures["success_rate"] = sum(ok) / len(ok)
    print(
        f"portfolio=1 (single plans here): success at {args.time:g} s {figures['success_rate']:.2f}"
    )
    for line in parallel_lines(figures):
        print(line)
    if args.json:
        Path(args.json).write_text(json.dumps(figures, default=str))


if __name__ == "__main__":
    main()
