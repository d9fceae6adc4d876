"""Invariants of the timing coordinates and the blended path (hypothesis)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cspace_ompl.planning._timing import BlendedPath, TimingMap
from cspace_ompl.spaces import Spec, interval, se2, se3, so3, torus
from cspace_ompl.testing import config_error
from cspace_ompl.topology import rotation_angle

SEEDS = st.integers(0, 2**31 - 1)


def _waypoints(rng, n, m):
    steps = rng.normal(size=(n - 1, m)) * rng.uniform(0.05, 1.0, size=(n - 1, 1))
    return np.vstack([np.zeros(m), np.cumsum(steps, axis=0)])


@settings(max_examples=60, deadline=None)
@given(SEEDS, st.integers(2, 9), st.integers(1, 5))
def test_blended_path_is_c1_inside_the_hull_and_keeps_the_length(seed, n, m):
    rng = np.random.default_rng(seed)
    X = _waypoints(rng, n, m)
    alpha = rng.choice([0.0, 0.25, 1.0], size=n)
    path = BlendedPath(X, alpha)
    ell = np.linalg.norm(np.diff(X, axis=0), axis=1)
    assert abs(path.length - ell.sum()) < 1e-9
    x0, _, _ = path.evaluate([0.0])
    x1, _, _ = path.evaluate([path.length])
    np.testing.assert_allclose(x0[0], X[0], atol=1e-12)
    np.testing.assert_allclose(x1[0], X[-1], atol=1e-9)
    stops = set(np.round(path.stops, 9))
    for p in range(len(path.lengths) - 1):
        s = path.breaks[p + 1]
        left = path.evaluate([s], np.array([p]))
        right = path.evaluate([s], np.array([p + 1]))
        np.testing.assert_allclose(left[0], right[0], atol=1e-9)  # C0 everywhere
        if round(s, 9) not in stops:
            np.testing.assert_allclose(left[1], right[1], atol=1e-9)  # C1 but at stops
    s = np.linspace(0, path.length, 400)
    _, dX, _ = path.evaluate(s)
    assert np.all(np.linalg.norm(dX, axis=1) <= 1 + 1e-9)  # s is never slower than arc length
    # a blend stays within d |u_out - u_in| / 4 of its corner (the Bézier's deepest point)
    for p in np.nonzero(path.corner >= 0)[0]:
        k = path.corner[p]
        u_in = (X[k] - X[k - 1]) / ell[k - 1]
        u_out = (X[k + 1] - X[k]) / ell[k]
        mid, _, _ = path.evaluate([0.5 * (path.breaks[p] + path.breaks[p + 1])], np.array([p]))
        np.testing.assert_allclose(mid[0], X[k] + path.d[k] * (u_out - u_in) / 4, atol=1e-9)
        # the speed bound holds on the blend
        _, dp, _ = path.evaluate(
            np.linspace(path.breaks[p], path.breaks[p + 1], 50), np.full(50, p)
        )
        assert np.all(np.abs(dp) <= path.speed_bound()[p] + 1e-12)


@settings(max_examples=60, deadline=None)
@given(SEEDS, st.integers(2, 12))
def test_unwrapped_coordinates_follow_the_geodesic(seed, n):
    rng = np.random.default_rng(seed)
    spec = torus(2) * se2((-5, -5), (5, 5)) * interval("z", -1.0, 1.0)
    P = spec.sample(rng, n)
    X = TimingMap(spec).coords_from_path(P)
    np.testing.assert_array_equal(X[0], P[0])
    # every edge turns each angle by its shorter arc, and the values agree mod 2π
    assert np.all(np.abs(np.diff(X[:, spec.wrapped_mask], axis=0)) <= np.pi + 1e-12)
    assert np.max(config_error(spec, spec.wrap(X), P)) < 1e-9
    naive = TimingMap(spec, "naive").coords_from_path(P)
    assert np.all((naive[:, spec.wrapped_mask] >= 0) & (naive[:, spec.wrapped_mask] < 2 * np.pi))


@settings(max_examples=40, deadline=None)
@given(SEEDS, st.integers(2, 8))
def test_se3_rotation_coordinates_are_body_rotation_vectors(seed, n):
    rng = np.random.default_rng(seed)
    spec = Spec(se3((-2, -2, -2), (2, 2, 2)).components)
    P = spec.sample(rng, n)
    tmap = TimingMap(spec)
    X = tmap.coords_from_path(P)
    assert X.shape == (n, 6)  # x, y, z and 3 rotation coordinates: never 4 quaternion joints
    steps = np.linalg.norm(np.diff(X[:, 3:], axis=0), axis=1)
    np.testing.assert_allclose(steps, rotation_angle(P[:-1, 3:], P[1:, 3:]), atol=1e-9)
    # mapping back along each edge reproduces SLERP, and the waypoints exactly
    seg = np.arange(n - 1)
    lam = rng.uniform(size=n - 1)[:, None]
    Xm = X[:-1] + lam * (X[1:] - X[:-1])
    z = np.zeros_like(Xm)
    q, _, _ = tmap.configs(Xm, z, z, seg, X)
    ref = spec.interpolate(P[:-1], P[1:], lam[:, 0])
    assert np.max(config_error(spec, q, ref)) < 1e-9
    q_end, _, _ = tmap.configs(X[1:], z, z, seg, X)
    assert np.max(config_error(spec, q_end, P[1:])) < 1e-9


@settings(max_examples=30, deadline=None)
@given(SEEDS, st.integers(2, 6))
def test_so3_rotation_coordinates_are_body_rotation_vectors(seed, n):
    """A bare SO(3) factor (next to a joint) times like the SE(3) rotation."""
    rng = np.random.default_rng(seed)
    spec = so3("hand") * interval("j", -1, 1)
    P = spec.sample(rng, n)
    tmap = TimingMap(spec)
    X = tmap.coords_from_path(P)
    assert X.shape == (n, 4) and tmap.has_se3
    steps = np.linalg.norm(np.diff(X[:, :3], axis=0), axis=1)
    np.testing.assert_allclose(steps, rotation_angle(P[:-1, :4], P[1:, :4]), atol=1e-9)
    seg = np.arange(n - 1)
    lam = rng.uniform(size=n - 1)[:, None]
    Xm = X[:-1] + lam * (X[1:] - X[:-1])
    z = np.zeros_like(Xm)
    q, _, _ = tmap.configs(Xm, z, z, seg, X)
    assert np.max(config_error(spec, q, spec.interpolate(P[:-1], P[1:], lam[:, 0]))) < 1e-9
