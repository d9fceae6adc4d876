"""Argument checks at the public boundary: a wrong argument is an :class:`InputError` here.

Every public function, constructor and method checks its arguments at its top
with these helpers, before any work, so that a wrong type, shape or value is
refused with the argument's name and the fix, and everything raised deeper is
known to be the library's own error (see :mod:`cspace_ompl._api_guard`):

* :func:`check_real`, :func:`check_int`, :func:`check_bool`, :func:`check_str`
  -- one scalar (a bool is never a number);
* :func:`check_array`, :func:`check_config`, :func:`check_configs` -- finite
  float arrays of a given shape;
* :func:`check_path` -- a file name (``str`` or ``os.PathLike``);
* :func:`check_instance`, :func:`check_sequence`, :func:`check_mapping` --
  objects of a kind;
* :func:`check_rng` -- a ``numpy.random.Generator`` (or a seed for one).

Each takes the argument's ``name`` as the user wrote it (``"q"``, ``"seed"``)
and an ``error`` class (``InputError`` unless the function documents another
:class:`CspaceError` subclass).
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .errors import CspaceError, InputError

__all__ = [
    "check_array",
    "check_bool",
    "check_config",
    "check_configs",
    "check_instance",
    "check_int",
    "check_mapping",
    "check_path",
    "check_real",
    "check_rng",
    "check_sequence",
    "check_size",
    "check_str",
]

Error = type[CspaceError]


def _show(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _kind(value) -> str:
    return type(value).__name__


def check_real(
    value,
    name: str,
    *,
    lo: float | None = None,
    hi: float | None = None,
    finite: bool = True,
    error: Error = InputError,
) -> float:
    """``value`` as a float: a real number (never a bool), finite, in ``[lo, hi]``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise error(f"{name} {_show(value)} is not a number", hint=f"give {name} as a number")
    x = float(value)
    if math.isnan(x) or (finite and math.isinf(x)):
        raise error(f"{name} {_show(value)} is not finite", hint=f"give {name} as a finite number")
    if (lo is not None and x < lo) or (hi is not None and x > hi):
        span = f"[{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"
        raise error(f"{name} {_show(value)} is outside {span}", hint=f"give {name} in {span}")
    return x


def check_int(
    value,
    name: str,
    *,
    lo: int | None = None,
    hi: int | None = None,
    error: Error = InputError,
) -> int:
    """``value`` as an int: an integer (never a bool, never a float), in ``[lo, hi]``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise error(
            f"{name} {_show(value)} is not an integer", hint=f"give {name} as a whole number"
        )
    n = int(value)
    if (lo is not None and n < lo) or (hi is not None and n > hi):
        span = f"[{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}]"
        raise error(f"{name} {n} is outside {span}", hint=f"give {name} in {span}")
    return n


def check_bool(value, name: str, *, error: Error = InputError) -> bool:
    """``value`` as a bool: ``True`` or ``False`` only (numpy's too)."""
    if not isinstance(value, (bool, np.bool_)):
        raise error(f"{name} {_show(value)} is not true or false", hint=f"give {name}=True/False")
    return bool(value)


def check_str(
    value, name: str, *, choices: Sequence[str] | None = None, error: Error = InputError
) -> str:
    """``value`` as a str, one of ``choices`` if given."""
    if not isinstance(value, str):
        hint = f"one of {', '.join(map(repr, choices))}" if choices else "a string"
        raise error(f"{name} {_show(value)} is not a string", hint=f"give {name} as {hint}")
    if choices is not None and value not in choices:
        raise error(
            f"{name} {value!r} is not one of {', '.join(map(repr, choices))}",
            hint=f"give {name} as one of them",
        )
    return value


def check_path(value, name: str = "path", *, error: Error = InputError) -> Path:
    """``value`` as a :class:`~pathlib.Path`: a ``str`` or ``os.PathLike`` naming a file."""
    if isinstance(value, (str, os.PathLike)):
        try:
            text = os.fspath(value)
        except TypeError:  # a PathLike whose __fspath__ gives bytes or junk
            text = None
        if isinstance(text, str) and text and "\0" not in text:
            return Path(text)
    raise error(
        f"{name} {_show(value)} is not a file name ({_kind(value)})",
        hint=f"give {name} as a str or pathlib.Path",
    )


def check_array(
    value,
    name: str,
    *,
    shape: tuple | None = None,
    ndim: int | Sequence[int] | None = None,
    finite: bool = True,
    error: Error = InputError,
) -> np.ndarray:
    """``value`` as a float64 array: numbers only, finite, of ``shape`` (``None`` = any size).

    ``shape=(None, 3)`` accepts any number of rows of 3; ``ndim=(1, 2)`` any
    shape of one or two axes.
    """
    if isinstance(value, (str, bytes, Mapping)) or value is None:
        raise error(f"{name} {_show(value)} is not an array of numbers", hint=_shape_hint(shape))
    try:
        with np.errstate(all="ignore"):
            arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise error(
            f"{name} {_show(value)} is not an array of numbers", hint=_shape_hint(shape)
        ) from None
    ndims = (ndim,) if isinstance(ndim, int) else ndim
    if shape is not None:
        ok = arr.ndim == len(shape) and all(s is None or s == n for s, n in zip(shape, arr.shape))
    else:
        ok = ndims is None or arr.ndim in ndims
    if not ok:
        want = _shape_text(shape) if shape is not None else f"{' or '.join(map(str, ndims))}-D"
        raise error(f"{name} has shape {arr.shape}, expected {want}", hint=_shape_hint(shape))
    if finite and not np.all(np.isfinite(arr)):
        raise error(f"{name} contains NaN or infinity", hint=f"give {name} as finite numbers")
    return arr


def _shape_text(shape) -> str:
    parts = ["N" if s is None else str(s) for s in shape]
    return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"


def _shape_hint(shape) -> str:
    return f"give an array of shape {_shape_text(shape)}" if shape else "give an array of numbers"


def check_config(q, d: int, name: str = "q", *, error: Error = InputError) -> np.ndarray:
    """One configuration: a finite float array of shape ``(d,)``."""
    return check_array(q, name, shape=(d,), error=error)


def check_configs(q, d: int, name: str = "q", *, error: Error = InputError) -> np.ndarray:
    """One configuration ``(d,)`` or a batch ``(N, d)``, finite floats."""
    arr = check_array(q, name, ndim=(1, 2), error=error)
    if arr.shape[-1] != d:
        raise error(
            f"{name} has shape {arr.shape}, expected ({d},) or (N, {d})",
            hint=f"give {d} coordinates per configuration",
        )
    return arr


def check_instance(value, kind, name: str, *, what: str | None = None, error: Error = InputError):
    """``value`` itself, refused unless it is an instance of ``kind`` (a class or tuple)."""
    if not isinstance(value, kind):
        if what is None:
            kinds = kind if isinstance(kind, tuple) else (kind,)
            what = " or ".join(k.__name__ for k in kinds)
        raise error(
            f"{name} is not a {what} (got {_kind(value)} {_show(value)})",
            hint=f"pass a {what} as {name}",
        )
    return value


def check_sequence(value, name: str, *, what: str = "items", error: Error = InputError) -> list:
    """``value`` as a list: any sequence or iterable but a str, bytes or mapping."""
    text = f"{name} {_show(value)} is not a sequence of {what}"
    if isinstance(value, (str, bytes, Mapping)) or value is None:
        raise error(text, hint=f"give a list of {what}")
    try:
        return list(value)
    except TypeError:
        raise error(text, hint=f"give a list of {what}") from None


def check_mapping(value, name: str, *, what: str = "a mapping", error: Error = InputError):
    """``value`` itself, refused unless it is a mapping (a dict)."""
    if not isinstance(value, Mapping):
        raise error(f"{name} {_show(value)} is not {what}", hint=f"give {name} as a dict")
    return value


def check_size(size, name: str = "size", *, error: Error = InputError):
    """A sample count or shape: ``None``, an integer >= 0, or a tuple of them."""
    if size is None:
        return None
    if isinstance(size, tuple):
        return tuple(check_int(s, f"{name} entry", lo=0, error=error) for s in size)
    return check_int(size, name, lo=0, error=error)


def check_rng(rng, name: str = "rng", *, error: Error = InputError) -> np.random.Generator:
    """``rng`` itself, refused unless it is a ``numpy.random.Generator``.

    (A seed is checked by :func:`cspace_ompl._seeds.check_seed`, the one seed rule.)
    """
    if isinstance(rng, np.random.Generator):
        return rng
    raise error(
        f"{name} {_show(rng)} is not a numpy.random.Generator",
        hint=f"pass {name}=numpy.random.default_rng(SEED)",
    )
