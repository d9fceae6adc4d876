"""Planning robots from URDF with the FCL checker, and re-checking every path densely."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.bench.naive import NaiveChecker
from cspace_ompl.collision import Obstacle, RobotChecker, World, sample_collision_pairs
from cspace_ompl.robot import load_robot, parse_srdf
from cspace_ompl.testing import assert_config_equal

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def pose(x=0.0, y=0.0, z=0.0):
    t = np.eye(4)
    t[:3, 3] = [x, y, z]
    return t


def dense_ok(checker, path, step=0.01):
    """Independent re-check: yourdfpy FK + FCL on states ≤ ``step`` apart per joint
    (the L1 step bounds every joint's step)."""
    ref = NaiveChecker(checker.model, checker.world, checker.self_pairs, checker.group)
    dense = checker.spec.densify(path, step)
    return all(ref.is_valid(q) for q in dense)


def test_2r_arm_across_the_seam_beats_its_naive_twin():
    model = load_robot(ROBOTS / "planar_2r.urdf")
    world = World([Obstacle("post", "cylinder", (0.15, 1.0), pose(-1.2, -1.2))])
    chk = RobotChecker(model, world)
    start, goal = [0.1, 0.0], [2 * np.pi - 0.1, 0.0]
    for planner in ("RRTConnect", "RRT", "PRM"):
        wrapped = co.plan(chk, start, goal, planner=planner, seed=3, time=2.0)
        naive = co.plan(chk, start, goal, planner=planner, seed=3, time=10.0, metric="naive")
        assert wrapped.solved and naive.solved, planner
        assert wrapped.length == pytest.approx(0.2, abs=1e-6)
        assert naive.length >= 3 * wrapped.length
        assert_config_equal(chk.spec, wrapped.path[-1], goal)
        for res in (wrapped, naive):
            dense = res.densify(0.005)  # the motion as its own metric interpolates it
            assert chk.is_valid_batch(dense).all()


def test_arm_paths_pass_an_independent_dense_recheck():
    model = load_robot(ROBOTS / "arm7.urdf")
    world = World(
        [
            Obstacle("table", "box", (0.8, 1.2, 0.04), pose(0.6, 0.0, 0.2)),
            Obstacle("pillar", "cylinder", (0.06, 0.6), pose(0.45, 0.25, 0.5)),
            Obstacle("ball", "sphere", (0.1,), pose(0.4, -0.3, 0.55)),
        ]
    )
    chk = RobotChecker(model, world, srdf=ROBOTS / "arm7.srdf")
    rng = np.random.default_rng(4)
    for seed in range(2):
        while True:
            a, b = chk.spec.sample(rng, 2)
            if chk.is_valid(a) and chk.is_valid(b):
                break
        before = chk.motion_checks
        res = co.plan(chk, a, b, seed=seed, time=5.0)
        assert res.solved, seed
        assert dense_ok(chk, res.path)
        # the result counts this plan's edge checks, which the checker counted too
        assert res.motion_checks > 0
        assert res.motion_checks == chk.motion_checks - before


def test_mobile_manipulator_wraps_wrist_and_base_yaw():
    model = load_robot(ROBOTS / "mobile_manipulator.urdf", workspace=[[-3, -3, 0], [3, 3, 2]])
    world = World([Obstacle("crate", "box", (0.5, 0.5, 0.5), pose(1.5, 1.5, 0.25))])
    chk = RobotChecker(model, world)
    cols = chk.spec.columns
    yaw, wrist = cols.index("base.yaw"), cols.index("wrist")
    start = np.zeros(len(cols))
    goal = np.zeros(len(cols))
    start[[yaw, wrist]] = [3.0, 2.9]
    goal[[yaw, wrist]] = [-3.0, -2.9]  # both 0.28 / 0.48 away across ±π
    res = co.plan(chk, start, goal, seed=1, time=3.0)
    assert res.solved
    un = res.unwrapped(0.01)
    assert un[-1, yaw] - un[0, yaw] == pytest.approx(2 * np.pi - 6.0, abs=1e-6)  # crossed +π
    assert un[-1, wrist] - un[0, wrist] == pytest.approx(2 * np.pi - 5.8, abs=1e-6)
    assert dense_ok(chk, res.path)


def test_group_planning_holds_other_joints():
    model = load_robot(ROBOTS / "arm7.urdf")
    chk = RobotChecker(
        model,
        joints=["joint1", "joint2"],
        fixed={"joint4": -1.5, "joint6": 1.5},
        srdf=ROBOTS / "arm7.srdf",
    )
    assert chk.spec.columns == ("joint1", "joint2")
    res = co.plan(chk, [-1.0, 0.0], [1.0, 0.2], seed=2)
    assert res.solved and res.path.shape[1] == 2
    full = chk.group.full_from_group(res.path)
    assert np.all(full[:, 3] == -1.5) and np.all(full[:, 5] == 1.5)


def test_srdf_group_state_as_start():
    model = load_robot(ROBOTS / "arm7.urdf")
    srdf = parse_srdf(ROBOTS / "arm7.srdf")
    joints = srdf.group_joints("arm", model)
    chk = RobotChecker(model, joints=joints, srdf=srdf)
    ready = srdf.state("arm", "ready")
    start = np.array([ready[j] for j in joints])
    assert chk.is_valid(start)
    goal = start.copy()
    goal[0] += 1.0
    res = co.plan(chk, start, goal, seed=1)
    assert res.solved


def test_never_collide_sampling():
    model = load_robot(ROBOTS / "arm7.urdf")
    stats = sample_collision_pairs(model, samples=1500, rng=np.random.default_rng(0))
    verdicts = {frozenset((a, b)): r for a, b, r in stats.verdicts()}
    chk = RobotChecker(model)
    # pairs seen colliding are not disabled; the counts are real collisions
    for pair, count in stats.counts.items():
        if 0 < count < stats.samples:
            assert frozenset(pair) not in verdicts or verdicts[frozenset(pair)] == "Default"
    some = [p for p, c in stats.counts.items() if c > 0]
    assert some  # the arm can hit itself
    never = [p for p, c in stats.counts.items() if c == 0]
    assert never and all(verdicts[frozenset(p)] == "Never" for p in never)
    assert all(tuple(p) in stats.counts for p in chk.self_pairs)
    assert "<disable_collisions" in stats.srdf()


def test_ompl_checkers_in_a_hand_built_simple_setup():
    """The robot checker as an ob.StateValidityChecker and an ob.MotionValidator."""
    from cspace_ompl._ompl import og
    from cspace_ompl.planning._callbacks import EdgeValidator, RobotValidityChecker
    from cspace_ompl.spaces import OmplSpace

    model = load_robot(ROBOTS / "planar_2r.urdf")
    chk = RobotChecker(model, World([Obstacle("post", "cylinder", (0.2, 1.0), pose(1.5, 0.0))]))
    osp = OmplSpace(chk.spec)
    ss = og.SimpleSetup(osp.space)
    si = ss.getSpaceInformation()
    vc = RobotValidityChecker(si, osp, chk)
    si.setStateValidityChecker(vc)
    si.setMotionValidator(EdgeValidator(si, osp, chk.check_motion, float("inf")))
    bad = osp.state_from_config([0.0, 0.0])
    good = osp.state_from_config([np.pi / 2, 0.0])
    assert not si.isValid(bad) and si.isValid(good)
    assert vc.clearance(good) == pytest.approx(chk.clearance([np.pi / 2, 0.0]))
    assert vc.clearance(bad) < 0
    ss.setStartAndGoalStates(good, osp.state_from_config([-np.pi / 2, 0.5]), 1e-6)
    ss.setPlanner(og.RRTConnect(si))
    assert ss.solve(2.0) and ss.haveExactSolutionPath()
    path = osp.configs_from_path(ss.getSolutionPath())
    assert chk.is_valid_batch(chk.spec.densify(path, 0.005)).all()
