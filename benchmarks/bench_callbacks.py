"""Per-call cost of the checker callbacks that OMPL's planners call, in µs.

OMPL reaches the robot checker through ``si.isValid(state)`` (the state
validity callable, :class:`~cspace_ompl.planning._callbacks.StateChecker`) and
``si.checkMotion(s1, s2)`` (the motion validator,
:class:`~cspace_ompl.planning._callbacks.EdgeValidator`). This script calls both
through OMPL's ``SpaceInformation`` (C++ → Python, as a planner does) on a fixed
set of states and edges of one perf scene, and subtracts the compiled kernel's
own time measured on the same inputs in the same run, so that the remainder is
the Python between OMPL and the kernel. Each figure: the median of 3 interleaved rounds, each the
best of ``--repeats`` passes (load only adds time).

    python benchmarks/bench_callbacks.py [--scene cage_2] [--repeats 7]

Columns: ``callback`` (µs per call through OMPL), ``kernel`` (µs per call of
the compiled entry point with ready arguments), ``overhead`` (the difference).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _per_call(fn, items, repeats: int) -> float:
    """Best of ``repeats`` passes over ``items`` (µs per call): the other sessions'
    load only ever adds time, so the minimum is the cost of the call itself."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        for it in items:
            fn(*it)
        times.append((time.perf_counter() - t) / len(items))
    return min(times) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", default="cage_2")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--n", type=int, default=2000)
    args = ap.parse_args()

    from cspace_ompl._ompl import og
    from cspace_ompl.planning._callbacks import make_callbacks
    from cspace_ompl.scene import load_scene
    from cspace_ompl.spaces._ompl_space import OmplSpace

    sc = load_scene(ROOT / "tests" / "data" / "perf" / f"{args.scene}.yaml")
    chk = sc.checker
    spec = chk.spec
    rng = np.random.default_rng(0)
    Q = spec.sample(rng, args.n)
    valid = Q[chk.is_valid_batch(Q)]
    fast = chk._fast
    # states the compiled check decides alone (no FCL call), so that callback minus
    # kernel is the Python in between
    from cspace_ompl.collision._codes import CHECK_UNSURE

    Q = np.array([q for q in Q if fast.check_state(np.ascontiguousarray(q)) != CHECK_UNSURE])
    # edges of the default range (about 1 rad) from valid states
    E = []
    for a in valid[: args.n // 4]:
        b = spec.sample(rng, 1)[0]
        step = spec.wrap(b - a)
        norm = float(np.sum(np.abs(step)))
        E.append((a, spec.wrap(a + step * min(1.0, 1.0 / max(norm, 1e-9)))))

    from cspace_ompl.planning import _callbacks

    ospace = OmplSpace(spec)
    deadline = time.perf_counter() + 3600
    setups = {}
    for direct in (False, True):
        _callbacks.DIRECT_CALLBACKS = direct
        ss = og.SimpleSetup(ospace.space)
        si = ss.getSpaceInformation()
        state_cb, edge_cb = make_callbacks(
            si, ospace, chk, chk.is_valid, chk.check_motion, "wrapped", deadline
        )
        si.setStateValidityChecker(state_cb)
        si.setMotionValidator(edge_cb)
        si.setup()
        setups[direct] = (ss, si, type(state_cb).__name__, type(edge_cb).__name__)
    _callbacks.DIRECT_CALLBACKS = True
    states = [(ospace.state_from_config(q),) for q in Q]
    estates = [(ospace.state_from_config(a), ospace.state_from_config(b)) for a, b in E]
    qs = [(np.ascontiguousarray(q),) for q in Q]
    ea = [(np.ascontiguousarray(a), np.ascontiguousarray(b)) for a, b in E]
    radii, res = chk._bound_radii, chk.resolution

    def kernel_state(q):
        fast._check_state(q, fast.F, fast.I, fast.B, fast.T, fast.SF, fast.SB)

    def kernel_edge(a, b):
        fast.check_edge(a, b, radii, res, False)

    # the same verdicts both ways
    for direct in (False, True):
        si = setups[direct][1]
        assert [si.isValid(*s) for s in states] == [chk.is_valid(q) for q in Q]
        assert [si.checkMotion(*e) for e in estates] == [chk.check_motion(a, b) for a, b in E]
    fn = {
        "state": [setups[False][1].isValid, setups[True][1].isValid, kernel_state],
        "edge": [setups[False][1].checkMotion, setups[True][1].checkMotion, kernel_edge],
    }
    items = {"state": (states, qs), "edge": (estates, ea)}
    res_us = {k: [[], [], []] for k in fn}
    for _ in range(3):  # interleaved, so load changes hit every column alike
        for k in fn:
            for j, f in enumerate(fn[k]):
                res_us[k][j].append(_per_call(f, items[k][1 if j == 2 else 0], args.repeats))
    ss0 = og.SimpleSetup(ospace.space)
    si0 = ss0.getSpaceInformation()
    si0.setStateValidityChecker(lambda s: True)
    si0.setup()
    crossing = _per_call(si0.isValid, states, args.repeats)
    print(
        f"scene {args.scene}: {len(states)} states ({np.mean(chk.is_valid_batch(Q)):.0%} valid), "
        f"{len(estates)} edges; us per call, median of 3 rounds of best-of-{args.repeats} passes"
    )
    print(
        f"{'call':6s} {'public':>9s} {'direct':>9s} {'kernel':>9s} "
        f"{'overhead public':>16s} {'overhead direct':>16s}"
    )
    for k in fn:
        p, d, kk = (statistics.median(v) for v in res_us[k])
        print(f"{k:6s} {p:9.2f} {d:9.2f} {kk:9.2f} {p - kk:16.2f} {d - kk:16.2f}")
    print(f"OMPL -> Python crossing alone (a no-op state callback): {crossing:.2f} us")
    print("public: " + "/".join(setups[False][2:]) + "; direct: " + "/".join(setups[True][2:]))


if __name__ == "__main__":
    main()
