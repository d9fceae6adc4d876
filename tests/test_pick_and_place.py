"""The pick-and-place example runs, and each segment is valid against the world of its time.

The example checks itself with ``validate_path``; here every segment's path and timed
samples are re-checked with an independent reference: a checker built from scratch
for that segment's world (the part on the table, in the hand as a link of a derived
model, or on the shelf; the clutter once it appeared), deciding with FCL after a
NumPy prefilter instead of the compiled fast path.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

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
    assert all(r["valid"] for r in rows)
    # the world changed between segments: attach (part leaves the world), clutter, detach
    assert [r["world_version"] for r in rows] == [0, 0, 1, 2, 2, 3]
    assert [bool(r["attached"]) for r in rows] == [False, False, True, True, True, False]
    model = load_robot(ROOT / "robots" / "arm7_mesh.urdf")
    base = pp.make_world()
    table, shelf, back, part = (base.obstacle(n) for n in base.names)
    clutter = pp._box("clutter", (0.38, 0.12, 0.62), (0.14, 0.14, 0.14))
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
    assert "placed at [0.05, 0.5, 0.51" in out
