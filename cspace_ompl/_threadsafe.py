"""One lock per :class:`~cspace_ompl.collision.RobotChecker`, around every check.

A checker keeps per-call state in FCL objects (the last transforms it pushed)
and in scratch buffers, and the GIL can switch threads in the middle of a
check: two threads sharing a checker then read each other's transforms and
get wrong verdicts (colliding states reported free). Every public check takes
the checker's re-entrant lock for its whole duration, so verdicts and
clearances from several threads equal the single-threaded answers.

PRM keeps working: its second thread's callbacks take the same lock, and a
thread waiting for the lock releases the GIL while it waits, so the holder can
finish. The cost is about 0.1 µs per call, against tens of µs per check.

:func:`unlocked_method` hands the undecorated method and the lock to callers that
take the lock themselves (``plan()``'s OMPL callbacks), skipping the wrapper layers.
"""

from __future__ import annotations

import functools
import threading

__all__ = ["LOCKED_METHODS", "make_thread_safe", "unlocked_method"]

#: The public methods of RobotChecker that read or write per-call state.
LOCKED_METHODS = (
    "is_valid",
    "is_valid_batch",
    "check_motion",
    "check_motion_dense",
    "check_motion_exact",
    "motion_bound",
    "motion_states",
    "shape_poses",
    "clearance",
    "collisions",
    "explain",
    "reset_counters",
)


def _lock_of(obj) -> threading.RLock:
    lock = obj.__dict__.get("_check_lock")
    if lock is None:
        # dict.setdefault is atomic under the GIL: two threads get the same lock.
        lock = obj.__dict__.setdefault("_check_lock", threading.RLock())
    return lock


def _locked(fn):
    @functools.wraps(fn)
    def wrapper(self, *args, **kwargs):
        with _lock_of(self):
            return fn(self, *args, **kwargs)

    wrapper.__wrapped_unlocked__ = fn
    return wrapper


def make_thread_safe(cls):
    """Wrap ``cls``'s :data:`LOCKED_METHODS` in the instance's lock (a class decorator)."""
    for name in LOCKED_METHODS:
        fn = cls.__dict__.get(name)
        if fn is not None and not hasattr(fn, "__wrapped_unlocked__"):
            setattr(cls, name, _locked(fn))
    return cls


def unlocked_method(obj, name: str, bound=None):
    """``(fn, lock)`` for a locked public method of ``obj``, for callers that take the
    lock themselves: ``with lock: fn(obj, *args)`` is the same check as ``obj.<name>(*args)``
    without the lock wrapper's layer.

    Returns None unless ``bound`` (default: ``getattr(obj, name)``) is the class's own
    locked method bound to ``obj`` -- an instance attribute or a subclass override
    without the lock keeps its own behaviour.
    """
    if bound is None:
        bound = getattr(obj, name, None)
    cls_fn = getattr(type(obj), name, None)
    raw = getattr(cls_fn, "__wrapped_unlocked__", None)
    if raw is None or getattr(bound, "__self__", None) is not obj:
        return None
    if getattr(bound, "__func__", None) is not cls_fn:
        return None
    return raw, _lock_of(obj)
