"""compare / bench / perf with pose-goal queries: compare plans them run by run (the
final pose checked with yourdfpy); bench and perf refuse them naming scene and query."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yourdfpy
from wallclock import promise, wall_bound

from cspace_ompl.bench.compare import run_task
from cspace_ompl.bench.ompl_benchmark import bench_task
from cspace_ompl.bench.perf import run_perf
from cspace_ompl.errors import SceneError
from cspace_ompl.topology import matrix_from_quaternion

ROOT = Path(__file__).resolve().parents[1]
SCENE = str(ROOT / "tests" / "data" / "scenes" / "arm7_pose_goal.yaml")


def test_compare_plans_a_pose_goal_and_reaches_the_pose():
    row = run_task(SCENE, "hand_over_the_crate", "RRTConnect", "wrapped", run=0, seed=7, time=3.0,
                   keep_path=True)  # fmt: skip
    assert row["error"] is None and row["solved"], row
    assert row["length"] > 0 and row["time_s"] <= wall_bound(promise(3.0))  # wallclock.py
    ref = yourdfpy.URDF.load(str(ROOT / "robots" / "arm7.urdf"), load_meshes=False)
    last = row["path"][-1]
    ref.update_cfg({f"joint{i + 1}": v for i, v in enumerate(last)} | {"finger_joint1": 0.02})
    hand = ref.get_transform("hand", "link0")
    assert np.linalg.norm(hand[:3, 3] - [0.681, -0.0923, 0.4403]) <= 1e-3
    r_t = matrix_from_quaternion(np.array([-0.1545, -0.8387, -0.3551, 0.3829]))
    c = np.clip((np.trace(r_t.T @ hand[:3, :3]) - 1) / 2, -1, 1)
    assert np.arccos(c) <= 0.01


def test_bench_refuses_a_pose_goal_naming_scene_and_query():
    res = bench_task(SCENE, "alternatives", "wrapped", ["RRTConnect"], runs=1, time=0.2, seed=1)
    assert res["log"] == ""
    msg = res["error"]
    assert "arm7_pose_goal.yaml" in msg and "alternatives" in msg
    assert "joint-space goals only" in msg and "cspace-ompl compare" in msg


def test_perf_refuses_a_pose_goal_scene():
    with pytest.raises(SceneError) as err:
        run_perf([SCENE], measure_startup=False, measure_memory=False)
    msg = str(err.value)
    assert "hand_over_the_crate" in msg and "bench_pose_goals.py" in msg
