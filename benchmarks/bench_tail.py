"""The single-attempt tail of ``cspace-ompl perf``: planner settings per scene family.

Each ``--configs`` entry (``PLANNER[:key=value,...]``, e.g. ``RRTConnect:range=0.5``
or ``RRT:goal_bias=0.3,range=1``; ``default`` is perf's RRTConnect with the default
settings) plans every chosen perf problem with seeds 1..N, plan + simplification,
with a long time limit (``--time``), the configs interleaved per problem and seed so
the other sessions' load hits them alike. A row keeps the planning CPU time
(``time.process_time``), the wall times and the work (state evaluations and edge
checks, which a seeded deterministic planner repeats whatever the load).

The machine this runs on is shared, so the 1 s limit is judged on CPU time: a run
"solves at 1 s" when it solved and its CPU time (planning + simplification) is at
most ``--limit`` -- what the wall time would be on an idle core. The wall-time
figure is printed beside it.

Per family and config: the CPU success at the limit, the median CPU ms and the
median work; then per config over all problems; then, for every pair of configs,
the chance that at least one of two independent attempts (one of each, different
seeds) solves at the limit, averaged over the problems -- which settings a
portfolio of two should combine.

    python benchmarks/bench_tail.py [--seeds 5] [--time 10] [--problems cage_1,cage_2]
        [--configs default RRTConnect:range=0.5 ...] [--jsonl out.jsonl] [--load rows.jsonl]
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import re
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def parse_config(text: str) -> tuple[str, dict]:
    """``"RRT:goal_bias=0.3,range=1"`` -> ``("RRT", {"goal_bias": 0.3, "range": 1.0})``."""
    if text == "default":
        return "RRTConnect", {}
    name, _, rest = text.partition(":")
    params = {}
    for item in filter(None, rest.split(",")):
        key, _, value = item.partition("=")
        low = value.lower()
        params[key] = low == "true" if low in ("true", "false") else float(value)
    return name, params


def family(problem: str) -> str:
    return re.sub(r"_\d+$", "", problem)


def run(args) -> list[dict]:
    import cspace_ompl as co
    from cspace_ompl.scene import ModelCache, load_scene
    from cspace_ompl.scene._validate import validate_path

    names = sorted(p.stem for p in (ROOT / "tests/data/perf").glob("*_[0-9].yaml"))
    if args.problems:
        names = [n for n in names if n in args.problems.split(",")]
    cache = ModelCache()
    scenes = {n: load_scene(ROOT / "tests/data/perf" / f"{n}.yaml", cache=cache) for n in names}
    for sc in scenes.values():  # kernels and OMPL warm, outside the timings
        q = sc.queries[0]
        co.plan(sc.checker, q.start, q.goal, time=0.2, seed=999, goal_tolerance=q.tolerance)
    rows = []
    out = open(args.jsonl, "a") if args.jsonl else None
    for n, sc in scenes.items():
        q = sc.queries[0]
        for seed in range(1, args.seeds + 1):
            for cfg in args.configs:
                planner, extra = parse_config(cfg)
                params = {**(sc.planner.params or {}), **extra} or None
                load = os.getloadavg()[0]
                c = time.process_time()
                r = co.plan(sc.checker, q.start, q.goal, planner=planner, time=args.time,
                            seed=seed, goal_tolerance=q.tolerance, params=params)  # fmt: skip
                cpu = time.process_time() - c
                valid = bool(validate_path(sc.checker, r.path).valid) if r.solved else None
                row = {
                    "problem": n, "config": cfg, "seed": seed, "solved": bool(r.solved),
                    "valid": valid, "cpu_s": cpu, "wall_s": r.total_time_s,
                    "plan_s": r.plan_time_s, "simplify_s": r.simplify_time_s,
                    "states": int(r.validity_checks), "edges": int(r.motion_checks),
                    "length": float(r.length), "load": load,
                }  # fmt: skip
                rows.append(row)
                if out:
                    out.write(json.dumps(row) + "\n")
                    out.flush()
                sys.stderr.write(
                    f"{n} seed {seed} {cfg}: {'ok' if r.solved else 'FAIL'} cpu {cpu * 1e3:.0f} ms "
                    f"wall {r.total_time_s * 1e3:.0f} ms, {r.validity_checks} states\n"
                )
    return rows


def ok_at(row: dict, limit: float, key: str = "cpu_s") -> bool:
    return row["solved"] and row[key] <= limit


def report(rows: list[dict], limit: float) -> None:
    configs = list(dict.fromkeys(r["config"] for r in rows))
    problems = list(dict.fromkeys(r["problem"] for r in rows))
    families = list(dict.fromkeys(family(p) for p in problems))
    loads = [r["load"] for r in rows]
    print(f"{len(rows)} runs, load average (1 min) median {statistics.median(loads):.1f} "
          f"(min {min(loads):.1f}, max {max(loads):.1f}); success = solved with CPU <= "
          f"{limit:g} s (wall in brackets)")  # fmt: skip
    width = max(12, *(len(c) for c in configs))
    print(f"\n{'family':16s} " + " ".join(f"{c:>{width}s}" for c in configs))
    for fam in [*families, "ALL"]:
        cells = []
        for c in configs:
            rs = [r for r in rows if r["config"] == c]
            rs = [r for r in rs if fam == "ALL" or family(r["problem"]) == fam]
            if not rs:
                cells.append(f"{'-':>{width}s}")
                continue
            cpu_ok = sum(ok_at(r, limit) for r in rs) / len(rs)
            wall_ok = sum(ok_at(r, limit, "wall_s") for r in rs) / len(rs)
            med = statistics.median(r["cpu_s"] for r in rs) * 1e3
            cells.append(f"{f'{cpu_ok:.2f} ({wall_ok:.2f}) {med:.0f}ms':>{width}s}")
        print(f"{fam:16s} " + " ".join(cells))
    print("\nmedian work (state evaluations) per family")
    for fam in families:
        cells = []
        for c in configs:
            rs = [r for r in rows if r["config"] == c and family(r["problem"]) == fam]
            cells.append(f"{statistics.median(r['states'] for r in rs):>{width}.0f}")
        print(f"{fam:16s} " + " ".join(cells))
    invalid = sum(r["valid"] is False for r in rows)
    print(f"\ninvalid paths under validate: {invalid}")

    def p_solve(c, p):
        rs = [r for r in rows if r["config"] == c and r["problem"] == p]
        return sum(ok_at(r, limit) for r in rs) / len(rs) if rs else 0.0

    print("\nportfolio of two (independent attempts, one per config), mean over problems:")
    pairs = []
    for a, b in itertools.combinations_with_replacement(configs, 2):
        s = statistics.mean(1 - (1 - p_solve(a, p)) * (1 - p_solve(b, p)) for p in problems)
        pairs.append((s, a, b))
    for s, a, b in sorted(pairs, reverse=True)[:15]:
        print(f"  {s:.3f}  {a} + {b}")
    print("\nper problem, CPU success at the limit / median CPU ms")
    print(f"{'problem':20s} " + " ".join(f"{c:>{width}s}" for c in configs))
    for p in problems:
        cells = []
        for c in configs:
            rs = [r for r in rows if r["config"] == c and r["problem"] == p]
            med = statistics.median(r["cpu_s"] for r in rs) * 1e3
            cells.append(f"{f'{p_solve(c, p):.2f} {med:.0f}':>{width}s}")
        print(f"{p:20s} " + " ".join(cells))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--time", type=float, default=10.0, help="time limit per plan (s)")
    ap.add_argument("--limit", type=float, default=1.0, help="perf's limit (s, on CPU)")
    ap.add_argument("--problems", default="")
    ap.add_argument("--configs", nargs="+", default=["default"])
    ap.add_argument("--jsonl", default="", help="append every row to this file")
    ap.add_argument("--load", nargs="*", default=None, help="report rows from these files")
    args = ap.parse_args()
    if args.load:
        rows = [json.loads(line) for f in args.load for line in open(f) if line.strip()]
        if args.problems:
            rows = [r for r in rows if r["problem"] in args.problems.split(",")]
        if args.configs != ["default"]:
            rows = [r for r in rows if r["config"] in args.configs]
    else:
        rows = run(args)
    report(rows, args.limit)


if __name__ == "__main__":
    main()
