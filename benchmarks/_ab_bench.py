"""The A/B measurement that ``bench_kernels.py`` (old vs new kernels) and
``bench_pair_tables.py`` (tables off vs on) share: one checker, a switch between
the two variants, interleaved runs, best times per state and edge, verdicts
compared, and RRTConnect plans with seeds alternating in order."""

from __future__ import annotations

import statistics
import time

import numpy as np


def best_time(fn, repeats: int = 5) -> float:
    """Seconds of the fastest of ``repeats`` calls of ``fn`` (after one warm-up)."""
    fn()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def sample(chk, rng):
    """The states (400, d) and random edges (200) the variants are timed on."""
    from cspace_ompl.bench.perf import _random_edges

    Q = np.ascontiguousarray(chk.spec.sample(rng, 400))
    return Q, _random_edges(chk, rng, 200)


def measure(sc, switch, labels, Q, E, plan_seeds: int, single=None) -> dict:
    """``{key}_{label}`` µs (batch, single, edge, kedge: best of 3 interleaved rounds),
    ``disagree_states``/``disagree_edges`` and ``plan_{label}`` (ms, solved) rows.

    ``switch(label)`` selects a variant on the scene's checker; ``single(label)``
    gives the per-state call to time (default: the checker's ``is_valid``). The
    checker is left on the second label.
    """
    chk = sc.checker
    fast = chk._fast
    out, verdicts = {}, {}
    for which in tuple(labels) * 3:  # interleaved; keep the best
        switch(which)
        one = chk.is_valid if single is None else single(which)
        t_batch = best_time(lambda: fast.classify(Q)) / len(Q)
        t_single = best_time(lambda: [one(q) for q in Q]) / len(Q)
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
    o, n = (verdicts[w] for w in labels)
    out["disagree_states"] = int(np.sum(o[0] != n[0]) + np.sum(o[1] != n[1]))
    out["disagree_edges"] = int(np.sum(o[2] != n[2]))
    if plan_seeds:
        from cspace_ompl import plan

        q = sc.queries[0]
        params = sc.planner.params or None
        for which in labels:
            out[f"plan_{which}"] = []
        for s in range(plan_seeds):
            for which in labels if s % 2 == 0 else labels[::-1]:
                switch(which)
                r = plan(
                    chk, q.start, q.goal, planner="RRTConnect", time=1.0, seed=s + 1,
                    goal_tolerance=q.tolerance, params=params,
                )  # fmt: skip
                out[f"plan_{which}"].append((r.total_time_s * 1e3, bool(r.solved)))
    switch(labels[1])
    return out


def report(rows, labels, what: str, extra: tuple[str, str, str] | None = None) -> None:
    """Print the per-scene table, the medians over scenes, the planning medians and
    the verdict disagreements; ``extra = (key, header, format)`` adds a column."""
    a, b = labels
    print(f"per state/edge (best of interleaved runs), µs; ratio = {a} / {b}")
    hdr = f"{'scene':20s} {'batch ' + a:>9s} {b:>6s} {'single ' + a:>10s} {b:>6s}"
    hdr += f" {'edge ' + a:>9s} {b:>7s} {'kernel ' + a:>10s} {b:>7s}"
    if extra:
        hdr += f" {extra[1]:>6s}"
    print(hdr + f" {'disagree s/e':>12s}")
    for r in rows:
        line = (
            f"{r['scene']:20s} {r['batch_' + a]:9.2f} {r['batch_' + b]:6.2f} "
            f"{r['single_' + a]:10.2f} {r['single_' + b]:6.2f} {r['edge_' + a]:9.1f} "
            f"{r['edge_' + b]:7.1f} {r['kedge_' + a]:10.1f} {r['kedge_' + b]:7.1f} "
        )
        if extra:
            line += f"{r[extra[0]]:{extra[2]}} "
        print(line + f"{r['disagree_states']:6d}/{r['disagree_edges']}")
    print("median over scenes:")
    for key in ("batch", "single", "edge", "kedge"):
        o = statistics.median(r[f"{key}_{a}"] for r in rows)
        n = statistics.median(r[f"{key}_{b}"] for r in rows)
        print(f"  {key:7s} {a} {o:8.2f} µs  {b} {n:8.2f} µs  ratio {o / n:5.2f}")
    planned = [r for r in rows if f"plan_{a}" in r]
    if planned:
        print("planning, RRTConnect default settings, 1 s limit: median plan+simplify ms")
        all_o, all_n = [], []
        for r in planned:
            o = [t for t, _ in r[f"plan_{a}"]]
            n = [t for t, _ in r[f"plan_{b}"]]
            all_o += o
            all_n += n
            so = sum(ok for _, ok in r[f"plan_{a}"])
            sn = sum(ok for _, ok in r[f"plan_{b}"])
            print(
                f"  {r['scene']:20s} {a} {statistics.median(o):7.1f} ({so}/{len(o)} solved)"
                f"  {b} {statistics.median(n):7.1f} ({sn}/{len(n)} solved)"
                f"  ratio {statistics.median(o) / statistics.median(n):5.2f}"
            )
        mo, mn = statistics.median(all_o), statistics.median(all_n)
        print(f"  {'all':20s} {a} {mo:7.1f}  {b} {mn:7.1f}  ratio {mo / mn:5.2f}")
    bad = sum(r["disagree_states"] + r["disagree_edges"] for r in rows)
    print(f"verdict disagreements {what}: {bad}")
