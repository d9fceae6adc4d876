"""The factors a configuration space is built from: S¹, I, Iⁿ, SE(2), SE(3).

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
SE3        ``||Δt||₂ + w·θ(q₁, q₂)``        ``||Δt||₂ + w·||Δrpy||₂``
========== ================================ ==================================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..topology import (
    DEFAULT_SE2_WEIGHT,
    DEFAULT_SE3_WEIGHT,
    euler_from_quaternion,
    quaternion_canonical,
    quaternion_from_euler,
    quaternion_slerp,
    random_quaternions,
    rotation_angle,
)
from ..topology._circle import _signed_arc, _wrap
from ..topology._common import TWO_PI

__all__ = ["SE2", "SE3", "Box", "Circle", "Component", "Interval"]

METRICS = ("wrapped", "naive")


def _naive(a: np.ndarray) -> np.ndarray:
    a = np.mod(a, TWO_PI)
    return np.where(a >= TWO_PI, a - TWO_PI, a)


def _circle_dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = np.abs(_wrap(b) - _wrap(a))
    return np.where(d > np.pi, TWO_PI - d, d)


def _check_bounds(name: str, lower, upper, n: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    lo = np.asarray(lower, dtype=float).reshape(-1)
    hi = np.asarray(upper, dtype=float).reshape(-1)
    if lo.shape != (n,) or hi.shape != (n,):
        raise InputError(
            f"bounds have {lo.size} lower and {hi.size} upper values",
            element=f"component '{name}'",
            hint=f"give {n} lower and {n} upper values",
        )
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise InputError(
            "bounds must be finite",
            element=f"component '{name}'",
            hint="give finite bounds (unbounded translation needs workspace bounds)",
        )
    if np.any(lo > hi):
        raise InputError(
            f"lower bound {lo.tolist()} exceeds upper bound {hi.tolist()}",
            element=f"component '{name}'",
            hint="swap or correct the bounds",
        )
    return tuple(lo.tolist()), tuple(hi.tolist())


@dataclass(frozen=True)
class Component:
    """Base class: one factor of a product configuration space."""

    name: str

    #: Topology symbol used in the notation, e.g. ``"S¹"``, ``"I"``, ``"SE(2)"``.
    symbol = "?"
    #: Manifold dimension.
    dim = 0
    #: Number of coordinates (columns) in the configuration layout.
    n_coords = 0
    #: Number of coordinates in the naive twin.
    n_naive = 0

    @property
    def columns(self) -> tuple[str, ...]:
        """The column names this component contributes."""
        return (self.name,)

    @property
    def wrapped_mask(self) -> tuple[bool, ...]:
        """Per column: is it an angle that wraps (S¹ coordinates)?"""
        return (False,) * self.n_coords

    # -- numpy reference maths (arrays of shape (N, n_coords)) ---------------
    def wrap(self, q: np.ndarray) -> np.ndarray:
        """Normalise coordinates (wrap angles, unit quaternions); shape kept."""
        return q

    def distance(self, a: np.ndarray, b: np.ndarray, metric: str) -> np.ndarray:
        raise NotImplementedError

    def interpolate(self, a: np.ndarray, b: np.ndarray, t: np.ndarray, metric: str) -> np.ndarray:
        raise NotImplementedError

    def motion_length(self, a: np.ndarray, b: np.ndarray, metric: str) -> np.ndarray:
        """True-metric length of the motion ``metric``'s interpolation traces from a to b."""
        if metric == "wrapped":
            return self.distance(a, b, "wrapped")
        return self.distance(a, b, "naive")

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        raise NotImplementedError

    def in_bounds(self, q: np.ndarray, tol: float = 0.0) -> np.ndarray:
        return np.ones(q.shape[0], dtype=bool)

    def bounds_violation(self, q: np.ndarray) -> str | None:
        """A description of the first out-of-bounds coordinate of one config, or None."""
        return None

    def max_extent(self, metric: str) -> float:
        raise NotImplementedError

    def naive_from_config(self, q: np.ndarray) -> np.ndarray:
        return q

    def config_from_naive(self, q: np.ndarray) -> np.ndarray:
        return q


@dataclass(frozen=True)
class Circle(Component):
    """A continuous joint: S¹, angles in ``[-π, π)``."""

    symbol = "S¹"
    dim = 1
    n_coords = 1
    n_naive = 1

    @property
    def wrapped_mask(self) -> tuple[bool, ...]:
        return (True,)

    def wrap(self, q):
        return _wrap(q)

    def distance(self, a, b, metric):
        if metric == "wrapped":
            return _circle_dist(a[:, 0], b[:, 0])
        return np.abs(_naive(b[:, 0]) - _naive(a[:, 0]))

    def interpolate(self, a, b, t, metric):
        if metric == "wrapped":
            wa, wb = _wrap(a[:, 0]), _wrap(b[:, 0])
            return _wrap(wa + t * _signed_arc(wa, wb))[:, None]
        na, nb = _naive(a[:, 0]), _naive(b[:, 0])
        return _wrap(na + t * (nb - na))[:, None]

    def sample(self, rng, n):
        return rng.uniform(-np.pi, np.pi, size=(n, 1))

    def max_extent(self, metric):
        return np.pi if metric == "wrapped" else TWO_PI

    def naive_from_config(self, q):
        return _naive(q)

    def config_from_naive(self, q):
        return _wrap(q)


@dataclass(frozen=True)
class Interval(Component):
    """A bounded real coordinate ``[lower, upper]`` (a limited revolute or prismatic joint)."""

    lower: float = 0.0
    upper: float = 1.0

    symbol = "I"
    dim = 1
    n_coords = 1
    n_naive = 1

    def __post_init__(self) -> None:
        lo, hi = _check_bounds(self.name, [self.lower], [self.upper], 1)
        object.__setattr__(self, "lower", lo[0])
        object.__setattr__(self, "upper", hi[0])

    def distance(self, a, b, metric):
        return np.abs(b[:, 0] - a[:, 0])

    def interpolate(self, a, b, t, metric):
        return (a[:, 0] + t * (b[:, 0] - a[:, 0]))[:, None]

    def sample(self, rng, n):
        return rng.uniform(self.lower, self.upper, size=(n, 1))

    def in_bounds(self, q, tol=0.0):
        return (q[:, 0] >= self.lower - tol) & (q[:, 0] <= self.upper + tol)

    def bounds_violation(self, q):
        v = float(q[0])
        if v < self.lower or v > self.upper:
            return f"'{self.name}' = {v:g} is outside [{self.lower:g}, {self.upper:g}]"
        return None

    def max_extent(self, metric):
        return self.upper - self.lower


@dataclass(frozen=True)
class Box(Component):
    """A bounded box in Rⁿ with the Euclidean (L2) metric inside it."""

    lower: tuple[float, ...] = (0.0,)
    upper: tuple[float, ...] = (1.0,)

    symbol = "I"

    def __post_init__(self) -> None:
        lo = np.asarray(self.lower, dtype=float).reshape(-1)
        lo, hi = _check_bounds(self.name, lo, self.upper, lo.size)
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

    def in_bounds(self, q, tol=0.0):
        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        return np.all((q >= lo - tol) & (q <= hi + tol), axis=1)

    def bounds_violation(self, q):
        for i, v in enumerate(q):
            if v < self.lower[i] or v > self.upper[i]:
                return (
                    f"'{self.columns[i]}' = {v:g} is outside [{self.lower[i]:g}, {self.upper[i]:g}]"
                )
        return None

    def max_extent(self, metric):
        return float(np.linalg.norm(np.subtract(self.upper, self.lower)))


class _RigidBody:
    """Shared by SE2 and SE3: box-bounded translation and a rotation weight."""

    _nt = 0  # translation coordinates

    def _check(self) -> None:
        lo, hi = _check_bounds(self.name, self.lower, self.upper, self._nt)
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        if not np.isfinite(self.rot_weight) or self.rot_weight < 0:
            raise InputError(
                f"rotation weight {self.rot_weight} is invalid",
                element=f"component '{self.name}'",
                hint="use a weight >= 0",
            )

    def in_bounds(self, q, tol=0.0):
        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        t = q[:, : self._nt]
        return np.all((t >= lo - tol) & (t <= hi + tol), axis=1)

    def bounds_violation(self, q):
        for i in range(self._nt):
            if q[i] < self.lower[i] or q[i] > self.upper[i]:
                return (
                    f"'{self.columns[i]}' = {q[i]:g} is outside "
                    f"[{self.lower[i]:g}, {self.upper[i]:g}]"
                )
        return None


@dataclass(frozen=True)
class SE2(_RigidBody, Component):
    """A planar rigid body ``(x, y, yaw)`` with box bounds on ``(x, y)``.

    ``rot_weight`` is ``w`` in ``||Δxy|| + w·d_S¹(yaw)`` (OMPL's default 0.5).
    """

    lower: tuple[float, float] = (-1.0, -1.0)
    upper: tuple[float, float] = (1.0, 1.0)
    rot_weight: float = DEFAULT_SE2_WEIGHT

    symbol = "SE(2)"
    dim = 3
    n_coords = 3
    n_naive = 3

    _nt = 2

    def __post_init__(self) -> None:
        self._check()

    @property
    def columns(self):
        return (f"{self.name}.x", f"{self.name}.y", f"{self.name}.yaw")

    @property
    def wrapped_mask(self):
        return (False, False, True)

    def wrap(self, q):
        return np.concatenate([q[:, :2], _wrap(q[:, 2:3])], axis=1)

    def distance(self, a, b, metric):
        dxy = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])
        if metric == "wrapped":
            dth = _circle_dist(a[:, 2], b[:, 2])
        else:
            dth = np.abs(_naive(b[:, 2]) - _naive(a[:, 2]))
        return dxy + self.rot_weight * dth

    def interpolate(self, a, b, t, metric):
        xy = a[:, :2] + t[:, None] * (b[:, :2] - a[:, :2])
        if metric == "wrapped":
            wa, wb = _wrap(a[:, 2]), _wrap(b[:, 2])
            th = _wrap(wa + t * _signed_arc(wa, wb))
        else:
            na, nb = _naive(a[:, 2]), _naive(b[:, 2])
            th = _wrap(na + t * (nb - na))
        return np.concatenate([xy, th[:, None]], axis=1)

    def sample(self, rng, n):
        xy = rng.uniform(self.lower, self.upper, size=(n, 2))
        return np.concatenate([xy, rng.uniform(-np.pi, np.pi, size=(n, 1))], axis=1)

    def max_extent(self, metric):
        ext = float(np.linalg.norm(np.subtract(self.upper, self.lower)))
        return ext + self.rot_weight * (np.pi if metric == "wrapped" else TWO_PI)

    def naive_from_config(self, q):
        return np.concatenate([q[:, :2], _naive(q[:, 2:3])], axis=1)

    def config_from_naive(self, q):
        return self.wrap(q)


# Naive SE(3) twin: roll and yaw in [0, 2π), pitch in [-π/2, π/2].
_RPY_LOWER = (0.0, -np.pi / 2, 0.0)
_RPY_UPPER = (TWO_PI, np.pi / 2, TWO_PI)


@dataclass(frozen=True)
class SE3(_RigidBody, Component):
    """A free-flying rigid body ``(x, y, z, qx, qy, qz, qw)`` with box bounds on ``(x, y, z)``.

    ``rot_weight`` is ``w`` in ``||Δt|| + w·θ``, θ the full rotation angle. The
    OMPL ``SE3StateSpace`` gets subspace weights ``[1, 2w]`` because its SO(3)
    distance is the half angle.
    """

    lower: tuple[float, float, float] = (-1.0, -1.0, -1.0)
    upper: tuple[float, float, float] = (1.0, 1.0, 1.0)
    rot_weight: float = DEFAULT_SE3_WEIGHT

    symbol = "SE(3)"
    dim = 6
    n_coords = 7
    n_naive = 6

    _nt = 3

    def __post_init__(self) -> None:
        self._check()

    @property
    def columns(self):
        return tuple(f"{self.name}.{c}" for c in ("x", "y", "z", "qx", "qy", "qz", "qw"))

    def wrap(self, q):
        return np.concatenate([q[:, :3], quaternion_canonical(q[:, 3:])], axis=1)

    def distance(self, a, b, metric):
        dt = np.linalg.norm(b[:, :3] - a[:, :3], axis=1)
        if metric == "wrapped":
            return dt + self.rot_weight * np.asarray(rotation_angle(a[:, 3:], b[:, 3:]))
        ea, eb = self._rpy(a), self._rpy(b)
        return dt + self.rot_weight * np.linalg.norm(eb - ea, axis=1)

    def motion_length(self, a, b, metric):
        if metric == "wrapped":
            return self.distance(a, b, "wrapped")
        # The Euler-angle lerp traces a curve on SO(3); integrate its true angle.
        steps = 64
        dt = np.linalg.norm(b[:, :3] - a[:, :3], axis=1)
        ts = np.linspace(0.0, 1.0, steps + 1)
        qs = [self.interpolate(a, b, np.full(len(a), t), "naive")[:, 3:] for t in ts]
        rot = sum(np.asarray(rotation_angle(qs[i], qs[i + 1])) for i in range(steps))
        return dt + self.rot_weight * rot

    def interpolate(self, a, b, t, metric):
        xyz = a[:, :3] + t[:, None] * (b[:, :3] - a[:, :3])
        if metric == "wrapped":
            q = quaternion_slerp(a[:, 3:], b[:, 3:], t)
        else:
            ea, eb = self._rpy(a), self._rpy(b)
            q = quaternion_from_euler(ea + t[:, None] * (eb - ea))
        return np.concatenate([xyz, q], axis=1)

    @staticmethod
    def _rpy(q: np.ndarray) -> np.ndarray:
        e = euler_from_quaternion(q[:, 3:])
        e[:, 0], e[:, 2] = _naive(e[:, 0]), _naive(e[:, 2])
        return e

    def sample(self, rng, n):
        t = rng.uniform(self.lower, self.upper, size=(n, 3))
        return np.concatenate([t, random_quaternions(rng, n)], axis=1)

    def max_extent(self, metric):
        ext = float(np.linalg.norm(np.subtract(self.upper, self.lower)))
        if metric == "wrapped":
            return ext + self.rot_weight * np.pi
        return ext + self.rot_weight * float(np.linalg.norm(np.subtract(_RPY_UPPER, _RPY_LOWER)))

    def naive_from_config(self, q):
        return np.concatenate([q[:, :3], self._rpy(q)], axis=1)

    def config_from_naive(self, q):
        return np.concatenate([q[:, :3], quaternion_from_euler(q[:, 3:6])], axis=1)
