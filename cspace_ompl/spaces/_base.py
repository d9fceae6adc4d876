"""The contract every factor of a configuration space fulfils: :class:`Component`.

A component answers for itself everything other layers need to know about its
kind, so no code outside ``spaces/`` dispatches on component classes:

=================================== ======================================================
hook                                who asks
=================================== ======================================================
``distance``, ``interpolate``       ``Spec``, the numpy reference
``sample``, ``max_extent``          ``Spec``, the numpy reference
``naive_from_config``               the naive twin's coordinates
``ompl_space``, ``ompl_weight``     ``OmplSpace``
``coordinate_bounds``               the robot checker's bounds test
``motion_weights``, ``reach_bound`` the robot checker's reach bound on an edge
``projection_axes``                 the KPIECE projection (``planning/_callbacks.py``)
``default_config``                  ``RobotModel.default_config``
``quaternion_slice``                zero-quaternion checks, comparisons up to sign, timing
``hypot_pair``                      the compiled edge bound's Euclidean column pairs
=================================== ======================================================

Adding a factor is one subclass of :class:`Component` plus its tests.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from .._checks import check_array, check_str
from ..errors import InputError
from ..topology._circle import signed_arc, wrap
from ..topology._common import TWO_PI

__all__ = ["METRICS", "PROJECTION_KINDS", "Component", "ProjectionAxis"]

METRICS = ("wrapped", "naive")

#: KPIECE projection preference: translations first, then angles, then bounded
#: reals, then quaternion parts (the least informative coordinates).
PROJECTION_KINDS = ("translation", "angle", "other", "rotation")


class ProjectionAxis(NamedTuple):
    """One coordinate a KPIECE projection may use.

    ``get(sub_state)`` reads it from the component's own OMPL sub-state (the
    ``state[k]`` of the compound state); ``extent`` is its range, which sets
    the cell size; ``kind`` is one of :data:`PROJECTION_KINDS`.
    """

    kind: str
    get: Callable
    extent: float


def naive(a: np.ndarray) -> np.ndarray:
    """Angles mapped to ``[0, 2π)`` without input checks (the naive twin's coordinate)."""
    a = np.mod(a, TWO_PI)
    return np.where(a >= TWO_PI, a - TWO_PI, a)


def arc(a, b) -> np.ndarray:
    """Geodesic distance on S¹, ``min(|Δ|, 2π−|Δ|)``, for any real angles."""
    return np.abs(signed_arc(wrap(a), wrap(b)))


def angle_motion(a, b, metric: str):
    """How far an angle turns from a to b under ``metric``'s interpolation.

    Wrapped: the shorter arc. Naive: ``|naive(b) − naive(a)|``, the long way
    round through ``[0, 2π)`` when the pair straddles the seam.
    """
    if metric == "wrapped":
        return arc(a, b)
    return np.abs(naive(b) - naive(a))


def check_bounds(name: str, lower, upper, n: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """``(lower, upper)`` as float tuples of length ``n``; InputError when they do not fit."""
    check_str(name, "component name")
    lo = check_array(lower, "lower bound", finite=False).reshape(-1)
    hi = check_array(upper, "upper bound", finite=False).reshape(-1)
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


def box_violation(columns, q, lower, upper) -> str | None:
    """The first coordinate of ``q`` outside ``[lower, upper]``, described, or None."""
    for i, (lo, hi) in enumerate(zip(lower, upper)):
        v = float(q[i])
        if v < lo or v > hi:
            return f"'{columns[i]}' = {v:g} is outside [{lo:g}, {hi:g}]"
    return None


@dataclass(frozen=True)
class Component:
    """Base class: one factor of a product configuration space.

    Array arguments of the reference maths are batches of shape
    ``(N, n_coords)``; ``t`` has shape ``(N,)``.
    """

    name: str

    #: Topology symbol used in the notation, e.g. ``"S¹"``, ``"I"``, ``"SE(2)"``.
    symbol = "?"
    #: Manifold dimension.
    dim = 0
    #: Number of coordinates (columns) in the configuration layout.
    n_coords = 0
    #: Number of coordinates in the naive twin.
    n_naive = 0
    #: Local columns of a unit quaternion ``(x, y, z, w)``, if the factor has one.
    quaternion_slice: ClassVar[slice | None] = None
    #: Local columns ``(i, j)`` whose changes count as one Euclidean step in
    #: :meth:`reach_bound` (``hypot(Δq_i, Δq_j)``: SE(2)'s x and y), if any.
    hypot_pair: ClassVar[tuple[int, int] | None] = None

    def __post_init__(self) -> None:
        check_str(self.name, "component name")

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
        """Distance per row, shape (N,)."""
        raise NotImplementedError

    def interpolate(self, a: np.ndarray, b: np.ndarray, t: np.ndarray, metric: str) -> np.ndarray:
        """The point at fraction ``t`` of ``metric``'s motion from a to b, (N, n_coords)."""
        raise NotImplementedError

    def motion_length(self, a: np.ndarray, b: np.ndarray, metric: str) -> np.ndarray:
        """True-metric length of the motion ``metric``'s interpolation traces from a to b."""
        if metric == "wrapped":
            return self.distance(a, b, "wrapped")
        return self.distance(a, b, "naive")

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` uniform samples, (n, n_coords)."""
        raise NotImplementedError

    def in_bounds(self, q: np.ndarray, tol: float = 0.0) -> np.ndarray:
        """Per row: are the bounded coordinates within bounds (± tol)? Shape (N,)."""
        lo, hi = self.coordinate_bounds()
        return np.all((q >= lo - tol) & (q <= hi + tol), axis=1)

    def bounds_violation(self, q: np.ndarray) -> str | None:
        """A description of the first out-of-bounds coordinate of one config, or None."""
        lo, hi = self.coordinate_bounds()
        return box_violation(self.columns, q, lo, hi)

    def max_extent(self, metric: str) -> float:
        """The largest distance between two points (OMPL's ``getMaximumExtent``)."""
        raise NotImplementedError

    def naive_from_config(self, q: np.ndarray) -> np.ndarray:
        """The naive twin's coordinates, (N, n_naive)."""
        return q

    def config_from_naive(self, q: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`naive_from_config`, (N, n_coords)."""
        return q

    # -- hooks for the other layers --------------------------------------------
    @property
    def tangent_dim(self) -> int:
        """Size of a tangent step ``δ`` at a configuration (an IK Jacobian's columns for
        this factor): the manifold dimension, 1 for S¹ and I, 3 for SE(2) and SO(3),
        6 for SE(3)."""
        return self.dim

    @property
    def vector_columns(self) -> int:
        """Leading coordinates a tangent step adds to, ``q ← q + δ``; the unit quaternion
        after them (SO(3): none before it, SE(3): the translation) turns on the right,
        ``quat ← quat ⊗ exp(δ_ω)`` (see :attr:`quaternion_slice`)."""
        qs = self.quaternion_slice
        return self.n_coords if qs is None else qs.start

    @property
    def scalar_limits(self) -> tuple[float, float] | None:
        """``(lower, upper)`` when the factor is one bounded coordinate (an interval: a
        limited revolute or prismatic joint), else None."""
        return None

    def coordinate_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per column ``(lower, upper)``, shape (n_coords,) each; ±inf where unbounded."""
        return np.full(self.n_coords, -np.inf), np.full(self.n_coords, np.inf)

    def default_config(self) -> np.ndarray:
        """A rest configuration: zero clipped into the bounds, the identity rotation."""
        lo, hi = self.coordinate_bounds()
        return np.clip(np.zeros(self.n_coords), lo, hi)

    def motion_weights(self, reach: float, linear: bool = False) -> np.ndarray:
        """Per column, how far a point moves per unit of that coordinate.

        ``reach`` bounds the distance from the factor's frame to any point it
        carries; ``linear`` says a one-coordinate factor slides (a prismatic
        joint: weight 1) rather than turns (weight ``reach``). Shape (n_coords,).
        """
        raise NotImplementedError

    def reach_bound(self, a: np.ndarray, b: np.ndarray, weights: np.ndarray, metric: str) -> float:
        """Bound on how far any carried point moves on the edge a → b (one pair, (n_coords,)).

        ``weights`` are :meth:`motion_weights` (summed over what the factor
        drives); the motion is ``metric``'s interpolation.
        """
        raise NotImplementedError

    def projection_axes(self, naive: bool) -> list[ProjectionAxis]:
        """The coordinates a KPIECE projection may read from this factor's sub-state."""
        return []

    def ompl_space(self, metric: str):
        """A new OMPL state space of this factor for ``metric`` (imports OMPL)."""
        raise NotImplementedError

    def ompl_weight(self, metric: str) -> float:
        """Factor on the spec weight for the OMPL sub-space, so OMPL's distance is ours."""
        return 1.0
