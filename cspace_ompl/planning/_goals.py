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
Before ``solve()`` starts, :data:`GOAL_CANDIDATES` (one) collision-free goal
configuration is computed per alternative: IK seeded from the start, as MoveIt
seeds from the current state, with random restarts if that fails, within a
share of the time limit, preferring solutions inside the joint limits' margins
(LM clamps into the limits, and a goal on a limit is a poor goal-tree root).
``sampleGoal`` adds new ones (a few milliseconds of IK each, in the planner's
own thread), at most one per quarter of the time limit and up to
:data:`GOAL_SAMPLES_MAX`. RRTConnect asks for another goal only when its goal
tree has grown to twice the samples it has, so a goal tree trapped in a narrow
passage gets no company; an easy problem is not split between several roots. PRM and PRM*, which
hang on goals of two or more states in the ompl 2.0 wheel, get the single
sample nearest the start in a plain ``ob.GoalState``. Nothing runs in a second
thread (OMPL's ``GoalLazySamples`` with a Python sampler starves under the GIL).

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

from ..errors import CspaceError, PlanningError
from ..ik._target import PoseTarget

__all__ = [
    "AnyGoal",
    "ConstraintGoal",
    "JointGoal",
    "PoseGoal",
    "goal_region_class",
    "prepare_goal",
]

#: Share of the time limit spent on IK goal samples before planning starts.
GOAL_SAMPLE_SHARE = 0.25
#: Share of the time limit IK may take before planning when no goal sample was found
#: within GOAL_SAMPLE_SHARE (then the query raises a PlanningError).
GOAL_SAMPLE_MAX_SHARE = 0.9
#: Distinct IK solutions computed per pose goal before planning starts (at most,
#: within GOAL_SAMPLE_SHARE of the time limit), the first from the start as seed.
#: One: the others come from ``sampleGoal`` in the planner's thread (measured with
#: benchmarks/bench_pose_goals.py: six up front cost 10-40 ms of every query).
GOAL_CANDIDATES = 1
#: Goal samples handed to the planner at the start; the other candidates come later.
GOAL_SAMPLES = 1
#: Goal samples a pose goal may grow to while planning (one more per sampleGoal call
#: once the others were handed out, at most one per GROW_EVERY of the time limit).
GOAL_SAMPLES_MAX = 12
#: Radius (planning metric) of the plain goal ball PRM gets around its one sample.
PLAIN_THRESHOLD = 1e-6
#: Fraction of the time limit between two extra goal samples.
GROW_EVERY = 0.25
#: Seconds one such extra sample may take (the planner waits for it).
GROW_TIME = 0.01
#: Seconds the first goal sample may look for a solution inside the joint limits'
#: margins (:meth:`~cspace_ompl.ik.IkSolver.interior`) before any will do.
INTERIOR_TIME = 0.02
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
class _Joint:
    def __init__(self, spec, q, tol, what):
        try:
            self.q = spec.check_config(q, what)
        except CspaceError as exc:  # InputError: name the alternative
            raise PlanningError(getattr(exc, "message", str(exc)), element=what) from None
        self.spec, self.tol = spec, tol

    def distance(self, q) -> float:
        d = float(self.spec.distance(q, self.q))
        return 0.0 if d <= self.tol else max(d - self.tol, 1e-9)

    def samples(self, is_valid, rng, seed, budget) -> list:
        return [self.q] if is_valid(self.q) else []

    def grow(self, is_valid, rng, time_limit=None) -> np.ndarray | None:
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
        from ..ik._solve import IkSolver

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

    def samples(self, is_valid, rng, seed, budget) -> list:
        """Goal samples before planning: IK solutions inside the joint limits'
        margins (:meth:`IkSolver.interior`) for up to :data:`INTERIOR_TIME`, then any
        collision-free ones."""
        out: list = []
        t_end = time.perf_counter() + budget
        for valid, share in ((self._inside(is_valid), None), (is_valid, 1.0)):
            left = t_end - time.perf_counter()
            if out or left <= 0:
                break
            res = self.solver.solve(
                seed,
                rng=rng,
                n_solutions=GOAL_CANDIDATES,
                restarts=10_000,
                time_limit=min(INTERIOR_TIME, 0.5 * left) if share is None else left,
                is_valid=valid,
            )
            out = [s.q for s in res.solutions if self._violation(s.q) == 0.0]
        return out

    def grow(self, is_valid, rng, time_limit=None) -> np.ndarray | None:
        """One more collision-free IK solution inside the limits' margins from a
        random seed, within ``time_limit`` seconds (default :data:`GROW_TIME`), or None."""
        res = self.solver.solve(
            self.solver.spec.sample(rng), rng=rng, n_solutions=1, restarts=1_000,
            time_limit=GROW_TIME if time_limit is None else time_limit,
            is_valid=self._inside(is_valid),
        )  # fmt: skip
        good = [s.q for s in res.solutions if self._violation(s.q) == 0.0]
        return good[0] if good else None

    def report(self, q) -> dict:
        ep, eo, _ = self.solver.errors(self.solver.group.full_from_group(q))
        return {"pose_error": {"position": ep, "orientation": eo}}


def _flatten(goal) -> list:
    if isinstance(goal, AnyGoal):
        return [g for x in goal.goals for g in _flatten(x)]
    if isinstance(goal, (list, tuple)) and is_goal_object(goal):
        return [g for x in goal for g in _flatten(x)]
    return [goal]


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
        self.t_start: float | None = None  # set when planning starts (ompl_goal)
        self.time_limit = 1.0

    def can_grow(self) -> bool:
        """Room for one more sample: at most one per :data:`GROW_EVERY` of the time
        limit since planning started (several goal roots split RRTConnect's effort,
        which was measured to hurt on easy problems), up to :data:`GOAL_SAMPLES_MAX`."""
        if not self.growing or len(self.pool) >= GOAL_SAMPLES_MAX:
            return False
        if self.t_start is None:
            return True
        allowed = 1 + (time.perf_counter() - self.t_start) / (GROW_EVERY * self.time_limit)
        return len(self.pool) < allowed

    def grow(self, time_limit: float | None = None) -> None:
        """Add one more distinct goal sample: the next candidate computed before
        planning, else a new IK solution (round robin over the alternatives, within
        ``time_limit`` seconds)."""
        if self.reserve:
            q, owner = self.reserve.pop(0)
            self.pool.append(q)
            self.owners.append(owner)
            return
        alt = self.alternatives[self._turn % len(self.alternatives)]
        self._turn += 1
        q = alt.grow(self.is_valid, self.rng, time_limit)
        if q is not None and all(float(self.spec.distance(q, p)) > 0.05 for p in self.pool):
            self.pool.append(np.asarray(q, dtype=float))
            self.owners.append(self.alternatives.index(alt))
            self._failures = 0
            return
        self._failures += 1
        if self._failures >= GROW_FAILURES:
            self.growing = False

    def distance(self, q) -> float:
        return min(a.distance(q) for a in self.alternatives)

    def satisfied(self, q) -> bool:
        return self.distance(q) == 0.0

    def report(self, q) -> dict:
        """``goal_state`` and, for pose goals, ``pose_error`` of the alternative met
        (or the nearest one)."""
        best = min(self.alternatives, key=lambda a: a.distance(q))
        return {"goal_state": [float(x) for x in q], **best.report(q)}

    def ompl_goal(self, si, ospace, time_limit: float | None = None):
        """The OMPL goal: a :func:`goal_region_class` region, or, for a single fixed
        sample (PRM), a plain C++ ``ob.GoalState`` around it (threshold 1e-6). PRM's
        solution-checking thread calls the goal's virtual methods; a Python goal makes
        it take the GIL there, and it was seen to deadlock against the main thread's
        ``join`` at the end of ``solve``."""
        if time_limit is not None:
            self.t_start, self.time_limit = time.perf_counter(), float(time_limit)
        if self.plain:
            from .._ompl import ob

            goal = ob.GoalState(si)
            goal.setState(ospace.state_from_config(self.pool[0]))
            goal.setThreshold(PLAIN_THRESHOLD)
            return goal
        return goal_region_class()(si, ospace, self)


def prepare_goal(
    goal, robot, spec, is_valid, *, tolerance, budget, rng, seed, max_samples=None,
    budget_max=None,
) -> PreparedGoal:  # fmt: skip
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
        Seconds for the samples of all alternatives together.
    budget_max : float, optional
        Seconds IK may go on when ``budget`` found no goal sample at all (the
        planner has nothing to aim at until one exists).
    seed : ndarray
        The start: IK solutions nearest it come first.
    max_samples : int, optional
        Keep only this many goal samples (those nearest the start).

    Raises
    ------
    PlanningError
        A pose goal without a robot, a bad alternative, or no valid goal sample.
    """
    alts, labels = [], []
    for i, g in enumerate(_flatten(goal)):
        what = "goal" if i == 0 and not isinstance(goal, (list, tuple, AnyGoal)) else f"goal[{i}]"
        if isinstance(g, JointGoal):
            tol = tolerance if g.tolerance is None else float(g.tolerance)
            alts.append(_Joint(spec, g.q, tol, what))
        elif isinstance(g, (PoseTarget, ConstraintGoal)):
            if robot is None:
                raise PlanningError(
                    "a pose goal needs a robot",
                    element=what,
                    hint="plan with a RobotChecker (or a scene with a robot)",
                )
            alts.append(_Pose(robot, g, what))
        elif isinstance(g, (list, tuple, np.ndarray)):
            alts.append(_Joint(spec, g, tolerance, what))
        else:
            raise PlanningError(
                f"cannot use {type(g).__name__} as a goal",
                element=what,
                hint="give a configuration, PoseGoal, JointGoal, ConstraintGoal or a list",
            )
        labels.append(what)
    if not alts:
        raise PlanningError("the list of alternative goals is empty", hint="give at least one")
    pool, owners = [], []
    t0 = time.perf_counter()
    share = budget / len(alts)
    for k, alt in enumerate(alts):
        for q in alt.samples(is_valid, rng, seed, share):
            pool.append(np.asarray(q, dtype=float))
            owners.append(k)
    rest = (budget_max or budget) - (time.perf_counter() - t0)
    poses = [k for k, a in enumerate(alts) if isinstance(a, _Pose)]
    if not pool and poses and rest > 0:  # none yet: IK may use most of the time limit
        for k in poses:
            for q in alts[k].samples(is_valid, rng, seed, rest / len(poses)):
                pool.append(np.asarray(q, dtype=float))
                owners.append(k)
    if not pool:
        raise PlanningError(
            "no valid goal configuration: "
            + ("the pose has no collision-free IK solution within the limits"
               if any(isinstance(a, _Pose) for a in alts) else "every goal is invalid"),
            element=", ".join(labels),
            hint="move the goal pose, widen its tolerances or give more time",
        )  # fmt: skip
    order = sorted(range(len(pool)), key=lambda i: float(spec.distance(pool[i], seed)))
    first = order[: GOAL_SAMPLES if max_samples is None else min(max_samples, GOAL_SAMPLES)]
    prepared = PreparedGoal(
        alts, [pool[i] for i in first], [owners[i] for i in first], spec, is_valid, rng,
        grow=max_samples is None,
    )  # fmt: skip
    prepared.reserve = [(pool[i], owners[i]) for i in order[len(first) :]]
    return prepared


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
                try:
                    return self.distance(self.ospace.config_from_state(state))
                except BaseException as exc:  # never let an exception unwind through C++
                    self.error = self.error or exc
                    return math.inf

            def sampleGoal(self, state) -> None:
                prepared = self.prepared
                try:
                    if self.next >= len(prepared.pool) and prepared.can_grow():
                        prepared.grow()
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


def prepare_goal_for_plan(goal, space, checker, spec, state_fn, q_start, tol, time, seed, info):
    """``plan()``'s hook: find the robot, refuse unsupported pairings, prepare the goal."""
    robot = None
    for obj in (checker, space):
        if obj is not None and hasattr(obj, "group") and hasattr(obj, "is_valid"):
            robot = obj
            break
    rng = np.random.default_rng(seed)
    # OMPL's PRM (and PRM*) hang in this wheel on goals of two or more states, even a
    # plain ob.GoalStates, and were checked to solve with one: they get the one goal
    # sample nearest the start (tests/test_pose_goals.py runs every pairing).
    max_samples = 1 if info.multithreaded else None
    return prepare_goal(
        goal, robot, spec, state_fn, tolerance=tol, budget=GOAL_SAMPLE_SHARE * time,
        rng=rng, seed=q_start, max_samples=max_samples, budget_max=GOAL_SAMPLE_MAX_SHARE * time,
    )  # fmt: skip
