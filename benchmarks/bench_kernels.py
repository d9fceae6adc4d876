"""The compiled kernels before and after the restructure, on the same states, edges
and planning problems, in one invocation.

"old" is main's kernels at 7797e49, read from git by ``benchmarks/_old_kernels.py``
(positional arrays inside, row views in the inner loops); "new" is
``cspace_ompl.collision._kernels``. Both run on the same packed buffers of one
:class:`FastPath` (the new layout keeps every old slot), so only the kernels
differ; the old ones are swapped in on the FastPath instance for the checker
and planning rows. Both are numba JIT (the ahead-of-time module is switched
off here, so the two compile the same way).

Printed per scene, then as medians over the scenes:

* batch state check (``is_valid_batch`` of 400 random states, µs/state, kernel
  only: ``FastPath.classify``);
* single state (the raw ``check_state`` entry point, µs/state, dispatch included);
* edge check (``check_motion`` on 200 edges, FCL for undecided states included,
  µs/edge), and the edge kernel alone (one ``FastPath.check_edge`` call per edge,
  which stops at the first state FCL must decide: no FCL);
* verdicts: disagreements between old and new (states and edges; must be 0);
* planning (``--plan``): RRTConnect, default settings, seeds 1..N, old and new
  interleaved, median plan + simplify ms and the solved count.

    python benchmarks/bench_kernels.py [--scenes bookshelf_small_1 cage_2] [--plan 5]

The first run compiles both kernel sets (a minute or two; cached afterwards).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("CSPACE_OMPL_AOT", "off")

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SCENES = [
    "bookshelf_small_1",
    "bookshelf_tall_1",
    "bookshelf_thin_2",
    "cage_2",
    "table_objects_1",
    "under_table_1",
]
PLAN_SCENES = DEFAULT_SCENES
sys.path.insert(0, str(Path(__file__).resolve().parent))
import _ab_bench as _ab  # noqa: E402  (the shared A/B measurement, next to this file)


def _old_kernels():
    from _old_kernels import load_old_kernels

    return load_old_kernels()


class Swap:
    """The FastPath's entry points: new (as built) or old (adapted to the old
    argument lists on the same buffers)."""

    def __init__(self, fast, old) -> None:
        self.fast = fast
        self.new = (fast._classify, fast._check_edge, fast._check_state)
        F, I, B, T, counts = fast.F, fast.I, fast.B, fast.T, fast.counts
        self.old = (
            lambda Q, stop, F_, I_, B_, st, wc, pc, po, qt: old.classify(
                Q, stop, F, I, B, T, st, wc, pc, po, qt
            ),
            lambda a, b, r, nv, rs, F_, I_, B_, pr: old.check_edge(
                a, b, r, nv, rs, F, I, B, T, F, B, counts, pr
            ),
            lambda q, F_, I_, B_: old.check_state(q, F, I, B, T, F, B),
        )
        self.raw_state = {
            "new": lambda q: fast._check_state(q, F, I, B),
            "old": lambda q: old.check_state(q, F, I, B, T, F, B),
        }

    def use(self, which: str) -> None:
        f = self.fast
        f._classify, f._check_edge, f._check_state = self.old if which == "old" else self.new


def bench_scene(name: str, old, rng, plan_seeds: int) -> dict:
    from cspace_ompl.scene import load_scene

    sc = load_scene(ROOT / "tests/data/perf" / f"{name}.yaml")
    sw = Swap(sc.checker._fast, old)
    out = {"scene": name}
    seeds = plan_seeds if name in PLAN_SCENES else 0
    Q, E = _ab.sample(sc.checker, rng)
    out.update(_ab.measure(sc, sw.use, ("old", "new"), Q, E, seeds, sw.raw_state.get))
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", nargs="*", default=DEFAULT_SCENES)
    ap.add_argument("--plan", type=int, default=5, help="planning seeds per problem (0: none)")
    args = ap.parse_args()
    old = _old_kernels()
    rng = np.random.default_rng(0)
    rows = []
    for name in args.scenes:
        print(f"bench_kernels: {name}", file=sys.stderr, flush=True)
        rows.append(bench_scene(name, old, rng, args.plan))
    _ab.report(rows, ("old", "new"), "old vs new")


if __name__ == "__main__":
    main()
