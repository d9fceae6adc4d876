"""Per-phase split of plan + simplification, this round's levers off and on.

Same checker, same seeds; "off" and "on" alternate per seed. The levers: the
self-pair gap tables (switched on the FastPath, ``use_pair_tables``) and, with
``--layout``, RRTConnect's cheaper interval layout too (its registry flag
``uniform_only``). Prints per phase the median over seeds (ms) of
``cspace_ompl.bench.perf_startup.phase_split`` (state evaluations = the compiled
kernels, FCL, checker Python, OMPL's own work, set-up, simplification, the dense
re-check of the shortened path).

    python benchmarks/bench_pair_phases.py [SCENE ...] [--seeds 7] [--layout]
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
KEYS = (
    "state_evaluations_ms", "fcl_ms", "checker_python_ms", "ompl_sampling_nn_crossing_ms",
    "plan_setup_ms", "simplification_ms", "dense_recheck_ms", "total_ms",
)  # fmt: skip


def main() -> None:
    import dataclasses

    from cspace_ompl.bench.perf_startup import phase_split
    from cspace_ompl.planning import _registry
    from cspace_ompl.scene import load_scene

    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*", default=["bookshelf_small_1", "bookshelf_tall_1"])
    ap.add_argument("--seeds", type=int, default=7)
    ap.add_argument("--layout", action="store_true", help="switch the interval layout too")
    args = ap.parse_args()
    info = _registry.PLANNERS["RRTConnect"]
    layouts = {"off": dataclasses.replace(info, uniform_only=not args.layout), "on": info}
    for name in args.scenes:
        sc = load_scene(ROOT / "tests/data/perf" / f"{name}.yaml")
        chk, q = sc.checker, sc.queries[0]
        rows = {"off": [], "on": []}
        for s in range(args.seeds):
            for which in ("off", "on") if s % 2 == 0 else ("on", "off"):
                chk._fast.use_pair_tables(which == "on")
                _registry.PLANNERS["RRTConnect"] = layouts[which]
                try:
                    rows[which].append(phase_split(chk, q, seed=s + 1, params=sc.planner.params))
                finally:
                    _registry.PLANNERS["RRTConnect"] = info
        chk._fast.use_pair_tables(True)
        what = "tables and layout" if args.layout else "tables"
        print(f"{name}: median of {args.seeds} seeds, ms ({what} off -> on)")
        for k in KEYS:
            o = statistics.median(r.get(k, 0.0) for r in rows["off"])
            n = statistics.median(r.get(k, 0.0) for r in rows["on"])
            print(f"  {k:30s} {o:8.2f} -> {n:8.2f}")
        solved = [sum(r["solved"] for r in rows[w]) for w in ("off", "on")]
        print(f"  solved {solved[0]}/{args.seeds} -> {solved[1]}/{args.seeds}")


if __name__ == "__main__":
    main()
