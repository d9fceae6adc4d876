"""Degenerate geometry and queries: they load, plan, and give the right answer."""

from __future__ import annotations

import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.robot import load_robot

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def test_zero_length_links(tmp_path):
    """Two joints at the same point, a link without extent: FK and planning still work."""
    p = tmp_path / "zero.urdf"
    p.write_text(
        textwrap.dedent("""\
        <robot name="zero">
          <link name="base"/>
          <link name="a"/>
          <link name="b"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
          <joint name="j1" type="continuous"><parent link="base"/><child link="a"/>
            <axis xyz="0 0 1"/></joint>
          <joint name="j2" type="continuous"><parent link="a"/><child link="b"/>
            <origin xyz="0 0 0"/><axis xyz="0 0 1"/></joint>
        </robot>""")
    )
    m = load_robot(p)
    assert m.topology == "T²"
    chk = RobotChecker(m, World([Obstacle("far", "sphere", (0.1,), np.eye(4) + 0)]))
    assert not chk.is_valid([0.0, 0.0])  # the sphere at the origin overlaps the obstacle
    free = RobotChecker(m)
    res = co.plan(free, [3.0, 0.0], [-3.0, 1.0], seed=1)
    assert res.solved and res.length == pytest.approx(2 * np.pi - 6 + 1.0)
    assert free._radii.max() == pytest.approx(0.1)  # only the sphere's own radius moves


def test_coincident_start_and_goal():
    res = co.plan(co.torus(2), [0.5, 0.5], [0.5 + 2 * np.pi, 0.5], seed=1)
    assert res.solved and res.length == pytest.approx(0.0, abs=1e-12)


def test_start_exactly_on_the_seam():
    res = co.plan(co.torus(2), [np.pi, 0.0], [-np.pi + 0.3, 0.0], seed=1)
    assert res.solved
    assert res.path[0, 0] == -np.pi  # π is wrapped to -π, the same point
    assert res.length == pytest.approx(0.3)


def test_goal_at_a_joint_limit():
    m = load_robot(ROBOTS / "arm7.urdf")
    chk = RobotChecker(m, srdf=ROBOTS / "arm7.srdf")
    lo, hi = chk.spec.components[0].lower, chk.spec.components[0].upper
    start = np.array([0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0.0])
    goal = start.copy()
    goal[0] = hi  # exactly on the upper limit
    res = co.plan(chk, start, goal, seed=1)
    assert res.solved and res.path[-1, 0] == pytest.approx(hi)
    assert np.all(res.path[:, 0] <= hi + 1e-12) and np.all(res.path[:, 0] >= lo - 1e-12)


def test_planar_joint_with_zero_width_bounds():
    m = load_robot(ROBOTS / "se2_lbody.urdf", bounds={"base": [[0.5, 0.5], [-1.0, 1.0]]})
    chk = RobotChecker(m)
    res = co.plan(chk, [0.5, -0.5, 0.0], [0.5, 0.5, 3.0], seed=1)
    assert res.solved
    np.testing.assert_allclose(res.path[:, 0], 0.5)  # x never moves
    assert res.length == pytest.approx(1.0 + 0.5 * 3.0)


def test_empty_scene(tmp_path):
    from cspace_ompl.scene import load_scene

    p = tmp_path / "empty.yaml"
    p.write_text(
        f"robot: {{urdf: {ROBOTS / 'arm7.urdf'}}}\nobstacles: []\n"
        "queries:\n  - {start: [0, -0.5, 0, -2, 0, 1.5, 0, 0], "
        "goal: [1, -0.5, 0, -2, 0, 1.5, 0, 0]}\n"
    )
    scene = load_scene(p)
    assert len(scene.checker.world) == 0
    res = scene.plan()
    assert res.solved and res.length == pytest.approx(1.0)
    assert scene.checker.clearance(scene.queries[0].start) == np.inf


def test_ten_thousand_obstacles_load_and_plan(capsys):
    rng = np.random.default_rng(0)
    obstacles = []
    for i in range(10_000):
        t = np.eye(4)
        x, y = rng.uniform(-20, 20, 2)
        if np.hypot(x, y) < 2.5:  # keep the 2R arm's reach clear
            x += 30.0
        t[:3, 3] = [x, y, 0.0]
        obstacles.append(Obstacle(f"o{i}", "sphere", (0.05,), t))
    t0 = time.perf_counter()
    chk = RobotChecker(load_robot(ROBOTS / "planar_2r.urdf"), World(obstacles))
    load_s = time.perf_counter() - t0
    res = co.plan(chk, [0.1, 0.0], [2.0, 1.0], seed=1, time=10.0)
    with capsys.disabled():
        print(f"\n10,000 obstacles: load {load_s:.2f} s, plan {res.total_time_s:.2f} s")
    assert len(chk.world) == 10_000
    assert res.solved and res.length == pytest.approx(1.9 + 1.0)
