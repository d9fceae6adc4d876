"""Pose goals and alternative goals in plan(): IK-fed OMPL goal regions."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yourdfpy
from conftest import ARM7_GOAL, ARM7_START, arm7_box, pose_gap, yourdfpy_pose
from wallclock import promise, wall_bound

import cspace_ompl as co
from cspace_ompl.robot import load_robot
from cspace_ompl.scene._validate import validate_path
from cspace_ompl.topology import quaternion_from_matrix

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
START, GOAL_Q = ARM7_START, ARM7_GOAL
_yourdfpy_pose, _gap = yourdfpy_pose, pose_gap


@pytest.fixture(scope="module")
def setup():
    return arm7_box()


def test_pose_goal_solves_and_meets_the_pose_under_yourdfpy(setup):
    model, checker, kin, ref = setup
    target = kin.link_pose(GOAL_Q, "hand")
    goal = co.PoseGoal("hand", target[:3, 3], quaternion_from_matrix(target[:3, :3]))
    for planner in ("RRTConnect", "RRT", "PRM"):
        res = co.plan(checker, START, goal, planner=planner, time=2.0, seed=3)
        assert res.solved, (planner, res.status)
        dp, do = _gap(_yourdfpy_pose(model, ref, res.path[-1], "hand"), target)
        assert dp <= 1e-3 and do <= 0.01
        np.testing.assert_allclose(res.path[0], START, atol=1e-9)
        assert validate_path(checker, res.path).valid
        row = res.to_dict()
        np.testing.assert_allclose(row["goal_state"], res.path[-1])
        assert row["pose_error"]["position"] <= 1e-3
        assert row["pose_error"]["orientation"] <= 0.01
        assert abs(row["pose_error"]["position"] - dp) < 1e-6


def test_position_only_goal_with_a_tool_offset(setup):
    model, checker, kin, ref = setup
    tip = kin.link_pose(GOAL_Q, "hand") @ np.array([0.0, 0.0, 0.1, 1.0])
    goal = co.PoseGoal("hand", tip[:3], offset=[0, 0, 0.1], position_tolerance=2e-3)
    res = co.plan(checker, START, goal, time=2.0, seed=1)
    assert res.solved
    got = _yourdfpy_pose(model, ref, res.path[-1], "hand") @ np.array([0.0, 0.0, 0.1, 1.0])
    assert np.linalg.norm(got[:3] - tip[:3]) <= 2e-3


def test_alternatives_any_one_satisfies(setup):
    model, checker, kin, ref = setup
    inside = np.eye(4)
    inside[:3, 3] = [0.5, 0.0, 0.25]  # the hand inside the box: no valid IK solution
    blocked = co.PoseGoal("hand", inside[:3, 3], [1, 0, 0, 0])
    with pytest.raises(co.PlanningError, match="no collision-free IK solution"):
        co.plan(checker, START, blocked, time=0.5, seed=1)
    res = co.plan(checker, START, [blocked, GOAL_Q], time=2.0, seed=1)
    assert res.solved
    np.testing.assert_allclose(res.path[-1], GOAL_Q, atol=1e-6)
    # two pose alternatives: the final state meets one of them
    t1 = kin.link_pose(GOAL_Q, "hand")
    q2 = np.array([-1.2, 0.5, 0.0, -1.5, 0.0, 1.8, 0.5, 0.0])
    t2 = kin.link_pose(q2, "hand")
    goals = co.AnyGoal([co.PoseGoal("hand", t[:3, 3], quaternion_from_matrix(t[:3, :3]))
                        for t in (t1, t2)])  # fmt: skip
    res = co.plan(checker, START, goals, time=2.0, seed=2)
    got = _yourdfpy_pose(model, ref, res.path[-1], "hand")
    assert res.solved and min(_gap(got, t1)[0], _gap(got, t2)[0]) <= 1e-3


def test_goal_frame_that_moves_with_the_group_is_evaluated_per_state(setup):
    model, checker, kin, ref = setup
    rel = np.linalg.inv(kin.link_pose(GOAL_Q, "link2")) @ kin.link_pose(GOAL_Q, "hand")
    goal = co.PoseGoal("hand", rel[:3, 3], quaternion_from_matrix(rel[:3, :3]), frame="link2")
    res = co.plan(checker, START, goal, time=2.0, seed=4)
    assert res.solved
    q = res.path[-1]
    got = np.linalg.inv(_yourdfpy_pose(model, ref, q, "link2")) @ _yourdfpy_pose(
        model, ref, q, "hand"
    )
    dp, do = _gap(got, rel)
    assert dp <= 1e-3 and do <= 0.01
    # frozen at the start it would be a different world pose
    frozen = kin.link_pose(START, "link2") @ rel
    assert _gap(_yourdfpy_pose(model, ref, q, "hand"), frozen)[0] > 0.01


def test_pose_goal_needs_a_robot():
    with pytest.raises(co.PlanningError, match="needs a robot"):
        co.plan(co.torus(2), [0, 0], co.PoseGoal("tool", [1.0, 1.0, 0.0]))


PAIRINGS = textwrap.dedent(
    """
    import json, sys, time
    import numpy as np
    sys.path.insert(0, sys.argv[2])
    from wallclock import SchedClock  # wall time less the wait for a CPU
    import cspace_ompl as co
    from cspace_ompl.collision import Obstacle, RobotChecker, World
    from cspace_ompl.robot import Kinematics, load_robot
    from cspace_ompl.topology import quaternion_from_matrix

    model = load_robot(sys.argv[1])
    box = np.eye(4); box[:3, 3] = [0.5, 0.0, 0.25]
    checker = RobotChecker(model, World([Obstacle("box", "box", (0.2, 0.6, 0.5), box)]))
    start = np.array({start})
    gq = np.array({goal})
    t = Kinematics(model).link_pose(gq, "hand")
    pose = co.PoseGoal("hand", t[:3, 3], quaternion_from_matrix(t[:3, :3]))
    other = co.PoseGoal("hand", [0.3, -0.4, 0.5], [1, 0, 0, 0], orientation_tolerance=0.05)
    co.plan(checker, start, pose, time=0.4, seed=1)  # load the compiled kernels first
    rows = []
    for planner in co.planner_names():
        for name, goal in (("pose", pose), ("alternatives", [other, pose, gq])):
            with SchedClock() as clock:
                res = co.plan(checker, start, goal, planner=planner, time=0.4, seed=1)
            rows.append([planner, name, clock.busy, res.solved])
    print(json.dumps(rows))
    """
)


def test_no_planner_goal_pairing_hangs_past_its_time_limit(tmp_path):
    script = tmp_path / "pairings.py"
    script.write_text(PAIRINGS.format(start=START.tolist(), goal=GOAL_Q.tolist()))
    out = subprocess.run(
        [sys.executable, str(script), str(ROBOTS / "arm7.urdf"), str(Path(__file__).parent)],
        capture_output=True,
        text=True,
        timeout=300,  # a cold numba cache compiles the kernels first (about 25 s CPU)
    )
    assert out.returncode == 0, out.stderr[-2000:]
    rows = json.loads(out.stdout.strip().splitlines()[-1])
    assert len(rows) == 2 * len(co.planner_names())
    for planner, goal, busy, _solved in rows:  # wallclock.py: a hang would be minutes
        assert busy < wall_bound(promise(0.4)), (planner, goal, busy)
    solved = {(p, g) for p, g, _, s in rows if s}
    assert ("RRTConnect", "pose") in solved and ("RRTConnect", "alternatives") in solved
    assert ("PRM", "pose") in solved


def test_scene_file_pose_goals_and_plan_json_rows(capsys):
    from cspace_ompl.cli import main

    scene_file = Path(__file__).parent / "data" / "scenes" / "arm7_pose_goal.yaml"
    assert main(["plan", str(scene_file), "--json"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["query"] for r in rows] == [
        "hand_over_the_crate",
        "in_link0_per_axis",
        "alternatives",
        "level_hand",
    ]
    model = load_robot(ROBOTS / "arm7.urdf")
    ref = yourdfpy.URDF.load(str(ROBOTS / "arm7.urdf"), load_meshes=False)
    target = np.eye(4)
    target[:3, 3] = [0.681, -0.0923, 0.4403]
    from cspace_ompl.topology import matrix_from_quaternion

    target[:3, :3] = matrix_from_quaternion(np.array([-0.1545, -0.8387, -0.3551, 0.3829]))
    for row in rows[:2]:
        assert row["solved"] and row["joint_names"] == [f"joint{i}" for i in range(1, 8)]
        q = dict(zip(row["joint_names"], row["goal_state"]))
        ref.update_cfg(q | {"finger_joint1": 0.02})
        dp, do = _gap(ref.get_transform("hand", model.root), target)
        assert dp <= row["pose_error"]["position"] + 1e-9 <= 2e-3 and do <= 0.01
        np.testing.assert_allclose(row["goal_state"], row["path"][-1])
    assert rows[2]["solved"] and "pose_error" not in rows[2]
    np.testing.assert_allclose(
        rows[2]["goal_state"], [-0.74, 1.125, 1.206, -0.814, 0.035, 0.984, -2.395], atol=1e-6
    )
    # the path constraint: the hand points down (within 0.03 rad) at every path state
    level = rows[3]
    assert level["solved"] and len(level["path"]) > 5
    for x in level["path"]:
        ref.update_cfg(dict(zip(level["joint_names"], x)) | {"finger_joint1": 0.02})
        assert ref.get_transform("hand", model.root)[2, 2] <= -np.cos(0.03)


def test_scene_pose_goal_errors_name_the_element(tmp_path):
    from cspace_ompl.scene import load_scene

    base = (Path(__file__).parent / "data" / "scenes" / "arm7_pose_goal.yaml").read_text()
    cases = {
        "link: hand\n": ("link: hnad\n", "did you mean 'hand'"),
        "tolerance: {position: 0.001, orientation: 0.01}": (
            "tolerance: {position: 0.001, orientation: 0.01, angle: 1}",
            "unknown key 'angle'",
        ),
    }
    for old, (new, msg) in cases.items():
        f = tmp_path / "bad.yaml"
        f.write_text(base.replace(old, new, 1).replace("../../../robots", str(ROBOTS)))
        with pytest.raises(co.SceneError, match=msg) as err:
            load_scene(f)
        assert "queries[0].goal" in str(err.value)


def test_example_runs_clean():
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run(
        [sys.executable, str(root / "examples" / "pose_goals.py")],
        capture_output=True, text=True, timeout=180, cwd=root,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stderr == "" and "leaked" not in out.stdout
    lines = out.stdout.splitlines()
    assert lines[0].startswith("ik: solved 3") and lines[1].startswith("pose goal: True")
    tilt = float(lines[2].split("max tilt ")[1].split()[0])
    assert lines[2].startswith("constrained: True") and tilt <= 0.03


def test_scene_path_constraint_errors_name_the_element(tmp_path):
    from cspace_ompl.scene import load_scene

    base = (Path(__file__).parent / "data" / "scenes" / "arm7_pose_goal.yaml").read_text()
    base = base.replace("../../../robots", str(ROBOTS))
    f = tmp_path / "bad.yaml"
    tail = "[1, 0, 0, 0]\n      tolerance: {orientation: [0.03"
    f.write_text(base.replace(f"      orientation: {tail}", f"      orientaton: {tail}"))
    with pytest.raises(co.SceneError, match="did you mean 'orientation'") as err:
        load_scene(f)
    assert "queries[3].path_constraint" in str(err.value)
    f.write_text(base.replace("tolerance: {orientation: [0.03, 0.03, 3.1416]}",
                              "tolerance: {orientation: [4, 4, 0.1]}"))  # fmt: skip
    with pytest.raises(co.SceneError, match="one axis free, not two"):
        load_scene(f)


def test_twenty_thousand_alternatives_honour_the_limit_and_summarise(setup):
    """Red-team finding 8: 20,000 goal alternatives made a 5 s query run 25-30 s, and
    unreachable ones gave a 249 KB line naming every goal. Now the goal preparation
    counts against the limit, checks the alternatives nearest the start first, and
    the error names five and counts the rest."""
    import time

    _, checker, _, _ = setup
    inside = np.array([0.0, 1.2, 0.0, -0.3, 0.0, 1.5, 0.0, 0.0])  # the arm in the box
    assert not checker.is_valid(inside)
    blocked = [co.JointGoal(inside + 1e-6 * (i % 1000)) for i in range(20_000)]
    t0 = time.perf_counter()
    with pytest.raises(co.PlanningError) as err:
        co.plan(checker, START, blocked, time=5.0, seed=1)
    assert time.perf_counter() - t0 < 2 * 5.0 + 0.3  # the promise, with a load margin
    msg = str(err.value)
    assert "goal[0], goal[1], goal[2], goal[3], goal[4] and 19995 more" in msg
    assert "every goal is invalid" in msg and len(msg) < 400
    # one reachable alternative among them: found without checking all 20,000
    res = co.plan(checker, START, [*blocked, GOAL_Q], time=5.0, seed=1)
    assert res.solved
    np.testing.assert_allclose(res.path[-1], GOAL_Q, atol=1e-6)
    # too many to even bind within the limit: "time limit reached", in time
    many = [co.JointGoal(inside + 1e-6 * (i % 1000)) for i in range(200_000)]
    t0 = time.perf_counter()
    res = co.plan(checker, START, many, time=0.5, seed=1, planner="RRT")
    took = time.perf_counter() - t0
    assert not res.solved and res.status == "time limit reached while checking the goal"
    assert took < 2 * 0.5 + 0.3, took


def test_many_joint_alternatives_distance_in_one_call(setup):
    """The goal region's distance over joint alternatives is one numpy call, and equals
    the smallest per-alternative distance beyond its tolerance (a numpy reference)."""
    from cspace_ompl.planning._goal_samples import prepare_goal

    _, checker, _, _ = setup
    spec = checker.spec
    rng = np.random.default_rng(4)
    qs = [q for q in spec.sample(rng, 400) if checker.is_valid(q)][:300]
    tols = rng.uniform(0.0, 0.3, len(qs))
    goal = [co.JointGoal(q, float(t)) for q, t in zip(qs, tols)]
    prep = prepare_goal(goal, checker, spec, checker.is_valid, tolerance=1e-6, budget=1.0,
                        rng=rng, seed=START)  # fmt: skip
    for q in spec.sample(rng, 20):
        d = np.array([spec.distance(q, g) for g in qs])
        ref = np.where(d <= tols, 0.0, np.maximum(d - tols, 1e-9)).min()
        assert prep.distance(q) == pytest.approx(ref, rel=1e-12, abs=1e-15)
    assert prep.satisfied(qs[7])
    near = prep.pool[0]  # the valid alternative nearest the start came first
    dists = [spec.distance(START, q) for q in qs]
    np.testing.assert_allclose(near, qs[int(np.argmin(dists))])
