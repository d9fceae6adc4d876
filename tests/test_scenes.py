"""The regression suite: every scene under tests/data/scenes/ meets its ``expect`` block.

Adding a scene needs no code: drop a YAML file in the folder. Every returned path
is re-validated by the dense checker (every joint ≤ 0.005 rad or m per step, robot
points ≤ the edge resolution), then timed (``res.trajectory``) and the timed motion
checked against the floors: limits by finite differences, rest and exact endpoints,
and ``check_motion`` between consecutive samples. A scene's ``cartesian:`` queries
(straight-line moves) must reach their ``expect.fraction`` within 0.01 and their
``stop_reason``, with a path that passes the same dense re-check.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from cspace_ompl.errors import CspaceError
from cspace_ompl.scene import (
    ModelCache,
    check_expect,
    effective_expect,
    load_scene,
    validate_path,
)
from cspace_ompl.scene._run import check_cartesian_expect
from cspace_ompl.testing import trajectory_failures

SCENES = sorted((Path(__file__).parent / "data" / "scenes").glob("*.yaml"))
CACHE = ModelCache()


def test_the_suite_is_big_enough():
    assert len(SCENES) >= 12
    kinds = " ".join(p.read_text() for p in SCENES)
    for robot in (
        "planar_2r",
        "planar_3r",
        "se2_lbody",
        "free_flyer",
        "mobile_manipulator",
        "arm7.urdf",
        "arm7_mesh",
    ):
        assert robot in kinds, robot
    assert sum("moveit:" in p.read_text() for p in SCENES) >= 2


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_scene_meets_its_expectations(path):
    raw = yaml.safe_load(path.read_text())
    try:
        scene = load_scene(path, cache=CACHE)
    except CspaceError as exc:
        failures = check_expect(raw.get("expect", {}), exc)
        assert not failures, failures
        return
    assert scene.queries or scene.cartesian
    for q in scene.cartesian:  # straight-line moves: expect.fraction within 0.01
        try:
            res = scene.cartesian_path(q.name)
        except CspaceError as exc:
            failures = check_cartesian_expect(q.expect, exc)
            assert not failures, (q.name, failures)
            continue
        failures = check_cartesian_expect(q.expect, res)
        assert not failures, (q.name, failures)
        report = validate_path(scene.checker, res.path, metric=res.metric)
        assert report.valid, (q.name, report.message())
        if res.solved and len(res.path) > 1:
            traj = res.trajectory(limits=_trajectory_limits(scene))
            fails = trajectory_failures(traj, res.path, scene.checker)
            assert not fails, (q.name, "trajectory", fails)
    for q in scene.queries:
        expect = effective_expect(scene, q)
        try:
            res = scene.plan(q.name)
        except CspaceError as exc:
            failures = check_expect(expect, exc)
            assert not failures, (q.name, failures)
            continue
        failures = check_expect(expect, res)
        assert not failures, (q.name, failures)
        if res.solved:
            report = validate_path(scene.checker, res.path, metric=res.metric)
            assert report.valid, (q.name, report.message())
            traj = res.trajectory(limits=_trajectory_limits(scene))
            fails = trajectory_failures(traj, res.path, scene.checker)
            assert not fails, (q.name, "trajectory", fails)


def _trajectory_limits(scene) -> list:
    """The scene's limits over test defaults: 2 (rad or m)/s² everywhere, and 1 /s for
    coordinates whose URDF joint has no velocity limit (planar and floating bases)."""
    from cspace_ompl.planning import Limits
    from cspace_ompl.planning._timing import TimingMap

    coords = TimingMap(scene.spec, scene.planner.metric).coords
    joints = scene.model.joint_by_name
    slow = {
        c: 1.0
        for c, j in coords
        if joints[j].velocity is None or joints[j].type in ("planar", "floating")
    }
    default = Limits(slow, {c: 2.0 for c, _ in coords}, "test defaults")
    return [default] + ([scene.planner.trajectory] if scene.planner.trajectory else [])
