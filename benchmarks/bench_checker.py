"""Throughput of the FCL checker for the 7-DoF arm among 10 boxes.

Prints, as medians over repeats (this machine is noisy), the states per second of
* the naive baseline (yourdfpy FK + per-link FCL, one state per call),
* RobotChecker.is_valid (one state per call) and is_valid_batch,
* RobotChecker.check_motion (edges per second, and the states inside them),
for the primitive and the mesh variant, with ratios against the baseline.

Run:  python benchmarks/bench_checker.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from cspace_ompl.bench.naive import NaiveChecker
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.robot import load_robot

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def boxes() -> World:
    obs = []
    for i in range(10):
        t = np.eye(4)
        t[:3, 3] = [0.55 * np.cos(0.63 * i), 0.55 * np.sin(0.63 * i), 0.15 + 0.08 * i]
        obs.append(Obstacle(f"box{i}", "box", (0.15, 0.15, 0.15), t))
    return World(obs)


def timed(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def measure(name: str, args, rng) -> None:
    model = load_robot(ROBOTS / name)
    chk = RobotChecker(model, boxes(), srdf=ROBOTS / name.replace(".urdf", ".srdf"))
    naive = NaiveChecker(model, chk.world, chk.self_pairs, chk.group)
    Q = chk.spec.sample(rng, args.states)
    valid = chk.is_valid_batch(Q)
    agree = np.array_equal(valid, [naive.is_valid(q) for q in Q])
    n_naive = min(args.states, 150)
    t_naive = timed(lambda: [naive.is_valid(q) for q in Q[:n_naive]], args.repeats) / n_naive
    t_single = timed(lambda: [chk.is_valid(q) for q in Q], args.repeats) / len(Q)
    t_batch = timed(lambda: chk.is_valid_batch(Q), args.repeats) / len(Q)
    good = Q[valid]
    lo = [c.lower for c in chk.spec.components]
    hi = [c.upper for c in chk.spec.components]
    pairs = [(a, np.clip(a + rng.normal(0, 0.15, 8), lo, hi)) for a in good[: args.edges]]
    chk.reset_counters()
    t_edges = timed(lambda: [chk.check_motion(a, b) for a, b in pairs], args.repeats)
    per_edge = chk.state_checks / (args.repeats * len(pairs))
    print(
        f"== {name}: {len(chk.shapes)} shapes, {len(chk.self_pairs)} self pairs, "
        f"{len(chk.world)} boxes; {valid.mean():.0%} of random states valid; "
        f"verdicts agree with the naive baseline: {agree}"
    )
    print(f"  naive baseline    {1 / t_naive:9.0f} states/s ({t_naive * 1e6:7.1f} us/state)")
    print(
        f"  is_valid (single) {1 / t_single:9.0f} states/s ({t_single * 1e6:7.1f} us/state)"
        f"  x{t_naive / t_single:6.1f}"
    )
    print(
        f"  is_valid_batch    {1 / t_batch:9.0f} states/s ({t_batch * 1e6:7.1f} us/state)"
        f"  x{t_naive / t_batch:6.1f}"
    )
    print(
        f"  check_motion      {len(pairs) / t_edges:9.0f} edges/s  "
        f"({t_edges / len(pairs) * 1e3:6.2f} ms/edge, {per_edge:.0f} states/edge at "
        f"{chk.resolution * 100:.0f} cm, {per_edge * len(pairs) / t_edges:.0f} states/s)"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--states", type=int, default=400)
    ap.add_argument("--edges", type=int, default=40)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    for name in ("arm7.urdf", "arm7_mesh.urdf"):
        measure(name, args, rng)


if __name__ == "__main__":
    main()
