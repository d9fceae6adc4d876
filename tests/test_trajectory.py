"""Trajectories: TOPP-RA timing on the checked path, limits, seams, SE(2)/SE(3), exports."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from cspace_ompl.collision import RobotChecker
from cspace_ompl.errors import TrajectoryError
from cspace_ompl.planning import Limits, read_joint_limits, retime
from cspace_ompl.planning._limits import limits_from_pairs, scaling_factors
from cspace_ompl.planning._timing import TimingMap
from cspace_ompl.planning._trajectory import spline_retime
from cspace_ompl.robot import load_robot
from cspace_ompl.scene import ModelCache, load_scene
from cspace_ompl.testing import trajectory_failures, trajectory_rates

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "tests" / "data" / "scenes"
CACHE = ModelCache()


def _limits(spec, v=1.0, a=2.0) -> Limits:
    coords = TimingMap(spec).coords
    return Limits({c: v for c, _ in coords}, {c: a for c, _ in coords}, "test")


@pytest.fixture(scope="module")
def arm_table():
    scene = load_scene(ROOT / "examples" / "scenes" / "arm_table.yaml", cache=CACHE)
    res = scene.plan(0)
    assert res.solved
    return scene, res


def test_arm_table_meets_the_floors(arm_table):
    scene, res = arm_table
    tr = res.trajectory(limits=scene.planner.trajectory)
    assert trajectory_failures(tr, res.path, scene.checker) == []
    # velocities are the URDF's <limit velocity>, accelerations the scene's
    assert list(tr.vmax) == [2.0, 2.0, 2.0, 2.0, 2.5, 2.5, 2.5]
    assert list(tr.amax) == [3.0, 3.0, 3.0, 3.0, 5.0, 5.0, 5.0]
    # time-optimal: some joint reaches its velocity or acceleration limit
    v = trajectory_rates(tr)
    a = np.diff(v, axis=0) / tr.dt
    assert max(np.max(np.abs(v) / tr.vmax), np.max(np.abs(a) / tr.amax)) > 0.9
    # the motion follows the path: every sample is on a blended corner or an edge
    assert tr.blends + tr.stops == len(res.path) - 2


def test_scaling_slows_the_motion(arm_table):
    scene, res = arm_table
    full = res.trajectory(limits=scene.planner.trajectory)
    half = res.trajectory(limits=scene.planner.trajectory, scaling=(0.5, 0.25))
    assert trajectory_failures(half, res.path) == []
    np.testing.assert_allclose(half.vmax, 0.5 * full.vmax)
    np.testing.assert_allclose(half.amax, 0.25 * full.amax)
    # halving v and quartering a exactly doubles the time-optimal duration
    assert half.duration == pytest.approx(2 * full.duration, rel=0.03)
    assert scaling_factors((0.0, 0.0)) == (1.0, 1.0)  # MoveIt: 0 means 1
    with pytest.raises(TrajectoryError, match="outside"):
        scaling_factors(1.5)


def test_missing_limit_is_a_clear_error():
    scene = load_scene(SCENES / "2r_empty.yaml", cache=CACHE)
    res = scene.plan(0)
    with pytest.raises(TrajectoryError, match=r"no acceleration limit for 'joint1', 'joint2'"):
        res.trajectory()
    with pytest.raises(TrajectoryError, match="--max-acceleration joint1=VALUE"):
        res.trajectory()
    tr = res.trajectory(limits=limits_from_pairs(["joint1=4", "joint2=4"]))
    assert list(tr.vmax) == [2.0, 2.0] and list(tr.amax) == [4.0, 4.0]
    with pytest.raises(TrajectoryError, match="not NAME=VALUE"):
        limits_from_pairs(["joint1"])


def test_joint_limits_yaml(tmp_path):
    f = tmp_path / "joint_limits.yaml"
    f.write_text(
        "default_velocity_scaling_factor: 0.1\n"
        "default_acceleration_scaling_factor: 0.1\n"
        "joint_limits:\n"
        "  joint1: {has_velocity_limits: true, max_velocity: 1.5, has_acceleration_limits: true,"
        " max_acceleration: 3.5, has_jerk_limits: false, max_jerk: 0, has_effort_limits: true,"
        " max_effort: 10}\n"
        "  joint2: {has_velocity_limits: false, max_velocity: 9, has_acceleration_limits: true,"
        " max_acceleration: 1e-0}\n"
    )
    lim, scale = read_joint_limits(f)
    assert lim.velocity == {"joint1": 1.5}  # has_velocity_limits: false is not a limit
    assert lim.acceleration == {"joint1": 3.5, "joint2": 1.0}  # "1e-0" is a YAML string
    assert scale == (0.1, 0.1)
    scene = load_scene(SCENES / "2r_empty.yaml", cache=CACHE)
    tr = scene.plan(0).trajectory(limits=str(f))
    assert list(tr.vmax) == [1.5, 2.0] and list(tr.amax) == [3.5, 1.0]
    f.write_text("joint_limits:\n  joint1: {max_velocity: 1, max_accel: 2}\n")
    with pytest.raises(TrajectoryError, match="unknown key 'max_accel'"):
        read_joint_limits(f)
    f.write_text("joint_limits:\n  joint1: {max_acceleration: -2}\n")
    with pytest.raises(TrajectoryError, match="must be a finite number > 0"):
        read_joint_limits(f)


def test_continuous_joint_takes_the_geodesic_route():
    model = load_robot(ROOT / "robots" / "planar_2r.urdf")
    checker = RobotChecker(model)
    path = np.array([[3.0, 0.5], [-3.0, 0.5]])
    lim = Limits(acceleration={"joint1": 2.0, "joint2": 2.0})
    tr = retime(checker.spec, path, checker=checker, limits=lim)
    assert trajectory_failures(tr, path, checker) == []
    arc = 2 * np.pi - 6.0  # 0.2832 rad through π
    assert tr.q[-1, 0] == pytest.approx(3.0 + arc, abs=1e-9)  # unwrapped, continuous
    assert np.max(np.abs(tr.q[:, 0] - 3.0)) <= arc + 1e-9
    assert np.all(np.diff(tr.q[:, 0]) >= 0)  # never turns back the long way
    # time-optimal bang-bang over 0.2832 rad at 2 rad/s²: 2·sqrt(arc / a)
    assert tr.duration == pytest.approx(2 * np.sqrt(arc / 2.0), abs=0.011)
    # the naive twin's seam is at 0: from 0.1 to -0.1 it swings 6.08 rad the long way
    seam = np.array([[0.1, 0.5], [-0.1, 0.5]])
    short = retime(checker.spec, seam, checker=checker, limits=lim)
    naive = retime(checker.spec, seam, checker=checker, limits=lim, metric="naive")
    assert trajectory_failures(naive, seam, checker) == []
    assert np.ptp(short.q[:, 0]) == pytest.approx(0.2) and np.ptp(naive.q[:, 0]) > 6.0
    assert naive.duration > 3.0 + short.duration  # the 2π swing costs seconds


def test_narrow_passage_spline_collides_and_ours_does_not():
    """Over ten seeds, ours never collides; the cubic-spline fit collides on several."""
    scene = load_scene(SCENES / "2r_narrow.yaml", cache=CACHE)
    lim = _limits(scene.spec)
    spline_hits = 0
    for seed in range(10):
        res = scene.plan(0, seed=seed, time=5.0)
        assert res.solved
        tr = res.trajectory(limits=lim)
        assert trajectory_failures(tr, res.path, scene.checker) == []
        t, q = spline_retime(scene.spec, res.path, tr.vmax, tr.amax)
        spline_hits += int(not scene.checker.is_valid_batch(scene.spec.wrap(q)).all())
        assert tr.duration < 1.2 * t[-1]  # blending keeps most of the spline's speed
    assert spline_hits >= 3


def test_blends_shrink_to_stops_where_they_would_collide():
    """A corner hugging an obstacle: the blend must shrink or stop (on the first seed
    whose unchecked blend clips a post)."""
    model = load_robot(ROOT / "robots" / "planar_2r.urdf")
    scene = load_scene(SCENES / "2r_narrow.yaml", cache=CACHE)
    free = RobotChecker(model)
    lim = _limits(scene.spec)
    for seed in range(10):
        res = scene.plan(0, seed=seed, time=5.0)
        loose = retime(scene.spec, res.path, checker=free, limits=lim)  # nothing to avoid
        if not scene.checker.is_valid_batch(loose.q).all():  # the full blend clips a post
            break
    else:
        pytest.fail("no seed in 0..9 gives a path whose full blends clip a post")
    tight = retime(scene.spec, res.path, checker=scene.checker, limits=lim)
    assert loose.blends == len(res.path) - 2
    assert trajectory_failures(tight, res.path, scene.checker) == []
    assert tight.duration >= loose.duration - 1e-9


def test_path_that_collides_is_refused():
    scene = load_scene(SCENES / "2r_narrow.yaml", cache=CACHE)
    path = np.array([[0.0, 2.2], [0.0, 0.0]])  # straight through post_b
    with pytest.raises(TrajectoryError, match="collides on its own edge 0"):
        retime(scene.spec, path, checker=scene.checker, limits=_limits(scene.spec))


@pytest.mark.parametrize("name", ["lbody_yaw_seam", "free_flyer_window"])
def test_se2_and_se3_bases(name):
    scene = load_scene(SCENES / f"{name}.yaml", cache=CACHE)
    res = scene.plan(0)
    tr = res.trajectory(limits=_limits(scene.spec, v=0.8, a=1.5))
    assert trajectory_failures(tr, res.path, scene.checker) == []
    if name == "free_flyer_window":
        assert tr.coords[3:6] == ["base.wx", "base.wy", "base.wz"]  # never 4 quaternion joints
        assert tr.stops == len(res.path) - 2  # SE(3): exact SLERP edges, stop at waypoints
        np.testing.assert_allclose(np.linalg.norm(tr.q[:, 3:7], axis=1), 1.0, atol=1e-12)
        # qd holds the time derivatives of the q columns
        fd = np.gradient(tr.q, tr.t, axis=0)
        assert np.max(np.abs(fd - tr.qd)[1:-1]) < 0.02
    else:
        yaw = tr.q[:, 2]  # unwrapped yaw across the seam: continuous
        assert np.max(np.abs(np.diff(yaw))) < 0.1


def test_exports(arm_table, tmp_path):
    scene, res = arm_table
    tr = res.trajectory(limits=scene.planner.trajectory, dt=0.05)
    tr.write_moveit(tmp_path / "traj.yaml")
    tr.write_csv(tmp_path / "traj.csv")
    tr.write_figure(tmp_path / "traj.png")
    msg = yaml.safe_load((tmp_path / "traj.yaml").read_text())
    jt = msg["joint_trajectory"]
    assert jt["joint_names"] == list(scene.spec.columns)
    assert len(jt["points"]) == len(tr.t)
    last = jt["points"][-1]["time_from_start"]
    assert last["sec"] + 1e-9 * last["nanosec"] == pytest.approx(tr.duration, abs=1e-9)
    np.testing.assert_allclose([p["positions"] for p in jt["points"]], tr.q)
    np.testing.assert_allclose([p["velocities"] for p in jt["points"]], tr.qd)
    data = np.loadtxt(tmp_path / "traj.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:, 0], tr.t, atol=1e-9)
    np.testing.assert_allclose(data[:, 1:8], tr.q, atol=1e-8)
    assert (tmp_path / "traj.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_plan_trajectory_and_retime(tmp_path, capsys):
    from cspace_ompl.cli import main

    scene_file = str(ROOT / "examples" / "scenes" / "arm_table.yaml")
    assert main(["plan", scene_file, "--trajectory", "--json"]) == 0
    row = json.loads(capsys.readouterr().out.splitlines()[0])
    tr = row["trajectory"]
    assert set(tr) >= {"t", "q", "qd", "qdd", "duration"}
    q = np.array(tr["q"])
    assert q.shape == (len(tr["t"]), len(row["joint_names"]))
    assert tr["t"][-1] == tr["duration"] and tr["t"][1] == pytest.approx(0.01)
    np.testing.assert_allclose(q[0], row["path"][0], atol=1e-6)
    (tmp_path / "row.json").write_text(json.dumps(row))
    out = tmp_path / "out.yaml"
    assert main(["retime", scene_file, "--path", str(tmp_path / "row.json"), "--moveit", str(out),
                 "--max-acceleration", "joint1=1.0", "--json"]) == 0  # fmt: skip
    again = json.loads(capsys.readouterr().out)
    assert again["trajectory"]["duration"] >= tr["duration"]  # joint1 limited harder
    assert yaml.safe_load(out.read_text())["joint_trajectory"]["points"]
    unsolved = str(SCENES / "2r_unsolvable.yaml")
    main(["plan", unsolved, "--trajectory", "--json", "--time", "0.2",
          "--max-acceleration", "joint1=1", "--max-acceleration", "joint2=1"])  # fmt: skip
    assert json.loads(capsys.readouterr().out.splitlines()[0])["trajectory"] is None
    assert (
        main(["retime", str(SCENES / "2r_empty.yaml"), "--path", str(tmp_path / "row.json")]) == 2
    )
    assert "no acceleration limit for 'joint1'" in capsys.readouterr().err


def test_moveit_request_scaling_factors(tmp_path):
    import shutil

    src = ROOT / "tests" / "data" / "moveit"
    for f in ("table.scene.yaml", "table.request.yaml"):
        shutil.copy(src / f, tmp_path / f)
    req = tmp_path / "table.request.yaml"
    text = req.read_text()
    text = text.replace("max_velocity_scaling_factor: 1.0", "max_velocity_scaling_factor: 0.5")
    text = text.replace(
        "max_acceleration_scaling_factor: 1.0", "max_acceleration_scaling_factor: 0"
    )
    req.write_text(text)
    robots = ROOT / "robots"
    (tmp_path / "p.yaml").write_text(
        "moveit: {scene: table.scene.yaml, request: table.request.yaml, "
        f"urdf: {robots / 'arm7.urdf'}, srdf: {robots / 'arm7.srdf'}}}\n"
        "planner: {name: RRTConnect, time: 5.0, seed: 1, "
        "trajectory: {max_acceleration: {joint1: 4, joint2: 4, joint3: 4, joint4: 4, "
        "joint5: 4, joint6: 4, joint7: 4}}}\n"
    )
    scene = load_scene(tmp_path / "p.yaml", cache=CACHE)
    assert scene.planner.scaling == (0.5, 1.0)  # 0 means 1, as in MoveIt
    res = scene.plan(0)
    tr = res.trajectory(limits=scene.planner.trajectory, scaling=scene.planner.scaling)
    assert list(tr.vmax) == [1.0] * 4 + [1.25] * 3 and list(tr.amax) == [4.0] * 7
    assert trajectory_failures(tr, res.path, scene.checker) == []


def test_bad_trajectory_block_names_the_key(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(
        f"robot: {{urdf: {ROOT / 'robots' / 'planar_2r.urdf'}}}\n"
        "queries: [{start: [0, 0], goal: [1, 0]}]\n"
        "planner: {trajectory: {max_acceleration: {joint1: -3}}}\n"
    )
    with pytest.raises(TrajectoryError, match=r"planner\.trajectory\.max_acceleration\.joint1"):
        load_scene(f)
    f.write_text(f.read_text().replace("max_acceleration: {joint1: -3}", "max_jerk: {}"))
    with pytest.raises(TrajectoryError, match="unknown key 'max_jerk'"):
        load_scene(f)
