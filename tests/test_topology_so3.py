"""SO(3): quaternions, bi-invariant distance, SLERP, Shoemake sampling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from cspace_ompl import InputError
from cspace_ompl.testing import assert_quaternion_equal
from cspace_ompl.topology import (
    euler_from_quaternion,
    euler_lerp,
    matrix_from_quaternion,
    ompl_so3_distance,
    quaternion_canonical,
    quaternion_from_euler,
    quaternion_from_matrix,
    quaternion_multiply,
    quaternion_normalize,
    quaternion_slerp,
    random_quaternions,
    rotation_angle,
)

seeds = st.integers(0, 2**32 - 1)


def trace_angle(q1, q2):
    """The textbook form arccos((tr(R1ᵀR2) - 1)/2)."""
    r = matrix_from_quaternion(q1).T @ matrix_from_quaternion(q2)
    return np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))


def axis_angle(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([axis * np.sin(angle / 2), [np.cos(angle / 2)]])


@given(seeds)
def test_distance_equals_trace_formula_and_dot_formula(seed):
    q1, q2 = random_quaternions(np.random.default_rng(seed), 2)
    d = rotation_angle(q1, q2)
    assert 0 <= d <= np.pi
    assert d == pytest.approx(trace_angle(q1, q2), abs=1e-6)
    assert d == pytest.approx(2 * np.arccos(min(1.0, abs(np.dot(q1, q2)))), abs=1e-6)
    assert ompl_so3_distance(q1, q2) == pytest.approx(d / 2, abs=1e-15)
    # sign of either quaternion does not matter, and the metric is bi-invariant
    assert rotation_angle(-q1, q2) == pytest.approx(d, abs=1e-12)
    g = random_quaternions(np.random.default_rng(seed + 1))
    left = rotation_angle(quaternion_multiply(g, q1), quaternion_multiply(g, q2))
    right = rotation_angle(quaternion_multiply(q1, g), quaternion_multiply(q2, g))
    assert left == pytest.approx(d, abs=1e-9) and right == pytest.approx(d, abs=1e-9)


def test_distance_is_stable_for_tiny_angles():
    q1 = axis_angle([1, 2, 3], 0.0)
    for angle in (1e-12, 1e-9, 1e-6):
        q2 = axis_angle([1, 2, 3], angle)
        assert rotation_angle(q1, q2) == pytest.approx(angle, rel=1e-6)
    # the acos form loses it completely at 1e-9
    assert 2 * np.arccos(min(1.0, abs(np.dot(q1, axis_angle([1, 2, 3], 1e-9))))) == 0.0


def test_canonical_sign():
    q = quaternion_canonical([[0, 0, 0, -1], [0.0, -1, 0, 0.0], [1, 2, 3, -4]])
    assert q[0, 3] == 1.0
    assert q[1, 1] == 1.0  # w == 0: first non-zero of x, y, z made positive
    assert q[2, 3] > 0 and np.linalg.norm(q[2]) == pytest.approx(1.0)


def test_normalize_denormal_and_zero():
    q = quaternion_normalize([1e-310, 0, 0, 1e-310])
    np.testing.assert_allclose(q, [np.sqrt(0.5), 0, 0, np.sqrt(0.5)])
    with pytest.raises(InputError, match="zero quaternion"):
        quaternion_normalize([0, 0, 0, 0])
    with pytest.raises(InputError):
        quaternion_normalize([np.nan, 0, 0, 1])


@given(seeds)
def test_matrix_round_trip(seed):
    q = random_quaternions(np.random.default_rng(seed), 8)
    m = matrix_from_quaternion(q)
    np.testing.assert_allclose(
        m @ np.swapaxes(m, 1, 2), np.broadcast_to(np.eye(3), m.shape), atol=1e-12
    )
    assert_quaternion_equal(quaternion_from_matrix(m), q, atol=1e-12)


def test_matrix_round_trip_near_pi_rotations():
    # w ≈ 0: Shepperd's method must pick another pivot
    for axis in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]):
        q = axis_angle(axis, np.pi - 1e-9)
        assert_quaternion_equal(quaternion_from_matrix(matrix_from_quaternion(q)), q, atol=1e-9)


def test_euler_round_trip_and_convention():
    rpy = np.array([0.3, -0.4, 2.0])
    q = quaternion_from_euler(rpy)
    np.testing.assert_allclose(euler_from_quaternion(q), rpy, atol=1e-12)
    c, s = np.cos, np.sin
    rz = np.array([[c(2.0), -s(2.0), 0], [s(2.0), c(2.0), 0], [0, 0, 1]])
    ry = np.array([[c(-0.4), 0, s(-0.4)], [0, 1, 0], [-s(-0.4), 0, c(-0.4)]])
    rx = np.array([[1, 0, 0], [0, c(0.3), -s(0.3)], [0, s(0.3), c(0.3)]])
    np.testing.assert_allclose(matrix_from_quaternion(q), rz @ ry @ rx, atol=1e-12)


@given(seeds)
def test_slerp_endpoints_and_constant_angular_velocity(seed):
    q1, q2 = random_quaternions(np.random.default_rng(seed), 2)
    total = rotation_angle(q1, q2)
    ts = np.linspace(0, 1, 11)
    path = quaternion_slerp(q1, q2, ts)
    assert_quaternion_equal(path[0], q1, atol=1e-12)
    assert_quaternion_equal(path[-1], q2, atol=1e-9)
    steps = rotation_angle(path[:-1], path[1:])
    np.testing.assert_allclose(steps, total / 10, atol=1e-9)
    np.testing.assert_allclose(rotation_angle(q1, path), ts * total, atol=1e-9)


def test_slerp_takes_shorter_arc_and_tiny_rotations():
    q1 = axis_angle([0, 0, 1], 0.1)
    q2 = -axis_angle([0, 0, 1], 0.3)  # same rotation as +q2; dot < 0
    mid = quaternion_slerp(q1, q2, 0.5)
    assert rotation_angle(mid, axis_angle([0, 0, 1], 0.2)) == pytest.approx(0, abs=1e-12)
    q3 = axis_angle([1, 0, 0], 1e-14)
    m = quaternion_slerp(q1, quaternion_multiply(q1, q3), 0.5)
    assert rotation_angle(q1, m) == pytest.approx(0.5e-14, rel=1e-3)


def test_euler_lerp_is_not_constant_speed_but_slerp_is():
    q1 = quaternion_from_euler([0.0, 1.2, 0.0])
    q2 = quaternion_from_euler([2.5, -1.2, 1.5])
    ts = np.linspace(0, 1, 21)
    euler_steps = rotation_angle(euler_lerp(q1, q2, ts[:-1]), euler_lerp(q1, q2, ts[1:]))
    slerp_steps = rotation_angle(
        quaternion_slerp(q1, q2, ts[:-1]), quaternion_slerp(q1, q2, ts[1:])
    )
    assert np.ptp(slerp_steps) < 1e-9
    assert np.ptp(euler_steps) > 0.05  # speed varies by more than 0.05 rad per step
    assert euler_steps.sum() > slerp_steps.sum() * 1.05  # and the route is longer
    assert_quaternion_equal(euler_lerp(q1, q2, 1.0), q2, atol=1e-9)


def test_shoemake_is_uniform_ks():
    """Angle to identity of uniform rotations has density (1 - cos θ)/π on [0, π]."""
    q = random_quaternions(np.random.default_rng(2024), 20000)
    theta = rotation_angle(np.array([0, 0, 0, 1.0]), q)
    cdf = lambda x: (x - np.sin(x)) / np.pi  # noqa: E731
    result = stats.kstest(theta, cdf)
    assert result.pvalue > 0.01, result
    # the naive "uniform Euler angles" sampler fails the same test
    rpy = np.random.default_rng(2024).uniform(-np.pi, np.pi, (20000, 3))
    rpy[:, 1] /= 2
    bad = rotation_angle(np.array([0, 0, 0, 1.0]), quaternion_from_euler(rpy))
    assert stats.kstest(bad, cdf).pvalue < 1e-6
