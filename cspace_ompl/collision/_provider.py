"""Where the compiled kernels come from: ahead-of-time module, or numba's JIT.

:func:`kernels` returns one namespace with the entry points the fast path
calls (``check_edge``, ``check_state``, ``classify``, ``clearance_bound``,
``edge_bound``, ``interpolate_edge``, ``bisection_order``, ``motion``,
``pair_tables``). When
an ahead-of-time build of :mod:`._kernels` for this source, numba version,
Python and CPU sits in the model cache (see :mod:`._aot`), it is loaded as a
plain extension module -- numba itself is then never imported, which saves
about a second of start-up. Otherwise numba's JIT (with its own on-disk cache)
provides the same functions. Both run the same source, so verdicts agree.

**Compiled before any clock starts.** The JIT kernels a query calls are
compiled (or loaded from numba's on-disk cache) for their fixed signatures
(:data:`._aot.SIGNATURES`) when :func:`kernels` first runs -- when the first
checker's fast path is built -- not lazily at their first call. A lazy compile
ran inside the first query's time limit: with the model cache off (so no
ahead-of-time module) a 1 s query on a two-link arm ended "time limit reached
while checking the start" on every run (about 1 s to load numba's cached code;
about 2 minutes to compile it with numba's cache cold, on a loaded machine). The
fast path passes C-contiguous arrays of exactly these types, so no later call
dispatches to a new specialisation. ``pair_tables`` stays lazy: it runs only
while a fast path is built, outside every query. After a real compile (numba's
cache missed) the garbage it left is collected at once, so that Python's full
collection, which then took over a second, does not run inside the first query.
"""

from __future__ import annotations

import os
from types import SimpleNamespace

__all__ = ["ENTRY_POINTS", "kernels"]

#: The compiled functions callers use, by name in :mod:`._kernels` (``motion`` is
#: ``_motion``).
ENTRY_POINTS = (
    "check_edge",
    "check_state",
    "classify",
    "clearance_bound",
    "edge_bound",
    "interpolate_edge",
    "bisection_order",
    "motion",
    "pair_tables",
)

_CACHED: SimpleNamespace | None = None


def _jit() -> SimpleNamespace:
    from . import _kernels as K

    ns = {name: getattr(K, "_motion" if name == "motion" else name) for name in ENTRY_POINTS}
    warm_up(ns, [n for n in ENTRY_POINTS if n != "pair_tables"])
    return SimpleNamespace(name="numba-jit", **ns)


def warm_up(ns: dict, names) -> None:
    """Compile the JIT entry points ``names`` of ``ns`` for their fixed signatures now
    (numba's own disk cache makes it a load after the first time), so that no
    query's time limit pays for it. Plain Python functions (``NUMBA_DISABLE_JIT=1``)
    are left as they are."""
    from ._aot import SIGNATURES

    if not all(hasattr(ns[n], "compile") for n in names):
        return
    from numba.core.sigutils import normalize_signature

    for name in names:
        args, _ = normalize_signature(SIGNATURES[name][1])
        # the argument types alone: the key numba's cache and dispatch use for a call
        ns[name].compile(tuple(args))
    stats = [getattr(ns[n], "stats", None) for n in names]
    if any(s is not None and sum(s.cache_misses.values()) for s in stats):
        # A real compile leaves a heap of garbage behind; collected now, not by a
        # full collection inside the first query (1-1.6 s each, measured after a cold
        # compile on the loaded 2-core machine: enough to end a 1 s query).
        import gc

        gc.collect()


def kernels() -> SimpleNamespace:
    """The kernels of this process (loaded once): AOT if available, else numba JIT.

    ``CSPACE_OMPL_AOT=off`` forces the JIT kernels.
    """
    global _CACHED
    if _CACHED is None:
        mod = None
        if os.environ.get("CSPACE_OMPL_AOT", "").strip().lower() not in ("off", "0", "no"):
            from ._aot import load

            mod = load()
        if mod is not None:
            _CACHED = SimpleNamespace(
                name="aot", **{name: getattr(mod, name) for name in ENTRY_POINTS}
            )
        else:
            _CACHED = _jit()
    return _CACHED


def after_cli_command() -> None:
    """Called by the ``cspace-ompl`` command line when a command ends: if it ran the
    JIT kernels, start the one-time background ahead-of-time build (see :mod:`._aot`)
    so that later commands start without numba. Never raises."""
    if _CACHED is None or _CACHED.name != "numba-jit" or os.environ.get("CI"):
        return
    try:
        from ._aot import build_in_background

        build_in_background()
    except Exception:  # pragma: no cover - a convenience, never a failure
        pass
