"""Reading YAML safely and checking its fields, with errors that give the key path.

Every check takes the ``file`` and the key ``path`` (``queries[0].goal``) so
that a :class:`~cspace_ompl.errors.SceneError` says exactly where the problem
is and what was expected.
"""

from __future__ import annotations

import difflib
import math
import os
from collections.abc import Iterable, Mapping
from typing import Any

from ..errors import SceneError

__all__ = [
    "Doc",
    "as_bool",
    "as_list",
    "as_mapping",
    "as_number",
    "as_str",
    "as_vector",
    "check_keys",
    "join",
    "read_yaml",
]


def read_yaml(path: str | os.PathLike[str], what: str = "scene", sinks=None) -> Any:
    """Read a YAML file through the bounded reader and loader.

    Only plain YAML data is accepted (``SafeLoader``: no ``!!python/...``
    tags). The file must be a regular UTF-8 file under the ``max_yaml_mb``
    cap; duplicate keys, alias bombs, deep nesting and huge integers are
    refused (see :mod:`cspace_ompl._yaml`). Every problem is a SceneError.
    ``sinks`` streams top-level lists item by item (:mod:`cspace_ompl._yaml_stream`).
    """
    from .._readers import read_yaml_file

    return read_yaml_file(path, what, SceneError, sinks)


def _join(path: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else str(key)


def check_keys(
    d: Mapping, allowed: Iterable[str], path: str, file, required: Iterable[str] = ()
) -> None:
    """Refuse unknown keys (with a "did you mean") and missing required ones."""
    allowed = list(allowed)
    for key in d:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1, cutoff=0.6)
            hint = f"did you mean '{close[0]}'?" if close else f"known keys: {', '.join(allowed)}"
            raise SceneError(
                f"unknown key '{key}'", file=file, element=_join(path, str(key)), hint=hint
            )
    for key in required:
        if key not in d:
            raise SceneError(
                f"missing key '{key}'",
                file=file,
                element=path or "(top level)",
                hint=f"add '{key}:'",
            )


def as_mapping(v, path: str, file) -> dict:
    if not isinstance(v, Mapping):
        raise SceneError(
            f"expected a mapping, got {_kind(v)}",
            file=file,
            element=path or "(top)",
            hint="write key: value pairs",
        )
    return dict(v)


def as_list(v, path: str, file) -> list:
    if not isinstance(v, (list, tuple)):
        raise SceneError(
            f"expected a list, got {_kind(v)}",
            file=file,
            element=path,
            hint="write [a, b, ...] or a '- item' list",
        )
    return list(v)


def as_str(v, path: str, file, choices: Iterable[str] | None = None) -> str:
    if not isinstance(v, str):
        raise SceneError(
            f"expected a string, got {_kind(v)}",
            file=file,
            element=path,
            hint="write a plain string",
        )
    if choices is not None:
        choices = list(choices)
        if v not in choices:
            close = difflib.get_close_matches(v, choices, n=1, cutoff=0.5)
            hint = f"did you mean '{close[0]}'?" if close else f"use one of {', '.join(choices)}"
            raise SceneError(
                f"'{v}' is not one of {', '.join(choices)}", file=file, element=path, hint=hint
            )
    return v


def as_bool(v, path: str, file) -> bool:
    if not isinstance(v, bool):
        raise SceneError(
            f"expected true or false, got {_kind(v)}",
            file=file,
            element=path,
            hint="write true or false",
        )
    return v


def as_number(v, path: str, file, *, positive: bool = False, nonnegative: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SceneError(
            f"expected a number, got {_kind(v)}",
            file=file,
            element=path,
            hint="write a plain number",
        )
    try:
        x = float(v)
    except OverflowError:  # an integer beyond the float range
        x = math.inf
    if not math.isfinite(x):
        raise SceneError(f"{x} is not finite", file=file, element=path, hint="give a finite number")
    if positive and x <= 0:
        raise SceneError(f"{x} must be > 0", file=file, element=path, hint="give a positive number")
    if nonnegative and x < 0:
        raise SceneError(
            f"{x} must be >= 0", file=file, element=path, hint="give zero or a positive number"
        )
    return x


def as_vector(v, n: int | None, path: str, file, what: str = "numbers") -> list[float]:
    """A list of ``n`` finite numbers (any length if ``n`` is None)."""
    items = as_list(v, path, file)
    if n is not None and len(items) != n:
        raise SceneError(
            f"expected {n} {what}, got {len(items)}",
            file=file,
            element=path,
            hint=f"give exactly {n} values",
        )
    return [as_number(x, _join(path, i), file) for i, x in enumerate(items)]


def _kind(v) -> str:
    if v is None:
        return "nothing (null)"
    return {dict: "a mapping", list: "a list", str: f"the string {v!r}", bool: f"{v}"}.get(
        type(v), f"{type(v).__name__} {v!r}"
    )


join = _join


class Doc:
    """Checked access to one YAML document: the file is bound once.

    Every reader (the scene format, the MoveIt files) goes through one of
    these, so each error names the file and the key path ``where`` without the
    file being threaded through every call. The methods are the ``as_*``
    checks above with the file filled in.
    """

    def __init__(self, file) -> None:
        self.file = str(file)

    def fail(self, where: str, message: str, hint: str | None = None) -> SceneError:
        """A SceneError at key path ``where`` of this file (raise it)."""
        return SceneError(message, file=self.file, element=where or "(top level)", hint=hint)

    def keys(self, d: Mapping, allowed: Iterable[str], where: str, required=()) -> None:
        """Refuse unknown keys (with a "did you mean") and missing required ones."""
        check_keys(d, allowed, where, self.file, required=required)

    def mapping(self, v: Any, where: str, keys=None) -> dict:
        """``v`` as a mapping, its keys checked against ``keys`` when given."""
        d = as_mapping(v, where, self.file)
        if keys is not None:
            check_keys(d, keys, where, self.file)
        return d

    def sequence(self, v: Any, where: str) -> list:
        return as_list(v, where, self.file)

    def number(self, v: Any, where: str, **kw) -> float:
        return as_number(v, where, self.file, **kw)

    def text(self, v: Any, where: str, choices: Iterable[str] | None = None) -> str:
        return as_str(v, where, self.file, choices)

    def boolean(self, v: Any, where: str) -> bool:
        return as_bool(v, where, self.file)

    def numbers(self, v: Any, n: int | None, where: str, what: str = "numbers") -> list[float]:
        return as_vector(v, n, where, self.file, what)

    def unit_rotation(self, q, where: str, stacklevel: int = 3):
        """The (3, 3) rotation of quaternion ``q`` (x, y, z, w); normalised with a warning.

        A zero quaternion is an error; a norm off 1 by more than 1e-6 warns
        (``UserWarning`` naming the file and key path) and is normalised, without
        overflow or underflow at any magnitude (scaled by the largest component first).
        """
        import warnings

        import numpy as np

        from ..topology import matrix_from_quaternion

        q = np.asarray(q, dtype=float)
        scale = float(np.max(np.abs(q))) if q.size else 0.0
        if not scale > 0.0:
            raise self.fail(
                where,
                "zero quaternion: not a rotation",
                "give a unit quaternion [x, y, z, w], e.g. [0, 0, 0, 1]",
            )
        # scaled by its largest component first, so that neither [1e300, 1e300, 0, 0]
        # nor [1e-300, 1e-300, 0, 0] (valid directions) over- or underflows the norm
        unit = q / scale
        length = float(np.linalg.norm(unit))
        unit /= length
        norm = scale * length  # may be inf for the message: no arithmetic follows
        if not abs(norm - 1.0) <= 1e-6:
            warnings.warn(
                f"{self.file}: {where}: quaternion {q.tolist()} has norm {norm:.6g}; normalised",
                UserWarning,
                stacklevel=stacklevel,
            )
        return matrix_from_quaternion(unit)
