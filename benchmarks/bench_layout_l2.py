"""Would an L2 layout make OMPL's own work cheaper? ``RealVectorStateSpace(n)`` against
the bounded ``TimeStateSpace`` intervals that RRT and RRTConnect plan in.

The documented metric is the weighted L1 sum ``Σ w_i |Δq_i|``, which OMPL can only
compose from one-dimensional spaces (``CompoundStateSpace``: a virtual call and a
separately allocated state per joint, in every GNAT distance call). One
``RealVectorStateSpace(n)`` over all the joints is one contiguous state and one call,
but its metric is L2 -- a different planner (other trees, and ``range`` means a
longer step: a random direction's L1 length is about ``sqrt(2n/π)`` = 2.1 times its
L2 length for n = 7). So this compares distributions over seeds, not trees:

* ``time-L1``: the library's layout (bounded ``TimeStateSpace`` intervals), the
  default range;
* ``L2``: one ``RealVectorStateSpace(n)``, the same range (in L2);
* ``L2/2.1``: the same, the range divided by 2.1 (about the same L1 step).

Per layout, on the chosen perf problems (OMPL's RRTConnect, no simplification,
``--time`` limit, seeds 1..N, the layouts interleaved): the success within 1 s of
CPU, the median CPU, the median OMPL-own CPU (planning minus the callbacks, as
``bench_ompl_floor.py``) and OMPL's own CPU per callback call (µs) -- the cost of the
sampling, nearest-neighbour and bookkeeping work per check, which is what a cheaper
distance would lower.

    python benchmarks/bench_layout_l2.py [--seeds 5] [--time 10] [--problems cage_1,...]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--time", type=float, default=10.0)
    ap.add_argument("--problems", default="bookshelf_thin_1,cage_1,cage_2")
    args = ap.parse_args()

    import cspace_ompl as co
    from cspace_ompl.bench.perf_startup import _Timer, restore_callbacks, time_callbacks
    from cspace_ompl.planning._defaults import default_range
    from cspace_ompl.scene import ModelCache, load_scene
    from cspace_ompl.spaces import _ompl_space
    from cspace_ompl.spaces._ompl_parts import real_vector

    original = _ompl_space.OmplSpace.__init__
    state = {"l2": False}

    def patched(self, spec, metric="wrapped", *, uniform_only=False):
        original(self, spec, metric, uniform_only=uniform_only)
        if state["l2"] and uniform_only and metric == "wrapped":
            lo, hi = spec.coordinate_bounds()
            self.space = real_vector(lo, hi)
            self.space.setup()
            self._get = self.space.getValueAddressAtIndex
            self._serializes = _ompl_space._check_serialize(self)

    _ompl_space.OmplSpace.__init__ = patched
    cache = ModelCache()
    rows = {k: [] for k in ("time-L1", "L2", "L2/2.1")}
    for name in args.problems.split(","):
        sc = load_scene(ROOT / "tests/data/perf" / f"{name}.yaml", cache=cache)
        q, chk = sc.queries[0], sc.checker
        co.plan(chk, q.start, q.goal, time=0.2, seed=99, goal_tolerance=q.tolerance)
        r0 = default_range(chk, chk.spec)
        for seed in range(1, args.seeds + 1):
            for label, l2, rng in (("time-L1", False, r0), ("L2", True, r0),
                                   ("L2/2.1", True, r0 / 2.1)):  # fmt: skip
                state["l2"] = l2
                timer = _Timer(time.process_time)
                patched_cb = time_callbacks(timer)
                c0 = time.process_time()
                try:
                    r = co.plan(chk, q.start, q.goal, time=args.time, seed=seed,
                                goal_tolerance=q.tolerance, simplify=False,
                                params={"range": rng})  # fmt: skip
                finally:
                    restore_callbacks(patched_cb)
                    state["l2"] = False
                cpu = time.process_time() - c0
                setup = max(r.total_time_s - r.plan_time_s, 0.0)
                own = max(cpu - setup - timer.total, 0.0)
                rows[label].append((name, seed, r.solved, cpu, own, timer.calls))
                per_call = own / max(timer.calls, 1) * 1e6
                print(f"{name} seed {seed} {label:8s}: {'ok' if r.solved else 'FAIL'} CPU "
                      f"{cpu:.2f} s, OMPL own {own:.2f} s, {timer.calls} calls, "
                      f"{per_call:.1f} µs own per call", flush=True)  # fmt: skip
    print(f"\nload average {os.getloadavg()[0]:.1f}; per layout over "
          f"{len(rows['L2'])} runs:")  # fmt: skip
    print(f"{'layout':8s} {'ok@1s CPU':>10s} {'median CPU s':>12s} {'median own s':>12s} "
          f"{'own µs/call':>11s}")  # fmt: skip
    for label, rs in rows.items():
        ok = sum(1 for _, _, s, c, _, _ in rs if s and c <= 1.0) / len(rs)
        per = statistics.median(o / max(n, 1) * 1e6 for *_, o, n in rs)
        print(
            f"{label:8s} {ok:10.2f} {statistics.median(r[3] for r in rs):12.2f} "
            f"{statistics.median(r[4] for r in rs):12.2f} {per:11.1f}"
        )


if __name__ == "__main__":
    main()
