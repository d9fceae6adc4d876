"""The bare SO(3) component, and the hooks every component answers for itself."""

from __future__ import annotations

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.spaces import OmplSpace
from cspace_ompl.testing import assert_quaternion_equal
from cspace_ompl.topology import ompl_so3_distance, quaternion_from_euler, rotation_angle


def _qz(angle: float) -> np.ndarray:
    return np.array([0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2)])


def test_so3_spec_layout_and_notation():
    spec = co.so3("hand") * co.torus(2)
    assert spec.notation == "SO(3) × T²" and spec.ascii_notation == "SO(3) x T^2"
    assert spec.columns[:4] == ("hand.qx", "hand.qy", "hand.qz", "hand.qw")
    assert spec.dim == 5 and spec.n_coords == 6 and spec.n_naive == 5
    assert (co.se3() * co.so3() * co.se2(name="cart")).notation == "SE(3) × SE(2) × SO(3)"


def test_so3_distance_is_the_full_rotation_angle():
    spec = co.so3()
    rng = np.random.default_rng(5)
    A, B = spec.sample(rng, 500), spec.sample(rng, 500)
    d = spec.distance(A, B)
    np.testing.assert_allclose(d, rotation_angle(A, B), atol=1e-12)
    np.testing.assert_allclose(d, 2 * np.asarray(ompl_so3_distance(A, B)), atol=1e-9)
    assert spec.distance(_qz(0.0), _qz(0.8)) == pytest.approx(0.8, abs=1e-12)
    # q and -q are the same rotation
    assert spec.distance(_qz(0.3), -_qz(0.3)) == pytest.approx(0.0, abs=1e-7)
    assert spec.max_extent() == pytest.approx(np.pi)


def test_so3_ompl_space_matches_with_a_spec_weight():
    spec = co.Spec([co.SO3Component("r"), co.IntervalComponent("s", 0, 1)], [0.25, 1.0])
    osp = OmplSpace(spec)
    a, b = np.r_[_qz(0.0), 0.2], np.r_[_qz(1.2), 0.5]
    d = osp.space.distance(osp.state_from_config(a), osp.state_from_config(b))
    assert d == pytest.approx(0.25 * 1.2 + 0.3, abs=1e-12)
    # OMPL's half angle is doubled by the sub-space weight
    assert osp.space.getSubspaceWeight(0) == pytest.approx(0.5)


def test_so3_slerp_midpoint_and_naive_twin():
    spec = co.so3()
    a, b = _qz(-1.0), _qz(2.0)
    m = spec.interpolate(a, b, 0.5)
    assert_quaternion_equal(m, _qz(0.5), atol=1e-12)
    # the naive twin lerps roll-pitch-yaw: 0.9 rad about x and 0.9 about z is
    # not the geodesic, so its motion is longer than the rotation angle
    c = quaternion_from_euler([0.9, 0.0, 0.9])
    geo = spec.length(np.array([_qz(0.0), c]))
    naive = spec.length(np.array([_qz(0.0), c]), metric="naive")
    assert geo == pytest.approx(float(rotation_angle(_qz(0.0), c)), abs=1e-12)
    assert naive > geo + 1e-3
    back = spec.config_from_naive(spec.naive_from_config(c))
    assert_quaternion_equal(back, c, atol=1e-12)


def test_so3_refuses_a_zero_quaternion():
    with pytest.raises(co.InputError, match="zero quaternion for 'rot'"):
        co.so3().check_config([0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(np.linalg.norm(co.so3().check_config([0, 0, 0, 2.0])), 1.0)


def test_plan_on_so3_goes_around_a_forbidden_cap():
    """Rotating 2.4 rad about z with a forbidden band around half way: the path
    detours, every state and a dense re-check stay valid, and it is no shorter
    than the geodesic."""
    spec = co.so3()
    bad = _qz(1.2)

    def valid(q):
        return float(rotation_angle(q, bad)) > 0.35

    start, goal = _qz(0.0), _qz(2.4)
    res = co.plan(spec, start, goal, valid, planner="RRTConnect", seed=3, time=5.0)
    assert res.solved
    dense = spec.densify(res.path, 0.01)
    assert all(valid(q) for q in dense)
    assert res.length >= spec.distance(start, goal) - 1e-9
    assert_quaternion_equal(res.path[-1], goal, atol=1e-6)


@pytest.mark.parametrize(
    ("factory", "lo", "hi", "rest"),
    [
        (lambda: co.interval("j", -0.5, 2.0), [-0.5], [2.0], [0.0]),
        (lambda: co.interval("j", 0.5, 2.0), [0.5], [2.0], [0.5]),
        (lambda: co.circle("c"), [-np.inf], [np.inf], [0.0]),
        (lambda: co.se2((0, 1), (2, 3)), [0, 1, -np.inf], [2, 3, np.inf], [1, 2, 0]),
        (lambda: co.so3(), [-np.inf] * 4, [np.inf] * 4, [0, 0, 0, 1]),
        (
            lambda: co.se3((0, 0, 0), (2, 2, 4)),
            [0, 0, 0] + [-np.inf] * 4,
            [2, 2, 4] + [np.inf] * 4,
            [1, 1, 2, 0, 0, 0, 1],
        ),
    ],
)
def test_component_hooks(factory, lo, hi, rest):
    (comp,) = factory().components
    b = comp.coordinate_bounds()
    np.testing.assert_array_equal(b[0], lo)
    np.testing.assert_array_equal(b[1], hi)
    np.testing.assert_array_equal(comp.default_config(), rest)
    assert comp.motion_weights(0.7).shape == (comp.n_coords,)
    q = comp.sample(np.random.default_rng(0), 2)
    # the reach bound with unit weights is at least the distance moved in the metric
    w = np.ones(comp.n_coords)
    assert comp.reach_bound(q[0], q[1], w, "wrapped") >= 0.0
    if comp.quaternion_slice is None and comp.symbol != "SE(2)":
        assert comp.reach_bound(q[0], q[1], w, "wrapped") == pytest.approx(
            float(comp.distance(q[:1], q[1:], "wrapped")[0]), abs=1e-12
        )


def test_projection_axes_read_the_ompl_state():
    spec = co.se2((-2, -1), (2, 3)) * co.so3() * co.interval("s", 0, 2)
    for metric in ("wrapped", "naive"):
        osp = OmplSpace(spec, metric)
        q = np.r_[1.5, -0.5, 0.7, _qz(0.6), 1.25]
        st = osp.state_from_config(q)
        reals = osp.reals_from_config(q)
        got = []
        for k, comp in enumerate(spec.components):
            got += [(ax.kind, ax.get(st[k])) for ax in comp.projection_axes(metric == "naive")]
        kinds = [kind for kind, _ in got]
        assert kinds == ["translation", "translation", "angle"] + ["rotation"] * 3 + ["other"]
        values = [v for _, v in got]
        # translations, yaw and the slider read back the reals OMPL holds
        np.testing.assert_allclose(values[:3], reals[:3], atol=1e-12)
        assert values[-1] == pytest.approx(1.25)


def test_component_classes_have_only_their_long_names():
    """The short names (``Circle``, ``SE2``...) were never released: no alias remains."""
    for short in ("Circle", "Interval", "Box", "SE2", "SE3", "SO3"):
        for namespace in (co, co.spaces):
            with pytest.raises(AttributeError):
                getattr(namespace, short)
        assert getattr(co, f"{short}Component") is getattr(co.spaces, f"{short}Component")
    assert co.torus(1).components[0] == co.CircleComponent("q0")


@pytest.mark.parametrize(
    ("urdf", "kw"),
    [
        ("robots/free_flyer.urdf", {"workspace": [[-2, -2, -2], [2, 2, 2]]}),
        ("robots/mobile_manipulator.urdf", {"workspace": [[-3, -3, 0], [3, 3, 2]]}),
        ("robots/ur6_continuous.urdf", {}),
    ],
)
def test_spec_reach_bound_is_the_checkers_motion_bound(urdf, kw):
    """The components' reach bounds sum to the robot checker's edge bound (SE(3), SE(2),
    S¹ and interval joints; wrapped and naive)."""
    root = __import__("pathlib").Path(__file__).resolve().parents[1]
    model = co.load_robot(root / urdf, **kw)
    chk = co.RobotChecker(model, co.World(), mode="numpy")
    rng = np.random.default_rng(4)
    A, B = model.spec.sample(rng, 100), model.spec.sample(rng, 100)
    for metric in ("wrapped", "naive"):
        for a, b in zip(A, B):
            want = chk.motion_bound(a, b, metric)
            assert model.spec.reach_bound(a, b, chk._radii, metric) == pytest.approx(
                want, rel=1e-12, abs=1e-12
            )
    lo, hi = model.spec.coordinate_bounds()
    assert np.all(model.spec.in_bounds(np.clip(A, lo, hi)))
    np.testing.assert_array_equal(model.spec.default_config(), model.default_config())


def test_spec_projection_axes_read_the_reals_in_preference_order():
    spec = co.so3("r") * co.interval("s", 0, 2) * co.se2((-2, -1), (2, 3)) * co.circle("c")
    osp = OmplSpace(spec)
    q = np.r_[_qz(0.4), 1.5, 1.0, -0.5, 0.7, -2.0]
    st = osp.state_from_config(q)
    values = [get(st) for get, _ in spec.projection_axes()]
    # translation x, y; angles yaw, c; the slider; quaternion x, y, z
    np.testing.assert_allclose(values, [1.0, -0.5, 0.7, -2.0, 1.5, *_qz(0.4)[:3]], atol=1e-12)
    extents = [e for _, e in spec.projection_axes()]
    assert extents[:2] == [4.0, 4.0] and extents[4] == 2.0


def test_so3_plan_is_timed_and_exported_as_a_rotating_body(tmp_path):
    """plan -> trajectory -> MoveIt RobotTrajectory for a bare SO(3) body and a joint."""
    import yaml

    from cspace_ompl.planning import Limits
    from cspace_ompl.planning._timing import TimingMap
    from cspace_ompl.testing import trajectory_failures

    spec = co.so3("hand") * co.interval("slide", 0.0, 1.0)
    res = co.plan(spec, np.r_[_qz(0.0), 0.1], np.r_[_qz(2.0), 0.8], seed=2, time=2.0)
    assert res.solved
    coords = TimingMap(spec).coords
    assert [c for c, _ in coords] == ["hand.wx", "hand.wy", "hand.wz", "slide"]
    lim = Limits({c: 1.0 for c, _ in coords}, {c: 2.0 for c, _ in coords}, "test")
    tr = res.trajectory(limits=lim, dt=0.02)
    assert trajectory_failures(tr, res.path) == []
    np.testing.assert_allclose(np.linalg.norm(tr.q[:, :4], axis=1), 1.0, atol=1e-12)
    tr.write_moveit(tmp_path / "t.yaml")
    msg = yaml.safe_load((tmp_path / "t.yaml").read_text())
    assert msg["joint_trajectory"]["joint_names"] == ["slide"]
    multi = msg["multi_dof_joint_trajectory"]
    assert multi["joint_names"] == ["hand"]
    last = multi["points"][-1]["transforms"][0]
    assert last["translation"] == {"x": 0.0, "y": 0.0, "z": 0.0}
    q_last = [last["rotation"][k] for k in "xyzw"]
    assert_quaternion_equal(q_last, _qz(2.0), atol=1e-6)


def test_kpiece_plans_on_so3_through_the_components_projection():
    spec = co.so3() * co.interval("s", 0.0, 1.0)
    res = co.plan(spec, np.r_[_qz(0.0), 0.1], np.r_[_qz(2.0), 0.9], planner="KPIECE1", seed=1,
                  time=3.0)  # fmt: skip
    assert res.solved
    assert_quaternion_equal(res.path[-1][:4], _qz(2.0), atol=1e-5)
