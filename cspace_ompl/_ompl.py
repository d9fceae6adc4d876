"""The one place that imports OMPL, and sets up its logging and seeding.

OMPL logs to **stdout** by default, which would corrupt ``--json`` output and
clutter every user's terminal. Importing this module therefore silences OMPL
(``noOutputHandler``); :func:`set_ompl_log` turns messages back on, sent to
stderr or to a file, never to stdout.
"""

from __future__ import annotations

import atexit
import os
import sys

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

__all__ = ["ob", "og", "ou", "seed_ompl", "set_ompl_log"]

_LEVELS = {
    "debug": ou.LOG_DEBUG,
    "info": ou.LOG_INFO,
    "warn": ou.LOG_WARN,
    "warning": ou.LOG_WARN,
    "error": ou.LOG_ERROR,
    "none": ou.LOG_NONE,
}


def set_ompl_log(level: str | None = "warn", path: str | os.PathLike[str] | None = None) -> None:
    """Route OMPL's own log messages (they are off by default).

    Parameters
    ----------
    level : {"debug", "info", "warn", "error", "none"} or None
        Lowest level shown; ``None`` or ``"none"`` silences OMPL again.
    path : path, optional
        File to append messages to; default is standard error.
    """
    from ._checks import check_path, check_str
    from .errors import InputError

    if level is not None:
        check_str(level, "level")
    if path is not None:
        check_path(path, "path")
    if level is None or level == "none":
        _drop_handler()
        ou.noOutputHandler()
        ou.setLogLevel(ou.LOG_NONE)
        return
    if level not in _LEVELS:
        raise InputError(f"unknown OMPL log level {level!r}", hint=f"use one of {sorted(_LEVELS)}")
    target = os.fspath(path) if path is not None else "/dev/stderr"
    if path is None and not os.path.exists(target):  # pragma: no cover - non-POSIX
        sys.stderr.write("cspace_ompl: no /dev/stderr; OMPL log stays off\n")
        return
    global _HANDLER
    handler = ou.OutputHandlerFile(target)
    ou.useOutputHandler(handler)
    _HANDLER = handler  # OMPL keeps a raw pointer: the object must outlive its use
    ou.setLogLevel(_LEVELS[level])


_HANDLER = None


@atexit.register
def _drop_handler() -> None:
    # A bound object still alive in a module global at exit makes nanobind
    # print "leaked instances"; detach and release it first.
    global _HANDLER
    if _HANDLER is not None:
        ou.noOutputHandler()
        _HANDLER = None


def seed_ompl(seed: int) -> None:
    """Seed OMPL's global RNG seed generator, quietly.

    OMPL refuses seed 0 and logs an error when RNGs already exist; neither is
    useful to a user, so the seed passed to OMPL is ``seed mod (2**32 - 1) + 1``
    and the log is muted for the call. Re-seeding does reset the generator, so
    every planner and sampler created *afterwards* repeats its random stream
    (``tests/test_determinism.py`` proves it).
    """
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(int(seed) % (2**32 - 1) + 1)
    finally:
        ou.setLogLevel(level)


ou.noOutputHandler()
ou.setLogLevel(ou.LOG_NONE)
