"""MoveIt problems in the style of the public benchmark data, planned unmodified.

tests/data/mbm/ (written by its generate.py) carries what those files carry: an
SRDF virtual joint (floating, world → link0) outside the planning group, a
``multi_dof_joint_state`` for it in every scene and request, finger joints that
are ``fixed`` in the URDF (one with a ``<mimic>`` tag) but held at 0.065 m in
the states, and an attached box in the hand. Every problem must plan from the
command line exactly as given, and every path must pass ``validate``.
"""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

import cspace_ompl as co
from cspace_ompl.robot import Kinematics
from cspace_ompl.scene import load_moveit_problem

ROOT = Path(__file__).resolve().parents[1]
MBM = ROOT / "tests" / "data" / "mbm"
URDF = MBM / "arm7_fixed_fingers.urdf"
SRDF = MBM / "arm7_fixed_fingers.srdf"
PROBLEMS = ["table_objects_1", "bookshelf_small_1", "box_1", "under_table_2"]


def cli(*args, check_rc=True):
    proc = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert "internal error" not in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    return proc


def pair(name: str) -> str:
    return f"{MBM / name}.scene.yaml:{MBM / name}.request.yaml"


def test_benchmark_style_problems_plan_unmodified_and_validate(tmp_path):
    args = ["--urdf", URDF, "--srdf", SRDF, "--package-root", ROOT / "robots"]
    proc = cli("plan", *[pair(p) for p in PROBLEMS], *args, "--json", "--time", "5")
    assert proc.returncode == 0, proc.stderr
    rows = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [r["query"] for r in rows] == PROBLEMS
    assert all(r["solved"] for r in rows), [r.get("error") for r in rows]
    # one warning line per quirk: the fixed mimic joint and the ignored finger values
    assert "a fixed joint cannot mimic" in proc.stderr
    assert "finger_joint1, finger_joint2, fixed in" in proc.stderr
    for row in rows:
        assert row["joint_names"] == [f"joint{i}" for i in range(1, 8)]  # not the virtual joint
        path = tmp_path / f"{row['query']}.json"
        path.write_text(json.dumps(row))
        v = cli("validate", pair(row["query"]), "--path", path, *args, "--json")
        report = json.loads(v.stdout)
        assert v.returncode == 0 and report["valid"], report


@pytest.fixture(scope="module")
def table():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", co.QuirkWarning)
        return load_moveit_problem(
            MBM / "table_objects_1.scene.yaml",
            MBM / "table_objects_1.request.yaml",
            urdf=URDF,
            srdf=SRDF,
            package_roots=[ROOT / "robots"],
        )


def test_the_virtual_joint_is_the_root_and_held(table):
    model = table.model
    vj = model.joints[0]
    assert (vj.name, vj.type, vj.parent, vj.child) == (
        "virtual_joint",
        "floating",
        "world",
        "link0",
    )
    assert "virtual_joint" not in table.checker.group.joints
    assert model.topology == "SE(3) × I⁷"  # the fingers are fixed in this URDF
    held = table.checker.group.base[:7]
    np.testing.assert_allclose(held, [0, 0, 0, 0, 0, 0, 1])  # the identity transform


def test_a_shifted_virtual_joint_moves_the_robot_not_the_world(tmp_path):
    for suffix in ("scene", "request"):
        data = yaml.safe_load((MBM / f"box_1.{suffix}.yaml").read_text())
        state = data["robot_state" if suffix == "scene" else "start_state"]
        state["multi_dof_joint_state"]["transforms"][0]["translation"]["x"] = 0.25
        (tmp_path / f"box_1.{suffix}.yaml").write_text(yaml.safe_dump(data))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", co.QuirkWarning)
        shifted = load_moveit_problem(
            tmp_path / "box_1.scene.yaml",
            tmp_path / "box_1.request.yaml",
            urdf=URDF,
            srdf=SRDF,
            package_roots=[ROOT / "robots"],
        )
    chk = shifted.checker
    kin = Kinematics(shifted.model)
    q = chk.group.full_from_group(shifted.queries[0].start)
    link0 = kin.link_poses(q)[kin.link_index["link0"]]
    np.testing.assert_allclose(link0[:3, 3], [0.25, 0, 0], atol=1e-12)
    # the obstacles stay where the scene put them, in the world frame
    original = yaml.safe_load((MBM / "box_1.scene.yaml").read_text())
    pose = original["world"]["collision_objects"][0]["primitive_poses"][0]["position"]
    np.testing.assert_allclose(chk.world.obstacles[0].pose[:3, 3], pose, atol=1e-12)


def test_the_attached_box_moves_with_the_hand_and_is_checked(table, tmp_path):
    chk = table.checker
    assert "held_box" in chk.model.links and chk.model.attached["held_box"].link == "hand"
    kin = Kinematics(chk.model)
    q = chk.group.full_from_group(table.queries[0].start)
    poses = kin.link_poses(q)
    hand, link = poses[kin.link_index["hand"]], poses[kin.link_index["held_box"]]
    np.testing.assert_allclose(link, hand, atol=1e-12)  # fixed to the hand
    shape = chk.model.links["held_box"].collisions[0]
    np.testing.assert_allclose(shape.origin[:3, 3], [0, 0, 0.1], atol=1e-12)  # 10 cm ahead
    assert shape.kind == "box" and shape.size == (0.04, 0.05, 0.06)
    # touch links are exempt, the rest of the arm is not
    pairs = {frozenset(p) for p in chk.self_pairs}
    assert frozenset(("held_box", "finger_left")) not in pairs
    assert frozenset(("held_box", "link5")) in pairs
    # a box too big to carry collides at the start, and the error names it
    data = yaml.safe_load((MBM / "table_objects_1.request.yaml").read_text())
    obj = data["start_state"]["attached_collision_objects"][0]["object"]
    obj["primitives"][0]["dimensions"] = [1.5, 1.5, 0.06]
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(data))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", co.QuirkWarning)
        big = load_moveit_problem(
            MBM / "table_objects_1.scene.yaml",
            tmp_path / "r.yaml",
            urdf=URDF,
            srdf=SRDF,
            package_roots=[ROOT / "robots"],
        )
    start = big.queries[0].start
    assert not big.checker.is_valid(start) and "held_box" in big.checker.explain(start)


def test_held_finger_joints_out_of_limits_are_clamped_with_a_warning():
    """With the prismatic-finger model, 0.065 m is 0.025 beyond the 0.04 limit: clamped."""
    with pytest.warns(co.QuirkWarning, match=r"finger_joint1' at 0.065 .*clamped to 0.04"):
        scene = load_moveit_problem(
            MBM / "table_objects_1.scene.yaml",
            MBM / "table_objects_1.request.yaml",
            urdf=ROOT / "robots" / "arm7_mesh.urdf",
            srdf=SRDF,
            package_roots=[ROOT / "robots"],
        )
    g = scene.checker.group
    full = scene.model.spec
    finger = full.slices[[c.name for c in full.components].index("finger_joint1")]
    assert g.base[finger][0] == pytest.approx(0.04)
    res = co.plan(scene.checker, scene.queries[0].start, scene.queries[0].goal, seed=1, time=5)
    assert res.solved
    assert scene.checker.is_valid_batch(scene.spec.densify(res.path, 0.005)).all()


def test_held_joints_far_outside_their_limits_are_errors(tmp_path):
    data = yaml.safe_load((MBM / "box_1.request.yaml").read_text())
    data["start_state"]["joint_state"]["position"][-2:] = [0.2, 0.2]
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(co.CspaceError, match="out of bounds"):
        load_moveit_problem(
            MBM / "box_1.scene.yaml",
            tmp_path / "r.yaml",
            urdf=ROOT / "robots" / "arm7_mesh.urdf",
            srdf=SRDF,
            package_roots=[ROOT / "robots"],
        )


def test_a_fixed_virtual_joint_ignores_its_state(tmp_path):
    srdf = tmp_path / "fixed.srdf"
    srdf.write_text(SRDF.read_text().replace('type="floating"', 'type="fixed"'))
    data = yaml.safe_load((MBM / "box_1.request.yaml").read_text())
    data["start_state"]["multi_dof_joint_state"]["transforms"][0]["translation"]["x"] = 0.5
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(data))
    with pytest.warns(co.QuirkWarning, match="'virtual_joint' is fixed.*ignored"):
        scene = load_moveit_problem(
            MBM / "box_1.scene.yaml",
            tmp_path / "r.yaml",
            urdf=URDF,
            srdf=srdf,
            package_roots=[ROOT / "robots"],
        )
    assert scene.model.topology == "I⁷" and scene.model.joints[0].type == "fixed"


def test_fixed_frames_and_subframes_place_objects(tmp_path):
    data = yaml.safe_load((MBM / "box_1.scene.yaml").read_text())
    data["fixed_frame_transforms"] = [
        {
            "header": {"frame_id": "world"},
            "child_frame_id": "table_frame",
            "transform": {
                "translation": {"x": 0.1, "y": 0.2, "z": 0.0},
                "rotation": {"x": 0, "y": 0, "z": 0.7071068, "w": 0.7071068},
            },
        }
    ]
    first = data["world"]["collision_objects"][0]
    first["header"] = {"frame_id": "table_frame"}
    first["subframe_names"] = ["corner"]
    first["subframe_poses"] = [{"position": [0.0, 0.0, 0.5], "orientation": [0, 0, 0, 1]}]
    second = data["world"]["collision_objects"][1]
    second["header"] = {"frame_id": f"{first['id']}/corner"}
    second["pose"] = {"position": [0, 0, 0], "orientation": [0, 0, 0, 1]}
    second["primitive_poses"] = [{"position": [0, 0, 0], "orientation": [0, 0, 0, 1]}]
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", co.QuirkWarning)
        scene = load_moveit_problem(
            tmp_path / "s.yaml",
            MBM / "box_1.request.yaml",
            urdf=URDF,
            srdf=SRDF,
            package_roots=[ROOT / "robots"],
        )
    p = first["primitive_poses"][0]["position"]
    px, py = (p["x"], p["y"]) if isinstance(p, dict) else p[:2]
    pz = p["z"] if isinstance(p, dict) else p[2]
    obs = {o.name: o for o in scene.checker.world.obstacles}
    # rotated 90° about z, then shifted by (0.1, 0.2)
    np.testing.assert_allclose(obs[first["id"]].pose[:3, 3], [0.1 - py, 0.2 + px, pz], atol=1e-6)
    np.testing.assert_allclose(obs[second["id"]].pose[:3, 3], [0.1, 0.2, 0.5], atol=1e-6)


def test_held_joints_beyond_limits_plan_unmodified_from_the_command_line(tmp_path):
    """The prismatic-finger model: 0.065 m fingers are clamped (one warning), and plan."""
    args = [
        "--urdf",
        ROOT / "robots" / "arm7_mesh.urdf",
        "--srdf",
        SRDF,
        "--package-root",
        ROOT / "robots",
    ]
    proc = cli("plan", pair("table_objects_1"), *args, "--json", "--time", "5")
    assert proc.returncode == 0, proc.stderr
    assert "finger_joint1' at 0.065" in proc.stderr and "clamped to 0.04" in proc.stderr
    row = json.loads(proc.stdout.splitlines()[0])
    assert row["solved"]
    path = tmp_path / "row.json"
    path.write_text(json.dumps(row))
    v = cli("validate", pair("table_objects_1"), "--path", path, *args, "--json")
    assert v.returncode == 0 and json.loads(v.stdout)["valid"]


def test_link_padding_and_scale(tmp_path):
    data = yaml.safe_load((MBM / "box_1.scene.yaml").read_text())
    links = ["link3", "link4", "link5", "link6", "link7", "hand"]
    data["link_padding"] = [{"link_name": n, "padding": 0.02} for n in links]
    data["link_scale"] = [{"link_name": "link0", "scale": 1.5}]
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))

    def load(scene_file):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", co.QuirkWarning)
            return load_moveit_problem(
                scene_file,
                MBM / "box_1.request.yaml",
                urdf=URDF,
                srdf=SRDF,
                package_roots=[ROOT / "robots"],
            )

    plain, padded = load(MBM / "box_1.scene.yaml"), load(tmp_path / "s.yaml")
    q = plain.queries[0].start
    drop = plain.checker.clearance(q) - padded.checker.clearance(q)
    # the nearest link grew by at least about its padding (mesh padding moves vertices along
    # their normals, which overshoots at corners: a superset, as the README says)
    assert 0.015 <= drop <= 0.05, drop
    hand = padded.model.links["hand"].collisions[0]
    assert hand.padding == pytest.approx(0.02)
    base0, scaled = (
        plain.model.links["link0"].collisions[0],
        padded.model.links["link0"].collisions[0],
    )
    assert scaled.kind == base0.kind
    if base0.kind == "mesh":
        assert scaled.size == tuple(1.5 * s for s in base0.size)
