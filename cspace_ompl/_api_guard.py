"""The public API's boundary: wrong arguments become :class:`InputError`, never a bare error.

Each subpackage's ``__init__`` ends with ``guard_namespace(globals(), __all__)``.
That wraps every public function, and the constructor and public methods of
every public class, so that an argument of the wrong type or shape --
``plan(seed="abc")``, ``load_robot(None)``, ``World(5)``,
``check_motion(q, q[:2])`` -- comes out as an :class:`InputError` naming the
call, the exception numpy or Python raised inside it, and the fix ("check the
types and shapes"), with the original exception chained as ``__cause__``
(``--debug`` and ``raise ... from`` keep the full traceback).

What is converted: ``TypeError``, ``ValueError``, ``AttributeError``,
``IndexError``, ``KeyError``, ``OverflowError``, ``ZeroDivisionError`` and
``RecursionError``. A :class:`CspaceError` passes through untouched, as do
``KeyboardInterrupt``, ``SystemExit`` and ``MemoryError``. Functions that
validate their arguments explicitly (``plan``, the loaders, ``World``...) raise
their own, more precise errors first; the guard is the net under the rest.

Only the public names are wrapped: the library's own modules import the
private originals, so the hot paths inside planning pay nothing. A public
method called by OMPL through a checker (``is_valid``) pays one ``try``
(about 0.1 µs).
"""

from __future__ import annotations

import functools
import inspect

from .errors import CspaceError, InputError

__all__ = ["guard_namespace"]

_CONVERTED = (
    TypeError,
    ValueError,
    AttributeError,
    IndexError,
    KeyError,
    OverflowError,
    ZeroDivisionError,
    RecursionError,
)
_MARK = "__cspace_guarded__"


def _convert(name: str, exc: BaseException) -> InputError:
    text = str(exc)
    if len(text) > 200:
        text = text[:197] + "..."
    return InputError(
        f"{name}(): bad argument ({type(exc).__name__}: {text})",
        hint=f"check the types and shapes of the arguments (see help({name.split('.')[-1]}))",
    )


def _guard_function(fn, name: str):
    if getattr(fn, _MARK, False):
        return fn

    @functools.wraps(fn)
    def guarded(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except CspaceError:
            raise
        except _CONVERTED as exc:
            raise _convert(name, exc) from exc

    setattr(guarded, _MARK, True)
    return guarded


def _guard_class(cls: type) -> type:
    if cls.__dict__.get(_MARK, False) or issubclass(cls, BaseException):
        return cls
    for attr, value in list(cls.__dict__.items()):
        if attr != "__init__" and attr.startswith("_"):
            continue
        label = f"{cls.__name__}.{attr}" if attr != "__init__" else cls.__name__
        if isinstance(value, staticmethod):
            setattr(cls, attr, staticmethod(_guard_function(value.__func__, label)))
        elif isinstance(value, classmethod):
            setattr(cls, attr, classmethod(_guard_function(value.__func__, label)))
        elif inspect.isfunction(value):
            setattr(cls, attr, _guard_function(value, label))
    setattr(cls, _MARK, True)
    return cls


def guard_namespace(namespace: dict, names) -> None:
    """Wrap the public callables ``names`` of a package ``namespace`` in place."""
    for name in names:
        obj = namespace.get(name)
        if isinstance(obj, type):
            _guard_class(obj)
        elif inspect.isfunction(obj) and not getattr(obj, _MARK, False):
            guarded = _guard_function(obj, name)
            # Pickle finds functions by module and name: point both at the wrapper.
            guarded.__module__ = namespace.get("__name__", obj.__module__)
            guarded.__qualname__ = name
            namespace[name] = guarded
