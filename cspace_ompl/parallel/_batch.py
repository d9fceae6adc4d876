"""Many queries at once: :func:`plan_many` over local processes or a Dask cluster.

* **Local workers** (``workers=N``) are the warm pool's (:mod:`._pool`, shared
  with ``plan(..., portfolio=N)``): each worker holds a replica of the checker
  (:mod:`cspace_ompl.collision._replica`, built once from the disk model cache,
  kept between calls and brought up to date with the world's edits), and gets
  one query per message, the next as soon as it answers (two in flight per
  worker), so the load stays balanced whatever the queries cost. A second batch
  pays no start-up. The workers are fresh interpreters, not multiprocessing's
  spawn: a caller's script without an ``if __name__ == "__main__"`` guard is
  not run again in them.
* **A Dask cluster** (``dask=ADDRESS``) gets the queries in *chunks* of
  consecutive queries of one checker, *guided* (each a quarter of the queries
  left per worker, so the last tasks are single queries and no worker idles long
  at the end), as tasks of the executor ``compare`` and ``bench`` use
  (:class:`~cspace_ompl.bench.executors.DaskExecutor`). A task carries the
  checker's recipe; every Dask worker builds each replica once, before the clock
  (one start-up task per worker), keeps it, and hands its chunks to a planning
  process of its own (:data:`DASK_ISOLATE`).
* **Problem files** (the ``plan`` command with ``--workers N`` or ``--dask``)
  travel as paths, one task per problem, through the same executors as
  ``compare`` (:func:`plan_problems`), and are loaded once per worker.

* **Order.** Results come back in query order: ``on_result(index, result)`` is
  called for each query as soon as it and every query before it are in, and the
  returned list is in query order.
* **Failures are rows.** A query that cannot be planned (a start in collision,
  an unknown planner) is a :class:`BatchError` in its place, and the others go
  on; so is a query whose chunk was lost (its worker died, a Dask worker without
  cspace_ompl). Our bugs are marked ``internal``.
* **Paths are re-checked here.** Every solved path from a worker passes
  ``validate_path`` on the caller's checker before it is returned (the worker's
  ``plan()`` has re-checked it densely already; this proves the replica agreed).
* **Ctrl-C** stops the workers (the executors terminate their processes) and
  raises ``KeyboardInterrupt`` with ``partial_result``: the results finished so far,
  in query order.
* **In-process.** ``workers=None`` or 1 plans here, one query after another. A
  checker that is not a RobotChecker (a Python validity function) cannot be sent
  to a process: it is planned here too, with one warning line saying so.
"""

from __future__ import annotations

import math
import sys
import time as _time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import CspaceError, InputError

__all__ = [
    "BatchError",
    "ProgressBar",
    "plan_many",
    "plan_problems",
    "problem_chunk",
    "query_chunk",
    "warm_replicas",
]

#: Guided chunks (see ``_chunks``): a chunk is 1/(this x workers) of the queries left.
CHUNKS_PER_WORKER = 4
#: Keys of a query mapping that override the batch's settings for that query.
QUERY_KEYS = ("start", "goal", "planner", "time", "seed", "simplify", "goal_tolerance",
              "metric", "params", "checker")  # fmt: skip


@dataclass
class BatchError:
    """A query of a batch that has no result: why, in its place.

    Attributes
    ----------
    index : int
        The query's position in the batch.
    error : str
        The message (a :class:`~cspace_ompl.errors.CspaceError`'s one line).
    error_type : str
        The exception's class name.
    internal : bool
        A bug of cspace_ompl (not bad input), or a lost worker.
    """

    index: int
    error: str
    error_type: str
    internal: bool = False
    solved: bool = False  # so ``[r.solved for r in results]`` works on a whole batch

    def to_dict(self) -> dict[str, Any]:
        return {"index": self.index, "error": self.error, "error_type": self.error_type,
                "internal": self.internal}  # fmt: skip


class ProgressBar:
    """A one-line progress bar on stderr (redrawn in place on a terminal)."""

    def __init__(self, total: int, label: str = "plan_many", enabled: bool | None = None):
        self.total = total
        self.label = label
        self.tty = _isatty(sys.stderr)
        self.on = self.tty if enabled is None else bool(enabled)
        self.t0 = _time.perf_counter()

    def step(self, done: int, note: str = "") -> None:
        if not self.on or not self.total:
            return
        width = 24
        fill = int(width * done / self.total)
        rate = done / max(_time.perf_counter() - self.t0, 1e-9)
        line = (f"{self.label} [{'#' * fill}{'-' * (width - fill)}] {done}/{self.total} "
                f"({rate:.1f}/s) {note}")  # fmt: skip
        if self.tty:
            sys.stderr.write("\r" + line[:100].ljust(100) + ("\n" if done == self.total else ""))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


# -- queries -------------------------------------------------------------------------
def _as_items(queries: Iterable, checker) -> tuple[list[dict], list]:
    """Every query as a dict of plan() arguments (``start``, ``goal``, overrides), and
    the checker of each: ``checker``, or a scene Query's own scene's when it is None."""
    items, owners = [], []
    if isinstance(queries, (str, bytes, Mapping)) or not isinstance(queries, Iterable):
        raise InputError(
            f"plan_many: queries must be a sequence of queries, not {type(queries).__name__}",
            hint="give a list of (start, goal) pairs, scene Query objects or mappings",
        )
    for i, q in enumerate(queries):
        owner = checker
        if isinstance(q, Mapping):
            unknown = set(q) - set(QUERY_KEYS)
            if unknown or "start" not in q or "goal" not in q:
                raise InputError(
                    f"plan_many: query {i} has keys {sorted(q)}",
                    hint=f"give start and goal, and optionally {', '.join(QUERY_KEYS[2:])}",
                )
            item = dict(q)
            owner = item.pop("checker", checker)
        elif hasattr(q, "start") and hasattr(q, "goal"):  # a scene Query
            item = {"start": q.start, "goal": q.goal}
            if getattr(q, "tolerance", None):
                item["goal_tolerance"] = q.tolerance
            if owner is None and getattr(q, "scene", None) is not None:
                owner = q.scene.checker
        else:
            try:
                start, goal = q
            except (TypeError, ValueError):
                raise InputError(
                    f"plan_many: query {i} is a {type(q).__name__}",
                    hint="give (start, goal) pairs, or mappings with start and goal",
                ) from None
            item = {"start": start, "goal": goal}
        if owner is None:
            raise InputError(
                f"plan_many: query {i} has no checker",
                hint="pass a checker, or scene Query objects (they bring their scene's)",
            )
        items.append(item)
        owners.append(owner)
    return items, owners


def _plan_one(checker, item: dict, settings: dict, index: int):
    """One query here: a PlanResult, or a BatchError for a query that cannot run."""
    from ..bench.compare import internal_error_message
    from ..planning import _plan

    kw = {**settings, **{k: v for k, v in item.items() if k not in ("start", "goal")}}
    try:
        return _plan.plan(checker, item["start"], item["goal"], **kw)
    except CspaceError as exc:
        return BatchError(index, str(exc), type(exc).__name__)
    except Exception as exc:  # our bug: a row that says so, the batch goes on
        return BatchError(index, internal_error_message(exc), type(exc).__name__, True)


# -- the worker side -----------------------------------------------------------------
#: Replicas built in this (worker) process, by fingerprint, and scenes by problem.
_REPLICAS: dict[str, Any] = {}
_SCENES: dict[tuple, Any] = {}
_MODELS: list = []


#: A Dask task hands its chunk to a planning process of its own (this worker
#: process's warm pool, one process) instead of planning in the task's thread:
#: there, the Dask worker's event-loop threads take the GIL from OMPL's callbacks,
#: and plans ran about twice as slow on the loaded 2-core machine (48 perf queries
#: on 2 workers: 8.4 s against 4.1 s of plan time per worker).
DASK_ISOLATE = True


def _replica(recipe: bytes, fingerprint: str, limits: dict):
    """This process's replica of a recipe (built once, kept by fingerprint)."""
    import pickle

    from .._limits import set_limit
    from ..collision._replica import checker_from_recipe
    from ..collision._replica import fingerprint as fp_of
    from ._worker import MAX_REPLICAS

    chk = _REPLICAS.pop(fingerprint, None)
    if chk is None:
        for name, value in limits.items():
            set_limit(name, value)
        chk = checker_from_recipe(pickle.loads(recipe))  # our own bytes, from our caller
        if fp_of(chk) != fingerprint:
            raise RuntimeError("plan_many: the replica does not match its checker")
        _warm_up(chk, None)
    _REPLICAS[fingerprint] = chk  # the most recent last
    while len(_REPLICAS) > MAX_REPLICAS:
        _REPLICAS.pop(next(iter(_REPLICAS)))
    return chk


def query_chunk(recipe: bytes, fingerprint: str, items: list, settings: dict, limits: dict):
    """The task of one chunk in a worker: ``[(index, result data or error tuple)]``.

    ``recipe`` is the pickled checker recipe; the replica is built once per process
    and proven equal to the caller's checker by its fingerprint. With
    :data:`DASK_ISOLATE` the queries are planned by this process's own pool worker.
    """
    from ._worker import result_data

    chk = _replica(recipe, fingerprint, limits)
    if DASK_ISOLATE and items:
        n = len(items)
        order = _Ordered(n, None, ProgressBar(n, enabled=False))
        results = _plan_pool([chk] * n, [item for _, item in items], settings, 1, order, False)
    else:
        results = [_plan_one(chk, item, settings, index) for index, item in items]
    out = []
    for (index, _), r in zip(items, results):
        if isinstance(r, BatchError):
            out.append((index, ("error", r.error, r.error_type, r.internal)))
        else:
            data = result_data(r)
            data["extra"].pop("portfolio", None)
            out.append((index, data))
    return out


def warm_replicas(recipes: list, limits: dict) -> int:
    """Build (and keep) the replicas of ``recipes`` (``(pickled recipe, fingerprint)``
    pairs) in this worker process, and its planning process's copies of them: a Dask
    cluster's start-up, one task per worker."""
    chks = [_replica(recipe, fp, limits) for recipe, fp in recipes]
    if DASK_ISOLATE:
        from ._pool import get_pool

        pool = get_pool()
        with pool.lock:
            pool.ensure(1)
            for chk in chks:
                pool.prepare(pool.alive()[:1], chk)
    return len(_REPLICAS)


def problem_chunk(load: Callable, problem: str, options: dict, queries: list[str] | None,
                  overrides: dict):  # fmt: skip
    """The task of one chunk of a problem file's queries (None: all of them): ``[row,
    ...]`` (``plan --json`` rows; a problem that does not load is one error row)."""
    from ..bench.compare import internal_error_message
    from ..scene._run import result_row

    key = (problem, repr(sorted(options.items())))
    try:
        scene = _SCENES.get(key)
        if scene is None:
            if not _MODELS:
                from ..scene import ModelCache

                _MODELS.append(ModelCache())
            scene = load(problem, options, _MODELS[0])
            _warm_up(scene.checker, scene.queries[0].start if scene.queries else None)
            _SCENES[key] = scene
    except Exception as exc:
        return [_error_dict(problem, None, exc, internal_error_message)]
    rows = []
    for name in [q.name for q in scene.queries] if queries is None else queries:
        try:
            res = scene.plan(name, **overrides)
            rows.append(result_row(problem, name, res))
        except Exception as exc:
            rows.append(_error_dict(problem, name, exc, internal_error_message))
    return rows


def _warm_up(checker, q) -> None:
    """Pay a worker's one-off costs before a query is timed: OMPL's import, the
    planning modules, the kernels' first calls (loaded on first use, up to a second)."""
    from .. import _ompl  # noqa: F401
    from ..planning import _callbacks, _plan  # noqa: F401

    try:
        if q is None:
            q = checker.spec.sample(np.random.default_rng(0), 1)[0]
        checker.is_valid(q)
        checker.check_motion(q, q)
    except Exception:  # a bad query is reported by its own row
        pass


def _error_dict(problem, query, exc, internal_message) -> dict:
    from ..scene._run import error_row

    row = error_row(problem, query, exc)
    if not isinstance(exc, CspaceError):
        row["error"] = internal_message(exc)
        row["internal"] = True
    return row


# -- the caller's side ---------------------------------------------------------------
def _chunks(n: int, workers: int, chunk: int | None) -> list[range]:
    """Consecutive ranges of the n queries: ``chunk`` each, or *guided*: each chunk a
    ``1/(CHUNKS_PER_WORKER·workers)`` share of the queries still left (at least one),
    so the first tasks are large and the last ones single queries, and no worker
    waits long at the end for another's slow chunk."""
    out, i = [], 0
    while i < n:
        size = chunk or max(1, math.ceil((n - i) / (CHUNKS_PER_WORKER * max(1, workers))))
        out.append(range(i, min(n, i + size)))
        i += size
    return out


def _check_workers(workers, dask) -> None:
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):  # fmt: skip
        raise InputError(f"plan_many: workers={workers!r} must be an integer >= 1",
                         hint="workers=2 plans in two local processes")  # fmt: skip
    if workers is not None and dask is not None:
        raise InputError("plan_many: give workers= or dask=, not both",
                         hint="dask= sends the queries to a cluster's workers")  # fmt: skip


def _executor(workers, dask):
    from ..bench.executors import make_executor

    _check_workers(workers, dask)
    return make_executor(workers, dask)


class _Ordered:
    """Emit results in index order as the prefix completes."""

    def __init__(self, n: int, on_result, progress: ProgressBar) -> None:
        self.results: list[Any] = [None] * n
        self.have = [False] * n
        self.next = 0
        self.done = 0
        self.on_result = on_result
        self.progress = progress

    def put(self, index: int, result) -> None:
        self.results[index] = result
        self.have[index] = True
        self.done += 1
        self.progress.step(self.done)
        while self.next < len(self.have) and self.have[self.next]:
            if self.on_result is not None:
                self.on_result(self.next, self.results[self.next])
            self.next += 1

    def finished(self) -> list:
        return [r for r, h in zip(self.results, self.have) if h]


def plan_many(
    checker,
    queries: Iterable,
    *,
    is_valid=None,
    workers: int | None = None,
    dask: str | None = None,
    planner: str | None = None,
    time: float | None = None,
    seed: int | None = None,
    simplify: bool | None = None,
    goal_tolerance: float | None = None,
    metric: str | None = None,
    params: Mapping[str, Any] | None = None,
    on_result: Callable[[int, Any], None] | None = None,
    progress: bool | None = None,
    chunk: int | None = None,
    recheck: bool = True,
) -> list:
    """Plan many queries, in worker processes or on a Dask cluster; results in query order.

    Parameters
    ----------
    checker : RobotChecker, Spec, object with ``.spec``, or None
        What every query is planned with (as :func:`~cspace_ompl.plan`'s first
        argument). Only a RobotChecker can be sent to processes; anything else
        (or ``is_valid=`` a Python function) is planned here, with one warning.
        None: every query is a scene ``Query`` and is planned with its scene's
        checker (queries of many scenes in one batch).
    queries : iterable
        ``(start, goal)`` pairs, scene ``Query`` objects (their start, goal and
        tolerance; the planner settings are this call's), or mappings with
        ``start`` and ``goal`` and optionally ``planner, time, seed, simplify,
        goal_tolerance, metric, params`` for that query, and ``checker``: its own
        checker (a batch over many worlds).
    workers : int, optional
        Local worker processes (None or 1: here, one query after another).
    dask : str, optional
        A Dask scheduler address (``tcp://host:8786``) instead of ``workers``.
    planner, time, seed, simplify, goal_tolerance, metric, params
        Settings of every query (a query's own keys win); see ``plan()``.
    on_result : callable, optional
        ``on_result(index, result)``, called in query order as results come in.
    progress : bool, optional
        A progress bar on stderr (default: when stderr is a terminal).
    chunk : int, optional
        Queries per Dask task (default: guided, each a quarter of the queries left
        per worker).
    recheck : bool
        Re-check every solved path from a worker with ``validate_path`` here.

    Returns
    -------
    BatchResults
        A list: one :class:`~cspace_ompl.planning.PlanResult` or :class:`BatchError`
        per query, in query order; ``startup_s`` and ``wall_s`` say what starting
        the workers and planning took.

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C, after the workers are stopped; ``partial_result`` holds the
        results finished so far, in query order.
    """
    from ..collision import RobotChecker

    _check_workers(workers, dask)
    items, owners = _as_items(queries, checker)
    settings = {k: v for k, v in dict(planner=planner, time=time, seed=seed, simplify=simplify,
                                      goal_tolerance=goal_tolerance, metric=metric,
                                      params=params).items() if v is not None}  # fmt: skip
    bar = ProgressBar(len(items), enabled=progress)
    order = _Ordered(len(items), on_result, bar)
    remote = workers not in (None, 1) or dask is not None
    sendable = is_valid is None and all(isinstance(c, RobotChecker) for c in owners)
    if remote and not sendable:
        warnings.warn(
            "plan_many: the checker is not a RobotChecker and cannot be sent to worker "
            f"processes; planning the {len(items)} queries here, one after another",
            RuntimeWarning,
            stacklevel=3,  # plan_many, the API guard, the caller
        )
    if not remote or not sendable:
        extra = {} if is_valid is None else {"is_valid": is_valid}
        out = BatchResults()
        t1 = _time.perf_counter()
        try:
            for i, item in enumerate(items):
                target = owners[i] if is_valid is None else getattr(owners[i], "spec", owners[i])
                order.put(i, _plan_one(target, {**item, **extra}, settings, i))
        except KeyboardInterrupt as exc:
            exc.partial_result = order.finished()
            raise
        out.wall_s = _time.perf_counter() - t1
        out.extend(order.results)
        return out
    if dask is None:
        return _plan_pool(owners, items, settings, workers, order, recheck)
    return _plan_dask(owners, items, settings, dask, order, chunk, recheck)


def _distinct(owners: list) -> list:
    seen: dict[int, Any] = {}
    for c in owners:
        seen.setdefault(id(c), c)
    return list(seen.values())


class BatchResults(list):
    """:func:`plan_many`'s list of results, with the batch's own figures.

    Attributes
    ----------
    startup_s : float
        Seconds spent starting worker processes and building their replicas
        before the first query (0 on a warm pool, and here).
    wall_s : float
        Seconds from the first query sent to the last result in.
    """

    startup_s: float = 0.0
    wall_s: float = 0.0


#: Queries sent ahead to each worker (one running, one waiting: no idle gap).
PIPELINE = 2


def _plan_pool(owners, items, settings, workers, order: _Ordered, recheck) -> BatchResults:
    """The queries over the warm pool's workers, one query per message, each worker
    sent the next as soon as it answers (:mod:`._pool`). Every checker's replicas
    are built before the clock starts (start-up)."""
    import contextlib
    from multiprocessing.connection import wait

    from ._pool import abandon, get_pool, next_task

    pool = get_pool()
    out = BatchResults()
    checkers = _distinct(owners)
    with pool.lock, contextlib.ExitStack() as pins:
        for c in checkers:
            pins.enter_context(c.pinned("plan_many()"))
        pool.drain()
        out.startup_s = pool.ensure(workers)
        handles = pool.alive()[:workers]
        for c in checkers:
            out.startup_s += pool.prepare(handles, c)
        t1 = _time.perf_counter()
        queue = iter(range(len(items)))
        running: dict[int, tuple[int, Any]] = {}  # task -> (query index, handle)
        per_worker = {h.conn: [] for h in handles}  # tasks in flight, in order

        def lost(i: int, why: str) -> None:
            order.put(i, BatchError(i, f"not planned: {why}", "WorkerLost", True))

        def send_next(h) -> None:
            i = next(queue, None)
            if i is None:
                return
            key, sync = pool.sync_for(h, owners[i])
            task = next_task()
            if not h.send(("plan", task, key, sync, {**settings, **items[i]}, None)):
                lost(i, f"worker {h.pid} died")
                return
            running[task] = (i, h)
            per_worker[h.conn].append(task)
            h.busy = per_worker[h.conn][0]

        try:
            for h in handles:
                for _ in range(PIPELINE):
                    send_next(h)
            while running:
                by_conn = {h.conn: h for h in handles if per_worker[h.conn]}
                for conn in wait(list(by_conn)):
                    h = by_conn[conn]
                    msg = pool.read_one(h)
                    if msg is None:  # the worker died: its queries are rows, the rest go on
                        for task in per_worker.pop(conn):
                            lost(running.pop(task)[0], f"worker {h.pid} died")
                        handles = [x for x in handles if x is not h]
                        if not handles:
                            for i in queue:
                                lost(i, "every worker died")
                        continue
                    if msg[0] not in ("result", "failed") or msg[1] not in running:
                        continue
                    i, _ = running.pop(msg[1])
                    per_worker[conn].remove(msg[1])
                    h.busy = per_worker[conn][0] if per_worker[conn] else None
                    if msg[0] == "failed":
                        err, internal = msg[2], bool(msg[3])
                        kind = "InternalError" if isinstance(err, str) else type(err).__name__
                        order.put(i, BatchError(i, str(err), kind, internal))
                    else:
                        order.put(i, _from_data(owners[i], i, msg[2], recheck))
                    send_next(h)
        except BaseException as exc:
            for task, (_i, h) in running.items():  # stop what runs, drop what waits
                h.send(("stop", task))
                abandon(task)
            if isinstance(exc, KeyboardInterrupt):
                exc.partial_result = order.finished()
            raise
        out.wall_s = _time.perf_counter() - t1
    out.extend(order.results)
    return out


def _plan_dask(owners, items, settings, dask, order: _Ordered, chunk, recheck):
    """The queries in chunks on a Dask cluster (the executor of ``compare``); a chunk
    holds queries of one checker, and carries its recipe."""
    import contextlib
    import pickle

    from .._limits import _OVERRIDES
    from ..collision._replica import checker_recipe, fingerprint

    executor = _executor(None, dask)
    n_workers = _dask_workers(executor)
    recipes = {id(c): (pickle.dumps(checker_recipe(c)), fingerprint(c)) for c in _distinct(owners)}
    chunks = []
    for r in _chunks(len(items), n_workers, chunk):  # cut again where the checker changes
        start = r.start
        for i in range(r.start + 1, r.stop):
            if owners[i] is not owners[i - 1]:
                chunks.append(range(start, i))
                start = i
        chunks.append(range(start, r.stop))
    tasks = []
    for r in chunks:
        recipe, fp = recipes[id(owners[r.start])]
        tasks.append(dict(recipe=recipe, fingerprint=fp, items=[(i, items[i]) for i in r],
                          settings=settings, limits=dict(_OVERRIDES)))  # fmt: skip

    def on_chunk(_done, _total, _k, rows) -> None:
        for index, data in rows:
            order.put(index, _from_data(owners[index], index, data, recheck))

    out = BatchResults()
    t0 = _time.perf_counter()
    client = getattr(executor, "client", None)
    if client is not None:  # every worker builds every replica once, before the clock
        try:
            futures = [
                client.submit(warm_replicas, list(recipes.values()), dict(_OVERRIDES),
                              workers=[w], allow_other_workers=False, pure=False)
                for w in client.scheduler_info()["workers"]
            ]  # fmt: skip
            client.gather(futures)
        except Exception:  # a worker without cspace_ompl: its tasks say so, as rows
            pass
    out.startup_s = _time.perf_counter() - t0

    def on_failure(task, exc):
        from ..bench.compare import internal_error_message

        msg = internal_error_message(exc) if not isinstance(exc, CspaceError) else str(exc)
        return [(i, ("error", msg, type(exc).__name__, True)) for i, _ in task["items"]]

    t1 = _time.perf_counter()
    with executor, contextlib.ExitStack() as pins:
        for c in _distinct(owners):
            pins.enter_context(c.pinned("plan_many()"))
        outcome = executor.run(query_chunk, tasks, on_result=on_chunk, on_failure=on_failure)
    out.wall_s = _time.perf_counter() - t1
    if outcome.partial and outcome.error is None:  # Ctrl-C: the workers are stopped
        exc = KeyboardInterrupt()
        exc.partial_result = order.finished()
        raise exc
    if outcome.error is not None:  # the pool broke: the queries it had are rows too
        for k, r in enumerate(chunks):
            if k not in outcome.indices:
                for i in r:
                    order.put(i, BatchError(i, f"not planned: {outcome.error}", "WorkerLost",
                                            True))  # fmt: skip
    out.extend(order.results)
    return out


def _dask_workers(executor) -> int:
    client = getattr(executor, "client", None)
    try:
        return max(1, len(client.scheduler_info()["workers"]))
    except Exception:
        return 1


def _from_data(checker, index: int, data, recheck: bool):
    """A worker's answer as a PlanResult (re-checked here) or a BatchError. Called while
    ``checker`` is pinned: the result records its scene, not the replica's."""
    from ..planning._result import PlanResult, scene_stamp

    if isinstance(data, tuple):
        _, msg, kind, internal = data
        return BatchError(index, msg, kind, internal)
    res = PlanResult(
        solved=data["solved"], approximate=data["approximate"], status=data["status"],
        path=np.asarray(data["path"]), columns=checker.spec.columns, length=data["length"],
        plan_time_s=data["plan_time_s"], simplify_time_s=data["simplify_time_s"],
        total_time_s=data["total_time_s"], validity_checks=data["validity_checks"],
        motion_checks=data["motion_checks"], planner=data["planner"], metric=data["metric"],
        seed=data["seed"], spec=checker.spec,
        extra={**data["extra"], "checker": checker, **scene_stamp(checker)},
    )  # fmt: skip
    if recheck and res.solved:
        from ..scene._validate import validate_path

        report = validate_path(checker, res.path, metric=res.metric)
        if not report.valid:
            return BatchError(index, f"internal error: the path from a worker fails validate "
                              f"here: {report.message()}", "ReplicaMismatch", True)  # fmt: skip
    return res


# -- problem files (the plan command) ------------------------------------------------
def plan_problems(
    problems: Sequence[str],
    queries: Sequence[Sequence[str] | None],
    load: Callable,
    options: dict,
    overrides: dict,
    *,
    workers: int | None = None,
    dask: str | None = None,
    on_row: Callable[[dict], None] | None = None,
    progress: bool | None = None,
) -> list[dict]:
    """Plan the queries of problem files in worker processes; rows in problem and query order.

    ``queries[i]`` names problem i's queries, cut into chunks; None plans all of
    them in one task (the names are known only once a worker loaded the file).
    ``load(problem, options, cache)`` is a module-level function
    (sent by reference) that returns a Scene. Rows are ``plan --json`` rows; the
    rows of a problem that does not load, or of a lost chunk, are error rows.
    """
    executor = _executor(workers, dask)
    n_workers = workers or _dask_workers(executor)
    units = []  # (problem index, query names) per task
    for p, names in enumerate(queries):
        if names is None:
            units.append((p, None))
            continue
        for r in _chunks(len(names), n_workers, None) or [range(0)]:
            units.append((p, [names[i] for i in r]))
    tasks = [dict(load=load, problem=problems[p], options=options, queries=names,
                  overrides=overrides) for p, names in units]  # fmt: skip
    bar = ProgressBar(len(tasks), label="plan", enabled=progress)
    order = _Ordered(len(tasks), None, bar)
    emitted: list[dict] = []

    def emit(k, rows) -> None:
        for row in rows:
            emitted.append(row)
            if on_row is not None:
                on_row(row)

    order.on_result = emit

    def on_chunk(_done, _total, k, rows) -> None:
        order.put(k, rows)

    def on_failure(task, exc):
        from ..scene._run import error_row

        row = error_row(task["problem"], None, exc)
        row["internal"] = True
        return [row]

    with executor:
        outcome = executor.run(problem_chunk, tasks, on_result=on_chunk, on_failure=on_failure)
    if outcome.partial and outcome.error is None:
        raise KeyboardInterrupt
    if outcome.error is not None:
        for k, (p, _names) in enumerate(units):
            if k not in outcome.indices:
                order.put(k, [{"problem": problems[p], "query": None,
                               "error": f"not planned: {outcome.error}",
                               "error_type": "WorkerLost", "internal": True}])  # fmt: skip
    return emitted
