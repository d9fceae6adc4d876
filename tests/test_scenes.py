"""The regression suite: every scene under tests/data/scenes/ meets its ``expect`` block.

Adding a scene needs no code: drop a YAML file in the folder. Every returned path
is re-validated by the dense checker (every joint ≤ 0.005 rad or m per step, robot
points ≤ the edge resolution).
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
    assert scene.queries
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
