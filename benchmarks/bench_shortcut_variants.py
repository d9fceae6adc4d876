"""Variants of the direct shortcutter on the same raw paths: time, work and length.

Each perf scene that solves within 1 s is planned once per seed without
simplification (default settings); every variant then shortens **the same raw
paths** with the dense (validate-density) edge check that ``plan()`` uses.
Reported per variant: the median and total CPU time (best of ``--repeats``,
``time.process_time``, which the other sessions' load inflates less than wall
time), the state evaluations of the compiled check (deterministic: the cost
without the noise), the edge checks made, the mean and median length as a
fraction of the raw path's, and how many results fail ``validate_path``.

    python benchmarks/bench_shortcut_variants.py [--seeds 3] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
HARD = ("cage_1", "cage_2", "bookshelf_thin_1")  # unsolved at 1 s: no raw path


def variants():
    """name -> keyword arguments of ``shortcut_path`` (``"prefilter"``: the planner's
    own check first; ``"budget"``: (floor, factor) on state evaluations)."""
    return {
        "before (no memo, all cuts)": dict(memo=False, min_cut=0.0),
        "memo": dict(min_cut=0.0),
        "memo + min_cut 5e-3 (default)": dict(),
        "memo + min_cut 1e-2": dict(min_cut=1e-2),
        "memo + coarse prefilter": dict(min_cut=0.0, prefilter=True),
        "memo + min_gain 1e-2": dict(min_cut=0.0, min_gain=1e-2),
        "memo, 1 round": dict(min_cut=0.0, rounds=1),
        "memo, 2 rounds": dict(min_cut=0.0, rounds=2),
        "default + budget max(300, 1x plan evals)": dict(budget=(300, 1.0)),
        "default + budget max(1000, 3x plan evals)": dict(budget=(1000, 3.0)),
        "REDUCE only": dict(min_cut=0.0, rounds=0),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()

    from cspace_ompl import plan
    from cspace_ompl.planning._shortcut import shortcut_path
    from cspace_ompl.scene import ModelCache, load_scene
    from cspace_ompl.scene._validate import validate_path

    names = sorted(p.stem for p in (ROOT / "tests/data/perf").glob("*_[0-9].yaml"))
    cache = ModelCache()
    raws = []
    for name in names:
        if name in HARD:
            continue
        sc = load_scene(ROOT / "tests/data/perf" / f"{name}.yaml", cache=cache)
        chk, q = sc.checker, sc.queries[0]
        for s in range(1, args.seeds + 1):
            e0 = chk.state_evals
            r = plan(chk, q.start, q.goal, time=1.0, seed=s, goal_tolerance=q.tolerance,
                     simplify=False)  # fmt: skip
            if r.solved:
                raws.append((name, s, chk, r.path, chk.state_evals - e0))
    table = {k: {"t": [], "ev": 0, "calls": 0, "len": [], "bad": 0} for k in variants()}
    for _, s, chk, P, plan_evals in raws:
        for name, kw in variants().items():  # interleaved per path: load hits all alike
            kw = dict(kw)
            if kw.pop("prefilter", False):
                kw["prefilter"] = lambda a, b, chk=chk: chk.check_motion(a, b, "wrapped")
            budget = kw.pop("budget", None)
            best = float("inf")
            for _ in range(args.repeats):
                calls = [0]

                def edge_ok(a, b, chk=chk, calls=calls):
                    calls[0] += 1
                    return chk.check_motion_dense(a, b, "wrapped")

                e0 = chk.state_evals
                if budget is not None:
                    limit = max(budget[0], budget[1] * plan_evals)
                    kw["stop"] = lambda chk=chk, e0=e0, limit=limit: chk.state_evals - e0 >= limit
                rng = np.random.default_rng(s)
                t = time.process_time()
                out = shortcut_path(P, edge_ok, chk.spec, "wrapped", rng,
                                    time.perf_counter() + 5.0, **kw)  # fmt: skip
                best = min(best, time.process_time() - t)
                evals = chk.state_evals - e0
            row = table[name]
            row["t"].append(best * 1e3)
            row["ev"] += evals
            row["calls"] += calls[0]
            row["len"].append(chk.spec.length(out) / chk.spec.length(P))
            row["bad"] += not validate_path(chk, out).valid
    print(f"{len(raws)} raw paths ({args.seeds} seeds, perf scenes solved at 1 s); CPU ms "
          f"best of {args.repeats}; length as a fraction of the raw path")  # fmt: skip
    print(f"{'variant':42s} {'med ms':>7s} {'tot ms':>8s} {'evals':>7s} {'checks':>7s} "
          f"{'len mean':>9s} {'len med':>8s} {'invalid':>7s}")  # fmt: skip
    for name, row in table.items():
        print(f"{name:42s} {statistics.median(row['t']):7.2f} {sum(row['t']):8.1f} "
              f"{row['ev']:7d} {row['calls']:7d} {np.mean(row['len']):9.4f} "
              f"{np.median(row['len']):8.4f} {row['bad']:7d}")  # fmt: skip


if __name__ == "__main__":
    main()
