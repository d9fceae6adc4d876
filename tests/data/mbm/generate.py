"""Write MoveIt problems in the style of the public benchmark data (MotionBenchMaker).

Run from the repository root: ``python tests/data/mbm/generate.py``. Everything here
is written for cspace_ompl's tests; the obstacles are those of the perf scenes
(tests/data/perf), re-dumped the way robowflex writes benchmark problems:

* the robot is ``arm7_fixed_fingers.urdf``: robots/arm7_mesh.urdf with both finger
  joints ``fixed`` and ``finger_joint2`` still carrying its ``<mimic>`` tag;
* the SRDF declares ``<virtual_joint type="floating" parent_frame="world"
  child_link="link0"/>``, which the planning group does not contain;
* every scene's ``robot_state`` and every request's ``start_state`` carry a
  ``multi_dof_joint_state`` for that virtual joint (the identity), and hold the
  finger joints at 0.065 m, beyond the 0.04 m limit of the original joints;
* the table problem holds an attached box in the hand (``touch_links``: the hand
  and both fingers), and its problem file is also planned with the prismatic-finger
  robots/arm7_mesh.urdf, where 0.065 is a held joint 0.025 outside its limit.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
PERF = ROOT / "tests" / "data" / "perf"
PROBLEMS = [("table_objects", 1), ("bookshelf_small", 1), ("box", 1), ("under_table", 2)]
#: More problems of the same kind, for ``cspace-ompl perf``'s MoveIt-format median
#: (``moveit_set_median_ms``); tests/test_mbm.py plans the four above.
MORE = [("bookshelf_tall", 2), ("under_table", 1), ("box", 2)]
ARM = [f"joint{i}" for i in range(1, 8)]
IDENTITY = {
    "translation": {"x": 0.0, "y": 0.0, "z": 0.0},
    "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
}
HELD_BOX = {
    "link_name": "hand",
    "object": {
        "id": "held_box",
        "header": {"frame_id": "hand"},
        "pose": {
            "position": {"x": 0.0, "y": 0.0, "z": 0.1},
            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
        },
        "primitives": [{"type": 1, "dimensions": [0.04, 0.05, 0.06]}],
        "primitive_poses": [
            {
                "position": {"x": 0.0, "y": 0.0, "z": 0.0},
                "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
            }
        ],
        "operation": 0,
    },
    "touch_links": ["hand", "finger_left", "finger_right"],
    "weight": 0.0,
}


def urdf() -> str:
    text = (ROOT / "robots" / "arm7_mesh.urdf").read_text()
    text = text.replace('<robot name="arm7_mesh">', '<robot name="arm7">')
    for j in ("finger_joint1", "finger_joint2"):
        text = text.replace(
            f'<joint name="{j}" type="prismatic">', f'<joint name="{j}" type="fixed">'
        )
    text = re.sub(r"<!--.*?-->", "", text, count=1, flags=re.S)
    header = (
        "<!-- arm7 with both finger joints fixed and finger_joint2 still mimicking\n"
        "     finger_joint1, as benchmark Panda models ship.\n"
        "     Written by tests/data/mbm/generate.py. -->\n"
    )
    return text.replace('<?xml version="1.0"?>\n', '<?xml version="1.0"?>\n' + header, 1)


def srdf() -> str:
    text = (ROOT / "robots" / "arm7_mesh.srdf").read_text()
    text = text.replace('<robot name="arm7_mesh">', '<robot name="arm7">').replace(
        '<robot name="arm7">',
        (
            '<robot name="arm7">\n  <virtual_joint name="virtual_joint" type="floating" '
            'parent_frame="world" child_link="link0"/>'
        ),
        1,
    )
    return text


def state(positions, attached=()) -> dict:
    return {
        "joint_state": {
            "header": {"frame_id": "world"},
            "name": [*ARM, "finger_joint1", "finger_joint2"],
            "position": [*positions, 0.065, 0.065],
        },
        "multi_dof_joint_state": {
            "header": {"frame_id": "world"},
            "joint_names": ["virtual_joint"],
            "transforms": [IDENTITY],
        },
        "attached_collision_objects": list(attached),
        "is_diff": False,
    }


def main() -> None:
    (HERE / "arm7_fixed_fingers.urdf").write_text(urdf())
    (HERE / "arm7_fixed_fingers.srdf").write_text(srdf())
    for name, k in PROBLEMS + MORE:
        scene = yaml.safe_load((PERF / f"{name}.scene.yaml").read_text())
        req = yaml.safe_load((PERF / f"{name}_{k}.request.yaml").read_text())
        start = req["start_state"]["joint_state"]["position"]
        for obj in scene["world"]["collision_objects"]:
            obj["header"] = {"frame_id": "world"}
        scene["robot_state"] = state(start)
        held = [HELD_BOX] if name == "table_objects" else []
        req["start_state"] = state(start, held)
        req["workspace_parameters"] = {
            "header": {"frame_id": "world"},
            "min_corner": {"x": -1.0, "y": -1.0, "z": -1.0},
            "max_corner": {"x": 1.0, "y": 1.0, "z": 1.0},
        }
        req["planner_id"] = "RRTConnectkConfigDefault"
        req["allowed_planning_time"] = 5.0
        req["num_planning_attempts"] = 1
        stem = f"{name}_{k}"
        note = f"# MotionBenchMaker-style problem {stem} (tests/data/mbm/generate.py).\n"
        (HERE / f"{stem}.scene.yaml").write_text(note + yaml.safe_dump(scene, sort_keys=False))
        (HERE / f"{stem}.request.yaml").write_text(note + yaml.safe_dump(req, sort_keys=False))


if __name__ == "__main__":
    main()
