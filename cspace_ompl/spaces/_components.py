"""The factors a configuration space is built from: S¹, I, Iⁿ, SE(2), SO(3), SE(3).

Each component knows its coordinates (the columns it owns in a configuration
vector), its topology symbol, and the numpy reference maths of both metrics:

* ``"wrapped"`` -- the true topology (what OMPL's native spaces compute);
* ``"naive"`` -- angles as reals in ``[0, 2π)`` (the comparison twin).

Configuration layout (the columns of a path array):

========== ============================== ============================
component  columns                        naive-twin coordinates
========== ============================== ============================
Circle     ``name``                       ``θ mod 2π``
Interval   ``name``                       the same
Box        ``name[0] ... name[n-1]``      the same
SE2        ``name.x name.y name.yaw``     ``x, y, yaw mod 2π``
SO3        ``name.qx .qy .qz .qw``          ``roll, pitch, yaw``
SE3        ``name.x .y .z .qx .qy .qz .qw`` ``x, y, z, roll, pitch, yaw``
========== ============================== ============================

Each component's distance (``w`` is the component's rotation weight):

========== ================================ ==================================
component  wrapped                          naive
========== ================================ ==================================
Circle     ``min(|Δ|, 2π−|Δ|)``             ``|Δ|`` on ``[0, 2π)`` values
Interval   ``|Δ|``                          the same
Box        ``||Δ||₂``                       the same
SE2        ``||Δxy||₂ + w·d_S¹(yaw)``       ``||Δxy||₂ + w·|Δyaw|``
SO3        ``θ(q₁, q₂)``                    ``||Δrpy||₂``
SE3        ``||Δt||₂ + w·θ(q₁, q₂)``        ``||Δt||₂ + w·||Δrpy||₂``
========== ================================ ==================================

θ is the full rotation angle ``2 acos|q₁·q₂|``. The classes are named
``<Kind>Component``, so that ``co.SE2Component`` (a component) and ``co.se2``
(a spec factory) differ by more than case. The contract (:class:`Component`) is in :mod:`._base`,
the rigid bodies in :mod:`._rigid`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..topology._circle import signed_arc, wrap
from ..topology._common import TWO_PI
from ._base import (
    METRICS,
    Component,
    ProjectionAxis,
    angle_motion,
    check_bounds,
    naive,
)
from ._rigid import SE2Component, SE3Component, SO3Component

__all__ = [
    "METRICS",
    "BoxComponent",
    "CircleComponent",
    "Component",
    "IntervalComponent",
    "SE2Component",
    "SE3Component",
    "SO3Component",
]


@dataclass(frozen=True)
class CircleComponent(Component):
    """A continuous joint: S¹, angles in ``[-π, π)``."""

    symbol = "S¹"
    dim = 1
    n_coords = 1
    n_naive = 1

    @property
    def wrapped_mask(self) -> tuple[bool, ...]:
        return (True,)

    def wrap(self, q):
        return wrap(q)

    def distance(self, a, b, metric):
        return angle_motion(a[:, 0], b[:, 0], metric)

    def interpolate(self, a, b, t, metric):
        if metric == "wrapped":
            wa, wb = wrap(a[:, 0]), wrap(b[:, 0])
            return wrap(wa + t * signed_arc(wa, wb))[:, None]
        na, nb = naive(a[:, 0]), naive(b[:, 0])
        return wrap(na + t * (nb - na))[:, None]

    def sample(self, rng, n):
        return rng.uniform(-np.pi, np.pi, size=(n, 1))

    def max_extent(self, metric):
        return np.pi if metric == "wrapped" else TWO_PI

    def naive_from_config(self, q):
        return naive(q)

    def config_from_naive(self, q):
        return wrap(q)

    def motion_weights(self, reach, linear=False):
        return np.array([1.0 if linear else reach])

    def reach_bound(self, a, b, weights, metric):
        return float(weights[0] * angle_motion(a[0], b[0], metric))

    def projection_axes(self, naive):
        get = (lambda sub: sub[0]) if naive else (lambda sub: sub.value)
        return [ProjectionAxis("angle", get, TWO_PI)]

    def ompl_space(self, metric):
        from .._ompl import ob
        from ._ompl_parts import real_vector

        return ob.SO2StateSpace() if metric == "wrapped" else real_vector([0.0], [TWO_PI])


@dataclass(frozen=True)
class IntervalComponent(Component):
    """A bounded real coordinate ``[lower, upper]`` (a limited revolute or prismatic joint)."""

    lower: float = 0.0
    upper: float = 1.0

    symbol = "I"
    dim = 1
    n_coords = 1
    n_naive = 1

    def __post_init__(self) -> None:
        lo, hi = check_bounds(self.name, [self.lower], [self.upper], 1)
        object.__setattr__(self, "lower", lo[0])
        object.__setattr__(self, "upper", hi[0])

    def distance(self, a, b, metric):
        return np.abs(b[:, 0] - a[:, 0])

    def interpolate(self, a, b, t, metric):
        return (a[:, 0] + t * (b[:, 0] - a[:, 0]))[:, None]

    def sample(self, rng, n):
        return rng.uniform(self.lower, self.upper, size=(n, 1))

    def max_extent(self, metric):
        return self.upper - self.lower

    @property
    def scalar_limits(self):
        return self.lower, self.upper

    def coordinate_bounds(self):
        return np.array([self.lower]), np.array([self.upper])

    def motion_weights(self, reach, linear=False):
        return np.array([1.0 if linear else reach])

    def reach_bound(self, a, b, weights, metric):
        return float(weights[0] * abs(float(b[0] - a[0])))

    def projection_axes(self, naive):
        return [ProjectionAxis("other", lambda sub: sub[0], self.upper - self.lower)]

    def ompl_space(self, metric):
        from ._ompl_parts import real_vector

        return real_vector([self.lower], [self.upper])


@dataclass(frozen=True)
class BoxComponent(Component):
    """A bounded box in Rⁿ with the Euclidean (L2) metric inside it."""

    lower: tuple[float, ...] = (0.0,)
    upper: tuple[float, ...] = (1.0,)

    symbol = "I"

    def __post_init__(self) -> None:
        flat = np.asarray(self.lower, dtype=float).reshape(-1)
        lo, hi = check_bounds(self.name, flat, self.upper, flat.size)
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    @property
    def dim(self) -> int:  # type: ignore[override]
        return len(self.lower)

    @property
    def n_coords(self) -> int:  # type: ignore[override]
        return len(self.lower)

    @property
    def n_naive(self) -> int:  # type: ignore[override]
        return len(self.lower)

    @property
    def columns(self):
        return tuple(f"{self.name}[{i}]" for i in range(self.dim))

    def distance(self, a, b, metric):
        return np.linalg.norm(b - a, axis=1)

    def interpolate(self, a, b, t, metric):
        return a + t[:, None] * (b - a)

    def sample(self, rng, n):
        return rng.uniform(self.lower, self.upper, size=(n, self.dim))

    def max_extent(self, metric):
        return float(np.linalg.norm(np.subtract(self.upper, self.lower)))

    def coordinate_bounds(self):
        return np.array(self.lower), np.array(self.upper)

    def motion_weights(self, reach, linear=False):
        return np.ones(self.dim)

    def reach_bound(self, a, b, weights, metric):
        return float(np.sum(weights * np.abs(b - a)))  # L1 bounds the straight move

    def projection_axes(self, naive):
        return [
            ProjectionAxis("translation", lambda sub, j=j: sub[j], self.upper[j] - self.lower[j])
            for j in range(self.dim)
        ]

    def ompl_space(self, metric):
        from ._ompl_parts import real_vector

        return real_vector(self.lower, self.upper)
