"""Where the tasks of a sweep run: here, in a local process pool, or on a Dask cluster.

Every executor takes a task function and a list of keyword dicts, calls
``fn(**task)`` for each, and returns the results **in task order**, whatever
order they finished in. A task function must be importable by module path
(it is sent by reference) and must take and return plain data.

Ctrl-C (``KeyboardInterrupt`` in the main thread) stops a sweep: pending tasks
are cancelled, the executor's own worker processes are stopped, and the results
that finished so far come back with ``partial=True``. A task running in this
process may raise a ``KeyboardInterrupt`` with a ``partial_result`` attribute:
that result is kept too (a Benchmark stopped between two of its runs).

No failure loses what finished. A task that raises (an ``Exception``: the task
functions of this package return their failures as results, so this is a task
lost on a Dask worker, or a bug) becomes ``on_failure(task, exc)`` when that is
given, and the sweep goes on; without it, the sweep stops there. A sweep that
cannot go on -- a worker process died (a crash inside C++ kills the process), the
``on_result`` callback raised -- stops at once and comes back with
``partial=True`` and ``error`` saying why, never as an exception.

* :class:`SerialExecutor` -- in this process, one task after another.
* :class:`ProcessPoolExecutor` -- ``concurrent.futures`` with the ``spawn``
  start method: a forked child would inherit OMPL's threads and locks in
  whatever state the parent had them, which is undefined behaviour; a spawned
  child starts a fresh interpreter. Workers ignore SIGINT, so a Ctrl-C at the
  terminal reaches the parent only, which then stops them.
* :class:`DaskExecutor` -- a ``distributed.Client`` connected to a running
  scheduler. Every worker needs cspace_ompl installed and the scene and robot
  files at the same paths as here.
"""

from __future__ import annotations

import asyncio
import concurrent.futures as cf
import multiprocessing
import signal
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError

__all__ = [
    "DaskExecutor",
    "ProcessPoolExecutor",
    "SerialExecutor",
    "SweepOutcome",
    "TaskLost",
    "make_executor",
]

#: Seconds to wait for a Dask scheduler before giving up.
DASK_CONNECT_TIMEOUT = 5.0

#: Called after each finished task: ``on_result(done, total, index, result)``.
ResultCallback = Callable[[int, int, int, Any], None]
#: Makes the result of a task whose call raised: ``on_failure(task, exc)``.
FailureCallback = Callable[[dict, BaseException], Any]


@dataclass
class SweepOutcome:
    """Results in task order (finished tasks only) and whether some are missing.

    Attributes
    ----------
    results : list
        One per finished task, in task order.
    indices : list of int
        The task index of each result.
    partial : bool
        Some tasks have no result: Ctrl-C, or the sweep stopped (``error``).
    total : int
        Tasks in the sweep.
    error : str or None
        Why the sweep stopped before its end, other than Ctrl-C (a worker process
        died, a callback raised); ``None`` otherwise.
    """

    results: list[Any] = field(default_factory=list)
    indices: list[int] = field(default_factory=list)
    partial: bool = False
    total: int = 0
    error: str | None = None


def _collect(
    done: dict[int, Any], total: int, partial: bool, error: str | None = None
) -> SweepOutcome:
    order = sorted(done)
    return SweepOutcome([done[i] for i in order], order, partial or error is not None, total, error)


def _describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}".rstrip(": ")


class _Stop(Exception):
    """The sweep cannot go on; ``args[0]`` says why."""


def _finish(done, i, result, total, on_result) -> None:
    """Record one result and report it; a callback that raises stops the sweep."""
    done[i] = result
    if on_result is not None:
        try:
            on_result(len(done), total, i, result)
        except Exception as exc:
            raise _Stop(f"reporting the result of task {i} failed ({_describe(exc)})") from None


def _failed(task, i, exc, on_failure):
    """The result that stands for a task whose call raised, else stop the sweep."""
    if on_failure is None:
        raise _Stop(f"task {i} failed ({_describe(exc)})") from None
    return on_failure(task, exc)


class SerialExecutor:
    """Run the tasks here, in order."""

    name = "serial"
    description = "serial"

    def run(
        self,
        fn: Callable,
        tasks: Sequence[dict],
        on_result: ResultCallback | None = None,
        on_failure: FailureCallback | None = None,
    ) -> SweepOutcome:
        done: dict[int, Any] = {}
        i = 0
        try:
            for i, task in enumerate(tasks):
                try:
                    result = fn(**task)
                except Exception as exc:
                    result = _failed(task, i, exc, on_failure)
                _finish(done, i, result, len(tasks), on_result)
        except KeyboardInterrupt as exc:
            # A task may hand back what it finished before the interruption.
            partial = getattr(exc, "partial_result", None)
            if partial is not None and i not in done:
                done[i] = partial
            return _collect(done, len(tasks), True)
        except _Stop as stop:
            return _collect(done, len(tasks), True, stop.args[0])
        return _collect(done, len(tasks), False)

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class ProcessPoolExecutor(SerialExecutor):
    """Run the tasks in ``workers`` spawned local processes.

    Parameters
    ----------
    workers : int
        Number of worker processes (at least 1).
    start_method : {"spawn", "forkserver"}
        Never "fork" (see the module docstring).
    """

    name = "processes"

    def __init__(self, workers: int, start_method: str = "spawn") -> None:
        if workers < 1:
            raise InputError(f"--workers {workers} must be at least 1")
        if start_method not in ("spawn", "forkserver"):
            raise InputError(
                f"start method {start_method!r} is not safe with OMPL",
                hint="use 'spawn' or 'forkserver'",
            )
        self.workers = int(workers)
        self.start_method = start_method
        self.description = f"process pool ({self.workers} workers, {start_method})"

    def run(
        self,
        fn: Callable,
        tasks: Sequence[dict],
        on_result: ResultCallback | None = None,
        on_failure: FailureCallback | None = None,
    ) -> SweepOutcome:
        done: dict[int, Any] = {}
        if not tasks:
            return _collect(done, 0, False)
        pool = cf.ProcessPoolExecutor(
            max_workers=min(self.workers, len(tasks)),
            mp_context=multiprocessing.get_context(self.start_method),
            initializer=_ignore_sigint,
        )
        futures: dict[cf.Future, int] = {}
        try:
            futures = {pool.submit(fn, **task): i for i, task in enumerate(tasks)}
            for fut in cf.as_completed(futures):
                i = futures[fut]
                try:
                    result = fut.result()
                except cf.process.BrokenProcessPool:
                    raise
                except Exception as exc:
                    result = _failed(tasks[i], i, exc, on_failure)
                _finish(done, i, result, len(tasks), on_result)
        except KeyboardInterrupt:
            _stop_pool(pool, futures)
            return _collect(done, len(tasks), True)
        except cf.process.BrokenProcessPool as exc:
            # A crash (a signal inside C++) killed a worker; the pool is unusable.
            _stop_pool(pool, futures)
            return _collect(
                done,
                len(tasks),
                True,
                f"a worker process died ({exc}); run with --workers 1 to find the task",
            )
        except _Stop as stop:
            _stop_pool(pool, futures)
            return _collect(done, len(tasks), True, stop.args[0])
        except BaseException:
            _stop_pool(pool, futures)
            raise
        pool.shutdown(wait=True)
        return _collect(done, len(tasks), False)


def _stop_pool(pool: cf.ProcessPoolExecutor, futures) -> None:
    """Cancel what has not started and stop this pool's own worker processes."""
    for fut in futures:
        fut.cancel()
    # The workers are this executor's children: stop them by handle, not by name,
    # so the tasks they are running do not delay the exit.
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    pool.shutdown(wait=True, cancel_futures=True)
    for proc in processes:
        proc.join(timeout=5)


async def _probe(address: str, timeout: float) -> None:
    """Open and close one comm to the scheduler (handshake included)."""
    from .._optional import require

    connect = require("distributed.comm", feature="--dask").connect

    comm = await connect(address, timeout=timeout)
    await comm.close()


class DaskExecutor(SerialExecutor):
    """Run the tasks on a Dask cluster (``distributed``).

    Connecting happens in the constructor, so an unreachable scheduler fails
    before any work starts.

    Parameters
    ----------
    address : str
        The scheduler, e.g. ``tcp://host:8786``.
    timeout : float
        Seconds to wait for the connection.

    Raises
    ------
    InputError
        ``distributed`` is not installed, or the scheduler cannot be reached.
    """

    name = "dask"

    def __init__(self, address: str, timeout: float = DASK_CONNECT_TIMEOUT) -> None:
        from .._optional import require

        Client = require("distributed", feature="--dask").Client
        self.address = address
        self.client = None
        try:
            # A Client that failed to connect blocks for 10 s in its __del__ and
            # prints a traceback at exit; probing with a bare comm first avoids it.
            asyncio.run(_probe(address, timeout))
            self.client = Client(address, timeout=timeout)
        except Exception as exc:  # OSError, TimeoutError, ValueError for a bad address...
            reason = f"{type(exc).__name__}: {str(exc).strip()}".rstrip(": ")
            raise InputError(
                f"cannot reach the Dask scheduler at {address!r} within {timeout:g} s ({reason})",
                element="--dask",
                hint="start one with `dask scheduler` and pass its address, e.g. tcp://host:8786",
            ) from None
        self.description = f"dask ({address})"

    def run(
        self,
        fn: Callable,
        tasks: Sequence[dict],
        on_result: ResultCallback | None = None,
        on_failure: FailureCallback | None = None,
    ) -> SweepOutcome:
        from .._optional import require

        as_completed = require("distributed", feature="--dask").as_completed

        done: dict[int, Any] = {}
        if not tasks:
            return _collect(done, 0, False)
        token = uuid.uuid4().hex[:12]
        futures: list = []
        index: dict[str, int] = {}
        try:
            for i, task in enumerate(tasks):
                key = f"cspace-ompl-{token}-{i}"
                futures.append(self.client.submit(fn, key=key, pure=False, **task))
                index[key] = i
            for fut in as_completed(futures):
                i = index[fut.key]
                try:
                    result = fut.result()
                except Exception as exc:
                    # cspace_ompl missing on the worker, the worker killed, ...
                    result = _failed(tasks[i], i, TaskLost(i, exc), on_failure)
                _finish(done, i, result, len(tasks), on_result)
        except KeyboardInterrupt:
            self.client.cancel(futures)
            return _collect(done, len(tasks), True)
        except _Stop as stop:
            self.client.cancel(futures)
            return _collect(done, len(tasks), True, stop.args[0])
        except BaseException:
            self.client.cancel(futures)
            raise
        return _collect(done, len(tasks), False)

    def close(self) -> None:
        client, self.client = getattr(self, "client", None), None
        if client is not None:
            client.close()


class TaskLost(Exception):
    """A task that raised on a Dask worker (not inside the task function: the task
    functions return their failures), with the fix in its message."""

    def __init__(self, index: int, exc: BaseException) -> None:
        super().__init__(
            f"task {index} failed on a Dask worker ({_describe(exc)}); every worker needs "
            "cspace_ompl installed and the scene files at the same paths"
        )


def make_executor(workers: int | None = None, dask: str | None = None):
    """The executor the command-line flags ask for (``--workers N``, ``--dask ADDRESS``).

    ``--workers 1`` (or neither flag) runs serially.
    """
    if workers is not None and dask is not None:
        raise InputError("give either --workers or --dask, not both")
    if dask is not None:
        return DaskExecutor(dask)
    if workers is None or workers == 1:
        return SerialExecutor()
    return ProcessPoolExecutor(workers)
