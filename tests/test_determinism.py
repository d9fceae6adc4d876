"""Same seed, same path: in one process (re-seeding), and across processes."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.planning import PLANNERS

DETERMINISTIC = sorted(n for n, p in PLANNERS.items() if p.deterministic)


def obstacle(q):
    return not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6)


def run(planner: str, seed: int) -> np.ndarray:
    params = {"num_samples": 200} if planner in ("FMT", "BFMT") else None
    res = co.plan(
        co.torus(2),
        [1.0, 0.0],
        [3.0, 0.3],
        obstacle,
        planner=planner,
        seed=seed,
        time=5.0,
        params=params,
    )
    assert res.solved
    return res.path


def test_deterministic_flag_set():
    assert {"RRT", "RRTConnect", "KPIECE1", "FMT"} <= set(DETERMINISTIC)
    assert not PLANNERS["PRM"].deterministic and not PLANNERS["RRTstar"].deterministic


@pytest.mark.parametrize("planner", DETERMINISTIC)
def test_reseeding_in_one_process_repeats_the_path(planner):
    first = run(planner, 11)
    other = run(planner, 12)
    again = run(planner, 11)
    np.testing.assert_array_equal(first, again)  # bit for bit
    assert first.shape != other.shape or not np.array_equal(first, other)  # the seed matters


SCRIPT = """
import json, sys
import cspace_ompl as co
res = co.plan(co.torus(2), [1.0, 0.0], [3.0, 0.3],
              lambda q: not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6),
              planner=sys.argv[1], seed=11, time=5.0)
print(json.dumps(res.to_dict(timing=False), sort_keys=True))
"""


@pytest.mark.parametrize("planner", ["RRTConnect", "RRT", "KPIECE1", "CompiledRRTConnect"])
def test_separate_processes_give_byte_identical_json(planner):
    outs = [
        subprocess.run(
            [sys.executable, "-c", SCRIPT, planner], capture_output=True, text=True, check=True
        ).stdout
        for _ in range(2)
    ]
    assert outs[0] == outs[1]
    d = json.loads(outs[0])
    assert d["solved"] and "plan_time_s" not in d
    in_process = co.plan(
        co.torus(2), [1.0, 0.0], [3.0, 0.3], obstacle, planner=planner, seed=11, time=5.0
    )
    assert json.dumps(in_process.to_dict(timing=False), sort_keys=True) + "\n" == outs[0]


# -- pose goals: goal roots and goal samples are scheduled by planner progress -----------
POSE_SCRIPT = """
import json, sys
sys.path.insert(0, sys.argv[1])
from conftest import ARM7_GOAL, ARM7_START, arm7_box
import cspace_ompl as co
from cspace_ompl.planning import _forest, _goals
from cspace_ompl.topology import quaternion_from_matrix
# roots (RRTConnect) and goal samples (RRT) from the first iterations on, so the
# schedule and its IK run in every query
_forest.FIRST_SHARE = _forest.SLICE_SHARE = _goals.GROW_EVERY = 1e-6
_, checker, kin, _ = arm7_box()
t = kin.link_pose(ARM7_GOAL, "hand")
goal = co.PoseGoal("hand", t[:3, 3], quaternion_from_matrix(t[:3, :3]))
for planner, seed in (("RRTConnect", 1), ("RRTConnect", 5), ("RRT", 2)):
    res = co.plan(checker, ARM7_START, goal, planner=planner, time=10.0, seed=seed)
    print(json.dumps(res.to_dict(timing=False), sort_keys=True))
"""


def test_pose_goal_paths_are_identical_across_processes():
    """A pose goal gives one path per seed in separate processes: the extra goal roots
    (RRTConnect, planned backwards) and goal samples (RRT) come after counted planner
    iterations and counted IK restarts, never after a share of wall time (the issue-23
    red team saw four paths in four processes, one unsolved)."""
    from pathlib import Path

    tests = str(Path(__file__).resolve().parent)
    outs = [
        subprocess.run(
            [sys.executable, "-c", POSE_SCRIPT, tests], capture_output=True, text=True, check=True
        ).stdout
        for _ in range(2)
    ]
    assert outs[0] == outs[1]
    rows = [json.loads(line) for line in outs[0].splitlines()]
    assert len(rows) == 3 and rows[0]["path"] != rows[1]["path"]  # the seed matters
    for d in rows:
        assert d["solved"], d["status"]
        assert d["pose_error"]["position"] <= 1e-3
    for d in rows[:2]:  # RRTConnect: the schedule ran, roots were added after the first
        roots = int(d["status"].split("planned backwards from ")[1].split()[0])
        assert roots > 1, d["status"]


class _Slowed:
    """A robot checker whose checks take ``delay`` seconds longer: a busier machine."""

    def __init__(self, checker, delay: float) -> None:
        self._checker, self.delay = checker, delay

    def __getattr__(self, name):
        return getattr(self._checker, name)

    def _wait(self) -> None:
        end = time.perf_counter() + self.delay
        while time.perf_counter() < end:
            pass

    def is_valid(self, q):
        self._wait()
        return self._checker.is_valid(q)

    def check_motion(self, a, b, metric="wrapped"):
        self._wait()
        return self._checker.check_motion(a, b, metric=metric)

    def check_motion_dense(self, a, b, metric="wrapped"):
        return self._checker.check_motion_dense(a, b, metric)


def test_cage_pose_goal_path_does_not_depend_on_the_machine_speed(monkeypatch):
    """The issue-23 case: a cage goal given as a pose, planned backwards from goal roots
    added between slices. With every check 50 µs slower (fewer iterations per second)
    the path is the same: slices are counted in iterations. Under the wall-clock
    schedule this seed gave a different path when slowed."""
    from pathlib import Path

    from cspace_ompl.planning import _forest, _goals
    from cspace_ompl.robot import Kinematics
    from cspace_ompl.scene import ModelCache, load_scene
    from cspace_ompl.topology import quaternion_from_matrix

    limit = 60.0  # far away: only the iteration counts below decide the schedule
    rate = _goals.ITERATIONS_PER_SECOND
    monkeypatch.setattr(_forest, "FIRST_SHARE", 400 / (limit * rate))  # 400 iterations
    monkeypatch.setattr(_forest, "SLICE_SHARE", 200 / (limit * rate))
    root = Path(__file__).resolve().parents[1]
    sc = load_scene(root / "tests/data/perf/cage_1.yaml", cache=ModelCache())
    q, chk = sc.queries[0], sc.checker
    target = Kinematics(sc.model).link_pose(chk.group.full_from_group(q.goal), "hand")
    goal = co.PoseGoal("hand", target[:3, 3], quaternion_from_matrix(target[:3, :3]),
                       position_tolerance=1e-3, orientation_tolerance=0.01)  # fmt: skip
    fast = co.plan(chk, q.start, goal, time=limit, seed=3)
    slow = co.plan(_Slowed(chk, 50e-6), q.start, goal, time=limit, seed=3)
    assert fast.solved and slow.solved, (fast.status, slow.status)
    assert "planned backwards from 1 goal root" not in fast.status  # roots were added
    assert fast.status == slow.status
    np.testing.assert_array_equal(fast.path, slow.path)
