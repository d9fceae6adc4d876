# ruff: noqa: E501  (the test URDF reads best one element per line)
"""Self-collision set up as MoveIt's setup assistant does, and the scene-file keys for it.

* rigidly connected and adjacent pairs are never checked;
* ``self_collision: auto`` disables the sampled Always/Default pairs, computed
  once per model and kept in the on-disk cache;
* ``cspace-ompl srdf`` writes all four of MoveIt's reasons;
* scene files take ``robot.virtual_joint`` and ``attached: [...]``.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.collision import RobotChecker, _acm_tool, auto_disabled_pairs
from cspace_ompl.robot import adjacent_link_pairs, load_robot, parse_srdf
from cspace_ompl.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]

# base -(j1)- a -(fixed)- a_cover -(j2)- b -(j3)- c ; c reaches back over a at j3 = 0
# (mid-range), a_cover overlaps a (one rigid body), and 'spacer' has no geometry.
URDF = """<?xml version="1.0"?>
<robot name="fold">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="a"><collision><origin xyz="0.5 0 0"/><geometry><box size="1 0.1 0.1"/></geometry></collision></link>
  <link name="a_cover"><collision><origin xyz="0.5 0 0"/><geometry><box size="0.9 0.12 0.12"/></geometry></collision></link>
  <link name="spacer"/>
  <link name="b"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.1 0.1"/></geometry></collision></link>
  <link name="c"><collision><origin xyz="-0.4 0 0"/><geometry><box size="0.8 0.05 0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="cover" type="fixed"><parent link="a"/><child link="a_cover"/></joint>
  <joint name="j2" type="revolute"><parent link="a_cover"/><child link="spacer"/><origin xyz="1 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2b" type="revolute"><parent link="spacer"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.5 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.fixture
def fold(tmp_path, monkeypatch):
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", str(tmp_path / "cache"))
    p = tmp_path / "fold.urdf"
    p.write_text(URDF)
    return p


def test_rigid_and_adjacent_pairs(fold):
    model = load_robot(fold)
    adj = adjacent_link_pairs(model, ["base", "a", "a_cover", "b", "c"])
    assert frozenset(("a", "a_cover")) in adj  # one rigid body
    assert frozenset(("base", "a_cover")) in adj  # the body across j1
    assert frozenset(("a", "b")) in adj  # through 'spacer', which has no geometry
    assert frozenset(("b", "c")) in adj
    assert frozenset(("a", "c")) not in adj and frozenset(("base", "c")) not in adj
    chk = RobotChecker(model)
    assert {frozenset(p) for p in chk.self_pairs} == {
        frozenset(p) for p in [("base", "b"), ("base", "c"), ("a", "c"), ("a_cover", "c")]
    }


def test_auto_pairs_make_the_mid_pose_valid_and_are_cached(fold, monkeypatch):
    model = load_robot(fold)
    mid = np.zeros(4)
    plain = RobotChecker(model)
    assert not plain.is_valid(mid) and "link 'a" in plain.explain(mid)  # c lies on a
    verdicts = auto_disabled_pairs(model)
    reasons = {frozenset((a, b)): r for a, b, r in verdicts}
    assert reasons[frozenset(("a", "c"))] == "Default"
    assert reasons[frozenset(("a", "a_cover"))] == "Adjacent"
    assert frozenset(("base", "c")) not in reasons  # it can collide: still checked
    auto = RobotChecker(model, acm=[(a, b) for a, b, _ in verdicts])
    assert auto.is_valid(mid)
    # a second call reads the cache instead of sampling again
    monkeypatch.setattr(_acm_tool, "sample_collision_pairs", _no_sampling)
    assert auto_disabled_pairs(model) == verdicts
    with pytest.raises(AssertionError, match="sampled again"):
        auto_disabled_pairs(model, samples=301)  # another key
    # a changed URDF is another key too
    fold.write_text(URDF.replace('size="0.8 0.05 0.05"', 'size="0.7 0.05 0.05"'))
    with pytest.raises(AssertionError, match="sampled again"):
        auto_disabled_pairs(load_robot(fold))


def _no_sampling(*args, **kwargs):
    raise AssertionError("sampled again")


def scene(tmp_path, fold, body: str) -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(
        textwrap.dedent(f"""\
        name: fold
        robot:
          urdf: {fold.name}
        {textwrap.indent(textwrap.dedent(body), "        ").strip()}
        queries:
          - {{name: q, start: [0, 0, 0, 0], goal: [0.5, 0.2, 0, 0.3]}}
        planner: {{time: 2.0, seed: 1}}
        """)
    )
    return p


def test_scene_self_collision_auto_and_its_default(tmp_path, fold):
    # no SRDF: auto is the default, so the mid pose is valid
    s = load_scene(scene(tmp_path, fold, ""))
    assert s.checker.is_valid(np.zeros(4))
    assert load_scene(scene(tmp_path, fold, "self_collision: auto")).checker.is_valid(np.zeros(4))
    off = load_scene(scene(tmp_path, fold, "self_collision: {pairs: srdf}"))
    assert not off.checker.is_valid(np.zeros(4))
    # --self-collision on/off/auto from the command line override the file
    on = load_scene(scene(tmp_path, fold, "self_collision: auto"), self_collision="on")
    assert not on.checker.is_valid(np.zeros(4))
    with pytest.raises(co.SceneError, match="pairs"):
        load_scene(scene(tmp_path, fold, "self_collision: {pairs: sometimes}"))


def test_scene_attached_object_and_virtual_joint(tmp_path, fold):
    body = """\
    workspace: [[-3, -3, 0], [3, 3, 1]]
    attached:
      - {name: tool, link: c, type: box, size: [0.1, 0.1, 0.1], pose: {xyz: [0.0, 0, 0]}, touch_links: [b]}
    """
    p = scene(tmp_path, fold, body)
    text = p.read_text().replace(
        "urdf: fold.urdf", "urdf: fold.urdf\n  virtual_joint: {type: planar}"
    )
    p.write_text(
        text.replace("start: [0, 0, 0, 0]", "start: [0, 0, 0, 0, 0, 0, 0]").replace(
            "goal: [0.5, 0.2, 0, 0.3]", "goal: [1, 1, 0.5, 0.5, 0.2, 0, 0.3]"
        )
    )
    s = load_scene(p)
    assert s.model.joints[0].type == "planar" and s.model.topology == "SE(2) × I⁴"
    assert "tool" in s.checker.model.links
    pairs = {frozenset(x) for x in s.checker.self_pairs}
    assert frozenset(("tool", "b")) not in pairs and frozenset(("tool", "a")) in pairs
    res = co.plan(s.checker, s.queries[0].start, s.queries[0].goal, seed=1, time=5)
    assert res.solved and s.checker.is_valid_batch(s.spec.densify(res.path, 0.005)).all()
    with pytest.raises(co.SceneError, match=r"needs robot\.srdf"):
        p.write_text(text.replace("{type: planar}", "from_srdf"))
        load_scene(p)


def test_srdf_command_writes_moveit_reasons(tmp_path, fold):
    out = tmp_path / "fold.srdf"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "cspace_ompl.cli",
            "srdf",
            str(fold),
            "--samples",
            "500",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "disabled pairs" in proc.stderr and "Adjacent" in proc.stderr
    srdf = parse_srdf(out)
    reasons = {frozenset((a, b)): r for a, b, r in srdf.disabled}
    assert reasons[frozenset(("a", "c"))] == "Default"
    assert reasons[frozenset(("b", "c"))] == "Adjacent"
    assert set(reasons.values()) <= {"Adjacent", "Default", "Always", "Never"}
    bad = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "srdf", str(fold), "--samples", "0"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 2 and "--samples" in bad.stderr
