"""S¹ and Tⁿ reference maths against brute-force definitions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cspace_ompl import InputError
from cspace_ompl.topology import (
    angle_difference,
    circle_distance,
    circle_interpolate,
    naive_angle,
    naive_circle_distance,
    torus_distance,
    torus_interpolate,
    torus_max_extent,
    unwrap_angles,
    wrap_angle,
)

angles = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
huge = st.floats(min_value=-1e300, max_value=1e300, allow_nan=False, allow_infinity=False)


def brute_circle_distance(a, b):
    """min over k of |a - b + 2πk|, the definition of the quotient metric."""
    k = np.arange(-3, 4)
    wa, wb = np.mod(a, 2 * np.pi), np.mod(b, 2 * np.pi)
    return np.min(np.abs(wa - wb + 2 * np.pi * k))


def test_wrap_range_and_known_values():
    w = wrap_angle([np.pi, -np.pi, 3 * np.pi, 2 * np.pi - 0.1, -1e-300, 0.0])
    np.testing.assert_allclose(w[:4], [-np.pi, -np.pi, -np.pi, -0.1], atol=1e-12)
    assert w[4] == -1e-300  # in-range values are returned bit for bit
    assert wrap_angle(0.5) == 0.5 and isinstance(wrap_angle(0.5), float)


@given(huge)
def test_wrap_any_real_lands_in_range(a):
    w = wrap_angle(a)
    assert -np.pi <= w < np.pi
    assert wrap_angle(w) == w  # idempotent


@given(angles, angles)
def test_distance_matches_quotient_definition(a, b):
    d = circle_distance(a, b)
    assert 0 <= d <= np.pi
    assert d == pytest.approx(brute_circle_distance(a, b), abs=1e-9)


def test_distance_across_seam():
    assert circle_distance(0.1, 2 * np.pi - 0.1) == pytest.approx(0.2, abs=1e-12)
    assert circle_distance(np.pi - 0.05, -np.pi + 0.05) == pytest.approx(0.1, abs=1e-12)
    assert naive_circle_distance(0.1, 2 * np.pi - 0.1) == pytest.approx(2 * np.pi - 0.2)


def test_huge_angles_still_work():
    a = 1e12 * 2 * np.pi + 0.3  # exact multiple is not representable: compare to own wrap
    assert circle_distance(a, wrap_angle(a)) == 0.0
    assert -np.pi <= wrap_angle(1e300) < np.pi


@given(angles, angles, st.floats(0, 1))
def test_interpolation_on_shorter_arc(a, b, t):
    q = circle_interpolate(a, b, t)
    d = circle_distance(a, b)
    assert circle_distance(a, q) == pytest.approx(t * d, abs=1e-7)
    assert circle_distance(q, b) == pytest.approx((1 - t) * d, abs=1e-7)


def test_interpolation_endpoints_and_direction():
    assert circle_interpolate(0.1, -0.1, 0.0) == pytest.approx(0.1)
    assert circle_interpolate(0.1, -0.1, 1.0) == pytest.approx(-0.1)
    # across ±π: from 3.0 to -3.0 goes up through π, not down through 0
    mid = circle_interpolate(3.0, -3.0, 0.5)
    assert abs(abs(mid) - np.pi) < 1e-12
    assert angle_difference(3.0, -3.0) == pytest.approx(2 * np.pi - 6.0)


def test_unwrap_removes_jumps():
    path = wrap_angle(np.linspace(2.5, 9.0, 40))  # crosses ±π twice when wrapped
    assert np.max(np.abs(np.diff(path))) > np.pi  # the wrapped view jumps
    u = unwrap_angles(path)
    assert np.max(np.abs(np.diff(u))) < 0.2
    np.testing.assert_allclose(u - u[0], np.linspace(2.5, 9.0, 40) - 2.5, atol=1e-12)
    # 2-D: per column
    both = np.stack([path, -path], axis=1)
    np.testing.assert_allclose(unwrap_angles(both)[:, 1], unwrap_angles(-path), atol=1e-12)


def test_torus_l1_l2_and_weights():
    a = np.array([0.1, 3.0, -2.0])
    b = np.array([-0.1, -3.0, 1.0])
    per = np.array([0.2, 2 * np.pi - 6.0, 3.0])
    assert torus_distance(a, b) == pytest.approx(per.sum())
    assert torus_distance(a, b, "l2") == pytest.approx(np.linalg.norm(per))
    w = [2.0, 1.0, 0.5]
    assert torus_distance(a, b, "l1", w) == pytest.approx(np.dot(w, per))
    # batch
    A = np.stack([a, b, a])
    np.testing.assert_allclose(torus_distance(A, b), [per.sum(), 0.0, per.sum()], atol=1e-12)
    assert torus_max_extent(3) == pytest.approx(3 * np.pi)
    assert torus_max_extent(3, "l2") == pytest.approx(np.pi * np.sqrt(3))


def test_torus_interpolate_batch_t():
    out = torus_interpolate([0.1, 3.0], [-0.1, -3.0], np.array([0.0, 0.5, 1.0]))
    assert out.shape == (3, 2)
    np.testing.assert_allclose(out[1, 0], 0.0, atol=1e-12)
    assert abs(abs(out[1, 1]) - np.pi) < 1e-12


def test_naive_angle_range():
    assert naive_angle(-0.1) == pytest.approx(2 * np.pi - 0.1)
    assert 0 <= naive_angle(-1e-300) < 2 * np.pi


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, "x"])
def test_bad_angles_raise_input_error(bad):
    with pytest.raises(InputError):
        wrap_angle(bad)
    with pytest.raises(InputError):
        circle_distance(0.0, bad)


def test_bad_norm_raises():
    with pytest.raises(InputError, match="norm"):
        torus_distance([0, 0], [1, 1], "l7")
