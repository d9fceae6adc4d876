"""Whose exception is it: the user's checker's, or cspace_ompl's own?

``plan()`` calls validity and edge checks that may be the user's own functions
(``is_valid=lambda q: ...``) or the library's (a
:class:`~cspace_ompl.collision.RobotChecker`). An exception raised by the
user's function is reported as a :class:`~cspace_ompl.errors.PlanningError`
("the validity checker raised ...": the user has to fix it). An exception
raised inside the library's own code is a bug of cspace_ompl and propagates as
itself, so that the CLI reports it as an internal error (exit 3), never as the
user's mistake.

:func:`user_raised` decides from the traceback: the exception is the user's
when it passed through the code of one of the user's callables.
"""

from __future__ import annotations

import inspect
import types

__all__ = ["check_takes", "is_own", "user_raised"]

_PACKAGE = __name__.split(".")[0]


def _module_of(fn) -> str:
    owner = getattr(fn, "__self__", None)
    if owner is not None and not isinstance(owner, types.ModuleType):
        return type(owner).__module__ or ""
    return getattr(fn, "__module__", None) or ""


def is_own(fn) -> bool:
    """Whether ``fn`` (a function, a bound method, a callable object) is cspace_ompl's."""
    mod = _module_of(fn)
    return mod == _PACKAGE or mod.startswith(_PACKAGE + ".")


def check_takes(fn, n: int, name: str, what: str) -> None:
    """Refuse a user's check ``fn`` that cannot be called with ``n`` positional arguments.

    Checked before planning: called inside OMPL, such a function fails at the call,
    before its own code runs, and the failure could not be told from the library's.
    """
    if fn is None or is_own(fn):
        return
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):  # a builtin without a signature: nothing to tell
        return
    try:
        sig.bind(*([None] * n))
    except TypeError as exc:
        from ..errors import PlanningError

        raise PlanningError(
            f"{name} cannot be called with {n} configuration{'s' if n > 1 else ''} ({exc})",
            element=name,
            hint=f"pass {what}",
        ) from None


def _code_of(fn):
    fn = getattr(fn, "__func__", fn)
    code = getattr(fn, "__code__", None)
    if code is None:  # a callable object: the code of its class's __call__
        call = None
        for klass in type(fn).__mro__:
            call = vars(klass).get("__call__")
            if call is not None:
                break
        code = getattr(call, "__code__", None)
    return code


def user_raised(exc: BaseException, fns) -> bool:
    """Whether ``exc`` came from one of the user's callables among ``fns``.

    ``fns`` are the checks ``plan()`` was given (``None`` entries are skipped).
    The library's own callables never count. A user callable whose code cannot
    be seen (a builtin, a ``functools.partial``) is blamed whenever it is there:
    the library cannot tell, and the user's function is the likelier source.
    """
    users = [f for f in fns if f is not None and not is_own(f)]
    if not users:
        return False
    codes = {_code_of(f) for f in users}
    if None in codes:
        return True
    tb = exc.__traceback__
    while tb is not None:
        if tb.tb_frame.f_code in codes:
            return True
        tb = tb.tb_next
    return False
