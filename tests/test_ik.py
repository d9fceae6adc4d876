"""Inverse kinematics against independent forward kinematics (yourdfpy, group products)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yourdfpy

from cspace_ompl.cli import main
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.errors import InputError
from cspace_ompl.ik import PoseTarget, ik
from cspace_ompl.robot import Kinematics, load_robot
from cspace_ompl.topology import matrix_from_se3, rotation_angle

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
WS = [[-2.0, -2.0, -1.0], [2.0, 2.0, 2.0]]

# robot file -> (link, load_robot keywords)
ROUND_TRIP = {
    "planar_2r.urdf": ("tool", {}),
    "planar_3r.urdf": ("tool", {}),
    "se2_lbody.urdf": ("body", {"workspace": WS}),
    "free_flyer.urdf": ("body", {"workspace": WS}),
    "mobile_manipulator.urdf": ("gripper", {"workspace": WS}),
    "arm7.urdf": ("hand", {}),
    "arm7_mesh.urdf": ("hand", {}),
    "ur6.urdf": ("tool0", {}),
    "ur6_continuous.urdf": ("tool0", {}),
}


def _yourdfpy(name: str):
    return yourdfpy.URDF.load(
        str(ROBOTS / name),
        build_scene_graph=True,
        load_meshes=False,
        filename_handler=lambda f: str(ROBOTS / f.replace("package://", "")),
    )


def _se2_matrix(x, y, yaw):
    m = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:2, 3] = x, y
    return m


def reference_pose(name: str, model, ref, q_full: np.ndarray, link: str) -> np.ndarray:
    """The link pose under yourdfpy; planar/floating bases (which yourdfpy holds fixed)
    are composed on top as their SE(2)/SE(3) group elements."""
    base = np.eye(4)
    cfg = {}
    for comp, sl in zip(model.spec.components, model.spec.slices):
        j = model.joint_by_name[comp.name]
        v = q_full[sl]
        if j.type == "planar":
            base = j.origin @ _se2_matrix(*v) @ np.linalg.inv(j.origin)
        elif j.type == "floating":
            base = j.origin @ matrix_from_se3(v) @ np.linalg.inv(j.origin)
        else:
            cfg[comp.name] = float(v[0])
    ref.update_cfg(cfg)
    return base @ ref.get_transform(link, model.root)


def _pose_gap(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    from cspace_ompl.topology import quaternion_from_matrix

    ang = rotation_angle(quaternion_from_matrix(a[:3, :3]), quaternion_from_matrix(b[:3, :3]))
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3])), float(ang)


@pytest.mark.parametrize("name", sorted(ROUND_TRIP))
def test_round_trip_on_every_shipped_robot(name):
    link, kw = ROUND_TRIP[name]
    model = load_robot(ROBOTS / name, **kw)
    kin = Kinematics(model)
    ref = _yourdfpy(name)
    rng = np.random.default_rng(3)
    worst_p = worst_o = 0.0
    for k in range(12):
        q = model.spec.sample(rng)
        goal = kin.link_pose(q, link)
        res = ik(model, link, goal, rng=k)
        assert res.status == "solved", (name, k, res.best)
        sol = res.solutions[0]
        assert model.spec.in_bounds(sol.q[None])[0]
        got = reference_pose(name, model, ref, sol.q_full, link)
        dp, do = _pose_gap(got, goal)
        worst_p, worst_o = max(worst_p, dp), max(worst_o, do)
    assert worst_p <= 1e-3 and worst_o <= 0.01


def test_continuous_joint_across_the_seam_returns_the_wrapped_nearest():
    model = load_robot(ROBOTS / "ur6_continuous.urdf")
    kin = Kinematics(model)
    q_true = np.array([np.pi - 0.02, -1.0, 1.2, -0.5, np.pi - 0.01, 0.4])
    seed = q_true.copy()
    seed[0] = -np.pi + 0.03  # 0.05 away across the seam, 2π - 0.05 away as reals
    seed[4] = -np.pi + 0.02
    res = ik(model, "tool0", kin.link_pose(q_true, "tool0"), seed=seed, rng=0)
    assert res.success
    q = res.solutions[0].q
    assert np.all(q >= -np.pi) and np.all(q < np.pi)  # wrapped, no 2π spin
    assert model.spec.distance(q, q_true) < 1e-3
    assert model.spec.distance(q, seed) < 0.1


def test_two_pi_revolute_joint_returns_the_lift_nearest_the_seed():
    model = load_robot(ROBOTS / "ur6.urdf")
    kin = Kinematics(model)
    q_true = np.array([0.5, -1.0, 1.2, -0.5, 1.0, -0.4])
    seed = q_true.copy()
    seed[0] -= 2 * np.pi - 0.05  # near the lift of shoulder_pan 2π below
    seed[5] += 2 * np.pi - 0.05
    res = ik(model, "tool0", kin.link_pose(q_true, "tool0"), seed=seed, rng=0)
    assert res.success
    q = res.solutions[0].q
    np.testing.assert_allclose(q[0], 0.5 - 2 * np.pi, atol=1e-4)
    np.testing.assert_allclose(q[5], -0.4 + 2 * np.pi, atol=1e-4)
    np.testing.assert_allclose(q[1:5], q_true[1:5], atol=1e-4)


def test_unreachable_pose_is_a_result_not_an_exception():
    model = load_robot(ROBOTS / "arm7.urdf")
    res = ik(model, "hand", [3.0, 0.0, 0.5], restarts=10, rng=0)
    assert res.status == "unreachable" and not res.success and res.solutions == []
    assert res.q is None and res.attempts == 11
    assert res.best is not None and res.best.position_error > 2.0  # 3 m vs a ~1.2 m reach


def test_position_only_and_free_axis_and_per_axis_tolerances():
    model = load_robot(ROBOTS / "arm7.urdf")
    kin = Kinematics(model)
    q = np.array([0.3, 0.5, -0.2, -1.5, 0.4, 1.2, 0.3, 0.0])
    goal = kin.link_pose(q, "hand")
    res = ik(model, "hand", goal[:3, 3], rng=1, position_tolerance=1e-4)
    got = kin.link_pose(res.solutions[0].q_full, "hand")
    assert np.linalg.norm(got[:3, 3] - goal[:3, 3]) <= 1e-4

    # free rotation about the hand z axis: the z axes agree, the rest may differ
    turned = goal.copy()
    c, s = np.cos(1.0), np.sin(1.0)
    turned[:3, :3] = goal[:3, :3] @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    for kw in ({"free_axis": "z"}, {"orientation_tolerance": [0.01, 0.01, np.pi]}):
        res = ik(model, "hand", turned, rng=2, n_solutions=3, **kw)
        assert res.success and res.target.free_axis == "z"
        for sol in res.solutions:
            got = kin.link_pose(sol.q_full, "hand")
            assert np.linalg.norm(got[:3, 3] - goal[:3, 3]) <= 1e-3
            assert np.arccos(np.clip(got[:3, 2] @ goal[:3, 2], -1, 1)) <= 0.01

    # per-axis tolerances are checked per axis (rotation vector of R_tᵀ R)
    res = ik(model, "hand", goal, rng=3, orientation_tolerance=[0.02, 0.001, 0.3])
    sol = res.solutions[0]
    assert np.all(np.abs(sol.axis_errors) <= [0.02, 0.001, 0.3])


def test_several_distinct_solutions():
    model = load_robot(ROBOTS / "arm7.urdf")
    kin = Kinematics(model)
    q = np.array([0.3, 0.5, -0.2, -1.5, 0.4, 1.2, 0.3, 0.0])
    goal = kin.link_pose(q, "hand")
    res = ik(model, "hand", goal, rng=4, n_solutions=5)
    assert len(res.solutions) == 5
    Q = np.array([s.q for s in res.solutions])
    for i in range(5):
        dp, do = _pose_gap(kin.link_pose(Q[i], "hand"), goal)
        assert dp <= 1e-3 and do <= 0.01
        for j in range(i):
            assert model.spec.distance(Q[i], Q[j]) > 0.05
    # sorted by distance to the seed (the default configuration)
    d = model.spec.distance(Q, np.broadcast_to(model.default_config(), Q.shape))
    assert np.all(np.diff(d) >= -1e-12)


def test_mimic_follower_and_moving_frame():
    model = load_robot(ROBOTS / "arm7.urdf")
    kin = Kinematics(model)
    rng = np.random.default_rng(5)
    q = model.spec.sample(rng)
    # finger_right follows finger_joint1 through the mimic tag
    goal = kin.link_pose(q, "finger_right")
    res = ik(model, "finger_right", goal, rng=0)
    dp, do = _pose_gap(kin.link_pose(res.solutions[0].q_full, "finger_right"), goal)
    assert res.success and dp <= 1e-3 and do <= 0.01
    # the hand relative to link4, which moves with the group
    rel = np.linalg.inv(kin.link_pose(q, "link4")) @ kin.link_pose(q, "hand")
    res = ik(model, "hand", rel, frame="link4", rng=1, seed=np.zeros(8))
    P = kin.link_poses(res.solutions[0].q_full)
    got = np.linalg.inv(P[kin.link_index["link4"]]) @ P[kin.link_index["hand"]]
    dp, do = _pose_gap(got, rel)
    assert res.success and dp <= 1e-3 and do <= 0.01


def test_virtual_se3_base_with_arm():
    model = load_robot(ROBOTS / "arm7.urdf", base="se3", workspace=WS)
    kin = Kinematics(model)
    rng = np.random.default_rng(6)
    for k in range(5):
        q = model.spec.sample(rng)
        goal = kin.link_pose(q, "hand")
        res = ik(model, "hand", goal, rng=k)
        dp, do = _pose_gap(kin.link_pose(res.solutions[0].q_full, "hand"), goal)
        assert res.success and dp <= 1e-3 and do <= 0.01


def test_collision_filtering_through_the_checker():
    model = load_robot(ROBOTS / "arm7.urdf")
    kin = Kinematics(model)
    q = np.array([0.0, 0.6, 0.0, -1.2, 0.0, 1.6, 0.0, 0.02])
    goal = kin.link_pose(q, "hand")
    # a slab at z = 0.7 over the arm, where raised elbows go
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.0, 0.7]
    checker = RobotChecker(model, World([Obstacle("slab", "box", (2.0, 2.0, 0.1), pose)]))
    free = ik(checker, "hand", goal, rng=7, n_solutions=6)
    unfiltered = ik(checker, "hand", goal, rng=7, n_solutions=6, check_collision=False)
    assert free.success and all(s.collision_free for s in free.solutions)
    assert all(checker.is_valid(s.q) for s in free.solutions)
    assert all(s.collision_free is None for s in unfiltered.solutions)
    assert not all(checker.is_valid(s.q) for s in unfiltered.solutions)


def test_bad_input_is_a_clear_error():
    model = load_robot(ROBOTS / "arm7.urdf")
    with pytest.raises(InputError, match="not a link"):
        ik(model, "nope", [0.3, 0, 0.5])
    with pytest.raises(InputError, match="pose has shape"):
        ik(model, "hand", [0.3, 0.5])
    with pytest.raises(InputError, match="two or more axes free"):
        PoseTarget("hand", [0, 0, 0], [0, 0, 0, 1], orientation_tolerance=[4, 4, 0.1])


def test_cli_ik_json(capsys):
    rc = main(["ik", str(ROBOTS / "arm7.urdf"), "--link", "hand", "--xyz", "0.4", "0.1", "0.5",
               "--quat", "1", "0", "0", "0", "--json"])  # fmt: skip
    row = json.loads(capsys.readouterr().out)
    assert rc == 0 and row["status"] == "solved" and len(row["joint_names"]) == 8
    model = load_robot(ROBOTS / "arm7.urdf")
    got = Kinematics(model).link_pose(np.array(row["solutions"][0]["q"]), "hand")
    goal = np.diag([1.0, -1.0, -1.0, 1.0])  # quaternion (1, 0, 0, 0): π about x
    goal[:3, 3] = [0.4, 0.1, 0.5]
    dp, do = _pose_gap(got, goal)
    assert dp <= 1e-3 and do <= 0.01
    rc = main(["ik", str(ROBOTS / "arm7.urdf"), "--link", "hand", "--xyz", "3", "0", "0"])
    assert rc == 1 and "unreachable" in capsys.readouterr().out
    assert main(["ik", str(ROBOTS / "arm7.urdf"), "--link", "nope", "--xyz", "0", "0", "0"]) == 2


def test_co_ik_stays_callable_after_the_subpackage_is_imported():
    # plan() with a pose goal imports cspace_ompl.ik, which sets the attribute
    # cspace_ompl.ik to the subpackage: it must still solve like the function.
    import importlib

    import cspace_ompl as co

    importlib.import_module("cspace_ompl.ik._kernel")
    model = load_robot(ROBOTS / "arm7.urdf")
    res = co.ik(model, "hand", [0.4, 0.1, 0.5], rng=0)
    assert res.status == "solved" and res.solutions[0].position_error <= 1e-3
    with pytest.raises(co.CspaceError):
        co.ik(model, "no_such_link", [0.4, 0.1, 0.5])


def test_set_target_reuses_the_solver_and_matches_a_fresh_one():
    from cspace_ompl.ik import IkSolver
    from cspace_ompl.topology import quaternion_from_matrix

    model = load_robot(ROBOTS / "arm7.urdf")
    kin = Kinematics(model)
    ref = yourdfpy.URDF.load(str(ROBOTS / "arm7.urdf"), load_meshes=False)
    rng = np.random.default_rng(3)
    solver = None
    for link in ("hand", "hand", "link5"):  # the same link twice, then another chain
        q = model.spec.sample(rng)
        goal = kin.link_pose(q, link)
        target = PoseTarget(link, goal[:3, 3], quaternion_from_matrix(goal[:3, :3]))
        if solver is None:
            solver = IkSolver(model, target)
        else:
            solver.set_target(target)
        got = solver.solve(rng=np.random.default_rng(1))
        fresh = IkSolver(model, target).solve(rng=np.random.default_rng(1))
        assert got.success and np.allclose(got.q, fresh.q)
        ref.update_cfg(dict(zip(model.spec.columns, got.solutions[0].q_full)))
        pose = ref.get_transform(link, model.root)
        assert np.linalg.norm(pose[:3, 3] - goal[:3, 3]) <= 1e-3
    with pytest.raises(InputError):
        solver.set_target(PoseTarget("nope", [0.4, 0.0, 0.5]))


# -- red-team findings (issue 23) --------------------------------------------------------
def test_solutions_must_be_at_least_one(capsys):
    """``--solutions 0`` or ``-1`` used to mean 1: refused, before the URDF is read."""
    model = load_robot(ROBOTS / "arm7.urdf")
    for n in (0, -1, 1.5, True):
        with pytest.raises(InputError, match="n_solutions"):
            ik(model, "hand", [0.4, 0.1, 0.5], n_solutions=n)
    with pytest.raises(InputError, match="restarts"):
        ik(model, "hand", [0.4, 0.1, 0.5], restarts=-1)
    for n in ("0", "-1"):
        assert main(["ik", "no/such.urdf", "--link", "hand", "--xyz", "0.4", "0", "0.5",
                     "--solutions", n]) == 2  # fmt: skip
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"--solutions {n} must be at least 1" in err[0]


def test_huge_and_tiny_quaternions_are_directions():
    """[1e300, 1e300, 0, 0] was a "zero quaternion" with an overflow warning: it is the
    direction [1, 1, 0, 0], as is [1e-300, 1e-300, 0, 0]; only zero is refused."""
    import warnings

    unit = np.array([1.0, 1.0, 0.0, 0.0]) / np.sqrt(2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a numpy overflow or underflow warning fails
        for scale in (1e300, 1e-300, 1.0):
            t = PoseTarget("hand", [0.4, 0.1, 0.5], [scale, scale, 0.0, 0.0])
            np.testing.assert_allclose(t.orientation, unit, rtol=0, atol=1e-15)
            np.testing.assert_allclose(t.matrix[:3, :3] @ t.matrix[:3, :3].T, np.eye(3),
                                       atol=1e-12)  # fmt: skip
    with pytest.raises(InputError, match="quaternion is zero"):
        PoseTarget("hand", [0.4, 0.1, 0.5], [0.0, 0.0, 0.0, 0.0])


def test_cli_ik_with_a_huge_quaternion(capsys):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rc = main(["ik", str(ROBOTS / "arm7.urdf"), "--link", "hand", "--xyz", "0.4", "0.1",
                   "0.5", "--quat", "1e300", "0", "0", "0", "--json"])  # fmt: skip
    out = capsys.readouterr()
    assert rc == 0 and out.err == "", out.err
    model = load_robot(ROBOTS / "arm7.urdf")
    got = Kinematics(model).link_pose(np.array(json.loads(out.out)["solutions"][0]["q"]), "hand")
    goal = np.diag([1.0, -1.0, -1.0, 1.0])  # the direction (1, 0, 0, 0): π about x
    goal[:3, 3] = [0.4, 0.1, 0.5]
    dp, do = _pose_gap(got, goal)
    assert dp <= 1e-3 and do <= 0.01


def test_scene_quaternions_of_any_magnitude(tmp_path):
    """A scene obstacle's ``quat`` of 1e300 is normalised with one warning (its true
    norm), no numpy warning; the goal's too; zero is refused naming the key."""
    import warnings

    from cspace_ompl.errors import SceneError
    from cspace_ompl.scene import load_scene

    f = tmp_path / "q.yaml"
    start = "[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.0]"
    text = (
        f"robot: {{urdf: {ROBOTS / 'arm7.urdf'}}}\n"
        "obstacles:\n"
        "  - {name: b, type: box, size: [0.1, 0.1, 0.1],"
        " pose: {xyz: [1, 1, 1], quat: [1.0e300, 1.0e300, 0, 0]}}\n"
        f"queries:\n  - {{start: {start}, goal: {{link: hand, position: [0.4, 0, 0.5],"
        " orientation: [1.0e-300, 0, 0, 0]}}\n"
    )
    f.write_text(text)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = load_scene(f)
    msgs = [str(w.message) for w in caught]
    assert len(msgs) == 1 and "has norm 1.41421e+300; normalised" in msgs[0], msgs
    rot = np.asarray(scene.checker.world.obstacles[0].pose)[:3, :3]
    axis = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)  # [1, 1, 0, 0]/√2: π about x = y
    np.testing.assert_allclose(rot, 2.0 * np.outer(axis, axis) - np.eye(3), atol=1e-12)
    f.write_text(text.replace("[1.0e300, 1.0e300, 0, 0]", "[0, 0, 0, 0]"))
    with pytest.raises(SceneError, match=r"obstacles\[0\]\.pose\.quat: zero quaternion"):
        load_scene(f)
