"""The pick-and-place example runs, and each segment is valid against the world of its time.

The example checks itself with ``validate_path``; here every segment's path and timed
samples are re-checked with an independent reference: a checker built from scratch
for that segment's world (the part on the table, in the hand as a link of a derived
model, or on the shelf; the clutter once it appeared), deciding with FCL after a
NumPy prefilter instead of the compiled fast path.

The approach, lift, place and retreat are straight moves of the hand: under an
independent FK (yourdfpy) the hand ends where the move was commanded (the lift 10 cm
straight up), and every state of the dense path and every timed sample stays within
1 mm of the straight segment and 0.01 rad of the start orientation.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import yourdfpy
from conftest import pose_gap, yourdfpy_pose

from cspace_ompl.collision import RobotChecker, World
from cspace_ompl.robot import AttachedObject, Geometry, derived_model, load_robot
from cspace_ompl.scene import validate_path

ROOT = Path(__file__).resolve().parents[1]


def _example():
    spec = importlib.util.spec_from_file_location(
        "pick_and_place", ROOT / "examples" / "pick_and_place.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_pick_and_place_segments_are_valid_in_their_worlds(capsys):
    pp = _example()

    class Args:
        time, seed, view = 1.0, 1, False

    rows = pp.run(Args)
    out = capsys.readouterr().out
    assert "segment" in out and "attach" in out
    names = [r["segment"] for r in rows]
    assert names == ["pre-grasp", "approach", "lift", "to shelf", "place", "retreat"]
    assert [r["kind"] for r in rows] == ["plan", "line", "line", "plan", "line", "line"]
    assert all(r["valid"] for r in rows)
    for r in rows[1:3] + rows[4:]:  # the straight moves: whole, within 1 mm of the line
        assert r["fraction"] == 1.0 and r["result"].stop_reason is None, r["segment"]
        assert r["tool_error_m"] <= 1e-3 and r["tool_error_rad"] <= 0.01, r["segment"]
        assert f"{r['fraction']:8.3f} {1e3 * r['tool_error_m']:7.3f}" in out  # printed
    # the world changed between segments: attach (part leaves the world), clutter, detach
    assert [r["world_version"] for r in rows] == [0, 0, 1, 2, 2, 3]
    assert [bool(r["attached"]) for r in rows] == [False, False, True, True, True, False]
    model = load_robot(ROOT / "robots" / "arm7_mesh.urdf")
    base = pp.make_world()
    table, shelf, back, part = (base.obstacle(n) for n in base.names)
    clutter = pp.sensed_clutter()  # the same scan (seeded), none of it on the robot
    # the part in the hand: where the gripper closed (the approach's last state)
    from cspace_ompl.robot import Kinematics

    kin = Kinematics(model)
    chk0 = RobotChecker(model, World(), joints=pp.ARM, fixed={"finger_joint1": 0.04})
    q_grasp = rows[1]["path"][-1]
    T_hand = kin.link_poses(chk0._full(q_grasp[None]))[0, kin.link_index["hand"]]
    in_hand = np.linalg.solve(T_hand, part.pose)
    # let go at the place segment's last state: the part stays where the hand held it
    q_place = rows[4]["path"][-1]
    T_place = kin.link_poses(chk0._full(q_place[None]))[0, kin.link_index["hand"]] @ in_hand
    placed = part.__class__("part", "box", pp.PART, T_place)
    np.testing.assert_allclose(T_place[:3, 3], pp.PLACE, atol=2e-3)  # IK's tolerance
    held = derived_model(model, [AttachedObject("part", "hand", [Geometry("box", pp.PART, in_hand)],
                                                pp.FINGERS)])  # fmt: skip
    worlds = {
        "pre-grasp": (model, [table, shelf, back, part]),
        "approach": (model, [table, shelf, back, part]),
        "lift": (held, [table, shelf, back]),
        "to shelf": (held, [table, shelf, back, clutter]),
        "place": (held, [table, shelf, back, clutter]),
        "retreat": (model, [table, shelf, back, clutter, placed]),
    }
    for r in rows:
        m, obs = worlds[r["segment"]]
        ref = RobotChecker(m, World(obs), joints=pp.ARM, fixed={"finger_joint1": 0.04},
                           srdf=ROOT / "robots" / "arm7_mesh.srdf", mode="numpy")  # fmt: skip
        assert validate_path(ref, r["path"]).valid, r["segment"]
        assert validate_path(ref, r["samples"]).valid, r["segment"]
    _straight_moves_under_yourdfpy(pp, model, chk0, rows)
    assert "placed at [0.05, 0.5, 0.51" in out
    assert "(0 on the robot dropped)" in out  # the reference's clutter is the whole scan


def _straight_moves_under_yourdfpy(pp, model, checker, rows):
    """Each straight move against its command, under yourdfpy: the end, the dense path
    (at validate's step) and the timed samples."""
    ref = yourdfpy.URDF.load(str(ROOT / "robots" / "arm7_mesh.urdf"), load_meshes=False,
                             build_scene_graph=True)  # fmt: skip

    def hand(q):
        return yourdfpy_pose(model, ref, checker.group.full_from_group(q), "hand")

    down = np.array([0.0, 0.0, pp.APPROACH])  # along the hand's z
    for r in rows:
        if r["kind"] != "line":
            continue
        T0 = hand(r["path"][0])
        if r["segment"] == "lift":
            move = np.array([0.0, 0.0, pp.LIFT])  # straight up, in the root frame
        else:
            move = T0[:3, :3] @ (down if r["segment"] != "retreat" else -down)
        a = T0[:3, 3]
        end = hand(r["path"][-1])
        got = end[:3, 3] - a
        np.testing.assert_allclose(got, move, atol=1e-3, err_msg=r["segment"])
        if r["segment"] == "lift":  # the commanded 10 cm, up
            assert abs(np.linalg.norm(got) - 0.10) <= 1e-3 and got[2] > 0.099
        dense, _ = r["result"].dense(0.005)
        for what, Q in (("dense", dense), ("timed", r["samples"])):
            P = np.array([hand(q) for q in Q])
            t = np.clip((P[:, :3, 3] - a) @ move / (move @ move), 0.0, 1.0)
            off = np.linalg.norm(P[:, :3, 3] - (a + t[:, None] * move), axis=1)
            turn = [pose_gap(T, T0)[1] for T in P]
            assert off.max() <= 1e-3, (r["segment"], what, off.max())
            assert max(turn) <= 0.01, (r["segment"], what, max(turn))
            assert t[-1] > 1 - 1e-2  # the samples reach the end
