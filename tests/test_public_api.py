"""The public surface of issue 18: one import for a robot, relocatable errors,
public angle helpers, Scene.plan_all."""

from __future__ import annotations

import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co

ROOT = Path(__file__).resolve().parents[1]


def test_robot_example_needs_one_import():
    """The README's robot example with ``co.`` names only: a real URDF, FCL, OMPL."""
    model = co.load_robot(
        ROOT / "robots/mobile_manipulator.urdf", workspace=[[-3, -3, 0], [3, 3, 2]]
    )
    pose = np.eye(4)
    pose[:3, 3] = [1.0, 0.0, 0.4]
    crate = co.Obstacle("crate", "box", (0.6, 0.6, 0.8), pose)
    checker = co.RobotChecker(model, co.World([crate]))
    start = model.default_config()
    start[:2] = [-1.5, 0.0]
    goal = start.copy()
    goal[:2] = [2.2, 0.0]
    assert checker.is_valid(start) and checker.is_valid(goal)
    res = co.plan(checker, start, goal, seed=1, time=5.0)
    assert res.solved
    # an independent dense re-check of the returned path, and it must go round the crate
    dense = model.spec.densify(res.path, 0.02)
    assert all(checker.is_valid(q) for q in dense)
    assert res.length > float(np.linalg.norm(goal[:2] - start[:2]))


def test_lazy_exports_are_the_package_objects():
    from cspace_ompl.collision import Obstacle, RobotChecker, World
    from cspace_ompl.robot import load_robot
    from cspace_ompl.scene import load_scene

    assert co.RobotChecker is RobotChecker and co.World is World and co.Obstacle is Obstacle
    assert co.load_robot.__wrapped__ is getattr(load_robot, "__wrapped__", load_robot)
    assert co.load_scene.__name__ == load_scene.__name__ == "load_scene"
    assert {"load_robot", "load_scene", "RobotChecker", "World", "Obstacle", "PoseGoal"} <= set(
        co.__all__
    )


def test_import_stays_light():
    """``import cspace_ompl`` loads neither OMPL nor FCL nor yourdfpy."""
    code = (
        "import sys, cspace_ompl as co; co.torus(2); "
        "print(sorted(m for m in ('ompl', 'fcl', 'yourdfpy', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_relocate_keeps_the_problem_and_moves_it():
    err = co.ModelError("group 'arm' has no joints", file="a.srdf", element="group", hint="add")
    moved = err.relocate(file="s.yaml", element="robot.group", kind=co.SceneError)
    assert type(moved) is co.SceneError
    assert (moved.message, moved.hint) == (err.message, err.hint)
    assert str(moved) == "s.yaml: robot.group: group 'arm' has no joints (fix: add)"
    same = err.relocate(element=None)
    assert type(same) is co.ModelError and same.file == "a.srdf" and same.element is None
    back = pickle.loads(pickle.dumps(moved))
    assert type(back) is co.SceneError and str(back) == str(moved)


def test_scene_group_error_is_placed_in_the_scene(tmp_path):
    """A lower-layer error (an SRDF group lookup) comes out at the scene's key path."""
    scene = tmp_path / "s.yaml"
    scene.write_text(
        f"robot: {{urdf: {ROOT / 'robots/arm7.urdf'}, srdf: {ROOT / 'robots/arm7.srdf'}, "
        "group: no_such_group}\nqueries: [{start: [0], goal: [0]}]\n"
    )
    with pytest.raises(co.SceneError) as info:
        co.load_scene(scene)
    assert info.value.file == str(scene) and info.value.element == "robot.group"
    assert "no_such_group" in info.value.message


def test_public_wrap_and_signed_arc_agree_with_the_checked_forms():
    rng = np.random.default_rng(2)
    a, b = rng.uniform(-20, 20, 500), rng.uniform(-20, 20, 500)
    wa, wb = co.topology.wrap(a), co.topology.wrap(b)
    np.testing.assert_array_equal(wa, co.topology.wrap_angle(a))
    assert np.all((wa >= -np.pi) & (wa < np.pi))
    d = co.topology.signed_arc(wa, wb)
    np.testing.assert_array_equal(d, co.topology.angle_difference(a, b))
    np.testing.assert_allclose(np.abs(d), co.topology.circle_distance(a, b), atol=0)
    # the step lands on b, modulo 2π
    np.testing.assert_allclose(np.cos(wa + d), np.cos(wb), atol=1e-9)


def test_scene_plan_all_matches_planning_each_query():
    scene = co.load_scene(ROOT / "tests/data/scenes/2r_narrow.yaml")
    results = scene.plan_all(time=5.0)
    assert len(results) == len(scene.queries) >= 1
    for q, r in zip(scene.queries, results):
        one = scene.plan(q.name, time=5.0)
        assert r.solved == one.solved
        np.testing.assert_array_equal(r.path, one.path)


def test_plan_of_a_whole_scene_is_refused_for_plan_all():
    scene = co.load_scene(ROOT / "tests/data/scenes/2r_narrow.yaml")
    with pytest.raises(co.PlanningError, match=r"plan_all\(\)") as info:
        co.plan(scene, time=5.0)
    assert all(repr(q.name) in str(info.value) for q in scene.queries)
    one = co.plan(scene.queries[0], time=5.0, seed=1)  # a Query still plans
    assert one.solved


def test_cutoff_policy_constants():
    """The named cutoff policy gives the former ``0.05·t + 0.02`` / ``0.09·t + 0.035``."""
    from cspace_ompl.planning import _plan

    assert _plan.cutoff_time(10.0, 2.0, True) == pytest.approx(10.0 + 0.05 * 2.0 + 0.02)
    assert _plan.cutoff_time(10.0, 2.0, False) == pytest.approx(10.0 + 0.09 * 2.0 + 0.035)
    assert _plan.VERIFY_UNTIL == (1.1, 0.045) and _plan.VERIFY_AT_LEAST == (0.1, 0.05)


def test_set_limit_is_public_and_takes_effect(tmp_path):
    """``co.set_limit`` (the README's Python path) overrides a limit that a reader then
    enforces; ``None`` and ``co.reset_limits()`` drop the override."""
    from cspace_ompl import _limits

    for name in ("set_limit", "get_limit", "reset_limits"):  # guarded wrappers of _limits'
        f = getattr(co, name)
        assert getattr(f, "__wrapped__", f) is getattr(_limits, name)
    default = co.get_limit("max_yaml_mb")
    scene = tmp_path / "big.yaml"
    scene.write_text("robot: {urdf: nothing.urdf}\n# " + "x" * 20_000 + "\n", encoding="utf-8")
    try:
        co.set_limit("max_yaml_mb", 0.01)  # 10.24 KiB < the file's 20 KB
        assert co.get_limit("max_yaml_mb") == 0.01
        with pytest.raises(co.CspaceError, match="max_yaml_mb"):
            co.load_scene(scene)
        co.set_limit("max_yaml_mb", None)
        assert co.get_limit("max_yaml_mb") == default
        co.set_limit("max_yaml_mb", 1)
        with pytest.raises(co.InputError, match="max_yaml_mb"):
            co.set_limit("max_yaml_mb", 1e308)  # outside RANGES: refused, old value kept
        assert co.get_limit("max_yaml_mb") == 1
    finally:
        co.reset_limits()
    assert co.get_limit("max_yaml_mb") == default
