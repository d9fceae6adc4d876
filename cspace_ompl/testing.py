"""Comparison helpers that know the topology: use them in tests of your own.

``assert_config_equal`` compares configurations *on the manifold*: angles are
compared modulo 2π (3.14 and -3.14 are 0.0032 apart, not 6.28) and quaternions
up to sign (q and -q are the same rotation).
"""

from __future__ import annotations

import numpy as np

from .spaces import Spec
from .topology import wrap

__all__ = ["assert_angle_equal", "assert_config_equal", "assert_quaternion_equal", "config_error"]


def assert_angle_equal(a, b, atol: float = 1e-9) -> None:
    """Assert that angles agree modulo 2π, element-wise."""
    d = np.abs(wrap(np.asarray(b, dtype=float) - np.asarray(a, dtype=float)))
    worst = float(np.max(d)) if d.size else 0.0
    if worst > atol:
        raise AssertionError(f"angles differ by {worst:.3e} (mod 2π) > {atol:.1e}: {a} vs {b}")


def assert_quaternion_equal(a, b, atol: float = 1e-9) -> None:
    """Assert that quaternions (x, y, z, w) are the same rotation (q ≡ -q)."""
    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.atleast_2d(np.asarray(b, dtype=float))
    err = np.minimum(np.abs(a - b).max(axis=-1), np.abs(a + b).max(axis=-1))
    if np.any(err > atol):
        raise AssertionError(f"quaternions differ by {err.max():.3e} > {atol:.1e}: {a} vs {b}")


def config_error(spec: Spec, a, b) -> np.ndarray:
    """Largest coordinate difference per configuration, angles mod 2π, quaternions up to sign.

    Returns shape (N,) (or a float for single configurations).
    """
    A = np.atleast_2d(np.asarray(a, dtype=float))
    B = np.atleast_2d(np.asarray(b, dtype=float))
    A, B = np.broadcast_arrays(A, B)
    diff = np.abs(B - A)
    mask = spec.wrapped_mask
    diff[:, mask] = np.abs(wrap(B[:, mask] - A[:, mask]))
    for comp, sl in zip(spec.components, spec.slices):
        qs = comp.quaternion_slice
        if qs is not None:
            qa, qb = A[:, sl][:, qs], B[:, sl][:, qs]
            flip = np.abs(qa + qb).max(axis=1) < np.abs(qa - qb).max(axis=1)
            q_err = np.where(flip[:, None], np.abs(qa + qb), np.abs(qa - qb))
            diff[:, sl.start + qs.start : sl.start + qs.stop] = q_err
    out = diff.max(axis=1)
    return float(out[0]) if np.ndim(a) == 1 and np.ndim(b) == 1 else out


def assert_config_equal(spec: Spec, a, b, atol: float = 1e-9) -> None:
    """Assert configurations agree on the manifold of ``spec`` to ``atol`` per coordinate."""
    err = np.atleast_1d(config_error(spec, a, b))
    if np.any(err > atol):
        i = int(np.argmax(err))
        raise AssertionError(
            f"configurations differ by {err[i]:.3e} > {atol:.1e} at row {i}: "
            f"{np.atleast_2d(a)[min(i, np.shape(np.atleast_2d(a))[0] - 1)]} vs "
            f"{np.atleast_2d(b)[min(i, np.shape(np.atleast_2d(b))[0] - 1)]}"
        )


def trajectory_rates(traj) -> np.ndarray:
    """Finite-difference rates of a trajectory's samples, per timing coordinate.

    Computed from ``traj.q`` alone: ``Δq/Δt`` for every column, except that an
    SE(3) or SO(3) quaternion pair gives the body angular velocity
    ``Log(q_k⁻¹ q_{k+1}) / Δt``. Shape (n − 1, m), in ``traj.coords`` order.
    """
    from .topology._so3 import quaternion_log, relative_rotation

    dt = np.diff(traj.t)[:, None]
    out = []
    for comp, sl in zip(traj.spec.components, traj.spec.slices):
        q = traj.q[:, sl]
        qs = comp.quaternion_slice
        if qs is not None:  # translation (if any) then the body angular velocity
            out.append(np.diff(q[:, : qs.start], axis=0) / dt)
            rel = relative_rotation(q[:-1, qs], q[1:, qs])
            out.append(quaternion_log(rel) / dt)
        else:
            out.append(np.diff(q, axis=0) / dt)
    return np.concatenate(out, axis=1)


def trajectory_failures(traj, path, checker=None, vtol: float = 1e-3, atol: float = 1e-2) -> list:
    """What a timed trajectory gets wrong against the floors (empty when it meets them).

    * samples every ``dt`` from 0, the last exactly at ``duration``;
    * ``|v| ≤ vmax (1 + vtol)`` and ``|a| ≤ amax (1 + atol)`` by finite differences
      of the samples (:func:`trajectory_rates`), and for the reported ``qd``;
    * at rest at both ends, which equal the path's endpoints (on the manifold) to 1e-6;
    * with ``checker``: the first sample valid and ``checker.check_motion`` true
      between consecutive samples (so no robot point moves more than its
      resolution between checked states).
    """
    fails = []
    t = traj.t
    if t[0] != 0.0 or t[-1] != traj.duration:
        fails.append(f"time runs {t[0]} .. {t[-1]}, duration {traj.duration}")
    if len(t) > 1 and not np.allclose(np.diff(t), traj.dt, rtol=0, atol=1e-9):
        fails.append("samples are not dt apart")
    if len(t) > 1:
        v = trajectory_rates(traj)
        rv = float(np.max(np.abs(v) / traj.vmax))
        if rv > 1 + vtol:
            fails.append(f"finite-difference velocity {rv:.5f} x the limit")
        if len(v) > 1:
            a = np.diff(v, axis=0) / traj.dt
            ra = float(np.max(np.abs(a) / traj.amax))
            if ra > 1 + atol:
                fails.append(f"finite-difference acceleration {ra:.5f} x the limit")
        rx = float(np.max(np.abs(traj.xd) / traj.vmax))
        if rx > 1 + vtol:
            fails.append(f"reported velocity {rx:.5f} x the limit")
    if np.any(traj.qd[0] != 0) or np.any(traj.qd[-1] != 0):
        fails.append("not at rest at the ends")
    spec = traj.spec
    for end, k in (("start", 0), ("goal", -1)):
        err = config_error(spec, traj.q[k], np.asarray(path, dtype=float)[k])
        if err > 1e-6:
            fails.append(f"{end} differs from the path's by {err:.2e}")
    if checker is not None:
        Q = spec.wrap(traj.q)
        if not checker.is_valid(Q[0]):
            fails.append("the first sample is invalid")
        for k in range(len(Q) - 1):
            if not checker.check_motion(Q[k], Q[k + 1]):
                fails.append(f"collides between t = {t[k]:.3f} and {t[k + 1]:.3f}")
                break
    return fails
