"""Dense re-checking of a path: is it really collision-free?

Every waypoint is checked, then every segment at states no farther apart than
``joint_step`` in every coordinate (0.005 rad or m by default) *and* no farther
apart than the checker's workspace resolution, following the planning metric's
interpolation. The first invalid waypoint or segment is reported with the
reason (which link hits what).
"""

from __future__ import annotations

import contextlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._checks import check_instance, check_path, check_sequence, check_str
from ..errors import SceneError

__all__ = ["PathReport", "load_path_document", "metric_of", "path_from_json", "validate_path"]


@dataclass
class PathReport:
    """The verdict of :func:`validate_path`."""

    valid: bool
    waypoints: int
    states_checked: int
    bad_waypoint: int | None = None
    bad_segment: int | None = None
    t: float | None = None
    reason: str | None = None

    def message(self) -> str:
        if self.valid:
            return f"valid: {self.waypoints} waypoints, {self.states_checked} states checked"
        if self.bad_waypoint is not None:
            return f"invalid: waypoint {self.bad_waypoint}: {self.reason}"
        return (
            f"invalid: segment {self.bad_segment} (waypoints {self.bad_segment} -> "
            f"{self.bad_segment + 1}) at t = {self.t:.4f}: {self.reason}"
        )

    def as_dict(self) -> dict:
        return {
            "valid": self.valid,
            "waypoints": self.waypoints,
            "states_checked": self.states_checked,
            "bad_waypoint": self.bad_waypoint,
            "bad_segment": self.bad_segment,
            "t": self.t,
            "reason": self.reason,
            "message": self.message(),
        }


#: Smallest ``joint_step`` (rad or m): finer asks for billions of states per radian.
MIN_JOINT_STEP = 1e-5
#: States interpolated and checked per batch (bounds the scratch memory).
DENSE_BATCH = 50_000


def validate_path(checker, path, metric: str = "wrapped", joint_step: float = 0.005) -> PathReport:
    """Re-check ``path`` (N, d) densely with ``checker`` (a RobotChecker).

    ``joint_step`` must be finite and at least :data:`MIN_JOINT_STEP`; the
    total number of states is counted before any is checked and may not pass
    the ``max_check_states`` limit; segments are checked in batches of at
    most :data:`DENSE_BATCH` states.
    """
    pin = getattr(checker, "pinned", None)  # the world may not change under the re-check
    with pin("validate_path()") if callable(pin) else contextlib.nullcontext():
        return _validate_path(checker, path, metric, joint_step)


def _validate_path(checker, path, metric: str, joint_step: float) -> PathReport:
    from .._ranges import check_state_budget, check_step
    from ..collision import RobotChecker

    check_instance(checker, RobotChecker, "checker")
    check_str(metric, "metric", choices=("wrapped", "naive"))
    joint_step = check_step(joint_step, "joint step", floor=MIN_JOINT_STEP, error=SceneError)
    spec = checker.spec
    try:
        P = np.asarray(path, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise SceneError(
            "the path is not a list of numeric waypoints",
            hint="give a list of waypoints, one list of numbers each",
        ) from None
    if P.ndim != 2 or P.shape[1] != spec.n_coords:
        raise SceneError(
            f"path has shape {P.shape}, expected (N, {spec.n_coords}) for {list(spec.columns)}",
            hint="give one value per planning coordinate",
        )
    if len(P) == 0:
        raise SceneError("the path has no waypoints", hint="give at least one waypoint")
    if not np.all(np.isfinite(P)):
        bad = int(np.nonzero(~np.all(np.isfinite(P), axis=1))[0][0])
        return PathReport(False, len(P), 0, bad_waypoint=bad, reason="NaN or infinity")
    ok = checker.is_valid_batch(P)
    states = len(P)
    if not ok.all():
        i = int(np.nonzero(~ok)[0][0])
        return PathReport(
            False, len(P), states, bad_waypoint=i, reason=checker.explain(P[i]) or "invalid"
        )
    counts = []
    for i in range(len(P) - 1):
        a, b = P[i], P[i + 1]
        coord = float(np.max(np.abs(_steps(spec, a, b, metric))))
        work = checker.motion_bound(a, b, metric) / checker.resolution
        counts.append(max(1, math.ceil(max(coord / joint_step, work))))
    check_state_budget(len(P) + sum(counts), "the dense re-check of this path")
    for i, n in enumerate(counts):
        a, b = P[i], P[i + 1]
        for first in range(1, n + 1, DENSE_BATCH):
            ts = np.arange(first, min(first + DENSE_BATCH, n + 1)) / n
            dense = spec.interpolate(a, b, ts, metric).reshape(len(ts), -1)
            states += len(ts)
            good = checker.is_valid_batch(dense)
            if not good.all():
                k = int(np.nonzero(~good)[0][0])
                return PathReport(
                    False,
                    len(P),
                    states,
                    bad_segment=i,
                    t=float(ts[k]),
                    reason=checker.explain(dense[k]) or "invalid",
                )
    return PathReport(True, len(P), states)


def _steps(spec, a, b, metric):
    """Per-coordinate change from a to b under the metric (angles the way it interpolates)."""
    from ..topology import naive_angle, signed_arc, wrap

    d = b - a
    mask = spec.wrapped_mask
    if metric == "wrapped":
        d[mask] = signed_arc(wrap(a[mask]), wrap(b[mask]))
    else:
        d[mask] = np.asarray(naive_angle(b[mask])) - np.asarray(naive_angle(a[mask]))
    return d


def path_from_json(path: str | os.PathLike[str], columns, query: str | None = None) -> np.ndarray:
    """Read a path file: a ``plan --json`` row (or a list of rows), ``{"path": ...}``
    with optional ``joint_names``, or a bare list of waypoints.

    With ``joint_names`` the columns are reordered to ``columns``; a missing
    column is an error.
    """
    p = check_path(path, "path")
    columns = check_sequence(columns, "columns", what="joint names")
    for c in columns:
        check_str(c, "a column name")
    if query is not None:
        check_str(query, "query")
    data = load_path_document(p)
    if isinstance(data, list) and data and isinstance(data[0], dict):
        if not all(isinstance(r, dict) for r in data):
            raise SceneError(
                "a list of rows holds something that is not a JSON object",
                file=p,
                hint="give plan --json rows (objects), or a list of waypoints",
            )
        rows = [r for r in data if query is None or r.get("query") == query]
        rows = [r for r in rows if "path" in r]
        if not rows:
            raise SceneError(
                "no row with a path" + (f" for query '{query}'" if query else ""),
                file=p,
                hint="pick the query with --query, or give a file with a path",
            )
        data = rows[0]
    names = None
    if isinstance(data, dict):
        if "path" not in data:
            raise SceneError(
                "the JSON object has no 'path'",
                file=p,
                hint='give {"joint_names": [...], "path": [[...], ...]}',
            )
        names = data.get("joint_names")
        data = data["path"]
    try:
        arr = np.asarray(data, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise SceneError(
            "the path is not a list of numeric waypoints",
            file=p,
            hint="give a list of waypoints, one list of numbers each",
        ) from None
    if arr.ndim != 2:
        raise SceneError(
            f"the path has shape {arr.shape}, expected (N, d)",
            file=p,
            hint="give a list of waypoints, one list of numbers each",
        )
    if names is not None:
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise SceneError(
                "joint_names must be a list of strings",
                file=p,
                element="joint_names",
                hint=f"give the column names, e.g. {list(columns)}",
            )
        if len(names) != arr.shape[1]:
            raise SceneError(
                f"{len(names)} joint_names but {arr.shape[1]} columns",
                file=p,
                hint="give one joint name per column",
            )
        missing = [c for c in columns if c not in names]
        if missing:
            raise SceneError(
                f"the path has no column for {', '.join(missing)}",
                file=p,
                element="joint_names",
                hint=f"expected columns {list(columns)}",
            )
        arr = arr[:, [names.index(c) for c in columns]]
    return arr


def load_path_document(path: str | os.PathLike[str]):
    """The parsed JSON (or JSON lines) of a path file, through the bounded readers.

    A regular UTF-8 file under ``max_json_mb``, nested at most ``max_depth``
    deep, with integers of at most ``max_int_digits`` digits.
    """
    from .._readers import decode_utf8, read_bounded
    from .._yaml import load_json

    p = Path(path)
    data = read_bounded(p, kind="path file", limit="max_json_mb", error=SceneError)
    return load_json(decode_utf8(data, p, "path file", SceneError), p, SceneError)


def metric_of(document) -> str:
    """The metric a ``plan --json`` row (or its first row) was planned in; else wrapped."""
    row = document[0] if isinstance(document, list) and document else document
    metric = row.get("metric", "wrapped") if isinstance(row, dict) else "wrapped"
    return metric if metric in ("wrapped", "naive") else "wrapped"
