"""The worker process of a planning pool: replicas of robot checkers, one attempt at a time.

A worker is a fresh interpreter (``python -c "...; boot()"``, never a fork: a
forked child would inherit OMPL's threads and locks in whatever state the parent
had them; and not multiprocessing's spawn either, which re-runs the caller's
``__main__`` script in the child) that talks to its parent over one socket pair
(a :class:`multiprocessing.connection.Connection` on the inherited descriptor).
Its main thread runs one message at a time; a reader thread takes every message
off the socket as it comes, so that a ``stop``
reaches the attempt that is planning (:class:`~cspace_ompl.planning._stop.StopToken`)
while the main thread is inside OMPL.

Messages from the parent (tuples, first item the kind):

* ``("plan", task, key, sync, kwargs, deadline)`` -- bring the replica ``key`` up
  to date with ``sync`` (None: it is; ``{"recipe": ...}``: build it;
  ``{"update": ..., "attached": ...}``: replay the edits), check its fingerprint
  against ``sync["fingerprint"]``, then ``plan(replica, **kwargs)`` -- with the
  time left until ``deadline`` (``time.monotonic()``, which is one clock for every
  process of the machine) when it is not None (a portfolio), else with
  ``kwargs["time"]`` (a query of ``plan_many``);
* ``("sync", key, sync)`` -- the same bringing up to date alone, answered by
  ``("synced", key, seconds)`` (the pool does it before a query's clock starts
  when a replica is new: its build is start-up, not query time);
* ``("stop", task)`` -- stop that attempt if it is running (else ignored);
* ``("drop", key)`` -- forget a replica; ``("exit",)`` -- leave.

Replies: ``("ready", pid, seconds)`` once at start-up, then per task
``("result", task, data)`` or ``("failed", task, error, internal)`` (``error``: the
:class:`~cspace_ompl.errors.CspaceError` itself, or the text of any other exception,
which is our bug: ``internal`` True).

The worker runs in a session of its own and ignores SIGINT (a Ctrl-C at the
terminal is the parent's to handle: it stops the attempts), asks the kernel for
SIGTERM when the thread that started it dies (Linux, when that is the parent's
main thread), and leaves when the socket closes (the parent is gone). OMPL objects live only inside
``plan()``, so nothing is left for nanobind to report at exit.
"""

from __future__ import annotations

import os
import queue
import signal
import sys
import threading
import time
from collections import OrderedDict
from typing import Any

__all__ = ["MAX_REPLICAS", "boot", "result_data", "worker_main"]

#: Replicas a worker keeps (least recently used first out).
MAX_REPLICAS = 32


def _die_with_parent() -> None:
    """Ask Linux to send SIGTERM to this process when its parent dies (best effort)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
    except Exception:  # pragma: no cover - a safety net; the closed pipe is the rule
        pass


def result_data(res) -> dict[str, Any]:
    """A PlanResult as plain data for the pipe (the checker and spec stay behind)."""
    extra = {k: v for k, v in res.extra.items() if k != "checker"}
    return {
        "solved": bool(res.solved),
        "approximate": bool(res.approximate),
        "status": res.status,
        "path": res.path,
        "length": float(res.length),
        "plan_time_s": res.plan_time_s,
        "simplify_time_s": res.simplify_time_s,
        "total_time_s": res.total_time_s,
        "validity_checks": int(res.validity_checks),
        "motion_checks": int(res.motion_checks),
        "planner": res.planner,
        "metric": res.metric,
        "seed": res.seed,
        "extra": extra,
    }


def _warm_up(chk) -> None:
    """A new replica's first checks load its kernels: before any query is timed."""
    import numpy as np

    q = chk.spec.sample(np.random.default_rng(0), 1)[0]
    chk.is_valid(q)
    chk.check_motion(q, q)


class _Worker:
    def __init__(self, conn) -> None:
        self.conn = conn
        self.inbox: queue.Queue = queue.Queue()
        self.replicas: OrderedDict[str, Any] = OrderedDict()
        self.lock = threading.Lock()
        self.task = None  # (task id, StopToken) of the attempt running
        self.early_stops: set = set()  # stops that came before their task

    def read(self) -> None:
        """The reader thread: stops act at once, everything else goes to the inbox."""
        while True:
            try:
                msg = self.conn.recv()
            except (EOFError, OSError):  # the parent is gone
                msg = ("exit",)
            if msg[0] == "stop":
                with self.lock:
                    if self.task is not None and self.task[0] == msg[1]:
                        self.task[1].stop()
                    else:
                        self.early_stops.add(msg[1])
                continue
            if msg[0] == "exit":
                with self.lock:
                    if self.task is not None:
                        self.task[1].stop()
                self.inbox.put(msg)
                return
            self.inbox.put(msg)

    def replica(self, key: str, sync):
        from .._limits import set_limit
        from ..collision._replica import apply_update, checker_from_recipe, fingerprint

        if sync is not None and "recipe" in sync:
            for name, value in sync.get("limits", {}).items():
                set_limit(name, value)
            chk = checker_from_recipe(sync["recipe"])
            _warm_up(chk)
            self.replicas[key] = chk
            while len(self.replicas) > MAX_REPLICAS:
                self.replicas.popitem(last=False)
        else:
            chk = self.replicas.get(key)
            if chk is None:  # the parent's bookkeeping is behind ours: our bug
                raise RuntimeError(f"worker {os.getpid()} has no replica {key}")
            if sync is not None:
                apply_update(chk, sync["update"], sync["attached"])
        self.replicas.move_to_end(key)
        if sync is not None and sync.get("fingerprint") is not None:
            mine = fingerprint(chk)
            if mine != sync["fingerprint"]:
                self.replicas.pop(key, None)
                raise RuntimeError(
                    f"worker {os.getpid()}: replica {key} does not match its checker after "
                    "the update (fingerprints differ)"
                )
        return chk

    def run_plan(self, task, key, sync, kwargs, deadline) -> None:
        from ..errors import CspaceError
        from ..planning import plan
        from ..planning._stop import StopToken, stopping

        token = StopToken()
        with self.lock:
            self.task = (task, token)
            if task in self.early_stops:
                self.early_stops.discard(task)
                token.stop()
        try:
            chk = self.replica(key, sync)
            if deadline is not None:  # a portfolio's attempts share one deadline
                left = deadline - time.monotonic()
                kwargs = {**kwargs, "time": max(left, 1e-3)}  # a time out is reported
            cpu = time.process_time()
            with stopping(token):
                res = plan(chk, **kwargs)
            data = result_data(res)
            data["cpu_s"] = time.process_time() - cpu
            reply = ("result", task, data)
        except CspaceError as exc:  # pickles whole (errors.py)
            reply = ("failed", task, exc, False)
        except Exception as exc:  # our bug: the parent says so in the attempt's entry
            reply = ("failed", task, f"{type(exc).__name__}: {exc}", True)
        finally:
            with self.lock:
                self.task = None
        self.conn.send(reply)

    def run_sync(self, key, sync) -> None:
        from ..errors import CspaceError

        t0 = time.perf_counter()
        try:
            self.replica(key, sync)
            reply = ("synced", key, time.perf_counter() - t0)
        except CspaceError as exc:
            reply = ("sync_failed", key, exc, False)
        except Exception as exc:
            reply = ("sync_failed", key, f"{type(exc).__name__}: {exc}", True)
        self.conn.send(reply)

    def loop(self) -> None:
        while True:
            msg = self.inbox.get()
            kind = msg[0]
            if kind == "exit":
                return
            if kind == "drop":
                self.replicas.pop(msg[1], None)
            elif kind == "sync":
                self.run_sync(*msg[1:])
            elif kind == "plan":
                self.run_plan(*msg[1:])


def boot() -> None:
    """``python -c "from cspace_ompl.parallel._worker import boot; boot()" FD PDEATH``."""
    from multiprocessing.connection import Connection

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.argv[2] == "1":
        _die_with_parent()
    worker_main(Connection(int(sys.argv[1])))


def worker_main(conn) -> None:
    """The worker's life (see the module docstring)."""
    t0 = time.perf_counter()
    worker = _Worker(conn)
    try:
        # what every attempt needs: OMPL, the planning modules, the kernels
        from ..collision._provider import kernels
        from ..planning import plan  # noqa: F401  (the planning modules)
        from ..planning._callbacks import make_callbacks  # noqa: F401  (OMPL, the callbacks)
        from ..planning._rrtc import warm_up

        kernels()
        warm_up()  # PORTFOLIO's CompiledRRTConnect attempts: numba loads before any query
        conn.send(("ready", os.getpid(), time.perf_counter() - t0))
    except Exception as exc:  # pragma: no cover - reported by the parent as a start-up error
        conn.send(("broken", os.getpid(), f"{type(exc).__name__}: {exc}"))
        return
    reader = threading.Thread(target=worker.read, name="cspace-ompl-worker-reader", daemon=True)
    reader.start()
    try:
        worker.loop()
    finally:
        worker.replicas.clear()
        try:
            conn.close()
        except OSError:
            pass
