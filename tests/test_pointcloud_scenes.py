"""Point clouds and octomaps through the user's doors: scene files, MoveIt octomaps
(whole scenes and diffs) and the CLI's ``--pointcloud`` / ``--pointcloud-radius``.

Every file is written here. The planar 2R arm (robots/planar_2r.urdf: two 1 m links,
capsule-like cylinders of radius 5 cm along x) keeps the geometry checkable by hand:
at ``[t, 0]`` the arm is a segment from the origin to ``2 (cos t, sin t, 0)``.
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import fcl
import numpy as np
import pytest
import yaml

from cspace_ompl._octomap_format import binary_from_leaves, keys_from_points, write_bt
from cspace_ompl.cli import main
from cspace_ompl.collision import OctoMap, RobotChecker, World
from cspace_ompl.collision._shapes import fcl_transform
from cspace_ompl.errors import SceneError
from cspace_ompl.robot import load_robot
from cspace_ompl.scene import apply_planning_scene, load_moveit_problem
from cspace_ompl.scene._moveit import OCTOMAP_NAME, load_planning_scene
from cspace_ompl.scene._scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
PLANAR_2R = ROOT / "robots" / "planar_2r.urdf"
DATA = ROOT / "tests" / "data" / "moveit"
ARM7 = ROOT / "robots" / "arm7.urdf"


def _polar(r: float, t: float, z: float = 0.0) -> list[float]:
    return [r * np.cos(t), r * np.sin(t), z]


def _scene(tmp_path: Path, obstacles: str) -> Path:
    body = textwrap.indent(textwrap.dedent(obstacles).strip(), "  ")
    f = tmp_path / "s.yaml"
    f.write_text(
        "name: sensed\n"
        f"robot: {{urdf: {PLANAR_2R}}}\n"
        f"obstacles:\n{body}\n"
        "queries:\n"
        "  - {name: sweep, start: [0.0, 0.0], goal: [1.0, 0.0]}\n"
        "planner: {name: RRTConnect, time: 2.0, seed: 1}\n"
    )
    return f


# -- scene files ---------------------------------------------------------------------------
def test_scene_file_clouds_and_octomaps_are_posed_by_the_sensor(tmp_path):
    (tmp_path / "scans").mkdir()
    pts = np.array([_polar(1.5, 0.5), _polar(0.5, 2.0)])  # in the sensor frame
    np.save(tmp_path / "scans" / "c.npy", pts)
    res = 0.05
    cells = np.array([_polar(1.2, -1.0), _polar(1.2, -1.0, 0.06)])
    write_bt(tmp_path / "scans" / "m.bt", np.unique(keys_from_points(cells, res), axis=0), res)
    f = _scene(
        tmp_path,
        """
        - {name: scan, type: pointcloud, file: scans/c.npy, radius: 0.02,
           pose: {xyz: [0.0, 0.0, 0.3]}}
        - {name: map, type: octomap, file: scans/m.bt, pose: {xyz: [0.0, 0.0, -0.3]}}
        """,
    )
    chk = load_scene(f).checker
    scan, octo = chk.world.obstacle("scan"), chk.world.obstacle("map")
    assert scan.kind == "pointcloud" and scan.radius == 0.02 and len(scan) == 2
    np.testing.assert_allclose(scan.world_points(), pts + np.array([0, 0, 0.3]), atol=1e-12)
    assert octo.kind == "octomap" and len(octo) == 2  # z = 0 and 0.06: two cells
    want = (np.floor(cells / res) + 0.5) * res + np.array([0, 0, -0.3])
    np.testing.assert_allclose(np.sort(octo.world_points(), 0), np.sort(want, 0), atol=1e-9)
    # The arm lies in z = 0 with radius 5 cm: the cloud 30 cm above and the map 30 cm
    # below leave every state free; without the poses both would block their angles.
    Q = np.array([[t, 0.0] for t in np.linspace(-np.pi, np.pi, 73)])
    assert chk.is_valid_batch(Q).all()
    f2 = _scene(
        tmp_path,
        """
        - {name: scan, type: pointcloud, file: scans/c.npy, radius: 0.02}
        - {name: map, type: octomap, file: scans/m.bt}
        """,
    )
    chk2 = load_scene(f2).checker
    assert not chk2.is_valid([0.5, 0.0]) and not chk2.is_valid([-1.0, 0.0])
    assert chk2.is_valid([2.8, 0.0])  # clear of both


@pytest.mark.parametrize(
    ("entry", "element", "needle"),
    [
        ("{name: scan, type: pointcloud}", "obstacles[0]", "missing key 'file'"),
        ("{name: scan, type: pointcloud, file: nope.npy}", "obstacles[0].file", "'nope.npy'"),
        ("{name: map, type: octomap, file: nope.bt}", "obstacles[0].file", "'nope.bt'"),
        ("{name: scan, type: pointcloud, file: c.npy, radius: -1}", "obstacles[0].radius", "0"),
        ("{name: map, type: octomap, file: m.bt, threshold: 1.5}", "obstacles[0].threshold", "1"),
    ],
)
def test_scene_file_sensor_entries_refuse_bad_values(tmp_path, entry, element, needle):
    np.save(tmp_path / "c.npy", np.zeros((3, 3)))
    write_bt(tmp_path / "m.bt", np.array([[1, 2, 3]]), 0.05)
    f = _scene(tmp_path, f"- {entry}")
    with pytest.raises(SceneError, match=needle) as err:
        load_scene(f)
    assert element in str(err.value) and err.value.hint
    assert err.value.file == str(f)


# -- MoveIt octomaps -----------------------------------------------------------------------
def _octomap_msg(cells, res, origin=(0.0, 0.0, 0.0)):
    data = binary_from_leaves(np.unique(keys_from_points(cells, res), axis=0))
    return {
        "header": {"frame_id": "link0"},
        "origin": {
            "position": dict(zip("xyz", map(float, origin))),
            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
        },
        "octomap": {
            "header": {"frame_id": "link0"},
            "binary": True,
            "id": "OcTree",
            "resolution": res,
            "data": np.frombuffer(data, np.int8).tolist(),  # the message's int8 form
        },
    }


def test_moveit_octomap_is_loaded_at_its_origin_and_agrees_with_fcl(tmp_path):
    res = 0.04
    rng = np.random.default_rng(5)
    cells = rng.uniform([0.25, -0.3, 0.1], [0.55, 0.3, 0.6], (120, 3))
    data = yaml.safe_load((DATA / "table.scene.yaml").read_text())
    data["world"]["octomap"] = _octomap_msg(cells, res, origin=(0.1, 0.0, 0.05))
    assert max(data["world"]["octomap"]["octomap"]["data"]) < 128  # int8 values
    assert min(data["world"]["octomap"]["octomap"]["data"]) < 0  # ... some of them negative
    f = tmp_path / "octo.scene.yaml"
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    model = load_robot(ARM7)
    scene = load_planning_scene(f, model=model)
    (octo,) = [o for o in scene.obstacles if o.name == OCTOMAP_NAME]
    assert isinstance(octo, OctoMap)
    want = (np.floor(cells / res) + 0.5) * res + np.array([0.1, 0.0, 0.05])
    got = octo.world_points()
    assert len(got) == len(np.unique(keys_from_points(cells, res), axis=0))
    np.testing.assert_allclose(
        np.unique(np.round(got, 9), axis=0), np.unique(np.round(want, 9), axis=0), atol=1e-9
    )
    # verdicts against fcl.OcTree built from the message's own data list
    tree = fcl.OcTree(res, data["world"]["octomap"]["octomap"]["data"])
    shift = np.eye(4)
    shift[:3, 3] = (0.1, 0.0, 0.05)
    ref_obj = fcl.CollisionObject(tree, fcl_transform(shift))
    chk = RobotChecker(model, World([octo]), self_collision=False)
    ref = RobotChecker(model, World([]), self_collision=False, mode="fcl")
    Q = chk.spec.sample(rng, 300)
    poses = ref.shape_poses(Q)
    agree = hits = 0
    for i, q in enumerate(Q):
        free = True
        for g, o in enumerate(ref.objects):
            o.setTransform(fcl_transform(poses[i, g]))
            if fcl.collide(o, ref_obj, fcl.CollisionRequest(), fcl.CollisionResult()):
                free = False
                break
        hits += not free
        agree += chk.is_valid(q) == free
    assert hits > 20 and agree == len(Q)


def test_a_diff_octomap_replaces_the_scene_octomap():
    scene = load_moveit_problem(
        DATA / "table.scene.yaml", DATA / "table.request.yaml", urdf=ARM7,
        srdf=ROOT / "robots" / "arm7.srdf",
    )  # fmt: skip
    world = scene.checker.world
    assert OCTOMAP_NAME not in world  # the fixture's octomap has no data
    res = 0.05
    a = np.array([[0.4, 0.4, 0.3]])
    apply_planning_scene(scene, {"is_diff": True, "world": {"octomap": _octomap_msg(a, res)}})
    want = (np.floor(a / res) + 0.5) * res
    np.testing.assert_allclose(world.obstacle(OCTOMAP_NAME).world_points(), want)
    b = np.array([[-0.4, 0.4, 0.5], [-0.4, 0.45, 0.5]])
    apply_planning_scene(scene, {"is_diff": True, "world": {"octomap": _octomap_msg(b, res)}})
    got = world.obstacle(OCTOMAP_NAME).world_points()  # replaced, not merged
    assert len(got) == 2 and np.all(got[:, 0] < 0)
    assert sum(1 for n in world.names if n == OCTOMAP_NAME) == 1


# -- the command line ----------------------------------------------------------------------
def test_pointcloud_flags_on_validate_and_plan(tmp_path, capsys):
    f = _scene(tmp_path, "[]").with_name("s.yaml")
    f.write_text(f.read_text().replace("obstacles:\n  []", "obstacles: []"))
    path = tmp_path / "path.json"
    path.write_text(json.dumps([[0.0, 0.0], [1.0, 0.0]]))  # the arm sweeps 0..1 rad in z = 0
    base = ["validate", str(f), "--path", str(path)]
    assert main(base) == 0
    capsys.readouterr()
    # one point 20 cm above the sweep (15 cm from the links' surface)
    above = tmp_path / "above.npy"
    np.save(above, np.array([_polar(1.5, 0.5, 0.2)]))
    assert main([*base, "--pointcloud", str(above), "--pointcloud-radius", "0.1"]) == 0
    capsys.readouterr()
    assert main([*base, "--pointcloud", str(above), "--pointcloud-radius", "0.17"]) == 1
    out = capsys.readouterr().out
    assert "pointcloud:above.npy" in out
    # repeatable: a second cloud in the sweep fails at the default radius (1 cm)
    inside = tmp_path / "inside.npy"
    np.save(inside, np.array([_polar(1.5, 0.5)]))
    assert main([*base, "--pointcloud", str(inside)]) == 1
    capsys.readouterr()
    assert main([*base, "--pointcloud", str(above), "--pointcloud", str(inside)]) == 1
    assert "pointcloud:inside.npy" in capsys.readouterr().out
    # plan around the point in the sweep; the path passes validate with the same cloud
    assert main(["plan", str(f), "--json", "--pointcloud", str(inside)]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["solved"]
    path.write_text(json.dumps(row["path"]))
    assert main([*base, "--pointcloud", str(inside)]) == 0
    capsys.readouterr()
    # in worker processes too (the flags travel with the problem's options)
    assert main(["plan", str(f), "--json", "--workers", "2", "--pointcloud", str(inside)]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["solved"]
    path.write_text(json.dumps(row["path"]))
    assert main([*base, "--pointcloud", str(inside)]) == 0
    capsys.readouterr()
    # bad input: one line, exit 2
    (tmp_path / "c.xyz").write_text("1 2 3\n")
    for extra in (
        ["--pointcloud", str(tmp_path / "c.xyz")],
        ["--pointcloud", str(above), "--pointcloud-radius", "-0.1"],
    ):
        assert main([*base, *extra]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("cspace-ompl: error:"), err
