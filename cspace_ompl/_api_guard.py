"""The public API's boundary: a call that does not fit a signature is an :class:`InputError`.

Each subpackage's ``__init__`` ends with ``guard_namespace(globals(), __all__)``.
That puts a thin facade in front of every public function of the package's
namespace and of every public class's constructor. The facade converts exactly
one thing: a ``TypeError`` that Python raised because the call does not fit the
signature (a missing, unknown or repeated argument). Such an error is raised
before the function's body runs, so its traceback ends in the facade's frame;
:meth:`inspect.Signature.bind` on the same arguments confirms it and words the
message. It is converted only when the caller is not cspace_ompl's own code: a
library call that does not fit is a bug of the library and stays a ``TypeError``.

Everything else is left alone:

* arguments of the wrong type, shape or value are refused by the explicit
  checks each public function, constructor and method makes at its top (the
  helpers of :mod:`cspace_ompl._checks`: ``check_config``, ``check_int``,
  ``check_real``, ``check_path`` ...), which raise :class:`InputError` or the
  documented :class:`CspaceError` subclass -- ``plan(seed="abc")``,
  ``load_robot(None)``, ``World(5)``, ``check_motion(q, q[:2])``;
* any other exception raised inside a public call is an internal error, a bug
  of cspace_ompl: it propagates as itself (the CLI prints one "internal error
  ... this is a bug" line and exits 3, with the traceback under ``--debug``).

Public classes keep their identity and their methods: a method is the class's
own function, called directly by the library and by OMPL (``is_valid``), and a
method called with missing arguments raises Python's own ``TypeError``. Only
``__init__`` gets the facade, which the library's own constructions pass
through at the cost of one call frame and a ``try``. A function's facade is
bound in the public namespace only and takes the function's module and name, so
pickle finds it where the user found it. Inside a package the library calls the
originals; another package imports the package's names (README, Architecture:
privacy), facades included, which a call from the library passes through at the
same cost and is never relabelled by.
"""

from __future__ import annotations

import functools
import inspect
import sys

from .errors import InputError

__all__ = ["guard_function", "guard_namespace"]

_MARK = "__cspace_guarded__"
_PACKAGE = __name__.split(".")[0]


def _binds(fn, args: tuple, kwargs: dict) -> str | None:
    """``None`` when ``args`` and ``kwargs`` fit ``fn``'s signature, else Python's reason."""
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):  # a builtin without a signature: nothing to tell
        return None
    try:
        sig.bind(*args, **kwargs)
    except TypeError as exc:
        return str(exc)
    return None


def _from_library(frame) -> bool:
    """Whether ``frame`` runs code of this package (its own calls are never relabelled)."""
    name = frame.f_globals.get("__name__", "") if frame is not None else ""
    return name == _PACKAGE or name.startswith(_PACKAGE + ".")


def _signature_error(fn, name: str, exc: TypeError, args: tuple, kwargs: dict, frame):
    """The :class:`InputError` for ``exc`` if the call did not fit ``fn``'s signature, else None.

    Python raises such a ``TypeError`` before the function's body runs, so its
    traceback ends in the facade's own frame; :meth:`inspect.Signature.bind`
    confirms it and words it. A call from the library's own code is a bug of the
    library and is never relabelled.
    """
    if exc.__traceback__ is None or exc.__traceback__.tb_next is not None:
        return None  # raised inside the function: not the call's fault
    reason = _binds(fn, args, kwargs)
    if reason is None or _from_library(frame):
        return None
    return InputError(f"{name}(): {reason}", hint=f"call it as {name}{_shown_signature(fn)}")


def _shown_signature(fn) -> str:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return "(...)"
    params = [p.replace(annotation=p.empty) for p in sig.parameters.values() if p.name != "self"]
    return str(sig.replace(parameters=params, return_annotation=sig.empty))


def guard_function(fn, name: str, depth: int = 1):
    """``fn`` behind a facade that converts only a call that does not fit its signature.

    ``depth`` is how many frames up the user's call is (1: the facade's caller).
    """
    if getattr(fn, _MARK, False):
        return fn

    @functools.wraps(fn)
    def guarded(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except TypeError as exc:
            err = _signature_error(fn, name, exc, args, kwargs, sys._getframe(depth))
            if err is None:
                raise
            raise err from exc

    setattr(guarded, _MARK, True)
    return guarded


def _guard_constructor(cls: type) -> None:
    """Give ``cls.__init__`` the same facade (the constructor only: methods stay as written)."""
    init = cls.__dict__.get("__init__")
    if issubclass(cls, BaseException) or not inspect.isfunction(init):
        return
    if getattr(init, _MARK, False):
        return
    cls.__init__ = guard_function(init, cls.__name__)


def guard_namespace(namespace: dict, names) -> None:
    """Put a signature facade in front of the public callables ``names`` of ``namespace``.

    A function is replaced, in ``namespace`` only, by its facade, which takes
    the function's module and name so that pickle finds it where the user found
    it. A class keeps its identity: only its constructor gets the facade.
    """
    for name in names:
        obj = namespace.get(name)
        if isinstance(obj, type):
            _guard_constructor(obj)
        elif inspect.isfunction(obj) and not getattr(obj, _MARK, False):
            guarded = guard_function(obj, name)
            guarded.__module__ = namespace.get("__name__", obj.__module__)
            guarded.__qualname__ = name
            namespace[name] = guarded
