"""``cspace-ompl perf``'s planning figures, one lever at a time, in one invocation.

The perf scenes are planned as ``cspace-ompl perf`` plans them (RRTConnect with
the default settings, simplification on, ``--time`` limit, seeds 1..N), once
per variant, the variants interleaved per problem and seed so that the other
sessions' load hits them alike:

* ``before``: the public checker methods from the callbacks (API guard and lock
  wrapper per call, state read by index) and the shortcutter without its memo
  and with every shortcut tried;
* ``direct callbacks``: only the callbacks changed
  (:func:`cspace_ompl.planning._callbacks.make_callbacks`);
* ``shortcutter``: only the shortcutter changed (memo, ``MIN_CUT``);
* ``after``: both (the defaults).

Wall times follow the other sessions' load (and the 1 s limit is wall time);
the CPU time of each plan (``time.process_time``) is printed too, as it moves
less with the load.

Per variant: the median of plan + simplification (``total_time_s``, as
``plan_median_ms``), the success rate, the median planning and simplification
times of the solved runs, the mean path length of the runs every variant solved,
and invalid paths under ``validate_path``; then per problem the medians of
``before`` and ``after``.

    python benchmarks/bench_plan_levers.py [--seeds 3] [--time 1.0] [--problems a,b]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

VARIANTS = {
    "before": dict(direct=False, memo=False, min_cut=0.0),
    "direct callbacks": dict(direct=True, memo=False, min_cut=0.0),
    "shortcutter": dict(direct=False, memo=True, min_cut=None),
    "after": dict(direct=True, memo=True, min_cut=None),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time", type=float, default=1.0)
    ap.add_argument("--problems", default="")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--phases", nargs=2, metavar=("PROBLEM", "SEED"),
                    help="only the per-phase split of one problem and seed, per variant "
                         "(perf's phase_split, best of --repeats)")  # fmt: skip
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()

    from cspace_ompl import plan
    from cspace_ompl.planning import _callbacks, _shortcut
    from cspace_ompl.scene import ModelCache, load_scene
    from cspace_ompl.scene._validate import validate_path

    names = sorted(p.stem for p in (ROOT / "tests/data/perf").glob("*_[0-9].yaml"))
    if args.problems:
        names = [n for n in names if n in args.problems.split(",")]
    chosen = [v for v in args.variants.split(",") if v]
    if args.phases:
        _phases(args, chosen)
        return
    cache = ModelCache()
    scenes = {n: load_scene(ROOT / "tests/data/perf" / f"{n}.yaml", cache=cache) for n in names}
    first = scenes[names[0]]
    q0 = first.queries[0]
    plan(first.checker, q0.start, q0.goal, time=0.2, seed=999, goal_tolerance=q0.tolerance)
    default_cut = _shortcut.MIN_CUT
    rows = {v: [] for v in chosen}
    for n, sc in scenes.items():
        q = sc.queries[0]
        params = sc.planner.params or None
        for s in range(1, args.seeds + 1):
            for v in chosen:
                cfg = VARIANTS[v]
                _callbacks.DIRECT_CALLBACKS = cfg["direct"]
                _shortcut.MEMO = cfg["memo"]
                _shortcut.MIN_CUT = default_cut if cfg["min_cut"] is None else cfg["min_cut"]
                c = time.process_time()
                try:
                    r = plan(sc.checker, q.start, q.goal, planner="RRTConnect", time=args.time,
                             seed=s, goal_tolerance=q.tolerance, params=params)  # fmt: skip
                finally:
                    _callbacks.DIRECT_CALLBACKS, _shortcut.MEMO = True, True
                    _shortcut.MIN_CUT = default_cut
                r.extra["cpu_s"] = time.process_time() - c
                ok = bool(validate_path(sc.checker, r.path).valid) if r.solved else None
                rows[v].append((n, s, r, ok))
    both = [
        i for i in range(len(rows[chosen[0]])) if all(rows[v][i][2].solved for v in chosen)
    ]  # fmt: skip
    print(f"{len(names)} problems x {args.seeds} seeds, {args.time:g} s limit, default settings")
    print(f"{'variant':18s} {'median ms':>9s} {'CPU ms':>7s} {'success':>8s} {'plan ms':>8s} "
          f"{'simpl ms':>9s} {'length':>8s} {'invalid':>7s}")  # fmt: skip
    for v in chosen:
        res = rows[v]
        solved = [r for _, _, r, _ in res if r.solved]
        print(
            f"{v:18s} {statistics.median(r.total_time_s for _, _, r, _ in res) * 1e3:9.1f} "
            f"{statistics.median(r.extra['cpu_s'] for _, _, r, _ in res) * 1e3:7.1f} "
            f"{np.mean([r.solved for _, _, r, _ in res]):8.2f} "
            f"{statistics.median(r.plan_time_s for r in solved) * 1e3:8.1f} "
            f"{statistics.median(r.simplify_time_s for r in solved) * 1e3:9.1f} "
            f"{np.mean([res[i][2].length for i in both]):8.3f} "
            f"{sum(ok is False for *_, ok in res):7d}"
        )
    a, b = chosen[0], chosen[-1]
    print(f"\nper problem, median ms (total / plan / simplify, CPU): {a} -> {b}")
    for n in names:
        cells = []
        for v in (a, b):
            rs = [r for m, _, r, _ in rows[v] if m == n]
            med = [statistics.median(getattr(r, k) for r in rs) * 1e3
                   for k in ("total_time_s", "plan_time_s", "simplify_time_s")]  # fmt: skip
            cpu = statistics.median(r.extra["cpu_s"] for r in rs) * 1e3
            cells.append("/".join(f"{x:.1f}" for x in med) + f", {cpu:.1f} "
                          f"({sum(r.solved for r in rs)} ok)")  # fmt: skip
        print(f"  {n:20s} {cells[0]:>36s} -> {cells[1]}")


def _set(v: str, default_cut: float) -> None:
    from cspace_ompl.planning import _callbacks, _shortcut

    cfg = VARIANTS[v]
    _callbacks.DIRECT_CALLBACKS = cfg["direct"]
    _shortcut.MEMO = cfg["memo"]
    _shortcut.MIN_CUT = default_cut if cfg["min_cut"] is None else cfg["min_cut"]


def _phases(args, chosen) -> None:
    """perf's per-phase split of one problem and seed, per variant, interleaved; each
    phase the best of the repeats (on this loaded machine a run that is descheduled
    once gains a whole time slice, 4-8 ms, in whichever phase it was in)."""
    from cspace_ompl import plan
    from cspace_ompl.bench.perf_startup import phase_split
    from cspace_ompl.planning import _shortcut
    from cspace_ompl.scene import load_scene

    name, seed = args.phases[0], int(args.phases[1])
    sc = load_scene(ROOT / "tests/data/perf" / f"{name}.yaml")
    q = sc.queries[0]
    plan(sc.checker, q.start, q.goal, time=0.2, seed=999, goal_tolerance=q.tolerance)
    default_cut = _shortcut.MIN_CUT
    keys = (
        "state_evaluations_ms",
        "fcl_ms",
        "checker_python_ms",
        "ompl_sampling_nn_crossing_ms",
        "plan_setup_ms",
        "simplification_ms",
        "total_ms",
    )
    got = {v: {k: [] for k in keys} for v in chosen}
    for _ in range(args.repeats):
        for v in chosen:
            _set(v, default_cut)
            try:
                ph = phase_split(sc.checker, q, seed, args.time, sc.planner.params or None)
            finally:
                _set("after", default_cut)
            for k in keys:
                got[v][k].append(ph[k])
    print(f"{name} seed {seed}: per-phase ms, best of {args.repeats} (interleaved)")
    print(f"{'phase':30s} " + " ".join(f"{v:>17s}" for v in chosen))
    for k in keys:
        cells = " ".join(f"{min(got[v][k]):17.2f}" for v in chosen)
        print(f"{k.removesuffix('_ms'):30s} {cells}")


if __name__ == "__main__":
    main()
