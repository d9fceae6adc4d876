"""Every shipped robot: topology, DoF, and batched FK against yourdfpy / the group products."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
import yourdfpy

import cspace_ompl as co
from cspace_ompl.robot import JointGroup, Kinematics, load_robot
from cspace_ompl.topology import matrix_from_se3

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
WS = [[-3.0, -3.0, -1.0], [3.0, 3.0, 2.0]]

EXPECTED = {
    "planar_2r.urdf": (2, "T²"),
    "planar_3r.urdf": (3, "T³"),
    "se2_lbody.urdf": (3, "SE(2)"),
    "free_flyer.urdf": (6, "SE(3)"),
    "mobile_manipulator.urdf": (7, "SE(2) × S¹ × I³"),
    "arm7.urdf": (8, "I⁸"),
    "arm7_mesh.urdf": (8, "I⁸"),
    "ur6.urdf": (6, "I⁶"),
    "ur6_continuous.urdf": (6, "T⁵ × I"),
}


def test_every_shipped_robot_is_listed():
    assert {p.name for p in ROBOTS.glob("*.urdf")} == set(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_topology_and_dof(name):
    model = load_robot(ROBOTS / name, workspace=WS)
    dof, topo = EXPECTED[name]
    assert model.dof == dof
    assert model.cspace_dim == dof
    assert model.topology == topo
    assert model.spec.dim == dof
    readme = (ROBOTS / "README.md").read_text()
    assert name in readme and topo in readme  # the README row is right too


def test_joint_table_rows():
    m = load_robot(ROBOTS / "mobile_manipulator.urdf", workspace=WS)
    rows = {r.name: r for r in m.joint_table()}
    assert rows["base"].subspace == "SE(2)" and rows["base"].wraps
    assert rows["base"].lower == [-3.0, -3.0] and rows["base"].upper == [3.0, 3.0]
    assert rows["wrist"].subspace == "S¹" and rows["wrist"].wraps
    assert rows["elbow"].subspace == "I" and not rows["elbow"].wraps
    arm = load_robot(ROBOTS / "arm7.urdf")
    rows = {r.name: r for r in arm.joint_table()}
    assert rows["finger_joint2"].subspace == "mimic(finger_joint1)"
    assert "finger_joint2" not in arm.dof_joints and arm.mimic_joints == ["finger_joint2"]


def yourdfpy_model(path: Path):
    return yourdfpy.URDF.load(
        str(path),
        build_scene_graph=True,
        load_meshes=False,
        filename_handler=lambda f: str(ROBOTS / f.replace("package://", "")),
    )


@pytest.mark.parametrize(
    "name",
    ["planar_2r.urdf", "planar_3r.urdf", "arm7.urdf", "arm7_mesh.urdf", "ur6.urdf",
     "ur6_continuous.urdf"],
)  # fmt: skip
def test_fk_matches_yourdfpy(name, rng):
    model = load_robot(ROBOTS / name)
    kin = Kinematics(model)
    ref = yourdfpy_model(ROBOTS / name)
    Q = model.spec.sample(rng, 25)
    poses = kin.link_poses(Q)
    assert poses.shape == (25, len(kin.link_names), 4, 4)
    worst = 0.0
    for q, P in zip(Q, poses):
        ref.update_cfg({n: q[i] for i, n in enumerate(model.dof_joints)})
        for li, link in enumerate(kin.link_names):
            worst = max(worst, np.abs(ref.get_transform(link, model.root) - P[li]).max())
    assert worst < 1e-9
    np.testing.assert_allclose(kin.link_poses(Q[3]), poses[3], atol=1e-15)  # single == batch


def test_free_flyer_fk_is_the_se3_element(rng):
    model = load_robot(ROBOTS / "free_flyer.urdf", workspace=WS)
    kin = Kinematics(model)
    j = model.joint_by_name["base"]
    Q = model.spec.sample(rng, 20)
    body = kin.link_pose(Q, "body")
    np.testing.assert_allclose(body, j.origin @ matrix_from_se3(Q), atol=1e-12)


def _planar_matrix(q):
    m = np.tile(np.eye(4), (len(q), 1, 1))
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    m[:, 0, 0], m[:, 0, 1], m[:, 1, 0], m[:, 1, 1] = c, -s, s, c
    m[:, 0, 3], m[:, 1, 3] = q[:, 0], q[:, 1]
    return m


@pytest.mark.parametrize("name", ["mobile_manipulator.urdf", "se2_lbody.urdf"])
def test_planar_base_fk_is_se2_product_composed_with_yourdfpy(name, rng):
    """yourdfpy treats the planar joint as fixed: compose the SE(2) element on top."""
    model = load_robot(ROBOTS / name, workspace=WS)
    kin = Kinematics(model)
    ref = yourdfpy_model(ROBOTS / name)
    base = model.joint_by_name["base"]
    Q = model.spec.sample(rng, 15)
    poses = kin.link_poses(Q)
    planar = _planar_matrix(Q[:, :3])
    from cspace_ompl.topology import matrix_from_se2, se2_compose

    # the planar part is the SE(2) group product, written as 3x3 matrices too
    np.testing.assert_allclose(
        matrix_from_se2(se2_compose(Q[0, :3], Q[1, :3])),
        matrix_from_se2(Q[0, :3]) @ matrix_from_se2(Q[1, :3]),
        atol=1e-12,
    )
    worst = 0.0
    for q, P, M in zip(Q, poses, planar):
        ref.update_cfg(
            {n: q[model.spec.slices[i]][0] for i, n in enumerate(model.dof_joints) if n != "base"}
        )
        for li, link in enumerate(kin.link_names):
            if link == model.root:
                continue
            t_ref = (
                base.origin @ M @ np.linalg.inv(base.origin) @ ref.get_transform(link, model.root)
            )
            worst = max(worst, np.abs(t_ref - P[li]).max())
    assert worst < 1e-9


def test_virtual_base_se3_and_se2(rng):
    fixed = load_robot(ROBOTS / "arm7.urdf")
    flyer = load_robot(ROBOTS / "arm7.urdf", base="se3", workspace=WS)
    assert flyer.topology == "SE(3) × I⁸" and flyer.dof == 14
    assert flyer.joints[0].virtual and flyer.joints[0].name == "base"
    rover = load_robot(ROBOTS / "arm7.urdf", base="se2", workspace=WS)
    assert rover.topology == "SE(2) × I⁸" and rover.dof == 11
    Q = flyer.spec.sample(rng, 10)
    P = Kinematics(flyer).link_poses(Q)
    P0 = Kinematics(fixed).link_poses(Q[:, 7:])
    T = matrix_from_se3(Q[:, :7])
    kin = Kinematics(flyer)
    for link in ("link0", "link4", "hand"):
        i, i0 = kin.link_index[link], Kinematics(fixed).link_index[link]
        np.testing.assert_allclose(P[:, i], T @ P0[:, i0], atol=1e-12)
    with pytest.raises(co.InputError, match="unknown base"):
        load_robot(ROBOTS / "arm7.urdf", base="se4")


def test_unbounded_planar_joint_needs_bounds():
    m = load_robot(ROBOTS / "mobile_manipulator.urdf")  # loads: the table needs no bounds
    assert m.unbounded == ["base"] and m.topology == "SE(2) × S¹ × I³"
    with pytest.raises(co.ModelError, match="unbounded translation") as err:
        _ = m.spec
    assert "bounds=" in err.value.hint and err.value.element == "joint 'base'"
    b = load_robot(ROBOTS / "mobile_manipulator.urdf", bounds={"base": [[-1, 1], [-2, 2]]})
    assert b.spec.components[0].lower == (-1.0, -2.0)
    with pytest.raises(co.ModelError, match="finite"):
        load_robot(ROBOTS / "free_flyer.urdf", bounds={"base": [[-1, 1], [-2, 2], [0, np.inf]]})


def test_groups_hold_other_joints(rng):
    m = load_robot(ROBOTS / "arm7.urdf")
    g = JointGroup(m, ["joint4", "joint2"], fixed={"joint1": 0.5, "finger_joint1": 0.02})
    assert g.joints == ["joint2", "joint4"]  # robot order
    assert g.spec.columns == ("joint2", "joint4")
    full = g.full_from_group([0.1, -1.0])
    assert full[0] == 0.5 and full[1] == 0.1 and full[3] == -1.0 and full[7] == 0.02
    np.testing.assert_array_equal(g.group_from_full(full), [0.1, -1.0])
    with pytest.raises(co.ModelError, match="joint 'elbow' does not exist") as err:
        JointGroup(m, ["joint1", "elbow"])
    assert "joint1" in err.value.hint
    with pytest.raises(co.ModelError, match="mimic of 'finger_joint1'"):
        JointGroup(m, ["finger_joint2"])
    with pytest.raises(co.ModelError, match="out of bounds"):
        JointGroup(m, ["joint2"], fixed={"joint1": 10.0})
    with pytest.raises(co.ModelError, match="unknown joint"):
        JointGroup(m, ["joint2"], fixed={"nope": 1.0})


def test_model_from_bytes_matches_yourdfpy_joint_list():
    for name in EXPECTED:
        m = load_robot(ROBOTS / name, workspace=WS)
        ref = yourdfpy.URDF.load(
            io.BytesIO(m._data.data), build_scene_graph=False, load_meshes=False
        )
        assert {j.name for j in ref.robot.joints} == {j.name for j in m.joints if not j.virtual}
        assert {(j.name, j.type) for j in ref.robot.joints} == {
            (j.name, j.type) for j in m.joints if not j.virtual
        }
