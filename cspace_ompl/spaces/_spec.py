"""A topology spec: the product of components that makes a configuration space.

A :class:`Spec` is pure description plus the numpy reference maths of the whole
product. :class:`~cspace_ompl.spaces.OmplSpace` turns it into an OMPL state
space. The metric of the product is OMPL's compound convention, the weighted sum
of the component distances,

.. math:: d(a, b) = \\sum_c w_c\\, d_c(a_c, b_c),

so on Tⁿ it is the L1 combination of the joint arcs.

Topology notation
-----------------
Factors are written in a canonical order -- ``SE(3)``, ``SE(2)``, ``SO(3)``, the circle
factors, the interval factors -- with powers for repeats: one circle is ``S¹``,
n ≥ 2 circles are ``Tⁿ``, bounded intervals are ``Iᵏ`` (a bounded box in Rⁿ
counts as ``Iⁿ``). For example a floating base, two continuous joints and five
limited joints is ``SE(3) × T² × I⁵``. The product is commutative up to
homeomorphism, so the order of the columns of a configuration is a separate
matter: it is the order of the components, see :attr:`Spec.columns`.
:attr:`Spec.ascii_notation` gives the same string as ``SE(3) x T^2 x I^5``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from .._checks import check_array, check_bool, check_int, check_real, check_rng, check_sequence
from ..errors import InputError
from ._base import METRICS, PROJECTION_KINDS, Component
from ._components import BoxComponent, CircleComponent, IntervalComponent
from ._rigid import SE2Component, SE3Component, SO3Component

__all__ = ["Spec", "box", "check_metric", "circle", "interval", "se2", "se3", "so3", "torus"]

_SUP = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")


def _power(symbol: str, n: int, ascii_: bool) -> str:
    if n == 1:
        return symbol
    return f"{symbol}^{n}" if ascii_ else symbol + str(n).translate(_SUP)


def check_metric(metric: str) -> None:
    if not isinstance(metric, str) or metric not in METRICS:
        raise InputError(f"unknown metric {metric!r}", hint="use 'wrapped' or 'naive'")


def _column(x, d: int, name: str) -> np.ndarray:
    """``x`` as a float (d,) array; as is when it is one (the checker's motion bound)."""
    if type(x) is np.ndarray and x.shape == (d,) and x.dtype == np.float64:
        return x
    return check_array(x, name, shape=(d,), finite=False)


class Spec:
    """A product configuration space.

    Parameters
    ----------
    components : sequence of Component
        The factors, in column order.
    weights : sequence of float, optional
        One weight per component in the compound distance (default all 1).

    Examples
    --------
    >>> from cspace_ompl.spaces import torus, interval
    >>> spec = torus(2) * interval("slide", 0.0, 0.5)
    >>> spec.notation
    'T² × I'
    >>> spec.columns
    ('q0', 'q1', 'slide')
    """

    def __init__(self, components: Sequence[Component], weights: Sequence[float] | None = None):
        comps = tuple(check_sequence(components, "components", what="Component objects"))
        if not comps:
            raise InputError(
                "a configuration space needs at least one component",
                hint="plan for at least one joint (empty group?)",
            )
        for c in comps:
            if not isinstance(c, Component):
                raise InputError(
                    f"{c!r} is not a Component",
                    hint="use CircleComponent, IntervalComponent, ... or a factory (torus, se2...)",
                )
        if weights is None:
            weights = (1.0,) * len(comps)
        w = tuple(check_array(weights, "weights", ndim=1, finite=False).tolist())
        if len(w) != len(comps) or not all(np.isfinite(x) and x >= 0 for x in w):
            raise InputError(
                f"weights {list(weights)} do not fit {len(comps)} components",
                hint="give one finite non-negative weight per component",
            )
        cols = [col for c in comps for col in c.columns]
        dup = sorted({c for c in cols if cols.count(c) > 1})
        if dup:
            raise InputError(
                f"duplicate coordinate names {dup}", hint="give components unique names"
            )
        self.components: tuple[Component, ...] = comps
        self.weights: tuple[float, ...] = w
        self.columns: tuple[str, ...] = tuple(cols)
        self.n_coords: int = len(cols)
        self.dim: int = sum(c.dim for c in comps)
        self.wrapped_mask: np.ndarray = np.array([m for c in comps for m in c.wrapped_mask])
        self.slices: tuple[slice, ...] = self._slices(c.n_coords for c in comps)
        self.naive_slices: tuple[slice, ...] = self._slices(c.n_naive for c in comps)
        self.n_naive: int = sum(c.n_naive for c in comps)

    @staticmethod
    def _slices(sizes: Iterable[int]) -> tuple[slice, ...]:
        out, start = [], 0
        for n in sizes:
            out.append(slice(start, start + n))
            start += n
        return tuple(out)

    # -- description -----------------------------------------------------------
    def _notation(self, ascii_: bool) -> str:
        counts = {"SE(3)": 0, "SE(2)": 0, "SO(3)": 0, "S¹": 0, "I": 0}
        for c in self.components:
            counts[c.symbol] += c.dim if c.symbol == "I" else 1
        parts = []
        for sym in ("SE(3)", "SE(2)", "SO(3)"):
            if counts[sym]:
                parts.append(_power(sym, counts[sym], ascii_))
        if counts["S¹"] == 1:
            parts.append("S^1" if ascii_ else "S¹")
        elif counts["S¹"] > 1:
            parts.append(_power("T", counts["S¹"], ascii_))
        if counts["I"]:
            parts.append(_power("I", counts["I"], ascii_))
        return (" x " if ascii_ else " × ").join(parts)

    @property
    def notation(self) -> str:
        """The topology in the project's notation, e.g. ``'SE(3) × T² × I⁵'``."""
        return self._notation(False)

    @property
    def ascii_notation(self) -> str:
        """The same in ASCII, e.g. ``'SE(3) x T^2 x I^5'``."""
        return self._notation(True)

    def __mul__(self, other: Spec) -> Spec:
        if not isinstance(other, Spec):
            return NotImplemented
        return Spec(self.components + other.components, self.weights + other.weights)

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Spec)
            and self.components == other.components
            and self.weights == other.weights
        )

    def __hash__(self) -> int:
        return hash((self.components, self.weights))

    def __repr__(self) -> str:
        return f"Spec({self.notation!s}, columns={list(self.columns)})"

    # -- input handling ----------------------------------------------------------
    def _batch(self, q, name: str = "configuration") -> tuple[np.ndarray, bool]:
        try:
            arr = np.asarray(q, dtype=np.float64)
        except (TypeError, ValueError, OverflowError) as exc:
            raise InputError(f"cannot read {name} as numbers ({exc})") from None
        single = arr.ndim == 1
        arr = np.atleast_2d(arr)
        if arr.ndim != 2 or arr.shape[1] != self.n_coords:
            raise InputError(
                f"{name} has shape {np.shape(q)}, expected ({self.n_coords},) or "
                f"(N, {self.n_coords}) for columns {list(self.columns)}",
                hint=f"give {self.n_coords} values per configuration",
            )
        return arr, single

    def check_config(self, q, what: str = "configuration") -> np.ndarray:
        """Validate one configuration and return it normalised.

        Raises :class:`InputError` naming the offending column on a wrong length,
        NaN or infinity, a zero quaternion, or a bounded coordinate outside its
        bounds. Angles of continuous coordinates are wrapped, never refused.
        """
        arr, single = self._batch(q, what)
        if not single:
            raise InputError(f"{what} must be one configuration, got shape {arr.shape}")
        bad = np.nonzero(~np.isfinite(arr[0]))[0]
        if bad.size:
            col = self.columns[int(bad[0])]
            raise InputError(
                f"{what} has {arr[0, bad[0]]} in column '{col}'", hint="give finite values"
            )
        for comp, sl in zip(self.components, self.slices):
            qs = comp.quaternion_slice
            if qs is not None and not np.any(arr[0, sl][qs]):
                raise InputError(
                    f"{what} has a zero quaternion for '{comp.name}'",
                    hint="give a unit quaternion (x, y, z, w)",
                )
            msg = comp.bounds_violation(arr[0, sl])
            if msg:
                raise InputError(
                    f"{what} is out of bounds: {msg}", hint="move it inside the bounds"
                )
        return self.wrap(arr[0])

    # -- reference maths -----------------------------------------------------------
    def wrap(self, q) -> np.ndarray:
        """Normalise: angles to ``[-π, π)``, quaternions to unit norm with canonical sign."""
        arr, single = self._batch(q)
        out = np.concatenate([c.wrap(arr[:, sl]) for c, sl in zip(self.components, self.slices)], 1)
        return out[0] if single else out

    def distance(self, a, b, metric: str = "wrapped"):
        """Compound distance ``Σ w_c d_c`` (OMPL's convention); broadcasts a batch.

        Returns a float for two single configurations, else shape (N,).
        """
        check_metric(metric)
        A, sa = self._batch(a, "a")
        B, sb = self._batch(b, "b")
        A, B = np.broadcast_arrays(A, B)
        d = sum(
            w * c.distance(A[:, sl], B[:, sl], metric)
            for c, w, sl in zip(self.components, self.weights, self.slices)
        )
        return float(d[0]) if (sa and sb) else d

    def interpolate(self, a, b, t, metric: str = "wrapped") -> np.ndarray:
        """Interpolate with ``metric``'s rule: geodesic (wrapped) or component lerp (naive).

        ``a`` and ``b`` are (d,) or (N, d); ``t`` is a scalar or (N,). Returns (d,)
        for a single pair and scalar ``t``, else (N, d).
        """
        check_metric(metric)
        A, sa = self._batch(a, "a")
        B, sb = self._batch(b, "b")
        T = np.atleast_1d(check_array(t, "t", ndim=(0, 1), finite=False))
        n = max(len(A), len(B), len(T))
        A = np.broadcast_to(A, (n, self.n_coords))
        B = np.broadcast_to(B, (n, self.n_coords))
        T = np.broadcast_to(T, (n,))
        out = np.concatenate(
            [
                c.interpolate(A[:, sl], B[:, sl], T, metric)
                for c, sl in zip(self.components, self.slices)
            ],
            axis=1,
        )
        return out[0] if (sa and sb and np.ndim(t) == 0) else out

    def sample(self, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
        """Uniform samples (Shoemake for SO(3) and SE(3) rotations); (d,) or (n, d)."""
        rng = check_rng(rng)
        m = 1 if n is None else check_int(n, "n", lo=0)
        out = np.concatenate([c.sample(rng, m) for c in self.components], axis=1)
        return out[0] if n is None else out

    def in_bounds(self, q, tol: float = 0.0):
        """Per configuration: do all bounded coordinates lie within their bounds?"""
        arr, single = self._batch(q)
        ok = np.ones(len(arr), dtype=bool)
        for c, sl in zip(self.components, self.slices):
            ok &= c.in_bounds(arr[:, sl], tol)
        return bool(ok[0]) if single else ok

    def max_extent(self, metric: str = "wrapped") -> float:
        """The largest distance in the space, ``Σ w_c extent_c`` (OMPL's getMaximumExtent)."""
        check_metric(metric)
        return float(sum(w * c.max_extent(metric) for c, w in zip(self.components, self.weights)))

    def naive_from_config(self, q) -> np.ndarray:
        """Coordinates of the naive twin (angles in ``[0, 2π)``, SE(3) as roll-pitch-yaw)."""
        arr, single = self._batch(q)
        out = np.concatenate(
            [c.naive_from_config(arr[:, sl]) for c, sl in zip(self.components, self.slices)], 1
        )
        return out[0] if single else out

    def config_from_naive(self, qn) -> np.ndarray:
        """Inverse of :meth:`naive_from_config` (angles back in ``[-π, π)``)."""
        arr = np.atleast_2d(check_array(qn, "qn", ndim=(1, 2), finite=False))
        single = np.ndim(qn) == 1
        if arr.shape[1] != self.n_naive:
            raise InputError(
                f"naive coordinates have shape {np.shape(qn)}, expected (..., {self.n_naive})",
                hint=f"give {self.n_naive} naive coordinates per configuration",
            )
        out = np.concatenate(
            [c.config_from_naive(arr[:, sl]) for c, sl in zip(self.components, self.naive_slices)],
            1,
        )
        return out[0] if single else out

    # -- what other layers ask (each component answers for its own columns) -----------
    def coordinate_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per column ``(lower, upper)``, shape (d,) each; ±inf for angles and quaternions."""
        lo, hi = zip(*(c.coordinate_bounds() for c in self.components))
        return np.concatenate(lo).astype(float), np.concatenate(hi).astype(float)

    def default_config(self) -> np.ndarray:
        """A rest configuration (zeros clipped into bounds, identity rotations), (d,)."""
        return np.concatenate([c.default_config() for c in self.components]).astype(float)

    def reach_bound(self, a, b, weights, metric: str = "wrapped") -> float:
        """``Σ_c`` of each component's bound on how far a carried point moves on a → b.

        ``a``, ``b`` and ``weights`` (per column, from
        :meth:`Component.motion_weights <cspace_ompl.spaces.Component.motion_weights>`)
        have shape (d,); the motion is ``metric``'s interpolation.
        """
        a, b, weights = (
            _column(x, self.n_coords, name)
            for x, name in ((a, "a"), (b, "b"), (weights, "weights"))
        )
        return float(
            sum(
                c.reach_bound(a[sl], b[sl], weights[sl], metric)
                for c, sl in zip(self.components, self.slices)
            )
        )

    def projection_axes(self, naive: bool = False) -> list[tuple]:
        """``(get(state), extent)`` pairs for a KPIECE projection, in preference order.

        ``get`` reads one coordinate from a compound OMPL state of this spec's
        :class:`OmplSpace`; translations come first, then angles, bounded reals,
        and quaternion parts last (see :data:`~._base.PROJECTION_KINDS`).
        """
        naive = check_bool(naive, "naive")
        by_kind: dict[str, list] = {k: [] for k in PROJECTION_KINDS}
        for k, comp in enumerate(self.components):
            for ax in comp.projection_axes(naive):
                by_kind[ax.kind].append((lambda st, k=k, g=ax.get: g(st[k]), ax.extent))
        return [pair for kind in PROJECTION_KINDS for pair in by_kind[kind]]

    # -- paths -------------------------------------------------------------------
    def length(self, path, metric: str = "wrapped") -> float:
        """True-metric length of the motion through ``path`` (shape (N, d)).

        With ``metric="wrapped"`` the waypoints are joined by geodesics and this
        is ``Σ d(p_i, p_{i+1})``. With ``metric="naive"`` they are joined the way
        the naive twin interpolates (angles linearly through ``[0, 2π)``), and this
        is the true length of *that* motion: a naive step from 0.1 to 2π−0.1
        counts 2π−0.2, the arc it actually sweeps.
        """
        check_metric(metric)
        P, _ = self._batch(path, "path")
        if len(P) < 2:
            return 0.0
        A, B = P[:-1], P[1:]
        total = sum(
            w * c.motion_length(A[:, sl], B[:, sl], metric)
            for c, w, sl in zip(self.components, self.weights, self.slices)
        )
        return float(np.sum(total))

    def densify(self, path, resolution: float, metric: str = "wrapped") -> np.ndarray:
        """Insert interpolated states so consecutive states are at most ``resolution`` apart.

        Distance and interpolation are ``metric``'s own, so a densified naive
        path traces the same motion as the original.
        """
        check_metric(metric)
        resolution = check_real(resolution, "resolution", finite=False)
        if not (np.isfinite(resolution) and resolution > 0):
            raise InputError(f"resolution {resolution} must be > 0", hint="pass e.g. 0.01")
        P, _ = self._batch(path, "path")
        if len(P) < 2:
            return P.copy()
        seg = np.atleast_1d(self.distance(P[:-1], P[1:], metric))
        counts = np.maximum(1, np.ceil(seg / resolution - 1e-12).astype(int))
        pieces = []
        for i, n in enumerate(counts):
            t = np.arange(n) / n
            pieces.append(self.interpolate(P[i], P[i + 1], t, metric).reshape(n, -1))
        pieces.append(P[-1:])
        return np.concatenate(pieces, axis=0)

    def unwrap(self, path) -> np.ndarray:
        """The path with every wrapped column unwrapped (no ±π jumps between samples)."""
        from ..topology import unwrap_angles

        P, _ = self._batch(path, "path")
        out = P.copy()
        if self.wrapped_mask.any():
            out[:, self.wrapped_mask] = unwrap_angles(P[:, self.wrapped_mask], axis=0)
        return out


# -- convenience constructors --------------------------------------------------------


def torus(n: int, names: Sequence[str] | None = None) -> Spec:
    """Tⁿ: ``n`` continuous joints named ``q0 ... q{n-1}`` unless ``names`` are given."""
    n = check_int(n, "n", lo=1)
    names = [f"q{i}" for i in range(n)] if names is None else check_sequence(names, "names")
    if len(names) != n:
        raise InputError(f"torus({n}) needs {n} >= 1 names, got {list(names)}")
    return Spec([CircleComponent(str(nm)) for nm in names])


def circle(name: str = "theta") -> Spec:
    """S¹, one continuous joint."""
    return Spec([CircleComponent(name)])


def interval(name: str, lower: float, upper: float) -> Spec:
    """One bounded coordinate ``[lower, upper]``."""
    return Spec([IntervalComponent(name, lower, upper)])


def box(lower, upper, name: str = "p") -> Spec:
    """A bounded box of Rⁿ with the Euclidean metric."""
    lower = check_array(lower, "lower", ndim=(0, 1), finite=False)
    upper = check_array(upper, "upper", ndim=(0, 1), finite=False)
    return Spec([BoxComponent(name, tuple(np.ravel(lower)), tuple(np.ravel(upper)))])


def se2(lower=(-1.0, -1.0), upper=(1.0, 1.0), rot_weight: float = 0.5, name: str = "base") -> Spec:
    """SE(2) with ``(x, y)`` bounds and rotation weight ``w`` (OMPL default 0.5)."""
    lower = check_array(lower, "lower", shape=(2,), finite=False)
    upper = check_array(upper, "upper", shape=(2,), finite=False)
    return Spec([SE2Component(name, tuple(lower), tuple(upper), rot_weight)])


def se3(
    lower=(-1.0, -1.0, -1.0), upper=(1.0, 1.0, 1.0), rot_weight: float = 0.5, name: str = "base"
) -> Spec:
    """SE(3) with ``(x, y, z)`` bounds and rotation weight ``w`` on the full angle."""
    lower = check_array(lower, "lower", shape=(3,), finite=False)
    upper = check_array(upper, "upper", shape=(3,), finite=False)
    return Spec([SE3Component(name, tuple(lower), tuple(upper), rot_weight)])


def so3(name: str = "rot") -> Spec:
    """SO(3), an orientation-only body: a unit quaternion, distance the rotation angle."""
    return Spec([SO3Component(name)])
