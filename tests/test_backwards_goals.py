"""Goal regions with RRTConnect are planned backwards, from several goal roots to the
start (planning/_forest.py); the returned path still runs from the start to a state
that meets the goal, and is valid under the dense re-check."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yourdfpy
from conftest import ARM7_GOAL, ARM7_START, arm7_box, pose_gap, yourdfpy_pose
from wallclock import wall_bound

import cspace_ompl as co
from cspace_ompl.planning import _forest
from cspace_ompl.robot import Kinematics
from cspace_ompl.scene import ModelCache, load_scene
from cspace_ompl.scene._validate import validate_path
from cspace_ompl.topology import quaternion_from_matrix

ROOT = Path(__file__).resolve().parents[1]
START = ARM7_START
GOAL_Q = ARM7_GOAL


@pytest.fixture(scope="module")
def arm():
    return arm7_box()


def _pose_error(model, ref, q, link, target):
    return pose_gap(yourdfpy_pose(model, ref, q, link), target)


def _roots(status: str) -> int:
    assert "planned backwards from" in status, status
    return int(status.split("planned backwards from ")[1].split()[0])


def test_pose_goal_backwards_with_added_roots(arm, monkeypatch):
    model, checker, kin, ref = arm
    target = kin.link_pose(GOAL_Q, "hand")
    goal = co.PoseGoal("hand", target[:3, 3], quaternion_from_matrix(target[:3, :3]))
    # the first slice ends at once, so the roots are added before the planner can solve
    monkeypatch.setattr(_forest, "FIRST_SHARE", 1e-6)
    res = co.plan(checker, START, goal, planner="RRTConnect", time=2.0, seed=4)
    assert res.solved, res.status
    assert _roots(res.status) >= _forest.ROOTS_AFTER_FIRST
    np.testing.assert_array_equal(res.path[0], START)  # the start itself, not near it
    dp, do = _pose_error(model, ref, res.path[-1], "hand", target)
    assert dp <= 1e-3 and do <= 0.01
    assert validate_path(checker, res.path).valid
    assert res.extra["pose_error"]["position"] == pytest.approx(dp, abs=1e-6)


def test_easy_pose_goal_is_solved_with_its_first_root(arm):
    _, checker, kin, _ = arm
    target = kin.link_pose(GOAL_Q, "hand")
    goal = co.PoseGoal("hand", target[:3, 3], quaternion_from_matrix(target[:3, :3]))
    res = co.plan(checker, START, goal, time=2.0, seed=2)
    assert res.solved and _roots(res.status) == 1
    # within the first root's share of the 2 s, with the scheduling margin of wallclock.py
    assert res.plan_time_s < wall_bound(_forest.FIRST_SHARE * 2.0 + 0.05) < 2.0
    assert validate_path(checker, res.path).valid


def test_unsolved_backwards_plan_returns_no_approximate_path(arm):
    _, checker, kin, _ = arm
    target = kin.link_pose(GOAL_Q, "hand")
    goal = co.PoseGoal("hand", target[:3, 3], quaternion_from_matrix(target[:3, :3]))

    def far_from_start(a, b, metric="wrapped") -> bool:  # nothing reaches the start
        return min(np.abs(a - START).sum(), np.abs(b - START).sum()) > 0.5

    res = co.plan(checker, START, goal, time=0.3, seed=1, check_motion=far_from_start)
    # OMPL had an approximate solution (the root tree grew), which ends near the start
    # but does not begin at it: none is returned
    assert not res.solved and not res.approximate
    assert len(res.path) == 0
    assert "no approximate path" in res.status and _roots(res.status) >= 1
    blocked = co.plan(checker, START, goal, time=0.2, seed=1,
                      check_motion=lambda a, b, metric="wrapped": False)  # fmt: skip
    assert not blocked.solved and not blocked.approximate and len(blocked.path) == 0


def test_joint_alternatives_backwards_end_at_one_of_them(arm):
    checker = arm[1]
    other = np.array([-1.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.5, 0.0])
    assert checker.is_valid(GOAL_Q) and checker.is_valid(other)
    res = co.plan(checker, START, [co.JointGoal(GOAL_Q, 1e-6), co.JointGoal(other, 1e-6)],
                  time=2.0, seed=3)  # fmt: skip
    assert res.solved and _roots(res.status) >= 1
    np.testing.assert_array_equal(res.path[0], START)
    ends = [float(np.abs(res.path[-1] - g).sum()) for g in (GOAL_Q, other)]
    assert min(ends) <= 1e-6
    assert validate_path(checker, res.path).valid


def test_cage_pose_goal_backwards_is_valid_and_meets_the_pose():
    """The mesh arm between the cage bars (a perf problem): solved backwards, the path
    from the start, valid under the dense re-check, the pose met under yourdfpy."""
    sc = load_scene(ROOT / "tests/data/perf/cage_1.yaml", cache=ModelCache())
    q, chk, model = sc.queries[0], sc.checker, sc.model
    target = Kinematics(model).link_pose(chk.group.full_from_group(q.goal), "hand")
    goal = co.PoseGoal("hand", target[:3, 3], quaternion_from_matrix(target[:3, :3]),
                       position_tolerance=1e-3, orientation_tolerance=0.01)  # fmt: skip
    ref = yourdfpy.URDF.load(model.file, build_scene_graph=True, load_meshes=False)
    res = None
    for seed in (4, 5, 6, 7, 8):  # solved within seconds on most seeds (more on a busy machine)
        res = co.plan(chk, q.start, goal, time=4.0, seed=seed)
        if res.solved:
            break
    assert res.solved, res.status
    np.testing.assert_array_equal(res.path[0], q.start)
    full = chk.group.full_from_group(res.path[-1])
    dp, do = _pose_error(model, ref, full, "hand", target)
    assert dp <= 1e-3 and do <= 0.01
    assert validate_path(chk, res.path).valid


def test_slices_are_counted_in_planner_iterations():
    """The root schedule is a function of the time limit, not of the clock: a slice
    ends on its ``iterations + 1``-th evaluation of the termination condition."""
    from cspace_ompl.planning._goals import ITERATIONS_PER_SECOND

    assert _forest.first_iterations(2.0) == round(_forest.FIRST_SHARE * 2.0 * ITERATIONS_PER_SECOND)
    assert _forest.slice_iterations(2.0) == round(_forest.SLICE_SHARE * 2.0 * ITERATIONS_PER_SECOND)
    assert _forest.first_iterations(1e-9) == 1  # at least one iteration
    cond = _forest.iteration_condition(3)
    assert [cond() for _ in range(5)] == [False, False, False, True, True]


def test_joint_alternatives_add_their_reserve_as_roots(arm, monkeypatch):
    """Joint alternatives have no IK to grow, but their other valid configurations
    (the reserve) become roots when the first slice ends unsolved."""
    checker = arm[1]
    other = np.array([-1.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.5, 0.0])
    monkeypatch.setattr(_forest, "FIRST_SHARE", 1e-9)  # one iteration, then the roots
    res = co.plan(checker, START, [co.JointGoal(GOAL_Q, 1e-6), co.JointGoal(other, 1e-6)],
                  time=2.0, seed=3)  # fmt: skip
    assert res.solved and _roots(res.status) == 2, res.status
    ends = [float(np.abs(res.path[-1] - g).sum()) for g in (GOAL_Q, other)]
    assert min(ends) <= 1e-6
    assert validate_path(checker, res.path).valid
