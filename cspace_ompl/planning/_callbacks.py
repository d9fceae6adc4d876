"""Python objects that OMPL's C++ planners call back into.

* :class:`StateChecker` -- the state validity callable handed to
  ``si.setStateValidityChecker``; converts the OMPL state to numpy and counts.
* :class:`EdgeValidator` -- an ``ob.MotionValidator`` subclass that checks a
  whole edge in **one** Python call to the user's ``check_motion``.
* :class:`PathLengthObjective` -- path length as a Python objective, so the
  informed planners fall back to rejection sampling on compound spaces.
* :class:`CoordinateProjection` -- a projection evaluator for the KPIECE family.

The checkers honour a *deadline*: once it passes, every check answers
"invalid" without calling the user's code, and ``cutoff`` records that it did.
:func:`~cspace_ompl.plan` arms it a little after the time limit while a planner
runs -- so a slow checker cannot keep a planner iteration going long past the
limit -- and at the limit for simplification, whose primitives accept a change
only on a "valid" answer. "Invalid" is safe for planners that only build on
"valid" answers (the first-solution planners); AORRTC was once seen returning
paths through obstacles when the answers for the same states changed mid-run,
so a solution of an optimising planner found after a cut-off is not trusted
(see ``PlannerInfo.cutoff_safe``).

Thread-safety: OMPL's PRM calls the checkers from a second thread; the GIL
serialises the calls, and the counters are only incremented under it.
"""

from __future__ import annotations

import time
import weakref
from collections.abc import Callable

import numpy as np

from .._ompl import ob
from ..spaces import OmplSpace

__all__ = [
    "CoordinateProjection",
    "EdgeValidator",
    "PathLengthObjective",
    "RobotValidityChecker",
    "StateChecker",
    "make_callbacks",
]


class StateChecker:
    """Validity callable for OMPL: ``state -> bool`` via ``is_valid(q)``.

    Parameters
    ----------
    ospace : OmplSpace
    is_valid : callable
        ``is_valid(q) -> bool`` for a configuration ``q`` of shape (d,).
    deadline : float
        ``time.perf_counter()`` value after which every check returns False.
    """

    count: int  # checks run (set by _start, counted by _admit)
    cutoff: bool  # a check came after the deadline
    error: BaseException | None  # the first exception a check raised
    on_error: Callable[[], None] | None  # stops the planner

    def __init__(self, ospace: OmplSpace, is_valid: Callable[[np.ndarray], bool], deadline: float):
        self.ospace = ospace
        self.is_valid = is_valid
        self.deadline = deadline
        _start(self)

    def __call__(self, state) -> bool:
        if not _admit(self):
            return False
        try:
            return bool(self.is_valid(self.ospace.config_from_state(state)))
        except BaseException as exc:
            # An exception must not unwind through OMPL's C++ frames. Record it,
            # stop the planner, answer "invalid" from now on; plan() re-raises it.
            _record(self, exc)
            return False


def _start(owner) -> None:
    """The state both callback kinds share: no check counted, no error, no cutoff."""
    owner.count = 0
    owner.cutoff = False
    owner.error = None
    owner.on_error = None


def _admit(owner) -> bool:
    """Whether a callback may run its check: no recorded error and before the deadline
    (past it, ``cutoff`` is set). An admitted check is counted."""
    if owner.error is not None:
        return False
    if time.perf_counter() > owner.deadline:
        owner.cutoff = True
        return False
    owner.count += 1
    return True


def _record(owner, exc: BaseException) -> None:
    owner.error = exc
    if owner.on_error is not None:
        owner.on_error()


class EdgeValidator(ob.MotionValidator):
    """A motion validator that checks a whole edge in one Python call.

    ``check_motion(q1, q2) -> bool`` must check the motion that the planning
    metric's interpolation traces from ``q1`` to ``q2`` (the long way round for
    the naive twin). Planners that ask for the last valid state (the KPIECE
    family) get the fraction 0 on failure from the binding, which makes them
    discard the partial motion: conservative, never unsafe.
    """

    count: int  # checks run (set by _start, counted by _admit)
    cutoff: bool  # a check came after the deadline
    error: BaseException | None  # the first exception a check raised
    on_error: Callable[[], None] | None  # stops the planner

    def __init__(
        self,
        si: ob.SpaceInformation,
        ospace: OmplSpace,
        check_motion: Callable[[np.ndarray, np.ndarray], bool],
        deadline: float,
    ) -> None:
        super().__init__(si)
        self.ospace = ospace
        self.check_motion = check_motion
        self.deadline = deadline
        _start(self)

    def checkMotion(self, s1, s2) -> bool:
        if not _admit(self):
            return False
        try:
            q1 = self.ospace.config_from_state(s1)
            q2 = self.ospace.config_from_state(s2)
            return bool(self.check_motion(q1, q2))
        except BaseException as exc:
            _record(self, exc)
            return False


class _DirectStateChecker(StateChecker):
    """:class:`StateChecker` for a robot checker's own ``is_valid``, called directly.

    The same verdicts as ``checker.is_valid(q)`` with less Python in between: the
    state's reals are serialised into a buffer of this object's own (one C++
    call, no allocation), and the undecorated method is called under the
    checker's lock, which this object takes itself -- the public method's lock
    wrapper is skipped, not the lock. The buffer is only written
    under that lock, so PRM's two threads stay correct.
    """

    def __init__(self, ospace, checker, raw, lock, deadline: float) -> None:
        super().__init__(ospace, checker.is_valid, deadline)
        self._checker = checker
        self._raw = raw
        self._lock = lock
        self._read = ospace.state_reader()

    def __call__(self, state) -> bool:
        if not _admit(self):
            return False
        try:
            with self._lock:
                return bool(self._raw(self._checker, self._read(state)))
        except BaseException as exc:
            _record(self, exc)
            return False


class _DirectEdgeValidator(EdgeValidator):
    """:class:`EdgeValidator` for a robot checker's own ``check_motion``, called
    directly (see :class:`_DirectStateChecker`): two state buffers, the
    undecorated method with the planning metric, under the checker's lock."""

    def __init__(self, si, ospace, checker, raw, lock, metric: str, deadline: float) -> None:
        super().__init__(si, ospace, checker.check_motion, deadline)
        self._checker = checker
        self._raw = raw
        self._lock = lock
        self._metric = metric
        self._read1 = ospace.state_reader()
        self._read2 = ospace.state_reader()

    def checkMotion(self, s1, s2) -> bool:
        if not _admit(self):
            return False
        try:
            with self._lock:
                return bool(
                    self._raw(self._checker, self._read1(s1), self._read2(s2), self._metric)
                )
        except BaseException as exc:
            _record(self, exc)
            return False


#: Call a robot checker's methods directly from the callbacks (False: through the
#: public methods, as any checker; ``benchmarks/bench_callbacks.py`` compares both).
DIRECT_CALLBACKS = True


def make_callbacks(si, ospace: OmplSpace, checker, state_fn, check_motion, metric, deadline):
    """The state checker and the motion validator (None without ``check_motion``) for
    :func:`~cspace_ompl.plan`.

    For a :class:`~cspace_ompl.collision.RobotChecker` passed as itself (its own
    ``is_valid`` / ``check_motion``) on the wrapped metric, with a space whose
    states serialise as their reals, they call the checker's methods directly
    (:class:`_DirectStateChecker`, :class:`_DirectEdgeValidator`): 1-7 µs less per
    call (``benchmarks/bench_callbacks.py``); any other checker, and the naive
    twin, go through :class:`StateChecker` and
    :class:`EdgeValidator` with ``state_fn`` and ``check_motion`` as given
    (``check_motion`` gets ``metric=`` when it accepts it).
    """
    from .._threadsafe import unlocked_method

    direct = DIRECT_CALLBACKS and metric == "wrapped" and ospace._serializes
    state_cb: StateChecker | None = None
    if direct and checker is not None:
        found = unlocked_method(checker, "is_valid", state_fn)
        if found is not None:
            raw, lock = found
            state_cb = _DirectStateChecker(ospace, checker, raw, lock, deadline)
    if state_cb is None:
        state_cb = StateChecker(ospace, state_fn, deadline)
    if check_motion is None:
        return state_cb, None
    found = unlocked_method(checker, "check_motion", check_motion) if direct else None
    if found is not None:
        raw, lock = found
        return state_cb, _DirectEdgeValidator(si, ospace, checker, raw, lock, metric, deadline)
    return state_cb, EdgeValidator(si, ospace, _edge_function(check_motion, metric), deadline)


def _edge_function(check_motion, metric: str):
    """Bind the planning metric to ``check_motion`` when it accepts ``metric=``."""
    if _takes_metric(check_motion):
        return lambda q1, q2: check_motion(q1, q2, metric=metric)
    return check_motion


#: function -> does it take ``metric=``? (``inspect.signature`` costs about 0.5 ms
#: per plan on a wrapped method; the answer never changes for a function). Weak
#: keys: a cached function is not kept alive.
_TAKES_METRIC: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _takes_metric(fn) -> bool:
    import inspect

    key = getattr(fn, "__func__", fn)
    try:
        found = _TAKES_METRIC.get(key)
    except TypeError:  # not weakly referenceable, or unhashable
        key, found = None, None
    if found is None:
        try:
            found = "metric" in inspect.signature(fn).parameters
        except (TypeError, ValueError):
            found = False
        if key is not None:
            try:
                _TAKES_METRIC[key] = found
            except TypeError:
                pass
    return found


class PathLengthObjective(ob.OptimizationObjective):
    """Path length under the space's own distance, as a Python objective.

    ``motionCost = si.distance``, ``stateCost = 0``. OMPL's built-in
    ``PathLengthOptimizationObjective`` asks for an informed sampler that
    supports only plain RealVector, SE2 and SE3 spaces; this one makes BIT*,
    AORRTC, Informed RRT* and SORRT* fall back to rejection sampling, at the
    price of one Python call per cost evaluation.
    """

    def __init__(self, si: ob.SpaceInformation) -> None:
        super().__init__(si)
        self._distance = si.distance

    def stateCost(self, s):
        return ob.Cost(0.0)

    def motionCost(self, s1, s2):
        return ob.Cost(self._distance(s1, s2))

    def motionCostHeuristic(self, s1, s2):
        return ob.Cost(self._distance(s1, s2))


class CoordinateProjection(ob.ProjectionEvaluator):
    """Project a state onto (up to) three of its coordinates, for KPIECE.

    Translation coordinates come first, then angles, then the rest; quaternion
    components are used only if nothing else exists. Cell sizes are 1/20 of each
    coordinate's extent (2π for an angle).

    The state is read through sub-state accessors that close over integers
    only: OMPL's space owns this evaluator, so a reference back to the space
    would be a cycle through C++ that Python can never collect.
    """

    def __init__(self, ospace: OmplSpace, max_dim: int = 3) -> None:
        super().__init__(ospace.space)
        chosen = _projection_coordinates(ospace)[:max_dim]
        self._getters = tuple(g for g, _ in chosen)
        self._dim = len(chosen)
        for i, (_, ext) in enumerate(chosen):
            self.setCellSizes(i, max(ext, 1e-6) / 20.0)

    def getDimension(self) -> int:
        return self._dim

    def defaultCellSizes(self) -> None:
        pass

    def project(self, state, projection) -> None:
        for k, get in enumerate(self._getters):
            projection[k] = get(state)


def _projection_coordinates(ospace: OmplSpace) -> list[tuple[Callable, float]]:
    """(getter, extent) pairs for :class:`CoordinateProjection`, in preference order:
    each component's projection axes (``Spec.projection_axes``)."""
    return ospace.spec.projection_axes(ospace.metric == "naive")


class RobotValidityChecker(ob.StateValidityChecker):
    """An ``ob.StateValidityChecker`` around a robot checker, for hand-built OMPL setups.

    ``isValid`` converts the state and calls ``checker.is_valid``; ``clearance``
    calls ``checker.clearance`` (negative in collision). :func:`~cspace_ompl.plan`
    does the same through a plain callable; use this class when you build an
    ``og.SimpleSetup`` yourself and want OMPL's clearance queries answered too.
    Pair it with :class:`EdgeValidator` (``si.setMotionValidator``) for one Python
    call per edge.
    """

    def __init__(self, si: ob.SpaceInformation, ospace: OmplSpace, checker) -> None:
        super().__init__(si)
        self.ospace = ospace
        self.checker = checker

    def isValid(self, state) -> bool:
        return bool(self.checker.is_valid(self.ospace.config_from_state(state)))

    def clearance(self, state) -> float:
        return float(self.checker.clearance(self.ospace.config_from_state(state)))
