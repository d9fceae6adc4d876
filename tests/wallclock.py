"""Wall-clock bounds for tests: the promise on an idle machine, and the margin a loaded
one needs.

The README (Robustness) promises that a plan returns within ``limit × 1.1 + 0.05 s``
**on an idle machine**; ``benchmarks/bench_time_limits.py`` measures that figure, idle
and beside CPU-bound processes. A test runs beside other work (a second test run, the
other users of a 2-core machine), where the scheduler can keep a process off the CPU
for hundreds of milliseconds after its deadline. So a test that bounds a wall-clock
time asserts

.. math:: t \\le 2 \\times \\text{promise} + 0.3\\ \\text{s},

a margin for scheduling, not a new promise. A hang, or an overrun of 10× the limit
(for limits above 0.06 s), still fails it. Speed goals live in benchmarks.
``benchmarks/stress_time_tests.py`` runs the timing tests beside two CPU-bound
processes to prove the margin holds.

On a machine loaded far beyond its cores (a shared 2-core VM at a load average of
15 gives a process an eighth of a core), no fixed margin holds: 50 ms of work after
a deadline take 400 ms. :class:`SchedClock` therefore also reads how long the
measuring thread sat in the run queue, runnable but waiting for a CPU (Linux's
per-thread ``schedstat``), and ``SchedClock.busy`` is the wall time less
that wait: the time an idle machine would have shown, on-CPU and sleeping time
alike. Tests bound ``busy`` by the margin above. A plan that overruns by its own
work, sleeps or blocks still counts in full; only the scheduler's delay is taken
out. Where the file is missing, ``busy`` is the wall time.
"""

from __future__ import annotations

import threading
import time

#: The margin: ``SCHEDULING_FACTOR × promise + SCHEDULING_SLACK_S``.
SCHEDULING_FACTOR = 2.0
SCHEDULING_SLACK_S = 0.3


def promise(limit_s: float) -> float:
    """The README's time-limit promise for a plan of ``limit_s`` seconds, on an idle
    machine: ``limit × 1.1 + 0.05``."""
    return 1.1 * limit_s + 0.05


def wall_bound(promise_s: float) -> float:
    """The wall-clock bound a test may assert for a duration promised as ``promise_s``
    on an idle machine: ``2 × promise + 0.3 s``."""
    return SCHEDULING_FACTOR * promise_s + SCHEDULING_SLACK_S


def run_queue_wait_s() -> float:
    """Seconds this thread has spent runnable but waiting for a CPU, since it started
    (the second field of Linux's per-thread ``schedstat``); 0.0 where it is unavailable."""
    try:
        with open(f"/proc/self/task/{threading.get_native_id()}/schedstat") as f:
            return int(f.read().split()[1]) / 1e9
    except (OSError, ValueError, IndexError):
        return 0.0


class SchedClock:
    """``with SchedClock() as c: ...``, then ``c.wall``, ``c.waited`` and
    ``c.busy = c.wall - c.waited`` (seconds; see the module docstring)."""

    def __enter__(self) -> SchedClock:
        self._w0 = run_queue_wait_s()
        self._t0 = time.perf_counter()
        return self

    def __exit__(self, *exc) -> None:
        self.wall = time.perf_counter() - self._t0
        self.waited = max(0.0, run_queue_wait_s() - self._w0)
        self.busy = self.wall - self.waited
