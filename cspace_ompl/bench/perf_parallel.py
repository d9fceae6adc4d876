"""``cspace-ompl perf``'s parallel figures: the portfolio, the warm pool's overhead, plan_many.

Run after the single-attempt plans, on the same problems and seeds:

* ``success_rate_workers2`` -- ``plan(..., portfolio=2)`` (first solution wins)
  per problem and seed, with the same wall-clock limit as the single plans;
  every returned path is re-checked with ``validate_path``
  (``portfolio_invalid_paths``).
* ``success_rate_workers2_cpu`` -- the same portfolios with ``deterministic=True``
  and a wall limit :data:`CPU_STRETCH` times longer, each attempt run to its own
  end: a case counts as solved when one of its attempts solved within the time
  limit **of its own CPU time**. That is what two idle cores would give; on a
  machine shared with other work the wall-clock figure above is lower.
* ``success_rate_projected8`` -- the chance that at least one of 8 independent
  attempts solves within the limit: per problem, ``1 − (1 − p)^8`` with ``p``
  the share of the measured attempts (attempts 0 and 1 of the deterministic runs,
  every seed) that solved within the limit of CPU time; averaged over problems.
  ``success_rate_projected8_wall`` does the same with the single plans'
  wall-clock outcomes.
* ``pool_overhead_ms`` -- median over :data:`OVERHEAD_CALLS` calls of the wall
  time of ``plan(..., portfolio=2)`` minus the median of ``portfolio=1`` calls
  with the same seeds (interleaved), on a warm pool, on the perf problem with
  the quickest plans (where attempt 0 mostly answers before the workers are
  woken: ``portfolio2_workers_started`` counts the calls that woke them).
  ``pool_overhead_eager_ms`` is the same with every attempt started at once
  (``HEDGE_CPU_S = 0``: the pool's full cost: dispatch, replica check, a second
  planner competing for the cores); of those calls, ``pool_overhead_direct_ms``
  is the median of (call wall time − attempt 0's own time) and
  ``pool_overhead_cpu_ms`` the median CPU time this process spent beyond attempt
  0's own thread.
* ``pool_startup_s`` -- the first portfolio call's start-up: worker processes and
  their robot replicas (reported apart from every plan time).
* ``plan_many_speedup`` -- the perf queries × :data:`PLAN_MANY_SEEDS` seeds with
  ``plan_many`` here, one after another, against ``workers=2`` (warm pool, replicas
  built first, start-up apart: ``plan_many_startup_s``);
  ``plan_many_speedup_cpu`` divides the serial CPU time by the CPU time of the
  busiest worker (the speed-up two idle cores would show);
  ``plan_many_speedup_dask`` the same batch on a local Dask cluster of 2
  single-threaded worker processes.
* ``load_average`` -- the 1-minute load average before and after.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["parallel_figures", "parallel_lines"]

#: The deterministic portfolio runs get this many times the time limit of wall time.
CPU_STRETCH = 4.0
#: Paired calls of portfolio=1 and portfolio=2 for the pool overhead.
OVERHEAD_CALLS = 20
#: Seeds per perf query in the plan_many batch (14 queries x 15 = 210).
PLAN_MANY_SEEDS = 15
#: The attempts the projection assumes.
PROJECTED_ATTEMPTS = 8


def _log(msg: str) -> None:
    sys.stderr.write(msg + "\n")
    sys.stderr.flush()


def parallel_figures(problems, plan_time: float, plan_seeds: int, per_problem: list,
                     dask: bool = True) -> dict:  # fmt: skip
    """Every figure of the module docstring, and a ``parallel`` block of details."""
    out = {"load_average": {"before": os.getloadavg()[0]}}
    out.update(_portfolio(problems, plan_time, plan_seeds, per_problem))
    out.update(_overhead(problems, plan_time))
    out.update(_plan_many(problems, plan_time, dask))
    out["load_average"]["after"] = os.getloadavg()[0]
    return out


def _query(p):
    q = p.scene.queries[0]
    return q, (p.scene.planner.params or None)


def _portfolio(problems, plan_time, plan_seeds, per_problem) -> dict:
    from .. import plan
    from ..scene import validate_path

    _log("perf: portfolio=2 (first wins), starting the worker pool")
    rows, startups, invalid = [], [], 0
    for p in problems:
        q, params = _query(p)
        for s in range(1, plan_seeds + 1):
            r = plan(p.fast, q.start, q.goal, planner="RRTConnect", time=plan_time, seed=s,
                     goal_tolerance=q.tolerance, params=params, portfolio=2)  # fmt: skip
            info = r.extra["portfolio"]
            startups.append(info["startup_s"])
            if r.solved:
                invalid += not validate_path(p.fast, r.path).valid
            rows.append({"problem": Path(p.path).stem, "seed": s, "solved": r.solved,
                         "ms": r.total_time_s * 1e3, "winner": info["winner"],
                         "lost": info["lost"]})  # fmt: skip
    _log(f"perf: portfolio=2, deterministic, {CPU_STRETCH:g}x the wall limit (CPU-time figures)")
    det, samples = [], {}
    for p in problems:
        q, params = _query(p)
        name = Path(p.path).stem
        for s in range(1, plan_seeds + 1):
            r = plan(p.fast, q.start, q.goal, planner="RRTConnect", time=plan_time * CPU_STRETCH,
                     seed=s, goal_tolerance=q.tolerance, params=params, portfolio=2,
                     deterministic=True)  # fmt: skip
            ok = [bool(a["solved"]) and a["cpu_s"] is not None and a["cpu_s"] <= plan_time
                  for a in r.extra["portfolio"]["attempts"]]  # fmt: skip
            det.append(any(ok))
            samples.setdefault(name, []).extend(ok)
    wall = {}
    for row in per_problem:
        wall.setdefault(row["problem"], []).append(bool(row["fast_solved"]))
    n = PROJECTED_ATTEMPTS
    proj = [1 - (1 - float(np.mean(v))) ** n for v in samples.values()]
    proj_wall = [1 - (1 - float(np.mean(v))) ** n for v in wall.values()]
    return {
        "success_rate_workers2": float(np.mean([r["solved"] for r in rows])),
        "success_rate_workers2_cpu": float(np.mean(det)),
        "success_rate_projected8": float(np.mean(proj)),
        "success_rate_projected8_wall": float(np.mean(proj_wall)),
        "portfolio_invalid_paths": invalid,
        "pool_startup_s": startups[0],
        "portfolio_median_ms": statistics.median(r["ms"] for r in rows),
        "parallel": {
            "portfolio_runs": rows,
            "replica_startup_s": sum(startups[1:]),
            "attempt_success_by_problem": {k: float(np.mean(v)) for k, v in samples.items()},
        },
    }


def _overhead(problems, plan_time) -> dict:
    """Paired portfolio=1 / portfolio=2 calls on the problem with the quickest plans:
    as shipped (the workers start after attempt 0's first 20 ms of CPU), and with
    every attempt started at once (``HEDGE_CPU_S = 0``: the pool's full cost)."""
    from .. import plan
    from ..parallel import _portfolio

    p = min(problems, key=lambda p: Path(p.path).stem != "table_objects_1")
    q, params = _query(p)
    _log(f"perf: pool overhead, {OVERHEAD_CALLS} paired calls on {Path(p.path).stem}")
    one, two, eager, direct, cpu_extra, started = [], [], [], [], [], 0
    hedge = _portfolio.HEDGE_CPU_S
    for s in range(1, OVERHEAD_CALLS + 1):
        kw = dict(planner="RRTConnect", time=plan_time, seed=s, goal_tolerance=q.tolerance,
                  params=params)  # fmt: skip
        t = time.perf_counter()
        plan(p.fast, q.start, q.goal, portfolio=1, **kw)
        one.append(time.perf_counter() - t)
        t = time.perf_counter()
        r = plan(p.fast, q.start, q.goal, portfolio=2, **kw)
        two.append(time.perf_counter() - t)
        started += r.extra["portfolio"]["attempts"][1]["started"]
        _portfolio.HEDGE_CPU_S = 0.0
        try:
            t, c = time.perf_counter(), time.process_time()
            r = plan(p.fast, q.start, q.goal, portfolio=2, **kw)
            wall, cpu = time.perf_counter() - t, time.process_time() - c
        finally:
            _portfolio.HEDGE_CPU_S = hedge
        eager.append(wall)
        a0 = r.extra["portfolio"]["attempts"][0]
        direct.append(wall - (a0["time_s"] or 0.0))
        cpu_extra.append(cpu - (a0["cpu_s"] or 0.0))
    med = statistics.median
    return {
        "pool_overhead_ms": (med(two) - med(one)) * 1e3,
        "pool_overhead_eager_ms": (med(eager) - med(one)) * 1e3,
        "pool_overhead_direct_ms": med(direct) * 1e3,
        "pool_overhead_cpu_ms": med(cpu_extra) * 1e3,
        "portfolio1_median_ms": med(one) * 1e3,
        "portfolio2_median_ms": med(two) * 1e3,
        "portfolio2_eager_median_ms": med(eager) * 1e3,
        "portfolio2_workers_started": started,
    }


def _worker_cpu() -> dict[int, float]:
    from .._optional import require

    psutil = require("psutil", feature="measuring the worker processes' CPU time")

    from ..parallel import pool_status

    out = {}
    for w in pool_status()["workers"]:
        try:
            t = psutil.Process(w["pid"]).cpu_times()
            out[w["pid"]] = t.user + t.system
        except psutil.Error:
            pass
    return out


def _plan_many(problems, plan_time, dask: bool) -> dict:
    from ..parallel import plan_many

    queries = []
    for p in problems:
        q, params = _query(p)
        for s in range(1, PLAN_MANY_SEEDS + 1):
            queries.append({"checker": p.fast, "start": q.start, "goal": q.goal, "seed": s,
                            "goal_tolerance": q.tolerance, "params": params})  # fmt: skip
    kw = dict(planner="RRTConnect", time=plan_time, progress=False)
    _log(f"perf: plan_many, {len(queries)} queries, here")
    t, c = time.perf_counter(), time.process_time()
    serial = plan_many(None, queries, **kw)
    t_serial, cpu_serial = time.perf_counter() - t, time.process_time() - c
    _log(f"perf: plan_many, {len(queries)} queries, 2 local workers")
    from ..parallel._pool import get_pool

    get_pool().ensure(2)
    before = _worker_cpu()
    par = plan_many(None, queries, workers=2, **kw)
    after = _worker_cpu()
    used = {k: after[k] - before.get(k, 0.0) for k in after}
    busiest = max(used.values(), default=float("nan"))
    out = {
        "plan_many_speedup": t_serial / par.wall_s,
        "plan_many_speedup_cpu": cpu_serial / busiest if busiest > 0 else None,
        "plan_many_startup_s": par.startup_s,
        "plan_many_speedup_dask": None,
    }
    detail = {"queries": len(queries), "serial_s": t_serial, "serial_cpu_s": cpu_serial,
              "workers2_s": par.wall_s, "workers2_busiest_cpu_s": busiest,
              "workers2_cpu_s": sorted(used.values()),
              "solved_serial": sum(r.solved for r in serial),
              "solved_workers2": sum(r.solved for r in par),
              "errors_workers2": sum(type(r).__name__ == "BatchError" for r in par)}  # fmt: skip
    if dask:
        from .._optional import require
        from ..errors import MissingDependencyError

        try:
            LocalCluster = require("distributed", feature="plan_many on Dask").LocalCluster
        except MissingDependencyError:
            detail["dask"] = "not installed"
        else:
            _log(f"perf: plan_many, {len(queries)} queries, a local Dask cluster of 2 workers")
            t = time.perf_counter()
            with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster:  # fmt: skip
                detail["dask_cluster_start_s"] = time.perf_counter() - t
                dres = plan_many(None, queries, dask=cluster.scheduler_address, **kw)
            out["plan_many_speedup_dask"] = t_serial / dres.wall_s
            detail.update(dask_s=dres.wall_s, dask_startup_s=dres.startup_s,
                          solved_dask=sum(r.solved for r in dres))  # fmt: skip
    out["plan_many"] = detail
    return out


def parallel_lines(r: dict) -> list[str]:
    """The printed lines of the parallel figures (none when they were not measured)."""
    if "success_rate_workers2" not in r:
        return []
    la = r["load_average"]
    pm = r.get("plan_many", {})
    dask = r.get("plan_many_speedup_dask")
    cpu = r.get("plan_many_speedup_cpu")
    return [
        f"portfolio=2 (first wins): success at {r['plan_time_limit_s']:g} s "
        f"{r['success_rate_workers2']:.2f} (by each attempt's CPU time "
        f"{r['success_rate_workers2_cpu']:.2f}); projected for {PROJECTED_ATTEMPTS} attempts "
        f"{r['success_rate_projected8']:.2f} (wall-clock single plans: "
        f"{r['success_rate_projected8_wall']:.2f}); invalid paths {r['portfolio_invalid_paths']}",
        f"warm pool: overhead of portfolio=2 over portfolio=1 {r['pool_overhead_ms']:.1f} ms "
        f"(median of {OVERHEAD_CALLS}; all attempts at once {r['pool_overhead_eager_ms']:.1f} "
        f"ms, of which outside attempt 0 {r['pool_overhead_direct_ms']:.1f} ms, CPU "
        f"{r['pool_overhead_cpu_ms']:.1f} ms); start-up {r['pool_startup_s']:.2f} s (apart)",
        f"plan_many, {pm.get('queries')} queries: 2 workers {r['plan_many_speedup']:.2f}x one "
        f"({pm.get('serial_s', 0):.1f} s -> {pm.get('workers2_s', 0):.1f} s"
        + (f"; by CPU time {cpu:.2f}x" if cpu else "")
        + ")"
        + (f", Dask 2 workers {dask:.2f}x" if dask else "")
        + f"; load average {la['before']:.1f} -> {la['after']:.1f} on {os.cpu_count()} cores",
    ]
