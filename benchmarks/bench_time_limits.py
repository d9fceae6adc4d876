"""How far past its time limit a plan returns: idle, and beside CPU-bound processes.

The README (Robustness) promises that a plan returns within ``limit + 10% + 50 ms``
on an idle machine. This measures the *overrun*, wall time minus the limit, of
plans that run to their limit or past it:

* ``state 4ms <planner>`` -- a 4 ms state checker on T², a goal behind an obstacle
  (RRTConnect, RRT, PRM, RRT*, KPIECE1; limit 0.4 s), as in tests/test_time_limits.py;
* ``edge 20ms`` -- a 20 ms edge checker (RRTConnect, limit 0.5 s);
* ``cutoff 30ms RRT*`` -- a 30 ms state checker that outlives the limit (0.3 s);
* ``cpu 4ms RRT*`` -- a checker that burns 4 ms of CPU per call (RRT*, 0.4 s): beside
  CPU-bound processes each call takes longer in wall time;
* ``robot RRT*`` -- the real 2R checker with RRT*, which always runs to its limit (0.3 s).

Each case is planned ``--repeats`` times under two conditions: as the machine is
("idle": nothing of ours beside it; the 1-minute load average is printed, because a
shared machine is never idle, and it lags), and with ``--hogs`` CPU-bound processes
beside it. It prints
per case and condition the median and max overrun and the share of plans within
the promise, on the wall time and on the wall time less the time the planning thread
waited for a CPU (what the tests bound, tests/wallclock.py), then the pooled
distribution (median, p90, max) per condition, and the largest ratio of time to
promise, which the tests' margin (2 × promise + 0.3 s) must cover.

Run:  python benchmarks/bench_time_limits.py [--repeats 5] [--hogs 2]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from _cpu_hogs import cpu_hogs, load_average
from wallclock import SchedClock  # the tests' own clock

import cspace_ompl as co

ROOT = Path(__file__).resolve().parents[1]
START, GOAL = [1.0, 0.0], [3.0, 0.2]


def promise(limit: float) -> float:
    """The README's figure: limit + 10% + 50 ms."""
    return 1.1 * limit + 0.05


def slow(delay: float):
    def is_valid(q) -> bool:
        time.sleep(delay)
        return not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6)

    return is_valid


def busy(cpu_s: float):
    """A checker that burns ``cpu_s`` of CPU time per call (a real checker is CPU-bound:
    beside other processes, each call takes longer in wall time)."""

    def is_valid(q) -> bool:
        t = time.thread_time()
        while time.thread_time() - t < cpu_s:
            pass
        return not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6)

    return is_valid


def slow_edge(spec, delay: float):
    free = slow(0.0)

    def edge(q1, q2) -> bool:
        time.sleep(delay)
        return all(free(q) for q in spec.densify(np.stack([q1, q2]), 0.01))

    return edge


def cases():
    """``(name, limit, plan(seed))`` of every measured case."""
    spec = co.torus(2)
    out = []
    for planner in ("RRTConnect", "RRT", "PRM", "RRTstar", "KPIECE1"):
        out.append(
            (
                f"state 4ms {planner}",
                0.4,
                lambda s, p=planner: co.plan(
                    spec, START, GOAL, slow(0.004), planner=p, time=0.4, seed=s
                ),
            )
        )
    out.append(
        (
            "edge 20ms RRTConnect",
            0.5,
            lambda s: co.plan(
                spec, START, GOAL, slow(0.0), check_motion=slow_edge(spec, 0.02), time=0.5, seed=s
            ),
        )
    )
    out.append(
        (
            "cutoff 30ms RRTstar",
            0.3,
            lambda s: co.plan(spec, START, GOAL, slow(0.03), planner="RRTstar", time=0.3, seed=s),
        )
    )
    out.append(
        (
            "cpu 4ms RRTstar",
            0.4,
            lambda s: co.plan(spec, START, GOAL, busy(0.004), planner="RRTstar", time=0.4, seed=s),
        )
    )
    scene = co.load_scene(ROOT / "tests" / "data" / "scenes" / "2r_seam.yaml")
    out.append(
        (
            "robot RRTstar",
            0.3,
            lambda s: scene.plan("across_seam", planner="RRTstar", time=0.3, seed=s),
        )
    )
    return out


def measure(all_cases, repeats: int) -> dict[str, list[tuple[float, float, float]]]:
    """``case -> [(wall, busy, limit), ...]``; ``busy`` is the wall time less the time
    this thread waited for a CPU (tests/wallclock.py)."""
    out: dict[str, list[tuple[float, float, float]]] = {}
    for name, limit, run in all_cases:
        for k in range(repeats):
            with SchedClock() as clock:
                run(k + 1)
            out.setdefault(name, []).append((clock.wall, clock.busy, limit))
    return out


def ms(x: float) -> str:
    return f"{1000 * x:+.0f} ms"


def report(condition: str, results: dict[str, list[tuple[float, float, float]]]) -> None:
    print(f"\n{condition}")
    head = ("case", "limit", "promise allows", "overrun median", "max", "within")
    head += ("less CPU wait: median", "max", "within")
    rows = [head]
    walls, busys = [], []
    for name, runs in results.items():
        lim = runs[0][2]
        over = [w - lim for w, _, lim in runs]
        over_b = [b - lim for _, b, lim in runs]
        walls += [(w, lim) for w, _, lim in runs]
        busys += [(b, lim) for _, b, lim in runs]
        rows.append(
            (
                name,
                f"{lim:g} s",
                ms(promise(lim) - lim),
                ms(statistics.median(over)),
                ms(max(over)),
                f"{sum(w <= promise(lim) for w, _, lim in runs)}/{len(runs)}",
                ms(statistics.median(over_b)),
                ms(max(over_b)),
                f"{sum(b <= promise(lim) for _, b, lim in runs)}/{len(runs)}",
            )
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    for r in rows:
        print("  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    for what, pairs in (("wall time", walls), ("wall time less CPU wait", busys)):
        over = [t - lim for t, lim in pairs]
        q = np.quantile(over, [0.5, 0.9])
        n_in = sum(t <= promise(lim) for t, lim in pairs)
        ratio = max(t / promise(lim) for t, lim in pairs)
        print(
            f"  {what}, all {len(pairs)} plans: overrun median {ms(q[0])}, p90 {ms(q[1])}, "
            f"max {ms(max(over))}; within the promise {n_in}/{len(pairs)}; "
            f"largest time / promise {ratio:.2f}"
        )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="plans per case and condition")
    ap.add_argument("--hogs", type=int, default=2, help="CPU-bound processes beside the plans")
    args = ap.parse_args(argv)
    all_cases = cases()
    for _, _, run in all_cases:  # warm up: imports, compiled kernels, OMPL
        run(0)
    print("time-limit overrun = wall time - limit; the promise allows 10% + 50 ms")
    print(f"{args.repeats} plans per case; machine: {load_average()} before the idle run")
    report(f"idle: nothing of ours beside it ({load_average()})", measure(all_cases, args.repeats))
    with cpu_hogs(args.hogs):
        results = measure(all_cases, args.repeats)
        cond = f"with {args.hogs} CPU-bound processes beside it ({load_average()})"
    report(cond, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
