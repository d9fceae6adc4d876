"""Rigid bodies and rotations: SE(2), SO(3) and SE(3) components.

=============== =============================== =================================
component       wrapped (true) metric           naive twin
=============== =============================== =================================
SE2Component    ``||Δxy||₂ + w·d_S¹(yaw)``      ``||Δxy||₂ + w·|Δyaw|``, yaw in
                                                ``[0, 2π)``
SO3Component    ``θ(q₁, q₂) = 2 acos|q₁·q₂|``   ``||Δrpy||₂`` (roll, yaw in
                                                ``[0, 2π)``, pitch in ``[-π/2, π/2]``)
SE3Component    ``||Δt||₂ + w·θ(q₁, q₂)``       ``||Δt||₂ + w·||Δrpy||₂``
=============== =============================== =================================

The rotation maths is written once (the ``rotation_*`` functions) and shared by
SO(3) and SE(3). Wrapped interpolation is SLERP, naive interpolation the
roll-pitch-yaw lerp. OMPL's ``SO3StateSpace`` distance is the *half* angle, so
the OMPL sub-space weights double the rotation weight (``ompl_weight`` for a
bare SO(3), the inner weight ``2w`` for SE(3)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import check_real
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
    signed_arc,
    wrap,
)
from ..topology._common import TWO_PI
from ._base import Component, ProjectionAxis, angle_motion, check_bounds, naive

__all__ = ["SE2Component", "SE3Component", "SO3Component"]

# Naive SO(3) twin: roll and yaw in [0, 2π), pitch in [-π/2, π/2].
_RPY_LOWER = (0.0, -np.pi / 2, 0.0)
_RPY_UPPER = (TWO_PI, np.pi / 2, TWO_PI)
_RPY_EXTENT = float(np.linalg.norm(np.subtract(_RPY_UPPER, _RPY_LOWER)))
_NAIVE_STEPS = 64  # pieces of the numerical arc length of an Euler-angle lerp


# -- rotation maths shared by SO(3) and SE(3); quaternions (N, 4) as (x, y, z, w) --


def rpy(q: np.ndarray) -> np.ndarray:
    """Naive-twin roll-pitch-yaw of quaternions (N, 4) → (N, 3), roll and yaw in ``[0, 2π)``."""
    e = euler_from_quaternion(q)
    e[:, 0], e[:, 2] = naive(e[:, 0]), naive(e[:, 2])
    return e


def rotation_distance(qa: np.ndarray, qb: np.ndarray, metric: str) -> np.ndarray:
    """Wrapped: the rotation angle θ; naive: ``||Δrpy||₂``. Shape (N,)."""
    if metric == "wrapped":
        return np.asarray(rotation_angle(qa, qb))
    return np.linalg.norm(rpy(qb) - rpy(qa), axis=1)


def rotation_interpolate(qa: np.ndarray, qb: np.ndarray, t: np.ndarray, metric: str):
    """Wrapped: SLERP; naive: the roll-pitch-yaw lerp. Shape (N, 4)."""
    if metric == "wrapped":
        return quaternion_slerp(qa, qb, t)
    ea, eb = rpy(qa), rpy(qb)
    return quaternion_from_euler(ea + t[:, None] * (eb - ea))


def rotation_motion_length(qa: np.ndarray, qb: np.ndarray, metric: str) -> np.ndarray:
    """True rotation angle swept by ``metric``'s interpolation, shape (N,).

    SLERP sweeps exactly θ; the Euler-angle lerp traces a longer curve on
    SO(3), whose length is integrated over :data:`_NAIVE_STEPS` pieces.
    """
    if metric == "wrapped":
        return rotation_distance(qa, qb, "wrapped")
    ts = np.linspace(0.0, 1.0, _NAIVE_STEPS + 1)
    qs = [rotation_interpolate(qa, qb, np.full(len(qa), t), "naive") for t in ts]
    return sum(np.asarray(rotation_angle(qs[i], qs[i + 1])) for i in range(_NAIVE_STEPS))


def rotation_sweep(qa: np.ndarray, qb: np.ndarray, metric: str) -> float:
    """Bound on the rotation angle swept from qa to qb (one pair, shape (4,)).

    Wrapped: SLERP sweeps exactly the rotation angle. Naive: the roll-pitch-yaw
    lerp turns at ``|ω| ≤ |ṙ| + |ṗ| + |ẏ|``, so the sum of the three naive angle
    changes bounds the sweep.
    """
    if metric == "wrapped":
        return float(rotation_angle(qa, qb))
    return float(np.sum(np.abs(rpy(qb[None])[0] - rpy(qa[None])[0])))


def rotation_extent(metric: str) -> float:
    """The largest rotation distance: π (wrapped) or the roll-pitch-yaw box diagonal."""
    return np.pi if metric == "wrapped" else _RPY_EXTENT


def _rotation_axes(naive_: bool, rotation_of, rpy_of) -> list[ProjectionAxis]:
    """Quaternion x, y, z (extent 2) or the naive roll, pitch, yaw (extent 2π)."""
    if naive_:
        return [
            ProjectionAxis("rotation", lambda sub, j=j: rpy_of(sub)[j], TWO_PI) for j in range(3)
        ]
    return [
        ProjectionAxis("rotation", lambda sub, a=a: getattr(rotation_of(sub), a), 2.0)
        for a in "xyz"
    ]


def _same(sub):
    return sub


class _RigidBody:
    """Shared by SE2 and SE3: box-bounded translation and a rotation weight."""

    _nt = 0  # translation coordinates

    def _check(self) -> None:
        lo, hi = check_bounds(self.name, self.lower, self.upper, self._nt)
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        check_real(self.rot_weight, "rot_weight", finite=False)
        if not np.isfinite(self.rot_weight) or self.rot_weight < 0:
            raise InputError(
                f"rotation weight {self.rot_weight} is invalid",
                element=f"component '{self.name}'",
                hint="use a weight >= 0",
            )

    def coordinate_bounds(self):
        lo = np.full(self.n_coords, -np.inf)
        hi = np.full(self.n_coords, np.inf)
        lo[: self._nt], hi[: self._nt] = self.lower, self.upper
        return lo, hi

    def _middle(self) -> list[float]:
        return (0.5 * np.add(self.lower, self.upper)).tolist()

    def _translation_extent(self) -> float:
        return float(np.linalg.norm(np.subtract(self.upper, self.lower)))

    def _translation_axes(self, naive_: bool, getters) -> list[ProjectionAxis]:
        ext = [self.upper[j] - self.lower[j] for j in range(self._nt)]
        if naive_:
            return [
                ProjectionAxis("translation", lambda sub, j=j: sub[0][j], ext[j])
                for j in range(self._nt)
            ]
        return [
            ProjectionAxis("translation", lambda sub, g=g: getattr(sub, g)(), ext[j])
            for j, g in enumerate(getters)
        ]

    def _ompl_rigid(self, space, rot_weight: float):
        from ._ompl_parts import set_translation_bounds

        set_translation_bounds(space, self.lower, self.upper)
        space.setSubspaceWeight(1, rot_weight)
        return space


@dataclass(frozen=True)
class SE2Component(_RigidBody, Component):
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
    hypot_pair = (0, 1)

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
        return np.concatenate([q[:, :2], wrap(q[:, 2:3])], axis=1)

    def distance(self, a, b, metric):
        dxy = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])
        return dxy + self.rot_weight * angle_motion(a[:, 2], b[:, 2], metric)

    def interpolate(self, a, b, t, metric):
        xy = a[:, :2] + t[:, None] * (b[:, :2] - a[:, :2])
        if metric == "wrapped":
            wa, wb = wrap(a[:, 2]), wrap(b[:, 2])
            th = wrap(wa + t * signed_arc(wa, wb))
        else:
            na, nb = naive(a[:, 2]), naive(b[:, 2])
            th = wrap(na + t * (nb - na))
        return np.concatenate([xy, th[:, None]], axis=1)

    def sample(self, rng, n):
        xy = rng.uniform(self.lower, self.upper, size=(n, 2))
        return np.concatenate([xy, rng.uniform(-np.pi, np.pi, size=(n, 1))], axis=1)

    def max_extent(self, metric):
        return self._translation_extent() + self.rot_weight * (
            np.pi if metric == "wrapped" else TWO_PI
        )

    def naive_from_config(self, q):
        return np.concatenate([q[:, :2], naive(q[:, 2:3])], axis=1)

    def config_from_naive(self, q):
        return self.wrap(q)

    def default_config(self):
        return np.array([*self._middle(), 0.0])

    def motion_weights(self, reach, linear=False):
        return np.array([1.0, 1.0, reach])

    def reach_bound(self, a, b, weights, metric):
        turn = float(angle_motion(a[2], b[2], metric))
        return float(np.hypot(*(b[:2] - a[:2]))) + weights[2] * turn

    def projection_axes(self, naive):
        axes = self._translation_axes(naive, ("getX", "getY"))
        get = (lambda sub: sub[1][0]) if naive else (lambda sub: sub.getYaw())
        return [*axes, ProjectionAxis("angle", get, TWO_PI)]

    def ompl_space(self, metric):
        from .._ompl import ob
        from ._ompl_parts import compound, real_vector

        if metric == "wrapped":
            return self._ompl_rigid(ob.SE2StateSpace(), self.rot_weight)
        return compound(
            (real_vector(self.lower, self.upper), 1.0),
            (real_vector([0.0], [TWO_PI]), self.rot_weight),
        )


@dataclass(frozen=True)
class SO3Component(Component):
    """An orientation-only body: SO(3) as a unit quaternion ``(qx, qy, qz, qw)``.

    The distance is the full rotation angle ``θ = 2 acos|q₁·q₂|`` (scale it with
    the spec weight); interpolation is SLERP, sampling Shoemake's uniform
    quaternions. URDF has no ball joint, so this factor comes in through specs
    (:func:`~cspace_ompl.spaces.so3`) and the Python API only.
    """

    symbol = "SO(3)"
    dim = 3
    n_coords = 4
    n_naive = 3
    quaternion_slice = slice(0, 4)

    @property
    def columns(self):
        return tuple(f"{self.name}.{c}" for c in ("qx", "qy", "qz", "qw"))

    def wrap(self, q):
        return quaternion_canonical(q)

    def distance(self, a, b, metric):
        return rotation_distance(a, b, metric)

    def motion_length(self, a, b, metric):
        return rotation_motion_length(a, b, metric)

    def interpolate(self, a, b, t, metric):
        return rotation_interpolate(a, b, t, metric)

    def sample(self, rng, n):
        return random_quaternions(rng, n)

    def max_extent(self, metric):
        return rotation_extent(metric)

    def naive_from_config(self, q):
        return rpy(q)

    def config_from_naive(self, q):
        return quaternion_from_euler(q)

    def default_config(self):
        return np.array([0.0, 0.0, 0.0, 1.0])

    def motion_weights(self, reach, linear=False):
        return np.array([reach, 0.0, 0.0, 0.0])

    def reach_bound(self, a, b, weights, metric):
        return weights[0] * rotation_sweep(a, b, metric)

    def projection_axes(self, naive):
        return _rotation_axes(naive, _same, _same)

    def ompl_space(self, metric):
        from .._ompl import ob
        from ._ompl_parts import real_vector

        if metric == "wrapped":
            return ob.SO3StateSpace()
        return real_vector(_RPY_LOWER, _RPY_UPPER)

    def ompl_weight(self, metric):
        return 2.0 if metric == "wrapped" else 1.0  # OMPL's SO(3) distance is θ/2


@dataclass(frozen=True)
class SE3Component(_RigidBody, Component):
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
    quaternion_slice = slice(3, 7)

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
        return dt + self.rot_weight * rotation_distance(a[:, 3:], b[:, 3:], metric)

    def motion_length(self, a, b, metric):
        dt = np.linalg.norm(b[:, :3] - a[:, :3], axis=1)
        return dt + self.rot_weight * rotation_motion_length(a[:, 3:], b[:, 3:], metric)

    def interpolate(self, a, b, t, metric):
        xyz = a[:, :3] + t[:, None] * (b[:, :3] - a[:, :3])
        q = rotation_interpolate(a[:, 3:], b[:, 3:], t, metric)
        return np.concatenate([xyz, q], axis=1)

    @staticmethod
    def _rpy(q: np.ndarray) -> np.ndarray:
        """Naive roll-pitch-yaw of SE(3) rows (N, 7) → (N, 3)."""
        return rpy(q[:, 3:])

    def sample(self, rng, n):
        t = rng.uniform(self.lower, self.upper, size=(n, 3))
        return np.concatenate([t, random_quaternions(rng, n)], axis=1)

    def max_extent(self, metric):
        return self._translation_extent() + self.rot_weight * rotation_extent(metric)

    def naive_from_config(self, q):
        return np.concatenate([q[:, :3], rpy(q[:, 3:])], axis=1)

    def config_from_naive(self, q):
        return np.concatenate([q[:, :3], quaternion_from_euler(q[:, 3:6])], axis=1)

    def default_config(self):
        return np.array([*self._middle(), 0.0, 0.0, 0.0, 1.0])

    def motion_weights(self, reach, linear=False):
        return np.array([1.0, 1.0, 1.0, reach, 0.0, 0.0, 0.0])

    def reach_bound(self, a, b, weights, metric):
        turn = rotation_sweep(a[3:], b[3:], metric)
        return float(np.linalg.norm(b[:3] - a[:3])) + weights[3] * turn

    def projection_axes(self, naive):
        axes = self._translation_axes(naive, ("getX", "getY", "getZ"))
        return axes + _rotation_axes(naive, lambda sub: sub.rotation(), lambda sub: sub[1])

    def ompl_space(self, metric):
        from .._ompl import ob
        from ._ompl_parts import compound, real_vector

        if metric == "wrapped":
            # OMPL's SO(3) distance is the half angle: weight 2w gives w × full angle.
            return self._ompl_rigid(ob.SE3StateSpace(), 2.0 * self.rot_weight)
        return compound(
            (real_vector(self.lower, self.upper), 1.0),
            (real_vector(_RPY_LOWER, _RPY_UPPER), self.rot_weight),
        )
