"""Goal regions with RRTConnect, planned backwards: from several goal roots to the start.

RRTConnect grows one tree from the start and one from the goal. With a goal
*region* (a pose goal, MoveIt goal constraints, alternatives) it takes a new goal
root only when its goal tree has grown to twice the roots it has
(``sampledGoalsCount < goalTree.size / 2``). Where the goal sits in a narrow
passage -- a hand between the bars of a cage or on a thin shelf -- the goal tree
stays at a handful of nodes, so the region's other IK solutions are never used:
the planner keeps pushing one trapped root for the whole time limit.

Start states, in contrast, are all taken as roots of the start tree, and more may
be added between two ``solve()`` calls, which resume the same trees. So for
planners flagged ``reversible`` (RRTConnect: its two trees are alike, the metric
and the edge checks are symmetric) ``plan()`` swaps the roles:

* the OMPL *start states* are the goal samples (collision-free IK solutions);
* the OMPL *goal* is the real start, a plain C++ ``ob.GoalState`` (no Python call
  on every extension, as a Python goal region needs);
* the planner runs :func:`first_iterations` iterations with the first root (an
  easy query is solved there, with no extra IK); if it has not solved, more IK roots
  are added (:data:`ROOTS_AFTER_FIRST` in all, then one more per
  :func:`slice_iterations`, up to :data:`ROOTS_MAX`) and the planner resumes with
  its trees intact. The schedule counts planner iterations (evaluations of the
  termination condition, one per RRTConnect extension), never wall time, and each
  extra root gets :data:`ROOT_IK_RESTARTS` IK restarts: so a seed gives one path, in
  any process and under any load, unless the time limit itself cuts the query short;
* the solution is reversed, so it runs from the start to a state in the goal
  region; the last state is then checked against the goal with the numpy FK, as
  every goal-region result is.

Measured with ``python benchmarks/bench_pose_goals.py --seeds 20`` (the 14 perf
problems, pose goals made by FK from the joint goals, 1 s): pose goals 261/280
solved against 252/280 for the joint goals (before: 246 against 248); the cages
gain most (cage_1 10 against 8, cage_2 12 against 7). The iteration-counted schedule
solved as many as the wall-clock one it replaced: 167 of 242 pose goals in both, over
three same-command runs on a loaded machine (README, pose goals). An unsolved
backwards plan returns no approximate path: its closest approach ends near the start,
not at it.
"""

from __future__ import annotations

import time as _time

import numpy as np

from ._goals import ITERATIONS_PER_SECOND

__all__ = [
    "FIRST_SHARE",
    "ROOTS_AFTER_FIRST",
    "ROOTS_MAX",
    "ROOT_IK_RESTARTS",
    "SLICE_SHARE",
    "applies",
    "first_iterations",
    "iteration_condition",
    "slice_iterations",
]

#: Share of the time limit planned with the first goal root alone, counted in planner
#: iterations at the nominal rate :data:`~._goals.ITERATIONS_PER_SECOND`.
FIRST_SHARE = 0.25
#: Goal roots once the first share is spent unsolved.
ROOTS_AFTER_FIRST = 4
#: Goal roots at most (one more per SLICE_SHARE after the first share).
ROOTS_MAX = 8
#: Share of the time limit between two root additions after the first (iterations too).
SLICE_SHARE = 0.1
#: IK restarts one extra root may take (collision-free solutions are 1-3% of the
#: restarts between cage bars; a restart costs 1-3 ms on the mesh arm, so this is
#: about the 30 ms of IK per root that the wall-clock schedule gave).
ROOT_IK_RESTARTS = 15


def first_iterations(time_limit: float) -> int:
    """Planner iterations with the first root alone: ``max(1, FIRST_SHARE · time ·
    ITERATIONS_PER_SECOND)``. A function of the caller's time limit only, so the
    schedule, and the path, are the same on a busy machine as on an idle one."""
    return max(1, round(FIRST_SHARE * time_limit * ITERATIONS_PER_SECOND))


def slice_iterations(time_limit: float) -> int:
    """Planner iterations between two root additions: ``max(1, SLICE_SHARE · time ·
    ITERATIONS_PER_SECOND)``."""
    return max(1, round(SLICE_SHARE * time_limit * ITERATIONS_PER_SECOND))


def iteration_condition(iterations: int):
    """A termination condition that holds from its ``iterations + 1``-th evaluation on.

    OMPL's RRTConnect evaluates its condition once per iteration of its main loop, so
    this ends a slice after ``iterations`` iterations. It is a Python callable, which
    is safe here: the backwards planning applies to RRTConnect only, which runs in the
    caller's thread (a Python condition can deadlock PRM's second thread)."""
    from .._ompl import ob

    count = [0]

    def done() -> bool:
        count[0] += 1
        return count[0] > iterations

    return ob.PlannerTerminationCondition(done)


def applies(q) -> bool:
    """Plan ``q`` backwards? A prepared goal region (not PRM's plain one-state goal)
    and a planner flagged ``reversible``."""
    prepared = q.prepared
    return prepared is not None and not prepared.plain and bool(q.info.reversible)


def setup(q, ss, si, ospace):
    """Put the goal roots in as start states and the start in as the goal; the goal."""
    from .._ompl import ob

    pdef = ss.getProblemDefinition()
    q.roots = [np.asarray(r, dtype=float) for r in q.prepared.pool]
    for root in q.roots:
        pdef.addStartState(ospace.state_from_config(root))
    goal = ob.GoalState(si)
    goal.setState(ospace.state_from_config(q.q_start))
    goal.setThreshold(q.tol)
    return goal


def solve(q, ss, ospace, run) -> tuple[str, bool, float]:
    """Run the planner in slices of iterations, adding goal roots between them:
    ``(status, exact, planning seconds)``. ``run(until, iterations)`` runs one slice:
    until the wall-clock instant ``until`` or after ``iterations`` planner
    iterations, whichever comes first (None: no count)."""
    t0 = _time.perf_counter()
    budget = first_iterations(q.time)
    target = ROOTS_AFTER_FIRST
    while True:
        # once no root can be added, nothing more is scheduled: run to the deadline
        more = len(q.roots) < ROOTS_MAX and q.prepared.can_add()
        status = run(q.deadline, budget if more else None)
        if ss.haveExactSolutionPath() or _time.perf_counter() >= q.deadline or not more:
            break
        _add_roots(q, ss, ospace, min(target, ROOTS_MAX))
        target += 1
        budget = slice_iterations(q.time)
    plan_time = _time.perf_counter() - t0
    roots = len(q.roots)
    return (
        f"{status} (planned backwards from {roots} goal root{'s' * (roots > 1)})",
        bool(ss.haveExactSolutionPath()),
        plan_time,
    )


def _add_roots(q, ss, ospace, target: int) -> None:
    """Grow the goal samples to ``target`` (:data:`ROOT_IK_RESTARTS` of IK each, within
    the time left) and add the new ones as start states; the planner picks them up
    when it resumes."""
    prepared = q.prepared
    pdef = ss.getProblemDefinition()
    while len(q.roots) < target and prepared.can_add() and _time.perf_counter() < q.deadline:
        before = len(prepared.pool)
        prepared.grow(restarts=ROOT_IK_RESTARTS, deadline=q.deadline)
        for root in prepared.pool[before:]:
            q.roots.append(np.asarray(root, dtype=float))
            pdef.addStartState(ospace.state_from_config(root))


def forward_path(q, path: np.ndarray) -> np.ndarray:
    """The backwards solution reversed: from the start (exactly) to a goal root."""
    out = np.array(path[::-1], dtype=float)
    if len(out):
        # the planner's goal tree is rooted at the start itself; within the goal
        # ball in any case, and the first edge is re-checked densely like all others
        out[0] = q.q_start
    return out
