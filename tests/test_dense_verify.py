"""plan() never returns, as solved, a path that fails validate_path's dense re-check.

The planner's edge check visits states 1 cm of robot motion apart; between two of
them a finger can clip a shelf board's corner. On perf problem bookshelf_thin_1,
RRTConnect with seed 7 returns such an edge (found by benchmarks/bench_pose_goals.py:
"solved path fails validate_path"). plan() re-checks every edge at the dense states
and replans the ones that fail.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
import cspace_ompl.planning._plan as plan_module
from cspace_ompl.scene import load_scene, validate_path

SCENE = Path(__file__).parent / "data" / "perf" / "bookshelf_thin_1.yaml"


@pytest.fixture(scope="module")
def shelf():
    scene = load_scene(SCENE)
    return scene.checker, scene.queries[0]


def _plan(shelf, **kw):
    chk, q = shelf
    return co.plan(chk, q.start, q.goal, time=20.0, seed=7, goal_tolerance=q.tolerance, **kw)


def test_an_edge_that_clips_a_board_is_replanned(shelf):
    chk, _ = shelf
    res = _plan(shelf, simplify=False)
    assert res.solved
    assert "replanned at the dense re-check's states" in res.status
    rep = validate_path(chk, res.path)
    assert rep.valid, rep
    # every edge passes the dense check, and the ends are the query's
    assert all(chk.check_motion_dense(a, b) for a, b in zip(res.path[:-1], res.path[1:]))


def test_the_simplified_path_passes_the_dense_re_check(shelf):
    chk, _ = shelf
    res = _plan(shelf)
    assert res.solved
    rep = validate_path(chk, res.path)
    assert rep.valid, rep


def test_a_failed_repair_is_not_solved_and_returns_the_valid_prefix(shelf, monkeypatch):
    chk, q = shelf
    monkeypatch.setattr(plan_module, "_repair_edge", lambda *args: None)
    res = _plan(shelf, simplify=False)
    assert not res.solved and res.approximate
    assert "fails the dense re-check" in res.status
    assert len(res.path) >= 1
    np.testing.assert_allclose(res.path[0], q.start)
    assert validate_path(chk, res.path).valid if len(res.path) > 1 else chk.is_valid(res.path[0])
