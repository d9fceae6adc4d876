"""The planner registry: name → how to build it and what it needs.

Adding a planner is one line in :data:`PLANNERS` (or one call to
:func:`register_planner`). The flags say what :func:`~cspace_ompl.plan` must
provide and promise:

* ``deterministic`` -- single-threaded and stops at its first solution, so a
  fixed seed gives the same path (RRT, RRTConnect, the KPIECE family, FMT,
  BFMT). PRM/PRMstar grow their roadmap in a second thread, and the anytime
  optimisers (RRT*, BIT*, ...) keep improving until the time limit, so their
  result depends on wall time: they are *not* deterministic.
* ``anytime`` -- an optimising planner that uses the whole time budget.
* ``projection`` -- needs a projection evaluator (KPIECE family).
* ``multithreaded`` -- calls back from a second thread (PRM family).
* ``cutoff_safe`` -- builds only on "valid" answers, so answering "invalid"
  to checks made after the time limit cannot make it return a bad path.
* ``informed`` -- uses informed sampling, which OMPL supports only on plain
  RealVector/SE2/SE3 spaces; on our compound spaces it gets a Python
  path-length objective so that OMPL falls back to rejection sampling.
* ``uniform_only`` -- draws states only with ``sampleUniform`` (RRT,
  RRTConnect), so it plans in the cheaper interval layout of
  :class:`~cspace_ompl.spaces.OmplSpace` (``TimeStateSpace`` intervals: the same
  metric, interpolation and draws, the same tree for a seed, a third less of
  OMPL's own time on a 7-DoF arm).
* ``reversible`` -- its two trees are alike and it takes every start state as
  a root (RRTConnect), so a goal region (pose goal, constraints, alternatives) is
  planned backwards, from several goal roots to the start (:mod:`._forest`).
* ``solver`` -- a planner of this project's own, not OMPL's: ``factory(si)``
  returns an object holding its parameters (set through ``set<Name>`` setters,
  as OMPL's), and ``solver(query, ss, ospace, checks)`` runs in place of OMPL's
  ``solve`` on the query ``plan()`` prepared (``CompiledRRTConnect``,
  :mod:`._rrtc`); ``warm_up()`` compiles or loads its kernels before the time
  limit starts. OMPL's planners stay the default.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..errors import PlanningError

__all__ = ["PLANNERS", "PlannerInfo", "get_planner", "planner_names", "register_planner"]


@dataclass(frozen=True)
class PlannerInfo:
    """How to build one planner and what it needs."""

    name: str
    factory: Callable  # (SpaceInformation) -> ompl Planner
    deterministic: bool = False
    anytime: bool = False
    projection: bool = False
    informed: bool = False
    multithreaded: bool = False
    cutoff_safe: bool = False
    uniform_only: bool = False  # draws only sampleUniform: the cheaper interval layout
    reversible: bool = False  # goal regions are planned backwards from their roots
    solver: Callable | None = None  # our own planner: runs instead of OMPL's solve()
    warm_up: Callable | None = None  # compiles (or loads) its kernels before the clock starts


def _own_rrtc(si):
    from ._rrtc import CompiledRRTConnect

    return CompiledRRTConnect(si)


def _own_rrtc_solve(q, ss, ospace, checks):
    from ._rrtc import solve

    return solve(q, ss, ospace, checks)


def _own_rrtc_warm_up():
    from ._rrtc import warm_up

    warm_up()


def _og(cls_name: str) -> Callable:
    def factory(si):
        from .._ompl import og

        return getattr(og, cls_name)(si)

    return factory


PLANNERS: dict[str, PlannerInfo] = {
    "RRT": PlannerInfo("RRT", _og("RRT"), deterministic=True, cutoff_safe=True, uniform_only=True),
    "RRTConnect": PlannerInfo(
        "RRTConnect",
        _og("RRTConnect"),
        deterministic=True,
        cutoff_safe=True,
        uniform_only=True,
        reversible=True,
    ),
    # this project's own RRTConnect (balanced trees, compiled nearest neighbours)
    "CompiledRRTConnect": PlannerInfo(
        "CompiledRRTConnect",
        _own_rrtc,
        deterministic=True,
        cutoff_safe=True,
        solver=_own_rrtc_solve,
        warm_up=_own_rrtc_warm_up,
    ),
    "KPIECE1": PlannerInfo(
        "KPIECE1", _og("KPIECE1"), deterministic=True, projection=True, cutoff_safe=True
    ),
    "BKPIECE1": PlannerInfo(
        "BKPIECE1", _og("BKPIECE1"), deterministic=True, projection=True, cutoff_safe=True
    ),
    "LBKPIECE1": PlannerInfo(
        "LBKPIECE1", _og("LBKPIECE1"), deterministic=True, projection=True, cutoff_safe=True
    ),
    "FMT": PlannerInfo("FMT", _og("FMT"), deterministic=True),
    "BFMT": PlannerInfo("BFMT", _og("BFMT"), deterministic=True),
    "PRM": PlannerInfo("PRM", _og("PRM"), multithreaded=True, cutoff_safe=True),
    "PRMstar": PlannerInfo("PRMstar", _og("PRMstar"), anytime=True, multithreaded=True),
    "RRTstar": PlannerInfo("RRTstar", _og("RRTstar"), anytime=True),
    "InformedRRTstar": PlannerInfo(
        "InformedRRTstar", _og("InformedRRTstar"), anytime=True, informed=True
    ),
    "SORRTstar": PlannerInfo("SORRTstar", _og("SORRTstar"), anytime=True, informed=True),
    "BITstar": PlannerInfo("BITstar", _og("BITstar"), anytime=True, informed=True),
    "AORRTC": PlannerInfo("AORRTC", _og("AORRTC"), anytime=True, informed=True),
}


def register_planner(name: str, factory: Callable, **flags) -> PlannerInfo:
    """Register (or replace) a planner: ``factory(si)`` returns an OMPL planner."""
    if not isinstance(name, str) or not name.isidentifier():
        raise PlanningError(
            f"planner name {name!r} is not a name", hint="give an identifier such as 'MyRRT'"
        )
    if not callable(factory):
        raise PlanningError(
            f"planner factory for {name!r} is not callable",
            hint="give a function (SpaceInformation) -> OMPL planner",
        )
    info = PlannerInfo(name, factory, **flags)
    PLANNERS[name] = info
    return info


def planner_names() -> list[str]:
    """Registered planner names, sorted."""
    return sorted(PLANNERS)


def get_planner(name: str) -> PlannerInfo:
    """Look a planner up by name (case-insensitive); unknown names list the valid ones."""
    if not isinstance(name, str):
        raise PlanningError(f"planner name {name!r} is not a string", hint="give a planner name")
    if name in PLANNERS:
        return PLANNERS[name]
    by_lower = {k.lower(): v for k, v in PLANNERS.items()}
    if isinstance(name, str) and name.lower() in by_lower:
        return by_lower[name.lower()]
    raise PlanningError(
        f"unknown planner {name!r}",
        hint=f"use one of {', '.join(planner_names())}",
    )
