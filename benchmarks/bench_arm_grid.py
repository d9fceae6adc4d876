"""Vectorised 2R C-space grid vs a plain Python double loop, 200 x 200.

The loop is the obvious scalar implementation (math.cos/sin, one
point-to-segment distance per link and obstacle, early exit). It is timed
on every 10th row of the grid (20 x 200 = 4,000 configurations) and
extrapolated linearly to the full 40,000 cells, since its cost per cell does
not depend on the row. The vectorised grid is timed in full. Both are
medians over repeats (the machine is noisy). The loop's verdicts are checked
against the grid on the rows it computed.

Also prints the time and memory of 3R grids.

Usage::

    PYTHONPATH=. python benchmarks/bench_arm_grid.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from cspace_ompl.geometry2d import CircleObstacle, arm_cspace_grid

CIRCLES = [(1.2, 0.5, 0.3), (-1.0, 1.0, 0.2), (0.0, -1.5, 0.4)]
LINK_RADIUS = 0.05
R = 200
ROW_STEP = 10


def _segment_hits(ax, ay, bx, by, cx, cy, reach):
    dx, dy = bx - ax, by - ay
    wx, wy = cx - ax, cy - ay
    t = (wx * dx + wy * dy) / (dx * dx + dy * dy)
    t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
    ex, ey = wx - t * dx, wy - t * dy
    return ex * ex + ey * ey <= reach * reach


def python_loop(rows, resolution, lengths, circles, rho):
    l1, l2 = lengths
    out = []
    for i in rows:
        t1 = 2.0 * math.pi * i / resolution
        ex, ey = l1 * math.cos(t1), l1 * math.sin(t1)
        row = []
        for j in range(resolution):
            t12 = t1 + 2.0 * math.pi * j / resolution
            tx, ty = ex + l2 * math.cos(t12), ey + l2 * math.sin(t12)
            hit = False
            for cx, cy, r in circles:
                if _segment_hits(0.0, 0.0, ex, ey, cx, cy, r + rho) or _segment_hits(
                    ex, ey, tx, ty, cx, cy, r + rho
                ):
                    hit = True
                    break
            row.append(hit)
        out.append(row)
    return np.array(out)


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    obstacles = [CircleObstacle(*c) for c in CIRCLES]

    grid = arm_cspace_grid(obstacles, R, link_radius=LINK_RADIUS)
    rows = range(0, R, ROW_STEP)
    loop_grid = python_loop(rows, R, (1.0, 1.0), CIRCLES, LINK_RADIUS)
    mismatches = int(np.sum(loop_grid != grid.occupancy[list(rows)]))

    # Batch the fast call so one timing is well above the timer resolution.
    batch = 20
    t_vec = (
        median_time(
            lambda: [arm_cspace_grid(obstacles, R, link_radius=LINK_RADIUS) for _ in range(batch)],
            args.repeats,
        )
        / batch
    )
    t_loop_part = median_time(
        lambda: python_loop(rows, R, (1.0, 1.0), CIRCLES, LINK_RADIUS), max(3, args.repeats // 2)
    )
    t_loop = t_loop_part * R / len(rows)
    ratio = t_loop / t_vec
    print(f"2R arm, lengths 1,1, link radius {LINK_RADIUS}, {len(CIRCLES)} circles, {R}x{R} grid")
    print(f"  in collision: {100 * grid.occupancy.mean():.1f}% of the cells")
    print(f"  vectorised grid:   {1e3 * t_vec:8.3f} ms (median of {args.repeats} x {batch} runs)")
    print(
        f"  Python double loop: {1e3 * t_loop:8.1f} ms (extrapolated from {len(rows)} of {R} rows, "
        f"{1e3 * t_loop_part:.1f} ms measured)"
    )
    print(f"  loop vs grid on the timed rows: {mismatches} differing cells")
    verdict = "ok" if ratio >= 50 else "BELOW TARGET"
    print(f"  speed-up: {ratio:.0f}x (target >= 50x: {verdict})")

    for r in (50, 100, 150):
        t = median_time(
            lambda r=r: arm_cspace_grid(obstacles, r, lengths=(1.0, 0.8, 0.5), link_radius=0.05),
            3,
        )
        print(f"3R arm, {r}^3 = {r**3:,} cells: {1e3 * t:8.1f} ms, grid {r**3 / 2**20:.1f} MiB")


if __name__ == "__main__":
    main()
