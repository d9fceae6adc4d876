"""A plan returns within its time limit, even with a slow checker.

The README's figure (limit + 10% + 50 ms) is for an idle machine and is measured by
``benchmarks/bench_time_limits.py``. These tests bound the time by that promise with
the scheduling margin of :mod:`wallclock` (2 × promise + 0.3 s), on the wall time less
the time the test's thread waited for a CPU (``SchedClock.busy``), so they hold beside
other work, and still fail on a hang or on a 10× overrun.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from wallclock import SchedClock, promise, wall_bound

import cspace_ompl as co


def slow(delay):
    def is_valid(q):
        time.sleep(delay)
        return not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6)

    return is_valid


@pytest.fixture(scope="module", autouse=True)
def warm():
    """Import OMPL and build the first space before any plan is timed: the promise is
    about the time limit, not about a process's one-off start-up."""
    co.plan(co.torus(2), [1.0, 0.0], [3.0, 0.2], slow(0.0), time=0.2, seed=1)


@pytest.mark.parametrize(
    "planner", ["RRTConnect", "RRT", "PRM", "RRTstar", "KPIECE1", "CompiledRRTConnect"]
)
def test_slow_state_checker(planner):
    limit = 0.4
    with SchedClock() as clock:
        res = co.plan(
            co.torus(2), [1.0, 0.0], [3.0, 0.2], slow(0.004), planner=planner, time=limit, seed=1
        )
    bound = wall_bound(promise(limit))
    assert clock.busy <= bound, (clock.busy, clock.wall, bound)
    assert res.total_time_s - clock.waited <= bound
    if res.solved:  # whatever came back is valid
        assert all(slow(0)(q) for q in res.densify(0.01))


def test_slow_edge_checker():
    spec = co.torus(2)
    limit = 0.5

    def edge(q1, q2):
        time.sleep(0.02)
        dense = spec.densify(np.stack([q1, q2]), 0.01)
        return all(slow(0)(q) for q in dense)

    with SchedClock() as clock:
        res = co.plan(
            spec, [1.0, 0.0], [3.0, 0.2], slow(0.0), check_motion=edge, time=limit, seed=2
        )
    assert clock.busy <= wall_bound(promise(limit)), (clock.busy, clock.wall)
    assert res.motion_checks > 0


def test_cutoff_solutions_of_optimisers_are_verified_or_dropped():
    """A check this slow outlives the limit: RRT* sees "invalid" answers it did not
    earn. Its path is re-checked for real if time allows, else not trusted."""
    limit = 0.3
    with SchedClock() as clock:
        res = co.plan(
            co.torus(2), [1.0, 0.0], [3.0, 0.2], slow(0.03), planner="RRTstar", time=limit, seed=3
        )
    assert clock.busy <= wall_bound(promise(limit)), (clock.busy, clock.wall)
    assert res.total_time_s - clock.waited <= wall_bound(promise(limit))
    if "cut off" in res.status:
        assert res.solved is False
    if res.solved:
        assert all(slow(0)(q) for q in res.densify(0.01))
