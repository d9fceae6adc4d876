"""Dispatch cost of the compiled edge and state checks: calls that return at once.

An edge with a NaN end returns "out of bounds" before any work, and so does a
state outside the bounds, so these times are the call overhead: argument
unboxing of the compiled entry point (and the Python wrapper, for the
FastPath rows). Rows:

* ``FastPath.check_edge`` / ``check_state``: the library's Python wrappers;
* ``new``: the entry points, ``check_edge(a, b, res, naive, resume, F, I, B,
  proven)`` (9 arguments) and ``check_state(q, F, I, B)`` (4), which build the
  Model/Work NamedTuples inside;
* ``old packed``: the entry points before the restructure (13 and 7 arguments,
  ``benchmarks/_old_kernels.py`` (from git), numba JIT; ``--old`` to include them, they
  compile on first use);
* ``floor``: numba no-ops taking the same argument types: what the dispatch
  of numba's JIT costs before any work.

Best of 5 runs of 50,000 calls, in microseconds, with the kernel provider
(numba JIT or ahead-of-time) named.

    python benchmarks/bench_dispatch.py [--old]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def per_call(fn, n: int = 50_000, repeats: int = 5) -> float:
    fn()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t) / n)
    return best * 1e6


def main() -> None:
    from numba import njit

    from cspace_ompl.scene import load_scene

    sc = load_scene(ROOT / "tests/data/perf/bookshelf_small_1.yaml")
    chk = sc.checker
    s = chk._fast
    a = np.ascontiguousarray(sc.queries[0].start, dtype=float)
    b = a.copy()
    b[0] = np.nan
    q = a.copy()
    q[0] = 1e9
    rows = {
        "edge, FastPath.check_edge": lambda: s.check_edge(a, b, s.radii, 0.01, False),
        "state, FastPath.check_state": lambda: s.check_state(q),
    }
    rows.update({f"{k}, new entry point": v for k, v in s.raw_calls(a, b, q).items()})
    if "--old" in sys.argv:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from _old_kernels import load_old_kernels

        old = load_old_kernels()

        F, I, B, T, counts, proven = s.F, s.I, s.B, s.T, s.counts, s.proven
        rows["check_edge, old packed (13 args)"] = lambda: old.check_edge(
            a, b, 0.01, False, 0, F, I, B, T, F, B, counts, proven
        )
        rows["check_state, old packed (7 args)"] = lambda: old.check_state(q, F, I, B, T, F, B)

    @njit(cache=True)
    def noop_edge(a, b, res, naive, resume, F, I, B, proven):
        return 2

    @njit(cache=True)
    def noop_state(q, F, I, B):
        return 2

    F, I, B, proven = s.F, s.I, s.B, s.proven
    rows["floor: numba no-op, 9 edge args"] = lambda: noop_edge(
        a, b, 0.01, False, 0, F, I, B, proven
    )
    rows["floor: numba no-op, 4 state args"] = lambda: noop_state(q, F, I, B)
    rows["floor: empty Python lambda"] = lambda: None
    print(f"kernel provider: {s.provider}")
    for name, fn in rows.items():
        print(f"{name:40s} {per_call(fn):6.2f} us")


if __name__ == "__main__":
    main()
