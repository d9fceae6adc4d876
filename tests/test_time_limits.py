"""A plan returns within its time limit, even with a slow checker.

The README's figure (limit + 10% + 50 ms) is for an idle machine and is measured by
``benchmarks/bench_time_limits.py``. These tests bound the wall time by that promise
with the scheduling margin of :mod:`wallclock` (2 × promise + 0.3 s), so they hold
beside other work, and still fail on a hang or on a 10× overrun.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from wallclock import promise, wall_bound

import cspace_ompl as co


def slow(delay):
    def is_valid(q):
        time.sleep(delay)
        return not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6)

    return is_valid


@pytest.mark.parametrize("planner", ["RRTConnect", "RRT", "PRM", "RRTstar", "KPIECE1"])
def test_slow_state_checker(planner):
    limit = 0.4
    t = time.perf_counter()
    res = co.plan(
        co.torus(2), [1.0, 0.0], [3.0, 0.2], slow(0.004), planner=planner, time=limit, seed=1
    )
    elapsed = time.perf_counter() - t
    bound = wall_bound(promise(limit))
    assert elapsed <= bound, (elapsed, bound)
    assert res.total_time_s <= bound
    if res.solved:  # whatever came back is valid
        assert all(slow(0)(q) for q in res.densify(0.01))


def test_slow_edge_checker():
    spec = co.torus(2)
    limit = 0.5

    def edge(q1, q2):
        time.sleep(0.02)
        dense = spec.densify(np.stack([q1, q2]), 0.01)
        return all(slow(0)(q) for q in dense)

    t = time.perf_counter()
    res = co.plan(spec, [1.0, 0.0], [3.0, 0.2], slow(0.0), check_motion=edge, time=limit, seed=2)
    elapsed = time.perf_counter() - t
    assert elapsed <= wall_bound(promise(limit)), elapsed
    assert res.motion_checks > 0


def test_cutoff_solutions_of_optimisers_are_verified_or_dropped():
    """A check this slow outlives the limit: RRT* sees "invalid" answers it did not
    earn. Its path is re-checked for real if time allows, else not trusted."""
    limit = 0.3
    res = co.plan(
        co.torus(2), [1.0, 0.0], [3.0, 0.2], slow(0.03), planner="RRTstar", time=limit, seed=3
    )
    assert res.total_time_s <= wall_bound(promise(limit)), res.total_time_s
    if "cut off" in res.status:
        assert res.solved is False
    if res.solved:
        assert all(slow(0)(q) for q in res.densify(0.01))
