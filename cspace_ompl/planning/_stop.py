"""Stopping a plan from another thread: the token a portfolio's losing attempts get.

A portfolio (``plan(..., portfolio=N)``, :mod:`cspace_ompl.parallel`) runs one
query several times at once and keeps the first exact solution; the other
attempts must end as soon as that one is in. An attempt runs :func:`plan` under
a :class:`StopToken` (``with stopping(token): plan(...)``); :meth:`StopToken.stop`,
called from any thread, terminates the planner's termination condition -- the
same C++ flag OMPL polls between iterations, so the condition itself stays pure
C++ (see ``_plan._solve``) -- and the plan returns unsolved, without shortening or
re-checking a path nobody will use.

The token is per thread (a context variable): a plan in another thread is not
affected. Without an active token nothing changes and nothing is paid.
"""

from __future__ import annotations

import contextlib
import contextvars
import threading
from collections.abc import Callable, Iterator

__all__ = ["STOPPED_STATUS", "StopToken", "active", "stopping"]

#: The status of a plan ended by :meth:`StopToken.stop`.
STOPPED_STATUS = "stopped: another attempt of the portfolio solved first"

_ACTIVE: contextvars.ContextVar[StopToken | None] = contextvars.ContextVar(
    "cspace_ompl_stop_token", default=None
)


class StopToken:
    """A flag that, once set, terminates the planner it is bound to.

    Thread-safe: :meth:`stop` may be called from any thread, before, during or
    after the plan; a termination bound after :meth:`stop` is called at once.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._stopped = False
        self._bound: list[Callable[[], None]] = []

    @property
    def stopped(self) -> bool:
        return self._stopped

    def stop(self) -> None:
        """Set the flag and terminate every bound planner."""
        with self._lock:
            self._stopped = True
            bound = list(self._bound)
        for terminate in bound:
            terminate()

    @contextlib.contextmanager
    def bound(self, terminate: Callable[[], None]) -> Iterator[None]:
        """Bind a planner's ``ptc.terminate`` while the block runs."""
        with self._lock:
            self._bound.append(terminate)
            stopped = self._stopped
        if stopped:
            terminate()
        try:
            yield
        finally:
            with self._lock:
                self._bound.remove(terminate)


def active() -> StopToken | None:
    """The token of the plan running in this thread (context), or None."""
    return _ACTIVE.get()


@contextlib.contextmanager
def stopping(token: StopToken) -> Iterator[StopToken]:
    """Plans inside the block can be stopped by ``token.stop()``."""
    reset = _ACTIVE.set(token)
    try:
        yield token
    finally:
        _ACTIVE.reset(reset)
