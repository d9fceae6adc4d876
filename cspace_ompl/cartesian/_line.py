"""The commanded motion of a Cartesian path: tool poses as a function of one parameter.

A :class:`CartesianLine` joins poses ``P_0 … P_n`` (4×4, root frame) by segments;
segment ``i`` covers the parameter ``s ∈ [i, i + 1]`` with ``t = s − i``:

* ``"linear"`` (MoveIt's ``computeCartesianPath``): a straight line in position and
  SLERP in orientation,

  .. math:: p(t) = (1 − t)\\,p_i + t\\,p_{i+1}, \\qquad
            R(t) = R_i \\exp(t\\,[ω]_×), \\quad ω = \\log(R_iᵀ R_{i+1});

* ``"screw"`` (a constant twist, MPlib's ``plan_screw``): with the body twist
  ``ξ = (ω, v) = \\log(P_i^{-1} P_{i+1})``,

  .. math:: P(t) = P_i \\exp(t\\,\\hat ξ),

  a helix about the screw axis: the tool point moves at the constant speed ``‖v‖``
  and turns at ``‖ω‖``.

Both share the same rotation path (the rotation part of ``P_i exp(tξ̂)`` is
``R_i exp(t[ω]×)``), so they differ only in the position, and not at all for a
pure translation or a rotation about the tool point.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

__all__ = ["INTERPOLATIONS", "CartesianLine", "so3_exp", "so3_log"]

INTERPOLATIONS = ("linear", "screw")


def _skew(w: np.ndarray) -> np.ndarray:
    """``[w]_×`` of vectors (..., 3) → (..., 3, 3)."""
    out = np.zeros((*w.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -w[..., 2], w[..., 1]
    out[..., 1, 0], out[..., 1, 2] = w[..., 2], -w[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -w[..., 1], w[..., 0]
    return out


def so3_exp(w) -> np.ndarray:
    """Rodrigues: ``exp([w]×)`` of rotation vectors (..., 3) → (..., 3, 3).

    .. math:: \\exp([w]_×) = I + \\frac{\\sin θ}{θ}[w]_× + \\frac{1 − \\cos θ}{θ^2}[w]_×^2,
              \\quad θ = \\lVert w \\rVert

    with the Taylor limits ``1 − θ²/6`` and ``1/2 − θ²/24`` below θ = 1e-4.
    """
    w = np.asarray(w, dtype=float)
    th = np.linalg.norm(w, axis=-1)
    small = th < 1e-4
    ts = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th**2 / 6.0, np.sin(ts) / ts)
    b = np.where(small, 0.5 - th**2 / 24.0, (1.0 - np.cos(ts)) / ts**2)
    k = _skew(w)
    return np.eye(3) + a[..., None, None] * k + b[..., None, None] * (k @ k)


def so3_log(r) -> np.ndarray:
    """Rotation vector ``w`` with ``exp([w]×) = r``, (3, 3) → (3,), angle in ``[0, π]``.

    Stable near 0 (the antisymmetric part) and near π (the axis from the
    symmetric part ``(r + rᵀ)/2 + ...``).
    """
    r = np.asarray(r, dtype=float)
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    s = 0.5 * float(np.linalg.norm(w))
    c = 0.5 * (float(np.trace(r)) - 1.0)
    th = math.atan2(s, c)
    if th < 1e-7:
        return 0.5 * w
    if math.pi - th > 1e-4:
        return (th / (2.0 * s)) * w
    i = int(np.argmax(np.diag(r)))
    a = 0.5 * (r[:, i] + r[i, :])
    a[i] = r[i, i] + 1.0
    a /= np.linalg.norm(a)
    if a @ w < 0:
        a = -a
    return th * a


def _left_jacobian(w: np.ndarray) -> np.ndarray:
    """``V(w)`` (..., 3, 3), with ``exp(ξ̂)`` translating by ``V(ω) v`` for ``ξ = (ω, v)``:

    .. math:: V = I + \\frac{1 − \\cos θ}{θ^2}[ω]_× + \\frac{θ − \\sin θ}{θ^3}[ω]_×^2
    """
    w = np.asarray(w, dtype=float)
    th = np.linalg.norm(w, axis=-1)
    small = th < 1e-4
    ts = np.where(small, 1.0, th)
    a = np.where(small, 0.5 - th**2 / 24.0, (1.0 - np.cos(ts)) / ts**2)
    b = np.where(small, 1.0 / 6.0 - th**2 / 120.0, (ts - np.sin(ts)) / ts**3)
    k = _skew(w)
    return np.eye(3) + a[..., None, None] * k + b[..., None, None] * (k @ k)


class CartesianLine:
    """The commanded tool poses of a Cartesian path (see the module notes).

    Parameters
    ----------
    poses : array_like, shape (n + 1, 4, 4)
        ``P_0`` (the start's tool pose) and the ``n`` waypoints, in the root frame.
    interpolation : {"linear", "screw"}

    Attributes
    ----------
    translation, rotation : ndarray, shape (n,)
        Per segment: the path length of the tool point (m: ``‖Δp‖`` for a line,
        ``‖v‖`` for a screw) and the rotation angle (rad).
    """

    def __init__(self, poses, interpolation: str = "linear") -> None:
        if interpolation not in INTERPOLATIONS:
            raise InputError(
                f"unknown interpolation {interpolation!r}",
                hint=f"use one of {', '.join(INTERPOLATIONS)}",
            )
        P = np.asarray(poses, dtype=float)
        if P.ndim != 3 or P.shape[1:] != (4, 4) or len(P) < 2:
            raise InputError(f"a Cartesian line needs two or more 4x4 poses, got shape {P.shape}")
        self.poses = P
        self.interpolation = interpolation
        n = len(P) - 1
        self.omega = np.zeros((n, 3))  # body rotation vector of each segment
        self.v = np.zeros((n, 3))  # body translation of the screw (unused for lines)
        for i in range(n):
            rel = P[i, :3, :3].T @ P[i + 1, :3, :3]
            self.omega[i] = so3_log(rel)
            dp_body = P[i, :3, :3].T @ (P[i + 1, :3, 3] - P[i, :3, 3])
            self.v[i] = np.linalg.solve(_left_jacobian(self.omega[i]), dp_body)
        self.rotation = np.linalg.norm(self.omega, axis=1)
        if interpolation == "screw":
            self.translation = np.linalg.norm(self.v, axis=1)
        else:
            self.translation = np.linalg.norm(np.diff(P[:, :3, 3], axis=0), axis=1)

    @property
    def n_segments(self) -> int:
        return len(self.poses) - 1

    def steps(self, max_step: float, max_rotation_step: float, min_steps: int = 1) -> np.ndarray:
        """Steps per segment: ``max(⌈translation / max_step⌉, ⌈rotation / max_rotation_step⌉,
        min_steps)`` (a bound of 0 or less is not applied), shape (n,) of int ≥ 1."""
        out = np.full(self.n_segments, max(1, int(min_steps)), dtype=np.int64)
        for length, bound in ((self.translation, max_step), (self.rotation, max_rotation_step)):
            if bound > 0:
                out = np.maximum(out, np.ceil(length / bound - 1e-9).astype(np.int64))
        return out

    def pose(self, s) -> np.ndarray:
        """The commanded pose at parameter ``s`` (scalar or (N,)), (4, 4) or (N, 4, 4).

        ``s`` is clipped to ``[0, n]``; at an integer ``s = i`` the pose is ``P_i``
        (up to rounding).
        """
        s_arr = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.n_segments)
        seg = np.minimum(np.floor(s_arr).astype(np.int64), self.n_segments - 1)
        t = s_arr - seg
        P0 = self.poses[seg]
        w = self.omega[seg] * t[:, None]
        out = np.zeros((len(s_arr), 4, 4))
        out[:, 3, 3] = 1.0
        out[:, :3, :3] = P0[:, :3, :3] @ so3_exp(w)
        if self.interpolation == "screw":
            # exp(t ξ̂) translates by V(t ω) (t v), in the segment's start frame
            d = (_left_jacobian(w) @ (t[:, None] * self.v[seg])[..., None])[..., 0]
            out[:, :3, 3] = P0[:, :3, 3] + (P0[:, :3, :3] @ d[..., None])[..., 0]
        else:
            p1 = self.poses[seg + 1, :3, 3]
            out[:, :3, 3] = (1.0 - t)[:, None] * P0[:, :3, 3] + t[:, None] * p1
        return out[0] if np.ndim(s) == 0 else out
