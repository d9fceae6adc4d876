"""The exactness part of ``cspace-ompl perf`` alone: fast path against the reference.

On every perf scene: random states through ``is_valid_batch`` (and the first
2,000 also one by one through ``is_valid``, the single-state kernel), and
random edges through ``check_motion``, each compared with
``RobotChecker(mode='numpy')`` (our FK, a numpy bounding-sphere prefilter,
FCL) on the same states. Prints the counts and the disagreements (must be 0).
About a minute and a half on a quiet machine for the defaults.

    python benchmarks/check_exactness.py [STATES] [EDGES]   # default 100000 10000
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np


def main() -> None:
    from cspace_ompl.bench.perf import DEFAULT_SCENES, _Problem, _random_edges
    from cspace_ompl.scene import ModelCache

    states = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    edges = int(sys.argv[2]) if len(sys.argv) > 2 else 10_000
    cache = ModelCache()
    problems = [_Problem(p, cache) for p in DEFAULT_SCENES]
    rng = np.random.default_rng(0)
    per = max(1, states // len(problems))
    per_edge = max(1, edges // len(problems))
    ns = ne = n1 = ds = d1 = de = 0
    t0 = time.time()
    for p in problems:
        Q = p.fast.spec.sample(rng, per)
        fv = p.fast.is_valid_batch(Q)
        rv = p.ref.is_valid_batch(Q)
        sv = np.array([p.fast.is_valid(q) for q in Q[:2000]])
        ns += len(Q)
        n1 += len(sv)
        ds += int(np.sum(fv != rv))
        d1 += int(np.sum(sv != rv[: len(sv)]))
        for a, b in _random_edges(p.fast, rng, per_edge):
            f_ok = p.fast.check_motion(a, b)
            r_ok = p.states_valid(p.ref, p.fast.motion_states(a, b))
            ne += 1
            de += int(f_ok != r_ok)
        print(
            f"{Path(p.path).stem}: {ns} states, {ne} edges, disagreements {ds + d1 + de} "
            f"({time.time() - t0:.0f} s)",
            file=sys.stderr,
            flush=True,
        )
    provider = problems[0].fast._fast.provider
    print(
        f"exactness: {ns} states (batch), {n1} single-state calls, {ne} edges; disagreements "
        f"{ds + d1 + de} (batch {ds}, single {d1}, edges {de}); kernels {provider}"
    )


if __name__ == "__main__":
    main()
