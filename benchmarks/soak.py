"""Soak test: thousands of random queries in one process.

Plans ``--n2r`` random queries on the 2R arm and ``--n7`` on the 7-DoF arm (random
valid start and goal, RRTConnect, short time limits), then reports

* the resident memory after warm-up (the first 10% of queries) and at the end,
  and the growth in per cent (target: under 10%);
* the exceptions raised, by type (target: none other than CspaceError);

and prints nothing else on stderr, so a caller can check that no nanobind
"leaked" lines appear at exit.

Run:  python benchmarks/soak.py [--n2r 10000] [--n7 1000] [--json]
"""

from __future__ import annotations

import argparse
import collections
import json
import time
from pathlib import Path

import numpy as np

import cspace_ompl as co
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.errors import CspaceError
from cspace_ompl.robot import load_robot

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def rss_mb() -> float:
    """Current resident set size (MB), from /proc."""
    with open("/proc/self/statm") as fh:
        pages = int(fh.read().split()[1])
    import os

    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def pose(x, y, z=0.0):
    t = np.eye(4)
    t[:3, 3] = [x, y, z]
    return t


def checkers():
    arm2 = load_robot(ROBOTS / "planar_2r.urdf")
    two = RobotChecker(
        arm2,
        World(
            [
                Obstacle("a", "cylinder", (0.2, 1.0), pose(1.3, 0.6)),
                Obstacle("b", "cylinder", (0.15, 1.0), pose(-1.0, -1.0)),
            ]
        ),
    )
    arm7 = load_robot(ROBOTS / "arm7.urdf")
    seven = RobotChecker(
        arm7,
        World(
            [
                Obstacle("table", "box", (0.8, 1.2, 0.04), pose(0.65, 0.0, 0.2)),
                Obstacle("crate", "box", (0.15, 0.3, 0.3), pose(0.5, 0.0, 0.37)),
                Obstacle("post", "cylinder", (0.04, 0.6), pose(0.3, 0.4, 0.5)),
            ]
        ),
        srdf=ROBOTS / "arm7.srdf",
    )
    return two, seven


def soak(
    checker,
    n: int,
    rng,
    time_limit: float,
    *,
    errors: collections.Counter,
    rss: list,
    label: str,
    progress: bool,
) -> dict:
    solved = 0
    warm = max(1, n // 10)
    t0 = time.perf_counter()
    for i in range(n):
        a, b = checker.spec.sample(rng, 2)
        try:
            res = co.plan(
                checker,
                a,
                b,
                planner="RRTConnect",
                time=time_limit,
                seed=int(rng.integers(1, 2**31)),
            )
            solved += res.solved
        except CspaceError as exc:  # a start or goal in collision: expected, counted
            errors[type(exc).__name__] += 1
        except Exception as exc:
            errors["UNEXPECTED " + type(exc).__name__] += 1
        if i + 1 == warm:
            rss.append(rss_mb())
        if progress and (i + 1) % max(1, n // 10) == 0:
            print(f"  {label}: {i + 1}/{n}", flush=True)
    return {"queries": n, "solved": solved, "seconds": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n2r", type=int, default=10_000)
    ap.add_argument("--n7", type=int, default=1_000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rng = np.random.default_rng(2026)
    two, seven = checkers()
    errors: collections.Counter = collections.Counter()
    rss: list[float] = []
    start = rss_mb()
    r2 = soak(two, args.n2r, rng, 0.2, errors=errors, rss=rss, label="2R", progress=not args.json)
    mid = rss_mb()
    r7 = soak(
        seven, args.n7, rng, 0.5, errors=errors, rss=rss, label="7-DoF", progress=not args.json
    )
    end = rss_mb()
    warm2, warm7 = [*rss, start, start][:2]
    growth2 = 100.0 * (mid - warm2) / warm2
    growth7 = 100.0 * (end - warm7) / warm7
    out = {
        "2r": r2,
        "7dof": r7,
        "rss_start_mb": start,
        "rss_2r_after_warmup_mb": warm2,
        "rss_after_2r_mb": mid,
        "rss_7dof_after_warmup_mb": warm7,
        "rss_end_mb": end,
        "rss_growth_2r_pct": growth2,
        "rss_growth_7dof_pct": growth7,
        "rss_growth_after_warmup_pct": max(growth2, growth7),
        "errors": dict(errors),
        "unexpected": sum(v for k, v in errors.items() if k.startswith("UNEXPECTED")),
    }
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k}: {v}")


if __name__ == "__main__":
    main()
