"""Goal regions for :func:`~cspace_ompl.plan`: pose goals fed by IK, joint goals, and
alternatives of both.

A goal given to ``plan()`` may be

* a configuration (array-like): the classic ε-ball, handled by ``plan()`` itself;
* a :class:`PoseGoal`: a link pose within tolerances (see
  :class:`~cspace_ompl.ik.PoseTarget`);
* a :class:`JointGoal`: a configuration with its own tolerance;
* a :class:`ConstraintGoal`: a pose region plus joint ranges (MoveIt
  ``goal_constraints``, see :mod:`cspace_ompl.scene._moveit_goals`);
* an :class:`AnyGoal`, or a list of the above (not of numbers): any one satisfies.

Each becomes a Python ``ob.GoalSampleableRegion`` (:func:`goal_region_class`),
except with RRTConnect, which plans a goal region backwards from its goal samples
(:mod:`._forest`: the samples are start states, more are added between slices).
Before ``solve()`` starts (:mod:`._goal_samples`), :data:`GOAL_CANDIDATES` (one)
collision-free goal configuration is computed per alternative: IK seeded from the
start, as MoveIt seeds from the current state, with random restarts if that fails, preferring
solutions inside the joint limits' margins for :data:`INTERIOR_RESTARTS` restarts
(LM clamps into the limits, and a goal on a limit is a poor goal-tree root).
``sampleGoal`` adds new ones (:data:`GROW_RESTARTS` IK restarts each, in the
planner's own thread), at most one per :data:`GROW_EVERY` of the time limit and up
to :data:`GOAL_SAMPLES_MAX`. RRTConnect asks for another goal only when its goal
tree has grown to twice the samples it has, so a goal tree trapped in a narrow
passage gets no company; an easy problem is not split between several roots. PRM and
PRM*, which hang on goals of two or more states in the ompl 2.0 wheel, get the single
sample nearest the start in a plain ``ob.GoalState``. Nothing runs in a second
thread (OMPL's ``GoalLazySamples`` with a Python sampler starves under the GIL).

**Determinism.** Every budget here is counted in work, never in wall time: IK in
restarts, the planner's progress in goal evaluations (``distanceGoal`` calls, one
per tree node) at the nominal rate :data:`ITERATIONS_PER_SECOND`. A seed then gives
one path on a busy machine as on an idle one. Wall time only ends the query: at the
time limit, and, with many pose alternatives, the samples before planning stop after
a share of it once one exists (:mod:`._goal_samples`). A query cut short by either is
not reproducible, as with any planner that runs out of time.

``distanceGoal(q)`` is 0 exactly when ``q`` meets the goal and positive
otherwise (the threshold is 1e-10, as OMPL tests ``d < threshold``): position
error plus 0.3 m/rad × orientation error for poses, the true distance beyond
the tolerance for joint goals, the smallest over alternatives. "Solved" is
re-checked on the last state of the returned path with the numpy FK.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import CspaceError, InputError, PlanningError
from ..ik import PoseTarget

__all__ = [
    "AnyGoal",
    "ConstraintGoal",
    "JointGoal",
    "PoseGoal",
    "goal_region_class",
    "is_goal_object",
]

#: Distinct IK solutions computed per pose goal before planning starts, the first
#: from the start as seed. One: the others come from ``sampleGoal`` in the planner's
#: thread (measured with benchmarks/bench_pose_goals.py: six up front cost 10-40 ms
#: of every query).
GOAL_CANDIDATES = 1
#: Goal samples a pose goal may grow to while planning (one more per sampleGoal call
#: once the others were handed out, at most one per GROW_EVERY of the time limit).
GOAL_SAMPLES_MAX = 12
#: Radius (planning metric) of the plain goal ball PRM gets around its one sample.
PLAIN_THRESHOLD = 1e-6
#: Nominal planner iterations per second of the time limit: turns the shares of the
#: time limit below (and in :mod:`._forest`) into counts of planner progress, so the
#: schedule does not depend on the machine's speed or load. RRTConnect made 2,700 to
#: 6,200 iterations per second on the mesh arm's cage problems on this (loaded) machine.
ITERATIONS_PER_SECOND = 4000
#: Fraction of the time limit (in iterations) between two extra goal samples.
GROW_EVERY = 0.25
#: IK restarts one such extra sample may take (the planner waits for it; a restart
#: costs 1-3 ms on the mesh arm).
GROW_RESTARTS = 5
#: IK restarts the first goal sample may spend looking for a solution inside the
#: joint limits' margins (:meth:`~cspace_ompl.ik.IkSolver.interior`) before any will do.
INTERIOR_RESTARTS = 10
#: Consecutive failed extra samples after which a goal stops growing.
GROW_FAILURES = 4
#: Threshold of the OMPL goal region; ``distanceGoal`` is 0 inside, >= 1e-9 outside.
GOAL_THRESHOLD = 1e-10
#: m/rad: orientation error against position error in ``distanceGoal`` (as in IK).
ORIENTATION_WEIGHT = 0.3


@dataclass(frozen=True)
class PoseGoal(PoseTarget):
    """A goal pose of a link for :func:`~cspace_ompl.plan` (fields of :class:`PoseTarget`).

    >>> PoseGoal("hand", [0.4, 0.0, 0.5], [1, 0, 0, 0], position_tolerance=1e-3)  # doctest: +SKIP
    """


@dataclass(frozen=True)
class JointGoal:
    """A goal configuration (group columns) within ``tolerance`` in the true metric."""

    q: Sequence[float]
    tolerance: float | None = None


@dataclass(frozen=True)
class ConstraintGoal:
    """Joint ranges and link pose conditions that must all hold (one MoveIt goal).

    Parameters
    ----------
    target : PoseTarget, optional
        What IK aims at (the centre of the region); None for joint-only goals.
    checks : sequence of callables
        ``check(q_full, poses) -> float``: 0 when met, else a positive violation;
        ``poses`` are all link poses (L, 4, 4) from :class:`~cspace_ompl.robot.Kinematics`.
    joint_ranges : mapping of str to (lower, upper)
        Group joints held inside a range (IK clamps them there).
    description : str
    """

    target: PoseTarget | None = None
    checks: Sequence = ()
    joint_ranges: dict = field(default_factory=dict)
    description: str = "constraints"


@dataclass(frozen=True)
class AnyGoal:
    """Alternatives: the goal is met when any one of ``goals`` is."""

    goals: Sequence


GOAL_TYPES = (PoseGoal, PoseTarget, JointGoal, ConstraintGoal, AnyGoal)


def is_goal_object(goal) -> bool:
    """True for goal objects and lists of them (not for a plain configuration)."""
    if isinstance(goal, GOAL_TYPES):
        return True
    if isinstance(goal, (list, tuple)) and goal:
        return not all(isinstance(x, (int, float, np.number)) for x in goal)
    return False


# -- bound goals: one per alternative, knowing the robot ------------------------------
def _left(deadline: float) -> float:
    return max(deadline - time.perf_counter(), 0.0)


class _Joint:
    def __init__(self, spec, q, tol, what, checked: bool = False):
        if checked:  # normalised by _bind_joints, in one batch
            self.q = q
        else:
            try:
                self.q = spec.check_config(q, what)
            except InputError as exc:  # name the alternative
                raise exc.relocate(element=what, kind=PlanningError) from None
        self.spec, self.tol = spec, tol

    def distance(self, q) -> float:
        d = float(self.spec.distance(q, self.q))
        return 0.0 if d <= self.tol else max(d - self.tol, 1e-9)

    def samples(self, is_valid, rng, seed, restarts, deadline) -> list:
        return [self.q] if is_valid(self.q) else []

    def grow(self, is_valid, rng, restarts, deadline) -> np.ndarray | None:
        return None  # one configuration: nothing more to sample

    def report(self, q) -> dict:
        return {}


class _Pose:
    def __init__(self, robot, goal, what):
        self.what = what
        target = goal.target if isinstance(goal, ConstraintGoal) else goal
        self.checks = tuple(goal.checks) if isinstance(goal, ConstraintGoal) else ()
        ranges = goal.joint_ranges if isinstance(goal, ConstraintGoal) else {}
        if target is None:
            raise PlanningError("a constraint goal needs a pose target for IK", element=what)
        from ..ik import IkSolver

        try:
            self.solver = IkSolver(robot, target)
        except PlanningError:
            raise
        except CspaceError as exc:
            raise exc.relocate(element=what, kind=PlanningError) from None
        self.target = target
        self._narrow(ranges)

    def _narrow(self, ranges) -> None:
        """Clamp IK to the joint ranges, and check them on every state."""
        spec = self.solver.spec
        self.ranges = []
        col = {c.name: sl.start for c, sl in zip(spec.components, spec.slices)}
        full = {c.name: sl.start for c, sl in zip(self.solver.model.spec.components,
                                                   self.solver.model.spec.slices)}  # fmt: skip
        for name, (lo, hi) in ranges.items():
            if name not in col:
                continue  # a joint outside the group: checked against its held value
            i = full[name]
            lay = self.solver.layout
            lay.lo[i] = max(lay.lo[i], lo)
            lay.hi[i] = min(lay.hi[i], hi)
            self.ranges.append((col[name], lo, hi))

    def _violation(self, q) -> float:
        v = 0.0
        for c, lo, hi in self.ranges:
            v += max(0.0, lo - q[c]) + max(0.0, q[c] - hi)
        if self.checks:
            q_full = self.solver.group.full_from_group(q)
            poses = self.solver.kin.link_poses(q_full)
            v += sum(float(chk(q_full, poses)) for chk in self.checks)
        return v

    def distance(self, q) -> float:
        ep, eo = self.solver.group_errors(q)  # one compiled call: a few µs
        if not self.solver.may_accept(ep, eo):
            return max(ep + ORIENTATION_WEIGHT * eo, 1e-9)
        ep, eo, axes = self.solver.errors(self.solver.group.full_from_group(q))  # numpy FK decides
        extra = self._violation(q)
        if self.target.accepts(ep, eo, axes) and extra == 0.0:
            return 0.0
        return max(ep + ORIENTATION_WEIGHT * eo + extra, 1e-9)

    def _inside(self, is_valid):
        interior = self.solver.interior
        return lambda q: interior(q) and is_valid(q)

    def _solve(self, seed, rng, restarts, deadline, valid) -> list:
        """Up to one IK solution that ``valid`` accepts and meets the extra conditions,
        within ``restarts`` restarts after ``seed`` (None: until ``deadline``)."""
        res = self.solver.solve(
            seed,
            rng=rng,
            n_solutions=GOAL_CANDIDATES,
            restarts=10**9 if restarts is None else restarts,
            time_limit=_left(deadline),
            is_valid=valid,
        )
        return [s.q for s in res.solutions if self._violation(s.q) == 0.0]

    def samples(self, is_valid, rng, seed, restarts, deadline) -> list:
        """Goal samples before planning: IK solutions inside the joint limits'
        margins (:meth:`IkSolver.interior`) for :data:`INTERIOR_RESTARTS` restarts,
        then any collision-free ones for ``restarts`` more (None: until
        ``deadline``). Counted in restarts, so the same ``rng`` gives the same
        samples whatever the machine's speed; ``deadline`` only cuts it short."""
        out = self._solve(seed, rng, INTERIOR_RESTARTS, deadline, self._inside(is_valid))
        if not out and time.perf_counter() < deadline:
            out = self._solve(seed, rng, restarts, deadline, is_valid)
        return out

    def grow(self, is_valid, rng, restarts, deadline) -> np.ndarray | None:
        """One more collision-free IK solution inside the limits' margins from a
        random seed, within ``restarts`` restarts (and ``deadline``), or None."""
        res = self.solver.solve(
            self.solver.spec.sample(rng), rng=rng, n_solutions=1, restarts=restarts,
            time_limit=_left(deadline), is_valid=self._inside(is_valid),
        )  # fmt: skip
        good = [s.q for s in res.solutions if self._violation(s.q) == 0.0]
        return good[0] if good else None

    def report(self, q) -> dict:
        ep, eo, _ = self.solver.errors(self.solver.group.full_from_group(q))
        return {"pose_error": {"position": ep, "orientation": eo}}


class _JointSet:
    """The joint alternatives of a goal as one array, for a distance in one numpy call
    (a goal of 20,000 alternatives costs a millisecond per ``distanceGoal``, not a second)."""

    def __init__(self, spec, joints: list) -> None:
        self.spec = spec
        self.q = np.array([j.q for j in joints], dtype=float).reshape(len(joints), -1)
        self.tol = np.array([j.tol for j in joints], dtype=float)

    def distances(self, q) -> np.ndarray:
        """Per alternative: 0 within its tolerance, else the true distance beyond it
        (at least 1e-9), shape (m,)."""
        d = np.atleast_1d(self.spec.distance(np.asarray(q, dtype=float)[None, :], self.q))
        return np.where(d <= self.tol, 0.0, np.maximum(d - self.tol, 1e-9))


class PreparedGoal:
    """The alternatives of one goal, bound to a robot, with their goal samples."""

    def __init__(self, alternatives, pool, owners, spec=None, is_valid=None, rng=None,
                 grow=False):  # fmt: skip
        self.alternatives = alternatives
        self.pool = pool
        self.owners = owners
        self.spec, self.is_valid, self.rng = spec, is_valid, rng
        self.growing = grow and any(isinstance(a, _Pose) for a in alternatives)
        self.plain = not grow and len(pool) == 1
        self._failures = 0
        self._turn = 0
        self.reserve: list = []  # candidates computed before planning, not yet handed out
        self.evaluations: int | None = None  # distanceGoal calls since planning started
        self.time_limit = 1.0
        self.deadline = math.inf  # of the query, once planning starts (ompl_goal)
        joints = [k for k, a in enumerate(alternatives) if isinstance(a, _Joint)]
        self._joint_index = np.array(joints, dtype=np.int64)
        self._joints = _JointSet(spec, [alternatives[k] for k in joints]) if joints else None
        self._others = [a for a in alternatives if not isinstance(a, _Joint)]

    def can_add(self) -> bool:
        """Can :meth:`grow` still add a sample (a candidate in reserve, or IK)?"""
        return bool(self.reserve) or (self.growing and len(self.pool) < GOAL_SAMPLES_MAX)

    def can_grow(self) -> bool:
        """Room for one more sample: at most one per :data:`GROW_EVERY` of the time
        limit since planning started (several goal roots split RRTConnect's effort,
        which was measured to hurt on easy problems), up to :data:`GOAL_SAMPLES_MAX`.
        The time is counted in goal evaluations at :data:`ITERATIONS_PER_SECOND`."""
        if not self.growing or len(self.pool) >= GOAL_SAMPLES_MAX:
            return False
        if self.evaluations is None:
            return True
        every = max(GROW_EVERY * self.time_limit * ITERATIONS_PER_SECOND, 1.0)
        return len(self.pool) < 1 + self.evaluations / every

    def grow(self, restarts: int = GROW_RESTARTS, deadline: float = math.inf) -> None:
        """Add one more distinct goal sample: the next candidate computed before
        planning, else a new IK solution (round robin over the alternatives, within
        ``restarts`` IK restarts and ``deadline``)."""
        if self.reserve:
            q, owner = self.reserve.pop(0)
            self.pool.append(q)
            self.owners.append(owner)
            return
        if not self.growing:
            return
        alt = self.alternatives[self._turn % len(self.alternatives)]
        self._turn += 1
        q = alt.grow(self.is_valid, self.rng, restarts, deadline)
        if q is not None and all(float(self.spec.distance(q, p)) > 0.05 for p in self.pool):
            self.pool.append(np.asarray(q, dtype=float))
            self.owners.append(self.alternatives.index(alt))
            self._failures = 0
            return
        self._failures += 1
        if self._failures >= GROW_FAILURES:
            self.growing = False

    def _nearest(self, q) -> tuple[float, object]:
        """``(distance, alternative)`` of the alternative nearest being met."""
        best, who = math.inf, None
        if self._joints is not None:
            d = self._joints.distances(q)
            i = int(np.argmin(d))
            best, who = float(d[i]), self.alternatives[int(self._joint_index[i])]
        for a in self._others:
            d = a.distance(q)
            if d < best:
                best, who = d, a
        return best, who

    def distance(self, q) -> float:
        return self._nearest(q)[0]

    def satisfied(self, q) -> bool:
        return self.distance(q) == 0.0

    def report(self, q) -> dict:
        """``goal_state`` and, for pose goals, ``pose_error`` of the alternative met
        (or the nearest one)."""
        best = self._nearest(q)[1]
        return {"goal_state": [float(x) for x in q], **best.report(q)}

    def ompl_goal(self, si, ospace, time_limit: float | None = None):
        """The OMPL goal: a :func:`goal_region_class` region, or, for a single fixed
        sample (PRM), a plain C++ ``ob.GoalState`` around it (threshold 1e-6). PRM's
        solution-checking thread calls the goal's virtual methods; a Python goal makes
        it take the GIL there, and it was seen to deadlock against the main thread's
        ``join`` at the end of ``solve``."""
        if time_limit is not None:
            self.evaluations, self.time_limit = 0, float(time_limit)
            self.deadline = time.perf_counter() + self.time_limit
        if self.plain:
            from .._ompl import ob

            goal = ob.GoalState(si)
            goal.setState(ospace.state_from_config(self.pool[0]))
            goal.setThreshold(PLAIN_THRESHOLD)
            return goal
        return goal_region_class()(si, ospace, self)


_GOAL_REGION = None


def goal_region_class():
    """The ``ob.GoalSampleableRegion`` subclass (defined on first use: OMPL is heavy)."""
    global _GOAL_REGION
    if _GOAL_REGION is None:
        from .._ompl import ob

        class GoalRegion(ob.GoalSampleableRegion):
            """``ob.GoalSampleableRegion`` over a :class:`PreparedGoal` (threshold 0).

            ``sampleGoal`` cycles through the precomputed samples; ``maxSampleCount``
            is their number, so planners stop asking once all were handed out.
            """

            def __init__(self, si, ospace, prepared: PreparedGoal):
                super().__init__(si)
                # OMPL's GoalRegion tests ``distance < threshold``, strictly.
                self.setThreshold(GOAL_THRESHOLD)
                self.ospace = ospace
                self.prepared = prepared
                alts = prepared.alternatives
                self.distance = alts[0].distance if len(alts) == 1 else prepared.distance
                self.next = 0
                self.error: BaseException | None = None

            def distanceGoal(self, state) -> float:
                # RRTConnect calls this on every start-tree extension (approximate
                # solutions): one compiled FK call for a single pose goal
                prepared = self.prepared
                if prepared.evaluations is not None:  # the progress can_grow counts
                    prepared.evaluations += 1
                try:
                    return self.distance(self.ospace.config_from_state(state))
                except BaseException as exc:  # never let an exception unwind through C++
                    self.error = self.error or exc
                    return math.inf

            def sampleGoal(self, state) -> None:
                prepared = self.prepared
                try:
                    if self.next >= len(prepared.pool) and prepared.can_grow():
                        prepared.grow(GROW_RESTARTS, prepared.deadline)
                except BaseException as exc:  # never let an exception unwind through C++
                    self.error = self.error or exc
                    prepared.growing = False
                pool = prepared.pool
                self.ospace.state_from_config(pool[self.next % len(pool)], state)
                self.next += 1

            def maxSampleCount(self) -> int:
                # called on most RRTConnect iterations: keep it short
                prepared = self.prepared
                if not prepared.growing:
                    return len(prepared.pool)
                return len(prepared.pool) + int(prepared.can_grow())

        _GOAL_REGION = GoalRegion
    return _GOAL_REGION
