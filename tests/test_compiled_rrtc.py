"""CompiledRRTConnect: our own RRTConnect beside OMPL's (planning/_rrtc.py).

Its kernels against the spaces' numpy reference, its balanced trees, and its paths
against an independent dense re-check on the perf arm; the determinism, seam and
time-limit tests that OMPL's planners pass run it too (test_determinism.py,
test_plan.py, test_time_limits.py).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.planning import PLANNERS
from cspace_ompl.planning import _rrtc_kernels as K
from cspace_ompl.planning._rrtc import _Metric

ROOT = Path(__file__).resolve().parents[1]
NAME = "CompiledRRTConnect"


def joint_spec():
    """Two circles (one weighted) and two intervals: the kinds the kernels compile."""
    return co.Spec(
        [
            co.CircleComponent("a"),
            co.IntervalComponent("b", -2.0, 1.5),
            co.CircleComponent("c"),
            co.IntervalComponent("d", 0.0, 3.0),
        ],
        [1.0, 0.7, 2.5, 1.0],
    )


@pytest.mark.parametrize("metric", ["wrapped", "naive"])
def test_kernels_match_the_spec_reference(metric, rng):
    spec = joint_spec()
    geo = _Metric(spec, metric)
    assert geo.fast
    A, B = spec.sample(rng, 300), spec.sample(rng, 300)
    A[:5, 0] = -np.pi  # the seam's own value, and pairs straddling it
    B[:5, 0] = np.pi - 1e-9
    ref = spec.distance(A, B, metric)
    got = [K.distance(a, b, geo.w, geo.kinds) for a, b in zip(A, B)]
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)
    for t in (0.0, 0.3, 1.0):
        want = spec.interpolate(A, B, np.full(len(A), t), metric)
        out = np.array([geo.steer(a, b, t) for a, b in zip(A, B)])
        np.testing.assert_allclose(out, want, rtol=0, atol=1e-12)
        assert np.all((out[:, 0] >= -np.pi) & (out[:, 0] < np.pi))
    # nearest: the brute-force argmin of the reference distances
    X = np.ascontiguousarray(A)
    for q in B[:50]:
        i, d = geo.nearest(X, len(X), q)
        dists = spec.distance(X, q, metric)
        assert d == pytest.approx(dists.min(), abs=1e-12)
        assert dists[i] == pytest.approx(dists.min(), abs=1e-12)


def test_other_spaces_use_the_spec_reference(rng):
    """SE(2) owns three coordinates: the numpy reference, not the kernels."""
    spec = co.se2((-2, -1), (2, 3), rot_weight=0.7)
    geo = _Metric(spec, "wrapped")
    assert not geo.fast
    X = spec.sample(rng, 40)
    i, _ = geo.nearest(X, len(X), X[7] + 1e-3)
    assert i == 7
    np.testing.assert_allclose(geo.steer(X[0], X[1], 0.5), spec.interpolate(X[0], X[1], 0.5))


def test_registered_beside_ompl_and_not_the_default():
    info = PLANNERS[NAME]
    assert info.solver is not None and info.deterministic and info.cutoff_safe
    res = co.plan(co.torus(2), [0.1, 0.0], [1.0, 1.0], seed=1, time=0.5)
    assert res.planner == "RRTConnect"  # OMPL's stays the default


def test_se2_base_plans_around_a_wall():
    spec = co.se2((-2, -2), (2, 2))

    def free(q):
        return not (abs(q[0]) < 0.1 and q[1] < 1.0)  # a wall from below to y = 1

    res = co.plan(spec, [-1, 0, 0], [1, 0, 3.0], free, planner=NAME, seed=3, time=2.0,
                  resolution=0.01)  # fmt: skip
    assert res.solved, res.status
    assert all(free(q) for q in spec.densify(res.path, 0.002))
    assert res.path[0] == pytest.approx([-1, 0, 0])
    assert res.path[-1] == pytest.approx([1, 0, 3.0])


def sizes(status: str) -> tuple[int, int]:
    m = re.search(r"trees of (\d+) and (\d+) nodes", status)
    assert m, status
    return int(m.group(1)), int(m.group(2))


@pytest.fixture(scope="module")
def cage():
    from cspace_ompl.scene import load_scene

    sc = load_scene(ROOT / "tests/data/perf/cage_1.yaml")
    q = sc.queries[0]
    co.plan(sc.checker, q.start, q.goal, time=0.3, seed=99, goal_tolerance=q.tolerance)
    return sc


def test_cage_path_passes_an_independent_dense_recheck(cage):
    """The hand between the cage's bars: solved, and every state of the returned path
    at 0.002 rad steps is collision-free for the numpy + FCL reference checker."""
    from cspace_ompl.collision import RobotChecker
    from cspace_ompl.scene import validate_path

    chk, q = cage.checker, cage.queries[0]
    res = co.plan(chk, q.start, q.goal, planner=NAME, seed=2, time=30.0,
                  goal_tolerance=q.tolerance)  # fmt: skip
    assert res.solved, res.status
    np.testing.assert_array_equal(res.path[0], q.start)
    assert chk.spec.distance(res.path[-1], q.goal) <= 1e-9
    ref = RobotChecker(chk.model, chk.world, joints=chk.group, srdf=cage.srdf,
                       acm=list(chk.allowed), mode="numpy")  # fmt: skip
    dense = chk.spec.densify(res.path, 0.002)
    assert ref.is_valid_batch(dense).all()
    assert validate_path(chk, res.path).valid


def test_balanced_trees_stay_within_the_ratio(cage):
    """balance=1: a tree grows on while it is under half the other (the goal tree,
    trapped in the cage, gets the extensions), so the trees stay within a small
    factor (the connect steps of one iteration may add several nodes to the other
    tree at once); balance=0 alternates strictly, as OMPL's RRTConnect does, and the
    free start tree runs away from the trapped one."""
    chk, q = cage.checker, cage.queries[0]
    kw = dict(seed=1, time=30.0, goal_tolerance=q.tolerance, simplify=False)
    bal = co.plan(chk, q.start, q.goal, planner=NAME, **kw)
    alt = co.plan(chk, q.start, q.goal, planner=NAME, params={"balance": 0.0}, **kw)
    assert bal.solved and alt.solved
    a, b = sizes(bal.status)
    assert max(a, b) <= 4 * min(a, b), bal.status
    a, b = sizes(alt.status)
    assert a > 10 * b, alt.status  # strict alternation: the start tree runs away
    assert bal.motion_checks < alt.motion_checks


def test_bad_parameters_are_refused():
    with pytest.raises(co.PlanningError, match="balance"):
        co.plan(co.torus(2), [0, 0], [1, 1], planner=NAME, params={"balance": -1.0})
    with pytest.raises(co.PlanningError, match="goal_bias"):
        co.plan(co.torus(2), [0, 0], [1, 1], planner=NAME, params={"goal_bias": 1.5})
    with pytest.raises(co.PlanningError, match=r"no parameter 'nope'.*balance"):
        co.plan(co.torus(2), [0, 0], [1, 1], planner=NAME, params={"nope": 1.0})


def test_checker_errors_surface_as_planning_errors():
    def broken(q):
        if q[0] > 0.5:
            raise ZeroDivisionError("boom")
        return True

    import time

    t = time.perf_counter()
    with pytest.raises(co.PlanningError, match="ZeroDivisionError"):
        co.plan(co.torus(2), [0.1, 0.0], [2.0, 2.0], broken, planner=NAME, seed=1, time=30.0)
    assert time.perf_counter() - t < 15.0  # at the first failing check, not the deadline


def test_a_fault_of_the_library_checker_is_not_the_users(cage, monkeypatch):
    """An exception inside the robot checker's own code is a bug: it propagates as
    itself (the CLI's internal error), never as "the validity checker raised"."""
    chk, q = cage.checker, cage.queries[0]
    real, calls = chk._fast.check_state, []

    def broken(*args, **kwargs):  # the start and the goal pass, planning fails
        calls.append(1)
        if len(calls) > 2:
            raise KeyError("internal")
        return real(*args, **kwargs)

    monkeypatch.setattr(chk._fast, "check_state", broken)
    with pytest.raises(KeyError, match="internal"):
        co.plan(chk, q.start, q.goal, planner=NAME, seed=1, time=5.0,
                goal_tolerance=q.tolerance)  # fmt: skip
    assert len(calls) > 2  # it failed inside the planner's loop


POSE_SCRIPT = """
import json, sys
sys.path.insert(0, sys.argv[1])
from conftest import ARM7_GOAL, ARM7_START, arm7_box
import cspace_ompl as co
from cspace_ompl.topology import quaternion_from_matrix
_, checker, kin, _ = arm7_box()
t = kin.link_pose(ARM7_GOAL, "hand")
goal = co.PoseGoal("hand", t[:3, 3], quaternion_from_matrix(t[:3, :3]))
res = co.plan(checker, ARM7_START, goal, planner="CompiledRRTConnect", time=10.0, seed=4)
print(json.dumps(res.to_dict(timing=False), sort_keys=True))
"""


def test_pose_goal_roots_the_goal_tree_and_repeats_across_processes():
    """A pose goal: the goal tree is rooted at the region's goal samples (no backwards
    planning), the path ends on the pose, and two processes give the same path."""
    import json
    import subprocess
    import sys

    tests = str(Path(__file__).resolve().parent)
    outs = [
        subprocess.run(
            [sys.executable, "-c", POSE_SCRIPT, tests], capture_output=True, text=True, check=True
        ).stdout
        for _ in range(2)
    ]
    assert outs[0] == outs[1]
    d = json.loads(outs[0])
    assert d["solved"], d["status"]
    assert "backwards" not in d["status"]
    assert d["pose_error"]["position"] <= 1e-3
