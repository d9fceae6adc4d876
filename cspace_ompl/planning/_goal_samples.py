"""Goals bound to a robot, and their samples before planning (``plan()``'s first step
for a goal object; see :mod:`._goals` for the goal types and the OMPL goal region).

:func:`prepare_goal` binds each alternative of a goal (joint goals in one batch:
20,000 of them in milliseconds, not seconds), then computes its goal samples:

* joint goals nearest the start first, each its configuration if valid, until
  :data:`~._goals.GOAL_SAMPLES_MAX` are found;
* pose goals by IK (:meth:`~._goals._Pose.samples`), counted in restarts: the only
  alternative searches until it has a sample, one among several gets
  :data:`ALTERNATIVE_RESTARTS`, and rounds of as many follow while none has one.

Binding and sampling count against the time limit: they check the deadline as they
go (every 256 alternatives at least), and ``plan()`` reports a query whose time ran
out there as "time limit reached while checking the goal". An error about all the
alternatives names :data:`LABELS_SHOWN` of them and counts the rest (it once was a
249 KB line).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from .._seeds import rng_from_seed
from ..errors import PlanningError
from ..ik._target import PoseTarget
from ._goals import (
    GOAL_SAMPLES_MAX,
    AnyGoal,
    ConstraintGoal,
    JointGoal,
    PreparedGoal,
    _Joint,
    _Pose,
    is_goal_object,
)

__all__ = ["prepare_goal", "prepare_goal_for_plan", "summarise"]

#: Share of the time limit after which no more alternatives get goal samples before
#: planning, once one has one (a cut that only thousands of alternatives reach).
GOAL_SAMPLE_SHARE = 0.25
#: Share of the time limit IK may take before planning when no goal sample was found
#: (then the query raises a PlanningError).
GOAL_SAMPLE_MAX_SHARE = 0.9
#: Goal samples handed to the planner at the start; the other candidates come later.
GOAL_SAMPLES = 1
#: IK restarts per pose alternative in the first pass before planning when there are
#: several (a single pose goal searches until it has a sample or the time is spent);
#: a second pass in rounds of as many restarts follows while no alternative has one.
ALTERNATIVE_RESTARTS = 50
#: Alternatives named in an error about all of them (then "and N more").
LABELS_SHOWN = 5


def _flatten(goal) -> list:
    if isinstance(goal, AnyGoal):
        return [g for x in goal.goals for g in _flatten(x)]
    if isinstance(goal, (list, tuple)) and is_goal_object(goal):
        return [g for x in goal for g in _flatten(x)]
    return [goal]


def summarise(first: Sequence[str], total: int) -> str:
    """``"goal[0], goal[1], goal[2] and 19997 more"``: the ``first`` names of ``total``,
    for one line."""
    if total <= len(first):
        return ", ".join(first)
    return f"{', '.join(first)} and {total - len(first)} more"


class _OutOfTime(Exception):
    """The time limit passed while the goal was being prepared (plan() reports it)."""


def _timed(items, deadline: float, every: int = 256):
    """``items``, checking every ``every`` of them that ``deadline`` has not passed."""
    for i, x in enumerate(items):
        if i % every == 0 and time.perf_counter() >= deadline:
            raise _OutOfTime
        yield x


def _label(i: int, single: bool) -> str:
    return "goal" if single else f"goal[{i}]"


def _bind_joints(spec, items: list, single: bool, tolerance: float, deadline: float) -> dict:
    """``{index: _Joint}`` for the plain joint alternatives ``[(index, goal), ...]``,
    checked and normalised in one batch (one configuration at a time costs 0.2 ms:
    4 s for 20,000); a configuration the batch refuses is checked alone, which
    raises the error naming it."""
    rows, tols = [], []
    for _, g in _timed(items, deadline):
        if isinstance(g, JointGoal):
            rows.append(g.q)
            tols.append(tolerance if g.tolerance is None else float(g.tolerance))
        else:
            rows.append(g)
            tols.append(tolerance)
    try:
        arr = np.asarray(rows, dtype=float)
    except (TypeError, ValueError):
        arr = None  # ragged or not numbers: one at a time names the culprit
    if arr is None or arr.ndim != 2 or arr.shape[1] != spec.n_coords:
        return {k: _Joint(spec, r, t, _label(k, single))
                for (k, _), r, t in _timed(zip(items, rows, tols), deadline, 64)}  # fmt: skip
    with np.errstate(invalid="ignore", over="ignore"):
        ok = np.isfinite(arr).all(axis=1) & np.asarray(spec.in_bounds(arr), dtype=bool)
        for comp, sl in zip(spec.components, spec.slices):
            qs = comp.quaternion_slice
            if qs is not None:
                ok &= np.any(arr[:, sl][:, qs] != 0.0, axis=1)
    for i in np.nonzero(~ok)[0]:  # raises, naming the alternative
        k = items[int(i)][0]
        _Joint(spec, arr[i], tols[i], _label(k, single))
    wrapped = spec.wrap(arr) if len(arr) else arr
    return {k: _Joint(spec, wrapped[i], tols[i], None, checked=True)
            for i, (k, _) in enumerate(_timed(items, deadline))}  # fmt: skip


def _bind(goal, robot, spec, tolerance: float, deadline: float):
    """``(alternatives, single)`` of a goal bound to the robot (``single``: one goal,
    not a list, so it is named "goal" rather than "goal[0]"). Raises _OutOfTime when
    ``deadline`` passes while binding them."""
    flat = _flatten(goal)
    single = len(flat) == 1 and not isinstance(goal, (list, tuple, AnyGoal))
    joints = [(i, g) for i, g in enumerate(_timed(flat, deadline))
              if isinstance(g, (JointGoal, list, tuple, np.ndarray))]  # fmt: skip
    bound = _bind_joints(spec, joints, single, tolerance, deadline) if joints else {}
    for i, g in enumerate(_timed(flat, deadline, 1)):
        if i in bound:
            continue
        what = _label(i, single)
        if isinstance(g, (PoseTarget, ConstraintGoal)):
            if robot is None:
                raise PlanningError(
                    "a pose goal needs a robot",
                    element=what,
                    hint="plan with a RobotChecker (or a scene with a robot)",
                )
            bound[i] = _Pose(robot, g, what)
        else:
            raise PlanningError(
                f"cannot use {type(g).__name__} as a goal",
                element=what,
                hint="give a configuration, PoseGoal, JointGoal, ConstraintGoal or a list",
            )
    if not flat:
        raise PlanningError("the list of alternative goals is empty", hint="give at least one")
    return [bound[i] for i in range(len(flat))], single


def _first_samples(alts, spec, is_valid, rng, seed, soft: float, hard: float):
    """``(pool, owners, complete)``: goal samples of the alternatives before planning.

    Joint goals first, nearest the start first (one distance call for all), each its
    configuration if valid, until :data:`GOAL_SAMPLES_MAX` are found: a goal of
    20,000 alternatives checks the few it needs, not all. Then each pose goal gets IK
    (:meth:`_Pose.samples`: the only alternative, until it has a sample; among
    several, :data:`ALTERNATIVE_RESTARTS` restarts). Once one sample exists, the pose
    goals stop at ``soft``; with none, they get more rounds of restarts until
    ``hard``. ``complete`` is False when ``hard`` passed before every alternative
    was tried (and none had a sample).
    """
    joints = [k for k, a in enumerate(alts) if isinstance(a, _Joint)]
    poses = [k for k, a in enumerate(alts) if isinstance(a, _Pose)]
    pool, owners = [], []
    if joints:
        d = np.atleast_1d(spec.distance(np.array([alts[k].q for k in joints]), seed))
        for i in np.argsort(d, kind="stable"):
            if len(pool) >= GOAL_SAMPLES_MAX:
                break
            if time.perf_counter() >= hard:
                return pool, owners, bool(pool)
            k = joints[int(i)]
            if is_valid(alts[k].q):
                pool.append(np.asarray(alts[k].q, dtype=float))
                owners.append(k)
    restarts = None if len(alts) == 1 else ALTERNATIVE_RESTARTS
    for k in poses:
        now = time.perf_counter()
        if now >= hard or (pool and now >= soft):
            return pool, owners, bool(pool)
        for q in alts[k].samples(is_valid, rng, seed, restarts, hard):
            pool.append(np.asarray(q, dtype=float))
            owners.append(k)
    while not pool and restarts is not None and poses and time.perf_counter() < hard:
        for k in poses:  # none yet: IK may use most of the time limit, in rounds
            for q in alts[k].samples(is_valid, rng, seed, restarts, hard):
                pool.append(np.asarray(q, dtype=float))
                owners.append(k)
            if pool or time.perf_counter() >= hard:
                break
    return pool, owners, True


def prepare_goal(
    goal, robot, spec, is_valid, *, tolerance, budget, rng, seed, max_samples=None,
    budget_max=None, allow_timeout=False,
) -> PreparedGoal | None:  # fmt: skip
    """Bind a goal object to the robot and compute its collision-free goal samples.

    Parameters
    ----------
    robot : object
        What IK solves for: a RobotChecker (or a JointGroup/RobotModel); None for a
        bare spec, which refuses pose goals.
    is_valid : callable
        The planner's state validity function (filters the samples).
    tolerance : float
        Default radius of joint goals.
    budget : float
        Seconds after which no more alternatives get samples, once one has one (the
        samples themselves are counted in IK restarts, see :func:`_first_samples`).
    budget_max : float, optional
        Seconds the preparation may take in all (binding the alternatives included):
        IK goes on until then when no goal sample was found.
    seed : ndarray
        The start: IK solutions nearest it come first.
    max_samples : int, optional
        Keep only this many goal samples (those nearest the start).
    allow_timeout : bool
        Return None when ``budget_max`` passes before every alternative was bound
        and tried without a sample (``plan()`` then returns "time limit reached");
        otherwise that raises a PlanningError.

    Raises
    ------
    PlanningError
        A pose goal without a robot, a bad alternative, or no valid goal sample.
    """
    t0 = time.perf_counter()
    hard = t0 + (budget_max or budget)
    try:
        alts, single = _bind(goal, robot, spec, tolerance, hard)
        pool, owners, complete = _first_samples(alts, spec, is_valid, rng, seed, t0 + budget, hard)
    except _OutOfTime:
        complete = False
    if not complete:
        if allow_timeout:
            return None
        raise PlanningError(
            "time limit reached while preparing the goal alternatives",
            hint="give more time or fewer alternatives",
        )
    if not pool:
        labels = [_label(i, single) for i in range(min(len(alts), LABELS_SHOWN))]
        raise PlanningError(
            "no valid goal configuration: "
            + ("the pose has no collision-free IK solution within the limits"
               if any(isinstance(a, _Pose) for a in alts) else "every goal is invalid"),
            element=summarise(labels, len(alts)),
            hint="move the goal pose, widen its tolerances or give more time",
        )  # fmt: skip
    dist = np.atleast_1d(spec.distance(np.array(pool), seed))
    order = sorted(range(len(pool)), key=lambda i: float(dist[i]))
    first = order[: GOAL_SAMPLES if max_samples is None else min(max_samples, GOAL_SAMPLES)]
    prepared = PreparedGoal(
        alts, [pool[i] for i in first], [owners[i] for i in first], spec, is_valid, rng,
        grow=max_samples is None,
    )  # fmt: skip
    prepared.reserve = [(pool[i], owners[i]) for i in order[len(first) :]]
    return prepared


def prepare_goal_for_plan(goal, space, checker, spec, *, state_fn, q_start, tol, time, seed, info):
    """``plan()``'s hook: find the robot, refuse unsupported pairings, prepare the goal
    (None when the time limit ran out while preparing it)."""
    robot = None
    for obj in (checker, space):
        if obj is not None and hasattr(obj, "group") and hasattr(obj, "is_valid"):
            robot = obj
            break
    rng = rng_from_seed(seed)
    # OMPL's PRM (and PRM*) hang in this wheel on goals of two or more states, even a
    # plain ob.GoalStates, and were checked to solve with one: they get the one goal
    # sample nearest the start (tests/test_pose_goals.py runs every pairing).
    max_samples = 1 if info.multithreaded else None
    return prepare_goal(
        goal, robot, spec, state_fn, tolerance=tol, budget=GOAL_SAMPLE_SHARE * time,
        rng=rng, seed=q_start, max_samples=max_samples, budget_max=GOAL_SAMPLE_MAX_SHARE * time,
        allow_timeout=True,
    )  # fmt: skip
