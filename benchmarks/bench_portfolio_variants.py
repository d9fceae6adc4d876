"""Which attempts make a portfolio diverse: solve times of planner variants on the perf scenes.

For every perf problem and seed, each variant (a planner, its ``range`` as a
multiple of the robot's default, a goal bias, a seed offset) is planned once,
in this process, one after another, with a generous wall limit (``--time``,
default 3 s) so that the CPU time to a solution is seen even on a loaded
machine. A run counts as solved by ``--budget`` seconds (default 1) when it
solved and its CPU time (``time.process_time``) is at most the budget: on a
shared machine the CPU time is what an attempt on a core of its own would take.

It then prints, per variant, its own success at the budget, and per pair of
variants (the baseline first: the default attempt), the success of the pair
run side by side (a run is solved when either attempt is), which is what a
portfolio of 2 on 2 idle cores would give. ``--json FILE`` keeps every run.

    python benchmarks/bench_portfolio_variants.py [--seeds 3] [--time 3] [--budget 1]
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: name -> (planner, range multiple or None, extra params, seed offset)
VARIANTS = {
    "rrtc": ("RRTConnect", None, {}, 0),
    "rrtc_seed+1000": ("RRTConnect", None, {}, 1000),
    "rrtc_range0.5": ("RRTConnect", 0.5, {}, 1000),
    "rrtc_range2": ("RRTConnect", 2.0, {}, 1000),
    "rrtc_range0.3": ("RRTConnect", 0.3, {}, 1000),
    "bkpiece": ("BKPIECE1", None, {}, 1000),
    "kpiece": ("KPIECE1", None, {}, 1000),
    "lbkpiece": ("LBKPIECE1", None, {}, 1000),
    "rrt_bias0.2": ("RRT", None, {"goal_bias": 0.2}, 1000),
}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time", type=float, default=3.0)
    ap.add_argument("--budget", type=float, default=1.0)
    ap.add_argument("--variants", nargs="*", default=list(VARIANTS))
    ap.add_argument("--scenes", nargs="*")
    ap.add_argument("--json", type=str)
    args = ap.parse_args()
    from cspace_ompl import plan
    from cspace_ompl.planning._defaults import default_range
    from cspace_ompl.scene import ModelCache, load_scene

    scenes = args.scenes or sorted(str(p) for p in (ROOT / "tests/data/perf").glob("*_[0-9].yaml"))
    cache = ModelCache()
    loaded = [load_scene(p, cache=cache) for p in scenes]
    for sc in loaded:  # warm the kernels
        q = sc.queries[0]
        plan(sc.checker, q.start, q.goal, time=0.2, seed=1)
    print(f"load average {os.getloadavg()[0]:.1f}", file=sys.stderr)
    runs = []
    for path, sc in zip(scenes, loaded):
        q = sc.queries[0]
        base_range = default_range(sc.checker, sc.spec)
        for s in range(1, args.seeds + 1):
            for name in args.variants:
                planner, mult, extra, offset = VARIANTS[name]
                params = dict(sc.planner.params or {})
                params.update(extra)
                if mult is not None:
                    params["range"] = mult * params.get("range", base_range)
                cpu = time.process_time()
                res = plan(sc.checker, q.start, q.goal, planner=planner, time=args.time,
                           seed=s + offset, goal_tolerance=q.tolerance,
                           params=params or None)  # fmt: skip
                cpu = time.process_time() - cpu
                runs.append(dict(problem=Path(path).stem, seed=s, variant=name,
                                 solved=bool(res.solved), wall_s=res.total_time_s,
                                 cpu_s=cpu))  # fmt: skip
                print(f"{Path(path).stem} seed {s} {name}: solved={res.solved} "
                      f"wall={res.total_time_s:.3f} cpu={cpu:.3f}", file=sys.stderr)  # fmt: skip
    report(runs, args.variants, args.budget)
    print(f"load average {os.getloadavg()[0]:.1f}")
    if args.json:
        Path(args.json).write_text(json.dumps(runs))


def report(runs, variants, budget) -> None:
    by = {(r["problem"], r["seed"], r["variant"]): r for r in runs}
    cases = sorted({(r["problem"], r["seed"]) for r in runs})

    def ok(case, v, key) -> bool:
        r = by[(*case, v)]
        return r["solved"] and r[key] <= budget

    print(f"success at {budget:g} s per variant (CPU time; wall time in brackets):")
    for v in variants:
        cpu = sum(ok(c, v, "cpu_s") for c in cases) / len(cases)
        wall = sum(ok(c, v, "wall_s") for c in cases) / len(cases)
        print(f"  {v:18s} {cpu:.3f} ({wall:.3f})")
    print(f"pairs run side by side, success at {budget:g} s (CPU time):")
    pairs = []
    for a, b in itertools.combinations(variants, 2):
        rate = sum(ok(c, a, "cpu_s") or ok(c, b, "cpu_s") for c in cases) / len(cases)
        pairs.append((rate, a, b))
    for rate, a, b in sorted(pairs, reverse=True)[:15]:
        print(f"  {a:18s} + {b:18s} {rate:.3f}")
    fails = [c for c in cases if not any(ok(c, v, "cpu_s") for v in variants)]
    print(f"cases no variant solves by {budget:g} s: {fails}")


if __name__ == "__main__":
    main()
