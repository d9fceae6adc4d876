"""RRTConnect's ``range`` on the perf scenes: OMPL's default against fixed values.

Prints, per range setting, the median plan + simplification time, the success
rate at the time limit and the median path length, over every perf problem and
seed. ``None`` is the library default (see ``cspace_ompl.planning._defaults``);
``ompl`` is OMPL's own (a fifth of the space's extent).

    python benchmarks/bench_planner_range.py [--seeds 3] [--time 1] [--ranges ompl None 0.5 1 2]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time", type=float, default=1.0)
    ap.add_argument("--ranges", nargs="+", default=["ompl", "None", "0.5", "1", "2"])
    ap.add_argument("--scenes", nargs="*")
    ap.add_argument("--json", type=str)
    args = ap.parse_args()
    from cspace_ompl import plan
    from cspace_ompl.scene import ModelCache, load_scene

    scenes = args.scenes or sorted(str(p) for p in (ROOT / "tests/data/perf").glob("*_[0-9].yaml"))
    cache = ModelCache()
    loaded = [load_scene(p, cache=cache) for p in scenes]
    for sc in loaded:  # warm the kernels
        q = sc.queries[0]
        plan(sc.checker, q.start, q.goal, time=0.2, seed=1)
    rows = {}
    for r in args.ranges:
        times, ok, lengths, plan_t, simp_t = [], [], [], [], []
        for path, sc in zip(scenes, loaded):
            q = sc.queries[0]
            for s in range(args.seeds):
                if r == "ompl":
                    params = {"range": 0.0}  # 0: OMPL picks a fifth of the extent at setup
                elif r == "None":
                    params = None
                else:
                    params = {"range": float(r)}
                res = plan(
                    sc.checker, q.start, q.goal, planner="RRTConnect", time=args.time,
                    seed=s + 1, goal_tolerance=q.tolerance, params=params,
                )  # fmt: skip
                times.append(res.total_time_s * 1e3)
                ok.append(res.solved)
                plan_t.append(res.plan_time_s * 1e3)
                simp_t.append(res.simplify_time_s * 1e3)
                if res.solved:
                    lengths.append(res.length)
                sys.stderr.write(
                    f"range {r} {Path(path).stem} seed {s + 1}: {res.total_time_s * 1e3:.1f} ms "
                    f"{'ok' if res.solved else 'FAIL'}\n"
                )
        rows[r] = {
            "median_ms": statistics.median(times),
            "success": float(np.mean(ok)),
            "median_plan_ms": statistics.median(plan_t),
            "median_simplify_ms": statistics.median(simp_t),
            "median_length": statistics.median(lengths) if lengths else float("nan"),
        }
    head = ("range", "median ms", "plan ms", "simp ms", "success", "length")
    print(" ".join(f"{h:>10s}" for h in head))
    for r, v in rows.items():
        print(
            f"{r:>10s} {v['median_ms']:10.1f} {v['median_plan_ms']:10.1f} "
            f"{v['median_simplify_ms']:10.1f} {v['success']:10.2f} {v['median_length']:10.2f}"
        )
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
