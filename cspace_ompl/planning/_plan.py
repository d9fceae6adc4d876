"""``plan()``: one query, from numpy in to numpy out, through a real OMPL planner."""

from __future__ import annotations

import contextlib
import itertools
import math
import time as _time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from .._seeds import rng_from_seed
from ..errors import CspaceError, InputError, PlanningError
from ..spaces._spec import Spec, _check_metric
from . import _forest, _stop
from ._blame import check_takes, user_raised
from ._goal_samples import prepare_goal_for_plan
from ._goals import is_goal_object
from ._registry import get_planner
from ._result import PlanResult

__all__ = ["CUTOFF_LATE", "CUTOFF_SAFE", "DEFAULT_GOAL_TOLERANCE", "plan"]

#: Radius of the goal ball, in the planning metric, when none is given.
DEFAULT_GOAL_TOLERANCE = 1e-6

#: Smallest planning budget given to planners with a second thread (PRM): their
#: helper thread needs the main thread to pass through Python once to get the GIL.
MIN_THREADED_TIME = 0.02

#: Rounds of (reduce vertices, collapse close vertices, partial shortcut).
SIMPLIFY_ROUNDS = 5
#: How paths are shortened when a whole-edge check is given: ``"shortcut"``
#: (:func:`._shortcut.shortcut_path`, direct edge checks) or ``"ompl"`` (OMPL's
#: PathSimplifier primitives through the motion validator, as without one).
SIMPLIFIER = "shortcut"
#: Optional budget for shortening tied to the planning time: ``(factor, floor_s)``
#: stops it after ``max(floor_s, factor · plan time)`` (None: only the time limit).
#: Measured by ``benchmarks/bench_simplify.py --budget``; off by default.
SIMPLIFY_BUDGET: tuple[float, float] | None = None
#: A simplification round that shortens the path by less than this fraction ends them.
SIMPLIFY_MIN_GAIN = 1e-3


def _resolve_checker(space, is_valid, check_motion):
    """Find the spec, the state check and the edge check from plan()'s arguments."""
    if isinstance(space, Spec):
        spec = space
    elif isinstance(getattr(space, "spec", None), Spec):
        spec = space.spec
        if is_valid is None and callable(getattr(space, "is_valid", None)):
            is_valid = space
    else:
        raise PlanningError(
            f"cannot plan on {type(space).__name__}",
            hint="pass a Spec, or an object with a .spec (a robot checker, a problem)",
        )
    checker = is_valid
    if checker is None:
        state_fn: Callable[[np.ndarray], bool] = lambda q: True  # noqa: E731
    elif callable(getattr(checker, "is_valid", None)):
        state_fn = checker.is_valid
        if check_motion is None and callable(getattr(checker, "check_motion", None)):
            check_motion = checker.check_motion
    elif callable(checker):
        state_fn = checker
    else:
        raise PlanningError(
            f"is_valid must be callable, got {type(checker).__name__}",
            hint="pass a function q -> bool or an object with is_valid(q)",
        )
    if check_motion is not None and not callable(check_motion):
        raise PlanningError(
            f"check_motion must be callable, got {type(check_motion).__name__}",
            hint="pass a function (q1, q2) -> bool",
        )
    check_takes(state_fn, 1, "is_valid", "a function q -> bool")
    check_takes(check_motion, 2, "check_motion", "a function (q1, q2) -> bool")
    return spec, checker, state_fn, check_motion


def _edge_function(check_motion, metric: str):
    """Bind the planning metric to ``check_motion`` when it accepts ``metric=``."""
    if check_motion is None:
        return None
    from ._callbacks import _edge_function as bind

    return bind(check_motion, metric)


def _check_endpoint(spec: Spec, q, what: str, state_fn, checker) -> np.ndarray:
    try:
        qn = spec.check_config(q, what)
    except InputError as exc:
        raise exc.relocate(element=what, kind=PlanningError) from None
    try:
        ok = state_fn(qn)
    except CspaceError:
        raise
    except Exception as exc:
        if not user_raised(exc, (state_fn,)):
            raise  # the library's own checker failed: a bug, not the user's checker
        raise PlanningError(
            f"the validity checker raised {type(exc).__name__}: {exc} on the {what}",
            element=what,
            hint="fix the checker; it must return True or False",
        ) from exc
    if not ok:
        explain = getattr(checker, "explain", None)
        detail = explain(qn) if callable(explain) else None
        raise PlanningError(
            f"{what} configuration is invalid" + (f": {detail}" if detail else ""),
            element=what,
            hint=f"choose a collision-free {what} inside the bounds",
        )
    return qn


def _apply_params(planner, name: str, params: Mapping[str, Any]) -> None:
    """Set planner parameters through OMPL's setters: ``goal_bias`` → ``setGoalBias``.

    Values are validated first against :data:`~cspace_ompl.planning._params.PARAMETERS`.
    """
    from ._params import BOOL_PARAMETERS, PARAMETERS, check_params

    for key, value in check_params(name, params).items():
        if key not in PARAMETERS and key not in BOOL_PARAMETERS and hasattr(planner, _setter(key)):
            value = check_params(name, {key: value}, strict=True)[key]
        setter = _setter(key)
        fn = getattr(planner, setter, None)
        if fn is None:
            valid = sorted(
                "_".join(_split_camel(m[3:]))
                for m in dir(planner)
                if m.startswith("set")
                and m not in ("setName", "setProblemDefinition", "setup")
                and m != "set"
            )
            raise PlanningError(
                f"planner {name} has no parameter {key!r}", hint=f"use one of {', '.join(valid)}"
            )
        try:
            fn(value)
        except (TypeError, ValueError, RuntimeError, OverflowError) as exc:
            raise PlanningError(
                f"planner {name}: OMPL refused {value!r} for {key!r} ({exc})"
            ) from None


def _setter(key) -> str:
    """``goal_bias`` → ``setGoalBias``."""
    return "set" + "".join(part[:1].upper() + part[1:] for part in str(key).split("_"))


def _split_camel(s: str) -> list[str]:
    out, cur = [], ""
    for ch in s:
        if ch.isupper() and cur:
            out.append(cur.lower())
            cur = ch
        else:
            cur += ch
    if cur:
        out.append(cur.lower())
    return out


def _simplify(ps, path, deadline: float) -> None:
    """Deterministic, time-bounded shortening: fixed rounds of OMPL's primitives.

    OMPL's ``simplify`` adds B-spline smoothing and a check-and-repair pass that
    resamples states near invalid ones; the primitives used here only accept
    changes whose edges the motion validator approved, so the path stays valid.
    Every primitive is seeded from OMPL's RNG, so the result does not depend on
    wall time unless the deadline cuts it short. Rounds stop once one shortens
    the path by less than :data:`SIMPLIFY_MIN_GAIN` of its length.
    """
    length = path.length()
    for _ in range(SIMPLIFY_ROUNDS):
        changed = False
        for step in (ps.reduceVertices, ps.collapseCloseVertices, ps.partialShortcutPath):
            if _time.perf_counter() >= deadline or path.getStateCount() < 3:
                return
            changed |= bool(step(path))
        before, length = length, path.length()
        if not changed or before - length < SIMPLIFY_MIN_GAIN * before:
            return


def _shortcut(path, edge_fn, spec, metric, seed, deadline, users=()):
    """:func:`._shortcut.shortcut_path` with the plan's edge check; returns the new
    path and the number of edge checks it made. ``users``: the checks plan() was
    given, whose own exceptions are the user's (:func:`._blame.user_raised`)."""
    from ._shortcut import shortcut_path

    calls = 0

    def edge_ok(a, b) -> bool:
        nonlocal calls
        calls += 1
        try:
            return bool(edge_fn(a, b))
        except CspaceError:
            raise
        except Exception as exc:
            if not user_raised(exc, users):
                raise  # the library's own checker failed: a bug
            raise PlanningError(
                f"the validity checker raised {type(exc).__name__}: {exc}",
                hint="fix the checker; it must return True or False",
            ) from exc

    rng = rng_from_seed(seed)
    out = shortcut_path(path, edge_ok, spec, metric, rng, deadline, rounds=SIMPLIFY_ROUNDS)
    return spec.wrap(out), calls


def _verify(si, path) -> bool:
    """Every state and edge of an OMPL path passes the space's checkers."""
    states = path.getStates()
    if not all(si.isValid(st) for st in states):
        return False
    return all(si.checkMotion(a, b) for a, b in itertools.pairwise(states))


def _raise_callback_error(*callbacks, users=()) -> None:
    """Re-raise the first exception a callback caught inside OMPL.

    An exception of one of the user's checks ``users`` becomes a
    :class:`PlanningError` naming it; any other is the library's own and is
    raised as itself (:func:`._blame.user_raised`).

    The stored exception's traceback reaches this function's caller frame, which
    owns the OMPL objects, which own the callback: a cycle through C++ that the
    garbage collector cannot see. Clearing the attribute first breaks it.
    """
    for cb in callbacks:
        err = getattr(cb, "error", None)
        if err is None:
            continue
        cb.error = None
        if isinstance(err, (CspaceError, KeyboardInterrupt, SystemExit)):
            raise err
        if not user_raised(err, users):
            raise err
        raise PlanningError(
            f"the validity checker raised {type(err).__name__}: {err}",
            hint="fix the checker; it must return True or False",
        ) from err


# -- the time-cutoff policy ------------------------------------------------------------
#: A validity or edge check made after ``cutoff = deadline + CUTOFF_FACTOR·time +
#: CUTOFF_SLACK_S`` is answered "invalid" without being run, so a slow checker
#: cannot hold one planner iteration far past the limit. Planners whose answers
#: stay honest under such replies (they only stop searching: the
#: ``cutoff_safe`` registry flag) get the first pair; optimisers that may build on
#: an unearned "invalid" get the later second pair, the very end of the allowance.
#: The factors are fractions of the caller's time limit (5 % and 9 %) so the
#: overrun scales with it; the slacks (20 ms, 35 ms) cover one slow FCL check and
#: the OMPL termination poll on short limits. Measured by
#: ``tests/test_time_limits.py`` (total time stays within 1.1·time + 50 ms).
CUTOFF_SAFE = (0.05, 0.02)
CUTOFF_LATE = (0.09, 0.035)
#: An optimiser's path found while checks were being cut off is re-checked for
#: real, within ``max(t_begin + VERIFY_UNTIL[0]·time + VERIFY_UNTIL[1], now +
#: VERIFY_AT_LEAST[0]·time + VERIFY_AT_LEAST[1])``: some (AORRTC) overrun their own
#: termination condition, so the re-check gets a short budget of its own rather
#: than what is left, and the whole query still ends by about 1.1·time.
VERIFY_UNTIL = (1.1, 0.045)
VERIFY_AT_LEAST = (0.1, 0.05)


def cutoff_time(deadline: float, time: float, cutoff_safe: bool) -> float:
    """The instant after which checks are answered "invalid" unseen (see CUTOFF_SAFE)."""
    factor, slack = CUTOFF_SAFE if cutoff_safe else CUTOFF_LATE
    return deadline + factor * time + slack


class _Checks:
    """The two OMPL callbacks of one plan -- the state checker and the edge validator
    (None when OMPL's discrete validator checks edges) -- and their deadline."""

    def __init__(self, state, edge, users=()) -> None:
        self.state = state
        self.edge = edge
        self.both = (state,) if edge is None else (state, edge)
        self.users = users  # the checks plan() was given (see _raise_callback_error)

    def set_deadline(self, t: float) -> None:
        for cb in self.both:
            cb.deadline = t

    def on_error(self, fn) -> None:
        for cb in self.both:
            cb.on_error = fn

    @property
    def cut_off(self) -> bool:
        """Did a check arrive after the deadline (and get "invalid" unseen)?"""
        return any(cb.cutoff for cb in self.both)

    def clear_cut_off(self) -> None:
        for cb in self.both:
            cb.cutoff = False

    def raise_errors(self, *others) -> None:
        _raise_callback_error(*self.both, *others, users=self.users)

    def motion_checks(self, si) -> int:
        if self.edge is not None:
            return int(self.edge.count)
        return int(si.getMotionValidator().getCheckedMotionCount())


class _Query:
    """One prepared query: the resolved checker, the endpoints, the OMPL setup."""

    # set by _resolve (arguments, endpoints) and _setup (OMPL objects)
    spec: Spec
    checker: Any
    state_fn: Callable
    check_motion: Callable | None
    edge_fn: Callable | None
    info: Any
    metric: str
    seed: int | None
    time: float
    t_begin: float
    deadline: float
    q_start: np.ndarray
    q_goal: np.ndarray | None
    prepared: Any
    tol: float
    dense_approved: set  # (a, b) bytes of edges already passed at validate's density
    backwards: bool  # a goal region planned from its roots to the start (_forest.py)
    roots: list  # the goal roots handed to the planner as start states (backwards)
    verify_s: float  # seconds of _dense_verify
    own_planner: Any  # the settings of a planner of our own (registry ``solver``), or None
    own_path: np.ndarray | None  # its path (exact or approximate), or None


def plan(
    space,
    start=None,
    goal=None,
    is_valid=None,
    *,
    planner: str | None = None,
    time: float | None = None,
    seed: int | None = None,
    simplify: bool | None = None,
    goal_tolerance: float | None = None,
    metric: str | None = None,
    resolution: float | None = None,
    check_motion: Callable | None = None,
    params: Mapping[str, Any] | None = None,
    path_constraints=None,
    portfolio: int | None = None,
    deterministic: bool | None = None,
):
    """Plan one query with an OMPL planner.

    Parameters
    ----------
    space : Spec, object with ``.spec``, Scene or Query
        The configuration space. An object that also has ``is_valid(q)`` (and
        optionally ``check_motion(q1, q2, metric=...)`` and ``explain(q)``), such
        as a robot collision checker, is used as the checker when ``is_valid``
        is not given. A :class:`~cspace_ompl.scene.Query` plans that query with
        its scene's settings; keyword arguments given explicitly override them.
        A whole :class:`~cspace_ompl.scene.Scene` is refused (PlanningError):
        ``scene.plan_all()`` plans all its queries, ``scene.plan(name)`` one.
    start, goal : array_like, shape (d,)
        Configurations in the spec's column order. Angles may be any real
        value; they are wrapped. Bounded coordinates must be inside bounds.
        The goal may also be a :class:`~cspace_ompl.planning.PoseGoal`, a
        ``JointGoal``, a ``ConstraintGoal`` or a list of alternatives (any one
        satisfies); see :mod:`cspace_ompl.planning._goals`. The result's
        ``extra`` then holds ``goal_state`` and ``pose_error``.
    is_valid : callable or checker object, optional
        ``is_valid(q) -> bool``. Default: everything is valid.
    planner : str
        A registered planner name (see :func:`planner_names`); default RRTConnect.
    time : float
        Seconds for planning **plus** simplification (default 1).
    seed : int, optional
        Seeds OMPL's RNG before anything is created; deterministic planners
        then return the same path for the same seed.
    simplify : bool
        Shorten the path after planning (default True): deterministic rounds of
        vertex reduction and shortcutting, within the time left. With a
        whole-edge check they call it directly (:mod:`._shortcut`); otherwise
        OMPL's ``PathSimplifier`` primitives run through the motion validator.
    goal_tolerance : float, optional
        Radius of the goal ball in the planning metric (default 1e-6).
    metric : {"wrapped", "naive"}
        Plan in the true topology (default) or in its naive twin (angles as reals).
    resolution : float, optional
        When OMPL's discrete motion validator is used (no ``check_motion``):
        the longest edge piece between checked states, in the planning
        metric's distance. Default: OMPL's 1% of the space's extent.
    check_motion : callable, optional
        ``check_motion(q1, q2) -> bool`` for a whole edge, called once per edge
        by an ``ob.MotionValidator`` subclass.
    params : mapping, optional
        Planner parameters by OMPL setter name in snake case, e.g.
        ``{"range": 0.5, "goal_bias": 0.1}`` or ``{"max_nearest_neighbors": 10}``.
        A planner with a ``range`` gets one set from the robot when none is
        given and the checker has motion radii (see :mod:`._defaults`; about
        1 rad on a 7-DoF arm), instead of OMPL's fifth of the space's extent.
    path_constraints : PathConstraint, optional
        A link pose condition held along the whole path, planned with OMPL's
        ``ProjectedStateSpace`` (see :mod:`cspace_ompl.planning._constrained`).
    portfolio : int, optional
        Run N attempts of the query at once, in this process and N - 1 warm
        worker processes, sharing the time limit: attempt 0 is this call's own
        settings, the others differ by seed, range or planner (the documented
        list :data:`cspace_ompl.parallel.PORTFOLIO`). The first exact solution
        wins and the others are stopped; ``res.extra["portfolio"]`` says which
        attempt won and lists every attempt (a lost one: its worker died).
        Needs a :class:`~cspace_ompl.collision.RobotChecker` (it is rebuilt in
        the workers from the disk model cache); see :mod:`cspace_ompl.parallel`.
    deterministic : bool, optional
        With ``portfolio``: run every attempt to its own end (or the limit) and
        return the lowest-numbered one that solved, so the answer does not depend
        on which attempt was fastest (only an attempt that solves right at the
        limit can still go either way).

    Returns
    -------
    PlanResult

    Raises
    ------
    PlanningError
        Unknown planner or parameter; start or goal invalid, out of bounds or NaN;
        a bad time limit; a whole Scene (``scene.plan_all()`` plans it).
    """
    if hasattr(space, "queries") or hasattr(space, "scene"):  # a Scene or a Query
        given = dict(planner=planner, time=time, seed=seed, simplify=simplify,
                     goal_tolerance=goal_tolerance, metric=metric, params=params,
                     portfolio=portfolio, deterministic=deterministic)  # fmt: skip
        return _plan_scene(space, {k: v for k, v in given.items() if v is not None})
    if portfolio is not None or deterministic is not None:
        # parallel attempts live above collision (cspace_ompl/parallel); the facade
        # registers the runner (see cspace_ompl/_hooks.py)
        from .._hooks import hook

        return hook("portfolio")(space, start, goal, is_valid, planner=planner, time=time,
                                 seed=seed, simplify=simplify, goal_tolerance=goal_tolerance,
                                 metric=metric, resolution=resolution, check_motion=check_motion,
                                 params=params, path_constraints=path_constraints,
                                 portfolio=portfolio, deterministic=deterministic)  # fmt: skip
    # a robot checker's world is pinned for the whole query: an edit from another
    # thread (or a callback) is refused until it returns (see collision/_world.py)
    pin = getattr(is_valid if is_valid is not None else space, "pinned", None)
    with pin("plan()") if callable(pin) else contextlib.nullcontext() as version:
        res = _plan_query(
            space,
            start,
            goal,
            is_valid,
            planner=planner,
            time=time,
            seed=seed,
            simplify=simplify,
            goal_tolerance=goal_tolerance,
            metric=metric,
            resolution=resolution,
            check_motion=check_motion,
            params=params,
            path_constraints=path_constraints,
        )
        stamp = getattr(pin.__self__, "scene_version", None) if callable(pin) else None
    if version is not None and isinstance(res, PlanResult):
        res.extra["world_version"] = version  # the world it was planned against
        if stamp is not None:  # and the attached objects: trajectory() refuses others
            res.extra["scene_version"] = stamp
    return res


def _plan_query(space, start, goal, is_valid, *, planner, time, seed, simplify, goal_tolerance,
                metric, resolution, check_motion, params, path_constraints):  # fmt: skip
    """:func:`plan` of one query, its arguments as given."""
    planner = "RRTConnect" if planner is None else planner
    time = 1.0 if time is None else time
    if path_constraints is not None:  # constrained paths: planning/_constrained.py
        checker_obj = is_valid if is_valid is not None else space
        return _plan_constrained(
            checker_obj,
            start,
            goal,
            path_constraints,
            planner=planner,
            time=time,
            seed=seed,
            simplify=simplify,
        )
    simplify = True if simplify is None else simplify
    metric = "wrapped" if metric is None else metric
    if start is None or goal is None:
        raise PlanningError("plan() needs a start and a goal", hint="plan(space, start, goal, ...)")
    if is_goal_object(goal):  # IK kernels: compiled (or loaded) outside the time limit
        from ..ik._kernel import warm_up

        warm_up()
    _warm_planner(planner)
    q = _resolve(
        space,
        start,
        goal,
        is_valid,
        planner=planner,
        time=time,
        seed=seed,
        simplify=simplify,
        goal_tolerance=goal_tolerance,
        metric=metric,
        resolution=resolution,
        check_motion=check_motion,
        params=params,
    )
    if isinstance(q, PlanResult):  # the time ran out on the start or goal check
        return q
    ss, si, ospace, checks, goal_obj = _setup(q, resolution, params)
    status_str, exact, plan_time = _solve(q, ss, ospace, checks, goal_obj)
    exact, status_str = _verify_cutoff(q, ss, si, checks, exact, status_str)
    token = _stop.active()
    if token is not None and token.stopped:  # a portfolio's other attempt won
        exact, status_str = False, _stop.STOPPED_STATUS
    approximate = (not exact) and "Approximate" in status_str
    if q.backwards and approximate:  # its closest approach ends near the start
        approximate = False
        status_str += "; no approximate path (it would not begin at the start)"
    path = np.empty((0, q.spec.n_coords))
    if q.own_path is not None:  # our own planner's path (numpy already)
        path = q.own_path
    elif exact or approximate:
        path = ospace.configs_from_path(ss.getSolutionPath())
        if q.backwards:
            path = _forest.forward_path(q, path)
    if exact and q.prepared is not None and not q.prepared.satisfied(path[-1]):
        exact, approximate = False, True  # "solved" is our FK's verdict on the last state
        status_str += " (last state misses the goal under the numpy FK)"
    simplify_time = 0.0
    if exact and simplify and len(path) > 2 and _time.perf_counter() < q.deadline:
        path, simplify_time = _simplify_path(q, si, ospace, checks, path, plan_time)
    q.verify_s = 0.0
    if exact:  # nothing returned as solved may fail validate_path's dense re-check
        t_verify = _time.perf_counter()
        path, exact, approximate, status_str = _dense_verify(q, path, status_str)
        q.verify_s = _time.perf_counter() - t_verify
    return _result(
        q,
        si,
        checks,
        path,
        exact=exact,
        approximate=approximate,
        status_str=status_str,
        plan_time=plan_time,
        simplify_time=simplify_time,
    )


#: Seconds a repair sub-plan gets at least, even when the caller's time is spent
#: (one small detour on a mesh arm takes a few milliseconds).
REPAIR_MIN_TIME = 0.05


def _dense_verify(q: _Query, path, status_str: str):
    """Re-check every edge of a solved path at ``validate_path``'s density, and
    replan the edges that fail: ``(path, exact, approximate, status)``.

    The planner's edge check visits states 1 cm of robot motion apart (the
    checker's resolution); between two of them a finger can clip a board's corner
    that ``validate_path`` (0.005 rad and the resolution, whichever is denser)
    then finds. Such an edge is replaced by a sub-plan between its ends whose
    edges are all checked at the dense states (:meth:`RobotChecker.check_motion_dense`),
    within the time left (at least :data:`REPAIR_MIN_TIME`). If a repair fails,
    the result is not solved: the valid prefix up to the failing edge is returned
    as an approximate path. Applies when the checker has ``check_motion_dense``
    and is the query's own edge check (a robot checker); other checkers keep the
    planner's edges.
    """
    dense = getattr(q.checker, "check_motion_dense", None)
    if not callable(dense) or getattr(q.check_motion, "__self__", None) is not q.checker:
        return path, True, False, status_str
    metric = q.metric

    def edge_ok(a, b) -> bool:
        return bool(dense(a, b, metric))

    out = [path[0]]
    repaired = 0
    approved = q.dense_approved  # edges the shortener accepted with the same check
    for i in range(len(path) - 1):
        a, b = path[i], path[i + 1]
        if (a.tobytes(), b.tobytes()) in approved or edge_ok(a, b):
            out.append(b)
            continue
        sub = _repair_edge(q, a, b, edge_ok)
        if sub is None:
            msg = (f" (edge {i} fails the dense re-check and could not be replanned in "
                   "time; the valid part is returned)")  # fmt: skip
            return np.asarray(out), False, True, status_str + msg
        out.extend(sub[1:])
        repaired += 1
    if repaired:
        status_str += f" ({repaired} edge(s) replanned at the dense re-check's states)"
    return np.asarray(out), True, False, status_str


def _repair_edge(q: _Query, a, b, edge_ok):
    """A path from ``a`` to ``b`` whose edges pass ``edge_ok``, or None."""
    left = max(q.deadline - _time.perf_counter(), REPAIR_MIN_TIME)
    res = plan(q.spec, a, b, q.state_fn, planner="RRTConnect", time=left,
               seed=q.seed, metric=q.metric, check_motion=edge_ok)  # fmt: skip
    if not res.solved:
        return None
    return np.asarray(res.path)


def _warm_planner(name) -> None:
    """A planner of our own compiles (or loads) its kernels outside the time limit
    (an unknown name is left for _resolve to refuse, in its order of checks)."""
    try:
        info = get_planner(name)
    except PlanningError:
        return
    if info.warm_up is not None:
        info.warm_up()


def _plan_scene(space, overrides: dict):
    """A Query's plan with its scene's settings; a Scene is refused (it has queries)."""
    if hasattr(space, "queries"):
        names = ", ".join(repr(q.name) for q in space.queries)
        raise PlanningError(
            f"plan() plans one query, and a Scene holds {len(space.queries)} ({names})",
            element="space",
            hint="use scene.plan_all() for all of them, or scene.plan(name) for one",
        )
    return space.scene.plan(space.name, **overrides)


def _plan_constrained(checker, start, goal, constraint, *, planner, time, seed, simplify):
    from ..ik._kernel import warm_up
    from ._constrained import plan_constrained

    warm_up()  # compiled (or loaded) outside the time limit
    return plan_constrained(checker, start, goal, constraint, planner=planner, time=time,
                            seed=seed, simplify=simplify is not False)  # fmt: skip


def _resolve(space, start, goal, is_valid, *, planner, time, seed, simplify, goal_tolerance,
             metric, resolution, check_motion, params):  # fmt: skip
    """Check the arguments, find the checker, check the start and the goal.

    Returns a :class:`_Query`, or the unsolved result of a query whose time ran
    out while its start or goal was checked (they count against the deadline).
    """
    from ._params import check_arguments, check_seed, check_time

    q = _Query()
    q.dense_approved = set()
    q.t_begin = _time.perf_counter()
    q.time = check_time(time)
    q.seed = check_seed(seed)
    tol = check_arguments(planner, metric, simplify, goal_tolerance, resolution, params)
    q.tol = DEFAULT_GOAL_TOLERANCE if tol is None else tol
    _check_metric(metric)
    q.metric = metric
    q.info = get_planner(planner)
    q.spec, q.checker, q.state_fn, q.check_motion = _resolve_checker(space, is_valid, check_motion)
    q.edge_fn = _edge_function(q.check_motion, metric)
    # A checker slower than the limit ends the query here, unsolved, rather than
    # after planning on.
    q.q_start = _check_endpoint(q.spec, start, "start", q.state_fn, q.checker)
    if _time.perf_counter() - q.t_begin >= q.time:
        return _timed_out(q.spec, "start", q.info.name, metric, q.seed, q.t_begin)
    q.prepared, q.q_goal = None, None  # a pose goal or alternatives (planning/_goals.py)
    if is_goal_object(goal):
        q.prepared = prepare_goal_for_plan(
            goal,
            space,
            q.checker,
            q.spec,
            state_fn=q.state_fn,
            q_start=q.q_start,
            tol=q.tol,
            time=q.time,
            seed=q.seed,
            info=q.info,
        )
        if q.prepared is None:  # the time ran out while preparing the goal's samples
            return _timed_out(q.spec, "goal", q.info.name, metric, q.seed, q.t_begin)
    else:
        q.q_goal = _check_endpoint(q.spec, goal, "goal", q.state_fn, q.checker)
    if _time.perf_counter() - q.t_begin >= q.time:
        return _timed_out(q.spec, "goal", q.info.name, metric, q.seed, q.t_begin)
    q.deadline = q.t_begin + q.time
    return q


def _setup(q: _Query, resolution, params):
    """The OMPL space, callbacks, start, goal and planner: ``(ss, si, ospace, checks, goal)``."""
    from .._ompl import ob, og, seed_ompl
    from ..spaces._ompl_space import OmplSpace
    from ._callbacks import CoordinateProjection, PathLengthObjective, make_callbacks
    from ._defaults import default_params

    spec, info, metric = q.spec, q.info, q.metric
    if q.seed is not None:
        seed_ompl(q.seed)
    ospace = OmplSpace(spec, metric, uniform_only=info.uniform_only)
    if info.projection:
        ospace.space.registerDefaultProjection(CoordinateProjection(ospace))
    ss = og.SimpleSetup(ospace.space)
    si = ss.getSpaceInformation()
    cutoff = cutoff_time(q.deadline, q.time, info.cutoff_safe)
    checks = _Checks(
        *make_callbacks(si, ospace, q.checker, q.state_fn, q.check_motion, metric, cutoff),
        users=(q.state_fn, q.check_motion),
    )
    si.setStateValidityChecker(checks.state)
    if checks.edge is not None:
        si.setMotionValidator(checks.edge)
    elif resolution is not None:
        si.setStateValidityCheckingResolution(_resolution_fraction(spec, metric, resolution))
    q.backwards = _forest.applies(q)
    if q.backwards:  # goal roots as start states, the start as the goal
        goal_obj = _forest.setup(q, ss, si, ospace)
    elif q.prepared is not None:
        ss.getProblemDefinition().addStartState(ospace.state_from_config(q.q_start))
        goal_obj = q.prepared.ompl_goal(si, ospace, q.time)
    else:
        ss.getProblemDefinition().addStartState(ospace.state_from_config(q.q_start))
        goal_obj = ob.GoalState(si)
        goal_obj.setState(ospace.state_from_config(q.q_goal))
        goal_obj.setThreshold(q.tol)
    ss.setGoal(goal_obj)
    if info.informed:
        ss.setOptimizationObjective(PathLengthObjective(si))
    ompl_planner = info.factory(si)
    params = default_params(ompl_planner, q.checker, spec, metric, params)
    if params:
        _apply_params(ompl_planner, info.name, params)
    q.own_planner, q.own_path = None, None
    if info.solver is None:
        ss.setPlanner(ompl_planner)
    else:  # a planner of our own (planning/_rrtc.py): _solve runs it
        q.own_planner = ompl_planner
    return ss, si, ospace, checks, goal_obj


def _resolution_fraction(spec: Spec, metric: str, resolution: float) -> float:
    """OMPL's discrete-validator resolution, a fraction of the space's extent."""
    from ._params import MIN_RESOLUTION_FRACTION

    fraction = min(1.0, float(resolution) / spec.max_extent(metric))
    if fraction < MIN_RESOLUTION_FRACTION:
        raise PlanningError(
            f"resolution {resolution!r} is below {MIN_RESOLUTION_FRACTION:g} of the "
            "space's extent: one edge would cost over a million checks",
            hint="give a coarser resolution",
        )
    return fraction


def _solve(q: _Query, ss, ospace, checks: _Checks, goal_obj) -> tuple[str, bool, float]:
    """Run the planner until the deadline: ``(status, exact, planning seconds)``."""
    from .._ompl import ob

    # The termination condition must be pure C++: PRM evaluates it from a second
    # thread while the main thread holds the GIL inside solve(), so a Python
    # condition can deadlock. Errors and Ctrl-C inside a callback terminate it.
    remaining = max(q.deadline - _time.perf_counter(), 1e-6)
    if q.info.multithreaded:
        remaining = max(remaining, MIN_THREADED_TIME)
    # A checker that counts its own states (edge states included) reports those.
    q.counted = q.checker if isinstance(getattr(q.checker, "state_checks", None), int) else None
    q.states_before = q.counted.state_checks if q.counted is not None else 0

    def run(until: float, iterations: int | None = None) -> str:
        ptc = ob.timedPlannerTerminationCondition(max(until - _time.perf_counter(), 1e-6))
        if iterations is not None:  # a slice counted in iterations (planning/_forest.py)
            ptc = ob.plannerOrTerminationCondition(ptc, _forest.iteration_condition(iterations))
        checks.on_error(ptc.terminate)
        token = _stop.active()  # a portfolio attempt can be stopped (planning/_stop.py)
        try:
            with token.bound(ptc.terminate) if token else contextlib.nullcontext():
                status = ss.solve(ptc)
        except CspaceError:
            raise
        except (RuntimeError, ValueError, OverflowError, MemoryError) as exc:  # OMPL's C++
            raise PlanningError(f"OMPL planner {q.info.name} failed: {exc}") from None
        checks.raise_errors(goal_obj)
        return status.asString()

    if q.info.solver is not None:  # our own planner, on numpy configurations
        return q.info.solver(q, ss, ospace, checks)
    if q.backwards:  # slices, with more goal roots between them (planning/_forest.py)
        return _forest.solve(q, ss, ospace, run)
    t0 = _time.perf_counter()
    status = run(_time.perf_counter() + remaining)
    plan_time = _time.perf_counter() - t0
    return status, bool(ss.haveExactSolutionPath()), plan_time


def _verify_cutoff(q: _Query, ss, si, checks: _Checks, exact: bool, status_str: str):
    """``(exact, status)``: an optimiser's path found while checks were cut off is
    re-checked for real, within its own short budget (see VERIFY_UNTIL)."""
    if not (exact and checks.cut_off and not q.info.cutoff_safe):
        return exact, status_str
    now = _time.perf_counter()
    verify_by = max(
        q.t_begin + VERIFY_UNTIL[0] * q.time + VERIFY_UNTIL[1],
        now + VERIFY_AT_LEAST[0] * q.time + VERIFY_AT_LEAST[1],
    )
    checks.set_deadline(verify_by)
    checks.clear_cut_off()
    if not _verify(si, ss.getSolutionPath()) or checks.cut_off:
        return False, status_str + " (cut off at the time limit: path not verified)"
    return exact, status_str


def _simplify_path(q: _Query, si, ospace, checks: _Checks, path, plan_time: float):
    """Shorten an exact path within the time left: ``(path, seconds spent)``."""
    from .._ompl import og

    t1 = _time.perf_counter()
    deadline = q.deadline
    if SIMPLIFY_BUDGET is not None:
        factor, floor = SIMPLIFY_BUDGET
        deadline = min(deadline, t1 + max(floor, factor * plan_time))
    checks.set_deadline(deadline)
    if q.edge_fn is not None and SIMPLIFIER == "shortcut":
        # a checker that can re-check edges at validate_path's density approves
        # the shortcuts with it (they hug obstacle corners)
        dense = getattr(q.checker, "check_motion_dense", None)
        shortcut_fn = q.edge_fn
        if callable(dense) and getattr(q.check_motion, "__self__", None) is q.checker:
            metric, approved = q.metric, q.dense_approved

            def shortcut_fn(q1, q2) -> bool:
                ok = bool(dense(q1, q2, metric))
                if ok:  # _dense_verify need not check this edge again
                    approved.add((np.asarray(q1).tobytes(), np.asarray(q2).tobytes()))
                return ok

        users = (q.state_fn, q.check_motion, dense)
        path, extra = _shortcut(path, shortcut_fn, q.spec, q.metric, q.seed, deadline, users)
        checks.edge.count += extra
    else:
        opath = ospace.path_from_configs(si, path)
        _simplify(og.PathSimplifier(si), opath, deadline)
        path = ospace.configs_from_path(opath)
    checks.raise_errors()
    return path, _time.perf_counter() - t1


def _result(q: _Query, si, checks: _Checks, path, *, exact, approximate, status_str, plan_time,
            simplify_time) -> PlanResult:  # fmt: skip
    counted = q.counted
    validity_checks = (
        counted.state_checks - q.states_before if counted is not None else checks.state.count
    )
    length = q.spec.length(path, q.metric) if len(path) else math.inf
    extra = q.prepared.report(path[-1]) if q.prepared is not None and len(path) else {}
    return PlanResult(
        solved=exact,
        approximate=approximate,
        status=status_str,
        path=path,
        columns=q.spec.columns,
        length=length,
        plan_time_s=plan_time,
        simplify_time_s=simplify_time,
        total_time_s=_time.perf_counter() - q.t_begin,
        validity_checks=validity_checks,
        motion_checks=checks.motion_checks(si),
        planner=q.info.name,
        metric=q.metric,
        seed=q.seed,
        spec=q.spec,
        # checker: for res.trajectory(); dense_recheck_s: _dense_verify's seconds
        extra={**extra, "checker": q.checker, "dense_recheck_s": q.verify_s},
    )


def _timed_out(spec: Spec, what: str, planner: str, metric: str, seed, t_begin: float):
    """The unsolved result of a query whose time ran out while checking ``what``."""
    return PlanResult(
        solved=False,
        approximate=False,
        status=f"time limit reached while checking the {what}",
        path=np.empty((0, spec.n_coords)),
        columns=spec.columns,
        length=math.inf,
        plan_time_s=0.0,
        simplify_time_s=0.0,
        total_time_s=_time.perf_counter() - t_begin,
        validity_checks=1 if what == "start" else 2,
        motion_checks=0,
        planner=planner,
        metric=metric,
        seed=seed,
        spec=spec,
    )
