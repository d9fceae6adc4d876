"""Planning on every core: a portfolio of attempts per query, and many queries at once.

* ``plan(..., portfolio=N)`` (:mod:`._portfolio`) -- N attempts of one query, here
  and in warm worker processes (:mod:`._pool`), sharing the time limit; the first
  exact solution wins (or, ``deterministic=True``, the lowest-numbered one).
* :func:`plan_many` (:mod:`._batch`) -- many queries over local worker processes
  or a Dask cluster, results in query order, a failed query a row of its own.

This package sits above ``collision`` and ``scene`` (its workers rebuild robot
checkers and load scene files); ``plan()`` reaches it through the hook the
package facade registers (:mod:`cspace_ompl._hooks`).
"""

from ._batch import BatchError, plan_many, plan_problems
from ._pool import close_pool, pool_status
from ._portfolio import MAX_PORTFOLIO, PORTFOLIO, Attempt, attempt_seed

__all__ = [
    "MAX_PORTFOLIO",
    "PORTFOLIO",
    "Attempt",
    "BatchError",
    "attempt_seed",
    "close_pool",
    "plan_many",
    "plan_problems",
    "pool_status",
    "start_pool",
]


def start_pool(checker, workers: int = 1) -> float:
    """Start ``workers`` pool processes with a replica of ``checker`` each, ahead of a
    ``plan(..., portfolio=workers + 1)``; returns the seconds it took (0 when warm)."""
    from ._pool import get_pool

    pool = get_pool()
    with pool.lock:
        t = pool.ensure(workers)
        return t + pool.prepare(pool.alive()[:workers], checker)


from .._api_guard import guard_namespace  # noqa: E402

guard_namespace(globals(), __all__)  # wrong argument types -> InputError
