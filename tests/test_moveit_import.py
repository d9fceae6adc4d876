"""MoveIt PlanningScene / MotionPlanRequest YAML import: values, refusals, and planning.

The fixtures under ``tests/data/moveit`` were written for these tests (arm7 in front of
a table and of a bookshelf); bad inputs are either small fixture files or the table
scene with one field changed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import cspace_ompl as co
from cspace_ompl.collision import RobotChecker, World
from cspace_ompl.robot import Kinematics, load_robot, parse_srdf
from cspace_ompl.scene._moveit import (
    DEFAULT_JOINT_TOLERANCE,
    load_motion_plan_request,
    load_planning_scene,
)

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "moveit"
URDF, SRDF = ROOT / "robots" / "arm7.urdf", ROOT / "robots" / "arm7.srdf"
S = math.sqrt(0.5)


@pytest.fixture(scope="module")
def model():
    return load_robot(URDF)


@pytest.fixture(scope="module")
def srdf():
    return parse_srdf(SRDF)


def translation(x=0.0, y=0.0, z=0.0) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = [x, y, z]
    return t


def table_data() -> dict:
    return yaml.safe_load((DATA / "table.scene.yaml").read_text())


def write(tmp_path: Path, data: dict, name: str = "case.scene.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def scene_error(path, element: str, match: str, model=None) -> co.SceneError:
    with pytest.raises(co.SceneError, match=match) as err:
        load_planning_scene(path, model=model)
    assert err.value.file == str(path)
    assert err.value.element == element
    assert err.value.hint
    return err.value


def request_error(path, element: str, match: str) -> co.SceneError:
    with pytest.raises(co.SceneError, match=match) as err:
        load_motion_plan_request(path)
    assert err.value.file == str(path)
    assert err.value.element == element
    assert err.value.hint
    return err.value


def one_object(obj: dict, **scene) -> dict:
    return {"name": "case", "world": {"collision_objects": [obj]}, **scene}


def box_at(position, orientation=(0, 0, 0, 1), **extra) -> dict:
    return {
        "id": "b",
        "primitives": [{"type": 1, "dimensions": [0.1, 0.2, 0.3]}],
        "primitive_poses": [{"position": list(position), "orientation": list(orientation)}],
        **extra,
    }


# -- values --------------------------------------------------------------------------------
def test_table_scene_values(model):
    scene = load_planning_scene(DATA / "table.scene.yaml", model=model)
    assert scene.name == "table"
    names = [o.name for o in scene.obstacles]
    assert names == [f"table/{k}" for k in range(5)] + ["crate", "bottle", "ball"]
    kinds = [o.kind for o in scene.obstacles]
    assert kinds == ["box"] + ["cylinder"] * 4 + ["box", "cylinder", "sphere"]
    by = {o.name: o for o in scene.obstacles}
    assert by["table/0"].size == (0.5, 0.9, 0.04)
    assert by["table/1"].size == (0.02, 0.26)  # MoveIt [height, radius] → (radius, length)
    assert by["bottle"].size == (0.035, 0.24)
    assert by["ball"].size == (0.05,)
    # object pose (0.55, 0, 0) composed with the primitive poses
    np.testing.assert_allclose(by["table/0"].pose, translation(0.55, 0, 0.28), atol=1e-12)
    np.testing.assert_allclose(by["table/4"].pose, translation(0.34, -0.41, 0.13), atol=1e-12)
    np.testing.assert_allclose(by["crate"].pose, translation(0.5, 0, 0.38), atol=1e-12)
    np.testing.assert_allclose(by["ball"].pose, translation(0.4, 0.17, 0.35), atol=1e-12)
    # the object id 'table' in the ACM stands for all five of its shapes
    assert scene.allowed == [
        ("link0", "link1"),
        *[("link0", f"table/{k}") for k in range(5)],
        *[(f"table/{k}", "crate") for k in range(5)],
    ]
    assert scene.joint_state["joint4"] == -1.955
    assert scene.joint_state["finger_joint2"] == 0.0
    assert len(scene.joint_state) == 9


def test_shelf_scene_in_flow_list_style(model):
    scene = load_planning_scene(DATA / "shelf.scene.yaml", model=model)
    assert [o.name for o in scene.obstacles] == [f"shelf/{k}" for k in range(6)]
    assert all(o.kind == "box" for o in scene.obstacles)
    back, left, _, bottom, middle, _ = scene.obstacles
    assert back.size == (0.02, 0.5, 1.0)
    np.testing.assert_allclose(back.pose, translation(0.76, 0, 0.5), atol=1e-12)
    np.testing.assert_allclose(left.pose, translation(0.62, 0.25, 0.5), atol=1e-12)
    np.testing.assert_allclose(middle.pose[:3, 3], [0.62, 0, 0.65], atol=1e-12)
    assert bottom.size == (0.3, 0.5, 0.02)
    assert scene.allowed == [("link0", "link1")]


def test_object_pose_is_composed_with_the_primitive_pose(tmp_path):
    # object: at (1, 2, 3), turned 90° about z; primitive: 0.5 along the object's x,
    # turned 90° about x. Rz(90°) Rx(90°) maps x→y, y→z, z→x.
    obj = box_at((0.5, 0, 0), (S, 0, 0, S))
    obj["header"] = {"frame_id": "world"}
    obj["pose"] = {"position": {"x": 1, "y": 2, "z": 3}, "orientation": [0, 0, S, S]}
    obj["operation"] = "b'\\x00'"  # ROS 2's rendering of ADD
    obj["subframe_names"] = ["tip"]  # subframes do not change the geometry
    obj["subframe_poses"] = [{"position": [0, 0, 0.15]}]
    scene = load_planning_scene(write(tmp_path, one_object(obj)))
    expected = np.array(
        [
            [0.0, 0.0, 1.0, 1.0],
            [1.0, 0.0, 0.0, 2.5],
            [0.0, 1.0, 0.0, 3.0],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
    np.testing.assert_allclose(scene.obstacles[0].pose, expected, atol=1e-12)
    assert scene.obstacles[0].name == "b"


def test_frame_id_of_a_link_uses_its_pose_at_the_robot_state(tmp_path, model):
    obj = box_at((0.1, 0, 0), header={"frame_id": "link1"})
    state = {"joint_state": {"name": ["joint1"], "position": [float(np.pi / 2)]}}
    p = write(tmp_path, one_object(obj, robot_state=state))
    scene = load_planning_scene(p, model=model)
    # link1 sits 0.33 above the base and turns with joint1 (here by 90°)
    expected = np.array(
        [
            [0.0, -1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.1],
            [0.0, 0.0, 1.0, 0.33],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
    np.testing.assert_allclose(scene.obstacles[0].pose, expected, atol=1e-12)
    q = model.default_config()
    q[model.spec.columns.index("joint1")] = np.pi / 2
    link1 = Kinematics(model).link_pose(q, "link1")
    np.testing.assert_allclose(scene.obstacles[0].pose, link1 @ translation(0.1), atol=1e-12)
    # the root link, with or without tf's leading slash, is the root frame
    for frame in ("link0", "/link0", "world", "/world", ""):
        obj["header"]["frame_id"] = frame
        scene = load_planning_scene(write(tmp_path, one_object(obj)), model=model)
        np.testing.assert_allclose(scene.obstacles[0].pose, translation(0.1), atol=1e-12)


def test_unresolvable_frames_are_errors(tmp_path, model):
    obj = box_at((0, 0, 0), header={"frame_id": "link11"})
    p = write(tmp_path, one_object(obj))
    where = "world.collision_objects[0].header.frame_id"
    e = scene_error(p, where, "neither the root 'link0', a link", model=model)
    assert "did you mean 'link1'" in e.hint
    obj["header"]["frame_id"] = "link1"
    e = scene_error(write(tmp_path, one_object(obj)), where, "without the robot model")
    assert "model=" in e.hint


def test_cones_meshes_and_primitive_type_names(tmp_path):
    cone = {"type": "Cone", "dimensions": [0.3, 0.1]}
    mesh = {
        "vertices": [{"x": 0, "y": 0, "z": 0}, [1, 0, 0], [0, 1, 0], {"x": 0, "y": 0, "z": 1}],
        "triangles": [{"vertex_indices": [0, 1, 2]}, [0, 1, 3], [0, 2, 3], [1, 2, 3]],
    }
    obj = {
        "id": "thing",
        "primitives": [cone, {"type": "BOX", "dimensions": [1, 2, 3]}],
        "primitive_poses": [{"position": [0, 0, 1]}, None],
        "meshes": [mesh],
        "mesh_poses": [{"position": [0, 0, 2], "orientation": {"w": 1}}],
        "operation": "add",
    }
    scene = load_planning_scene(write(tmp_path, one_object(obj)))
    cone_o, box_o, mesh_o = scene.obstacles
    assert [o.name for o in scene.obstacles] == ["thing/0", "thing/1", "thing/2"]
    assert (cone_o.kind, cone_o.size) == ("cone", (0.1, 0.3))
    assert (box_o.kind, box_o.size) == ("box", (1.0, 2.0, 3.0))
    np.testing.assert_allclose(box_o.pose, np.eye(4))
    assert mesh_o.kind == "mesh"
    np.testing.assert_allclose(mesh_o.vertices[3], [0, 0, 1])
    np.testing.assert_array_equal(mesh_o.faces[0], [0, 1, 2])
    np.testing.assert_allclose(mesh_o.pose, translation(0, 0, 2))
    World(scene.obstacles)  # FCL accepts all three


def test_acm_forms_and_shape(tmp_path):
    data = one_object(box_at((0, 0, 0)))
    data["allowed_collision_matrix"] = {
        "entry_names": ["link0", "b", "hand"],
        "entry_values": [[False, True, 0], {"enabled": [True, False, True]}, [0, 1, 0]],
        "default_entry_names": ["link0"],
        "default_entry_values": [False],
    }
    scene = load_planning_scene(write(tmp_path, data))
    assert scene.allowed == [("link0", "b"), ("b", "hand")]
    acm = data["allowed_collision_matrix"]
    acm["entry_values"] = acm["entry_values"][:2]
    scene_error(write(tmp_path, data), "allowed_collision_matrix.entry_values", "square")
    acm["entry_values"] = [[False, True, False], [True, False], [False, False, False]]
    scene_error(write(tmp_path, data), "allowed_collision_matrix.entry_values[1]", "expected 3")
    acm["entry_values"] = [[False, True, False], [False, False, False], [False, False, False]]
    scene_error(write(tmp_path, data), "allowed_collision_matrix.entry_values[0]", "symmetric")
    acm["entry_values"] = [[False] * 3] * 3
    acm["default_entry_values"] = [True]
    scene_error(
        write(tmp_path, data),
        "allowed_collision_matrix.default_entry_values[0]",
        "'link0' allows collisions with everything",
    )


def test_joint_state_names_are_checked_against_the_model(tmp_path, model):
    data = table_data()
    data["robot_state"]["joint_state"]["name"][0] = "shoulder"
    p = write(tmp_path, data)
    e = scene_error(p, "robot_state.joint_state.name", "no joint", model=model)
    assert "shoulder" in e.message and "joint1" in e.hint
    data["robot_state"]["joint_state"]["position"].pop()
    scene_error(
        write(tmp_path, data), "robot_state.joint_state.position", "9 joint names", model=model
    )


def test_requests_read_goals_and_default_tolerances():
    req = load_motion_plan_request(DATA / "shelf.request.yaml")
    assert (req.group, req.planner_id, req.allowed_planning_time) == ("arm", "RRTConnect", 5.0)
    assert req.start["joint5"] == -2.6 and len(req.start) == 9
    (goal,) = req.goals
    assert goal.values["joint6"] == 2.8
    assert goal.tolerances["joint1"] == (DEFAULT_JOINT_TOLERANCE, DEFAULT_JOINT_TOLERANCE)
    assert goal.tolerances["joint3"] == (0.01, 0.01)
    req = load_motion_plan_request(DATA / "table.request.yaml")
    assert req.planner_id == "RRTConnectkConfigDefault"
    assert req.goals[0].tolerances["joint7"] == (0.001, 0.002)  # (below, above)


# -- refusals --------------------------------------------------------------------------------
def test_yaml_syntax_error_reports_the_line():
    p = DATA / "syntax_error.scene.yaml"
    with pytest.raises(co.SceneError, match="YAML syntax error") as err:
        load_planning_scene(p)
    assert err.value.element.startswith("line 6")


def test_python_tags_are_refused_not_run():
    p = DATA / "python_tag.scene.yaml"
    with pytest.raises(co.SceneError, match=r"python/object/apply:os\.system") as err:
        load_planning_scene(p)
    assert err.value.element == "line 2"
    assert "plain data" in err.value.hint


def test_unknown_top_level_key_suggests_the_known_one():
    e = scene_error(DATA / "unknown_key.scene.yaml", "wrold", "unknown key 'wrold'")
    assert "did you mean 'world'" in e.hint


def test_non_unit_quaternion_is_normalised_with_a_warning(tmp_path):
    p = write(tmp_path, one_object(box_at((0, 0, 0), (0, 0, 2, 2))))
    with pytest.warns(UserWarning, match="norm 2.82843; normalised"):
        scene = load_planning_scene(p)
    rz90 = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(scene.obstacles[0].pose[:3, :3], rz90, atol=1e-12)


def _set(path: str, value, *more):
    """A mutation of a loaded fixture: set values at dotted key paths (``a.b[2].c``)."""

    def apply(data):
        pairs = [(path, value), *zip(more[::2], more[1::2])]
        for p, v in pairs:
            keys = p.replace("[", ".").replace("]", "").split(".")
            node = data
            for k in keys[:-1]:
                node = node[int(k)] if k.isdigit() else node.setdefault(k, {})
            last = keys[-1]
            node[int(last) if last.isdigit() else last] = v

    return apply


OBJ = "world.collision_objects"
BAD_SCENES = {
    "zero quaternion": (
        _set(f"{OBJ}[0].pose.orientation", {"x": 0, "y": 0, "z": 0, "w": 0}),
        f"{OBJ}[0].pose.orientation",
        "zero quaternion",
    ),
    "link padding": (_set("link_padding[1].padding", -0.01), "link_padding[1].padding", ">= 0"),
    "link scale": (_set("link_scale[0].scale", 0.0), "link_scale[0].scale", "> 0"),
    "octomap": (  # octomaps load now (tests/test_pointcloud_scenes.py); a cut stream does not
        _set("world.octomap.octomap.data", [0, 12, 7]),
        "world.octomap.octomap.data",
        "truncated",
    ),
    "attached objects": (
        _set("robot_state.attached_collision_objects", [{"link_name": "hand", "object": {}}]),
        "robot_state.attached_collision_objects[0].object.id",
        "has no id",
    ),
    "multi-DoF joints": (
        _set("robot_state.multi_dof_joint_state.joint_names", ["base"]),
        "robot_state.multi_dof_joint_state.transforms",
        "1 joint names but 0 transforms",
    ),
    "fixed frame transform": (
        _set("fixed_frame_transforms[0].transform.translation", {"x": 0.1, "y": 0, "z": 0}),
        "fixed_frame_transforms[0].child_frame_id",
        "would move 'link0'",
    ),
    "unknown primitive type": (
        _set(f"{OBJ}[0].primitives[0].type", 7),
        f"{OBJ}[0].primitives[0].type",
        "type 7",
    ),
    "prism": (_set(f"{OBJ}[2].primitives[0].type", 5), f"{OBJ}[2].primitives[0].type", "type 5"),
    "operation REMOVE": (
        _set(f"{OBJ}[1].operation", 1),
        f"{OBJ}[1].operation",
        "REMOVE \\(1\\) is not supported",
    ),
    "operation move": (_set(f"{OBJ}[1].operation", "move"), f"{OBJ}[1].operation", "MOVE"),
    "box with 2 dimensions": (
        _set(f"{OBJ}[1].primitives[0].dimensions", [0.1, 0.2]),
        f"{OBJ}[1].primitives[0].dimensions",
        "a box needs 3 dimension\\(s\\), got 2",
    ),
    "cylinder with 3 dimensions": (
        _set(f"{OBJ}[2].primitives[0].dimensions", [0.2, 0.03, 0.1]),
        f"{OBJ}[2].primitives[0].dimensions",
        "a cylinder needs 2",
    ),
    "negative radius": (
        _set(f"{OBJ}[3].primitives[0].dimensions", [-0.05]),
        f"{OBJ}[3].primitives[0].dimensions[0]",
        "must be > 0",
    ),
    "poses missing": (
        _set(f"{OBJ}[0].primitive_poses", []),
        f"{OBJ}[0].primitive_poses",
        "5 primitives but 0 primitive_poses",
    ),
    "planes": (_set(f"{OBJ}[1].planes", [{"coef": [0, 0, 1, 0]}]), f"{OBJ}[1].planes", "planes"),
    "mesh resource": (
        _set(f"{OBJ}[1].meshes", [{"resource": "package://x/m.stl"}], f"{OBJ}[1].mesh_poses", [{}]),
        f"{OBJ}[1].meshes[0].resource",
        "mesh resources",
    ),
    "misspelt object key": (
        _set(f"{OBJ}[1].primitve_poses", []),
        f"{OBJ}[1].primitve_poses",
        "unknown key",
    ),
    "duplicate id": (_set(f"{OBJ}[2].id", "crate"), f"{OBJ}[2].id", "'crate' is used twice"),
    "no shapes": (_set(f"{OBJ}[3]", {"id": "ball"}), f"{OBJ}[3]", "no primitives or meshes"),
}


@pytest.mark.parametrize("case", list(BAD_SCENES))
def test_unsupported_or_malformed_scene_content_is_refused(tmp_path, model, case):
    mutate, element, match = BAD_SCENES[case]
    data = table_data()
    mutate(data)
    scene_error(write(tmp_path, data), element, match, model=model)


def test_cylinder_dimension_hint_says_height_first(tmp_path, model):
    data = table_data()
    data["world"]["collision_objects"][2]["primitives"][0]["dimensions"] = [0.2]
    p = write(tmp_path, data)
    e = scene_error(p, f"{OBJ}[2].primitives[0].dimensions", "cylinder", model=model)
    assert "[height, radius]" in e.hint


def request_data() -> dict:
    return yaml.safe_load((DATA / "table.request.yaml").read_text())


def test_visibility_goals_are_refused(tmp_path):
    data = yaml.safe_load((DATA / "pose_goal.request.yaml").read_text())
    data["goal_constraints"][0]["visibility_constraints"] = [{"target_radius": 0.1}]
    request_error(
        write(tmp_path, data, "case.request.yaml"),
        "goal_constraints[0].visibility_constraints",
        "visibility constraints are not supported",
    )


BAD_REQUESTS = {
    "orientation goal without an orientation": (
        _set("goal_constraints[0].orientation_constraints", [{"link_name": "hand"}]),
        "goal_constraints[0].orientation_constraints[0]",
        "'orientation' is missing",
    ),
    "path constraints": (
        _set("path_constraints.joint_constraints", [{"joint_name": "joint1", "position": 0}]),
        "path_constraints.joint_constraints",
        "joint and visibility path constraints are not supported",
    ),
    "trajectory constraints": (
        _set("trajectory_constraints.constraints", [{"joint_constraints": []}]),
        "trajectory_constraints",
        "trajectory constraints are not supported",
    ),
    "no goal": (_set("goal_constraints", []), "goal_constraints", "no goal"),
    "goal without joints": (
        _set("goal_constraints[0].joint_constraints", []),
        "goal_constraints[0].joint_constraints",
        "no joint constraints",
    ),
    "negative tolerance": (
        _set("goal_constraints[0].joint_constraints[2].tolerance_above", -0.1),
        "goal_constraints[0].joint_constraints[2].tolerance_above",
        ">= 0",
    ),
    "attached objects at the start": (
        _set("start_state.attached_collision_objects", [{"link_name": "hand", "touch": 1}]),
        "start_state.attached_collision_objects[0].touch",
        "unknown key",
    ),
    "misspelt key": (_set("planer_id", "RRT"), "planer_id", "unknown key"),
}


@pytest.mark.parametrize("case", list(BAD_REQUESTS))
def test_unsupported_or_malformed_requests_are_refused(tmp_path, case):
    mutate, element, match = BAD_REQUESTS[case]
    data = request_data()
    mutate(data)
    request_error(write(tmp_path, data, "case.request.yaml"), element, match)


# -- planning the fixtures -----------------------------------------------------------------
def config_from_joints(chk, values: dict, srdf, group: str) -> np.ndarray:
    """Group coordinates from named values; unnamed joints from the SRDF 'ready' state."""
    ready = srdf.state(group, "ready")
    return np.array([values.get(c, ready.get(c, 0.0)) for c in chk.spec.columns])


@pytest.mark.parametrize("name", ["table", "shelf"])
def test_fixture_problems_need_planning_and_are_solved(name, model, srdf):
    scene = load_planning_scene(DATA / f"{name}.scene.yaml", model=model)
    req = load_motion_plan_request(DATA / f"{name}.request.yaml")
    joints = srdf.group_joints(req.group, model)
    fixed = {j: v for j, v in req.start.items() if j not in joints}
    chk = RobotChecker(
        model, World(scene.obstacles), joints=joints, fixed=fixed, srdf=srdf, acm=scene.allowed
    )
    start = config_from_joints(chk, req.start, srdf, req.group)
    goal = config_from_joints(chk, req.goals[0].values, srdf, req.group)
    assert chk.is_valid(start), chk.explain(start)
    assert chk.is_valid(goal), chk.explain(goal)
    assert not chk.check_motion(start, goal)  # the straight line collides
    res = co.plan(chk, start, goal, seed=1, time=5.0)
    assert res.solved
    assert chk.is_valid_batch(res.path).all()
    for c, v in zip(chk.spec.columns, res.path[-1]):
        below, above = req.goals[0].tolerances[c]
        assert req.goals[0].values[c] - below <= v <= req.goals[0].values[c] + above


def test_request_naming_joints_the_robot_lacks(tmp_path):
    """The loader refuses a request whose start or goal names a joint the URDF lacks."""
    import yaml

    from cspace_ompl.errors import SceneError
    from cspace_ompl.scene import load_moveit_problem

    moveit = Path(__file__).parent / "data" / "moveit"
    robots = Path(__file__).resolve().parents[1] / "robots"
    req = yaml.safe_load((moveit / "table.request.yaml").read_text())
    req["start_state"]["joint_state"]["name"][0] = "elbow_of_another_robot"
    bad = tmp_path / "bad.request.yaml"
    bad.write_text(yaml.safe_dump(req))
    with pytest.raises(SceneError, match="elbow_of_another_robot") as err:
        load_moveit_problem(
            moveit / "table.scene.yaml", bad, urdf=robots / "arm7.urdf", srdf=robots / "arm7.srdf"
        )
    assert err.value.file == str(bad)
    req = yaml.safe_load((moveit / "table.request.yaml").read_text())
    req["goal_constraints"][0]["joint_constraints"][0]["joint_name"] = "ghost"
    bad.write_text(yaml.safe_dump(req))
    with pytest.raises(SceneError, match="ghost"):
        load_moveit_problem(
            moveit / "table.scene.yaml", bad, urdf=robots / "arm7.urdf", srdf=robots / "arm7.srdf"
        )
