"""``plan(..., portfolio=N)``: N attempts of one query at once, the first solution wins.

MoveIt's "parallel planning" idea, with processes: attempt 0 runs in this
process, on the caller's checker, with the caller's settings (so ``portfolio=1``
is a plain plan); attempts 1..N-1 run in warm worker processes
(:mod:`._pool`), each on a replica of the checker brought to the same world
version first. The attempts share the time limit: every one plans until the
same deadline.

**The attempts** follow :data:`PORTFOLIO`: attempt k takes the k-th entry
(cycling past its end) and changes the caller's settings by it -- a seed derived
from the caller's (:func:`attempt_seed`), a ``range`` scaled from the one the
caller's plan would use, and, when the caller plans with RRTConnect (the
default) towards one configuration, another planner for some entries. The list
is chosen for diversity on the perf scenes (``benchmarks/bench_portfolio_variants.py``):
attempts that fail on the same problems would add nothing.

**Two modes.**

* *First wins* (default): the first attempt to return an exact solution that
  passes the parent's dense re-check (``validate_path`` on the caller's checker,
  for paths from workers) is the answer; the others are stopped at once
  (:mod:`cspace_ompl.planning._stop`), and the call returns without waiting for
  the workers to wind down. Which attempt wins depends on timing. The workers'
  attempts start once attempt 0 has used :data:`HEDGE_CPU_S` (20 ms) of CPU time
  without an answer: a quick query never wakes them (on a machine shared with
  other work they would take CPU from it), and a hard one loses 20 ms of its
  limit. Their entries say ``started: False`` when they were not needed.
* ``deterministic=True``: every attempt starts at once and runs to its own end or
  the limit, and the answer is the lowest-numbered attempt that solved. With deterministic planners
  (RRTConnect, RRT, the KPIECE family...) and a seed, the answer is the same path
  on any machine and in any process, *unless an attempt solves right at the time
  limit*: whether it made it depends on the machine's speed, as for a single
  plan (a lower-numbered attempt that just misses lets a higher one win).

**The result** is the winning attempt's, with ``extra["portfolio"]``: ``winner``
(its number, or None), ``mode``, ``startup_s`` (starting workers and building
replicas before the query's clock started; 0 on a warm pool), and ``attempts``
-- one entry per attempt: ``attempt, planner, seed, params, where`` ("here" or
"worker PID"), ``started, solved, status, time_s, cpu_s, lost`` (its worker died: the
query goes on with the others), ``sync`` (what the worker's replica needed before
it planned: None, ``"update"`` -- the world's edits since its last attempt -- or
``"recipe"``: rebuilt) and ``error`` (None for an attempt stopped
before it answered: its ``solved`` is None). ``total_time_s`` is this call's own time
from the start of the query (the time limit covers the query on a warm pool).

A checker that is not a :class:`~cspace_ompl.collision.RobotChecker` (a Python
function, a ``check_motion`` of the caller's) cannot be sent to a process: the
call plans attempt 0 here, with one warning saying so.
"""

from __future__ import annotations

import contextlib
import hashlib
import socket
import threading
import time as _time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import PlanningError

__all__ = ["MAX_PORTFOLIO", "PORTFOLIO", "Attempt", "attempt_seed", "plan_portfolio"]

#: The largest portfolio (attempts of one query).
MAX_PORTFOLIO = 64
#: Seconds past the deadline a worker's answer is waited for before its attempt
#: counts as lost (a worker stuck in a check longer than that is broken).
ANSWER_GRACE_S = 10.0
#: First wins: attempts 1..N-1 start once attempt 0 has used this much CPU time
#: without an answer (or a tenth of the limit of wall time has passed), so a quick
#: query never wakes the workers: on a shared machine they would take CPU from it.
#: CPU time, not wall time, so the rule is the same on a loaded machine. 0: start
#: them with attempt 0. The deterministic mode always starts them together.
HEDGE_CPU_S = 0.02


@dataclass(frozen=True)
class Attempt:
    """How attempt k differs from the caller's settings.

    Attributes
    ----------
    planner : str or None
        Another planner (only when the caller plans with RRTConnect towards one
        configuration); None keeps the caller's.
    range_scale : float or None
        The attempt's ``range`` is this times the caller's (or the robot's
        default, :func:`~cspace_ompl.planning._defaults.default_range`), for
        planners with a range.
    params : mapping
        Extra planner parameters of the attempt.
    """

    planner: str | None = None
    range_scale: float | None = None
    params: Mapping[str, Any] = field(default_factory=dict)


#: The default attempts (attempt k uses entry k mod len; entry 0 is the caller's
#: own settings). Chosen on the perf scenes (14 problems x 8 seeds, success by 1 s of
#: CPU, ``benchmarks/bench_tail.py``): OMPL's RRTConnect alone 0.87; beside it the
#: chance that one of two solves is 0.977 with CompiledRRTConnect (our own, balanced
#: trees: 0.97 alone, cage 0.81 where RRTConnect has 0.31), 0.931 with BKPIECE1 and
#: 0.910 with another RRTConnect seed. CompiledRRTConnect at 1.5x the robot's range
#: fails on other cage seeds than at its default (the pair 0.993); BKPIECE1 solves the
#: thin shelf where the RRTConnect trees do not. Then range scales and seeds.
PORTFOLIO: tuple[Attempt, ...] = (
    Attempt(),
    Attempt(planner="CompiledRRTConnect"),
    Attempt(planner="CompiledRRTConnect", range_scale=1.5),
    Attempt(planner="BKPIECE1"),
    Attempt(range_scale=0.5),
    Attempt(range_scale=2.0),
    Attempt(planner="BKPIECE1", range_scale=0.5),
    Attempt(planner="LBKPIECE1"),
)

#: Planners with a ``range`` setter (a range scale applies to them).
_HAS_RANGE = {"RRT", "RRTConnect", "CompiledRRTConnect", "KPIECE1", "BKPIECE1",
              "LBKPIECE1", "RRTstar", "InformedRRTstar", "SORRTstar"}  # fmt: skip


def attempt_seed(seed: int | None, k: int) -> int | None:
    """Attempt k's seed: the caller's for k = 0, else the first 4 bytes of
    ``sha256("seed|portfolio|k")`` as an unsigned integer (None stays None)."""
    if seed is None or k == 0:
        return seed
    digest = hashlib.sha256(f"{int(seed)}|portfolio|{k}".encode()).digest()
    return int.from_bytes(digest[:4], "big")


def _check_portfolio(portfolio, deterministic) -> tuple[int, bool]:
    import numbers

    n = 1 if portfolio is None else portfolio
    if (
        isinstance(n, bool)
        or not isinstance(n, numbers.Integral)
        or not 1 <= int(n) <= MAX_PORTFOLIO
    ):
        raise PlanningError(
            f"portfolio {portfolio!r} must be an integer from 1 to {MAX_PORTFOLIO}",
            hint="give the number of attempts, e.g. portfolio=2",
        )
    if deterministic is not None and not isinstance(deterministic, (bool, np.bool_)):
        raise PlanningError(
            f"deterministic {deterministic!r} must be True or False",
            hint="deterministic=True returns the lowest-numbered attempt that solved",
        )
    return int(n), bool(deterministic)


def _robot_checker(space, is_valid, check_motion):
    """The RobotChecker the query plans with as itself, or None."""
    from ..collision import RobotChecker

    chk = space if is_valid is None else is_valid
    if not isinstance(chk, RobotChecker) or check_motion is not None:
        return None
    if is_valid is not None and space is not chk and getattr(space, "spec", None) is not chk.spec:
        return None
    return chk


def attempt_settings(k: int, kw: dict, checker, goal) -> dict:
    """The plan() keyword arguments of attempt ``k`` (see :data:`PORTFOLIO`)."""
    from ..planning._defaults import default_range
    from ..planning._goals import is_goal_object

    entry = PORTFOLIO[k % len(PORTFOLIO)] if k else Attempt()
    out = dict(kw)
    out["seed"] = attempt_seed(kw.get("seed"), k)
    planner = kw.get("planner") or "RRTConnect"
    if entry.planner is not None and planner == "RRTConnect" and not is_goal_object(goal):
        planner = entry.planner
    out["planner"] = planner
    params = dict(kw.get("params") or {})
    params.update(entry.params)
    if entry.range_scale is not None and planner in _HAS_RANGE:
        base = params.get("range")
        if base is None and checker is not None:
            base = default_range(checker, checker.spec, kw.get("metric") or "wrapped")
        if base:  # 0 and None: OMPL's own default, which a scale cannot follow
            params["range"] = float(base) * entry.range_scale
    out["params"] = params or None
    return out


def _check_early(kw: dict) -> None:
    """plan()'s own checks of the planner, metric, seed and parameters, up front."""
    from ..planning import get_planner
    from ..planning._params import check_arguments, check_seed

    planner = kw.get("planner") or "RRTConnect"
    simplify = True if kw.get("simplify") is None else kw["simplify"]
    check_arguments(planner, kw.get("metric") or "wrapped", simplify,
                    kw.get("goal_tolerance"), kw.get("resolution"), kw.get("params"))  # fmt: skip
    get_planner(planner)
    check_seed(kw.get("seed"))
    if kw.get("metric") is not None:
        from ..spaces._spec import check_metric

        check_metric(kw["metric"])


def plan_portfolio(space, start, goal, is_valid, *, portfolio, deterministic, **kw):
    """:func:`~cspace_ompl.plan` with ``portfolio=N`` (see the module docstring)."""
    from ..planning import plan
    from ..planning._params import check_time

    n, det = _check_portfolio(portfolio, deterministic)
    if det and kw.get("seed") is None:
        raise PlanningError(
            "deterministic=True needs a seed (without one, every attempt draws fresh entropy)",
            hint="give seed=..., e.g. seed=1",
        )
    kw["time"] = check_time(1.0 if kw.get("time") is None else kw["time"])
    _check_early(kw)  # before any worker is started for a call that cannot run
    checker = _robot_checker(space, is_valid, kw.get("check_motion"))
    if n > 1 and (checker is None or kw.get("path_constraints") is not None):
        why = (
            "a path constraint is planned in this process"
            if checker is not None
            else "its checker is not a RobotChecker and cannot be sent to worker processes"
        )
        warnings.warn(f"plan(portfolio={n}): {why}; planning attempt 0 only, here",
                      RuntimeWarning, stacklevel=5)  # fmt: skip
        n = 1
    settings = [attempt_settings(k, kw, checker, goal) for k in range(n)]
    if n == 1:
        res = plan(space, start, goal, is_valid, **settings[0])
        res.extra["portfolio"] = _info(settings, [_Outcome(where="here", res=res, started=True)],
                                       0 if res.solved else None, det, 0.0)  # fmt: skip
        return res
    from ..planning._result import scene_stamp
    from ._pool import get_pool

    pool = get_pool()
    with pool.lock:
        t0 = _time.perf_counter()
        pool.drain()
        startup = pool.ensure(n - 1)
        handles = sorted(pool.alive(), key=lambda h: h.busy is not None)[: n - 1]
        startup += pool.prepare(handles, checker)
        with checker.pinned("plan(portfolio=...)") as version:
            run = _Run(pool, handles, checker, start, goal, settings, det)
            res = run.run()
            res.extra.update(scene_stamp(checker))  # the original's scene, not a replica's
        res.extra["world_version"] = version
        res.extra["portfolio"] = _info(settings, run.outcomes, run.winner, det, startup)
        res.extra["portfolio"]["wall_s_with_startup"] = _time.perf_counter() - t0
    return res


@dataclass
class _Outcome:
    where: str = "here"
    res: Any = None  # a PlanResult (attempt 0) or the worker's result data
    error: Any = None  # the exception (attempt 0) or the worker's error
    internal: bool = False
    lost: bool = False
    done: bool = False
    valid: bool | None = None  # a worker's path under the parent's validate_path
    task: int | None = None
    cpu_s: float | None = None  # the attempt's CPU seconds (its thread, or its worker)
    sync: str | None = None  # what its replica needed first: None, "update" or "recipe"
    started: bool = False  # a worker's attempt was sent (not when attempt 0 was quick)


def _solved(o: _Outcome) -> bool:
    if o.res is None or o.valid is False:
        return False
    return bool(o.res.solved if hasattr(o.res, "solved") else o.res["solved"])


class _Run:
    """One portfolio call: dispatch, the local attempt's thread, the wait loop."""

    def __init__(self, pool, handles, checker, start, goal, settings, det) -> None:
        self.pool, self.handles, self.checker = pool, handles, checker
        self.start, self.goal, self.settings, self.det = start, goal, settings, det
        self.outcomes = [_Outcome(where="here", started=True)] + [
            _Outcome(where=f"worker {h.pid}") for h in handles
        ]
        self.winner: int | None = None
        self.t_begin = 0.0

    # -- the local attempt -----------------------------------------------------------
    def _local(self, token, wake, left: float) -> None:
        from ..planning import plan
        from ..planning._stop import stopping

        o = self.outcomes[0]
        cpu = _time.thread_time()
        try:
            with stopping(token):
                o.res = plan(self.checker, self.start, self.goal,
                             **{**self.settings[0], "time": left})  # fmt: skip
        except BaseException as exc:  # re-raised by the caller's thread
            o.error = exc
        finally:
            o.cpu_s = _time.thread_time() - cpu
            o.done = True
            with contextlib.suppress(OSError):
                wake.send(b"x")

    # -- the call ----------------------------------------------------------------------
    def _dispatch(self, by_conn: dict, deadline: float) -> None:
        """Send attempts 1..N-1 to their workers (each replica brought up to date first)."""
        from ._pool import next_task

        for k, h in enumerate(self.handles, start=1):
            key, sync = self.pool.sync_for(h, self.checker)
            task = next_task()
            kwargs = {name: v for name, v in self.settings[k].items() if name != "time"}
            kwargs.update(start=self.start, goal=self.goal)
            o = self.outcomes[k]
            o.task, o.started = task, True
            o.sync = None if sync is None else ("recipe" if "recipe" in sync else "update")
            if h.send(("plan", task, key, sync, kwargs, deadline)):
                h.busy = task
                by_conn[h.conn] = (k, h)
            else:
                o.lost, o.done = True, True
                o.error = f"worker {h.pid} died"

    def _hedge(self, wake_r, cpu0: float, limit: float) -> bool:
        """Wait until attempt 0 has used :data:`HEDGE_CPU_S` of CPU (or a tenth of the
        limit of wall time has passed); True if it finished first."""
        from multiprocessing.connection import wait

        wall_cap = self.t_begin + max(HEDGE_CPU_S, 0.1 * limit)
        while True:
            used = _time.process_time() - cpu0
            left = min(HEDGE_CPU_S - used, wall_cap - _time.perf_counter())
            if left <= 0:
                return False
            if wait([wake_r], timeout=max(left, 1e-3)):
                return True

    def run(self):
        from ..planning._stop import StopToken

        self.t_begin = _time.perf_counter()
        limit = self.settings[0]["time"]
        deadline = _time.monotonic() + limit
        by_conn: dict = {}
        hedge = not self.det and HEDGE_CPU_S > 0
        if not hedge:
            self._dispatch(by_conn, deadline)
        token = StopToken()
        wake_r, wake_w = socket.socketpair()
        left = max(limit - (_time.perf_counter() - self.t_begin), 1e-3)
        thread = threading.Thread(target=self._local, args=(token, wake_w, left),
                                  name="cspace-ompl-portfolio-attempt-0", daemon=True)  # fmt: skip
        cpu0 = _time.process_time()
        thread.start()
        local_done = False
        try:
            if hedge:
                local_done = self._hedge(wake_r, cpu0, limit)
                if local_done and _solved(self.outcomes[0]):
                    self.winner = 0  # quick: the workers were never woken
                else:
                    self._dispatch(by_conn, deadline)
            self._wait(by_conn, wake_r, token, deadline, local_done)
        except BaseException:
            self._stop_all(token, by_conn)
            thread.join()
            raise
        finally:
            self._abandon(by_conn)
        thread.join()
        wake_r.close()
        wake_w.close()
        local = self.outcomes[0]
        if local.error is not None:
            err = local.error
            local.error = None
            raise err  # attempt 0 is the caller's own query: its error is the answer
        if self.det:  # the lowest-numbered attempt that solved
            self.winner = next((k for k, o in enumerate(self.outcomes) if _solved(o)), None)
        elif self.winner is None and _solved(local):
            self.winner = 0
        return self._result()

    def _wait(self, by_conn, wake_r, token, deadline, local_done: bool) -> None:
        pending = dict(by_conn)
        give_up = deadline + ANSWER_GRACE_S
        while pending or not local_done:
            if self.winner is not None and local_done and not self.det:
                return
            timeout = give_up - _time.monotonic()
            if timeout <= 0:
                for _conn, (k, h) in pending.items():
                    self.outcomes[k].lost = True
                    self.outcomes[k].error = f"no answer {ANSWER_GRACE_S:g} s after the deadline"
                    h.send(("stop", self.outcomes[k].task))
                if local_done:
                    return
                pending = {}
                continue
            waitables = [*pending, *(() if local_done else (wake_r,))]
            from multiprocessing.connection import wait

            for ready in wait(waitables, timeout=timeout):
                if ready is wake_r:
                    local_done = True
                    if not self.det and self.winner is None and _solved(self.outcomes[0]):
                        self.winner = 0
                        self._stop_remote(pending)
                    continue
                k, h = pending[ready]
                msg = self.pool.read_one(h)
                if msg is None:  # the worker died: this attempt is lost, the others go on
                    pending.pop(ready)
                    o = self.outcomes[k]
                    o.lost, o.done = True, True
                    o.error = f"worker {h.pid} died"
                    continue
                if msg[0] not in ("result", "failed") or msg[1] != self.outcomes[k].task:
                    continue  # a stale reply of an earlier call (read_one freed the worker)
                pending.pop(ready)
                self._record(k, msg)
                if not self.det and self.winner is None and _solved(self.outcomes[k]):
                    self.winner = k
                    token.stop()
                    self._stop_remote(pending)

    def _record(self, k: int, msg) -> None:
        o = self.outcomes[k]
        o.done = True
        if msg[0] == "failed":
            o.error, o.internal = msg[2], msg[3]
            return
        o.res = msg[2]
        o.cpu_s = o.res.get("cpu_s")
        if o.res["solved"]:  # every path from a worker is re-checked here
            from ..scene import validate_path

            report = validate_path(self.checker, o.res["path"], metric=o.res["metric"])
            o.valid = bool(report.valid)
            if not o.valid:
                o.error = f"the worker's path fails validate here: {report.message()}"
                o.internal = True

    def _stop_remote(self, pending) -> None:
        for _conn, (k, h) in pending.items():
            h.send(("stop", self.outcomes[k].task))

    def _stop_all(self, token, by_conn) -> None:
        token.stop()
        self._stop_remote(by_conn)

    def _abandon(self, by_conn) -> None:
        """Replies not read yet are dropped when they come (the worker stays busy)."""
        from ._pool import abandon

        for _conn, (k, _h) in by_conn.items():
            o = self.outcomes[k]
            if not o.done and o.task is not None:
                if not o.lost:
                    o.error = o.error or "stopped (not waited for)"
                abandon(o.task)

    # -- the answer --------------------------------------------------------------------
    def _result(self):
        from ..planning import PlanResult

        k = self.winner
        if k is None:  # none solved: the caller's own attempt says why
            local = self.outcomes[0].res
            local.status = f"no attempt of the portfolio solved ({local.status})"
            local.total_time_s = _time.perf_counter() - self.t_begin
            return local
        o = self.outcomes[k]
        if k == 0:
            res = o.res
        else:
            d = o.res
            res = PlanResult(
                solved=True, approximate=False, status=d["status"], path=np.asarray(d["path"]),
                columns=self.checker.spec.columns, length=d["length"],
                plan_time_s=d["plan_time_s"], simplify_time_s=d["simplify_time_s"],
                total_time_s=0.0, validity_checks=d["validity_checks"],
                motion_checks=d["motion_checks"], planner=d["planner"], metric=d["metric"],
                seed=d["seed"], spec=self.checker.spec,
                extra={**d["extra"], "checker": self.checker},
            )  # fmt: skip
        res.total_time_s = _time.perf_counter() - self.t_begin
        return res


def _info(settings, outcomes, winner, det, startup) -> dict[str, Any]:
    attempts = []
    for k, (s, o) in enumerate(zip(settings, outcomes)):
        res = o.res
        if res is not None and not isinstance(res, dict):
            from ._worker import result_data

            res = result_data(res)
        err = o.error
        attempts.append({
            "attempt": k,
            "planner": s["planner"],
            "seed": s["seed"],
            "params": dict(s["params"] or {}),
            "where": o.where,
            "solved": None if res is None else bool(res["solved"] and o.valid is not False),
            "status": None if res is None else res["status"],
            "time_s": None if res is None else res["total_time_s"],
            "cpu_s": o.cpu_s,
            "started": o.started,
            "lost": o.lost,
            "sync": o.sync,
            "error": None if err is None else str(err),
            "internal": bool(o.internal),
        })  # fmt: skip
    return {
        "winner": winner,
        "mode": "deterministic" if det else "first",
        "startup_s": startup,
        "lost": [a["attempt"] for a in attempts if a["lost"]],
        "attempts": attempts,
    }
