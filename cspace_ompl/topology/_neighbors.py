"""Nearest neighbours under the manifold metrics, for numpy users.

Three tools, all returning ``(distances, indices)`` sorted by distance:

* :func:`knn_brute_force` -- exact under any metric callable (the reference);
* :class:`TorusKDTree` -- exact and fast on Tⁿ, a periodic KD-tree
  (``scipy.spatial.cKDTree`` with ``boxsize = 2π w_i``), for the weighted L1
  and L2 torus metrics;
* :class:`ChordKDTree` -- a KD-tree on the embedding
  ``θ ↦ (cos θ₁, sin θ₁, ..., cos θₙ, sin θₙ)``.

Why the embedding needs care: per coordinate the chord ``c = 2 sin(d/2)`` is
monotone in the arc ``d`` and ``c ≤ d ≤ (π/2) c``. On S¹ the chord therefore
ranks neighbours exactly. On Tⁿ with n ≥ 2 the Euclidean norm of the chord
vector is *not* monotone in the L1 or L2 arc distance, so its ranking can
invert. :meth:`ChordKDTree.query` with ``exact=True`` repairs that: it takes the
k chord-nearest points, computes their true distances, and since
``||c||₂ ≤ ||d||₂ ≤ ||d||₁`` every point at true distance ≤ the k-th of those
lies in the chord ball of that radius; re-ranking that ball is exact.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._checks import check_array, check_bool
from ..errors import InputError
from ._circle import _weights, torus_distance, wrap
from ._common import TWO_PI, as_float_array

__all__ = ["ChordKDTree", "TorusKDTree", "chord_embedding", "knn_brute_force"]


def _check_k(k: int, m: int) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise InputError(f"k = {k!r} is not a positive integer", hint="ask for k >= 1 neighbours")
    return int(min(k, m))


def knn_brute_force(
    data, query, k: int, distance: Callable[[np.ndarray, np.ndarray], np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """Exact k nearest neighbours by computing every distance.

    Parameters
    ----------
    data : array_like, shape (M, d)
    query : array_like, shape (d,) or (Q, d)
    k : int
    distance : callable
        ``distance(query_row, data)`` broadcasting to shape (M,), e.g.
        ``lambda a, b: torus_distance(a, b, "l2")``.

    Returns
    -------
    distances, indices : ndarray, shape (k,) or (Q, k)
        Ties are broken by the lower index.
    """
    data = check_array(data, "data", ndim=2)
    q = check_array(query, "query", ndim=(1, 2))
    if q.shape[-1] != data.shape[1]:
        raise InputError(
            f"query has shape {q.shape} but data has {data.shape[1]} coordinates per point",
            hint=f"give queries of {data.shape[1]} coordinates",
        )
    if not callable(distance):
        raise InputError(f"distance {distance!r} is not callable", hint="pass a function (a, b)")
    single = q.ndim == 1
    q = np.atleast_2d(q)
    k = _check_k(k, len(data))
    dists = np.empty((len(q), k))
    idx = np.empty((len(q), k), dtype=np.intp)
    for r, row in enumerate(q):
        d = np.asarray(distance(row, data), dtype=float)
        order = np.argsort(d, kind="stable")[:k]
        idx[r], dists[r] = order, d[order]
    return (dists[0], idx[0]) if single else (dists, idx)


class TorusKDTree:
    """Exact k-NN on Tⁿ with a periodic KD-tree.

    Parameters
    ----------
    angles : array_like, shape (M, n)
        Any real angles (wrapped internally).
    norm : {"l1", "l2"}
        How per-joint arc distances combine (see :func:`torus_distance`).
    weights : array_like, shape (n,), optional
        Per-joint weights; joint i is scaled by ``w_i`` with period ``2π w_i``.
    """

    def __init__(self, angles, norm: str = "l1", weights=None) -> None:
        from scipy.spatial import cKDTree

        a = np.atleast_2d(check_array(angles, "angles", ndim=(1, 2)))
        if norm not in ("l1", "l2"):
            raise InputError(f"unknown torus norm {norm!r}", hint="use 'l1' or 'l2'")
        self.norm = norm
        self.weights = _weights(weights, a.shape[1])
        if np.any(self.weights <= 0):
            raise InputError("TorusKDTree weights must be > 0", hint="drop zero-weight joints")
        self._box = TWO_PI * self.weights
        self._tree = cKDTree(self._embed(a), boxsize=self._box)

    def _embed(self, a: np.ndarray) -> np.ndarray:
        x = (wrap(a) + np.pi) * self.weights
        # Guard the half-open box: rounding must never produce exactly the period.
        return np.where(x >= self._box, x - self._box, x)

    def query(self, q, k: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """The k nearest stored angles to ``q`` (shape (n,) or (Q, n))."""
        q = check_array(q, "query", ndim=(1, 2))
        if q.shape[-1] != self._tree.m:
            raise InputError(
                f"query has shape {q.shape}, expected (..., {self._tree.m})",
                hint=f"give {self._tree.m} angles per query",
            )
        k = _check_k(k, self._tree.n)
        d, i = self._tree.query(
            self._embed(q), k=[*range(1, k + 1)], p=1 if self.norm == "l1" else 2
        )
        return d, i


def chord_embedding(angles) -> np.ndarray:
    """``(cos θ₁, sin θ₁, ..., cos θₙ, sin θₙ)``, shape (..., 2n)."""
    a = as_float_array(angles, "angles")
    e = np.stack([np.cos(a), np.sin(a)], axis=-1)
    return e.reshape(*a.shape[:-1], 2 * a.shape[-1]) if a.ndim else e


class ChordKDTree:
    """A KD-tree on the (cos θ, sin θ) embedding of Tⁿ, with exact re-ranking.

    Parameters
    ----------
    angles : array_like, shape (M, n)
    norm : {"l1", "l2"}
        The true torus metric used for re-ranking.
    """

    def __init__(self, angles, norm: str = "l1") -> None:
        from scipy.spatial import cKDTree

        self.angles = wrap(np.atleast_2d(check_array(angles, "angles", ndim=(1, 2))))
        if norm not in ("l1", "l2"):
            raise InputError(f"unknown torus norm {norm!r}", hint="use 'l1' or 'l2'")
        self.norm = norm
        self._tree = cKDTree(chord_embedding(self.angles))

    def query(self, q, k: int = 1, exact: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """k nearest neighbours of one configuration ``q`` (shape (n,)).

        With ``exact=False`` the ranking is by chord norm and the returned
        distances are chord norms: exact on S¹, possibly inverted on Tⁿ.
        With ``exact=True`` (default) the distances are true torus distances and
        the answer equals :func:`knn_brute_force`'s (ties by lower index).
        """
        q = as_float_array(q, "query")
        if q.shape != self.angles.shape[1:]:
            raise InputError(
                f"query has shape {q.shape}, expected {self.angles.shape[1:]}",
                hint="query one configuration (n,)",
            )
        exact = check_bool(exact, "exact")
        k = _check_k(k, len(self.angles))
        e = chord_embedding(q)
        dc, ic = self._tree.query(e, k=[*range(1, k + 1)])
        if not exact:
            return dc, ic
        true = np.asarray(torus_distance(q, self.angles[ic], self.norm))
        radius = float(true.max()) * (1 + 1e-12) + 1e-12
        ball = np.asarray(self._tree.query_ball_point(e, r=radius), dtype=np.intp)
        ball.sort()
        d = np.atleast_1d(np.asarray(torus_distance(q, self.angles[ball], self.norm)))
        order = np.argsort(d, kind="stable")[:k]
        return d[order], ball[order]
