"""MoveIt requests with position/orientation goal constraints, checked with yourdfpy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
import yourdfpy

import cspace_ompl as co
from cspace_ompl.scene import ModelCache, validate_path
from cspace_ompl.scene._moveit_goals import _region_violation
from cspace_ompl.scene._moveit_problem import load_moveit_problem
from cspace_ompl.topology import matrix_from_quaternion

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "moveit"
URDF, SRDF = ROOT / "robots" / "arm7.urdf", ROOT / "robots" / "arm7.srdf"
CACHE = ModelCache()


@pytest.fixture(scope="module")
def ref():
    return yourdfpy.URDF.load(str(URDF), load_meshes=False)


def _plan(name: str, seed: int = 1, time: float = 3.0):
    scene = load_moveit_problem(
        DATA / "table.scene.yaml", DATA / f"{name}.request.yaml", urdf=URDF, srdf=SRDF, cache=CACHE
    )
    res = scene.plan(0, seed=seed, time=time)
    assert res.solved, res.status
    assert validate_path(scene.checker, res.path).valid
    q = dict(zip(res.columns, res.path[-1]))
    return scene, res, q


def _rotvec(r: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(r).as_rotvec()


def test_world_frame_pose_goal_moveit2_mapping_vectors(ref):
    _, res, q = _plan("pose_goal_moveit2")
    ref.update_cfg(q | {"finger_joint1": 0.0})
    hand = ref.get_transform("hand", "link0")
    assert np.all(np.abs(hand[:3, 3] - [0.49964, -0.21988, 0.50965]) <= 0.001)  # the 2 mm box
    r_t = matrix_from_quaternion(np.array([0.82867, -0.55974, -0.00018, 0.00005]))
    assert np.all(np.abs(_rotvec(r_t.T @ hand[:3, :3])) <= 0.01)
    assert res.extra["pose_error"]["position"] <= 0.0018


def test_link_frame_offset_joint_range_and_list_vectors(ref):
    _, _res, q = _plan("pose_goal_link_frame")
    ref.update_cfg(q | {"finger_joint1": 0.0})
    link1 = ref.get_transform("link1", "link0")
    hand = ref.get_transform("hand", "link0")
    rel = np.linalg.inv(link1) @ hand
    tip = rel @ np.array([0.0, 0.0, 0.1, 1.0])
    assert np.linalg.norm(tip[:3] - [0.53297, -0.11783, 0.07965]) <= 0.002
    r_t = matrix_from_quaternion(np.array([0.87969, -0.47554, -0.00018, 0.00007]))
    d = r_t.T @ rel[:3, :3]
    # MoveIt 1 style (no parameterization): XYZ Euler angles of D, each within 0.01
    b = np.arcsin(np.clip(d[0, 2], -1, 1))
    a, c = np.arctan2(-d[1, 2], d[2, 2]), np.arctan2(-d[0, 1], d[0, 0])
    assert max(abs(a), abs(b), abs(c)) <= 0.01
    assert 0.7 <= q["joint7"] <= 0.9


def test_alternative_goals_any_one_satisfies():
    _, res, _q = _plan("pose_goal_alternatives")
    goal = [-0.197, -0.063, -0.212, -1.955, -0.014, 1.893, 0.784]
    np.testing.assert_allclose(res.path[-1], goal, atol=1e-3)


def test_moveit_pose_goal_on_the_cli(capsys):
    from cspace_ompl.cli import main

    pair = f"{DATA / 'table.scene.yaml'}:{DATA / 'pose_goal_moveit2.request.yaml'}"
    rc = main(["plan", pair, "--urdf", str(URDF), "--srdf", str(SRDF), "--json", "--seed", "2"])
    import json

    row = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert rc == 0 and row["solved"] and len(row["goal_state"]) == 7
    assert row["pose_error"]["orientation"] <= 0.01
    # the "done when": the mesh arm, with a package root
    robots = ROOT / "robots"
    mesh = ["--urdf", str(robots / "arm7_mesh.urdf"), "--srdf", str(robots / "arm7_mesh.srdf"),
            "--package-root", str(robots)]  # fmt: skip
    rc = main(["plan", pair, *mesh, "--json", "--seed", "2"])
    row = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert rc == 0 and row["solved"] and row["pose_error"]["position"] <= 0.0018


def test_region_membership_per_primitive():
    pose = np.eye(4)
    pose[:3, 3] = [1.0, 0.0, 0.0]
    box = [("box", (0.2, 0.4, 0.6), pose)]
    assert _region_violation(box, np.array([1.09, 0.19, 0.29])) == 0.0
    assert abs(_region_violation(box, np.array([1.2, 0.0, 0.0])) - 0.1) < 1e-12
    cyl = [("cylinder", (0.2, 0.05), pose)]  # [height, radius] along z
    assert _region_violation(cyl, np.array([1.0, 0.04, 0.09])) == 0.0
    assert abs(_region_violation(cyl, np.array([1.0, 0.0, 0.2])) - 0.1) < 1e-12
    two = [("sphere", (0.1,), np.eye(4)), *box]  # a union
    assert _region_violation(two, np.array([0.05, 0.0, 0.0])) == 0.0


def test_bad_pose_constraints_name_their_key(tmp_path):
    from cspace_ompl.scene._moveit import load_motion_plan_request

    base = yaml.safe_load((DATA / "pose_goal_moveit2.request.yaml").read_text())
    cases = [
        (("position_constraints", 0, "constraint_region", "primitives", 0, "type"), 5,
         "position_constraints[0].constraint_region.primitives[0].type", "not supported"),
        (("orientation_constraints", 0, "parameterization"), 7,
         "orientation_constraints[0].parameterization", "unknown parameterization"),
        (("position_constraints", 0, "constraint_region", "primitive_poses"), [],
         "position_constraints[0].constraint_region.primitive_poses", "1 primitives but 0"),
    ]  # fmt: skip
    for keys, value, element, match in cases:
        data = yaml.safe_load(yaml.safe_dump(base))
        d = data["goal_constraints"][0]
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value
        f = tmp_path / "bad.request.yaml"
        f.write_text(yaml.safe_dump(data))
        with pytest.raises(co.SceneError, match=match) as err:
            load_motion_plan_request(f)
        assert err.value.element == f"goal_constraints[0].{element}"
    # an unknown link is found once the robot is known
    data = yaml.safe_load(yaml.safe_dump(base))
    data["goal_constraints"][0]["position_constraints"][0]["link_name"] = "hnad"
    f = tmp_path / "bad.request.yaml"
    f.write_text(yaml.safe_dump(data))
    with pytest.raises(co.SceneError, match="'hnad' is not a link") as err:
        load_moveit_problem(DATA / "table.scene.yaml", f, urdf=URDF, srdf=SRDF, cache=CACHE)
    assert err.value.element == "goal_constraints[0].position_constraints[0].link_name"


def test_moveit_path_constraints_hold_at_every_dense_state(ref):
    _scene, res, q = _plan("level_path", time=6.0)
    assert res.extra["constraint_error"] < 1e-3
    dense = res.densify(0.005)  # straight joint-space segments between the dense states
    tilts, heights = [], []
    for x in dense:
        ref.update_cfg(dict(zip(res.columns, x)) | {"finger_joint1": 0.0})
        hand = ref.get_transform("hand", "link0")
        tilts.append(np.arccos(np.clip(-hand[2, 2], -1, 1)))
        heights.append(hand[2, 3])
    assert max(tilts) <= 0.05 and np.max(np.abs(np.array(heights) - 0.51)) <= 0.005
    ref.update_cfg(q | {"finger_joint1": 0.0})
    hand = ref.get_transform("hand", "link0")
    assert np.linalg.norm(hand[:3, 3] - [0.35, 0.3, 0.51]) <= 0.002
    assert res.extra["pose_error"]["position"] <= 0.002


# -- goal frames: fixed frames, world subframes, attached subframes -------------------
def _t(p, q) -> np.ndarray:
    m = np.eye(4)
    q = np.asarray(q, dtype=float)
    m[:3, :3] = matrix_from_quaternion(q / np.linalg.norm(q))
    m[:3, 3] = p
    return m


# the numbers of tests/data/moveit/frames.scene.yaml and frames_attached.request.yaml
_GOAL_FRAME = _t([0.3, -0.1, 0.2], [0.0, 0.0, 0.2588190451, 0.9659258263])  # in link0
_TRAY = _GOAL_FRAME @ _t([-0.9, -0.5, 0.05], [0, 0, 0, 1])
_SLOT = _TRAY @ _t([0.1, 0.2, 0.3], [0.7071067812, 0, 0, 0.7071067812])
_PROBE = _t([0, 0, 0.1], [0, 0, 0, 1])  # in link1
_MARK = _PROBE @ _t([0.2, 0.0, 0.05], [0.0, 0.3826834324, 0.0, 0.9238795325])


def _frame_goal(kind: str):
    data = yaml.safe_load((DATA / f"frames_{kind}.request.yaml").read_text())
    g = data["goal_constraints"][0]
    p = g["position_constraints"][0]["constraint_region"]["primitive_poses"][0]["position"]
    return np.array(p), g["orientation_constraints"][0]["orientation"]


@pytest.mark.parametrize("kind", ["fixed", "world", "attached"])
def test_goal_frames_fixed_world_subframe_and_attached_subframe(ref, kind):
    scene = load_moveit_problem(DATA / "frames.scene.yaml", DATA / f"frames_{kind}.request.yaml",
                                urdf=URDF, srdf=SRDF, cache=CACHE)  # fmt: skip
    res = scene.plan(0, seed=1, time=3.0)
    assert res.solved, res.status
    assert validate_path(scene.checker, res.path).valid
    p_goal, q_goal = _frame_goal(kind)
    r_t = _t([0, 0, 0], q_goal)[:3, :3]

    def rel_at(q_frame, q_hand):
        ref.update_cfg(dict(zip(res.columns, q_frame)) | {"finger_joint1": 0.0})
        frame = {"fixed": _GOAL_FRAME, "world": _SLOT}.get(kind)
        if frame is None:  # attached to link1: the frame at the configuration q_frame
            frame = ref.get_transform("link1", "link0") @ _MARK
        ref.update_cfg(dict(zip(res.columns, q_hand)) | {"finger_joint1": 0.0})
        return np.linalg.inv(frame) @ ref.get_transform("hand", "link0")

    rel = rel_at(res.path[-1], res.path[-1])
    assert np.linalg.norm(rel[:3, 3] - p_goal) <= 0.002  # the 2 mm sphere
    assert np.all(np.abs(_rotvec(r_t.T @ rel[:3, :3])) <= 0.01)
    if kind == "attached":  # frozen at the start, the frame would put the hand elsewhere
        frozen = rel_at(res.path[0], res.path[-1])
        assert np.linalg.norm(frozen[:3, 3] - p_goal) > 0.05


def test_goal_frame_of_an_attached_object_id_is_its_pose(ref, tmp_path):
    # "probe" is also the name of the object's link (at link1's origin); the frame
    # MoveIt means is the object's pose, 0.1 m up link1's z axis.
    from cspace_ompl.topology import quaternion_from_matrix

    p, q = _frame_goal("fixed")
    hand = _GOAL_FRAME @ _t(p, q)
    q_goal = [-0.197, -0.063, -0.212, -1.955, -0.014, 1.893, 0.784]
    ref.update_cfg({f"joint{i + 1}": v for i, v in enumerate(q_goal)} | {"finger_joint1": 0.0})
    rel = np.linalg.inv(ref.get_transform("link1", "link0") @ _PROBE) @ hand
    data = yaml.safe_load((DATA / "frames_attached.request.yaml").read_text())
    goal = data["goal_constraints"][0]
    goal["position_constraints"][0]["header"]["frame_id"] = "probe"
    region = goal["position_constraints"][0]["constraint_region"]["primitive_poses"][0]
    region["position"] = [float(x) for x in rel[:3, 3]]
    goal["orientation_constraints"][0]["header"]["frame_id"] = "probe"
    goal["orientation_constraints"][0]["orientation"] = [
        float(x) for x in quaternion_from_matrix(rel[:3, :3])
    ]
    f = tmp_path / "probe.request.yaml"
    f.write_text(yaml.safe_dump(data))
    scene = load_moveit_problem(DATA / "frames.scene.yaml", f, urdf=URDF, srdf=SRDF, cache=CACHE)
    res = scene.plan(0, seed=1, time=3.0)
    assert res.solved and validate_path(scene.checker, res.path).valid
    ref.update_cfg(dict(zip(res.columns, res.path[-1])) | {"finger_joint1": 0.0})
    got = np.linalg.inv(ref.get_transform("link1", "link0") @ _PROBE) @ ref.get_transform(
        "hand", "link0"
    )
    assert np.linalg.norm(got[:3, 3] - rel[:3, 3]) <= 0.002
    assert np.all(np.abs(_rotvec(rel[:3, :3].T @ got[:3, :3])) <= 0.01)


def test_unknown_goal_frame_names_its_key(tmp_path):
    data = yaml.safe_load((DATA / "frames_fixed.request.yaml").read_text())
    data["goal_constraints"][0]["orientation_constraints"][0]["header"]["frame_id"] = "tray/nope"
    f = tmp_path / "bad.request.yaml"
    f.write_text(yaml.safe_dump(data))
    with pytest.raises(co.SceneError) as err:
        load_moveit_problem(DATA / "frames.scene.yaml", f, urdf=URDF, srdf=SRDF, cache=CACHE)
    msg = str(err.value)
    assert "orientation_constraints[0].header.frame_id" in msg and "tray/slot" in msg


@pytest.mark.parametrize(
    ("key", "value", "element", "fix"),
    [
        ("path_constraints", {"joint_constraints": [{"joint_name": "joint1", "position": 0}]},
         "path_constraints.joint_constraints", "narrowing its limits"),
        ("path_constraints", {"visibility_constraints": [{"target_radius": 0.1}]},
         "path_constraints.visibility_constraints", "one position and/or one orientation"),
        ("trajectory_constraints", {"constraints": [{"joint_constraints": []}]},
         "trajectory_constraints", "remove trajectory_constraints: plan to the goal"),
    ],
)  # fmt: skip
def test_unsupported_request_parts_say_what_and_what_to_do(tmp_path, key, value, element, fix):
    from cspace_ompl.scene._moveit import load_motion_plan_request

    data = yaml.safe_load((DATA / "pose_goal_moveit2.request.yaml").read_text())
    data[key] = value
    f = tmp_path / "bad.request.yaml"
    f.write_text(yaml.safe_dump(data))
    with pytest.raises(co.SceneError) as err:
        load_motion_plan_request(f)
    msg = str(err.value)
    assert element in msg and "are not supported" in msg and fix in msg
    assert "pose goals exist" not in msg
