"""Comparison helpers that know the topology: use them in tests of your own.

``assert_config_equal`` compares configurations *on the manifold*: angles are
compared modulo 2π (3.14 and -3.14 are 0.0032 apart, not 6.28) and quaternions
up to sign (q and -q are the same rotation).
"""

from __future__ import annotations

import numpy as np

from .spaces._components import SE3
from .spaces._spec import Spec
from .topology._circle import _wrap

__all__ = ["assert_angle_equal", "assert_config_equal", "assert_quaternion_equal", "config_error"]


def assert_angle_equal(a, b, atol: float = 1e-9) -> None:
    """Assert that angles agree modulo 2π, element-wise."""
    d = np.abs(_wrap(np.asarray(b, dtype=float) - np.asarray(a, dtype=float)))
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
    diff[:, mask] = np.abs(_wrap(B[:, mask] - A[:, mask]))
    for comp, sl in zip(spec.components, spec.slices):
        if isinstance(comp, SE3):
            qa, qb = A[:, sl][:, 3:], B[:, sl][:, 3:]
            flip = np.abs(qa + qb).max(axis=1) < np.abs(qa - qb).max(axis=1)
            q_err = np.where(flip[:, None], np.abs(qa + qb), np.abs(qa - qb))
            diff[:, sl.start + 3 : sl.stop] = q_err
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
