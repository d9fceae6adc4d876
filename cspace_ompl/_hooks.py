"""Entry points a lower layer calls and a higher layer provides.

``plan(..., portfolio=N)`` (planning) runs its attempts in worker processes
that rebuild a robot checker (collision) -- a job for :mod:`cspace_ompl.parallel`,
which sits above both. planning may not import it (``tests/test_layering.py``),
so the package facade (``cspace_ompl/__init__.py``, which runs before any
submodule is imported) registers a small trampoline here, and ``plan()`` looks
it up by name. The trampoline imports the parallel package on first use, so
``import cspace_ompl`` stays as light as it was.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = ["hook", "register_hook"]

_HOOKS: dict[str, Callable[..., Any]] = {}


def register_hook(name: str, fn: Callable[..., Any]) -> None:
    """Provide the entry point ``name`` (a later registration replaces it)."""
    _HOOKS[name] = fn


def hook(name: str) -> Callable[..., Any]:
    """The entry point ``name``; a missing one is our bug (the facade registers them)."""
    fn = _HOOKS.get(name)
    if fn is None:
        raise RuntimeError(f"cspace_ompl: no {name!r} entry point is registered")
    return fn
