"""The rigid-body group SE(3) = R³ ⋊ SO(3), as ``(x, y, z, qx, qy, qz, qw)``.

The metric is the weighted sum of the translation distance and the full
(bi-invariant) rotation angle, with the user's rotation weight ``w``:

.. math:: d(a, b) = \\lVert t_b - t_a \\rVert + w\\, θ(q_a, q_b)

OMPL's ``SE3StateSpace`` is a compound of ``RealVectorStateSpace(3)`` and
``SO3StateSpace`` whose SO(3) distance is the *half* angle θ/2, so the same metric
is obtained with subspace weights ``[1, 2w]``. OMPL's default weights ``[1, 1]``
correspond to ``w = 0.5``, which is also this module's default.

Interpolation is linear in translation and SLERP in rotation (what OMPL does).
"""

from __future__ import annotations

import numpy as np

from .._checks import check_array, check_int, check_rng
from ..errors import InputError
from ._common import (
    as_float_array,
    check_rotation_weight,
    difference,
    rigid_array,
    rigid_distance,
    stable_norm,
)
from ._so3 import (
    matrix_from_quaternion,
    quaternion_canonical,
    quaternion_conjugate,
    quaternion_from_matrix,
    quaternion_product,
    quaternion_slerp,
    random_quaternions,
    rotation_angle,
)

__all__ = [
    "matrix_from_se3",
    "random_se3",
    "se3_compose",
    "se3_distance",
    "se3_from_matrix",
    "se3_interpolate",
    "se3_inverse",
]

#: The rotation weight equivalent to OMPL's default SE3 subspace weights [1, 1].
DEFAULT_SE3_WEIGHT = 0.5


def _se3(q, name: str) -> np.ndarray:
    return rigid_array(q, name, 7, 3)


def se3_distance(a, b, w: float = DEFAULT_SE3_WEIGHT, form: str = "ompl"):
    """Weighted SE(3) distance.

    Parameters
    ----------
    a, b : array_like, shape (7,) or (N, 7)
    w : float
        Weight on the full rotation angle (metres per radian).
    form : {"ompl", "l2"}
        ``"ompl"``: ``||Δt|| + w·θ``; ``"l2"``: ``sqrt(||Δt||² + w²θ²)``.
    """
    a = _se3(a, "a")
    b = _se3(b, "b")
    check_rotation_weight(w, "SE(3)")
    dt = stable_norm(difference(b[..., :3], a[..., :3], "translations"))
    th = np.asarray(rotation_angle(a[..., 3:], b[..., 3:]))
    return rigid_distance(dt, th, w, form, "SE(3)")


def se3_interpolate(a, b, t) -> np.ndarray:
    """Linear translation and SLERP rotation; ``t`` is a scalar or shape (N,)."""
    a = _se3(a, "a")
    b = _se3(b, "b")
    tt = np.asarray(t, dtype=float)
    xyz = a[..., :3] + tt[..., None] * (b[..., :3] - a[..., :3])
    q = quaternion_slerp(a[..., 3:], b[..., 3:], tt)
    return np.concatenate([xyz, q], axis=-1)


def se3_compose(a, b) -> np.ndarray:
    """Group product ``a · b``: ``(t_a + R_a t_b, q_a q_b)``."""
    a = _se3(a, "a")
    b = _se3(b, "b")
    r = matrix_from_quaternion(a[..., 3:])
    t = a[..., :3] + np.einsum("...ij,...j->...i", r, b[..., :3])
    q = quaternion_product(a[..., 3:], b[..., 3:])
    return np.concatenate([t, quaternion_canonical(q)], axis=-1)


def se3_inverse(a) -> np.ndarray:
    """Group inverse ``(-R_aᵀ t_a, q_a⁻¹)``."""
    a = _se3(a, "a")
    r = matrix_from_quaternion(a[..., 3:])
    t = -np.einsum("...ji,...j->...i", r, a[..., :3])
    return np.concatenate([t, quaternion_canonical(quaternion_conjugate(a[..., 3:]))], axis=-1)


def matrix_from_se3(q) -> np.ndarray:
    """Homogeneous 4×4 matrices, shape (4, 4) or (N, 4, 4)."""
    q = _se3(q, "q")
    m = np.zeros((*q.shape[:-1], 4, 4))
    m[..., :3, :3] = matrix_from_quaternion(q[..., 3:])
    m[..., :3, 3] = q[..., :3]
    m[..., 3, 3] = 1.0
    return m


def se3_from_matrix(m) -> np.ndarray:
    """``(x, y, z, qx, qy, qz, qw)`` of homogeneous 4×4 matrices (canonical sign)."""
    m = as_float_array(m, "matrix")
    if m.shape[-2:] != (4, 4):
        raise InputError(f"matrix has shape {m.shape}", hint="pass (4, 4) or (N, 4, 4)")
    return np.concatenate([m[..., :3, 3], quaternion_from_matrix(m[..., :3, :3])], axis=-1)


def random_se3(rng: np.random.Generator, bounds, n: int | None = None) -> np.ndarray:
    """Uniform SE(3) samples: translation uniform in ``bounds`` (3×2), rotation by Shoemake."""
    rng = check_rng(rng)
    b = check_array(bounds, "bounds", shape=(3, 2))
    n = None if n is None else check_int(n, "n", lo=0)
    size = (3,) if n is None else (n, 3)
    t = rng.uniform(b[:, 0], b[:, 1], size=size)
    return np.concatenate([t, random_quaternions(rng, n)], axis=-1)
