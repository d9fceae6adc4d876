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


# -- red team: long chains, huge sample counts, free bases ---------------------------------
def chain_urdf(tmp_path: Path, n: int, root: str = "") -> Path:
    """An n-link chain of 0.05 x 0.05 x 0.1 boxes 0.12 apart (joints ±1 rad about y):
    it curls into itself, so many of its n (n - 1) / 2 pairs meet. ``root`` is an extra
    joint element above link l0 (a floating or planar base)."""
    box = '<collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision>'
    parts = ['<?xml version="1.0"?>\n<robot name="chain">', '<link name="world"/>' if root else ""]
    parts += [f'<link name="l{i}">{box}</link>' for i in range(n)]
    parts.append(root)
    parts += [
        f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
        '<origin xyz="0 0 0.12"/><axis xyz="0 1 0"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for i in range(1, n)
    ]
    p = tmp_path / f"chain{n}.urdf"
    p.write_text("\n".join([*parts, "</robot>\n"]))
    return p


def test_the_sparse_and_dense_prefilters_give_the_same_counts(tmp_path, monkeypatch):
    """Robots of many pairs take a k-d tree per sample; it must find exactly the pairs
    the dense test finds (same samples, same FCL calls, same counts)."""
    model = load_robot(chain_urdf(tmp_path, 40))
    dense = _acm_tool.sample_collision_pairs(model, 600, np.random.default_rng(3))
    monkeypatch.setattr(_acm_tool, "_SPARSE_PAIRS", 0)
    sparse = _acm_tool.sample_collision_pairs(model, 600, np.random.default_rng(3))
    assert dense.counts == sparse.counts and dense.default == sparse.default
    hit = {p for p, c in dense.counts.items() if c}
    assert 20 < len(hit) < len(dense.counts)  # the chain curls: a real test of both paths
    monkeypatch.setattr(_acm_tool, "_DENSE_BYTES", 1)  # one sample per dense chunk
    monkeypatch.setattr(_acm_tool, "_SPARSE_PAIRS", 10**9)
    assert _acm_tool.sample_collision_pairs(model, 600, np.random.default_rng(3)).counts == (
        dense.counts
    )


def test_a_long_chain_is_sampled_in_bounded_memory(tmp_path):
    """Red team 14: ``srdf`` or ``self_collision: auto`` on a chain within max_links and
    max_self_pairs took a (P, 256, 3) array (a MemoryError at 1,000 links, 2.4 GB at
    500 links, whose 124,750 pairs made three such arrays of 766 MB)."""
    code = textwrap.dedent(
        f"""
        import resource, numpy as np
        from cspace_ompl.robot import load_robot
        from cspace_ompl.collision import sample_collision_pairs
        model = load_robot({str(chain_urdf(tmp_path, 500))!r})
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        stats = sample_collision_pairs(model, 256, np.random.default_rng(0))
        after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        print(len(stats.counts), sum(1 for c in stats.counts.values() if c), before, after)
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    pairs, hit, before, after = (int(x) for x in proc.stdout.split())
    assert pairs > 100_000 and hit > 100
    assert after < max(before, 1) + 400_000, f"peak RSS {after} kB (before sampling {before} kB)"


def test_srdf_samples_are_capped_by_a_named_limit(tmp_path, fold, capsys):
    """Red team 18: ``--samples 100000000000`` ran with no cap."""
    from cspace_ompl import _limits
    from cspace_ompl.cli import main

    assert main(["srdf", str(fold), "--samples", "100000000000"]) == 2
    err = capsys.readouterr().err
    assert "--samples 100,000,000,000 is over the 1,000,000 limit (max_pair_samples)" in err
    assert len(err.strip().splitlines()) == 1 and "--limit max_pair_samples=" in err
    with pytest.raises(co.InputError, match="max_pair_samples"):
        _acm_tool.sample_collision_pairs(load_robot(fold), 10**7)
    _limits.set_limit("max_pair_samples", 50)
    try:
        with pytest.raises(co.InputError, match="51 is over the 50 limit"):
            _acm_tool.sample_collision_pairs(load_robot(fold), 51)
    finally:
        _limits.reset_limits()


def test_srdf_shows_progress_lines_off_a_terminal(tmp_path, fold, capsys, monkeypatch):
    """Red team 18: no progress off a terminal. A line every few seconds (here: every
    batch), with the count, the share and the time left; stdout stays the SRDF."""
    from cspace_ompl import _progress
    from cspace_ompl.cli import main

    monkeypatch.setattr(_progress, "_PROGRESS_EVERY_S", 0.0)
    assert main(["srdf", str(fold), "--samples", "1000"]) == 0
    out, err = capsys.readouterr()
    lines = [x for x in err.splitlines() if x.startswith("sampling fold:")]
    assert [x.split()[2] for x in lines] == ["256/1,000", "512/1,000", "768/1,000"]
    assert "(26%)" in lines[0] and "left" in lines[0] and "\r" not in err
    assert parse_srdf_text(out) and "sampling" not in out


def parse_srdf_text(text: str):
    from lxml import etree

    return etree.fromstring(text.encode()).findall("disable_collisions")


def test_srdf_on_free_and_planar_bases_needs_no_bounds(tmp_path, capsys):
    """Red team 25: ``srdf`` on a free-flyer or mobile base suggested ``bounds={...}``, a
    Python keyword the command lacks. A base joint is held while sampling (it moves
    every link together), so no bounds are needed, and the pairs are the fixed robot's."""
    from cspace_ompl.cli import main

    fixed = chain_urdf(tmp_path, 6)
    assert main(["srdf", str(fixed), "--samples", "300"]) == 0
    want = capsys.readouterr().out
    for kind in ("floating", "planar"):
        root = f'<joint name="base" type="{kind}"><parent link="world"/><child link="l0"/></joint>'
        (tmp_path / kind).mkdir()
        p = chain_urdf(tmp_path / kind, 6, root=root)
        assert main(["srdf", str(p), "--samples", "300"]) == 0, capsys.readouterr().err
        assert capsys.readouterr().out == want
        assert main(["info", str(p)]) == 0
        note = capsys.readouterr().out.splitlines()[-1]
        form = "XMIN,XMAX,YMIN,YMAX" + (",ZMIN,ZMAX" if kind == "floating" else "")
        assert f"--bounds base={form}" in note and "bounds={" not in note
        assert (
            main(
                [
                    "info",
                    str(p),
                    "--bounds",
                    "base=" + ",".join(["-1,2"] * (len(form.split(",")) // 2)),
                ]
            )
            == 0
        )
        assert "[-1, -1" in capsys.readouterr().out


def slide_urdf(tmp_path: Path) -> Path:
    """A 4-link chain whose last joint j3 is prismatic with ±1e16 limits (no limit)."""
    text = chain_urdf(tmp_path, 4).read_text()
    j3 = text.index('<joint name="j3"')
    tail = text[j3:].replace('type="revolute"', 'type="prismatic"', 1)
    tail = tail.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 0 1"/>', 1)
    tail = tail.replace('lower="-1" upper="1"', 'lower="-1e16" upper="1e16"', 1)
    p = tmp_path / "slide.urdf"
    p.write_text(text[:j3] + tail)
    return p


def test_srdf_on_an_unlimited_prismatic_joint_names_the_flag(tmp_path, capsys):
    """A prismatic joint without limits does change self-collision: its travel must be
    bounded, and the error names the command's flags, not the Python keyword."""
    from cspace_ompl.cli import main

    p = slide_urdf(tmp_path)
    assert main(["srdf", str(p), "--samples", "100"]) == 2
    err = [x for x in capsys.readouterr().err.splitlines() if "warning:" not in x]
    assert len(err) == 1 and "prismatic joint 'j3' has no limits" in err[0]
    assert "--bounds j3=MIN,MAX or --workspace=XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX" in err[0]
    assert "bounds={" not in err[0]
    for bad, why in (
        ("j3=1,-1", "wrong count or order"),
        ("j3=0,1,2", "wrong count or order"),
        ("j2=0,1", "no joint 'j2' takes bounds"),
        ("j3=a,b", "not comma-separated numbers"),
        ("j3=0,nan", "must be finite"),
        ("0,1", "not JOINT=MIN,MAX"),
    ):
        assert main(["srdf", str(p), "--bounds", bad]) == 2
        assert why in capsys.readouterr().err
    assert main(["srdf", str(p), "--workspace=0,0,0,1,1"]) == 2
    assert "is not XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX" in capsys.readouterr().err


def test_srdf_samples_an_unlimited_prismatic_joint_within_the_given_bounds(tmp_path, capsys):
    """With ``--bounds`` (or ``--workspace``) the prismatic joint is sampled there: a
    short stroke keeps l3 clear of l1, a long one sweeps l3 through it.

    Needs ``collision/_reach.py`` to take the travel of an unlimited prismatic joint from
    the model's bounds (it raised a TypeError on ``abs(None)``: issue 23, item 2).
    """
    from cspace_ompl.cli import main

    p = slide_urdf(tmp_path)
    verdict = {}
    for flag in ("j3=-0.01,0.01", "j3=-1,1"):
        assert main(["srdf", str(p), "--samples", "300", "--bounds", flag]) == 0
        verdict[flag] = {
            (e.get("link1"), e.get("link2")): e.get("reason")
            for e in parse_srdf_text(capsys.readouterr().out)
        }
    assert verdict["j3=-0.01,0.01"][("l1", "l3")] == "Never"
    assert ("l1", "l3") not in verdict["j3=-1,1"]  # sometimes in contact: stays checked
    assert main(["srdf", str(p), "--samples", "100", "--workspace=-1,-1,-1,1,1,1"]) == 0
