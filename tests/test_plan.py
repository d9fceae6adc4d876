"""plan(): real OMPL planners on wrapped and naive spaces."""

from __future__ import annotations

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.planning import PLANNERS, planner_names
from cspace_ompl.testing import assert_config_equal

START = [0.1, 0.0]
GOAL = [2 * np.pi - 0.1, 0.0]


def block(q):
    """T² minus the square |θ1 - 2| < 0.6, |θ2| < 0.6 (well away from the seam)."""
    q = np.asarray(q)
    return not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6)


@pytest.mark.parametrize("planner", ["RRTConnect", "RRT", "PRM", "CompiledRRTConnect"])
def test_seam_wrapped_at_least_3x_shorter_than_naive(planner):
    spec = co.torus(2)
    wrapped = co.plan(spec, START, GOAL, planner=planner, seed=5, time=1.0)
    naive = co.plan(spec, START, GOAL, planner=planner, seed=5, time=1.0, metric="naive")
    assert wrapped.solved and naive.solved
    assert wrapped.length == pytest.approx(0.2, abs=1e-6)  # the geodesic across the seam
    assert naive.length == pytest.approx(2 * np.pi - 0.2, abs=1e-6)  # the long way round
    assert naive.length >= 3 * wrapped.length
    assert_config_equal(spec, wrapped.path[0], START)
    assert_config_equal(spec, wrapped.path[-1], GOAL)


def shrunk_block(q, margin=0.002):
    q = np.asarray(q)
    return not (abs(q[0] - 2.0) < 0.6 - margin and abs(q[1]) < 0.6 - margin)


@pytest.mark.parametrize("planner", planner_names())
def test_every_registered_planner_solves_on_the_torus(planner):
    """Around a square obstacle, with edges checked every 0.002 (L1)."""
    spec = co.torus(2)
    # FMT and BFMT do all their sampling up front: fewer samples fit the budget.
    fmt = planner in ("FMT", "BFMT")

    def run(time):
        return co.plan(
            spec,
            [1.0, 0.0],
            [3.0, 0.0],
            block,
            planner=planner,
            seed=2,
            time=time,
            resolution=0.002,
            params={"num_samples": 300} if fmt else None,
        )

    res = run(2.0 if fmt else 0.5)
    if not res.solved:  # a loaded 2-core machine: the same seed, a longer budget
        res = run(5.0)
    assert res.solved, res.status
    assert not res.approximate
    # the straight line (length 2) is blocked; any valid route is longer than it
    assert res.length > 2.0 + 1e-6
    # Dense geodesic re-check. Between states checked 0.002 apart an edge can cut
    # a corner by at most 0.001, so the box shrunk by 0.002 must never be touched.
    dense = spec.densify(res.path, 0.0005)
    assert all(shrunk_block(q) for q in dense)
    assert res.validity_checks > 0 and res.motion_checks > 0


@pytest.mark.parametrize("seed", range(8))
def test_aorrtc_paths_stay_valid(seed):
    """AORRTC returned paths through the box when validity answers changed mid-run
    (an early design that answered "invalid" after the deadline); keep it covered."""
    spec = co.torus(2)
    for time in (0.2, 2.0):  # the longer budget only when a loaded machine needs it
        res = co.plan(
            spec, [1.0, 0.0], [3.0, 0.0], block, planner="AORRTC", seed=seed, time=time,
            resolution=0.002,
        )  # fmt: skip
        if res.solved:
            break
    assert res.solved
    assert all(shrunk_block(q) for q in spec.densify(res.path, 0.0005))


def test_optimizing_planner_approaches_the_optimum():
    # optimum: detour in θ2 to ±0.6 then back, L1 length = 2 + 2·0.6 = 3.2
    spec = co.torus(2)
    res = co.plan(spec, [1.0, 0.0], [3.0, 0.0], block, planner="RRTstar", seed=1, time=1.0)
    assert res.solved
    assert 3.2 - 1e-6 <= res.length < 3.2 * 1.15


def test_enclosed_goal_is_never_solved():
    spec = co.torus(2)
    goal = np.array([-2.0, 2.0])

    def ring(q):
        d = spec.distance(q, goal)
        return not (0.3 < d < 0.7)

    for planner in ("RRT", "RRTConnect", "PRM", "CompiledRRTConnect"):
        res = co.plan(spec, [1.0, -1.0], goal, ring, planner=planner, seed=3, time=0.3)
        assert res.solved is False, planner
        assert res.to_dict()["solved"] is False
        if res.approximate:  # approximate paths are reported, never as solved
            assert len(res.path) >= 1 and "Approximate" in res.status


def test_goal_tolerance_is_a_ball_in_the_true_metric():
    spec = co.torus(2)
    res = co.plan(spec, START, [2.0, 2.0], planner="RRT", seed=4, time=1.0, goal_tolerance=0.3)
    assert res.solved
    assert spec.distance(res.path[-1], [2.0, 2.0]) <= 0.3 + 1e-9


def test_simplify_switch_and_densify_and_unwrap():
    spec = co.torus(2)
    raw = co.plan(spec, [1.0, 0.0], [3.0, 0.0], block, planner="RRT", seed=8, simplify=False)
    simp = co.plan(spec, [1.0, 0.0], [3.0, 0.0], block, planner="RRT", seed=8, simplify=True)
    assert raw.simplify_time_s == 0.0 and simp.simplify_time_s > 0.0
    assert simp.length <= raw.length + 1e-9
    dense = simp.densify(0.01)
    assert np.max(spec.distance(dense[:-1], dense[1:])) <= 0.01 + 1e-12
    wrapped = co.plan(spec, START, GOAL, seed=1)
    u = wrapped.unwrapped(0.01)
    assert np.max(np.abs(np.diff(u[:, 0]))) < 0.02  # no jump at the seam
    assert u[-1, 0] == pytest.approx(u[0, 0] - 0.2)  # 0.1 → -0.1 continuously
    naive = co.plan(spec, START, GOAL, seed=1, metric="naive")
    un = naive.unwrapped(0.01)
    assert un[-1, 0] - un[0, 0] == pytest.approx(2 * np.pi - 0.2)  # swept the long way


def test_naive_paths_follow_their_own_interpolation():
    """A wall at θ1 = π blocks the naive (long) way, not the wrapped one."""
    spec = co.torus(2)

    def wall(q, margin=0.0):
        return abs(abs(q[0]) - np.pi) > 0.3 - margin or abs(q[1]) > 2.0 - margin

    naive = co.plan(spec, START, GOAL, wall, metric="naive", seed=2, time=1.0, resolution=0.002)
    assert naive.solved
    dense = naive.densify(0.0005)  # the motion the naive planner checked
    assert all(wall(q, margin=0.002) for q in dense)
    assert np.max(np.abs(dense[:, 1])) > 2.0  # it had to go around the wall


def test_planner_params_pass_through_and_errors():
    spec = co.torus(2)
    res = co.plan(
        spec, START, [2.0, 2.0], planner="RRT", params={"range": 0.05, "goal_bias": 0.2}, seed=1
    )
    assert res.solved
    raw = co.plan(
        spec, START, [2.0, 2.0], planner="RRT", params={"range": 0.05}, seed=1, simplify=False
    )
    steps = spec.distance(raw.path[:-1], raw.path[1:])
    assert np.max(steps) <= 0.05 + 1e-9  # the range reached OMPL
    with pytest.raises(co.PlanningError, match="goal_bias"):
        co.plan(spec, START, GOAL, planner="RRTConnect", params={"goal_bias": 0.1})
    with pytest.raises(co.PlanningError, match="RRTConnect"):
        co.plan(spec, START, GOAL, planner="RRTConect")


def test_bad_queries_raise_clear_errors():
    spec = co.torus(2) * co.interval("slide", 0.0, 1.0)
    with pytest.raises(co.PlanningError, match=r"start.*(NaN|nan)"):
        co.plan(spec, [np.nan, 0, 0.5], [0, 0, 0.5])
    with pytest.raises(co.PlanningError, match=r"goal.*'slide' = 2 is outside"):
        co.plan(spec, [0, 0, 0.5], [0, 0, 2.0])
    with pytest.raises(co.PlanningError, match="start configuration is invalid"):
        co.plan(spec, [0, 0, 0.5], [1, 0, 0.5], lambda q: q[0] > 0.5)
    with pytest.raises(co.PlanningError, match="shape"):
        co.plan(spec, [0, 0], [0, 0, 0.5])
    with pytest.raises(co.PlanningError, match="time limit"):
        co.plan(spec, [0, 0, 0.5], [1, 0, 0.5], time=0)
    with pytest.raises(co.PlanningError, match="cannot plan"):
        co.plan("T^2", [0, 0], [1, 1])


def test_checker_exception_becomes_planning_error():
    calls = []

    def broken(q):
        calls.append(1)
        if len(calls) > 5:
            raise ZeroDivisionError("boom")
        return True

    with pytest.raises(co.PlanningError, match="ZeroDivisionError: boom"):
        co.plan(co.torus(2), START, [2.0, 2.0], broken, planner="RRT", time=5.0)


def test_edge_checker_object_is_called_once_per_edge():
    class Checker:
        spec = co.torus(2)

        def __init__(self):
            self.edges = 0
            self.metrics = set()

        def is_valid(self, q):
            return block(q)

        def check_motion(self, q1, q2, metric="wrapped"):
            self.edges += 1
            self.metrics.add(metric)
            dense = self.spec.densify(np.stack([q1, q2]), 0.01, metric)
            return all(block(q) for q in dense)

    chk = Checker()
    res = co.plan(chk, [1.0, 0.0], [3.0, 0.0], planner="RRTConnect", seed=3)
    assert res.solved and res.motion_checks == chk.edges > 0
    assert chk.metrics == {"wrapped"}
    co.plan(chk, [1.0, 0.0], [3.0, 0.0], planner="RRTConnect", seed=3, metric="naive")
    assert chk.metrics == {"wrapped", "naive"}


def test_result_dict_is_json_ready():
    import json

    res = co.plan(co.torus(2), START, GOAL, seed=1)
    d = res.to_dict()
    json.dumps(d)
    assert d["joint_names"] == ["q0", "q1"] and d["solved"] is True and d["exact"] is True
    assert set(co.planning.TIMING_KEYS) <= set(d)
    assert not set(co.planning.TIMING_KEYS) & set(res.to_dict(timing=False))


def test_registry_is_one_line_to_extend():
    from cspace_ompl._ompl import og

    co.planning.register_planner("MyRRT", lambda si: og.RRT(si), deterministic=True)
    try:
        res = co.plan(co.torus(2), START, GOAL, planner="MyRRT", seed=1)
        assert res.solved and res.planner == "MyRRT"
    finally:
        del PLANNERS["MyRRT"]


def test_planning_on_se2_se3_and_products():
    for spec in (co.se2((-2, -2), (2, 2)), co.se3(), co.se2() * co.torus(2)):
        rng = np.random.default_rng(0)
        a, b = spec.sample(rng, 2)
        res = co.plan(spec, a, b, seed=1)
        assert res.solved
        assert res.length == pytest.approx(spec.distance(a, b), rel=1e-9)  # free space: geodesic
