"""The circle S¹ and the torus Tⁿ = S¹ × ... × S¹.

Angles are represented in ``[-π, π)``. Every function wraps its inputs first, so
any real angle is accepted, huge ones included (their value modulo 2π is used;
for ``|θ| > 2**52`` that value is exact for the float given, not for the number
you meant).

Distance on S¹, on wrapped values:

.. math::

    \\Delta = |\\mathrm{wrap}(b) - \\mathrm{wrap}(a)|, \\qquad
    d(a, b) = \\min(\\Delta, 2\\pi - \\Delta) \\in [0, \\pi]

This is exactly the formula of OMPL's ``SO2StateSpace::distance``. On Tⁿ the
per-joint distances ``d_i`` combine either in L1 form ``Σ w_i d_i`` (OMPL's
compound-space convention, the only one OMPL can build) or in L2 form
``sqrt(Σ (w_i d_i)²)`` (for analysis).

Interpolation follows the shorter arc, with OMPL's tie rule: when the wrapped
difference is exactly ±π the arc in the direction of ``b - a`` is taken.
"""

from __future__ import annotations

import numpy as np

from .._checks import check_int, check_rng, check_size, check_str
from ..errors import InputError
from ._common import TWO_PI, as_float_array, as_numbers, scalar_or_array

__all__ = [
    "angle_difference",
    "circle_distance",
    "circle_interpolate",
    "random_angles",
    "signed_arc",
    "torus_distance",
    "torus_interpolate",
    "torus_max_extent",
    "unwrap_angles",
    "wrap",
    "wrap_angle",
]


def wrap(a: np.ndarray) -> np.ndarray:
    """Wrap angles to ``[-π, π)``, without input checks (the hot-path form).

    Parameters
    ----------
    a : ndarray or float
        Finite angles in radians, any shape.

    Returns
    -------
    ndarray
        Same shape; values already in ``[-π, π)`` are returned bit for bit.
        :func:`wrap_angle` is the checked public form.
    """
    # Values already in range are returned bit for bit, so wrapping is
    # idempotent and tiny angles keep their digits. np.mod may round a tiny
    # negative argument up to exactly 2π, which would give +π; fold that case
    # back to -π so the range stays [-π, π).
    if not isinstance(a, (np.ndarray, float)):  # the hot path passes these: no cost there
        a = as_numbers(a, "angles")
    w = np.mod(a + np.pi, TWO_PI) - np.pi
    w = np.where(w >= np.pi, w - TWO_PI, w)
    return np.where((a >= -np.pi) & (a < np.pi), a, w)


def wrap_angle(a):
    """Wrap angles to ``[-π, π)``, checking the input (see :func:`wrap`).

    Parameters
    ----------
    a : float or array_like
        Any finite real angles, in radians.

    Returns
    -------
    float or ndarray
        ``a`` modulo 2π, shifted into ``[-π, π)``; same shape as ``a``.
    """
    return scalar_or_array(wrap(as_float_array(a, "angle")))


def signed_arc(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Signed shorter-arc step from wrapped ``a`` to wrapped ``b`` (OMPL's tie rule).

    .. math:: δ(a, b) = Δ \\text{ if } |Δ| ≤ π \\text{ else } Δ − \\mathrm{sign}(Δ)\\,2π,
              \\quad Δ = b − a

    Both inputs must already lie in ``[-π, π)`` (see :func:`wrap`); no checks.
    ``|δ|`` is the geodesic distance ``min(|Δ|, 2π−|Δ|)``. Shape: broadcast of a, b.
    """
    if not isinstance(a, (np.ndarray, float)):
        a = as_numbers(a, "a")
    if not isinstance(b, (np.ndarray, float)):
        b = as_numbers(b, "b")
    diff = b - a
    return np.where(np.abs(diff) <= np.pi, diff, diff - np.sign(diff) * TWO_PI)


# The private names other packages imported before these were public.
_wrap = wrap
_signed_arc = signed_arc


def angle_difference(a, b):
    """Signed shortest rotation from ``a`` to ``b``, in ``[-π, π]``.

    ``wrap(a) + angle_difference(a, b)`` equals ``b`` modulo 2π.
    """
    a = wrap(as_float_array(a, "a"))
    b = wrap(as_float_array(b, "b"))
    return scalar_or_array(signed_arc(a, b))


def circle_distance(a, b):
    """Geodesic distance on S¹, ``min(|Δ|, 2π−|Δ|)`` on wrapped values; broadcasts.

    Returns values in ``[0, π]``.
    """
    a = wrap(as_float_array(a, "a"))
    b = wrap(as_float_array(b, "b"))
    return scalar_or_array(np.abs(signed_arc(a, b)))


def circle_interpolate(a, b, t):
    """Shorter-arc interpolation on S¹, wrapped to ``[-π, π)``.

    .. math:: q(t) = \\mathrm{wrap}(a + t\\,\\delta(a, b))

    where ``δ`` is :func:`angle_difference`. ``t`` broadcasts with ``a`` and ``b``.
    """
    a = wrap(as_float_array(a, "a"))
    b = wrap(as_float_array(b, "b"))
    t = as_float_array(t, "t")
    return scalar_or_array(wrap(a + t * signed_arc(a, b)))


def unwrap_angles(angles, axis: int = 0) -> np.ndarray:
    """Unwrap a sequence of angles into a continuous one with no ±π jumps.

    Each step between consecutive samples is replaced by its shorter-arc
    equivalent, so the result is continuous when the true motion moves less than
    π between samples (densify first if it may not).

    Parameters
    ----------
    angles : array_like, shape (N,) or (N, n)
        Angles along a path.
    axis : int
        The path axis.

    Returns
    -------
    ndarray, same shape
        The first sample wrapped to ``[-π, π)``, later samples offset by multiples of 2π.
    """
    a = wrap(as_float_array(angles, "angles"))
    if a.ndim == 0 or a.shape[axis] == 0:
        return a
    steps = signed_arc(np.delete(a, -1, axis=axis), np.delete(a, 0, axis=axis))
    first = np.take(a, [0], axis=axis)
    return np.concatenate([first, first + np.cumsum(steps, axis=axis)], axis=axis)


def random_angles(rng: np.random.Generator, size=None) -> np.ndarray:
    """Uniform angles on S¹ in ``[-π, π)``; ``size`` as for ``rng.uniform``."""
    rng = check_rng(rng)
    size = check_size(size)
    return rng.uniform(-np.pi, np.pi, size=size)


def _weights(weights, n: int) -> np.ndarray:
    if weights is None:
        return np.ones(n)
    w = as_float_array(weights, "torus weights").reshape(-1)
    if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise InputError(
            f"torus weights {weights!r} do not match {n} joints",
            hint=f"give {n} finite non-negative weights",
        )
    return w


def torus_distance(a, b, norm: str = "l1", weights=None):
    """Distance on Tⁿ from per-joint circle distances.

    .. math::

        d_{L1}(a, b) = \\sum_i w_i\\, d_{S^1}(a_i, b_i), \\qquad
        d_{L2}(a, b) = \\sqrt{\\sum_i (w_i\\, d_{S^1}(a_i, b_i))^2}

    Parameters
    ----------
    a, b : array_like, shape (n,) or (N, n)
        Configurations; broadcast against each other.
    norm : {"l1", "l2"}
        ``"l1"`` is OMPL's compound-space convention; ``"l2"`` is for analysis.
    weights : array_like, shape (n,), optional
        Per-joint weights (default all 1).

    Returns
    -------
    float or ndarray, shape (N,)
    """
    per = np.asarray(circle_distance(a, b), dtype=float)
    if per.ndim == 0:
        per = per[None]
    w = _weights(weights, per.shape[-1])
    if norm == "l1":
        out = np.sum(per * w, axis=-1)
    elif norm == "l2":
        out = np.sqrt(np.sum((per * w) ** 2, axis=-1))
    else:
        raise InputError(f"unknown torus norm {norm!r}", hint="use 'l1' or 'l2'")
    return scalar_or_array(out)


def torus_interpolate(a, b, t) -> np.ndarray:
    """Shorter-arc interpolation on every joint of Tⁿ.

    ``t`` may be a scalar or have one entry per configuration of a batch.
    """
    t = as_float_array(t, "t")
    a = as_float_array(a, "a")
    if t.ndim and a.ndim:
        t = t[..., None]
    return np.asarray(circle_interpolate(a, b, t))


def torus_max_extent(n: int, norm: str = "l1", weights=None) -> float:
    """Largest distance on Tⁿ: ``π Σ w_i`` (L1) or ``π ||w||₂`` (L2)."""
    n = check_int(n, "n", lo=0)
    check_str(norm, "norm", choices=("l1", "l2"))
    w = _weights(weights, n)
    return float(np.pi * (w.sum() if norm == "l1" else np.linalg.norm(w)))
