"""Dispatch cost of the compiled edge and state checks: calls that return at once.

An edge with a NaN end returns "out of bounds" before any work, and so does a
state outside the bounds, so these times are the call overhead: argument
unboxing of the compiled entry point (and the Python wrapper, for the
FastPath rows). "positional" calls the array kernels with every array spelled
out (41 and 28 arguments: the entry points before the packed layout);
"packed" calls the packed entry points (13 and 7 arguments). Best of 5 runs
of 50,000 calls, in microseconds, with the kernel provider (numba JIT or
ahead-of-time) named.

    python benchmarks/bench_dispatch.py
"""

from __future__ import annotations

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
    rows.update({f"{k}, packed entry point": v for k, v in s.raw_calls(a, b, q).items()})
    if s.provider == "numba-jit":
        from cspace_ompl.collision import _kernels as K

        rows["check_edge, positional (41 args)"] = lambda: K._check_edge_arrays(
            a, b, s.radii, 0.01, False, s.angle_mask, s.pair_with, s.lo, s.hi, s.rg, s.rp,
            s.base, s.gidx, s.ji, s.jf, s.n_links, s.gi, s.gf, s.starts, s.so, s.si, s.of,
            s.skip, s.pairs, s.pstart, s.pk, s.pv, s.pverts, s.ppar, s.pc_, s.opk, s.opose,
            s.opar, s.wc0, s.pc0, s.qts0, s.proven, s.wact, s.pact, 0, s.counts,
        )  # fmt: skip
        rows["check_state, positional (28 args)"] = lambda: K._check_state_arrays(
            q, s.lo, s.hi, s.base, s.gidx, s.ji, s.jf, s.n_links, s.gi, s.gf, s.starts,
            s.so, s.si, s.of, s.skip, s.pairs, s.pstart, s.pk, s.pv, s.pverts, s.ppar,
            s.pc_, s.opk, s.opose, s.opar, s.wc0, s.pc0, s.qts0,
        )  # fmt: skip
    print(f"kernel provider: {s.provider}")
    for name, fn in rows.items():
        print(f"{name:40s} {per_call(fn):6.2f} us")


if __name__ == "__main__":
    main()
