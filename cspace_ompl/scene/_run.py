"""Running problems: result rows, error rows and the ``expect`` contract.

Shared by the ``plan`` command and the regression tests, so both judge a
scene the same way.
"""

from __future__ import annotations

import math
from typing import Any

from .._checks import check_instance, check_mapping, check_str
from ..errors import CspaceError

__all__ = [
    "FRACTION_SLACK",
    "cartesian_row",
    "cartesian_skip_note",
    "check_cartesian_expect",
    "check_expect",
    "effective_expect",
    "error_row",
    "result_row",
]

#: How far a Cartesian query's fraction may be from its ``expect.fraction``.
FRACTION_SLACK = 0.01


def result_row(problem: str, query: str, res) -> dict[str, Any]:
    """The JSON row of one planned query (keys of the ``plan --json`` contract)."""
    from ..planning import PlanResult

    check_str(problem, "problem")
    if query is not None:
        check_str(query, "query")
    d = check_instance(res, PlanResult, "res").to_dict()
    return {
        "problem": problem,
        "query": query,
        "solved": d["solved"],
        "exact": d["exact"],
        "approximate": d["approximate"],
        "status": d["status"],
        "planner": d["planner"],
        "metric": d["metric"],
        "seed": d["seed"],
        "plan_time_s": d["plan_time_s"],
        "simplify_time_s": d["simplify_time_s"],
        "total_time_s": d["total_time_s"],
        "joint_names": d["joint_names"],
        "path": d["path"],
        "length": d["length"],
        "validity_checks": d["validity_checks"],
        "motion_checks": d["motion_checks"],
        # pose goals (planning/_goals.py): the goal state reached and its pose error
        **{k: d[k] for k in ("goal_state", "pose_error") if k in d},
    }


def cartesian_row(problem: str, query: str, res) -> dict[str, Any]:
    """The JSON row of one Cartesian path (``cspace-ompl cartesian --json``), the same
    for scene queries and MoveIt requests: the group's joints, one row per state, the
    fraction achieved, why it stopped (null when it did not) and the end's pose error
    against the last waypoint."""
    return {
        "problem": problem,
        "query": query,
        "link": res.link,
        "joint_names": list(res.columns),
        "path": [[float(x) for x in row] for row in res.path],
        "fraction": float(res.fraction),
        "stop_reason": res.stop_reason,
        "pose_error": dict(res.pose_error),
        "solved": bool(res.solved),
        "length": float(res.length),
        "time_s": float(res.total_time_s),
    }


def cartesian_skip_note(problem: str, names, tool: str) -> str | None:
    """The one line ``plan``, ``compare``, ``bench`` and ``perf`` print for a scene's
    ``cartesian:`` queries (their ``names``), which they do not run (None when there
    are none)."""
    names = list(names)
    if not names:
        return None
    return (
        f"cspace-ompl: {tool}: {problem}: skipping {len(names)} cartesian "
        f"quer{'y' if len(names) == 1 else 'ies'} ({', '.join(names)}); run them with "
        f"`cspace-ompl cartesian {problem}`"
    )


def check_cartesian_expect(expect: dict, outcome) -> list[str]:
    """Failures of a Cartesian ``outcome`` (a CartesianResult or a raised error) against
    ``expect``: ``fraction`` within :data:`FRACTION_SLACK`, ``stop_reason`` (null for
    none), ``error`` as in :func:`check_expect`."""
    want_error = expect.get("error")
    if isinstance(outcome, BaseException) or want_error is not None:
        return check_expect({"error": want_error} if want_error else {}, outcome)
    failures = []
    if "fraction" in expect and abs(outcome.fraction - expect["fraction"]) > FRACTION_SLACK:
        failures.append(
            f"expected fraction {expect['fraction']:.3f} (within {FRACTION_SLACK}), got "
            f"{outcome.fraction:.3f} (stop reason {outcome.stop_reason})"
        )
    if "stop_reason" in expect and outcome.stop_reason != expect["stop_reason"]:
        failures.append(f"expected stop reason {expect['stop_reason']}, got {outcome.stop_reason}")
    return failures


def error_row(problem: str, query: str | None, err: BaseException) -> dict[str, Any]:
    """The JSON row of a problem that could not be run."""
    return {
        "problem": problem,
        "query": query,
        "error": str(err),
        "error_type": type(err).__name__,
    }


def effective_expect(scene, query) -> dict:
    """Scene-level expectations overridden by the query's own."""
    from ._model import Query, Scene

    if scene is not None:
        check_instance(scene, Scene, "scene")
    if query is not None:
        check_instance(query, Query, "query")
    out = dict(scene.expect) if scene is not None else {}
    if query is not None:
        out.update(query.expect)
    return out


def check_expect(expect: dict, outcome) -> list[str]:
    """Failures of ``outcome`` (a PlanResult or a raised error) against ``expect``.

    * ``error: NAME`` -- an error whose class name (or any base class name) is
      NAME, or whose message contains NAME, must have been raised;
    * ``solvable: true|false`` -- the query must (not) be solved exactly;
    * ``max_length: L`` -- a solved path must be at most L long under the true metric.
    """
    from ..planning import PlanResult

    check_mapping(expect, "expect", what="a mapping (error, solvable, max_length)")
    check_instance(outcome, (PlanResult, BaseException), "outcome", what="PlanResult or exception")
    failures = []
    want_error = expect.get("error")
    if isinstance(outcome, BaseException):
        if want_error is None:
            failures.append(f"unexpected error: {outcome}")
        elif not _error_matches(outcome, want_error):
            failures.append(
                f"expected error {want_error!r}, got {type(outcome).__name__}: {outcome}"
            )
        return failures
    if want_error is not None:
        failures.append(
            f"expected error {want_error!r}, but planning ran (solved={outcome.solved})"
        )
        return failures
    if "solvable" in expect and outcome.solved != expect["solvable"]:
        failures.append(
            f"expected solvable={expect['solvable']}, got solved={outcome.solved} "
            f"({outcome.status})"
        )
    if "max_length" in expect and outcome.solved:
        if not (outcome.length <= expect["max_length"] + 1e-9):
            failures.append(
                f"path length {outcome.length:.4f} exceeds max_length {expect['max_length']}"
            )
    return failures


def _error_matches(err: BaseException, want: str) -> bool:
    names = {cls.__name__ for cls in type(err).__mro__}
    return (
        want in names
        or want in str(err)
        or (isinstance(err, CspaceError) and want in (err.message or ""))
    )


def finite_or_none(x: float):
    return x if math.isfinite(x) else None
