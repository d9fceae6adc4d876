"""Cartesian paths from files and the command line: scene ``cartesian:`` queries, MoveIt
``GetCartesianPath`` requests, ``cspace-ompl cartesian`` rows and exit statuses."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
import yourdfpy
from conftest import pose_gap, yourdfpy_pose

from cspace_ompl._quirks import QuirkWarning
from cspace_ompl.cli import main
from cspace_ompl.errors import SceneError
from cspace_ompl.scene import load_scene, validate_path
from cspace_ompl.scene._moveit_cartesian import load_moveit_cartesian
from cspace_ompl.topology import matrix_from_quaternion

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "tests" / "data" / "scenes"
MOVEIT = ROOT / "tests" / "data" / "moveit"
URDF, SRDF = ROOT / "robots" / "arm7.urdf", ROOT / "robots" / "arm7.srdf"
ROW_KEYS = {"problem", "query", "joint_names", "path", "fraction", "stop_reason", "pose_error"}


def _pose(p: dict) -> np.ndarray:
    """A geometry_msgs/Pose mapping as a 4x4 (read here, independently of the loader)."""
    m = np.eye(4)
    m[:3, 3] = [p["position"][k] for k in "xyz"]
    m[:3, :3] = matrix_from_quaternion([p["orientation"][k] for k in "xyzw"])
    return m


def _moveit(request: str, **kw):
    return load_moveit_cartesian(
        MOVEIT / "table.scene.yaml", MOVEIT / request, urdf=URDF, srdf=SRDF, **kw
    )


@pytest.fixture(scope="module")
def ref():
    return yourdfpy.URDF.load(str(URDF), load_meshes=False, build_scene_graph=True)


# -- MoveIt GetCartesianPath ------------------------------------------------------------
def test_moveit_request_meets_its_waypoints_under_yourdfpy(ref):
    scene = _moveit("lift.cartesian.yaml")
    q = scene.cartesian[0]
    assert q.link == "hand" and q.options["max_step"] == 0.005
    assert q.options["avoid_collisions"] is True and scene.planner.scaling == (0.5, 0.5)
    res = scene.cartesian_path(0)
    assert res.solved and res.fraction == 1.0
    raw = yaml.safe_load((MOVEIT / "lift.cartesian.yaml").read_text())
    goals = [_pose(w) for w in raw["waypoints"]]
    model, group = scene.model, scene.checker.group
    end = yourdfpy_pose(model, ref, group.full_from_group(res.path[-1]), "hand")
    dp, da = pose_gap(end, goals[-1])
    assert dp <= 1e-3 and da <= 0.01
    k = int(np.argmin(np.abs(res.s - 1.0)))  # the state at the first waypoint
    assert res.s[k] == 1.0
    mid = yourdfpy_pose(model, ref, group.full_from_group(res.path[k]), "hand")
    assert pose_gap(mid, goals[0])[0] <= 1e-3
    start = raw["start_state"]["joint_state"]["position"][:7]
    assert np.allclose(res.path[0], start)
    assert validate_path(scene.checker, res.path).valid


def test_moveit_local_frame_waypoints_are_relative_to_the_link(ref):
    """header.frame_id == link_name: the waypoint is composed on the link's start pose."""
    scene = _moveit("press_local.cartesian.yaml")
    res = scene.cartesian_path(0)
    assert res.stop_reason == "collision" and res.fraction == pytest.approx(0.34, abs=0.01)
    assert validate_path(scene.checker, res.path).valid
    blind = scene.cartesian_path(0, avoid_collisions=False)
    assert blind.solved
    group = scene.checker.group
    start = yourdfpy_pose(scene.model, ref, group.full_from_group(blind.path[0]), "hand")
    end = yourdfpy_pose(scene.model, ref, group.full_from_group(blind.path[-1]), "hand")
    want = start.copy()
    want[:3, 3] = start[:3, 3] + start[:3, :3] @ [0.0, 0.0, 0.25]
    assert pose_gap(end, want)[0] <= 1e-3 and pose_gap(end, start)[1] <= 0.01
    assert end[2, 3] < start[2, 3] - 0.2  # the hand points down: +z of the hand is down


def _request(tmp_path, **changes) -> Path:
    raw = yaml.safe_load((MOVEIT / "lift.cartesian.yaml").read_text())
    for k, v in changes.items():
        if v is None:
            raw.pop(k, None)
        else:
            raw[k] = v
    p = tmp_path / "req.cartesian.yaml"
    p.write_text(yaml.safe_dump(raw))
    return p


def test_moveit_fields_as_moveit_defines_them(tmp_path):
    p = _request(
        tmp_path,
        jump_threshold=2.5,
        revolute_jump_threshold=0.2,
        prismatic_jump_threshold=0.01,
        link_name="",
        header={"frame_id": "link0"},
    )
    scene = load_moveit_cartesian(MOVEIT / "table.scene.yaml", p, urdf=URDF, srdf=SRDF)
    q = scene.cartesian[0]
    assert q.options["jump_threshold"] == 2.5 and q.options["revolute_jump_threshold"] == 0.2
    assert q.options["prismatic_jump_threshold"] == 0.01
    assert q.link == "link7"  # no link name: the tip of the group's chain (link0 -> link7)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = load_moveit_cartesian(
            MOVEIT / "table.scene.yaml",
            _request(tmp_path, avoid_collisions=None),
            urdf=URDF,
            srdf=SRDF,
        )
    assert scene.cartesian[0].options["avoid_collisions"] is False  # the message default
    assert any(
        issubclass(w.category, QuirkWarning) and "avoid_collisions" in str(w.message)
        for w in caught
    )


@pytest.mark.parametrize(
    ("changes", "element"),
    [
        ({"max_step": 0.0}, "max_step"),
        ({"max_step": None}, "max_step"),
        ({"group_name": ""}, "group_name"),
        ({"waypoints": []}, "waypoints"),
        ({"jump_threshold": -1.0}, "jump_threshold"),
        ({"max_stepp": 0.01}, "max_stepp"),
        (
            {"path_constraints": {"orientation_constraints": [{"link_name": "hand"}]}},
            "path_constraints",
        ),
        ({"max_cartesian_speed": 0.1}, "max_cartesian_speed"),
        ({"header": {"frame_id": "nowhere"}}, "header.frame_id"),
        ({"link_name": "nowhere"}, "link_name"),
    ],
)
def test_moveit_request_errors_name_the_field(tmp_path, changes, element):
    with pytest.raises(SceneError) as info:
        load_moveit_cartesian(
            MOVEIT / "table.scene.yaml", _request(tmp_path, **changes), urdf=URDF, srdf=SRDF
        )
    assert element in str(info.value) and "req.cartesian.yaml" in str(info.value)


# -- scene files ----------------------------------------------------------------------------
def test_scene_cartesian_queries_are_read():
    scene = load_scene(SCENES / "arm7_cartesian.yaml")
    assert scene.queries == [] and [q.name for q in scene.cartesian][:2] == [
        "lift",
        "approach_then_lift",
    ]
    lift = scene.cartesian_query("lift")
    assert lift.options == {"max_step": 0.005} and lift.expect == {
        "fraction": 1.0,
        "stop_reason": None,
    }
    assert lift.waypoints[0].frame == "root" and np.allclose(
        lift.waypoints[0].translation, [0, 0, 0.1]
    )
    wps = scene.cartesian_query("approach_then_lift").waypoints
    assert np.shape(wps[0]) == (3,) and np.shape(wps[1]) == (7,) and wps[2].frame == "tool"
    with pytest.raises(SceneError):
        scene.plan(0)  # no planning query: a clear error, not an IndexError


@pytest.mark.parametrize(
    ("entry", "element"),
    [
        (
            {"link": "hand", "start": "ready", "delta": [0, 0, 0.1], "framee": "root"},
            "cartesian[0].framee",
        ),
        ({"link": "hand", "start": "ready"}, "cartesian[0]"),
        ({"link": "hand", "start": "ready", "delta": [0, 0.1], "waypoints": []}, "cartesian[0]"),
        ({"link": "hnd", "start": "ready", "delta": [0, 0, 0.1]}, "cartesian[0].link"),
        (
            {"link": "hand", "start": "ready", "delta": [0, 0, 0.1], "frame": "world"},
            "cartesian[0].frame",
        ),
        (
            {
                "link": "hand",
                "start": "ready",
                "waypoints": [{"xyz": [0, 0], "quat": [0, 0, 0, 1]}],
            },
            "cartesian[0].waypoints[0].xyz",
        ),
        (
            {
                "link": "hand",
                "start": "ready",
                "waypoints": [{"xyz": [0.4, 0, 0.5], "quat": [0, 0, 0, 0]}],
            },
            "cartesian[0].waypoints[0].quat",
        ),
        (
            {"link": "hand", "start": "ready", "delta": [0, 0, 0.1], "max_step": 0},
            "cartesian[0].max_step",
        ),
        (
            {"link": "hand", "start": "ready", "delta": [0, 0, 0.1], "expect": {"fraction": 2}},
            "cartesian[0].expect.fraction",
        ),
        (
            {
                "link": "hand",
                "start": "ready",
                "delta": [0, 0, 0.1],
                "expect": {"stop_reason": "tired"},
            },
            "cartesian[0].expect.stop_reason",
        ),
        ({}, "cartesian"),
    ],
)
def test_scene_cartesian_errors_name_the_key(tmp_path, entry, element):
    """Each bad entry is refused with the file and its key path (and an empty list too)."""
    doc = yaml.safe_load((SCENES / "arm7_cartesian.yaml").read_text())
    for key in ("urdf", "srdf"):
        doc["robot"][key] = str((SCENES / doc["robot"][key]).resolve())
    doc["cartesian"] = [entry] if entry else []
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(SceneError) as info:
        load_scene(p)
    assert f"{element}:" in str(info.value) and "bad.yaml" in str(info.value)


# -- the command line -------------------------------------------------------------------------
def _rows(out: str) -> list[dict]:
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def test_cli_scene_rows_and_a_partial_line_exits_0(capsys):
    assert main(["cartesian", str(SCENES / "arm7_cartesian.yaml"), "--json"]) == 0
    rows = _rows(capsys.readouterr().out)
    assert rows[0]["query"] == "lift" and len(rows) == 5
    for r in rows:
        assert ROW_KEYS <= set(r)
        assert r["joint_names"] == [f"joint{i}" for i in range(1, 8)]
        assert all(len(p) == 7 for p in r["path"])
        assert set(r["pose_error"]) == {"position", "orientation"}
    by = {r["query"]: r for r in rows}
    assert by["lift"]["fraction"] == 1.0 and by["lift"]["stop_reason"] is None
    assert by["into_the_table"]["stop_reason"] == "collision"
    assert by["into_the_table"]["fraction"] < 1


def test_cli_moveit_pair_gives_the_same_row(capsys):
    pair = f"{MOVEIT / 'table.scene.yaml'}:{MOVEIT / 'lift.cartesian.yaml'}"
    assert main(["cartesian", pair, "--urdf", str(URDF), "--srdf", str(SRDF), "--json"]) == 0
    (row,) = _rows(capsys.readouterr().out)
    assert ROW_KEYS <= set(row) and row["fraction"] == 1.0 and row["stop_reason"] is None
    assert row["pose_error"]["position"] < 1e-4


def test_cli_adhoc_moves_start_at_the_query_start(capsys):
    scene = str(SCENES / "arm7_table.yaml")
    assert (
        main(
            [
                "cartesian",
                scene,
                "--link",
                "hand",
                "--delta",
                "0",
                "0",
                "0.05",
                "--delta-frame",
                "root",
                "--json",
                "--max-step",
                "0.01",
            ]
        )
        == 0
    )
    (row,) = _rows(capsys.readouterr().out)
    assert row["fraction"] == 1.0 and len(row["path"]) == 6  # 5 cm in 1 cm steps
    start = load_scene(SCENES / "arm7_table.yaml").queries[0].start
    assert np.allclose(row["path"][0], start)
    assert (
        main(
            [
                "cartesian",
                scene,
                "--link",
                "hand",
                "--xyz",
                "0.35",
                "0.0",
                "0.55",
                "--quat",
                "1",
                "0",
                "0",
                "0",
                "--json",
            ]
        )
        == 0
    )
    (row,) = _rows(capsys.readouterr().out)
    assert row["fraction"] == 1.0 and row["pose_error"]["position"] < 1e-4


@pytest.mark.parametrize(
    "args",
    [
        ["--link", "hand", "--delta", "0", "0", "0.1", "--max-step", "-1"],
        ["--link", "nowhere", "--delta", "0", "0", "0.1"],
        ["--delta", "0", "0", "0.1"],  # no --link
        ["--link", "hand", "--quat", "0", "0", "0", "1"],  # --quat without --xyz
        ["--query", "nope", "--link", "hand", "--delta", "0", "0", "0.1"],
        [],  # a scene with no cartesian queries and no move
    ],
)
def test_cli_bad_input_exits_2_with_one_line(capsys, args):
    code = main(["cartesian", str(SCENES / "arm7_table.yaml"), *args])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cspace-ompl: error:"), err


def test_cli_internal_error_exits_3(capsys, monkeypatch):
    from cspace_ompl.cartesian import _track

    def broken(self, *a, **k):
        raise RuntimeError("a bug")

    monkeypatch.setattr(_track.Tracker, "run", broken)
    code = main(["cartesian", str(SCENES / "ur6_cartesian_limit.yaml")])
    err = capsys.readouterr().err
    assert code == 3 and "internal error" in err and len(err.strip().splitlines()) == 1


def test_plan_skips_cartesian_queries_with_one_line(capsys):
    assert main(["plan", str(SCENES / "ur6_cartesian_seam.yaml"), "--json"]) == 0
    out, err = capsys.readouterr()
    assert out == ""
    notes = [ln for ln in err.splitlines() if "cartesian" in ln]
    assert len(notes) == 1 and "skipping 2 cartesian queries" in notes[0]
    assert "cspace-ompl cartesian" in notes[0]


@pytest.mark.parametrize(
    "command", [["perf", "--quick", "--scenes"], ["compare"], ["bench", "--log", "x.log"]]
)
def test_perf_compare_and_bench_skip_cartesian_queries(capsys, tmp_path, monkeypatch, command):
    """A scene with only cartesian queries: the one skip line, then a clear refusal."""
    monkeypatch.chdir(tmp_path)
    code = main([*command, str(SCENES / "ur6_cartesian_seam.yaml")])
    err = capsys.readouterr().err
    assert code == 2
    assert "skipping 2 cartesian queries" in err and "no planning queries" in err
