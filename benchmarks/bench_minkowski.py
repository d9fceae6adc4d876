"""Scaling of the convex Minkowski sum, 10^2 .. 10^5 vertices per polygon.

Prints the median wall time over repeats and the time per input vertex,
which stays roughly flat for the linear-time merge (normalisation of both
inputs included, as a user calls it). The inputs are jittered n-gons on two
ellipses, written clockwise from a random start vertex so that the
normalisation does real work.

Usage::

    PYTHONPATH=. python benchmarks/bench_minkowski.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from cspace_ompl.geometry2d import minkowski_sum_convex


def jittered_ellipse(rng: np.random.Generator, n: int, ax: float, ay: float) -> np.ndarray:
    """Convex n-gon, clockwise, starting at a random vertex (gaps >= 0.2 * 2π/n)."""
    t = (np.arange(n) + rng.uniform(0.1, 0.9, n)) * 2 * np.pi / n
    poly = np.c_[ax * np.cos(t), ay * np.sin(t)]
    return np.roll(poly[::-1], int(rng.integers(n)), axis=0)


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per size (median)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    sizes = [100, 300, 1_000, 3_000, 10_000, 30_000, 100_000]
    print(f"{'n per polygon':>14} {'out vertices':>13} {'median [ms]':>12} {'ns / vertex':>12}")
    for n in sizes:
        a = jittered_ellipse(rng, n, 3.0, 1.0)
        b = jittered_ellipse(rng, n, 1.0, 2.0)
        out = minkowski_sum_convex(a, b)  # warm-up, and the output size
        # Small sizes are timed in batches so the timer resolution does not dominate.
        batch = max(1, 20_000 // n)
        t = median_time(lambda a=a, b=b, k=batch: [minkowski_sum_convex(a, b) for _ in range(k)],
                        args.repeats) / batch  # fmt: skip
        print(f"{n:>14,} {len(out):>13,} {1e3 * t:>12.3f} {1e9 * t / (2 * n):>12.0f}")


if __name__ == "__main__":
    main()
