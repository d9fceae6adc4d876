"""The leniency table of the README: honest quirks are accepted with one warning each.

Every row of the README's table has a test here: the file loads, exactly one
QuirkWarning names the file, the element and what was assumed, and the
assumption shows in the model (topology, limits, held values, poses).
"""

from __future__ import annotations

import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.robot import Kinematics, load_robot, parse_srdf

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def urdf(tmp_path: Path, joints: str, links: str = "", decl: str = '<?xml version="1.0"?>\n'):
    body = f'<robot name="t"><link name="base"/><link name="arm"/>{links}{joints}</robot>\n'
    p = tmp_path / "robot.urdf"
    p.write_text(decl + textwrap.dedent(body))
    return p


def joint(
    name="j1", jtype="revolute", limit='lower="-1" upper="1"', extra="", parent="base", child="arm"
):
    lim = f"<limit {limit} effort='1' velocity='1'/>" if limit is not None else ""
    return (
        f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>{lim}{extra}</joint>'
    )


def load_warning(path, **kw):
    """Load with warnings recorded; returns (model, [quirk messages])."""
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        model = load_robot(path, **kw)
    quirks = [str(w.message) for w in rec if issubclass(w.category, co.QuirkWarning)]
    return model, quirks


def test_mimic_on_fixed_joint_is_ignored(tmp_path):
    p = urdf(tmp_path, joint(jtype="fixed", limit=None, extra='<mimic joint="j0"/>'))
    m, quirks = load_warning(p)
    assert m.dof == 0 and m.mimic_joints == []
    assert len(quirks) == 1 and str(p) in quirks[0] and "joint 'j1'" in quirks[0]
    assert "fixed joint cannot mimic" in quirks[0] and "ignored" in quirks[0]


def test_mimic_of_unknown_joint_becomes_independent(tmp_path):
    p = urdf(tmp_path, joint(extra='<mimic joint="ghost" multiplier="2"/>'))
    m, quirks = load_warning(p)
    assert m.dof_joints == ["j1"] and m.topology == "I"
    assert len(quirks) == 1 and "'ghost', which does not exist" in quirks[0]
    assert "independent" in quirks[0]


@pytest.mark.parametrize("limit", ['lower="-1e16" upper="1e16"', 'lower="-1.79e308" upper="1e6"'])
def test_huge_revolute_limits_mean_a_circle(tmp_path, limit):
    p = urdf(tmp_path, joint(limit=limit))
    m, quirks = load_warning(p)
    assert m.topology == "S¹"
    assert len(quirks) == 1 and "no limit" in quirks[0] and "joint 'j1'" in quirks[0]
    row = m.joint_table()[0]
    assert row.type == "continuous" and row.wraps


def test_lower_above_upper_means_no_limit(tmp_path):
    p = urdf(tmp_path, joint(limit='lower="1" upper="-1"'))
    m, quirks = load_warning(p)
    assert m.topology == "S¹"
    assert len(quirks) == 1 and "lower 1 > upper -1" in quirks[0] and "Bullet" in quirks[0]


def test_unlimited_prismatic_takes_workspace_bounds_or_says_so(tmp_path):
    p = urdf(tmp_path, joint(jtype="prismatic", limit='lower="-1e16" upper="1e16"'))
    m, quirks = load_warning(p, workspace=[[-1, -2, 0], [1, 2, 2]])
    assert len(quirks) == 1
    d = np.linalg.norm([2, 4, 2])
    comp = m.spec.components[0]
    assert comp.lower == pytest.approx(-d) and comp.upper == pytest.approx(d)
    m2, _ = load_warning(p, bounds={"j1": [-0.5, 0.25]})
    assert (m2.spec.components[0].lower, m2.spec.components[0].upper) == (-0.5, 0.25)
    m3, _ = load_warning(p)  # loads; planning needs bounds and says which
    assert m3.topology == "I" and m3.unbounded == ["j1"]
    with pytest.raises(co.ModelError, match="prismatic joint has no limit") as err:
        m3.spec  # noqa: B018
    assert "bounds=" in err.value.hint


@pytest.mark.parametrize(
    "limit", ['lower="-999999" upper="999999"', 'lower="-5e4" upper="1"', 'lower="-1" upper="1e7"']
)
def test_limits_over_the_cap_mean_no_limit_whatever_their_size(tmp_path, limit):
    """±999999 (Robotics Toolbox xacro models) and anything else over 1e4: no limit."""
    p = urdf(tmp_path, joint(limit=limit))
    m, quirks = load_warning(p)
    assert m.topology == "S¹" and m.joint_by_name["j1"].quirk == "no limit"
    assert len(quirks) == 1 and "joint 'j1'" in quirks[0] and str(p) in quirks[0]
    assert "beyond the 10000 cap (max_coordinate) is read as no limit" in quirks[0]
    prismatic = urdf(tmp_path, joint(jtype="prismatic", limit=limit))
    m2, _ = load_warning(prismatic, workspace=[[-1, -1, -1], [1, 1, 1]])
    comp = m2.spec.components[0]
    assert (comp.lower, comp.upper) == pytest.approx((-np.sqrt(12), np.sqrt(12)))


@pytest.mark.parametrize(
    ("where", "text"),
    [
        ("origin", 'xyz="0 0 5e4"'),
        ("box", 'size="1 1 2e4"'),
        ("mesh scale", 'scale="1 1 2e4"'),
        ("mimic", 'multiplier="3e4"'),
    ],
)
def test_the_cap_stays_for_every_other_number(tmp_path, where, text):
    if where == "origin":
        p = urdf(tmp_path, joint().replace('xyz="0 0 0.1"', text))
    elif where == "mimic":
        two = joint() + joint("j2", parent="arm", child="tip", extra=f'<mimic joint="j1" {text}/>')
        p = urdf(tmp_path, two, links='<link name="tip"/>')
    else:
        mesh = ROBOTS / "arm7_description/meshes/hand.stl"
        geo = f"<box {text}/>" if where == "box" else f'<mesh filename="{mesh}" {text}/>'
        links = f'<link name="tip"><collision><geometry>{geo}</geometry></collision></link>'
        p = urdf(tmp_path, joint() + joint("j2", parent="arm", child="tip"), links=links)
    with pytest.raises(co.ModelError, match=r"larger than 10000 \(max_coordinate\)") as err:
        load_robot(p, allow_absolute=True)
    assert "max_coordinate" in err.value.hint


def geometry_urdf(tmp_path: Path, collisions: list[str], visuals: list[str] = ()) -> Path:
    """A 1-joint robot whose link 'arm' has these collision and visual geometries."""
    col = "".join(f"<collision><geometry>{g}</geometry></collision>" for g in collisions)
    vis = "".join(f"<visual><geometry>{g}</geometry></visual>" for g in visuals)
    p = tmp_path / "robot.urdf"
    p.write_text(
        '<?xml version="1.0"?>\n<robot name="t"><link name="base"/>'
        f'<link name="arm">{vis}{col}</link>{joint()}</robot>\n'
    )
    return p


def _yourdfpy_reads(model) -> dict[str, int]:
    """Collision elements per link as yourdfpy parses the bytes the model hands it."""
    import io

    import yourdfpy

    u = yourdfpy.URDF.load(
        io.BytesIO(model._data.data),
        build_scene_graph=True,
        load_meshes=False,
        load_collision_meshes=False,
    )
    return {link.name: len(link.collisions) for link in u.robot.links}


@pytest.mark.parametrize(
    "geo",
    [
        '<plane normal="0 0 1"/>',  # pybullet's plane_implicit.urdf
        '<cdf filename="concave_box.cdf" scale="1 1 1"/>',  # pybullet's toys/concave_box.urdf
        '<capsule radius="0.1" length="0.2"/>',
    ],
)
def test_unknown_geometry_kind_is_dropped_saying_what_is_lost(tmp_path, geo):
    kind = geo[1:].split()[0]
    p = geometry_urdf(tmp_path, [geo])
    m, quirks = load_warning(p)
    assert m.links["arm"].collisions == [] and m.dof == 1
    assert len(quirks) == 1
    assert quirks[0].startswith(f"{p}: link 'arm' collision 0: geometry '{kind}' is not supported")
    assert "dropped (urdfdom drops it too)" in quirks[0]
    assert quirks[0].endswith("link 'arm' has no collision geometry left")
    # yourdfpy (the naive baseline, the FK reference) refuses unknown tags: it gets the
    # bytes without the dropped element
    assert _yourdfpy_reads(m) == {"base": 0, "arm": 0}
    # a link with other geometry keeps it, and the warning says so
    p2 = geometry_urdf(tmp_path, ['<box size="0.1 0.1 0.1"/>', geo])
    m2, quirks2 = load_warning(p2)
    assert [g.kind for g in m2.links["arm"].collisions] == ["box"]
    assert len(quirks2) == 1 and "collision 1:" in quirks2[0]
    assert quirks2[0].endswith("link 'arm' keeps 1 other collision element(s)")
    assert _yourdfpy_reads(m2) == {"base": 0, "arm": 1}


def test_mesh_scale_of_four_values_drops_the_visual_and_the_collision(tmp_path):
    """As in pybullet's racecar/racecar_differential.urdf: ``scale="1 1 1 1"``."""
    from cspace_ompl.bench.naive import NaiveChecker
    from cspace_ompl.collision import World

    mesh = ROBOTS / "arm7_description/meshes/hand.stl"
    bad = f'<mesh scale="1 1 1 1" filename="{mesh}"/>'
    p = geometry_urdf(tmp_path, [bad, '<sphere radius="0.05"/>'], visuals=[bad])
    m, quirks = load_warning(p, allow_absolute=True)
    assert [g.kind for g in m.links["arm"].collisions] == ["sphere"]
    assert len(quirks) == 2
    col = next(q for q in quirks if "collision 0" in q)
    vis = next(q for q in quirks if "visual 0" in q)
    assert "mesh scale '1 1 1 1' has 4 values, expected 3" in col
    assert col.endswith("link 'arm' keeps 1 other collision element(s)")
    assert "only drawn" in vis
    assert _yourdfpy_reads(m) == {"base": 0, "arm": 1}
    # the naive baseline builds from those bytes and agrees with the kept sphere
    naive = NaiveChecker(m, World([]))
    assert len(naive.objects) == 1


@pytest.mark.parametrize(
    ("geo", "why"),
    [
        ('<box size="1 2"/>', "box size '1 2' has 2 values, expected 3"),
        ('<box size="a b c"/>', "is not 3 numbers"),
        ("<box/>", "box size is missing"),
        ("<sphere/>", "sphere radius is missing"),
        ('<cylinder radius="nan" length="1"/>', "cylinder radius 'nan' is not finite"),
        ("<mesh/>", "mesh has no filename"),
        ("", "has no geometry"),
    ],
)
def test_collision_elements_urdfdom_cannot_parse_are_dropped(tmp_path, geo, why):
    p = geometry_urdf(tmp_path, [geo], visuals=[geo])
    m, quirks = load_warning(p)
    assert m.links["arm"].collisions == []
    col = [q for q in quirks if "collision 0" in q]
    vis = [q for q in quirks if "visual 0" in q]
    assert len(col) == 1 and len(vis) == 1 and len(quirks) == 2
    assert why in col[0] and col[0].endswith("link 'arm' has no collision geometry left")
    assert _yourdfpy_reads(m) == {"base": 0, "arm": 0}


def test_visual_elements_are_dropped_with_one_warning_per_file(tmp_path):
    p = geometry_urdf(tmp_path, ['<box size="0.1 0.1 0.1"/>'], visuals=["<plane/>"] * 3)
    m, quirks = load_warning(p)
    assert len(quirks) == 1 and "visual 0" in quirks[0] and "2 more like it" in quirks[0]
    assert len(m.links["arm"].collisions) == 1
    # what urdfdom keeps in a visual element (a zero box) is not ours to refuse
    p2 = geometry_urdf(tmp_path, ['<box size="0.1 0.1 0.1"/>'], visuals=['<box size="0 0 0"/>'])
    assert load_warning(p2)[1] == []


@pytest.mark.parametrize(
    ("limit", "value"), [('lower="0.3" upper="0.3"', 0.3), ("", 0.0), ('upper="0"', 0.0)]
)
def test_zero_width_joint_is_held(tmp_path, limit, value):
    two = joint(limit=limit) + joint("j2", parent="arm", child="tip", limit='lower="-1" upper="1"')
    p = urdf(tmp_path, two, links='<link name="tip"/>')
    m, quirks = load_warning(p)
    assert m.dof_joints == ["j2"] and m.topology == "I"
    assert len(quirks) == 1 and "zero width" in quirks[0] and f"held at {value:g}" in quirks[0]
    # the held angle is folded into the pose: the tip turns with it
    kin = Kinematics(m)
    tip = kin.link_poses(np.array([0.0]))[kin.link_index["tip"]]
    expected = np.array([[np.cos(value), -np.sin(value)], [np.sin(value), np.cos(value)]])
    np.testing.assert_allclose(tip[:2, :2], expected, atol=1e-12)
    # and planning on it is an ordinary 1-DoF problem, not an OMPL internal error
    res = co.plan(_checker(m), [-0.5], [0.5], seed=1, time=10.0)
    assert res.solved and res.length == pytest.approx(1.0, abs=1e-6)


def _checker(model):
    from cspace_ompl.collision import RobotChecker

    return RobotChecker(model)


def test_mimic_of_a_held_joint_is_held(tmp_path):
    j = joint(limit='lower="0.5" upper="0.5"') + joint(
        "j2", parent="arm", child="tip", extra='<mimic joint="j1" multiplier="2" offset="0.1"/>'
    )
    p = urdf(tmp_path, j, links='<link name="tip"/>')
    m, quirks = load_warning(p)
    assert m.dof == 0 and m.mimic_joints == []
    j2 = m.joint_by_name["j2"]
    assert j2.type == "fixed" and j2.held == pytest.approx(1.1)
    assert any("mimics 'j1', a fixed joint" in q for q in quirks)


def test_empty_package_name_is_resolved_against_the_roots(tmp_path):
    mesh_dir = tmp_path / "share" / "pkg" / "meshes"
    mesh_dir.mkdir(parents=True)
    (mesh_dir / "m.stl").write_bytes((ROBOTS / "arm7_description/meshes/hand.stl").read_bytes())
    geom = (
        "<collision><geometry><mesh filename='package:///pkg/meshes/m.stl'/></geometry></collision>"
    )
    links = f'<link name="a1">{geom}</link><link name="a2">{geom}</link>'
    j = joint() + joint("j2", parent="arm", child="a1") + joint("j3", parent="arm", child="a2")
    p = urdf(tmp_path, j, links=links)
    m, quirks = load_warning(p, package_roots=[tmp_path / "share"])
    assert m.links["a1"].collisions[0].filename == str((mesh_dir / "m.stl").resolve())
    assert len(quirks) == 1 and "empty package name" in quirks[0] and "1 more like it" in quirks[0]
    with pytest.raises(co.ModelError, match="climbs out"):
        bad = p.read_text().replace("package:///pkg/", "package:///../../")
        p.write_text(bad)
        load_robot(p, package_roots=[tmp_path / "share"])


@pytest.mark.parametrize("decl", ['\n\n<?xml version="1.0"?>\n', '<?xml version="0.0"?>\n'])
def test_xml_declaration_quirks(tmp_path, decl):
    p = urdf(tmp_path, joint(), decl=decl)
    m, quirks = load_warning(p)
    assert m.dof == 1 and len(quirks) == 1 and "XML declaration" in quirks[0]


@pytest.mark.parametrize("velocity", ["1e16", "5e4"])
def test_huge_velocity_means_no_velocity_limit(tmp_path, velocity):
    p = urdf(tmp_path, joint().replace("velocity='1'", f"velocity='{velocity}'"))
    m, quirks = load_warning(p)
    assert m.joint_by_name["j1"].velocity is None
    assert len(quirks) == 1 and f"velocity {velocity} beyond the 10000 cap" in quirks[0]


# -- SRDF ---------------------------------------------------------------------------------
def srdf(tmp_path, body: str) -> Path:
    p = tmp_path / "r.srdf"
    p.write_text(f'<?xml version="1.0"?>\n<robot name="arm7">{body}</robot>\n')
    return p


def test_srdf_group_state_without_group_is_skipped(tmp_path):
    p = srdf(
        tmp_path,
        '<group name="arm"><chain base_link="base_link" tip_link="link7"/></group>'
        '<group_state name="home"><joint name="joint1" value="0"/></group_state>'
        '<group_state name="up" group="arm"><joint name="joint1" value="0.5"/></group_state>',
    )
    with pytest.warns(co.QuirkWarning, match="group_state name='home'.*skipped") as rec:
        s = parse_srdf(p)
    assert len([w for w in rec if issubclass(w.category, co.QuirkWarning)]) == 1
    assert s.state("arm", "up") == {"joint1": 0.5}
    assert ("arm", "home") not in s.group_states


def test_srdf_names_the_urdf_lacks_are_reported_once(tmp_path):
    p = srdf(
        tmp_path,
        '<group name="arm"><joint name="joint1"/><joint name="elbow_of_another_robot"/></group>'
        '<disable_collisions link1="link1" link2="gripper_of_another_robot" reason="Never"/>'
        '<disable_collisions link1="link1" link2="link3" reason="Never"/>',
    )
    s = parse_srdf(p)
    model = load_robot(ROBOTS / "arm7.urdf")
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        assert s.group_joints("arm", model) == ["joint1"]
        s.group_joints("arm", model)  # the second use does not warn again
        fixed = s.for_model(model)
    quirks = [str(w.message) for w in rec if issubclass(w.category, co.QuirkWarning)]
    assert len(quirks) == 1
    assert "gripper_of_another_robot" in quirks[0] and "elbow_of_another_robot" in quirks[0]
    assert fixed.disabled == [("link1", "link3", "Never")]


def test_srdf_virtual_joint_on_a_missing_link_is_ignored(tmp_path):
    from cspace_ompl.scene import load_moveit_problem

    mbm = Path(__file__).resolve().parent / "data" / "mbm"
    srdf_text = (mbm / "arm7_fixed_fingers.srdf").read_text()
    p = tmp_path / "other.srdf"
    p.write_text(srdf_text.replace('child_link="link0"', 'child_link="base_of_another_robot"'))
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        scene = load_moveit_problem(
            mbm / "box_1.scene.yaml",
            mbm / "box_1.request.yaml",
            urdf=mbm / "arm7_fixed_fingers.urdf",
            srdf=p,
            package_roots=[ROBOTS],
        )
    quirks = [str(w.message) for w in rec if issubclass(w.category, co.QuirkWarning)]
    assert any(
        "virtual joint 'virtual_joint' attaches link 'base_of_another_robot'" in q for q in quirks
    )
    assert scene.model.virtual_joint is None and scene.model.topology == "I⁷"
