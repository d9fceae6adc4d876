"""Compiled nearest-neighbour and steering kernels of :mod:`._rrtc` (numba).

They work on spaces whose components each own one coordinate -- circles S¹ and
intervals I, the joint spaces of arms -- where the planning metric is a weighted
sum over the coordinates (:meth:`Spec.distance <cspace_ompl.spaces.Spec.distance>`):

.. math::

    d(a, b) = \\sum_i w_i \\, \\delta_i(a_i, b_i), \\qquad
    \\delta_i = \\begin{cases}
        |b_i - a_i| & \\text{interval} \\\\
        \\min(|b_i - a_i|, 2\\pi - |b_i - a_i|) & \\text{circle, wrapped metric} \\\\
        |\\nu(b_i) - \\nu(a_i)|, \\ \\nu(x) = x \\bmod 2\\pi & \\text{circle, naive metric}
    \\end{cases}

with the interpolation that goes with each: linear for intervals, along the shorter
arc for a wrapped circle (the result wrapped to ``[-π, π)``), linear in ``ν`` for a
naive circle. The coordinate kinds are :data:`LINEAR`, :data:`CIRCLE` and
:data:`CIRCLE_NAIVE`. ``tests/test_compiled_rrtc.py`` checks both against the spec's
numpy reference.

The nearest neighbour is found by brute force over a contiguous array of the tree's
configurations, with an early exit per row once its partial sum passes the best so
far: on the trees of a balanced RRTConnect (tens to a few thousand nodes) that is
cheaper than OMPL's GNAT, whose distance calls go through virtual functions and a
pointer per component state (``benchmarks/bench_tail.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["CIRCLE", "CIRCLE_NAIVE", "LINEAR", "distance", "extend", "nearest", "steer"]

LINEAR = 0
CIRCLE = 1
CIRCLE_NAIVE = 2

_TWO_PI = 2.0 * np.pi


@njit(cache=True, inline="always")
def _naive(x):
    return x + _TWO_PI if x < 0.0 else x


@njit(cache=True, inline="always")
def _delta(a, b, kind):
    """The signed step from a to b along the coordinate's interpolation rule."""
    if kind == LINEAR:
        return b - a
    if kind == CIRCLE:
        d = b - a
        if d > np.pi:
            d -= _TWO_PI
        elif d < -np.pi:
            d += _TWO_PI
        return d
    return _naive(b) - _naive(a)


@njit(cache=True)
def distance(a, b, w, kinds):
    """The metric's distance between two configurations (d,)."""
    s = 0.0
    for j in range(a.shape[0]):
        s += w[j] * abs(_delta(a[j], b[j], kinds[j]))
    return s


@njit(cache=True)
def nearest(X, n, q, w, kinds):
    """``(index, distance)`` of the row of ``X[:n]`` nearest ``q`` (ties: the first).

    ``X`` is (cap, d) C-contiguous, ``w`` and ``kinds`` (d,). A row's sum stops as
    soon as it reaches the best distance so far (it cannot win any more).
    """
    best = np.inf
    bi = 0
    d = q.shape[0]
    for i in range(n):
        s = 0.0
        for j in range(d):
            s += w[j] * abs(_delta(X[i, j], q[j], kinds[j]))
            if s >= best:
                break
        if s < best:
            best = s
            bi = i
    return bi, best


@njit(cache=True)
def steer(a, b, t, kinds, out):
    """``out`` = the point at fraction ``t`` of the edge a → b (circles wrapped)."""
    for j in range(a.shape[0]):
        kind = kinds[j]
        v = a[j] + t * _delta(a[j], b[j], kind)
        if kind != LINEAR and not (v >= -np.pi and v < np.pi):  # in range: bit for bit
            v = (v + np.pi) % _TWO_PI - np.pi
            if v >= np.pi:  # the modulo can round up to 2π
                v -= _TWO_PI
        out[j] = v
    return out


@njit(cache=True)
def extend(X, n, target, w, kinds, step, out):
    """One RRT step: ``(i, d)`` of the row of ``X[:n]`` nearest ``target``, and ``out``
    = the state at most ``step`` from it towards the target (the target itself when
    ``d <= step``, which the caller reads from ``d``). One call where
    :func:`nearest` and :func:`steer` are two."""
    i, dist = nearest(X, n, target, w, kinds)
    if dist <= step:
        out[:] = target
    else:
        steer(X[i], target, step / dist, kinds, out)
    return i, dist
