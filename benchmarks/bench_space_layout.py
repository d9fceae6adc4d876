"""Is a cheaper OMPL layout of the same metric possible? ``TimeStateSpace`` intervals.

A 7-joint arm plans in a ``CompoundStateSpace`` of seven ``RealVectorStateSpace(1)``
(the weighted L1 metric ``Σ w_i |Δq_i|``). ``perf record`` of a cage run puts
about a third of all samples in ``RealVectorStateSpace::distance`` and
``CompoundStateSpace::distance`` (GNAT's nearest-neighbour queries): the
one-dimensional RealVector distance loops and takes a square root. OMPL's
``TimeStateSpace`` with bounds has the same distance ``|Δ|`` (``fabs``), the same
linear interpolation, extent and bounds, and its ``sampleUniform`` draws the same
``uniformReal(low, high)``, so a seeded RRTConnect grows **the same tree**.

This script measures, on one perf problem and seed (``--problem``, ``--seed``),
alternating the two layouts (RRTConnect's ``uniform_only`` flag switched per run;
on by default):
CPU time of the plan (``time.process_time``, best and median of ``--repeats``),
and that the validity/motion checks and the path are identical. It then shows
where the two layouts differ: ``sampleUniformNear`` close to a bound (RealVector
clips the interval to the bounds, Time samples the whole interval and then
clamps onto the bound), which planners such as KPIECE, EST and SBL use -- so the
layout is not a drop-in replacement for every planner.

    python benchmarks/bench_space_layout.py [--problem cage_2] [--seed 3] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problem", default="cage_2")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--time", type=float, default=30.0)
    args = ap.parse_args()

    import dataclasses

    import cspace_ompl as co
    from cspace_ompl._ompl import ob
    from cspace_ompl.planning import _registry
    from cspace_ompl.scene import load_scene

    info = _registry.PLANNERS["RRTConnect"]
    original = dataclasses.replace(info, uniform_only=False)
    time_build = dataclasses.replace(info, uniform_only=True)

    sc = load_scene(ROOT / "tests/data/perf" / f"{args.problem}.yaml")
    chk, q = sc.checker, sc.queries[0]
    co.plan(chk, q.start, q.goal, time=0.2, seed=99, goal_tolerance=q.tolerance)
    cpu = {"RealVector(1)": [], "Time": []}
    results = {}
    try:
        for _ in range(args.repeats):
            for name, build in (("RealVector(1)", original), ("Time", time_build)):
                _registry.PLANNERS["RRTConnect"] = build
                t = time.process_time()
                r = co.plan(chk, q.start, q.goal, time=args.time, seed=args.seed,
                            goal_tolerance=q.tolerance, simplify=False)  # fmt: skip
                cpu[name].append(time.process_time() - t)
                results.setdefault(name, r)
    finally:
        _registry.PLANNERS["RRTConnect"] = info
    a, b = results["RealVector(1)"], results["Time"]
    same = (a.validity_checks, a.motion_checks) == (b.validity_checks, b.motion_checks) and (
        a.path.shape == b.path.shape and np.array_equal(a.path, b.path)
    )
    print(f"{args.problem} seed {args.seed}: solved {a.solved}/{b.solved}; identical checks "
          f"({a.validity_checks}/{a.motion_checks}) and path: {same}")  # fmt: skip
    for name, ts in cpu.items():
        print(f"  {name:14s} CPU s: best {min(ts):.2f}, median {statistics.median(ts):.2f} "
              f"({', '.join(f'{t:.2f}' for t in ts)})")  # fmt: skip
    ratio = statistics.median(cpu["Time"]) / statistics.median(cpu["RealVector(1)"])
    print(f"  Time / RealVector(1), medians: {ratio:.2f}")

    # where they differ: sampling near a bound
    rv = ob.RealVectorStateSpace(1)
    bounds = ob.RealVectorBounds(1)
    bounds.setLow(0, -1.0)
    bounds.setHigh(0, 1.0)
    rv.setBounds(bounds)
    tm = ob.TimeStateSpace()
    tm.setBounds(-1.0, 1.0)
    for name, sub in (("RealVector(1)", rv), ("Time", tm)):
        space = ob.CompoundStateSpace()  # as in OmplSpace
        space.addSubspace(sub, 1.0)
        space.setup()
        sampler = space.allocDefaultStateSampler()
        near, s = space.allocState(), space.allocState()
        space.copyFromReals(near, [-0.95])
        vals = []
        for _ in range(4000):
            sampler.sampleUniformNear(s, near, 0.5)
            vals.append(space.getValueAddressAtIndex(s, 0))
        vals = np.array(vals)
        print(
            f"  sampleUniformNear(-0.95, 0.5) on [-1, 1], {name}: share on the bound "
            f"{np.mean(vals <= -1.0 + 1e-12):.3f}, mean {vals.mean():.3f}"
        )


if __name__ == "__main__":
    main()
