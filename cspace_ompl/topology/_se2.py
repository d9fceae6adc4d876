"""The planar rigid-body group SE(2) = R² ⋊ S¹, as ``(x, y, θ)``.

Group product and inverse:

.. math::

    (x_1, y_1, θ_1)\\cdot(x_2, y_2, θ_2) =
    (x_1 + \\cos θ_1 x_2 - \\sin θ_1 y_2,\\; y_1 + \\sin θ_1 x_2 + \\cos θ_1 y_2,\\; θ_1 + θ_2)

    (x, y, θ)^{-1} = (-\\cos θ x - \\sin θ y,\\; \\sin θ x - \\cos θ y,\\; -θ)

The weighted metric comes in two forms, with the user's rotation weight ``w``:

* ``"ompl"`` (the default, what OMPL's ``SE2StateSpace`` computes with subspace
  weights ``[1, w]``): ``sqrt(dx² + dy²) + w·d_S¹(θ₁, θ₂)``;
* ``"l2"``: ``sqrt(dx² + dy² + w²·d_S¹(θ₁, θ₂)²)``.

Interpolation is component-wise, as in OMPL: linear in ``(x, y)`` and along the
shorter arc in ``θ``. (It is a geodesic of both metrics above, which are
left-invariant only in their rotation part; it is *not* the group's screw motion.)
"""

from __future__ import annotations

import numpy as np

from .._checks import check_array, check_int, check_rng
from ..errors import InputError
from ._circle import signed_arc, wrap
from ._common import (
    as_float_array,
    check_rotation_weight,
    difference,
    rigid_array,
    rigid_distance,
    stable_norm,
)

__all__ = [
    "matrix_from_se2",
    "random_se2",
    "se2_compose",
    "se2_distance",
    "se2_from_matrix",
    "se2_interpolate",
    "se2_inverse",
]

#: OMPL's default rotation weight of ``SE2StateSpace``.
DEFAULT_SE2_WEIGHT = 0.5


def _se2(q, name: str) -> np.ndarray:
    return rigid_array(q, name, 3, 2)


def se2_compose(a, b) -> np.ndarray:
    """Group product ``a · b`` of SE(2) elements, shape (3,) or (N, 3); θ wrapped."""
    a = _se2(a, "a")
    b = _se2(b, "b")
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = a[..., 0] + c * b[..., 0] - s * b[..., 1]
    y = a[..., 1] + s * b[..., 0] + c * b[..., 1]
    # Wrap each angle first: the raw sum of two huge finite angles overflows.
    th = wrap(wrap(a[..., 2]) + wrap(b[..., 2]))
    return np.stack([x, y, th], axis=-1)


def se2_inverse(a) -> np.ndarray:
    """Group inverse, so that ``se2_compose(a, se2_inverse(a))`` is the identity."""
    a = _se2(a, "a")
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = -c * a[..., 0] - s * a[..., 1]
    y = s * a[..., 0] - c * a[..., 1]
    return np.stack([x, y, wrap(-a[..., 2])], axis=-1)


def se2_distance(a, b, w: float = DEFAULT_SE2_WEIGHT, form: str = "ompl"):
    """Weighted SE(2) distance.

    Parameters
    ----------
    a, b : array_like, shape (3,) or (N, 3)
    w : float
        Rotation weight (metres per radian), ``w >= 0``.
    form : {"ompl", "l2"}
        ``"ompl"``: ``sqrt(dx²+dy²) + w·d_S¹``; ``"l2"``: ``sqrt(dx²+dy²+w²·d_S¹²)``.

    Returns
    -------
    float or ndarray, shape (N,)
    """
    a = _se2(a, "a")
    b = _se2(b, "b")
    check_rotation_weight(w, "SE(2)")
    dxy = stable_norm(difference(b[..., :2], a[..., :2], "translations"))
    dth = np.abs(signed_arc(wrap(a[..., 2]), wrap(b[..., 2])))
    return rigid_distance(dxy, dth, w, form, "SE(2)")


def se2_interpolate(a, b, t) -> np.ndarray:
    """Component-wise interpolation: linear ``(x, y)``, shorter-arc ``θ``.

    ``t`` is a scalar or has shape (N,); it broadcasts against the batch, so a
    single pair with ``t`` of shape (N,) gives N points along one motion.
    """
    a = _se2(a, "a")
    b = _se2(b, "b")
    tt = np.asarray(t, dtype=float)
    xy = a[..., :2] + tt[..., None] * (b[..., :2] - a[..., :2])
    ta, tb = wrap(a[..., 2]), wrap(b[..., 2])
    th = wrap(ta + tt * signed_arc(ta, tb))
    return np.concatenate([xy, np.asarray(th)[..., None]], axis=-1)


def matrix_from_se2(q) -> np.ndarray:
    """Homogeneous 3×3 matrices of SE(2) elements, shape (3, 3) or (N, 3, 3)."""
    q = _se2(q, "q")
    c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
    m = np.zeros((*q.shape[:-1], 3, 3))
    m[..., 0, 0], m[..., 0, 1], m[..., 0, 2] = c, -s, q[..., 0]
    m[..., 1, 0], m[..., 1, 1], m[..., 1, 2] = s, c, q[..., 1]
    m[..., 2, 2] = 1.0
    return m


def se2_from_matrix(m) -> np.ndarray:
    """``(x, y, θ)`` of homogeneous 3×3 matrices, the inverse of :func:`matrix_from_se2`."""
    m = as_float_array(m, "matrix")
    if m.shape[-2:] != (3, 3):
        raise InputError(f"matrix has shape {m.shape}", hint="pass (3, 3) or (N, 3, 3)")
    th = np.arctan2(m[..., 1, 0], m[..., 0, 0])
    return np.stack([m[..., 0, 2], m[..., 1, 2], wrap(th)], axis=-1)


def random_se2(rng: np.random.Generator, x_bounds, y_bounds, n: int | None = None) -> np.ndarray:
    """Uniform SE(2) samples: ``(x, y)`` uniform in the box, ``θ`` uniform on S¹."""
    rng = check_rng(rng)
    size = () if n is None else (check_int(n, "n", lo=0),)
    x_bounds = check_array(x_bounds, "x_bounds", shape=(2,))
    y_bounds = check_array(y_bounds, "y_bounds", shape=(2,))
    x = rng.uniform(x_bounds[0], x_bounds[1], size=size)
    y = rng.uniform(y_bounds[0], y_bounds[1], size=size)
    th = rng.uniform(-np.pi, np.pi, size=size)
    return np.stack([x, y, th], axis=-1)
