"""The direct path shortcutter and the robot-derived planner defaults."""

from __future__ import annotations

import itertools
import time
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.planning._defaults import STEP_FRACTION, default_params, default_range
from cspace_ompl.planning._shortcut import shortcut_path
from cspace_ompl.robot import load_robot

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def disk_world(centre=(0.0, 0.0), radius=0.5):
    """A square [-1, 1]² with a disk removed; an exact dense edge check."""
    c = np.asarray(centre)

    def state_ok(q):
        return float(np.linalg.norm(np.asarray(q)[:2] - c)) > radius

    def edge_ok(a, b):
        ts = np.linspace(0.0, 1.0, 400)
        pts = a[None] + ts[:, None] * (b - a)[None]
        return bool(np.all(np.linalg.norm(pts - c, axis=1) > radius))

    return state_ok, edge_ok


def test_shortcut_keeps_endpoints_validity_and_never_lengthens():
    spec = co.Spec([co.IntervalComponent("x", -1, 1), co.IntervalComponent("y", -1, 1)])
    _, edge_ok = disk_world()
    rng = np.random.default_rng(0)
    # a zig-zag around the disk: valid but long
    path = np.array(
        [[-0.9, -0.1], [-0.7, 0.7], [-0.2, 0.6], [0.1, 0.9], [0.4, 0.6], [0.8, 0.8], [0.9, 0.0]]
    )
    assert all(edge_ok(a, b) for a, b in itertools.pairwise(path))
    out = shortcut_path(path, edge_ok, spec, "wrapped", rng, time.perf_counter() + 10)
    np.testing.assert_allclose(out[0], path[0])
    np.testing.assert_allclose(out[-1], path[-1])
    assert all(edge_ok(a, b) for a, b in itertools.pairwise(out))
    before, after = spec.length(path), spec.length(out)
    assert after < 0.85 * before
    # no path around the disk in the L1 metric is shorter than going round its box
    assert after >= spec.distance(path[0], path[-1]) - 1e-12


def test_shortcut_free_space_gives_the_geodesic_across_the_seam():
    spec = co.Spec([co.CircleComponent("a"), co.IntervalComponent("y", -1, 1)])
    path = np.array([[3.0, 0.0], [2.0, 0.5], [0.0, 0.5], [-2.0, 0.5], [-3.0, 0.0]])
    out = shortcut_path(
        path, lambda a, b: True, spec, "wrapped", np.random.default_rng(1), time.perf_counter() + 5
    )
    assert len(out) == 2
    assert spec.length(out) == pytest.approx(2 * np.pi - 6.0, abs=1e-12)


def test_shortcut_is_deterministic_for_a_seed_and_respects_the_deadline():
    spec = co.Spec([co.IntervalComponent("x", -1, 1), co.IntervalComponent("y", -1, 1)])
    _, edge_ok = disk_world()
    path = np.array([[-0.9, -0.1], [-0.7, 0.7], [0.1, 0.9], [0.8, 0.8], [0.9, 0.0]])
    a = shortcut_path(path, edge_ok, spec, "wrapped", np.random.default_rng(5), 1e300)
    b = shortcut_path(path, edge_ok, spec, "wrapped", np.random.default_rng(5), 1e300)
    np.testing.assert_array_equal(a, b)
    late = shortcut_path(path, edge_ok, spec, "wrapped", np.random.default_rng(5), 0.0)
    np.testing.assert_array_equal(late, path)  # past the deadline: untouched


def test_default_range_follows_the_motion_radii():
    model = load_robot(ROBOTS / "arm7.urdf")
    chk = RobotChecker(model, World([]), srdf=ROBOTS / "arm7.srdf")
    r = np.asarray(chk.motion_radii)
    expected = STEP_FRACTION * r.max() / r.mean()
    assert default_range(chk, chk.spec) == pytest.approx(
        min(expected, 0.2 * chk.spec.max_extent("wrapped"))
    )
    assert 0.3 < default_range(chk, chk.spec) < 3.0
    # a caller's or scene's range wins; planners without a range get nothing
    from cspace_ompl._ompl import og

    class NoRange:
        pass

    si_planner = og.RRTConnect  # the class has setRange
    assert default_params(si_planner, chk, chk.spec, "wrapped", {"range": 2.0}) == {"range": 2.0}
    assert "range" in default_params(si_planner, chk, chk.spec, "wrapped", None)
    assert default_params(NoRange(), chk, chk.spec, "wrapped", None) == {}
    # no radii (a plain function as the checker): OMPL's default stays
    assert default_range(lambda q: True, chk.spec) is None


def test_planned_arm_paths_are_shortened_and_valid_with_the_defaults():
    model = load_robot(ROBOTS / "arm7.urdf")
    t = np.eye(4)
    t[:3, 3] = [0.5, 0.0, 0.45]
    world = World([Obstacle("wall", "box", (0.05, 0.6, 0.5), t)])
    chk = RobotChecker(model, world, srdf=ROBOTS / "arm7.srdf")
    rng = np.random.default_rng(3)
    for _ in range(3):
        while True:
            a, b = chk.spec.sample(rng, 2)
            if chk.is_valid(a) and chk.is_valid(b) and not chk.check_motion(a, b):
                break
        raw = co.plan(chk, a, b, seed=2, time=5.0, simplify=False)
        short = co.plan(chk, a, b, seed=2, time=5.0)
        assert raw.solved and short.solved
        assert short.length <= raw.length + 1e-9
        np.testing.assert_allclose(short.path[0], chk.spec.wrap(a), atol=1e-9)
        np.testing.assert_allclose(short.path[-1], chk.spec.wrap(b), atol=1e-9)
        # every edge of the result passes the checker, and a denser re-check
        P = short.path
        assert all(chk.check_motion(p, q) for p, q in itertools.pairwise(P))
        assert chk.is_valid_batch(chk.spec.densify(P, 0.004)).all()


def test_dense_edge_check_gives_the_validate_path_verdict():
    """check_motion_dense checks exactly validate_path's states: same verdict on every
    edge, from the skipping kernel and from the plain FCL-backed batch check."""
    from cspace_ompl.scene._validate import validate_path

    model = load_robot(ROBOTS / "arm7.urdf")
    t = np.eye(4)
    t[:3, 3] = [0.45, 0.0, 0.4]
    world = World([Obstacle("post", "cylinder", (0.05, 0.8), t)])
    chk = RobotChecker(model, world, srdf=ROBOTS / "arm7.srdf")
    rng = np.random.default_rng(9)
    seen = {True: 0, False: 0}
    while min(seen.values()) < 8:
        a, b = chk.spec.sample(rng, 2)
        if not chk.is_valid(a):
            continue
        b = a + (b - a) * rng.uniform(0.05, 0.6)
        dense = chk.check_motion_dense(a, b)
        assert dense == validate_path(chk, np.stack([a, b])).valid
        seen[dense] += 1


def test_memo_gives_the_same_path_with_fewer_checks_and_min_cut_and_stop_hold():
    spec = co.Spec([co.IntervalComponent("x", -1, 1), co.IntervalComponent("y", -1, 1)])
    _, edge_ok = disk_world()
    rng0 = np.random.default_rng(5)
    # a long random valid walk around the disk
    path = [np.array([-0.9, -0.9])]
    while len(path) < 40:
        q = np.clip(path[-1] + rng0.uniform(-0.3, 0.3, 2), -1, 1)
        if edge_ok(path[-1], q):
            path.append(q)
    path.append(np.array([0.9, 0.9]))
    path = np.array(path)
    if not edge_ok(path[-2], path[-1]):
        path = np.insert(path, len(path) - 1, [[0.9, -0.9]], axis=0)
    assert all(edge_ok(a, b) for a, b in itertools.pairwise(path))
    calls = {}
    outs = {}
    for memo in (False, True):
        n = [0]

        def counted(a, b, n=n):
            n[0] += 1
            return edge_ok(a, b)

        outs[memo] = shortcut_path(path, counted, spec, "wrapped", np.random.default_rng(2),
                                   time.perf_counter() + 10, memo=memo, min_cut=0.0)  # fmt: skip
        calls[memo] = n[0]
    np.testing.assert_array_equal(outs[False], outs[True])
    assert calls[True] < calls[False]
    # skipping small cuts: still valid, never longer than the input, fewer checks
    n = [0]

    def counted(a, b):
        n[0] += 1
        return edge_ok(a, b)

    cut = shortcut_path(path, counted, spec, "wrapped", np.random.default_rng(2),
                        time.perf_counter() + 10, min_cut=0.05)  # fmt: skip
    assert all(edge_ok(a, b) for a, b in itertools.pairwise(cut))
    assert spec.length(cut) <= spec.length(path)
    assert n[0] < calls[True]
    # a work budget that is spent at once leaves the path as it was
    same = shortcut_path(path, edge_ok, spec, "wrapped", np.random.default_rng(2),
                         time.perf_counter() + 10, stop=lambda: True)  # fmt: skip
    np.testing.assert_array_equal(same, path)
