"""Bad scene input: clear SceneErrors with the file, the key path and what was expected."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.scene import load_scene

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def scene(tmp_path: Path, body: str, name="s.yaml") -> Path:
    text = f"robot:\n  urdf: {ROBOTS / 'planar_2r.urdf'}\n" + textwrap.dedent(body)
    p = tmp_path / name
    p.write_text(text)
    return p


def err(path, match, element=None):
    with pytest.raises(co.SceneError, match=match) as e:
        load_scene(path)
    assert e.value.file == str(path)
    if element is not None:
        assert e.value.element == element
    return e.value


QUERY = "queries:\n  - {start: [0, 0], goal: [1, 1]}\n"


def test_a_good_scene_loads(tmp_path):
    s = load_scene(scene(tmp_path, QUERY))
    assert s.queries[0].name == "q0" and s.spec.notation == "T²"
    np.testing.assert_array_equal(s.queries[0].goal, [1.0, 1.0])


def test_yaml_syntax_error_with_line(tmp_path):
    p = scene(tmp_path, "queries:\n  - {start: [0, 0], goal: [1, 1]\n  - x: ]\n")
    e = err(p, "YAML syntax error")
    assert e.element.startswith("line ")


def test_python_tags_are_refused(tmp_path):
    marker = tmp_path / "pwned"
    p = scene(tmp_path, QUERY + f'name: !!python/object/apply:os.system ["touch {marker}"]\n')
    err(p, "refused YAML tag")
    assert not marker.exists()


@pytest.mark.parametrize(
    ("body", "match", "element"),
    [
        ("querys:\n  - {start: [0, 0], goal: [1, 1]}\n", "unknown key 'querys'", "querys"),
        ("queries:\n  - {start: [0, 0], gaol: [1, 1]}\n", "unknown key 'gaol'", "queries[0].gaol"),
        (
            "queries:\n  - {start: [0, 0, 0], goal: [1, 1]}\n",
            "expected 2 values",
            "queries[0].start",
        ),
        (
            "queries:\n  - {start: {joint1: 0}, goal: [1, 1]}\n",
            "no value for joint 'joint2'",
            "queries[0].start",
        ),
        (
            "queries:\n  - {start: {joint9: 0, joint1: 0, joint2: 0}, goal: [1, 1]}\n",
            "joint 'joint9' is not in the planning group",
            "queries[0].start.joint9",
        ),
        ("queries:\n  - {start: [0, .nan], goal: [1, 1]}\n", "not finite", "queries[0].start[1]"),
        (
            QUERY + "obstacles:\n  - {name: b, type: box, size: [1, 1]}\n",
            "expected 3 numbers",
            "obstacles[0].size",
        ),
        (
            QUERY + "obstacles:\n  - {name: b, type: box, size: [1, -1, 1]}\n",
            "must be positive",
            "obstacles[0].size[1]",
        ),
        (
            QUERY + "obstacles:\n  - {name: b, type: torus}\n",
            "'torus' is not one of",
            "obstacles[0].type",
        ),
        (
            QUERY + "obstacles:\n  - {name: b, type: sphere, radius: 0.1, size: [1, 1, 1]}\n",
            "a sphere has no 'size'",
            "obstacles[0].size",
        ),
        (
            QUERY + "obstacles:\n  - {name: m, type: mesh, file: nope.stl}\n",
            "mesh file 'nope.stl' does not exist",
            "obstacles[0].file",
        ),
        (
            QUERY + "obstacles:\n  - {name: b, type: sphere, radius: 0.1, pose: {xyz: [0, 0, 0], "
            "quat: [0, 0, 0, 0]}}\n",
            "zero quaternion",
            "obstacles[0].pose.quat",
        ),
        (QUERY + "planner: {name: RRTConect}\n", "did you mean 'RRTConnect'", "planner.name"),
        (QUERY + "planner: {time: -1}\n", "must be > 0", "planner.time"),
        (QUERY + "planner: {metric: curved}\n", "not one of wrapped, naive", "planner.metric"),
        ("queries: []\n", "no queries", "queries"),
        ("queries:\n  - {start: ready, goal: [1, 1]}\n", "no SRDF group", "queries[0].start"),
        (QUERY + "workspace: [[0, 0, 0], [-1, 1, 1]]\n", "exceeds maximum", "workspace"),
        (QUERY + "self_collision: {allowed: [[a]]}\n", "two names", "self_collision.allowed[0]"),
    ],
)
def test_field_errors(tmp_path, body, match, element):
    e = err(scene(tmp_path, body), match, element)
    assert e.hint


def test_missing_and_empty(tmp_path):
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    err(empty, "empty")
    with pytest.raises(co.SceneError, match="does not exist"):
        load_scene(tmp_path / "nope.yaml")
    p = tmp_path / "norobot.yaml"
    p.write_text(QUERY)
    err(p, "missing key 'robot'")


def test_non_unit_quaternion_is_normalised_with_a_warning(tmp_path):
    body = QUERY + (
        "obstacles:\n  - {name: b, type: box, size: [0.1, 0.1, 0.1], "
        "pose: {xyz: [5, 5, 0], quat: [0, 0, 2, 2]}}\n"
    )
    with pytest.warns(UserWarning, match="normalised"):
        s = load_scene(scene(tmp_path, body))
    rot = s.checker.world.obstacles[0].pose[:3, :3]
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)  # a real rotation
    np.testing.assert_allclose(rot[:2, :2], [[0, -1], [1, 0]], atol=1e-12)  # 90° about z


def test_goal_outside_joint_limits_and_unknown_group_joint(tmp_path):
    p = tmp_path / "arm.yaml"
    p.write_text(f"robot: {{urdf: {ROBOTS / 'arm7.urdf'}, joints: [joint1, elbow]}}\n" + QUERY)
    e = err(p, "joint 'elbow' does not exist", "robot.joints")
    assert "joint1" in e.hint
    p.write_text(
        f"robot: {{urdf: {ROBOTS / 'arm7.urdf'}, joints: [joint1, joint2]}}\n"
        "queries:\n  - {start: [0, 0], goal: [0, 2.5]}\n"
    )
    s = load_scene(p)
    with pytest.raises(co.PlanningError, match=r"'joint2' = 2\.5 is outside"):
        s.plan()


def test_python_api_parity(tmp_path):
    p = scene(
        tmp_path,
        "queries:\n  - {name: a, start: [0, 0], goal: [1, 1]}\n"
        "  - {name: b, start: [0, 0], goal: [-1, 1]}\n",
    )
    s = load_scene(p)
    with pytest.raises(co.PlanningError, match="plan_all"):  # one query per plan()
        co.plan(s)
    both = s.plan_all()
    assert [r.solved for r in both] == [True, True]
    one = co.plan(s.query("b"), planner="RRT")
    assert one.planner == "RRT" and one.solved
    assert co.plan(s.queries[0]).length == pytest.approx(2.0)
