"""The self-pair gap tables on and off, on the same states, edges and problems, in one
invocation.

The tables (:mod:`cspace_ompl.collision._pairtable`) are switched on and off on one
:class:`FastPath` (``use_pair_tables``), so everything else -- kernels, buffers,
FCL -- is the same; runs alternate. Printed per scene, then as medians:

* batch state check (``FastPath.classify`` of 400 random states, µs/state);
* single state (``RobotChecker.is_valid``, µs/state, FCL for undecided states);
* edge check (``check_motion`` on 200 edges, FCL included, µs/edge) and the edge
  kernel alone (one ``FastPath.check_edge`` per edge, stops at the first FCL state);
* GJK-bound self pairs: the share of random states in which a tabulated pair was
  proven free by its table;
* verdicts: disagreements between on and off (states and edges; must be 0);
* planning (``--plan N``): RRTConnect, default settings, seeds 1..N, on and off
  interleaved, median plan + simplify ms and the solved count.

    python benchmarks/bench_pair_tables.py [--scenes bookshelf_small_1 ...] [--plan 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SCENES = [
    "bookshelf_small_1",
    "bookshelf_small_2",
    "bookshelf_tall_1",
    "bookshelf_tall_2",
    "under_table_1",
    "table_objects_1",
    "cage_2",
]


def best_time(fn, repeats: int = 5) -> float:
    fn()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def bench_scene(name: str, rng, plan_seeds: int) -> dict:
    from cspace_ompl.bench.perf import _random_edges
    from cspace_ompl.scene import load_scene

    t0 = time.perf_counter()
    sc = load_scene(ROOT / "tests/data/perf" / f"{name}.yaml")
    chk = sc.checker
    fast = chk._fast
    out = {"scene": name, "load_s": time.perf_counter() - t0, "tables": fast.table_source}
    Q = np.ascontiguousarray(chk.spec.sample(rng, 400))
    E = _random_edges(chk, rng, 200)
    verdicts = {}
    for which in ("off", "on") * 3:  # interleaved; keep the best
        fast.use_pair_tables(which == "on")
        t_batch = best_time(lambda: fast.classify(Q)) / len(Q)
        t_single = best_time(lambda: [chk.is_valid(q) for q in Q]) / len(Q)
        t_edge = best_time(lambda: [chk.check_motion(a, b) for a, b in E], 5) / len(E)
        radii, res = fast.radii, chk.resolution
        t_kedge = best_time(lambda: [fast.check_edge(a, b, radii, res, False) for a, b in E], 5)
        t_kedge /= len(E)
        for key, v in (
            ("batch", t_batch), ("single", t_single), ("edge", t_edge), ("kedge", t_kedge)
        ):  # fmt: skip
            k = f"{key}_{which}"
            out[k] = min(out.get(k, np.inf), v * 1e6)
        verdicts[which] = (
            chk.is_valid_batch(Q),
            np.array([chk.is_valid(q) for q in Q]),
            np.array([chk.check_motion(a, b) for a, b in E]),
        )
    fast.use_pair_tables(True)
    o, n = verdicts["off"], verdicts["on"]
    out["disagree_states"] = int(np.sum(o[0] != n[0]) + np.sum(o[1] != n[1]))
    out["disagree_edges"] = int(np.sum(o[2] != n[2]))
    out["proven"] = _proven_share(fast, Q)
    if plan_seeds:
        from cspace_ompl import plan

        q = sc.queries[0]
        params = sc.planner.params or None
        for which in ("off", "on"):
            out[f"plan_{which}"] = []
        for s in range(plan_seeds):
            for which in ("off", "on") if s % 2 == 0 else ("on", "off"):
                fast.use_pair_tables(which == "on")
                r = plan(
                    chk, q.start, q.goal, planner="RRTConnect", time=1.0, seed=s + 1,
                    goal_tolerance=q.tolerance, params=params,
                )  # fmt: skip
                out[f"plan_{which}"].append((r.total_time_s * 1e3, bool(r.solved)))
        fast.use_pair_tables(True)
    return out


def _proven_share(fast, Q) -> float:
    """Share of (state, tabulated pair) where the table alone proves the pair free."""
    from cspace_ompl.collision._pairtable import table_bounds

    tb = table_bounds(fast, Q)
    on = fast.pti[:, 0] >= 0
    if not on.any():
        return float("nan")
    return float(np.mean(tb[:, on] > 1e-5))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", nargs="*", default=DEFAULT_SCENES)
    ap.add_argument("--plan", type=int, default=5, help="planning seeds per problem (0: none)")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    rows = []
    for name in args.scenes:
        print(f"bench_pair_tables: {name}", file=sys.stderr, flush=True)
        rows.append(bench_scene(name, rng, args.plan))
    from cspace_ompl.collision._provider import kernels

    print(f"kernels: {kernels().name}")
    print("per state/edge (best of interleaved runs), µs; ratio = off / on")
    hdr = f"{'scene':20s} {'batch off':>9s} {'on':>6s} {'single off':>10s} {'on':>6s}"
    hdr += f" {'edge off':>9s} {'on':>7s} {'kernel off':>10s} {'on':>7s} {'proven':>6s}"
    print(hdr + f" {'disagree s/e':>12s}")
    for r in rows:
        print(
            f"{r['scene']:20s} {r['batch_off']:9.2f} {r['batch_on']:6.2f} "
            f"{r['single_off']:10.2f} {r['single_on']:6.2f} {r['edge_off']:9.1f} "
            f"{r['edge_on']:7.1f} {r['kedge_off']:10.1f} {r['kedge_on']:7.1f} "
            f"{r['proven']:6.2f} {r['disagree_states']:6d}/{r['disagree_edges']}"
        )
    print("median over scenes:")
    for key in ("batch", "single", "edge", "kedge"):
        o = statistics.median(r[f"{key}_off"] for r in rows)
        n = statistics.median(r[f"{key}_on"] for r in rows)
        print(f"  {key:7s} off {o:8.2f} µs  on {n:8.2f} µs  ratio {o / n:5.2f}")
    planned = [r for r in rows if "plan_off" in r]
    if planned:
        print("planning, RRTConnect default settings, 1 s limit: median plan+simplify ms")
        all_o, all_n = [], []
        for r in planned:
            o = [t for t, _ in r["plan_off"]]
            n = [t for t, _ in r["plan_on"]]
            all_o += o
            all_n += n
            so = sum(ok for _, ok in r["plan_off"])
            sn = sum(ok for _, ok in r["plan_on"])
            print(
                f"  {r['scene']:20s} off {statistics.median(o):7.1f} ({so}/{len(o)} solved)"
                f"  on {statistics.median(n):7.1f} ({sn}/{len(n)} solved)"
                f"  ratio {statistics.median(o) / statistics.median(n):5.2f}"
            )
        mo, mn = statistics.median(all_o), statistics.median(all_n)
        print(f"  {'all':20s} off {mo:7.1f}  on {mn:7.1f}  ratio {mo / mn:5.2f}")
    bad = sum(r["disagree_states"] + r["disagree_edges"] for r in rows)
    print(f"verdict disagreements tables off vs on: {bad}")


if __name__ == "__main__":
    main()
