"""Wrapped against naive: a paired sweep of planning runs, and its statistics.

A sweep is a list of *tasks*, one per (scene, query, planner, metric, run).
Every task carries its own seed,

.. math:: s = \\mathrm{sha256}(s_0 \\,|\\, \\text{scene} \\,|\\, \\text{query}
          \\,|\\, \\text{planner} \\,|\\, \\text{run})[0{:}4] \\text{ as uint32},

which does not depend on the metric, so run ``k`` of the wrapped planner and run
``k`` of its naive twin start from the same random stream (a *paired* design),
and which does not depend on the executor either: a deterministic planner
(RRT, RRTConnect, ...) gives the same row whether the sweep runs serially, in a
process pool or on a Dask cluster (only the wall-time fields differ).

:func:`run_task` is the unit of work. It takes plain data (a scene path, names
and numbers), so it can run in another process or on another machine; each
process keeps the scenes it loaded. :func:`summarize` and :func:`paired_ratios`
turn rows into the tables of the report.

Row fields (one dict per task)
------------------------------
``scene, query, planner, metric, run, seed`` -- what was run;
``solved`` -- an exact solution was found (approximate ones count as unsolved);
``length`` -- the **true** (wrapped-metric) length of the motion actually traced
(a naive plan is measured along the long way it sweeps), ``None`` if unsolved;
``time_s, plan_time_s, simplify_time_s`` -- wall times (``time_s`` is the total);
``validity_checks, motion_checks`` -- state and edge checks made;
``duration_s`` -- the execution time of the path, timed by TOPP-RA with the
blended, re-checked timing of :func:`~cspace_ompl.planning.retime` (a naive plan
is timed along the long way it sweeps); limits from the URDF and the scene's
``planner.trajectory``, else :data:`DURATION_DEFAULTS`; ``None`` if unsolved or
untimeable;
``duration_error`` -- ``None``, or why a solved path has no ``duration_s`` (a
naive SE(3) plan: its roll-pitch-yaw interpolation is no rigid motion, so it is
not timed; a timed motion that failed its re-check);
``long_way`` -- some angle column's net displacement along the path exceeds π
(see :func:`long_way`), ``None`` if unsolved;
``error`` -- ``None``, or the message of an error that stopped the run;
``internal`` -- ``True`` when that error is a bug of cspace_ompl (an exception
that is not a :class:`~cspace_ompl.errors.CspaceError`), else ``False``.

No run ends a sweep: :func:`run_task` turns every failure into its row.
"""

from __future__ import annotations

import hashlib
import math
import os
import threading
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from .._seeds import rng_from_seed

__all__ = [
    "DURATION_DEFAULTS",
    "LONG_WAY_RESOLUTION",
    "ROW_KEYS",
    "TIMING_KEYS",
    "check_queries",
    "derive_seed",
    "failed_row",
    "internal_error_message",
    "long_way",
    "make_tasks",
    "paired_ratios",
    "run_task",
    "summarize",
    "trajectory_duration",
]

#: Keys of a row, in order.
ROW_KEYS = (
    "scene",
    "query",
    "planner",
    "metric",
    "run",
    "seed",
    "solved",
    "length",
    "duration_s",
    "duration_error",
    "time_s",
    "plan_time_s",
    "simplify_time_s",
    "validity_checks",
    "motion_checks",
    "long_way",
    "error",
    "internal",
)

#: Row keys that depend on wall time (everything else is reproducible).
TIMING_KEYS = ("time_s", "plan_time_s", "simplify_time_s")

#: Step (planning-metric distance) of the densified path :func:`long_way` unwraps.
LONG_WAY_RESOLUTION = 0.05

METRICS = ("wrapped", "naive")

#: (velocity, acceleration) limits for ``duration_s`` where the robot and the scene give
#: none: rad/s or m/s, rad/s² or m/s².
DURATION_DEFAULTS = (1.0, 2.0)

# Per-process cache of loaded scenes, keyed by absolute path. Scenes hold FCL
# objects and numpy arrays only (no OMPL objects), so keeping them in a module
# global does not make nanobind report leaks at exit.
_SCENES: dict[str, Any] = {}
_MODELS: list = []
# One task at a time per process: OMPL's RNG seed is process-global, and a Dask
# worker may run several tasks in threads of one process.
_TASK_LOCK = threading.Lock()


def derive_seed(seed0: int, scene: str, query: str, planner: str, run: int) -> int:
    """The seed of one paired run: the first 4 bytes of a SHA-256, as uint32.

    The metric is deliberately not part of the key, so a wrapped run and its
    naive twin share their seed.
    """
    key = f"{int(seed0)}|{scene}|{query}|{planner}|{int(run)}".encode()
    return int.from_bytes(hashlib.sha256(key).digest()[:4], "big")


def make_tasks(
    scenes: Sequence[tuple[str, Any]],
    planners: Sequence[str],
    runs: int,
    time: float,
    seed0: int,
    *,
    simplify: bool = True,
    metrics: Sequence[str] = METRICS,
) -> list[dict[str, Any]]:
    """All tasks of a sweep, as keyword dicts for :func:`run_task`.

    Parameters
    ----------
    scenes : sequence of (path, Scene)
        Scene files and the scenes loaded from them (for names and queries).
    planners : sequence of str
        Registered planner names.
    runs : int
        Runs per (scene, query, planner, metric).
    time : float
        Seconds per run, planning plus simplification.
    seed0 : int
        The sweep seed every task seed is derived from (:func:`derive_seed`).

    Returns
    -------
    list of dict
        Ordered by scene, query, planner, metric, run:
        ``len = Σ_scenes queries × planners × metrics × runs``.
    """
    tasks = []
    for path, scene in scenes:
        for q in scene.queries:
            for planner in planners:
                for metric in metrics:
                    for run in range(runs):
                        tasks.append(
                            dict(
                                scene_path=os.path.abspath(path),
                                query=q.name,
                                planner=planner,
                                metric=metric,
                                run=run,
                                seed=derive_seed(seed0, scene.name, q.name, planner, run),
                                time=float(time),
                                simplify=simplify,
                            )
                        )
    return tasks


def _scene(path: str):
    scene = _SCENES.get(path)
    if scene is None:
        from ..scene import ModelCache, load_scene

        if not _MODELS:
            _MODELS.append(ModelCache())
        scene = load_scene(path, cache=_MODELS[0])
        _warm_up(scene)
        _SCENES[path] = scene
    return scene


def _warm_up(scene) -> None:
    """Pay one-off costs before any run is timed: OMPL's import and the checker's
    first calls (compiled kernels are loaded on first use, about 0.5 s)."""
    from .. import _ompl  # noqa: F401
    from ..planning import _callbacks  # noqa: F401

    if not scene.queries:
        return
    q = scene.queries[0]
    try:
        scene.checker.is_valid(q.start)
        for metric in METRICS:
            scene.checker.check_motion(q.start, q.goal, metric=metric)
    except Exception:  # a bad query is reported by its own runs
        pass


def require_joint_goal(scene, query, tool: str, hint: str) -> None:
    """Refuse a query whose goal is not one configuration (a pose goal, alternatives)
    or that has a path constraint, for tools that drive OMPL with a plain
    ``GoalState`` (``bench``) or compare checkers on joint goals (``perf``).

    Raises
    ------
    SceneError
        Naming the scene file, the query and what to use instead.
    """
    from ..errors import SceneError
    from ..planning._goals import is_goal_object

    what = None
    if is_goal_object(query.goal):
        what = "a pose goal or alternative goals"
    elif getattr(query, "path_constraint", None) is not None:
        what = "a path constraint"
    if what is not None:
        raise SceneError(
            f"{tool} plans joint-space goals only, and query '{query.name}' of scene "
            f"'{scene.name}' has {what}",
            file=scene.file,
            element=f"queries.{query.name}",
            hint=hint,
        )


def check_queries(scenes: Sequence[tuple[str, Any]], tool: str, joint_goals_only: bool = False):
    """Refuse, before a sweep starts, every query that no run of it could plan.

    The start, and a goal that is one configuration, must lie in the bounds and
    be valid under the scene's checker (``plan`` would refuse them in every
    run). With ``joint_goals_only`` (``bench``), pose goals, alternative goals
    and path constraints are refused too (:func:`require_joint_goal`).

    Raises
    ------
    SceneError, InputError
        Naming the scene file, the query, the configuration and the fix.
    """
    from ..errors import InputError, SceneError
    from ..planning._goals import is_goal_object

    for path, scene in scenes:
        for q in scene.queries:
            if joint_goals_only:
                require_joint_goal(scene, q, tool, "plan it with `cspace-ompl compare` or `plan`")
            ends = [("start", q.start)]
            if not is_goal_object(q.goal):
                ends.append(("goal", q.goal))
            for what, conf in ends:
                where = f"queries.{q.name}.{what}"
                try:
                    qn = scene.spec.check_config(conf, what)
                except InputError as exc:
                    raise exc.relocate(file=path, element=where, kind=SceneError) from None
                if not scene.checker.is_valid(qn):
                    explain = getattr(scene.checker, "explain", None)
                    detail = explain(qn) if callable(explain) else None
                    raise SceneError(
                        f"the {what} of query '{q.name}' is invalid"
                        + (f": {detail}" if detail else "")
                        + ", so every run of it would fail",
                        file=path,
                        element=where,
                        hint=f"choose a collision-free {what} inside the bounds; {tool} checks "
                        "every query before the sweep starts",
                    )


def long_way(spec, path: np.ndarray, metric: str, resolution: float = LONG_WAY_RESOLUTION) -> bool:
    """Did the motion turn some angle by more than π, net?

    The path is densified with its own metric's interpolation (the naive twin
    sweeps through ``[0, 2π)``, the wrapped planner takes geodesics), unwrapped,
    and for every wrapped column ``j``

    .. math:: \\Delta_j = \\theta_j(\\text{end}) - \\theta_j(\\text{start})

    is the net turn. The answer is ``max_j |Δ_j| > π``: a net turn above π is
    longer than the short way between the same two angles, i.e. the long way
    round. SE(3) rotations have no angle column and are not counted.

    Parameters
    ----------
    spec : Spec
    path : ndarray, shape (N, d)
    metric : {"wrapped", "naive"}
    resolution : float
        Densification step in the planning metric's distance.
    """
    mask = spec.wrapped_mask
    if not mask.any() or len(path) < 2:
        return False
    dense = spec.unwrap(spec.densify(path, resolution, metric))
    net = dense[-1, mask] - dense[0, mask]
    return bool(np.max(np.abs(net)) > np.pi + 1e-9)


def trajectory_duration(scene, res) -> tuple[float | None, str | None]:
    """Seconds the solved path takes to execute (see ``duration_s``), and why not.

    Returns
    -------
    duration : float or None
        ``None`` if the run is unsolved or its path cannot be timed.
    reason : str or None
        ``None`` unless a solved path could not be timed: the message of the
        :class:`~cspace_ompl.errors.CspaceError` that refused it (a naive SE(3)
        plan, a timed motion that failed its re-check, a limit missing). Any
        other exception is a bug and propagates.
    """
    from ..errors import CspaceError
    from ..planning._limits import fallback_limits

    if not res.solved:
        return None, None
    v, a = DURATION_DEFAULTS
    try:
        limits = fallback_limits(scene.spec, scene.model, res.metric, v, a)
        if getattr(scene.planner, "trajectory", None) is not None:
            limits.append(scene.planner.trajectory)
        return float(res.trajectory(limits=limits).duration), None
    except CspaceError as exc:
        return None, str(exc)


def internal_error_message(exc: BaseException) -> str:
    """One line for an exception that is a bug of ours: its type, its message and
    the innermost frame of cspace_ompl it came from (the row keeps no traceback)."""
    text = " ".join(str(exc).split())
    if len(text) > 300:
        text = text[:297] + "..."
    return (
        f"internal error: {type(exc).__name__}: {text}{error_location(exc)} "
        "(a bug in cspace_ompl: please report it with the scene and this row)"
    )


def error_location(exc: BaseException) -> str:
    """`` at cspace_ompl/FILE.py:LINE in FUNCTION``: the innermost frame of this package
    in the exception's traceback, or ``""``."""
    import traceback

    frames = [f for f in traceback.extract_tb(exc.__traceback__) if "cspace_ompl" in f.filename]
    if not frames:
        return ""
    f = frames[-1]
    return f" at {f.filename[f.filename.rfind('cspace_ompl') :]}:{f.lineno} in {f.name}"


def _empty_row(scene: str, query: str, planner: str, metric: str, run: int, seed: int) -> dict:
    row = dict.fromkeys(ROW_KEYS)
    row.update(scene=scene, query=query, planner=planner, metric=metric, run=run, seed=seed)
    row["solved"] = False
    row["internal"] = False
    return row


def failed_row(task: dict, exc: BaseException) -> dict[str, Any]:
    """The row of a task whose call failed outside :func:`run_task` (a task lost on a
    Dask worker, say): an internal error, so the sweep keeps a row for it."""
    name = os.path.splitext(os.path.basename(str(task.get("scene_path", "?"))))[0]
    row = _empty_row(
        name,
        task.get("query"),
        task.get("planner"),
        task.get("metric"),
        task.get("run"),
        task.get("seed"),
    )
    row["error"] = internal_error_message(exc)
    row["internal"] = True
    return row


def run_task(
    scene_path: str,
    query: str,
    planner: str,
    metric: str,
    *,
    run: int,
    seed: int,
    time: float,
    simplify: bool = True,
    keep_path: bool = False,
) -> dict[str, Any]:
    """Plan one (scene, query, planner, metric, run) and return its row.

    Safe to call from any process or thread: scenes are cached per process and
    tasks of one process run one at a time. Every failure comes back in the row,
    never as an exception, so one bad task cannot sink a sweep: a path that
    cannot be timed in ``duration_error``; a :class:`~cspace_ompl.errors.CspaceError`
    (a scene that fails to load on this machine, a refused query) in ``error``;
    any other exception (our bug) in ``error`` with ``internal: True``. Only
    ``KeyboardInterrupt`` and ``SystemExit`` propagate.

    Parameters
    ----------
    scene_path : str
        Path of the scene file (absolute, or relative to this process's cwd).
    query, planner, metric : str
    run, seed : int
    time : float
        Seconds for planning plus simplification.
    simplify : bool
    keep_path : bool
        Add ``row["path"]`` (waypoints, list of lists) for figures.

    Returns
    -------
    dict
        The fields listed in the module docstring (:data:`ROW_KEYS`).
    """
    from ..errors import CspaceError

    with _TASK_LOCK:
        name = os.path.splitext(os.path.basename(scene_path))[0]
        row = _empty_row(name, query, planner, metric, run, seed)
        try:
            _plan_into(
                row,
                scene_path,
                query,
                planner=planner,
                metric=metric,
                seed=seed,
                time=time,
                simplify=simplify,
                keep_path=keep_path,
            )
        except CspaceError as exc:  # the run's own failure: a reason, not a bug
            row["error"] = str(exc)
        except Exception as exc:  # a bug of ours: a row that says so, and the sweep goes on
            row["error"] = internal_error_message(exc)
            row["internal"] = True
        return row


def _plan_into(row, scene_path, query, *, planner, metric, seed, time, simplify, keep_path) -> None:
    """Plan one run and fill its row in place (so what was measured before a
    failure stays in the row)."""
    scene = _scene(scene_path)
    row["scene"] = scene.name
    # The scene's planner params belong to the scene's planner: not applied.
    res = scene.plan(
        query, planner=planner, time=time, seed=seed, metric=metric, simplify=simplify, params=None
    )
    row.update(
        solved=bool(res.solved),
        length=float(res.length) if res.solved and math.isfinite(res.length) else None,
        time_s=float(res.total_time_s),
        plan_time_s=float(res.plan_time_s),
        simplify_time_s=float(res.simplify_time_s),
        validity_checks=int(res.validity_checks),
        motion_checks=int(res.motion_checks),
    )
    if keep_path and res.solved:
        row["path"] = [[float(x) for x in p] for p in res.path]
    row["long_way"] = long_way(scene.spec, res.path, metric) if res.solved else None
    row["duration_s"], row["duration_error"] = trajectory_duration(scene, res)


# -- statistics ----------------------------------------------------------------------------


def _median(values) -> float | None:
    v = [x for x in values if x is not None]
    return float(np.median(v)) if v else None


def _quantile(values, q: float) -> float | None:
    v = [x for x in values if x is not None]
    return float(np.quantile(v, q)) if v else None


def _group(rows: Iterable[dict], keys: Sequence[str]) -> dict[tuple, list[dict]]:
    out: dict[tuple, list[dict]] = {}
    for r in rows:
        out.setdefault(tuple(r[k] for k in keys), []).append(r)
    return out


def summarize(rows: Sequence[dict], by: Sequence[str] = ("planner", "metric")) -> list[dict]:
    """Statistics per group of rows (default: per planner and metric).

    Returns
    -------
    list of dict
        One per group, in first-seen order, with the ``by`` keys and
        ``runs`` (rows in the group, errors included), ``errors`` (rows with
        an ``error``) and ``internal_errors`` (those with ``internal``),
        ``success_rate`` (solved / runs, in [0, 1]), ``untimed`` (solved runs
        without a ``duration_s``),
        ``length_median`` and ``length_iqr`` (q75 − q25) over solved runs,
        ``time_median_s`` and ``time_p95_s`` over all runs that ran,
        ``duration_median_s`` over solved and timed runs,
        ``long_way_share`` (share of solved runs that went the long way),
        ``validity_checks_median`` and ``motion_checks_median``.
        Statistics of an empty set are ``None``.
    """
    out = []
    for key, group in _group(rows, by).items():
        ran = [r for r in group if r.get("error") is None]
        solved = [r for r in ran if r["solved"]]
        lengths = [r["length"] for r in solved]
        times = [r["time_s"] for r in ran]
        q25, q75 = _quantile(lengths, 0.25), _quantile(lengths, 0.75)
        entry = dict(zip(by, key))
        entry.update(
            runs=len(group),
            errors=len(group) - len(ran),
            internal_errors=sum(bool(r.get("internal")) for r in group),
            success_rate=len(solved) / len(group) if group else None,
            untimed=sum(r.get("duration_s") is None for r in solved),
            length_median=_median(lengths),
            length_iqr=(q75 - q25) if q25 is not None else None,
            time_median_s=_median(times),
            time_p95_s=_quantile(times, 0.95),
            duration_median_s=_median(
                r["duration_s"] for r in solved if r.get("duration_s") is not None
            ),
            long_way_share=(sum(bool(r["long_way"]) for r in solved) / len(solved))
            if solved
            else None,
            validity_checks_median=_median(r["validity_checks"] for r in ran),
            motion_checks_median=_median(r["motion_checks"] for r in ran),
        )
        out.append(entry)
    return out


def _bootstrap_ratio(
    naive: np.ndarray, wrapped: np.ndarray, strata: np.ndarray, rng, resamples: int, level: float
) -> tuple[float | None, list[float] | None]:
    """Median ratio and its stratified percentile-bootstrap interval."""
    if len(naive) == 0:
        return None, None
    w_med = float(np.median(wrapped))
    point = float(np.median(naive)) / w_med if w_med > 0 else None
    cols = []
    for s in np.unique(strata):
        members = np.nonzero(strata == s)[0]
        cols.append(members[rng.integers(0, len(members), size=(resamples, len(members)))])
    idx = np.concatenate(cols, axis=1)
    den = np.median(wrapped[idx], axis=1)
    num = np.median(naive[idx], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = num / den
    ratios = ratios[np.isfinite(ratios)]
    if point is None or len(ratios) == 0:
        return point, None
    alpha = (1.0 - level) / 2.0
    lo, hi = np.quantile(ratios, [alpha, 1.0 - alpha])
    return point, [float(lo), float(hi)]


def _pair_arrays(items, field: str, strata: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(naive values, wrapped values, stratum ids) of ``(problem, wrapped, naive)`` pairs."""
    n = np.array([b[2][field] for b in items], dtype=float)
    w = np.array([b[1][field] for b in items], dtype=float)
    s = np.array([strata[b[0]] for b in items], dtype=int)
    return n, w, s


def paired_ratios(
    rows: Sequence[dict], *, resamples: int = 2000, seed: int = 0, level: float = 0.95
) -> list[dict]:
    """Naive over wrapped, per planner: median path length and median time.

    Runs are paired by (scene, query, planner, run): the two metrics of a pair
    share their seed. For each planner

    .. math:: r_L = \\frac{\\operatorname{median}_i L^{naive}_i}
                         {\\operatorname{median}_i L^{wrapped}_i}, \\qquad
              r_T = \\frac{\\operatorname{median}_i T^{naive}_i}
                         {\\operatorname{median}_i T^{wrapped}_i}

    where the length ratio uses only pairs solved under **both** metrics, and
    the time ratio every pair that ran under both (an unsolved run counts its
    full time). The interval is a percentile bootstrap: ``resamples`` times,
    resample the pairs with replacement *within each (scene, query)*, so every
    resample keeps the sweep's mix of problems, and recompute the ratio; the
    interval holds the central ``level`` share of those ratios. The generator
    is ``numpy.random.default_rng(seed)``, so the interval is reproducible.

    Returns
    -------
    list of dict
        ``{planner, length_ratio, length_ratio_ci: [lo, hi], time_ratio,
        time_ratio_ci: [lo, hi], length_pairs, time_pairs}``; a ratio without
        pairs is ``None``.
    """
    rng = rng_from_seed(seed)
    out = []
    pairs = _group(
        (r for r in rows if r.get("error") is None), ("planner", "scene", "query", "run")
    )
    for planner in dict.fromkeys(r["planner"] for r in rows):
        both = []
        for (p, scene, query, _), group in pairs.items():
            by_metric = {r["metric"]: r for r in group}
            if p == planner and "wrapped" in by_metric and "naive" in by_metric:
                both.append(((scene, query), by_metric["wrapped"], by_metric["naive"]))
        solved = [b for b in both if b[1]["solved"] and b[2]["solved"]]
        strata = {k: i for i, k in enumerate(dict.fromkeys(b[0] for b in both))}
        lr, lci = _bootstrap_ratio(*_pair_arrays(solved, "length", strata), rng, resamples, level)
        tr, tci = _bootstrap_ratio(*_pair_arrays(both, "time_s", strata), rng, resamples, level)
        timed = [b for b in solved if b[1].get("duration_s") and b[2].get("duration_s")]
        dr, dci = _bootstrap_ratio(
            *_pair_arrays(timed, "duration_s", strata), rng, resamples, level
        )
        out.append(
            dict(
                planner=planner,
                length_ratio=lr,
                length_ratio_ci=lci,
                time_ratio=tr,
                time_ratio_ci=tci,
                length_pairs=len(solved),
                time_pairs=len(both),
                duration_ratio=dr,
                duration_ratio_ci=dci,
                duration_pairs=len(timed),
            )
        )
    return out
