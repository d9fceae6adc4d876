"""Bounded Euclidean space Rⁿ (box bounds) and the bounded interval I.

Coordinates are plain reals. The distance is Euclidean, interpolation is linear
and sampling is uniform inside the box ``lower <= q <= upper``.

.. math::

    d(a, b) = \\lVert b - a \\rVert_2, \\qquad q(t) = a + t (b - a)
"""

from __future__ import annotations

import numpy as np

from .._checks import check_int, check_real, check_rng
from ..errors import InputError
from ._common import as_float_array, difference, scalar_or_array, stable_norm

__all__ = [
    "check_box_bounds",
    "clip_to_box",
    "euclidean_distance",
    "euclidean_interpolate",
    "in_box",
    "random_in_box",
]


def check_box_bounds(lower, upper) -> tuple[np.ndarray, np.ndarray]:
    """Validate box bounds.

    Parameters
    ----------
    lower, upper : array_like, shape (n,)
        Finite bounds with ``lower <= upper`` component-wise.

    Returns
    -------
    lower, upper : ndarray, shape (n,)
    """
    lo = np.atleast_1d(as_float_array(lower, "lower bound"))
    hi = np.atleast_1d(as_float_array(upper, "upper bound"))
    if lo.shape != hi.shape or lo.ndim != 1:
        raise InputError(
            f"lower bound has shape {lo.shape} but upper bound has shape {hi.shape}",
            hint="give one lower and one upper value per coordinate",
        )
    bad = np.nonzero(lo > hi)[0]
    if bad.size:
        i = int(bad[0])
        raise InputError(
            f"bound {i} has lower {lo[i]} > upper {hi[i]}", hint="swap or correct the bounds"
        )
    return lo, hi


def in_box(q, lower, upper, tol: float = 0.0):
    """Whether ``q`` lies in the box, per configuration.

    Parameters
    ----------
    q : array_like, shape (n,) or (N, n)
    lower, upper : array_like, shape (n,)
    tol : float
        Slack allowed on each side.

    Returns
    -------
    bool or ndarray of bool, shape (N,)
    """
    q = as_float_array(q, "configuration")
    lower, upper = as_float_array(lower, "lower bound"), as_float_array(upper, "upper bound")
    tol = check_real(tol, "tol", lo=0.0)
    ok = np.all((q >= lower - tol) & (q <= upper + tol), axis=-1)
    return bool(ok) if np.ndim(ok) == 0 else ok


def clip_to_box(q, lower, upper) -> np.ndarray:
    """Project ``q`` onto the box (component-wise clip)."""
    lower, upper = as_float_array(lower, "lower bound"), as_float_array(upper, "upper bound")
    return np.clip(as_float_array(q, "configuration"), lower, upper)


def euclidean_distance(a, b):
    """Euclidean distance ``||b - a||`` over the last axis; broadcasts."""
    a = as_float_array(a, "a")
    b = as_float_array(b, "b")
    if a.ndim == 0 or b.ndim == 0:
        raise InputError("a point has no coordinates axis", hint="give points of shape (n,)")
    return scalar_or_array(stable_norm(difference(b, a)))


def euclidean_interpolate(a, b, t) -> np.ndarray:
    """Linear interpolation ``a + t (b - a)``; ``t`` broadcasts against the batch."""
    a = as_float_array(a, "a")
    b = as_float_array(b, "b")
    t = as_float_array(t, "t")
    if t.ndim and a.ndim:
        t = t[..., None]
    return a + t * (b - a)


def random_in_box(rng: np.random.Generator, lower, upper, n: int | None = None) -> np.ndarray:
    """Uniform samples in the box.

    Returns shape ``(n_coords,)`` when ``n`` is None, else ``(n, n_coords)``.
    """
    rng = check_rng(rng)
    n = None if n is None else check_int(n, "n", lo=0)
    lo, hi = check_box_bounds(lower, upper)
    size = lo.shape if n is None else (n, *lo.shape)
    return rng.uniform(lo, hi, size=size)
