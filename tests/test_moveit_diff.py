"""MoveIt PlanningScene diffs: ADD, REMOVE, APPEND, MOVE, attach and detach, and the CLI flag."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from cspace_ompl.cli import main
from cspace_ompl.collision import RobotChecker, World
from cspace_ompl.errors import SceneError
from cspace_ompl.robot import Kinematics
from cspace_ompl.scene import apply_planning_scene, load_moveit_problem

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "moveit"
PAIR = (DATA / "table.scene.yaml", DATA / "table.request.yaml")


def _load():
    return load_moveit_problem(
        *PAIR, urdf=ROOT / "robots" / "arm7.urdf", srdf=ROOT / "robots" / "arm7.srdf"
    )


def _pose(x, y, z):
    return {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}


def _box(oid, xyz, dims=(0.1, 0.1, 0.1), op="ADD", frame="link0"):
    return {
        "header": {"frame_id": frame},
        "id": oid,
        "pose": _pose(*xyz),
        "primitives": [{"type": 1, "dimensions": list(dims)}],
        "primitive_poses": [_pose(0, 0, 0)],
        "operation": op,
    }


def _diff(*objects, attached=()):
    msg = {"is_diff": True, "world": {"collision_objects": list(objects)}}
    if attached:
        msg["robot_state"] = {"is_diff": True, "attached_collision_objects": list(attached)}
    return msg


def _hand(scene, q):
    kin = Kinematics(scene.model)
    return kin.link_poses(scene.checker._full(q[None]))[0, kin.link_index["hand"]]


def test_add_replace_move_append_remove():
    scene = _load()
    world = scene.checker.world
    q0 = scene.queries[0].start
    assert scene.checker.is_valid(q0)
    hand = _hand(scene, q0)[:3, 3]
    rep = apply_planning_scene(scene, _diff(_box("wall", hand)))
    assert rep.added == ["wall"] and "wall" in world and not scene.checker.is_valid(q0)
    # an ADD of an existing id replaces it: one obstacle, the new size, elsewhere
    apply_planning_scene(scene, _diff(_box("wall", (0.0, 0.9, 0.5), (0.05, 0.05, 0.05))))
    assert [n for n in world.names if n.startswith("wall")] == ["wall"]
    assert world.obstacle("wall").size == (0.05, 0.05, 0.05)
    assert scene.checker.is_valid(q0)
    # MOVE by names and numbers; the five-shape table moves rigidly
    before = {n: world.obstacle(n).pose for n in world.names if n.startswith("table/")}
    crate = world.obstacle("crate").pose
    move = {"id": "table", "header": {"frame_id": "link0"}, "pose": _pose(0.55, 0.2, 0.0),
            "operation": 3}  # fmt: skip
    rep = apply_planning_scene(scene, _diff(move, {**_box("crate", (0.5, -0.1, 0.3)),
                                                   "operation": "move"}))  # fmt: skip
    assert rep.moved == ["table", "crate"]
    for n, T in before.items():
        np.testing.assert_allclose(world.obstacle(n).pose[:3, 3], T[:3, 3] + [0, 0.2, 0])
    # the crate's shape sat 8 cm above its object pose; it still does
    np.testing.assert_allclose(world.obstacle("crate").pose[:3, 3], crate[:3, 3] + [0, -0.1, 0])
    # APPEND to the bottle: a second shape, bottle/1
    rep = apply_planning_scene(scene, _diff(_box("bottle", (0.62, -0.08, 0.6), op="APPEND")))
    assert rep.appended == ["bottle"] and "bottle" in world and "bottle/1" in world
    assert scene.objects["bottle"] == ["bottle", "bottle/1"]
    # REMOVE: every obstacle of the id
    rep = apply_planning_scene(scene, _diff({"id": "table", "operation": 1},
                                            {"id": "bottle", "operation": "REMOVE"}))  # fmt: skip
    assert rep.removed == ["table", "bottle"]
    assert not any(n.startswith(("table", "bottle")) for n in world.names)
    # the fast path after all this agrees with a checker built from scratch
    acm = [tuple(p) for p in scene.checker.allowed]
    ref = RobotChecker(scene.model, World(list(world.obstacles)), srdf=ROOT / "robots" /
                       "arm7.srdf", acm=acm, joints=scene.checker.group, mode="fcl")  # fmt: skip
    rng = np.random.default_rng(0)
    lo, hi = scene.spec.coordinate_bounds()
    Q = rng.uniform(lo, hi, size=(200, scene.spec.n_coords))
    np.testing.assert_array_equal(scene.checker.is_valid_batch(Q), ref.is_valid_batch(Q))


def test_attach_and_detach_through_attached_collision_objects(tmp_path):
    scene = _load()
    world, chk = scene.checker.world, scene.checker
    q0 = scene.queries[0].start
    T_hand = _hand(scene, q0)
    tool = _box("tool", (0.0, 0.0, 0.12), (0.03, 0.03, 0.12), frame="hand")
    rep = apply_planning_scene(scene, _diff(attached=[
        {"link_name": "hand", "object": tool, "touch_links": ["finger_left", "finger_right"]},
    ]))  # fmt: skip
    assert rep.attached == ["tool"] and "tool" in chk.attached and "tool" not in world
    link, in_link, touch = chk.attached["tool"]
    assert link == "hand" and touch == ("finger_left", "finger_right")
    np.testing.assert_allclose(in_link[:3, 3], [0.0, 0.0, 0.12], atol=1e-12)
    # an object with no shapes: the world's crate, attached where it is
    crate = world.obstacle("crate").pose
    rep = apply_planning_scene(scene, _diff(attached=[
        {"link_name": "hand", "object": {"id": "crate", "operation": 0}},
    ]))  # fmt: skip
    assert "crate" not in world and "crate" in chk.attached
    np.testing.assert_allclose(T_hand @ chk.attached["crate"][1], crate, atol=1e-9)
    # detach (REMOVE): back into the world where it is
    path = tmp_path / "detach.yaml"
    path.write_text(yaml.safe_dump(_diff(attached=[
        {"link_name": "hand", "object": {"id": "crate", "operation": "REMOVE"}},
    ])))  # fmt: skip
    rep = scene.apply_diff(path)
    assert rep.detached == ["crate"] and "crate" in world and "crate" not in chk.attached
    np.testing.assert_allclose(world.obstacle("crate").pose, crate, atol=1e-9)
    assert rep.world_version == world.version


@pytest.mark.parametrize(
    ("msg", "where", "text"),
    [
        ({"is_diff": False}, "is_diff", "not a diff"),
        (_diff({"id": "nope", "operation": "REMOVE"}), "world.collision_objects[0].id",
         "no object 'nope'"),
        (_diff({**_box("b", (0, 0, 0)), "operation": "SPIN"}), "operation", "unknown operation"),
        (_diff(attached=[{"link_name": "wrist", "object": _box("t", (0, 0, 0))}]),
         "link_name", "not a link"),
        ({"is_diff": True, "link_padding": [{"link_name": "hand", "padding": 0.1}]},
         "link_padding", "not supported"),
    ],
)  # fmt: skip
def test_refused_diffs(msg, where, text, tmp_path):
    scene = _load()
    path = tmp_path / "diff.yaml"
    path.write_text(yaml.safe_dump(msg))
    with pytest.raises(SceneError, match=text) as info:
        apply_planning_scene(scene, path)
    assert where in (info.value.element or "") and str(path) in str(info.value)


def test_a_full_scene_refuses_other_operations(tmp_path):
    data = yaml.safe_load(PAIR[0].read_text())
    data["world"]["collision_objects"][1]["operation"] = 3
    path = tmp_path / "full.scene.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(SceneError, match="apply the edits as a diff"):
        load_moveit_problem(path, PAIR[1], urdf=ROOT / "robots" / "arm7.urdf",
                            srdf=ROOT / "robots" / "arm7.srdf")  # fmt: skip


def test_scene_diff_on_the_command_line(tmp_path, capsys):
    pair = f"{PAIR[0]}:{PAIR[1]}"
    robot = [
        "--urdf",
        str(ROOT / "robots" / "arm7.urdf"),
        "--srdf",
        str(ROOT / "robots" / "arm7.srdf"),
    ]
    assert main(["plan", pair, *robot, "--json", "--seed", "1"]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["solved"]
    path = tmp_path / "path.json"
    path.write_text(json.dumps({"joint_names": row["joint_names"], "path": row["path"]}))
    # a box on the path, where it leaves the start and the goal free
    scene = _load()
    P = np.asarray(row["path"])
    dense = np.concatenate([scene.checker.motion_states(a, b) for a, b in itertools.pairwise(P)])
    block = tmp_path / "block.yaml"
    for mid in dense[len(dense) // 4 : 3 * len(dense) // 4 : 3]:
        msg = _diff(_box("block", _hand(scene, mid)[:3, 3].tolist(), (0.08, 0.08, 0.08)))
        trial = _load()
        apply_planning_scene(trial, msg)
        q = trial.queries[0]
        if trial.checker.is_valid(q.start) and trial.checker.is_valid(q.goal):
            block.write_text(yaml.safe_dump(msg))
            break
    else:
        pytest.fail("no state of the path leaves the start and goal free of the block")
    harmless = tmp_path / "harmless.yaml"
    harmless.write_text(yaml.safe_dump(_diff(_box("far", (3.0, 3.0, 3.0)))))
    assert main(["validate", pair, *robot, "--path", str(path), "--scene-diff", str(harmless)]) == 0
    capsys.readouterr()
    assert main(["validate", pair, *robot, "--path", str(path), "--scene-diff", str(harmless),
                 "--scene-diff", str(block)]) == 1  # fmt: skip
    assert "block" in capsys.readouterr().out
    # in order: the second diff removes the block again
    unblock = tmp_path / "unblock.yaml"
    unblock.write_text(yaml.safe_dump(_diff({"id": "block", "operation": "REMOVE"})))
    assert main(["validate", pair, *robot, "--path", str(path), "--scene-diff", str(block),
                 "--scene-diff", str(unblock)]) == 0  # fmt: skip
    capsys.readouterr()
    # plan with the block: the new path avoids it
    assert main(["plan", pair, *robot, "--json", "--scene-diff", str(block)]) == 0
    row2 = json.loads(capsys.readouterr().out)
    assert row2["solved"]
    if row2["solved"]:
        path.write_text(json.dumps({"joint_names": row2["joint_names"], "path": row2["path"]}))
        assert (
            main(["validate", pair, *robot, "--path", str(path), "--scene-diff", str(block)]) == 0
        )
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"is_diff": False}))
    assert main(["plan", pair, *robot, "--scene-diff", str(bad)]) == 2


def test_view_and_retime_take_the_flag_too():
    from cspace_ompl.cli import build_parser

    for cmd in (["view", "p.yaml"], ["retime", "p.yaml", "--path", "x.json"]):
        args = build_parser().parse_args([*cmd, "--scene-diff", "a.yaml", "--scene-diff", "b.yaml"])
        assert args.scene_diff == ["a.yaml", "b.yaml"]
