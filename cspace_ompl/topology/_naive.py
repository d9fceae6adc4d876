"""Naive twins: angles treated as points of R, for comparison.

Every wrapped coordinate is represented in ``[0, 2π)`` and handled as a real
number: linear interpolation and the distance ``|Δ|``. So 0.1 and 2π − 0.1 are
``2π − 0.2`` apart, and the motion between them sweeps the long way round.
The SO(3) twin interpolates roll-pitch-yaw linearly (see
:func:`~cspace_ompl.topology.euler_lerp`).

These are the metrics a planner sees when it is handed the angles of a URDF as
plain reals; the project keeps them to measure what the wrapped topology buys.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ._common import TWO_PI, as_float_array, scalar_or_array

__all__ = [
    "naive_angle",
    "naive_circle_distance",
    "naive_circle_interpolate",
    "naive_torus_distance",
]


def naive_angle(a):
    """Angles mapped to ``[0, 2π)`` (the naive twin's coordinate)."""
    a = np.mod(as_float_array(a, "angle"), TWO_PI)
    return scalar_or_array(np.where(a >= TWO_PI, a - TWO_PI, a))


def naive_circle_distance(a, b):
    """``|naive(b) − naive(a)|``, in ``[0, 2π)``."""
    return scalar_or_array(np.abs(np.asarray(naive_angle(b)) - np.asarray(naive_angle(a))))


def naive_circle_interpolate(a, b, t):
    """Linear interpolation of the naive coordinates; stays in ``[0, 2π)``."""
    na, nb = np.asarray(naive_angle(a)), np.asarray(naive_angle(b))
    return scalar_or_array(na + as_float_array(t, "t") * (nb - na))


def naive_torus_distance(a, b, norm: str = "l1", weights=None):
    """Per-joint naive distances combined in L1 (OMPL's form) or L2 form."""
    from ._circle import _weights

    per = np.asarray(naive_circle_distance(a, b), dtype=float)
    if per.ndim == 0:
        per = per[None]
    w = _weights(weights, per.shape[-1])
    if norm == "l1":
        return scalar_or_array(np.sum(per * w, axis=-1))
    if norm == "l2":
        return scalar_or_array(np.sqrt(np.sum((per * w) ** 2, axis=-1)))
    raise InputError(f"unknown torus norm {norm!r}", hint="use 'l1' or 'l2'")
