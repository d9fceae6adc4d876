"""SE(2) and SE(3): group laws, matrix homomorphism and the two metric forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cspace_ompl import InputError
from cspace_ompl.testing import assert_angle_equal, assert_quaternion_equal
from cspace_ompl.topology import (
    check_box_bounds,
    in_box,
    matrix_from_se2,
    matrix_from_se3,
    random_in_box,
    random_se2,
    random_se3,
    rotation_angle,
    se2_compose,
    se2_distance,
    se2_from_matrix,
    se2_interpolate,
    se2_inverse,
    se3_compose,
    se3_distance,
    se3_from_matrix,
    se3_interpolate,
    se3_inverse,
)

seeds = st.integers(0, 2**32 - 1)


@given(seeds)
def test_se2_group_laws(seed):
    rng = np.random.default_rng(seed)
    a, b, c = random_se2(rng, (-5, 5), (-5, 5), 3)
    # associativity and inverse
    np.testing.assert_allclose(
        se2_compose(se2_compose(a, b), c)[:2], se2_compose(a, se2_compose(b, c))[:2], atol=1e-9
    )
    ident = se2_compose(a, se2_inverse(a))
    np.testing.assert_allclose(ident[:2], 0, atol=1e-12)
    assert_angle_equal(ident[2], 0.0, atol=1e-12)
    # the product is the matrix product (a homomorphism)
    np.testing.assert_allclose(
        matrix_from_se2(se2_compose(a, b)), matrix_from_se2(a) @ matrix_from_se2(b), atol=1e-12
    )
    back = se2_from_matrix(matrix_from_se2(a))
    np.testing.assert_allclose(back[:2], a[:2], atol=1e-12)
    assert_angle_equal(back[2], a[2], atol=1e-12)


def test_se2_product_formula():
    a = np.array([1.0, 2.0, np.pi / 2])
    b = np.array([3.0, 0.0, 0.5])
    # rotating (3, 0) by 90° gives (0, 3)
    np.testing.assert_allclose(se2_compose(a, b), [1.0, 5.0, np.pi / 2 + 0.5], atol=1e-12)


def test_se2_metric_forms():
    a = np.array([0.0, 0.0, 3.0])
    b = np.array([3.0, 4.0, -3.0])
    dth = 2 * np.pi - 6.0
    assert se2_distance(a, b, w=0.5) == pytest.approx(5.0 + 0.5 * dth)
    assert se2_distance(a, b, w=2.0, form="l2") == pytest.approx(np.sqrt(25 + (2 * dth) ** 2))
    with pytest.raises(InputError):
        se2_distance(a, b, form="l3")
    with pytest.raises(InputError):
        se2_distance(a, b, w=-1)


@given(seeds, st.floats(0, 1))
def test_se2_interpolation_splits_distance(seed, t):
    a, b = random_se2(np.random.default_rng(seed), (-5, 5), (-5, 5), 2)
    q = se2_interpolate(a, b, t)
    d = se2_distance(a, b, 0.7)
    assert se2_distance(a, q, 0.7) == pytest.approx(t * d, abs=1e-9)
    assert se2_distance(q, b, 0.7) == pytest.approx((1 - t) * d, abs=1e-9)
    curve = se2_interpolate(a, b, np.array([0.0, 1.0]))
    np.testing.assert_allclose(curve[0], a, atol=1e-12)


@given(seeds)
def test_se3_group_laws(seed):
    rng = np.random.default_rng(seed)
    a, b, c = random_se3(rng, [(-2, 2)] * 3, 3)
    lhs = se3_compose(se3_compose(a, b), c)
    rhs = se3_compose(a, se3_compose(b, c))
    np.testing.assert_allclose(lhs[:3], rhs[:3], atol=1e-9)
    assert_quaternion_equal(lhs[3:], rhs[3:], atol=1e-9)
    ident = se3_compose(a, se3_inverse(a))
    np.testing.assert_allclose(ident[:3], 0, atol=1e-9)
    assert_quaternion_equal(ident[3:], [0, 0, 0, 1], atol=1e-9)
    np.testing.assert_allclose(
        matrix_from_se3(se3_compose(a, b)), matrix_from_se3(a) @ matrix_from_se3(b), atol=1e-12
    )
    back = se3_from_matrix(matrix_from_se3(a))
    np.testing.assert_allclose(back[:3], a[:3])
    assert_quaternion_equal(back[3:], a[3:], atol=1e-12)


@given(seeds, st.floats(0, 1))
def test_se3_metric_and_interpolation(seed, t):
    a, b = random_se3(np.random.default_rng(seed), [(-2, 2)] * 3, 2)
    w = 0.3
    d = se3_distance(a, b, w)
    assert d == pytest.approx(np.linalg.norm(b[:3] - a[:3]) + w * rotation_angle(a[3:], b[3:]))
    q = se3_interpolate(a, b, t)
    assert se3_distance(a, q, w) == pytest.approx(t * d, abs=1e-8)
    assert se3_distance(q, b, w) == pytest.approx((1 - t) * d, abs=1e-8)
    l2 = se3_distance(a, b, w, form="l2")
    assert l2 <= d + 1e-12


def test_box_bounds():
    lo, hi = check_box_bounds([0, -1], [1, 1])
    assert in_box([0.5, 0.0], lo, hi) and not in_box([1.5, 0.0], lo, hi)
    np.testing.assert_array_equal(in_box([[0.5, 0], [2, 0]], lo, hi), [True, False])
    s = random_in_box(np.random.default_rng(0), lo, hi, 100)
    assert np.all(in_box(s, lo, hi))
    with pytest.raises(InputError, match="lower"):
        check_box_bounds([1, 0], [0, 1])
