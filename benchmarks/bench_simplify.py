"""Path shortening on the perf scenes: OMPL's 5 rounds against the direct shortcutter.

The same RRTConnect paths (same seeds, default range) are shortened by each
method; prints median simplification time and the median ratio of the
shortened length to the raw path's, plus the sums over all problems.

    python benchmarks/bench_simplify.py [--seeds 3]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time", type=float, default=1.0)
    args = ap.parse_args()
    from cspace_ompl import plan
    from cspace_ompl.planning import _plan
    from cspace_ompl.scene import ModelCache, load_scene
    from cspace_ompl.scene._validate import validate_path

    scenes = sorted(str(p) for p in (ROOT / "tests/data/perf").glob("*_[0-9].yaml"))
    cache = ModelCache()
    loaded = [load_scene(p, cache=cache) for p in scenes]
    for sc in loaded:
        q = sc.queries[0]
        plan(sc.checker, q.start, q.goal, time=0.2, seed=1)
    methods = ["none", "ompl", "shortcut"]
    res = {m: {"t": [], "len": [], "invalid": 0} for m in methods}
    for path, sc in zip(scenes, loaded):
        q = sc.queries[0]
        for s in range(args.seeds):
            out = {}
            for m in methods:
                _plan.SIMPLIFIER = "ompl" if m == "none" else m
                r = plan(
                    sc.checker, q.start, q.goal, time=args.time, seed=s + 1,
                    goal_tolerance=q.tolerance, simplify=m != "none",
                )  # fmt: skip
                out[m] = r
            if not all(r.solved for r in out.values()):
                continue
            raw = out["none"].length
            for m, r in out.items():
                res[m]["t"].append(r.simplify_time_s * 1e3)
                res[m]["len"].append(r.length / raw)
                res[m]["invalid"] += not validate_path(sc.checker, r.path).valid
            sys.stderr.write(
                f"{Path(path).stem} seed {s + 1}: "
                + " ".join(
                    f"{m} {out[m].simplify_time_s * 1e3:.1f} ms x{out[m].length / raw:.3f}"
                    for m in methods
                )
                + "\n"
            )
    print(f"{'method':>9s} {'median ms':>10s} {'sum ms':>8s} {'median len/raw':>15s} "
          f"{'mean len/raw':>13s} {'invalid':>8s}")  # fmt: skip
    for m in methods:
        v = res[m]
        print(
            f"{m:>9s} {statistics.median(v['t']):10.2f} {sum(v['t']):8.1f} "
            f"{statistics.median(v['len']):15.3f} {statistics.fmean(v['len']):13.3f} "
            f"{v['invalid']:8d}"
        )


if __name__ == "__main__":
    main()
