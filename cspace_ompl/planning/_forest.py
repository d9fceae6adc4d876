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
* the planner runs for :data:`FIRST_SHARE` of the time limit with the first root
  (an easy query is solved there, with no extra IK); if it has not solved, more IK
  roots are added (:data:`ROOTS_AFTER_FIRST` in all, then one more per
  :data:`SLICE_SHARE` of the limit, up to :data:`ROOTS_MAX`) and the planner
  resumes with its trees intact;
* the solution is reversed, so it runs from the start to a state in the goal
  region; the last state is then checked against the goal with the numpy FK, as
  every goal-region result is.

Measured with ``python benchmarks/bench_pose_goals.py --seeds 20`` (the 14 perf
problems, pose goals made by FK from the joint goals, 1 s): pose goals 261/280
solved against 252/280 for the joint goals (before: 246 against 248); the cages
gain most (cage_1 10 against 8, cage_2 12 against 7). An unsolved backwards plan
returns no approximate path: its closest approach ends near the start, not at it.
"""

from __future__ import annotations

import time as _time

import numpy as np

__all__ = ["FIRST_SHARE", "ROOTS_AFTER_FIRST", "ROOTS_MAX", "SLICE_SHARE", "applies"]

#: Share of the time limit planned with the first goal root alone.
FIRST_SHARE = 0.25
#: Goal roots once the first share is spent unsolved.
ROOTS_AFTER_FIRST = 4
#: Goal roots at most (one more per SLICE_SHARE after the first share).
ROOTS_MAX = 8
#: Share of the time limit between two root additions after the first.
SLICE_SHARE = 0.1
#: Seconds of IK one extra root may take (collision-free solutions are 1-3% of the
#: restarts between cage bars).
ROOT_IK_TIME = 0.03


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
    """Run the planner in slices, adding goal roots between them:
    ``(status, exact, planning seconds)``. ``run(until)`` runs one slice."""
    t0 = _time.perf_counter()
    boundary = t0 + FIRST_SHARE * q.time
    target = ROOTS_AFTER_FIRST
    while True:
        status = run(min(boundary, q.deadline))
        if ss.haveExactSolutionPath() or _time.perf_counter() >= q.deadline:
            break
        _add_roots(q, ss, ospace, min(target, ROOTS_MAX))
        target += 1
        boundary = _time.perf_counter() + SLICE_SHARE * q.time
    plan_time = _time.perf_counter() - t0
    roots = len(q.roots)
    return (
        f"{status} (planned backwards from {roots} goal root{'s' * (roots > 1)})",
        bool(ss.haveExactSolutionPath()),
        plan_time,
    )


def _add_roots(q, ss, ospace, target: int) -> None:
    """Grow the goal samples to ``target`` (IK within the time left) and add the new
    ones as start states; the planner picks them up when it resumes."""
    prepared = q.prepared
    pdef = ss.getProblemDefinition()
    while len(q.roots) < target and prepared.growing and _time.perf_counter() < q.deadline:
        before = len(prepared.pool)
        prepared.grow(time_limit=min(ROOT_IK_TIME, max(q.deadline - _time.perf_counter(), 0.0)))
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
