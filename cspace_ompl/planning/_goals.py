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
seeds from the current state, with random restarts if that fails, preferring
solutions inside the joint limits' margins for :data:`INTERIOR_RESTARTS` restarts
(LM clamps into the limits, and a goal on a limit is a poor goal-tree root).
``sampleGoal`` adds new ones (:data:`GROW_RESTARTS` IK restarts each, in the
planner's own thread), at most one per :data:`GROW_EVERY` of the time limit and up
to :data:`GOAL_SAMPLES_MAX`. RRTConnect asks for another goal only when its goal
tree has grown to twice the samples it has, so a goal tree trapped in a narrow
passage gets no company; an easy problem is not split between several roots. PRM and PRM*, which
hang on goals of two or more states in the ompl 2.0 wheel, get the single
sample nearest the start in a plain ``ob.GoalState``. Nothing runs in a second
thread (OMPL's ``GoalLazySamples`` with a Python sampler starves under the GIL).

**Determinism.** Every budget here is counted in work, never in wall time: IK in
restarts, the planner's progress in goal evaluations (``distanceGoal`` calls, one
per tree node) at the nominal rate :data:`ITERATIONS_PER_SECOND`. A seed then gives
one path on a busy machine as on an idle one. Wall time only ends the query: at the
time limit, and, with many alternatives, the samples before planning stop after
:data:`GOAL_SAMPLE_SHARE` of it once one exists (and at
:data:`GOAL_SAMPLE_MAX_SHARE` in any case). A query cut short by either is not
reproducible, as with any planner that runs out of time.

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

from .._seeds import rng_from_seed
from ..errors import CspaceError, InputError, PlanningError
from ..ik._target import PoseTarget

__all__ = [
    "AnyGoal",
    "ConstraintGoal",
    "JointGoal",
    "PoseGoal",
    "goal_region_class",
    "prepare_goal",
]

#: Share of the time limit after which no more alternatives get goal samples before
#: planning, once one has one (a cut that only thousands of alternatives reach).
GOAL_SAMPLE_SHARE = 0.25
#: Share of the time limit IK may take before planning when no goal sample was found
#: (then the query raises a PlanningError).
GOAL_SAMPLE_MAX_SHARE = 0.9
#: Distinct IK solutions computed per pose goal before planning starts, the first
#: from the start as seed. One: the others come from ``sampleGoal`` in the planner's
#: thread (measured with benchmarks/bench_pose_goals.py: six up front cost 10-40 ms
#: of every query).
GOAL_CANDIDATES = 1
#: Goal samples handed to the planner at the start; the other candidates come later.
GOAL_SAMPLES = 1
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
#: IK restarts per pose alternative in the first pass before planning when there are
#: several (a single pose goal searches until it has a sample or the time is spent);
#: a second pass in rounds of as many restarts follows while no alternative has one.
ALTERNATIVE_RESTARTS = 50
#: Consecutive failed extra samples after which a goal stops growing.
GROW_FAILURES = 4
#: Alternatives named in an error about all of them (then "and N more").
LABELS_SHOWN = 5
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


def prepare_goal_for_plan(goal, space, checker, spec, state_fn, q_start, tol, time, seed, info):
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
