"""Planner parameters, time limits and seeds, validated before OMPL sees them.

The ompl 2.0 wheel exposes no parameter ranges (``planner.params()`` raises a
``TypeError`` and prints nanobind leak lines, so it is never called), and
OMPL's setters either throw a bare ``RuntimeError`` (FMT's
``radius_multiplier <= 0``) or accept values they cannot use
(``range: -1``, ``border_fraction: 7``). :data:`PARAMETERS` is the table of
what each setter needs, by its snake-case name (the names come from the
setters the wheel binds, listed in each planner's ``printSettings()``):

==================================  ========  =====================================
parameter                           type      valid values
==================================  ========  =====================================
range                               float     >= 0 (0: OMPL picks 20% of the extent)
goal_bias                           float     [0, 1]
balance                             float     >= 0 (CompiledRRTConnect; 0: alternate)
domain_radius                       float     >= 0 (CompiledRRTConnect; 0: off)
border_fraction                     float     (0, 1]
failed_expansion_cell_score_factor  float     (0, 1]
min_valid_path_fraction             float     (0, 1]
radius_multiplier                   float     > 0
free_space_volume                   float     > 0
rewire_factor                       float     > 0
prune_threshold                     float     [0, 1]
prune_threshold_fraction            float     [0, 1]
num_samples                         int       1 .. 10,000,000
samples_per_batch                   int       1 .. 10,000,000
batch_size                          int       1 .. 10,000,000
max_nearest_neighbors               int       1 .. 100,000
num_sampling_attempts               int       1 .. 100,000
(every other setter)                bool      true or false
==================================  ========  =====================================

NaN, infinities, booleans given for numbers and numbers given for booleans
are refused everywhere, with the parameter, the planner and the valid range.
"""

from __future__ import annotations

import math
import numbers
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .._limits import OMPL_TIME_CEILING_S, get_limit, limit_hint
from ..errors import PlanningError

__all__ = ["PARAMETERS", "check_arguments", "check_params", "check_seed", "check_time"]


@dataclass(frozen=True)
class Param:
    """One setter's constraint: ``kind`` is "float", "int" or "bool"."""

    kind: str
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False

    def describe(self) -> str:
        if self.kind == "bool":
            return "true or false"
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        hi = "inf" if math.isinf(self.hi) else f"{self.hi:g}"
        what = "an integer" if self.kind == "int" else "a number"
        return f"{what} in {left}{self.lo:g}, {hi}{right}"

    def admits(self, x: float) -> bool:
        above = x > self.lo if self.lo_open else x >= self.lo
        below = x < self.hi if self.hi_open else x <= self.hi
        return above and below


_FRACTION = Param("float", 0.0, 1.0, lo_open=True)
_UNIT = Param("float", 0.0, 1.0)
_POSITIVE = Param("float", 0.0, lo_open=True)
_COUNT = Param("int", 1, 10_000_000)
_SMALL_COUNT = Param("int", 1, 100_000)

#: Constraint of every planner parameter, by snake-case setter name.
PARAMETERS: dict[str, Param] = {
    "range": Param("float", 0.0),
    "goal_bias": _UNIT,
    "balance": Param("float", 0.0),
    "domain_radius": Param("float", 0.0),
    "border_fraction": _FRACTION,
    "failed_expansion_cell_score_factor": _FRACTION,
    "min_valid_path_fraction": _FRACTION,
    "radius_multiplier": _POSITIVE,
    "free_space_volume": _POSITIVE,
    "rewire_factor": _POSITIVE,
    "prune_threshold": _UNIT,
    "prune_threshold_fraction": _UNIT,
    "num_samples": _COUNT,
    "samples_per_batch": _COUNT,
    "batch_size": _COUNT,
    "max_nearest_neighbors": _SMALL_COUNT,
    "num_sampling_attempts": _SMALL_COUNT,
}

#: Setters of the registered planners that take a bool (from the 2.0 wheel's bindings).
BOOL_PARAMETERS = {
    "intermediate_states",
    "cache_cc",
    "extended_fmt",
    "heuristics",
    "nearest_k",
    "admissible_cost_to_come",
    "delay_cc",
    "focus_search",
    "informed_sampling",
    "k_nearest",
    "new_state_rejection",
    "ordered_sampling",
    "pruned_measure",
    "sample_rejection",
    "tree_pruning",
    "consider_approximate_solutions",
    "delay_rewiring_until_initial_solution",
    "drop_samples_on_prune",
    "just_in_time_sampling",
    "pruning",
    "stop_on_soln_improvement",
    "strict_queue_ordering",
    "use_k_nearest",
}

#: Setters that take no value or an OMPL object: not settable from data.
NOT_SETTABLE = {"projection_evaluator", "default_connection_strategy"}

_BOOL = Param("bool")


def check_params(planner: str, params: Any, strict: bool = False) -> dict[str, Any]:
    """Validate planner parameters; return them converted (ints as int, floats as float).

    Names are checked against the planner's setters by the caller; this checks
    the values. A name in neither table passes unchecked unless ``strict``
    (the caller found a setter for it: every setter not in :data:`PARAMETERS`
    takes a bool).

    Raises
    ------
    PlanningError
        A value of the wrong type or out of range, naming the parameter, the
        planner and the valid range.
    """
    if not isinstance(params, Mapping):
        raise PlanningError(
            f"planner parameters must be a mapping, got {type(params).__name__}",
            hint='give e.g. {"range": 0.5}',
        )
    out: dict[str, Any] = {}
    for key, value in params.items():
        if not isinstance(key, str):
            raise PlanningError(
                f"planner {planner}: parameter name {key!r} is not a string",
                hint="name parameters by their snake-case setter, e.g. goal_bias",
            )
        if key in NOT_SETTABLE:
            raise PlanningError(
                f"planner {planner}: parameter {key!r} cannot be set from data",
                hint="leave it out; cspace_ompl sets it itself",
            )
        rule = PARAMETERS.get(key)
        if rule is None and (strict or key in BOOL_PARAMETERS):
            rule = _BOOL
        out[key] = value if rule is None else _check_value(planner, key, value, rule)
    return out


def _check_value(planner: str, key: str, value: Any, rule: Param):
    def bad(why: str) -> PlanningError:
        return PlanningError(
            f"planner {planner}: parameter {key!r} = {_short(value)} {why}",
            element=f"params.{key}",
            hint=f"give {rule.describe()}",
        )

    if rule.kind == "bool":
        if not isinstance(value, bool):
            raise bad("is not true or false")
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise bad("is not a number")
    if rule.kind == "int":
        if isinstance(value, float) and not value.is_integer():
            raise bad("is not an integer")
        if not (isinstance(value, numbers.Integral) or math.isfinite(value)):
            raise bad("is not finite")
        x = int(value)
    else:
        x = float(value)
        if not math.isfinite(x):
            raise bad("is not finite")
    if not rule.admits(x):
        raise bad("is out of range")
    return x


def _short(value) -> str:
    text = repr(value) if not isinstance(value, int) or abs(value) < 10**30 else "a huge integer"
    return text if len(text) <= 40 else text[:37] + "..."


def check_time(time: Any, what: str = "time limit") -> float:
    """A planning time limit in seconds: finite and positive, clamped to ``max_time_s``.

    A limit above the cap (one hour by default, ``--limit max_time_s=...`` or
    ``CSPACE_OMPL_MAX_TIME_S``) is clamped with one warning: OMPL's clock
    overflows near 9e9 s, and a planner told ``1e308`` stops at once.
    """
    if isinstance(time, bool) or not isinstance(time, numbers.Real):
        raise PlanningError(
            f"{what} {_short(time)} is not a number of seconds", hint="give e.g. time=1.0"
        )
    try:
        t = float(time)
    except OverflowError:
        t = math.inf if time > 0 else -math.inf
    if math.isnan(t) or t <= 0:
        raise PlanningError(
            f"{what} {_short(time)} must be a positive number of seconds",
            hint="give e.g. time=1.0",
        )
    cap = min(get_limit("max_time_s"), OMPL_TIME_CEILING_S)
    if t > cap:
        warnings.warn(
            f"{what} {t:g} s is above the {cap:g} s cap (max_time_s); planning for {cap:g} s "
            f"({limit_hint('max_time_s')})",
            stacklevel=3,
        )
        t = cap
    return t


def check_seed(seed: Any) -> int | None:
    """A seed: ``None`` or an integer within 64 bits (``-2**63 .. 2**64 - 1``); see
    :mod:`cspace_ompl._seeds`, which every seed flag and argument shares."""
    from .._seeds import check_seed as check

    return check(seed, "seed", PlanningError)


#: Smallest checking resolution, as a fraction of the space's extent: finer
#: would make one edge cost more than a million state checks.
MIN_RESOLUTION_FRACTION = 1e-6


def _number(value: Any, what: str, *, positive: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise PlanningError(f"{what} {_short(value)} is not a number", hint=f"give a {what}")
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x) or x < 0 or (positive and x == 0):
        raise PlanningError(
            f"{what} {_short(value)} must be finite and {'> 0' if positive else '>= 0'}",
            hint=f"give a {'positive' if positive else 'non-negative'} number",
        )
    return x


def check_arguments(planner, metric, simplify, goal_tolerance, resolution, params) -> float | None:
    """Type checks of :func:`~cspace_ompl.plan`'s keyword arguments.

    Returns the goal tolerance as a float (or None when not given).
    """
    if not isinstance(planner, str):
        raise PlanningError(
            f"planner must be a name, got {type(planner).__name__}", hint="e.g. planner='RRT'"
        )
    if not isinstance(metric, str):
        raise PlanningError(
            f"metric must be 'wrapped' or 'naive', got {type(metric).__name__}",
            hint="metric='wrapped'",
        )
    if not isinstance(simplify, bool):
        raise PlanningError(
            f"simplify must be True or False, got {_short(simplify)}", hint="simplify=True"
        )
    if resolution is not None:
        _number(resolution, "resolution", positive=True)
    if params is not None:
        check_params(planner, params)  # values now, before any check costs time
    if goal_tolerance is None:
        return None
    return _number(goal_tolerance, "goal tolerance", positive=False)
