"""Retiming speed, and how often timed motions collide: ours against a cubic spline.

Part 1 (speed): a 7-DoF path of 50 waypoints (a random walk of the arm7 arm from
its ready pose, 0.12 rad steps) is timed

* by :func:`cspace_ompl.planning.retime` without a checker (timing only),
* by the same with the arm7 collision checker (blends re-checked densely),
* by toppra with its defaults on a cubic spline through the waypoints (the
  baseline peers use: ``SplineInterpolator`` + ``TOPPRA`` + ``compute_trajectory``),

and the medians over repeats are printed with the ratio against the baseline.

Part 2 (safety): every regression scene (tests/data/scenes) and perf scene
(tests/data/perf) that plans is timed both ways, and each timed motion is
re-checked densely: ``check_motion`` between consecutive samples (every dt), so
no robot point moves more than the checker's resolution between checked states.
Prints durations and the number of colliding trajectories.

Run:  python benchmarks/bench_retime.py [--repeats 21] [--skip-scenes]
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from cspace_ompl.collision import RobotChecker
from cspace_ompl.planning import Limits, retime
from cspace_ompl.planning._timing import TimingMap
from cspace_ompl.planning._trajectory import spline_retime
from cspace_ompl.robot import load_robot

ROOT = Path(__file__).resolve().parents[1]


def random_walk(checker, n: int, step: float, rng) -> np.ndarray:
    spec = checker.spec
    lo = np.array([c.lower for c in spec.components])
    hi = np.array([c.upper for c in spec.components])
    q = np.clip(np.array([0, -0.4, 0, -2.0, 0, 1.6, 0.8]), lo + 0.05, hi - 0.05)
    out = [q]
    while len(out) < n:
        nxt = np.clip(out[-1] + rng.uniform(-step, step, spec.n_coords), lo + 0.05, hi - 0.05)
        if checker.check_motion(out[-1], nxt):
            out.append(nxt)
    return np.array(out)


def median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def speed(repeats: int) -> None:
    model = load_robot(ROOT / "robots" / "arm7.urdf", package_roots=[ROOT / "robots"])
    arm = [f"joint{i}" for i in range(1, 8)]
    checker = RobotChecker(model, joints=arm, fixed={"finger_joint1": 0.02})
    path = random_walk(checker, 50, 0.12, np.random.default_rng(0))
    acc = Limits(acceleration={j: 3.0 for j in arm})
    spec = checker.spec
    vmax, amax = np.full(7, 2.0), np.full(7, 3.0)
    ours = retime(spec, path, model=model, limits=acc)  # warm up (imports toppra)
    checked = retime(spec, path, checker=checker, limits=acc)
    spline_retime(spec, path, vmax, amax)
    t_ours = median_ms(lambda: retime(spec, path, model=model, limits=acc), repeats)
    t_checked = median_ms(lambda: retime(spec, path, checker=checker, limits=acc), repeats)
    t_base = median_ms(lambda: spline_retime(spec, path, vmax, amax), repeats)
    print(f"7-DoF path, {len(path)} waypoints, median of {repeats}:")
    print(f"  retime (timing only)            {t_ours:7.1f} ms   duration {ours.duration:.2f} s")
    print(
        f"  retime + dense re-check         {t_checked:7.1f} ms   duration {checked.duration:.2f} s"
        f"  ({checked.states_checked} states checked, {checked.blends} blends, "
        f"{checked.stops} stops)"
    )
    print(f"  toppra defaults, cubic spline   {t_base:7.1f} ms")
    print(f"  ratio spline / ours: {t_base / t_ours:.1f}x (timing only), "
          f"{t_base / t_checked:.1f}x (with the re-check)")  # fmt: skip


def _limits_for(scene) -> list:
    coords = TimingMap(scene.spec, "wrapped").coords
    default = Limits({c: 1.0 for c, _ in coords}, {c: 2.0 for c, _ in coords}, "benchmark defaults")
    urdf = Limits(source="urdf")
    for j in scene.model.joints:
        if j.velocity is not None and j.velocity > 0:
            urdf.velocity[j.name] = float(j.velocity)
    return [default, urdf] + ([scene.planner.trajectory] if scene.planner.trajectory else [])


def _collides(scene, q) -> bool:
    Q = scene.spec.wrap(q)
    if not scene.checker.is_valid(Q[0]):
        return True
    return not all(scene.checker.check_motion(a, b) for a, b in itertools.pairwise(Q))


def scenes() -> None:
    from cspace_ompl.errors import CspaceError
    from cspace_ompl.scene import ModelCache, load_scene

    files = sorted((ROOT / "tests" / "data" / "scenes").glob("*.yaml"))
    files += sorted((ROOT / "tests" / "data" / "perf").glob("*_[12].yaml"))
    cache = ModelCache()
    rows = []
    print(
        f"\n{'scene':32} {'ours_s':>7} {'spline_s':>8} {'ours':>9} {'spline':>9} {'ms':>6}"
        f" {'slowdown':>8}"
    )
    for f in files:
        try:
            scene = load_scene(f, cache=cache)
        except CspaceError:
            continue
        for q in scene.queries:
            try:
                res = scene.plan(q.name)
            except CspaceError:
                continue
            if not res.solved:
                continue
            tr = retime(scene.spec, res.path, checker=scene.checker, limits=_limits_for(scene))
            t, qs = spline_retime(scene.spec, res.path, tr.vmax, tr.amax)
            ours_bad, spline_bad = _collides(scene, tr.q), _collides(scene, qs)
            rows.append((tr.duration, t[-1], ours_bad, spline_bad, tr.slowdown))
            print(
                f"{f.stem[:32]:32} {tr.duration:7.2f} {t[-1]:8.2f} "
                f"{'COLLIDES' if ours_bad else 'free':>9} {'COLLIDES' if spline_bad else 'free':>9}"
                f" {tr.retime_s * 1e3:6.1f} {tr.slowdown:8.4f}",
                flush=True,
            )
    n = len(rows)
    ours = sum(r[2] for r in rows)
    spline = sum(r[3] for r in rows)
    ratio = statistics.median(r[0] / r[1] for r in rows) if rows else float("nan")
    print(f"\n{n} timed paths: ours collide in {ours}, the cubic spline in {spline}")
    print(f"median duration ratio ours / spline: {ratio:.3f}")
    if rows:
        ks = sorted(r[4] for r in rows)
        med = statistics.median(ks)
        print(f"uniform slowdown after TOPP-RA: median {med:.4f}, max {ks[-1]:.4f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--skip-scenes", action="store_true")
    args = ap.parse_args(argv)
    speed(args.repeats)
    if not args.skip_scenes:
        scenes()
    return 0


if __name__ == "__main__":
    sys.exit(main())
