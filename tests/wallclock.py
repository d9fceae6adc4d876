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
"""

from __future__ import annotations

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
