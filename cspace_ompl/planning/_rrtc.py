"""``CompiledRRTConnect``: this project's own RRTConnect, beside OMPL's in the registry.

Why: on the narrow-passage perf problems (a hand between the bars of a cage, on a
thin shelf) OMPL's RRTConnect grows a start tree of 6-8k nodes against a goal
tree of about 50 that cannot get out, and spends half of its time in GNAT's
nearest-neighbour distance calls (``benchmarks/bench_ompl_floor.py``). Two
things change here:

* **Balanced trees** (parameter ``balance``, the tree-size ratio; the idea of
  VAMP's RRTC): after an iteration grew tree A, the other tree grows next unless
  ``|n_A - n_B| / n_A >= balance``, i.e. unless A is still much the smaller. The
  trapped goal tree then gets as many extension attempts as the free start tree
  has nodes, instead of one in two. ``balance = 0`` alternates strictly, as
  OMPL's RRTConnect does.
* **Compiled nearest neighbours**: a brute-force scan of one contiguous array per
  tree (:mod:`._rrtc_kernels`), with an early exit per row.

Optional, both measured not to pay on the perf scenes (``benchmarks/bench_tail.py``),
so off by default: a **dynamic domain** (Yershova et al., ICRA 2005; parameter
``domain_radius``, 0 = off): a node whose extension failed gets a radius, and a
sample farther than its nearest node's radius is rejected before any check; and a
**goal bias** (``goal_bias``, 0 = off): with that probability the growing tree
steps towards a random node of the other tree instead of a uniform sample.

Everything else is the algorithm of OMPL's RRTConnect (Kuffner and LaValle
2000): a start tree and a goal tree, a uniform sample, one step of at most
``range`` from the nearest node of the growing tree, then repeated steps of the
other tree towards the new node until it reaches it (solved) or is trapped.
Start-tree edges are checked forwards (``check_motion(near, new)``), goal-tree
edges from the new state (``is_valid(new)``, then ``check_motion(new, near)``), as
OMPL's RRTConnect checks them, so every edge of the path is checked in the
direction the path runs. (One ``check_motion(near, new)`` for both was measured:
it costs more, because the edge kernel bounds every pair of a colliding end state
where the state check stops at the first hit.) The space's
own rules are used throughout: :meth:`Spec.sample` draws the samples,
:meth:`Spec.distance` and :meth:`Spec.interpolate` (compiled for circles and
intervals) measure and steer, and the checks are the query's -- a robot checker's
compiled ``is_valid`` and ``check_motion`` called directly, any other checker
through OMPL's discrete motion validator at the query's resolution. The result
goes through ``plan()``'s shortcutter and dense re-check as OMPL's paths do.

Determinism: the samples come from a numpy generator seeded with the query's
seed, the loop counts iterations, never time, so a seed gives one path in any
process and under any load (unless the time limit cuts it short).

Goal regions (pose goals, alternatives): the goal tree has several roots, the
region's goal samples, and more are added by the iteration schedule of
:mod:`._forest` (no backwards planning is needed: the goal tree takes any number
of roots). An unsolved query returns the start-tree path to the node nearest the
goal (an approximate solution, as OMPL's RRTConnect returns).
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from .._seeds import rng_from_seed
from ..errors import CspaceError, PlanningError
from ._blame import user_raised

__all__ = ["ALPHA", "SAMPLE_BATCH", "CompiledRRTConnect", "solve", "warm_up"]

#: Samples drawn from the generator at a time (the order of use does not depend on it).
SAMPLE_BATCH = 256
#: Dynamic domain: a radius shrinks by this factor after a failed extension and grows
#: by it after a successful one (never below the range).
ALPHA = 1e-4


_WARM = False


def warm_up() -> None:
    """Compile (or load from numba's cache) the kernels once per process: about 0.1 s
    from the cache, several seconds cold, which must not count against a time limit."""
    global _WARM
    if _WARM:
        return
    from . import _rrtc_kernels as K

    X = np.zeros((2, 2))
    w, kinds = np.ones(2), np.array([K.LINEAR, K.CIRCLE], dtype=np.int64)
    K.nearest(X, 2, X[0], w, kinds)
    K.steer(X[0], X[1], 0.5, kinds, np.empty(2))
    K.distance(X[0], X[1], w, kinds)
    K.extend(X, 2, X[1], w, kinds, 0.5, np.empty(2))
    _WARM = True


class CompiledRRTConnect:
    """The settings of one :func:`solve` (what the registry's factory returns).

    ``plan()`` sets them through the setters, as it does OMPL's: ``range`` (0:
    OMPL's rule, a fifth of the space's extent), ``balance`` (default 1.0),
    ``domain_radius`` and ``goal_bias`` (default 0, off).
    """

    #: The robot-derived default range (:mod:`._defaults`, 0.99 rad on the perf arm) is
    #: scaled by this: 0.6 rad solved all 15 cage and thin-shelf runs within 1 s of CPU
    #: where 0.99 rad missed one and 1.5 rad four (``benchmarks/bench_tail.py``, 5
    #: seeds), for the same median over the perf problems.
    range_scale = 0.6

    def __init__(self, si=None) -> None:
        self.range = 0.0
        self.balance = 1.0
        self.domain_radius = 0.0
        self.goal_bias = 0.0

    def setRange(self, value: float) -> None:
        self.range = float(value)

    def getRange(self) -> float:
        return self.range

    def setBalance(self, value: float) -> None:
        self.balance = float(value)

    def setDomainRadius(self, value: float) -> None:
        self.domain_radius = float(value)

    def setGoalBias(self, value: float) -> None:
        self.goal_bias = float(value)


class _Metric:
    """Nearest neighbours and steering in the planning metric: compiled for spaces of
    one-coordinate components, the spec's numpy reference for the others."""

    def __init__(self, spec, metric: str) -> None:
        self.spec, self.metric = spec, metric
        self.fast = all(c.n_coords == 1 for c in spec.components)
        if self.fast:
            from . import _rrtc_kernels as K

            self.K = K
            w = np.ones(spec.n_coords)
            for weight, sl in zip(spec.weights, spec.slices):
                w[sl] = float(weight)
            self.w = w
            circle = np.asarray(spec.wrapped_mask, dtype=bool)
            kind = K.CIRCLE if metric == "wrapped" else K.CIRCLE_NAIVE
            self.kinds = np.where(circle, kind, K.LINEAR).astype(np.int64)

    def nearest(self, X: np.ndarray, n: int, q: np.ndarray) -> tuple[int, float]:
        if self.fast:
            return self.K.nearest(X, n, q, self.w, self.kinds)
        d = np.atleast_1d(self.spec.distance(X[:n], q, self.metric))
        i = int(np.argmin(d))
        return i, float(d[i])

    def steer(self, a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
        if self.fast:
            return self.K.steer(a, b, t, self.kinds, np.empty_like(a))
        out = self.spec.interpolate(a, b, t, self.metric)
        return np.asarray(out, dtype=float).reshape(-1)

    def extend_function(self):
        """``extend(tree, target, step, out) -> (i, d)``: the nearest node ``i`` of the
        tree and its distance ``d`` to the target, and ``out`` = the state at most
        ``step`` from node ``i`` towards the target (one compiled call when fast)."""
        if self.fast:
            kernel, w, kinds = self.K.extend, self.w, self.kinds

            def extend(tree, target, step, out):
                return kernel(tree.X, tree.n, target, w, kinds, step, out)

            return extend

        def extend(tree, target, step, out):
            i, dist = self.nearest(tree.X, tree.n, target)
            out[:] = target if dist <= step else self.steer(tree.X[i], target, step / dist)
            return i, dist

        return extend


class _Tree:
    """Configurations (contiguous rows), parents and dynamic-domain radii."""

    def __init__(self, d: int, cap: int = 1024) -> None:
        self.X = np.empty((cap, d))
        self.parent = np.empty(cap, dtype=np.int64)
        self.radius = np.empty(cap)
        self.n = 0

    def add(self, x: np.ndarray, parent: int) -> int:
        if self.n == len(self.X):
            cap = 2 * len(self.X)
            self.X = np.concatenate([self.X, np.empty_like(self.X)])
            self.parent = np.resize(self.parent, cap)
            self.radius = np.resize(self.radius, cap)
        i = self.n
        self.X[i] = x
        self.parent[i] = parent
        self.radius[i] = math.inf
        self.n = i + 1
        return i

    def chain(self, i: int) -> list[np.ndarray]:
        """The configurations from node ``i`` to its root."""
        out = []
        while i >= 0:
            out.append(self.X[i].copy())
            i = int(self.parent[i])
        return out


def _user_error(exc: Exception) -> PlanningError:
    """The error for an exception of the user's checker (plan()'s wording)."""
    return PlanningError(
        f"the validity checker raised {type(exc).__name__}: {exc}",
        hint="fix the checker; it must return True or False",
    )


def _check_functions(q, checks, ospace, si):
    """``(state_ok(x), edge_ok(a, b))`` on configurations (``a`` valid), counted in
    ``checks``. An exception of one of the user's checks becomes a PlanningError;
    one of the library's own checker propagates as itself, a bug (:mod:`._blame`).

    A robot checker passed as itself (wrapped metric): its undecorated ``is_valid``
    and ``check_motion`` under its lock, as the direct OMPL callbacks call them (one
    Python frame per check). Any other whole-edge check: ``q.state_fn`` and
    ``q.edge_fn``. Without one: OMPL's discrete motion validator at the query's
    resolution, through ``si`` (its state checks are the query's state callback,
    which counts them and records its errors for ``checks.raise_errors``).
    """
    from .._threadsafe import unlocked_method

    if q.edge_fn is None:  # OMPL's discrete validator: the same states as OMPL's planners
        s1, s2 = ospace.space.allocState(), ospace.space.allocState()
        to_state = ospace.state_from_config
        callback = checks.state  # it records a checker's exception and answers False

        def state_ok(x) -> bool:
            ok = bool(si.isValid(to_state(x, s1)))
            if callback.error is not None:
                checks.raise_errors()  # at once, as OMPL's solve is terminated
            return ok

        def edge_ok(a, b) -> bool:
            ok = bool(si.checkMotion(to_state(a, s1), to_state(b, s2)))
            if callback.error is not None:
                checks.raise_errors()
            return ok

        state_ok.keep = edge_ok.keep = (s1, s2)  # the states live as long as the functions
        return state_ok, edge_ok
    checker, metric = q.checker, q.metric
    state_cb, edge_cb = checks.state, checks.edge
    users = (q.state_fn, q.check_motion)
    raw_state = raw_edge = None
    if metric == "wrapped" and checker is not None:
        raw_state = unlocked_method(checker, "is_valid", q.state_fn)
        raw_edge = unlocked_method(checker, "check_motion", q.check_motion)
    if raw_state is not None and raw_edge is not None:
        (valid, lock), (motion, _) = raw_state, raw_edge

        def state_ok(x) -> bool:
            state_cb.count += 1
            try:
                with lock:
                    return bool(valid(checker, x))
            except (CspaceError, KeyboardInterrupt, SystemExit):
                raise
            except Exception as exc:
                if not user_raised(exc, users):
                    raise  # the library's own checker failed: a bug, not the user's
                raise _user_error(exc) from exc

        def edge_ok(a, b) -> bool:
            edge_cb.count += 1
            try:
                with lock:
                    return bool(motion(checker, a, b, metric))
            except (CspaceError, KeyboardInterrupt, SystemExit):
                raise
            except Exception as exc:
                if not user_raised(exc, users):
                    raise  # the library's own checker failed: a bug, not the user's
                raise _user_error(exc) from exc

        return state_ok, edge_ok
    state_fn, edge_fn = q.state_fn, q.edge_fn

    def state_ok(x) -> bool:
        state_cb.count += 1
        try:
            return bool(state_fn(x))
        except (CspaceError, KeyboardInterrupt, SystemExit):
            raise
        except Exception as exc:
            if not user_raised(exc, users):
                raise  # the library's own checker failed: a bug, not the user's
            raise _user_error(exc) from exc

    def edge_ok(a, b) -> bool:
        edge_cb.count += 1
        try:
            return bool(edge_fn(a, b))
        except (CspaceError, KeyboardInterrupt, SystemExit):
            raise
        except Exception as exc:
            if not user_raised(exc, users):
                raise  # the library's own checker failed: a bug, not the user's
            raise _user_error(exc) from exc

    return state_ok, edge_ok


def _goal_roots(q) -> list[np.ndarray]:
    if q.prepared is not None:
        return [np.asarray(r, dtype=float) for r in q.prepared.pool]
    return [np.asarray(q.q_goal, dtype=float)]


def solve(q, ss, ospace, checks) -> tuple[str, bool, float]:
    """Plan query ``q`` (prepared by ``plan()``) until it is solved or the deadline:
    ``(status, exact, planning seconds)``; the path is left in ``q.own_path`` (the
    exact solution, or an approximate one, or None)."""
    from . import _forest, _stop

    planner = q.own_planner
    token = _stop.active()  # a portfolio's losing attempt is stopped (planning/_stop.py)
    spec, si = q.spec, ss.getSpaceInformation()
    geo = _Metric(spec, q.metric)
    extend = geo.extend_function()
    step = planner.range if planner.range > 0 else 0.2 * spec.max_extent(q.metric)
    balance, radius0, bias = planner.balance, planner.domain_radius, planner.goal_bias
    state_ok, edge_ok = _check_functions(q, checks, ospace, si)
    rng = rng_from_seed(q.seed)
    d = spec.n_coords
    start, goal = _Tree(d), _Tree(d)
    start.add(np.asarray(q.q_start, dtype=float), -1)
    for root in _goal_roots(q):
        goal.add(root, -1)
    schedule = None
    if q.prepared is not None:  # more goal roots after counted iterations (as _forest)
        schedule = [_forest.first_iterations(q.time), _forest.ROOTS_AFTER_FIRST]
    samples, used = spec.sample(rng, SAMPLE_BATCH), 0
    new = np.empty(d)  # the state a step reaches (copied into a tree when it is added)
    t0 = _time.perf_counter()
    deadline = q.deadline
    clock = _time.perf_counter
    grow_start = True  # OMPL's RRTConnect grows the start tree first
    grown, other = start, goal
    iterations = 0
    found = None
    while clock() < deadline:
        if token is not None and token.stopped:
            break
        if iterations and (not balance or abs(grown.n - other.n) / grown.n < balance):
            grow_start = not grow_start
        iterations += 1
        if schedule is not None and iterations > schedule[0]:
            schedule = _more_roots(q, goal, schedule, _forest)
        grown, other = (start, goal) if grow_start else (goal, start)
        if used == SAMPLE_BATCH:
            samples, used = spec.sample(rng, SAMPLE_BATCH), 0
        target = samples[used]
        used += 1
        if bias > 0.0 and rng.random() < bias:  # towards a node of the other tree
            target = other.X[int(rng.integers(other.n))]
        # -- extend the growing tree one step towards the sample
        i, dist = extend(grown, target, step, new)
        if radius0 > 0 and dist > grown.radius[i]:
            continue  # outside the nearest node's dynamic domain: no check
        if dist <= 0.0:
            continue
        near = grown.X[i]
        ok = edge_ok(near, new) if grow_start else state_ok(new) and edge_ok(new, near)
        if radius0 > 0:
            r = grown.radius[i]
            if not ok:
                grown.radius[i] = radius0 if r == math.inf else max(r * (1 - ALPHA), step)
            elif r != math.inf:
                grown.radius[i] = r * (1 + ALPHA)
        if not ok:
            continue
        k = grown.add(new, i)
        # -- connect: the other tree steps towards the new node until it is reached
        x = grown.X[k]
        while True:
            j, dist = extend(other, x, step, new)
            near = other.X[j]
            ok = state_ok(new) and edge_ok(new, near) if grow_start else edge_ok(near, new)
            if not ok:
                break
            m = other.add(new, j)
            if dist <= step:  # reached
                found = (k, m) if grow_start else (m, k)
                break
        if found is not None:
            break
    plan_time = _time.perf_counter() - t0
    checks.raise_errors()
    sizes = f"{iterations} iterations, trees of {start.n} and {goal.n} nodes"
    if found is not None:
        q.own_path = _solution(start, goal, *found)
        return f"Exact solution ({sizes})", True, plan_time
    q.own_path = _approximate(geo, start, goal)
    if q.own_path is None:
        return f"Timeout ({sizes})", False, plan_time
    return f"Approximate solution ({sizes})", False, plan_time


def _more_roots(q, goal: _Tree, schedule: list, forest) -> list | None:
    """Grow the goal samples to the schedule's target and root the new ones in the
    goal tree; the next step of the schedule (None once no root can be added)."""
    prepared = q.prepared
    target = min(schedule[1], forest.ROOTS_MAX)
    while len(prepared.pool) < target and prepared.can_add() and _time.perf_counter() < q.deadline:
        before = len(prepared.pool)
        prepared.grow(restarts=forest.ROOT_IK_RESTARTS, deadline=q.deadline)
        for root in prepared.pool[before:]:
            goal.add(np.asarray(root, dtype=float), -1)
    if len(prepared.pool) >= forest.ROOTS_MAX or not prepared.can_add():
        return None
    return [schedule[0] + forest.slice_iterations(q.time), schedule[1] + 1]


def _solution(start: _Tree, goal: _Tree, a: int, b: int) -> np.ndarray:
    """The path root → a in the start tree, then b → its root in the goal tree; ``a``
    and ``b`` hold the same configuration, which appears once."""
    head = start.chain(a)[::-1]
    tail = goal.chain(b)
    if start.parent[a] >= 0:
        head = head[:-1]
    else:
        tail = tail[1:]
    return np.asarray(head + tail)


def _approximate(geo: _Metric, start: _Tree, goal: _Tree) -> np.ndarray | None:
    """The start-tree path to the node nearest a goal root (None: the start alone)."""
    best, who = math.inf, 0
    for r in range(goal.n):
        if goal.parent[r] >= 0:
            continue
        i, dist = geo.nearest(start.X, start.n, goal.X[r])
        if dist < best:
            best, who = dist, i
    if who == 0:
        return None
    return np.asarray(start.chain(who)[::-1])
