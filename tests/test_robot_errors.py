"""Bad robot input gets a clear ModelError naming the file, the element and a fix."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.robot import load_robot, parse_srdf, resolve_resource

ROBOTS = Path(__file__).resolve().parents[1] / "robots"

GOOD_JOINT = """
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>"""


def write(tmp_path: Path, body: str, name: str = "robot.urdf", links=True) -> Path:
    link_xml = '<link name="base"/><link name="arm"/>' if links else ""
    text = f'<?xml version="1.0"?>\n<robot name="t">{link_xml}{body}</robot>\n'
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def expect(path, match, element=None, **kw):
    with pytest.raises(co.ModelError, match=match) as err:
        load_robot(path, **kw)
    e = err.value
    assert e.file == str(path)
    if element is not None:
        assert e.element == element
    assert e.hint  # every error says what to do
    return e


def test_good_minimal_robot_loads(tmp_path):
    m = load_robot(write(tmp_path, GOOD_JOINT))
    assert m.dof == 1 and m.topology == "I"


def test_malformed_xml_names_the_line(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text('<robot name="x">\n<link name="a">\n</robot>\n')
    e = expect(p, "malformed XML")
    assert e.element.startswith("line ")


def test_not_a_urdf(tmp_path):
    p = tmp_path / "x.urdf"
    p.write_text("<xacro:robot xmlns:xacro='x'/>")
    expect(p, "not <robot>")


def test_unknown_joint_type(tmp_path):
    e = expect(
        write(tmp_path, GOOD_JOINT.replace("revolute", "screw")),
        "type 'screw'",
        element="joint 'j1'",
    )
    assert "continuous" in e.hint and "floating" in e.hint


def test_unknown_geometry_is_dropped_not_refused(tmp_path):
    """urdfdom drops a collision element of an unknown kind: a warning, not an error
    (the leniency table; ``test_leniency.py`` checks the wording)."""
    body = GOOD_JOINT.replace('<link name="arm"/>', "")
    p = write(
        tmp_path,
        '<link name="base"/><link name="arm"><collision><geometry>'
        '<capsule radius="1" length="2"/></geometry></collision></link>' + body,
        links=False,
    )
    with pytest.warns(co.QuirkWarning, match="link 'arm' collision 0: geometry 'capsule'"):
        m = load_robot(p)
    assert m.links["arm"].collisions == []


def test_missing_mesh_file(tmp_path):
    p = write(
        tmp_path,
        '<link name="base"/><link name="arm"><collision><geometry>'
        '<mesh filename="meshes/nope.stl"/></geometry></collision></link>' + GOOD_JOINT,
        links=False,
    )
    expect(p, "mesh file 'meshes/nope.stl' not found", element="link 'arm' collision 0")
    p2 = write(
        tmp_path,
        '<link name="base"/><link name="arm"><collision><geometry>'
        '<mesh filename="package://pkg/meshes/nope.stl"/></geometry></collision></link>'
        + GOOD_JOINT,
        name="r2.urdf",
        links=False,
    )
    e = expect(p2, "not found", package_roots=[tmp_path])
    assert "package root" in e.hint


def test_mimic_cycle(tmp_path):
    body = """
  <link name="c"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="arm"/>
    <limit lower="-1" upper="1"/><mimic joint="b"/></joint>
  <joint name="b" type="revolute"><parent link="arm"/><child link="c"/>
    <limit lower="-1" upper="1"/><mimic joint="a"/></joint>"""
    expect(write(tmp_path, body), "mimic cycle: a -> b -> a")


@pytest.mark.parametrize(
    ("body", "match"),
    [
        (
            GOOD_JOINT.replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', ""),
            "needs a <limit>",
        ),
        (GOOD_JOINT.replace('xyz="0 0 0.1"', 'xyz="0 nan 0.1"'), "not finite"),
        (GOOD_JOINT.replace('xyz="0 0 0.1"', 'xyz="0 0"'), "has 2 values"),
        (GOOD_JOINT.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'), "zero vector"),
        (GOOD_JOINT.replace('link="arm"', 'link="ghost"'), "link 'ghost' does not exist"),
        (GOOD_JOINT.replace('<parent link="base"/>', ""), "<parent link=...> is missing"),
        (GOOD_JOINT + GOOD_JOINT, "joint name is used twice"),
        (GOOD_JOINT + GOOD_JOINT.replace('name="j1"', 'name="j2"'), "two parent joints"),
        ("", "2 root links"),
    ],
)
def test_structural_errors(tmp_path, body, match):
    e = expect(write(tmp_path, body), match)
    assert type(e) is co.ModelError  # never a private subclass (JSON prints error_type)


def test_kinematic_loop(tmp_path):
    body = GOOD_JOINT + GOOD_JOINT.replace('name="j1"', 'name="j2"').replace(
        '<parent link="base"/><child link="arm"/>', '<parent link="arm"/><child link="base"/>'
    )
    expect(write(tmp_path, body), "kinematic loop")


def test_sizes_without_meaning_are_refused(tmp_path):
    """What urdfdom keeps but no collision shape can be (urdfdom *drops* NaN and a wrong
    count of numbers, and so does this library: see ``test_leniency.py``)."""
    for geo, match in [
        ('<box size="1 -1 1"/>', "must be positive"),
        ('<sphere radius="0"/>', "must be positive"),
        ('<cylinder radius="-1" length="1"/>', "must be positive"),
        ('<mesh filename="m.stl" scale="1 0 1"/>', "has a zero"),
    ]:
        p = write(
            tmp_path,
            f'<link name="base"/><link name="arm"><collision><geometry>{geo}'
            f"</geometry></collision></link>" + GOOD_JOINT,
            links=False,
        )
        expect(p, match)


def test_duplicate_link(tmp_path):
    expect(
        write(tmp_path, '<link name="arm"/>' + GOOD_JOINT),
        "link name is used twice",
        element="link 'arm'",
    )


def test_missing_file():
    with pytest.raises(co.ModelError, match="does not exist"):
        load_robot("/no/such/robot.urdf")


def test_external_entity_is_refused_without_reading(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET")
    p = tmp_path / "xxe.urdf"
    p.write_text(
        f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY x SYSTEM "file://{secret}">]>\n'
        '<robot name="&x;"><link name="a"/></robot>\n'
    )
    e = expect(p, "declares XML entities")
    assert "TOP-SECRET" not in str(e)


def test_billion_laughs_is_refused_quickly(tmp_path):
    import time

    lol = "".join(f'<!ENTITY l{i} "' + f"&l{i - 1};" * 10 + '">' for i in range(1, 10))
    p = tmp_path / "bomb.urdf"
    p.write_text(
        f'<?xml version="1.0"?><!DOCTYPE r [<!ENTITY l0 "lol">{lol}]>'
        '<robot name="&l9;"><link name="a"/></robot>'
    )
    t = time.process_time()  # CPU time: a loaded machine does not stretch it
    expect(p, "declares XML entities")
    assert time.process_time() - t < 1.0  # 10^9 "lol"s would take minutes


def test_package_resolution_layouts_and_escapes(tmp_path):
    pkg = tmp_path / "roots" / "mypkg" / "meshes"
    pkg.mkdir(parents=True)
    (pkg / "m.stl").write_text("solid x\nendsolid x\n")
    urdf = tmp_path / "elsewhere" / "r.urdf"
    urdf.parent.mkdir()
    urdf.write_text("<robot/>")
    want = (pkg / "m.stl").resolve()
    # a root that contains the package folder (ROS_PACKAGE_PATH style)
    assert resolve_resource("package://mypkg/meshes/m.stl", urdf, [tmp_path / "roots"]) == want
    # a root that is the package folder itself
    assert (
        resolve_resource("package://mypkg/meshes/m.stl", urdf, [tmp_path / "roots" / "mypkg"])
        == want
    )
    with pytest.raises(co.ModelError, match="climbs out of its package"):
        resolve_resource("package://mypkg/../../../etc/passwd", urdf, [tmp_path / "roots"])
    with pytest.raises(co.ModelError, match="absolute mesh path"):
        resolve_resource(str(want), urdf, [])
    assert resolve_resource(str(want), urdf, [], allow_absolute=True) == want
    with pytest.raises(co.ModelError, match="absolute mesh path"):
        resolve_resource(f"file://{want}", urdf, [])
    with pytest.raises(co.ModelError, match="climbs out"):
        resolve_resource("../../../../etc/hostname", urdf, [])


def test_srdf_errors(tmp_path):
    p = tmp_path / "r.srdf"
    p.write_text('<robot name="r"><group name="arm"><chain base_link="link0"/></group></robot>')
    with pytest.warns(co.QuirkWarning, match="needs base_link and tip_link"):
        assert parse_srdf(p).groups == {"arm": []}  # skipped, as srdfdom skips it
    s = parse_srdf(ROBOTS / "arm7.srdf")
    m = load_robot(ROBOTS / "arm7.urdf")
    assert s.group_joints("arm", m) == [f"joint{i}" for i in range(1, 8)]
    with pytest.raises(co.ModelError, match="group 'legs' is not defined"):
        s.group_joints("legs", m)
    with pytest.raises(co.ModelError, match="has no state 'dance'"):
        s.state("arm", "dance")
    ready = s.state("arm", "ready")
    assert set(ready) == {f"joint{i}" for i in range(1, 8)}
    assert np.all(np.isfinite(list(ready.values())))


def test_absurd_magnitudes_are_refused(tmp_path):
    body = GOOD_JOINT.replace('xyz="0 0 0.1"', 'xyz="0 0 1e308"')
    e = expect(write(tmp_path, body), "larger than 10000")
    assert "max_coordinate" in e.hint
    from cspace_ompl import _limits

    _limits.set_limit("max_coordinate", 1e5)
    try:  # the cap is the max_coordinate limit: raising it lets the number through
        body = GOOD_JOINT.replace('xyz="0 0 0.1"', 'xyz="0 0 2e4"')
        assert load_robot(write(tmp_path, body, name="r2.urdf")).dof == 1
    finally:
        _limits.reset_limits()
