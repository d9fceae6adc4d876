"""Rotations SO(3) as unit quaternions ``(x, y, z, w)``.

The quaternions q and -q are the same rotation. :func:`quaternion_canonical`
picks ``w >= 0`` (and, when ``w == 0``, the first non-zero of ``x, y, z``
positive), so that equal rotations compare equal.

The bi-invariant distance is the angle of the relative rotation,

.. math::

    θ(R_1, R_2) = \\arccos\\frac{\\mathrm{tr}(R_1^T R_2) - 1}{2}
               = 2 \\arccos |q_1 \\cdot q_2|
               = 2\\,\\mathrm{atan2}(\\lVert v \\rVert, |w|), \\quad (v, w) = q_1^{-1} q_2,

computed in the last, stable form (``acos`` loses half its digits near 0).
OMPL's ``SO3StateSpace::distance`` returns the *half* angle ``acos|q₁·q₂|``, and
returns exactly 0 when ``|q₁·q₂| > 1 − 1e-9``, i.e. below a half-angle of about
4.47e-5 rad; :func:`ompl_so3_distance` reproduces that convention outside the band.

SLERP follows the shorter arc (``q₂`` is flipped when ``q₁·q₂ < 0``) at constant
angular velocity, :math:`q(t) = q_1 (q_1^{-1} q_2)^t`, with a stable small-angle
branch. Uniform samples use Shoemake's subgroup algorithm.
"""

from __future__ import annotations

import numpy as np

from .._checks import check_int, check_rng
from ..errors import InputError
from ._common import as_float_array, check_last_dim, scalar_or_array

__all__ = [
    "euler_from_quaternion",
    "euler_lerp",
    "matrix_from_quaternion",
    "ompl_so3_distance",
    "quaternion_canonical",
    "quaternion_conjugate",
    "quaternion_exp",
    "quaternion_from_euler",
    "quaternion_from_matrix",
    "quaternion_log",
    "quaternion_multiply",
    "quaternion_normalize",
    "quaternion_product",
    "quaternion_slerp",
    "random_quaternions",
    "relative_rotation",
    "rotation_angle",
]

#: OMPL's ``MAX_QUATERNION_NORM_ERROR``: below ``1 - |q1·q2|`` of this, OMPL reports 0.
OMPL_SO3_ZERO_BAND = 1e-9


def _quat(q, name: str) -> np.ndarray:
    arr = as_float_array(q, name)
    check_last_dim(arr, 4, name)
    return arr


def quaternion_normalize(q) -> np.ndarray:
    """Scale quaternions to unit norm.

    Denormal inputs are rescaled by their largest component first, so that the
    norm does not underflow. A zero quaternion raises :class:`InputError`.
    """
    q = _quat(q, "quaternion")
    scale = np.max(np.abs(q), axis=-1, keepdims=True)
    if np.any(scale == 0):
        raise InputError("zero quaternion has no rotation", hint="give a non-zero (x, y, z, w)")
    s = q / scale
    return s / np.linalg.norm(s, axis=-1, keepdims=True)


def quaternion_canonical(q) -> np.ndarray:
    """Unit quaternions with the canonical sign (``w > 0``, ties broken on x, y, z)."""
    q = quaternion_normalize(q)
    key = q[..., 3]
    for i in (0, 1, 2):
        key = np.where(key == 0, q[..., i], key)
    return np.where((key < 0)[..., None], -q, q)


def quaternion_conjugate(q) -> np.ndarray:
    """Conjugate ``(-x, -y, -z, w)``: the inverse rotation of a unit quaternion."""
    q = _quat(q, "quaternion")
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of float quaternion arrays (..., 4), unchecked (the library's
    own inner loops; :func:`quaternion_multiply` checks its inputs)."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quaternion_multiply(a, b) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` (apply ``b`` first, then ``a``); broadcasts."""
    return quaternion_product(_quat(a, "a"), _quat(b, "b"))


def relative_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unit relative rotation ``a⁻¹ b`` with ``w >= 0`` of unit quaternions (..., 4), unchecked."""
    r = quaternion_product(a * np.array([-1.0, -1.0, -1.0, 1.0]), b)
    return np.where((r[..., 3] < 0)[..., None], -r, r)


def quaternion_exp(rv: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(x, y, z, w)`` of rotation vectors (N, 3) → (N, 4), unchecked.

    .. math:: q = (\\sin(θ/2)\\, r/θ,\\ \\cos(θ/2)), \\quad θ = \\lVert r \\rVert
    """
    ang = np.linalg.norm(rv, axis=-1)
    half = 0.5 * ang
    small = ang < 1e-12
    k = np.where(small, 0.5, np.sin(half) / np.where(small, 1.0, ang))
    return np.concatenate([rv * k[..., None], np.cos(half)[..., None]], axis=-1)


def quaternion_log(q: np.ndarray) -> np.ndarray:
    """Rotation vectors of unit quaternions with ``w ≥ 0`` (N, 4) → (N, 3), unchecked
    (the inverse of :func:`quaternion_exp`)."""
    v = q[..., :3]
    s = np.linalg.norm(v, axis=-1)
    ang = 2.0 * np.arctan2(s, q[..., 3])
    k = np.where(s < 1e-12, 2.0, ang / np.where(s < 1e-12, 1.0, s))
    return v * k[..., None]


def rotation_angle(a, b):
    """Bi-invariant distance: the angle of ``a⁻¹ b``, in ``[0, π]``.

    .. math:: θ = 2\\,\\mathrm{atan2}(\\lVert v \\rVert, |w|), \\quad (v, w) = a^{-1} b
    """
    r = relative_rotation(quaternion_normalize(a), quaternion_normalize(b))
    return scalar_or_array(2.0 * np.arctan2(np.linalg.norm(r[..., :3], axis=-1), r[..., 3]))


def ompl_so3_distance(a, b):
    """OMPL's SO(3) distance: the half angle ``acos|a·b|`` (= :func:`rotation_angle` / 2).

    Computed stably; OMPL itself returns 0 inside the band
    ``1 - |a·b| < 1e-9`` (half-angles below about 4.47e-5), which this does not.
    """
    return scalar_or_array(0.5 * np.asarray(rotation_angle(a, b)))


def quaternion_slerp(a, b, t) -> np.ndarray:
    """Spherical linear interpolation along the shorter arc.

    .. math:: q(t) = a\\,(a^{-1} b)^t, \\quad (a^{-1}b)^t = (\\hat v \\sin tφ, \\cos tφ)

    where ``φ`` is the half angle of ``a⁻¹ b``. The angle to ``a`` grows linearly
    in ``t``. For ``φ → 0`` the ratio ``sin(tφ)/sin φ`` tends to ``t`` and that
    limit is used, so tiny rotations stay exact.

    Parameters
    ----------
    a, b : array_like, shape (4,) or (N, 4)
    t : float or array_like, shape (N,)

    Returns
    -------
    ndarray, shape (4,) or (N, 4)
        Unit quaternions, with ``q(0) = a`` (normalised) exactly.
    """
    a = quaternion_normalize(a)
    r = relative_rotation(a, quaternion_normalize(b))
    t = np.asarray(t, dtype=float)
    s = np.linalg.norm(r[..., :3], axis=-1)
    phi = np.arctan2(s, r[..., 3])
    small = s < 1e-12
    safe_s = np.where(small, 1.0, s)
    ratio = np.where(small, t, np.sin(t * phi) / safe_s)
    rt = np.concatenate(
        [r[..., :3] * np.asarray(ratio)[..., None], np.cos(t * phi)[..., None]], axis=-1
    )
    out = quaternion_product(a, rt)
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def random_quaternions(rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    """Uniform random rotations by Shoemake's method (canonical sign).

    With ``u₁, u₂, u₃ ~ U[0, 1)``:
    ``q = (√(1-u₁) sin 2πu₂, √(1-u₁) cos 2πu₂, √u₁ sin 2πu₃, √u₁ cos 2πu₃)``.

    Returns shape (4,) when ``n`` is None, else (n, 4).
    """
    rng = check_rng(rng)
    size = () if n is None else (check_int(n, "n", lo=0),)
    u1, u2, u3 = rng.random(size), rng.random(size), rng.random(size)
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    q = np.stack(
        [
            a * np.sin(2 * np.pi * u2),
            a * np.cos(2 * np.pi * u2),
            b * np.sin(2 * np.pi * u3),
            b * np.cos(2 * np.pi * u3),
        ],
        axis=-1,
    )
    return quaternion_canonical(q)


def matrix_from_quaternion(q) -> np.ndarray:
    """Rotation matrices of quaternions, shape (3, 3) or (N, 3, 3)."""
    x, y, z, w = np.moveaxis(quaternion_normalize(q), -1, 0)
    m = np.empty((*x.shape, 3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - z * w)
    m[..., 0, 2] = 2 * (x * z + y * w)
    m[..., 1, 0] = 2 * (x * y + z * w)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - x * w)
    m[..., 2, 0] = 2 * (x * z - y * w)
    m[..., 2, 1] = 2 * (y * z + x * w)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def quaternion_from_matrix(m) -> np.ndarray:
    """Quaternions (canonical sign) of rotation matrices, by Shepperd's method.

    The largest of ``w², x², y², z²`` is recovered from the diagonal first, which
    keeps the division well conditioned for every rotation.
    """
    m = as_float_array(m, "matrix")
    if m.shape[-2:] != (3, 3):
        raise InputError(f"matrix has shape {m.shape}", hint="pass (3, 3) or (N, 3, 3)")
    tr = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    diag = np.stack([m[..., 0, 0], m[..., 1, 1], m[..., 2, 2], tr], axis=-1)
    k = np.argmax(diag, axis=-1)
    q = np.empty((*m.shape[:-2], 4))
    # Case w largest.
    s = np.sqrt(np.maximum(1.0 + tr, 1e-300)) * 2
    qw = np.stack(
        [
            (m[..., 2, 1] - m[..., 1, 2]) / s,
            (m[..., 0, 2] - m[..., 2, 0]) / s,
            (m[..., 1, 0] - m[..., 0, 1]) / s,
            0.25 * s,
        ],
        axis=-1,
    )
    s0 = np.sqrt(np.maximum(1.0 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2], 1e-300)) * 2
    qx = np.stack(
        [
            0.25 * s0,
            (m[..., 0, 1] + m[..., 1, 0]) / s0,
            (m[..., 0, 2] + m[..., 2, 0]) / s0,
            (m[..., 2, 1] - m[..., 1, 2]) / s0,
        ],
        axis=-1,
    )
    s1 = np.sqrt(np.maximum(1.0 + m[..., 1, 1] - m[..., 0, 0] - m[..., 2, 2], 1e-300)) * 2
    qy = np.stack(
        [
            (m[..., 0, 1] + m[..., 1, 0]) / s1,
            0.25 * s1,
            (m[..., 1, 2] + m[..., 2, 1]) / s1,
            (m[..., 0, 2] - m[..., 2, 0]) / s1,
        ],
        axis=-1,
    )
    s2 = np.sqrt(np.maximum(1.0 + m[..., 2, 2] - m[..., 0, 0] - m[..., 1, 1], 1e-300)) * 2
    qz = np.stack(
        [
            (m[..., 0, 2] + m[..., 2, 0]) / s2,
            (m[..., 1, 2] + m[..., 2, 1]) / s2,
            0.25 * s2,
            (m[..., 1, 0] - m[..., 0, 1]) / s2,
        ],
        axis=-1,
    )
    q = np.where((k == 3)[..., None], qw, q)
    q = np.where((k == 0)[..., None], qx, q)
    q = np.where((k == 1)[..., None], qy, q)
    q = np.where((k == 2)[..., None], qz, q)
    return quaternion_canonical(q)


def quaternion_from_euler(rpy) -> np.ndarray:
    """Quaternions of roll-pitch-yaw angles, URDF convention ``R = Rz(y) Ry(p) Rx(r)``."""
    rpy = as_float_array(rpy, "rpy")
    check_last_dim(rpy, 3, "rpy")
    hr, hp, hy = np.moveaxis(rpy * 0.5, -1, 0)
    cr, sr, cp, sp, cy, sy = np.cos(hr), np.sin(hr), np.cos(hp), np.sin(hp), np.cos(hy), np.sin(hy)
    return np.stack(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ],
        axis=-1,
    )


def euler_from_quaternion(q) -> np.ndarray:
    """Roll-pitch-yaw of quaternions (URDF convention), pitch in ``[-π/2, π/2]``."""
    x, y, z, w = np.moveaxis(quaternion_normalize(q), -1, 0)
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def euler_lerp(a, b, t) -> np.ndarray:
    """The naive twin of SLERP: interpolate roll-pitch-yaw linearly, as reals.

    The angles of both ends are taken in ``[0, 2π)`` (roll, yaw) and
    ``[-π/2, π/2]`` (pitch), as the naive state space stores them; the result is
    returned as unit quaternions. Its angular velocity is not constant in ``t``.
    """
    from ._naive import naive_angle

    ea = euler_from_quaternion(a)
    eb = euler_from_quaternion(b)
    ea[..., 0], ea[..., 2] = naive_angle(ea[..., 0]), naive_angle(ea[..., 2])
    eb[..., 0], eb[..., 2] = naive_angle(eb[..., 0]), naive_angle(eb[..., 2])
    t = np.asarray(t, dtype=float)
    e = ea + t[..., None] * (eb - ea) if t.ndim else ea + t * (eb - ea)
    return quaternion_from_euler(e)
