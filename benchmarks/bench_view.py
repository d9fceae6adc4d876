"""Speed of the viewer and the explorer: the issue's two targets, measured.

1. The C-space grid of the 2R arm at 128 × 128 follows an obstacle move
   within 150 ms. Measured: ``ArmExplorer.move_obstacle`` (the recomputed
   grid of the moved obstacle, the picture, the torus colours, the arm, all
   pushed to viser), against two baselines in the same run: recomputing
   every obstacle's grid in one ``arm_cspace_grid`` call, and the FCL-checked
   ``urdf_arm_grid`` of the planar URDF.
2. ``cspace-ompl view PROBLEM`` starts serving within 3 s: wall time from
   starting the process to the printed URL answering an HTTP request.

Run: ``python benchmarks/bench_view.py [--quick]``. Prints medians and ratios.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(1e3 * (time.perf_counter() - t))
    return statistics.median(times)


def bench_grid(repeats: int) -> None:
    from cspace_ompl.geometry2d import CircleObstacle, arm_cspace_grid, urdf_arm_grid
    from cspace_ompl.robot import load_robot
    from cspace_ompl.webview import ArmExplorer, MovableObstacle

    rng = np.random.default_rng(0)
    discs = [(1.2, 0.6, 0.3), (-0.9, -1.0, 0.25), (0.2, 1.5, 0.2)]
    with ArmExplorer(
        (1.0, 1.0), [MovableObstacle(*d) for d in discs], link_radius=0.05, resolution=128
    ) as ex:
        moves = rng.uniform(-1.8, 1.8, (repeats, 2))
        it = iter(moves)
        explorer_ms = _median_ms(lambda: ex.move_obstacle(0, *next(it), replan=False), repeats)
        it = iter(moves)
        grid_ms = _median_ms(lambda: ex.cspace.move_obstacle(0, *next(it)), repeats)

    def all_at_once() -> None:
        x, y = rng.uniform(-1.8, 1.8, 2)
        obs = [CircleObstacle(x, y, 0.3)] + [CircleObstacle(*d) for d in discs[1:]]
        arm_cspace_grid(obs, 128, lengths=(1.0, 1.0), link_radius=0.05)

    full_ms = _median_ms(all_at_once, repeats)
    model = load_robot(ROOT / "robots" / "planar_2r.urdf")
    t = time.perf_counter()
    urdf_arm_grid(model, [CircleObstacle(*d) for d in discs], 128)
    fcl_ms = 1e3 * (time.perf_counter() - t)
    print("C-space grid update, 2R arm, 128 x 128 cells, 3 disc obstacles, one moved")
    print(
        f"  explorer move_obstacle (grid + picture + torus + arm, pushed): {explorer_ms:7.1f} ms"
        f"  (target 150 ms: {'met' if explorer_ms < 150 else 'MISSED'})"
    )
    print(f"  the moved obstacle's grid alone (arm_cspace_grid):            {grid_ms:7.1f} ms")
    print(
        f"  baseline: every obstacle again, one arm_cspace_grid call:     {full_ms:7.1f} ms"
        f"  ({full_ms / grid_ms:.1f}x the incremental grid)"
    )
    print(
        f"  baseline: FCL-checked urdf_arm_grid (planar_2r.urdf), once:   {fcl_ms:7.1f} ms"
        f"  ({fcl_ms / explorer_ms:.0f}x the explorer update)"
    )
    print(f"  medians of {repeats} moves")


def bench_startup(repeats: int, extra: list[str]) -> float:
    exe = [
        sys.executable,
        "-m",
        "cspace_ompl.cli",
        "view",
        str(ROOT / "examples/scenes/arm_table.yaml"),
    ]
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        proc = subprocess.Popen(
            [*exe, *extra],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
        try:
            url = proc.stdout.readline().strip()
            with urllib.request.urlopen(url, timeout=10) as r:
                r.read(64)
            times.append(time.perf_counter() - t)
        finally:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=10)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    bench_grid(10 if args.quick else 40)
    n = 2 if args.quick else 5
    plain = bench_startup(n, [])
    planned = bench_startup(n, ["--plan"])
    print("cspace-ompl view examples/scenes/arm_table.yaml: process start to the URL answering")
    print(
        f"  without a path: {plain:.2f} s   with --plan: {planned:.2f} s"
        f"  (target 3 s: {'met' if max(plain, planned) < 3 else 'MISSED'}; medians of {n})"
    )
    print(f"  load: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
