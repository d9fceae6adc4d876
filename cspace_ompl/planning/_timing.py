"""Timing coordinates and the blended geometric path that TOPP-RA times.

Timing coordinates
------------------
A path in the spec's columns is mapped to coordinates ``X`` in which every
planned edge is a straight line, so the piecewise-linear path in ``X`` is
*exactly* the motion the planner checked:

============ ======================================= ===============================
component    timing coordinates                      on an edge
============ ======================================= ===============================
Interval/Box the columns                             linear
Circle       the angle, **unwrapped** along the path linear, shorter arc (wrapped)
             (naive: the angle in [0, 2π))           or the naive long way (naive)
SE(2)        ``x, y`` and the unwrapped ``yaw``       linear xy, shorter-arc yaw
SE(3)        ``x, y, z`` and ``r ∈ R³``, the running linear translation, SLERP
             sum of the edges' body rotation vectors
============ ======================================= ===============================

A continuous joint from 3.0 to −3.0 rad therefore moves +0.283 rad (through
π), never −6.0. For SE(3) the quaternion is never timed as four joints: an
edge from ``q_k`` to ``q_{k+1}`` is the SLERP ``q_k ⊗ Exp(λ ω_k)`` with
``ω_k = Log(q_k⁻¹ q_{k+1})`` (shorter arc), and ``r`` runs linearly from
``r_k`` to ``r_k + ω_k``, so ``ṙ`` is exactly the body angular velocity.
Velocity and acceleration limits apply to ``ẋ, ẏ, ż`` (world frame) and to
each component of ``ṙ`` (``NAME.rot``). Paths with an SE(3) component stop at
every waypoint (no blends), which keeps ``ṙ = ω`` exact everywhere.

The blended path
----------------
:class:`BlendedPath` replaces the corner at waypoint ``k`` by a quadratic
Bézier curve from ``X_k − d_k u_in`` through the control point ``X_k`` to
``X_k + d_k u_out`` (``u`` the unit edge directions). Parameterised by ``s``
with ``ds`` equal to arc length on the lines, every piece is a quadratic

.. math:: X(σ) = c_0 + c_1 σ + c_2 σ^2, \\quad σ ∈ [0, ℓ_p],

the path is C¹ with ``|X'(s)| ≤ 1``, and its total parameter length equals
the polyline's. ``d_k = 0`` at a corner that is not straight is a **stop**:
the path is split there and each part is timed from rest to rest.
"""

from __future__ import annotations

import numpy as np

from ..errors import TrajectoryError
from ..topology import signed_arc, wrap
from ..topology._common import TWO_PI
from ..topology._so3 import quaternion_exp, quaternion_log, quaternion_product

__all__ = ["BlendedPath", "TimingMap"]

_STRAIGHT = 1e-9  # corners turning less than this (|u_out - u_in|) need no blend
_MIN_BLEND = 1e-6  # smaller blends (curvature above 1e6) become stops


class TimingMap:
    """Maps a spec's columns to timing coordinates and back.

    Parameters
    ----------
    spec : Spec
    metric : {"wrapped", "naive"}
        How the path's waypoints are joined (the planning metric).

    Attributes
    ----------
    coords : list of (str, str)
        ``(coordinate name, joint name)`` per timing coordinate.
    m : int
        Number of timing coordinates.
    has_se3 : bool
    """

    def __init__(self, spec, metric: str = "wrapped") -> None:
        self.spec = spec
        self.metric = metric
        self.coords: list[tuple[str, str]] = []
        self._cols: list[tuple[object, slice, slice]] = []  # component, config cols, timing cols
        self.has_se3 = False
        m = 0
        for comp, sl in zip(spec.components, spec.slices):
            qs = comp.quaternion_slice  # SE(3), SO(3): translation (if any), then a quaternion
            if qs is not None:
                if metric == "naive":
                    raise TrajectoryError(
                        f"a naive plan of the {comp.symbol} joint '{comp.name}' cannot be timed: "
                        "its Euler-angle interpolation is not a rigid motion",
                        hint="plan with the wrapped metric",
                    )
                names = [*comp.columns[: qs.start], *(f"{comp.name}.w{a}" for a in "xyz")]
                self.has_se3 = True
            else:
                names = list(comp.columns)
            self.coords += [(n, comp.name) for n in names]
            self._cols.append((comp, sl, slice(m, m + len(names))))
            m += len(names)
        self.m = m
        self._anchors: dict[int, np.ndarray] = {}

    def coords_from_path(self, path: np.ndarray) -> np.ndarray:
        """Timing coordinates of the waypoints, shape (N, m); row 0 equals the start.

        Angles are unwrapped edge by edge under the metric's interpolation;
        SE(3) orientations become the running sum of body rotation vectors (the
        sign-continuous anchor quaternions are kept for :meth:`configs`).
        """
        P = np.asarray(path, dtype=float)
        X = np.empty((len(P), self.m))
        for i, (comp, sl, tl) in enumerate(self._cols):
            block = P[:, sl]
            qs = comp.quaternion_slice
            if qs is not None:
                q = block[:, qs] / np.linalg.norm(block[:, qs], axis=1, keepdims=True)
                for k in range(1, len(q)):  # shorter arc: consecutive quaternions agree in sign
                    if np.dot(q[k - 1], q[k]) < 0:
                        q[k] = -q[k]
                rel = quaternion_product(q[:-1] * np.array([-1.0, -1.0, -1.0, 1.0]), q[1:])
                steps = quaternion_log(rel)
                rv = np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])
                X[:, tl] = np.concatenate([block[:, : qs.start], rv], axis=1)
                self._anchors[i] = q
                continue
            out = block.copy()
            wrapped = np.array(comp.wrapped_mask, dtype=bool)
            if wrapped.any():
                ang = block[:, wrapped]
                if self.metric == "wrapped":
                    w = wrap(ang)
                    steps = signed_arc(w[:-1], w[1:])
                    run = np.vstack([np.zeros(ang.shape[1]), np.cumsum(steps, 0)])
                    out[:, wrapped] = ang[0] + run
                else:
                    out[:, wrapped] = np.mod(ang, TWO_PI)
            X[:, tl] = out
        return X

    def configs(self, X, dX, ddX, seg: np.ndarray, waypoints_X: np.ndarray):
        """Columns ``q, qd, qdd`` (each (n, spec.n_coords)) from timing coordinates.

        ``seg`` is the edge index of each sample (used for SE(3) orientations:
        ``q = q_k ⊗ Exp(r − r_k)``); ``waypoints_X`` the waypoints' timing
        coordinates.
        """
        n = len(X)
        q = np.empty((n, self.spec.n_coords))
        qd = np.empty_like(q)
        qdd = np.empty_like(q)
        for i, (comp, sl, tl) in enumerate(self._cols):
            qs = comp.quaternion_slice
            if qs is None:
                q[:, sl], qd[:, sl], qdd[:, sl] = X[:, tl], dX[:, tl], ddX[:, tl]
                continue
            nt, t0 = qs.start, tl.start  # translation coordinates, first timing column
            q[:, sl.start : sl.start + nt] = X[:, t0 : t0 + nt]
            qd[:, sl.start : sl.start + nt] = dX[:, t0 : t0 + nt]
            qdd[:, sl.start : sl.start + nt] = ddX[:, t0 : t0 + nt]
            rot = slice(t0 + nt, t0 + nt + 3)
            r, w, wd = X[:, rot], dX[:, rot], ddX[:, rot]
            anchor = self._anchors[i][seg]
            rk = waypoints_X[seg, rot]
            quat = quaternion_product(anchor, quaternion_exp(r - rk))
            zero = np.zeros((n, 1))
            wq = np.concatenate([w, zero], axis=1)
            wdq = np.concatenate([wd, zero], axis=1)
            # q̇ = ½ q ⊗ ω ; q̈ = ½ q ⊗ ω̇ + ¼ q ⊗ ω ⊗ ω  (ω in the body frame)
            dquat = 0.5 * quaternion_product(quat, wq)
            ddquat = 0.5 * quaternion_product(quat, wdq) + 0.5 * quaternion_product(dquat, wq)
            q[:, sl.start + nt : sl.stop] = quat
            qd[:, sl.start + nt : sl.stop] = dquat
            qdd[:, sl.start + nt : sl.stop] = ddquat
        return q, qd, qdd


class BlendedPath:
    """A C¹ path of lines and quadratic blends through waypoints (see the module docstring).

    Parameters
    ----------
    X : ndarray, shape (N, m)
        Waypoints in timing coordinates, consecutive ones distinct.
    alpha : ndarray, shape (N,)
        Blend size per corner as a fraction of the largest one
        (``d_k = alpha_k · ½ min(ℓ_{k−1}, ℓ_k)``); 0 is a stop. Entries 0 and
        N−1 are ignored.

    Attributes
    ----------
    breaks : ndarray, shape (P + 1,)
        Piece boundaries in ``s``; ``breaks[-1]`` is the path length.
    c0, c1, c2 : ndarray, shape (P, m)
        Quadratic coefficients of each piece in ``σ = s − breaks[p]``.
    corner : ndarray of int, shape (P,)
        The corner a blend piece replaces, −1 for lines.
    seg : ndarray of int, shape (P,)
        The edge a line piece lies on (for a blend: the edge before the corner).
    stops : ndarray
        The ``s`` values where the path stops (its ends included), increasing.
    """

    def __init__(self, X: np.ndarray, alpha: np.ndarray) -> None:
        X = np.asarray(X, dtype=float)
        N = len(X)
        edge = np.diff(X, axis=0)
        ell = np.linalg.norm(edge, axis=1)
        u = edge / ell[:, None]
        d = np.zeros(N)
        stop = np.zeros(N, dtype=bool)
        stop[0] = stop[-1] = True
        for k in range(1, N - 1):
            if np.linalg.norm(u[k] - u[k - 1]) < _STRAIGHT:
                continue
            d[k] = float(alpha[k]) * 0.5 * min(ell[k - 1], ell[k])
            if d[k] < _MIN_BLEND:
                d[k] = 0.0
            stop[k] = d[k] <= 0.0
        c0, c1, c2, lens, corner, seg = [], [], [], [], [], []
        zeros = np.zeros(X.shape[1])
        stops_s, s = [0.0], 0.0
        for k in range(N - 1):
            start = X[k] + d[k] * u[k]
            length = ell[k] - d[k] - d[k + 1]
            if length > 1e-12:
                c0.append(start)
                c1.append(u[k])
                c2.append(zeros)
                lens.append(length)
                corner.append(-1)
                seg.append(k)
            s += max(length, 0.0) if length > 1e-12 else 0.0
            j = k + 1
            if j < N - 1 and d[j] > 0:
                A, C, B = X[j] - d[j] * u[k], X[j], X[j] + d[j] * u[j]
                L = 2.0 * d[j]
                c0.append(A)
                c1.append(2.0 * (C - A) / L)
                c2.append((A - 2.0 * C + B) / L**2)
                lens.append(L)
                corner.append(j)
                seg.append(k)
                s += L
            elif j < N - 1 and stop[j]:
                stops_s.append(s)
        self.X = X
        self.d = d
        self.c0, self.c1, self.c2 = np.array(c0), np.array(c1), np.array(c2)
        self.lengths = np.array(lens)
        self.breaks = np.concatenate([[0.0], np.cumsum(self.lengths)])
        self.corner = np.array(corner, dtype=int)
        self.seg = np.array(seg, dtype=int)
        stops_s.append(float(self.breaks[-1]))
        self.stops = np.array(stops_s)
        self.stop_corners = np.nonzero(stop[1:-1])[0] + 1

    @property
    def length(self) -> float:
        return float(self.breaks[-1])

    def piece(self, s: np.ndarray, lo: int = 0, hi: int | None = None) -> np.ndarray:
        """The piece index of each ``s``, restricted to pieces ``lo..hi``."""
        hi = len(self.lengths) - 1 if hi is None else hi
        p = np.searchsorted(self.breaks, s, side="right") - 1
        return np.clip(p, lo, hi)

    def evaluate(self, s, p: np.ndarray | None = None):
        """``X(s), X'(s), X''(s)``, each (n, m), with pieces ``p`` (default: by ``s``)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if p is None:
            p = self.piece(s)
        sig = np.clip(s - self.breaks[p], 0.0, self.lengths[p])[:, None]
        c1, c2 = self.c1[p], self.c2[p]
        return self.c0[p] + sig * (c1 + sig * c2), c1 + 2.0 * sig * c2, 2.0 * c2

    def part_pieces(self, j: int) -> tuple[int, int]:
        """First and last piece of part ``j`` (the stretch between stops j and j+1)."""
        lo = int(np.searchsorted(self.breaks, self.stops[j], side="right") - 1)
        hi = int(np.searchsorted(self.breaks, self.stops[j + 1], side="left") - 1)
        return max(lo, 0), max(min(hi, len(self.lengths) - 1), max(lo, 0))

    def speed_bound(self) -> np.ndarray:
        """Per piece and coordinate, ``max |X_i'(σ)|`` over the piece, shape (P, m)."""
        end = self.c1 + 2.0 * self.lengths[:, None] * self.c2
        return np.maximum(np.abs(self.c1), np.abs(end))


class PartPath:
    """One stop-to-stop part of a :class:`BlendedPath`, as a toppra geometric path."""

    def __init__(self, path: BlendedPath, j: int) -> None:
        self.path = path
        self.s0, self.s1 = float(path.stops[j]), float(path.stops[j + 1])
        self.lo, self.hi = path.part_pieces(j)

    @property
    def dof(self) -> int:
        return self.path.X.shape[1]

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self.s0, self.s1])

    @property
    def waypoints(self):
        return None

    def __call__(self, ss, order: int = 0):
        scalar = np.ndim(ss) == 0
        s = np.atleast_1d(np.asarray(ss, dtype=float))
        out = self.path.evaluate(s, self.path.piece(s, self.lo, self.hi))[order]
        return out[0] if scalar else out

    def eval(self, ss):
        return self(ss, 0)

    def evald(self, ss):
        return self(ss, 1)

    def evaldd(self, ss):
        return self(ss, 2)

    def gridpoints(self, per_unit: float, per_blend: int = 4) -> np.ndarray:
        """Grid of ``s``: every piece boundary, ``per_blend`` steps per blend, lines
        cut so no step is longer than ``1/per_unit``."""
        pts = []
        P = self.path
        for p in range(self.lo, self.hi + 1):
            a, b = P.breaks[p], P.breaks[p + 1]
            a, b = max(a, self.s0), min(b, self.s1)
            if b <= a:
                continue
            n = per_blend if P.corner[p] >= 0 else max(2, int(np.ceil((b - a) * per_unit)))
            pts.append(np.linspace(a, b, n + 1)[:-1])
        pts.append([self.s1])
        g = np.unique(np.concatenate(pts))
        g = g[np.concatenate([[True], np.diff(g) > 1e-12])]
        # TOPP-RA wants the grid to span the part's interval exactly
        g[0], g[-1] = self.s0, self.s1
        return g
