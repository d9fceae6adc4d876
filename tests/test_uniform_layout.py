"""The uniform-only OMPL layout (``OmplSpace(..., uniform_only=True)``: Interval
components as bounded ``TimeStateSpace``) is the same space as the default one for
every planner that only samples uniformly: the same metric, interpolation, extent,
bounds, state reads and ``sampleUniform`` draws, hence the same seeded tree."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import harness_specs

import cspace_ompl as co
from cspace_ompl._ompl import seed_ompl
from cspace_ompl.planning import _registry
from cspace_ompl.spaces import OmplSpace
from cspace_ompl.testing import config_error

SPECS = harness_specs()
CASES = [(name, metric) for name in SPECS for metric in ("wrapped", "naive")]
IDS = [f"{n}-{m}" for n, m in CASES]


def _pairs(spec, rng, n):
    A, B = spec.sample(rng, n), spec.sample(rng, n)
    keep = np.ones(n, dtype=bool)  # out of OMPL's SO(3) zero band (see test_spaces_harness)
    for comp, sl in zip(spec.components, spec.slices):
        qs = comp.quaternion_slice
        if qs is not None:
            angle = co.topology.rotation_angle(A[:, sl][:, qs], B[:, sl][:, qs])
            keep &= 0.5 * np.asarray(angle) > 1e-4
    return A[keep], B[keep]


@pytest.mark.parametrize(("name", "metric"), CASES, ids=IDS)
def test_same_metric_interpolation_bounds_and_reads(name, metric):
    spec = SPECS[name]
    fast, ref = OmplSpace(spec, metric, uniform_only=True), OmplSpace(spec, metric)
    fast.sanity_checks()
    rng = np.random.default_rng(11)
    A, B = _pairs(spec, rng, 400)
    T = rng.uniform(0, 1, len(A))
    s = [fast.space.allocState() for _ in range(3)]
    d, q = np.empty(len(A)), np.empty_like(A)
    for i, (a, b, t) in enumerate(zip(A, B, T)):
        fast.state_from_config(a, s[0])
        fast.state_from_config(b, s[1])
        d[i] = fast.space.distance(s[0], s[1])
        fast.space.interpolate(s[0], s[1], t, s[2])
        q[i] = fast.config_from_state(s[2])
        assert fast.space.satisfiesBounds(s[2])
        np.testing.assert_array_equal(fast.reals_from_state(s[0]), ref.reals_from_config(a))
    np.testing.assert_allclose(d, spec.distance(A, B, metric), rtol=0, atol=1e-9)
    assert np.max(config_error(spec, q, spec.interpolate(A, B, T, metric))) < 1e-9
    assert fast.space.getMaximumExtent() == pytest.approx(ref.space.getMaximumExtent(), abs=1e-12)
    # an interval outside its bounds is outside them in both layouts
    if any(type(c) is co.IntervalComponent for c in spec.components):
        bad = A[0].copy()
        j = next(k for k, c in enumerate(spec.components) if type(c) is co.IntervalComponent)
        bad[spec.slices[j]] = spec.components[j].upper + 0.5
        fast.state_from_config(bad, s[0])
        assert not fast.space.satisfiesBounds(s[0])


@pytest.mark.parametrize("name", ["I2", "SE2xS1xI3", "SE3xT2xI4"])
def test_same_uniform_draws(name):
    spec = SPECS[name]
    draws = []
    for uniform_only in (False, True):
        osp = OmplSpace(spec, "wrapped", uniform_only=uniform_only)
        seed_ompl(5)
        sampler = osp.space.allocDefaultStateSampler()
        state = osp.space.allocState()
        out = []
        for _ in range(200):
            sampler.sampleUniform(state)
            out.append(osp.config_from_state(state))
        draws.append(np.array(out))
    np.testing.assert_array_equal(draws[0], draws[1])
    assert spec.in_bounds(draws[1]).all()
    assert np.ptp(draws[1], axis=0).min() > 0.25  # real draws, not a constant


def _walls(q) -> bool:
    """Two walls across a 4-D box with a slot each (a path must thread both)."""
    x, y = q[0], q[1]
    if abs(x + 0.5) < 0.05 and abs(y - 0.6) > 0.15:
        return False
    return not (abs(x - 0.5) < 0.05 and abs(y + 0.6) > 0.15)


@pytest.mark.parametrize("planner", ["RRTConnect", "RRT"])
def test_seeded_plan_is_the_same_in_both_layouts(planner, monkeypatch):
    spec = co.Spec([co.IntervalComponent(f"j{i}", -1.0, 1.0) for i in range(4)])
    info = _registry.PLANNERS[planner]
    assert info.uniform_only
    start, goal = [-0.9, 0.0, 0.3, -0.3], [0.9, 0.0, -0.3, 0.3]
    res = {}
    for flag in (False, True):
        flagged = dataclasses.replace(info, uniform_only=flag)
        monkeypatch.setitem(_registry.PLANNERS, planner, flagged)
        res[flag] = co.plan(spec, start, goal, _walls, planner=planner, time=5.0, seed=3,
                            simplify=False)  # fmt: skip
    a, b = res[False], res[True]
    assert a.solved and b.solved
    assert (a.validity_checks, a.motion_checks) == (b.validity_checks, b.motion_checks)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.validity_checks > 50  # the walls made the planner work
    dense = spec.densify(b.path, 0.005)
    assert all(_walls(q) for q in dense)


def test_only_uniform_planners_get_the_layout():
    flagged = sorted(n for n, i in _registry.PLANNERS.items() if i.uniform_only)
    assert flagged == ["RRT", "RRTConnect"]  # KPIECE, EST, SBL, PRM use sampleUniformNear


def test_plan_builds_the_layout_for_uniform_planners_only(monkeypatch):
    from cspace_ompl.spaces import _ompl_space

    seen = []
    init = _ompl_space.OmplSpace.__init__

    def spy(self, spec, metric="wrapped", *, uniform_only=False):
        seen.append(uniform_only)
        init(self, spec, metric, uniform_only=uniform_only)
        if uniform_only:  # the intervals really are TimeStateSpaces
            assert "Time" in type(self.space.getSubspace(0)).__name__

    monkeypatch.setattr(_ompl_space.OmplSpace, "__init__", spy)
    spec = co.Spec([co.IntervalComponent(f"j{i}", -1.0, 1.0) for i in range(2)])
    for planner in ("RRTConnect", "KPIECE1", "RRT"):
        assert co.plan(spec, [-0.5, 0], [0.5, 0], planner=planner, time=1.0, seed=1).solved
    assert seen == [True, False, True]
