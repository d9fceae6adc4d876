"""The compiled kernels before and after the restructure, on the same states, edges
and planning problems, in one invocation.

"old" is main's kernels at 7797e49, read from git by ``benchmarks/_old_kernels.py``
(positional arrays inside, row views in the inner loops); "new" is
``cspace_ompl.collision._kernels``. Both run on the same packed buffers of one
:class:`FastPath` (the new layout keeps every old slot), so only the kernels
differ; the old ones are swapped in on the FastPath instance for the checker
and planning rows. Both are numba JIT (the ahead-of-time module is switched
off here, so the two compile the same way).

Printed per scene, then as medians over the scenes:

* batch state check (``is_valid_batch`` of 400 random states, µs/state, kernel
  only: ``FastPath.classify``);
* single state (the raw ``check_state`` entry point, µs/state, dispatch included);
* edge check (``check_motion`` on 200 edges, FCL for undecided states included,
  µs/edge), and the edge kernel alone (one ``FastPath.check_edge`` call per edge,
  which stops at the first state FCL must decide: no FCL);
* verdicts: disagreements between old and new (states and edges; must be 0);
* planning (``--plan``): RRTConnect, default settings, seeds 1..N, old and new
  interleaved, median plan + simplify ms and the solved count.

    python benchmarks/bench_kernels.py [--scenes bookshelf_small_1 cage_2] [--plan 5]

The first run compiles both kernel sets (a minute or two; cached afterwards).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("CSPACE_OMPL_AOT", "off")

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SCENES = [
    "bookshelf_small_1",
    "bookshelf_tall_1",
    "bookshelf_thin_2",
    "cage_2",
    "table_objects_1",
    "under_table_1",
]
PLAN_SCENES = DEFAULT_SCENES


def _old_kernels():
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from _old_kernels import load_old_kernels

    return load_old_kernels()


class Swap:
    """The FastPath's entry points: new (as built) or old (adapted to the old
    argument lists on the same buffers)."""

    def __init__(self, fast, old) -> None:
        self.fast = fast
        self.new = (fast._classify, fast._check_edge, fast._check_state)
        F, I, B, T, counts = fast.F, fast.I, fast.B, fast.T, fast.counts
        self.old = (
            lambda Q, stop, F_, I_, B_, st, wc, pc, po, qt: old.classify(
                Q, stop, F, I, B, T, st, wc, pc, po, qt
            ),
            lambda a, b, r, nv, rs, F_, I_, B_, pr: old.check_edge(
                a, b, r, nv, rs, F, I, B, T, F, B, counts, pr
            ),
            lambda q, F_, I_, B_: old.check_state(q, F, I, B, T, F, B),
        )
        self.raw_state = {
            "new": lambda q: fast._check_state(q, F, I, B),
            "old": lambda q: old.check_state(q, F, I, B, T, F, B),
        }

    def use(self, which: str) -> None:
        f = self.fast
        f._classify, f._check_edge, f._check_state = self.old if which == "old" else self.new


def best_time(fn, repeats: int = 5) -> float:
    fn()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def bench_scene(name: str, old, rng, plan_seeds: int) -> dict:
    from cspace_ompl.bench.perf import _random_edges
    from cspace_ompl.scene import load_scene

    sc = load_scene(ROOT / "tests/data/perf" / f"{name}.yaml")
    chk = sc.checker
    fast = chk._fast
    sw = Swap(fast, old)
    Q = np.ascontiguousarray(chk.spec.sample(rng, 400))
    E = _random_edges(chk, rng, 200)
    out = {"scene": name}
    verdicts = {}
    for which in ("old", "new") * 3:  # three times each, interleaved; keep the best
        sw.use(which)
        t_batch = best_time(lambda: fast.classify(Q)) / len(Q)
        raw = sw.raw_state[which]
        t_single = best_time(lambda: [raw(q) for q in Q]) / len(Q)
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
    o, n = verdicts["old"], verdicts["new"]
    out["disagree_states"] = int(np.sum(o[0] != n[0]) + np.sum(o[1] != n[1]))
    out["disagree_edges"] = int(np.sum(o[2] != n[2]))
    if plan_seeds and name in PLAN_SCENES:
        from cspace_ompl import plan

        q = sc.queries[0]
        params = sc.planner.params or None
        for which in ("old", "new"):
            out[f"plan_{which}"] = []
        for s in range(plan_seeds):
            for which in ("old", "new") if s % 2 == 0 else ("new", "old"):
                sw.use(which)
                r = plan(
                    chk, q.start, q.goal, planner="RRTConnect", time=1.0, seed=s + 1,
                    goal_tolerance=q.tolerance, params=params,
                )  # fmt: skip
                out[f"plan_{which}"].append((r.total_time_s * 1e3, bool(r.solved)))
    sw.use("new")
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", nargs="*", default=DEFAULT_SCENES)
    ap.add_argument("--plan", type=int, default=5, help="planning seeds per problem (0: none)")
    args = ap.parse_args()
    old = _old_kernels()
    rng = np.random.default_rng(0)
    rows = []
    for name in args.scenes:
        print(f"bench_kernels: {name}", file=sys.stderr, flush=True)
        rows.append(bench_scene(name, old, rng, args.plan))
    print("per state/edge (best of interleaved runs), µs; ratio = old / new")
    hdr = f"{'scene':20s} {'batch old':>9s} {'new':>6s} {'single old':>10s} {'new':>6s}"
    hdr += f" {'edge old':>9s} {'new':>7s} {'kernel old':>10s} {'new':>7s}"
    print(hdr + f" {'disagree s/e':>12s}")
    for r in rows:
        print(
            f"{r['scene']:20s} {r['batch_old']:9.2f} {r['batch_new']:6.2f} "
            f"{r['single_old']:10.2f} {r['single_new']:6.2f} {r['edge_old']:9.1f} "
            f"{r['edge_new']:7.1f} {r['kedge_old']:10.1f} {r['kedge_new']:7.1f} "
            f"{r['disagree_states']:6d}/{r['disagree_edges']}"
        )
    print("median over scenes:")
    for key in ("batch", "single", "edge", "kedge"):
        o = statistics.median(r[f"{key}_old"] for r in rows)
        n = statistics.median(r[f"{key}_new"] for r in rows)
        print(f"  {key:7s} old {o:8.2f} µs  new {n:8.2f} µs  ratio {o / n:5.2f}")
    planned = [r for r in rows if "plan_old" in r]
    if planned:
        print("planning, RRTConnect default settings, 1 s limit: median plan+simplify ms")
        all_o, all_n = [], []
        for r in planned:
            o = [t for t, _ in r["plan_old"]]
            n = [t for t, _ in r["plan_new"]]
            all_o += o
            all_n += n
            so = sum(ok for _, ok in r["plan_old"])
            sn = sum(ok for _, ok in r["plan_new"])
            print(
                f"  {r['scene']:20s} old {statistics.median(o):7.1f} ({so}/{len(o)} solved)"
                f"  new {statistics.median(n):7.1f} ({sn}/{len(n)} solved)"
                f"  ratio {statistics.median(o) / statistics.median(n):5.2f}"
            )
        mo, mn = statistics.median(all_o), statistics.median(all_n)
        print(f"  {'all':20s} old {mo:7.1f}  new {mn:7.1f}  ratio {mo / mn:5.2f}")
    bad = sum(r["disagree_states"] + r["disagree_edges"] for r in rows)
    print(f"verdict disagreements old vs new: {bad}")


if __name__ == "__main__":
    main()
