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
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
import _ab_bench as _ab  # noqa: E402  (the shared A/B measurement, next to this file)

DEFAULT_SCENES = [
    "bookshelf_small_1",
    "bookshelf_small_2",
    "bookshelf_tall_1",
    "bookshelf_tall_2",
    "under_table_1",
    "table_objects_1",
    "cage_2",
]


def bench_scene(name: str, rng, plan_seeds: int) -> dict:
    from cspace_ompl.scene import load_scene

    t0 = time.perf_counter()
    sc = load_scene(ROOT / "tests/data/perf" / f"{name}.yaml")
    fast = sc.checker._fast
    out = {"scene": name, "load_s": time.perf_counter() - t0, "tables": fast.table_source}
    Q, E = _ab.sample(sc.checker, rng)
    out.update(_ab.measure(sc, lambda w: fast.use_pair_tables(w == "on"), ("off", "on"), Q, E,
                           plan_seeds))  # fmt: skip
    out["proven"] = _proven_share(fast, Q)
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
    _ab.report(rows, ("off", "on"), "tables off vs on", extra=("proven", "proven", "6.2f"))


if __name__ == "__main__":
    main()
