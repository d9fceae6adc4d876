"""One harness, run on every space: OMPL's own checks, agreement with the numpy
reference, metric axioms, interpolation and bounds, for both metrics."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import harness_specs
from hypothesis import given
from hypothesis import strategies as st

import cspace_ompl as co
from cspace_ompl.spaces import OmplSpace
from cspace_ompl.testing import config_error

SPECS = harness_specs()
CASES = [(name, metric) for name in SPECS for metric in ("wrapped", "naive")]
IDS = [f"{n}-{m}" for n, m in CASES]
seeds = st.integers(0, 2**32 - 1)
_SPACES: dict = {}


def ompl_space(name: str, metric: str) -> OmplSpace:
    key = (name, metric)
    if key not in _SPACES:
        _SPACES[key] = OmplSpace(SPECS[name], metric)
    return _SPACES[key]


@pytest.fixture(scope="module", autouse=True)
def _release_spaces():
    yield
    _SPACES.clear()  # no OMPL objects alive at interpreter exit


def keep_out_of_so3_band(spec, A, B):
    """Drop pairs whose rotation is inside OMPL's SO(3) zero band (half-angle < 1e-4)."""
    keep = np.ones(len(A), dtype=bool)
    for comp, sl in zip(spec.components, spec.slices):
        qs = comp.quaternion_slice
        if qs is not None:
            qa, qb = A[:, sl][:, qs], B[:, sl][:, qs]
            keep &= 0.5 * np.asarray(co.topology.rotation_angle(qa, qb)) > 1e-4
    return A[keep], B[keep]


@pytest.mark.smoke(reason="OMPL's StateSpace::sanityChecks raises on a failed axiom (no value)")
@pytest.mark.parametrize(("name", "metric"), CASES, ids=IDS)
def test_ompl_sanity_checks(name, metric):
    ompl_space(name, metric).sanity_checks()


@pytest.mark.parametrize(("name", "metric"), CASES, ids=IDS)
def test_distance_and_interpolation_agree_with_numpy(name, metric):
    spec, osp = SPECS[name], ompl_space(name, metric)
    rng = np.random.default_rng(7)
    A, B = keep_out_of_so3_band(spec, spec.sample(rng, 1200), spec.sample(rng, 1200))
    assert len(A) >= 1000
    T = rng.uniform(0, 1, len(A))
    s1, s2, s3 = (osp.space.allocState() for _ in range(3))
    d_ompl, q_ompl = np.empty(len(A)), np.empty_like(A)
    for i, (a, b, t) in enumerate(zip(A, B, T)):
        osp.state_from_config(a, s1)
        osp.state_from_config(b, s2)
        d_ompl[i] = osp.space.distance(s1, s2)
        osp.space.interpolate(s1, s2, t, s3)
        q_ompl[i] = osp.config_from_state(s3)
    np.testing.assert_allclose(d_ompl, spec.distance(A, B, metric), rtol=0, atol=1e-9)
    assert np.max(config_error(spec, q_ompl, spec.interpolate(A, B, T, metric))) < 1e-9
    assert osp.space.getMaximumExtent() == pytest.approx(spec.max_extent(metric), abs=1e-12)


@pytest.mark.parametrize(("name", "metric"), CASES, ids=IDS)
def test_state_round_trip_and_bounds(name, metric):
    spec, osp = SPECS[name], ompl_space(name, metric)
    rng = np.random.default_rng(3)
    Q = spec.sample(rng, 200)
    assert np.all(spec.in_bounds(Q))
    state = osp.space.allocState()
    sampler = osp.space.allocDefaultStateSampler()
    for q in Q:
        osp.state_from_config(q, state)
        assert config_error(spec, osp.config_from_state(state), q) < 1e-12
        assert osp.space.satisfiesBounds(state)
        sampler.sampleUniform(state)  # OMPL's own samples are inside our bounds
        assert spec.in_bounds(osp.config_from_state(state), tol=1e-12)


@pytest.mark.parametrize(("name", "metric"), CASES, ids=IDS)
@given(seed=seeds)
def test_metric_axioms(name, metric, seed):
    """Identity, symmetry, triangle inequality, extent bound; for numpy and OMPL."""
    spec, osp = SPECS[name], ompl_space(name, metric)
    rng = np.random.default_rng(seed)
    a, b, c = spec.sample(rng, 3)
    ext = spec.max_extent(metric)
    sa, sb, sc = (osp.state_from_config(q) for q in (a, b, c))
    for dist in (
        lambda x, y, sx, sy: spec.distance(x, y, metric),
        lambda x, y, sx, sy: osp.space.distance(sx, sy),
    ):
        dab, dba = dist(a, b, sa, sb), dist(b, a, sb, sa)
        dac, dbc = dist(a, c, sa, sc), dist(b, c, sb, sc)
        assert dist(a, a, sa, sa) == pytest.approx(0.0, abs=1e-12)
        assert dab == pytest.approx(dba, abs=1e-12)
        assert dac <= dab + dbc + 1e-9
        assert 0 <= dab <= ext + 1e-9


@pytest.mark.parametrize(("name", "metric"), CASES, ids=IDS)
@given(seed=seeds)
def test_interpolation_endpoints_and_midpoint(name, metric, seed):
    spec = SPECS[name]
    a, b = spec.sample(np.random.default_rng(seed), 2)
    assert config_error(spec, spec.interpolate(a, b, 0.0, metric), a) < 1e-9
    assert config_error(spec, spec.interpolate(a, b, 1.0, metric), b) < 1e-9
    m = spec.interpolate(a, b, 0.5, metric)
    assert spec.distance(a, m, metric) == pytest.approx(spec.distance(m, b, metric), abs=1e-9)


@pytest.mark.parametrize(("name", "metric"), CASES, ids=IDS)
def test_densify_respects_resolution_and_keeps_length(name, metric):
    spec = SPECS[name]
    path = spec.sample(np.random.default_rng(11), 5)
    dense = spec.densify(path, 0.05, metric)
    steps = np.atleast_1d(spec.distance(dense[:-1], dense[1:], metric))
    assert steps.max() <= 0.05 + 1e-9
    assert config_error(spec, dense[0], path[0]) < 1e-12
    assert config_error(spec, dense[-1], path[-1]) < 1e-12
    if metric == "wrapped":  # geodesic subdivision keeps the length
        assert spec.length(dense) == pytest.approx(spec.length(path), rel=1e-9)


def test_documented_conventions_exactly():
    """SO(3) half angle, SE(3) weight 2w, SE(2) weight w, compound = weighted sum."""
    from cspace_ompl._ompl import ob

    q1 = np.array([0.0, 0.0, 0.0, 1.0])
    q2 = np.array([0.0, 0.0, np.sin(0.4), np.cos(0.4)])  # rotation by 0.8 rad about z
    so3 = ob.SO3StateSpace()
    s1, s2 = so3.allocState(), so3.allocState()
    for s, q in ((s1, q1), (s2, q2)):
        s.x, s.y, s.z, s.w = q
    assert so3.distance(s1, s2) == pytest.approx(0.4, abs=1e-12)  # half of 0.8

    spec = co.se3(rot_weight=0.3)
    osp = OmplSpace(spec)
    a, b = np.r_[0, 0, 0, q1], np.r_[0.3, 0.4, 0, q2]
    d = osp.space.distance(osp.state_from_config(a), osp.state_from_config(b))
    assert d == pytest.approx(0.5 + 0.3 * 0.8, abs=1e-12)
    assert osp.space.getSubspace(0).getSubspaceWeight(1) == pytest.approx(0.6)

    spec2 = co.se2(rot_weight=0.25)
    osp2 = OmplSpace(spec2)
    d2 = osp2.space.distance(
        osp2.state_from_config([0, 0, 3.0]), osp2.state_from_config([0.6, 0.8, -3.0])
    )
    assert d2 == pytest.approx(1.0 + 0.25 * (2 * np.pi - 6.0), abs=1e-12)

    spec3 = co.Spec([co.CircleComponent("a"), co.IntervalComponent("b", -1, 1)], weights=[2.0, 3.0])
    osp3 = OmplSpace(spec3)
    d3 = osp3.space.distance(
        osp3.state_from_config([3.0, 0.0]), osp3.state_from_config([-3.0, 0.5])
    )
    assert d3 == pytest.approx(2.0 * (2 * np.pi - 6.0) + 3.0 * 0.5, abs=1e-12)


def test_ompl_so3_zero_band():
    """OMPL's SO(3) distance is 0 below a half-angle of ~4.47e-5; ours is not."""
    from cspace_ompl._ompl import ob

    so3 = ob.SO3StateSpace()
    s1, s2 = so3.allocState(), so3.allocState()
    s1.x, s1.y, s1.z, s1.w = 0.0, 0.0, 0.0, 1.0
    for half, inside in ((1e-5, True), (4.4e-5, True), (4.6e-5, False), (1e-4, False)):
        s2.x, s2.y, s2.z, s2.w = 0.0, 0.0, np.sin(half), np.cos(half)
        d = so3.distance(s1, s2)
        if inside:
            assert d == 0.0
        else:
            assert d == pytest.approx(half, rel=1e-3)
        ref = co.topology.ompl_so3_distance([0, 0, 0, 1.0], [0, 0, np.sin(half), np.cos(half)])
        assert ref == pytest.approx(half, rel=1e-9)
    assert np.sqrt(2 * co.topology.OMPL_SO3_ZERO_BAND) == pytest.approx(4.47e-5, rel=1e-2)


def test_wrapped_inputs_are_accepted_not_refused():
    spec = co.torus(2)
    osp = OmplSpace(spec)
    state = osp.state_from_config([2 * np.pi - 0.1, 7 * np.pi])
    assert osp.space.satisfiesBounds(state)
    np.testing.assert_allclose(osp.config_from_state(state), [-0.1, -np.pi], atol=1e-12)
    q = spec.check_config([2 * np.pi - 0.1, 100.0])
    assert -np.pi <= q[1] < np.pi


def test_labelled_columns_and_notation():
    spec = SPECS["SE3xT2xI4"]
    assert spec.notation == "SE(3) × T² × I⁴"
    assert spec.ascii_notation == "SE(3) x T^2 x I^4"
    assert spec.columns[:7] == (
        "base.x",
        "base.y",
        "base.z",
        "base.qx",
        "base.qy",
        "base.qz",
        "base.qw",
    )
    assert spec.columns[7:9] == ("q0", "q1")
    assert spec.dim == 12 and spec.n_coords == 13
    assert SPECS["SE2xS1xI3"].notation == "SE(2) × S¹ × I³"
    assert co.Spec([co.SE3Component("a"), co.SE3Component("b")]).notation == "SE(3)²"


def test_bad_specs_and_configs_raise():
    with pytest.raises(co.InputError, match="at least one"):
        co.Spec([])
    with pytest.raises(co.InputError, match="duplicate"):
        co.Spec([co.CircleComponent("a"), co.CircleComponent("a")])
    with pytest.raises(co.InputError, match="lower bound"):
        co.interval("x", 1.0, 0.0)
    with pytest.raises(co.InputError, match="finite"):
        co.se2((-np.inf, 0), (1, 1))
    spec = co.torus(2) * co.interval("s", 0, 1)
    with pytest.raises(co.InputError, match="shape"):
        spec.check_config([0.0, 0.0])
    with pytest.raises(co.InputError, match="'q1'"):
        spec.check_config([0.0, np.nan, 0.5])
    with pytest.raises(co.InputError, match="'s' = 2 is outside"):
        spec.check_config([0.0, 0.0, 2.0])
    with pytest.raises(co.InputError, match="zero quaternion"):
        co.se3().check_config([0, 0, 0, 0, 0, 0, 0])
