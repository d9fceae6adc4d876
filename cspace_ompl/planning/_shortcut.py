"""Path shortening on numpy paths with a whole-edge check: REDUCE, then SHORTCUT.

:func:`shortcut_path` replaces OMPL's ``PathSimplifier`` rounds when ``plan()``
has a whole-edge check (a robot checker's ``check_motion``): it calls that check
directly, with no OMPL state conversion or Python/C++ crossing per edge, and
spends its checks where they pay:

1. **REDUCE** (greedy, as VAMP's simplifier): from each kept vertex ``i``, try
   the farthest vertex first and halve the jump on a failure, so that
   ``O(n log n)`` edge checks drop every vertex a straight edge can skip.
2. **SHORTCUT** (partial shortcuts, as OMPL's ``partialShortcutPath``): two
   random points ``a``, ``b`` on the path, no more than a third of its length
   apart; if the edge ``a → b`` is free and shorter than the path between them,
   it replaces that stretch. The pieces ``p_k → a`` and ``b → p_m`` kept of the
   two cut edges are checked too: a discrete check of an edge (states 1 cm apart)
   does not vouch for a piece of it, whose own states lie elsewhere, so every
   edge of the result was approved by the check itself.
3. REDUCE again, and rounds of 2-3 until one shortens the path by less than
   ``min_gain`` of its length, or the deadline passes.

Each edge's verdict is remembered (REDUCE after a round asks about most of the
same edges again), and shortcuts that would save less than :data:`MIN_CUT` of
the path are not tried.

Every change is accepted only on a "free" answer from the edge check, so the
result is as valid as the input. Randomness comes from ``rng``: the same seed
gives the same path unless the deadline cuts the work short.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable

import numpy as np

__all__ = ["MEMO", "MIN_CUT", "shortcut_path"]

#: Shortcuts that would save less than this fraction of the path's length are not
#: checked. An accepted shortcut costs three full edge checks (the shortcut and the
#: two kept pieces, 95% of the state evaluations are on edges found free), so small
#: gains are the expensive ones: on the perf scenes' 33 solved paths (3 seeds) this
#: cuts the evaluations by a third for a 0.5% longer mean path
#: (``benchmarks/bench_shortcut_variants.py``).
MIN_CUT = 5e-3
#: Remember edge verdicts within one shortening (see ``memo``).
MEMO = True


class _Geometry:
    """The metric's edge lengths and interpolation on a path.

    For the common joint spaces (circles and intervals only, wrapped metric) in
    plain numpy per column: ``Δ = b − a`` with angle differences taken the short
    way, ``d = Σ w_i |Δ_i|``, ``a + tΔ``; otherwise through the spec.
    """

    def __init__(self, spec, metric: str) -> None:
        self.spec, self.metric = spec, metric
        # one-coordinate factors (S¹, I): per-column |Δ| and linear steps are the metric
        self.fast = metric == "wrapped" and all(c.n_coords == 1 for c in spec.components)
        if self.fast:
            self.w = np.ones(spec.n_coords)
            for weight, sl in zip(spec.weights, spec.slices):
                self.w[sl] = float(weight)
            self.angles = np.asarray(spec.wrapped_mask, dtype=bool)

    def _delta(self, a, b):
        d = b - a
        m = self.angles
        d[..., m] = (d[..., m] + np.pi) % (2 * np.pi) - np.pi
        return d

    def lengths(self, P: np.ndarray) -> np.ndarray:
        """Lengths (N-1,) of the path's edges."""
        if len(P) < 2:
            return np.zeros(0)
        if self.fast:
            return np.abs(self._delta(P[:-1], P[1:])) @ self.w
        if self.metric == "wrapped":
            return np.atleast_1d(np.asarray(self.spec.distance(P[:-1], P[1:]), dtype=float))
        return np.array([self.spec.length(P[i : i + 2], self.metric) for i in range(len(P) - 1)])

    def distance(self, a: np.ndarray, b: np.ndarray) -> float:
        """The metric's distance between two configurations (d,)."""
        if self.fast:
            return float(np.abs(self._delta(a, b)) @ self.w)
        return float(self.lengths(np.stack([a, b]))[0])

    def at(self, a, b, t: float) -> np.ndarray:
        """The point at fraction ``t`` of the edge a → b."""
        if self.fast:
            q = a + t * self._delta(a, b)
            m = self.angles
            q[m] = (q[m] + np.pi) % (2 * np.pi) - np.pi
            return q
        return np.asarray(self.spec.interpolate(a, b, t, self.metric), dtype=float).reshape(-1)


def _memoized(edge_ok):
    """``edge_ok`` with its verdicts remembered by the endpoints' bytes."""
    seen: dict[bytes, bool] = {}

    def check(a, b) -> bool:
        key = a.tobytes() + b.tobytes()
        got = seen.get(key)
        if got is None:
            got = seen[key] = bool(edge_ok(a, b))
        return got

    return check


def _prefiltered(edge_ok, prefilter):
    """``edge_ok`` asked only about edges that ``prefilter`` finds free."""

    def check(a, b) -> bool:
        return bool(prefilter(a, b)) and bool(edge_ok(a, b))

    return check


def _over_fn(deadline: float, stop):
    """``over() -> bool``: has the deadline passed, or has ``stop()`` said so?"""
    clock = _time.perf_counter
    if stop is None:
        return lambda: clock() >= deadline
    return lambda: clock() >= deadline or bool(stop())


def _reduce(P: np.ndarray, edge_ok, over) -> np.ndarray:
    """Greedy vertex reduction: from each kept vertex, the farthest reachable one
    (trying the last vertex first, halving the jump after each failure)."""
    n = len(P)
    keep = [0]
    i = 0
    while i < n - 1:
        j = n - 1
        while j > i + 1:
            if over():
                return np.concatenate([P[keep], P[i + 1 :]])
            if edge_ok(P[i], P[j]):
                break
            j = i + 1 + (j - i - 1) // 2
        keep.append(j)
        i = j
    return P[keep]


def _point_at(geo: _Geometry, P: np.ndarray, cum: np.ndarray, s: float):
    """The point at arc length ``s`` and the index of the edge it lies on."""
    k = int(np.searchsorted(cum, s, side="right")) - 1
    k = min(max(k, 0), len(P) - 2)
    seg = cum[k + 1] - cum[k]
    t = 0.0 if seg <= 0 else min(max((s - cum[k]) / seg, 0.0), 1.0)
    return geo.at(P[k], P[k + 1], t), k


def _shortcuts(P, edge_ok, geo, rng, *, over, tries, range_ratio=0.33, min_cut=0.0):
    """Partial shortcuts between random points of the path (see the module docstring)."""
    cum = None
    for _ in range(tries):
        if len(P) < 3 or over():
            break
        if cum is None:
            cum = np.concatenate([[0.0], np.cumsum(geo.lengths(P))])
        total = cum[-1]
        if total <= 0:
            break
        s1 = rng.uniform(0.0, total)
        s2 = s1 + rng.uniform(-1.0, 1.0) * range_ratio * total
        s2 = min(max(s2, 0.0), total)
        s1, s2 = min(s1, s2), max(s1, s2)
        a, ka = _point_at(geo, P, cum, s1)
        b, kb = _point_at(geo, P, cum, s2)
        if kb - ka < 1:
            continue  # the same edge: nothing to gain
        direct = geo.distance(a, b)
        if direct >= (s2 - s1) * (1 - 1e-9) or (s2 - s1) - direct < min_cut * total:
            continue
        if not edge_ok(a, b):
            continue
        # the kept pieces of the two cut edges are new edges too: a discrete check of
        # an edge does not check its pieces at their own states. The deadline is asked
        # before each one, so a slow edge check overruns it by one call at most.
        if over():
            break
        if not edge_ok(P[ka], a):
            continue
        if over():
            break
        if not edge_ok(b, P[kb + 1]):
            continue
        P = np.concatenate([P[: ka + 1], a[None], b[None], P[kb + 1 :]])
        cum = None
    return P


def shortcut_path(
    path: np.ndarray,
    edge_ok: Callable[[np.ndarray, np.ndarray], bool],
    spec,
    metric: str,
    rng: np.random.Generator,
    deadline: float,
    *,
    rounds: int = 5,
    tries: int | None = None,
    min_gain: float = 1e-3,
    memo: bool | None = None,
    prefilter: Callable[[np.ndarray, np.ndarray], bool] | None = None,
    min_cut: float | None = None,
    stop: Callable[[], bool] | None = None,
) -> np.ndarray:
    """Shorten a valid path (N, d) with whole-edge checks; returns the new path.

    Parameters
    ----------
    path : ndarray, shape (N, d)
        Waypoints whose edges ``edge_ok`` approves.
    edge_ok : callable
        ``edge_ok(q1, q2) -> bool``: is the edge free (``q1`` assumed valid)?
    spec : Spec
        For the metric's distance and interpolation.
    metric : {"wrapped", "naive"}
    rng : numpy.random.Generator
    deadline : float
        ``time.perf_counter()`` value at which shortening stops.
    rounds : int
        Most rounds of SHORTCUT + REDUCE after the first REDUCE.
    tries : int, optional
        Shortcut attempts per round (default ``max(6, N)``).
    min_gain : float
        A round that shortens the path by less than this fraction ends them.
    memo : bool, optional
        Default :data:`MEMO`. Remember each edge's verdict (by its endpoints' bytes): REDUCE after a
        round asks again about most of the edges it asked about before. The
        result is the same path with fewer checks.
    prefilter : callable, optional
        A cheaper ``prefilter(q1, q2) -> bool`` (the planner's own edge check) asked
        first: its "hit" is a real collision state, so the edge is refused without
        the dense check; its "free" still needs ``edge_ok``. Same verdicts.
    min_cut : float, optional
        Default :data:`MIN_CUT`. Skip shortcuts that would save less than this
        fraction of the path's length.
    stop : callable, optional
        ``stop() -> bool``, asked with the deadline: a work budget, e.g. state
        evaluations tied to the planner's (``benchmarks/bench_shortcut_variants.py``).

    Returns
    -------
    ndarray, shape (M, d), M <= N + 2 rounds · tries
        Same first and last waypoint; length in the metric never larger.
    """
    P = np.array(path, dtype=float)
    if len(P) < 3:
        return P
    geo = _Geometry(spec, metric)
    memo = MEMO if memo is None else memo
    min_cut = MIN_CUT if min_cut is None else min_cut
    if memo:
        edge_ok = _memoized(edge_ok)
    if prefilter is not None:
        edge_ok = _prefiltered(edge_ok, prefilter)
    over = _over_fn(deadline, stop)
    P = _reduce(P, edge_ok, over)
    length = float(np.sum(geo.lengths(P)))
    for _ in range(rounds):
        if len(P) < 3 or over():
            break
        n_tries = tries if tries is not None else max(6, len(P))
        P = _shortcuts(P, edge_ok, geo, rng, over=over, tries=n_tries, min_cut=min_cut)
        P = _reduce(P, edge_ok, over)
        before, length = length, float(np.sum(geo.lengths(P)))
        if before - length < min_gain * before:
            break
    return P
