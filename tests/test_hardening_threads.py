"""A RobotChecker shared by threads answers exactly as it does alone (issue: Hardening II)."""

from __future__ import annotations

import sys
import threading
from pathlib import Path

import numpy as np

import cspace_ompl as co
from cspace_ompl.scene import load_scene

DATA = Path(__file__).resolve().parent / "data"


def _checker():
    scene = load_scene(DATA / "scenes" / "arm7_mesh_table.yaml")
    return scene.checker


def _run_threads(fn, chunks):
    """Run ``fn`` on each chunk in its own thread, switching threads very often."""
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # the GIL changes hands inside nearly every check
    try:
        return _run(fn, chunks)
    finally:
        sys.setswitchinterval(old)


def _run(fn, chunks):
    out = [None] * len(chunks)
    barrier = threading.Barrier(len(chunks))

    def work(i):
        barrier.wait()
        out[i] = fn(chunks[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(chunks))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return out


def test_shared_checker_verdicts_and_clearances_match_single_threaded():
    chk = _checker()
    spec = chk.spec
    rng = np.random.default_rng(7)
    Q = spec.sample(rng, 4000)
    alone = np.array([chk.is_valid(q) for q in Q])
    edges = [(Q[i], Q[i + 1]) for i in range(0, 200, 2)]
    alone_edges = np.array([chk.check_motion(a, b) for a, b in edges])
    alone_clear = np.array([chk.clearance(q) for q in Q[:120]])
    # Both verdicts must occur, or the comparison proves nothing.
    assert 0 < alone.sum() < len(alone)

    def states(ix):
        return [chk.is_valid(Q[i]) for i in ix]

    parts = np.array_split(np.arange(len(Q))[::-1], 4)  # the threads interleave
    shared = _run_threads(states, [p for p in parts])
    got = np.empty(len(Q), dtype=bool)
    for p, r in zip(parts, shared):
        got[p] = r
    assert np.array_equal(got, alone)

    def motion(ix):
        return [chk.check_motion(*edges[i]) for i in ix]

    eparts = np.array_split(np.arange(len(edges)), 4)
    got_e = np.empty(len(edges), dtype=bool)
    for p, r in zip(eparts, _run_threads(motion, eparts)):
        got_e[p] = r
    assert np.array_equal(got_e, alone_edges)

    def clear(ix):
        return [chk.clearance(Q[i]) for i in ix]

    cparts = np.array_split(np.arange(120), 3)
    got_c = np.empty(120)
    for p, r in zip(cparts, _run_threads(clear, cparts)):
        got_c[p] = r
    np.testing.assert_allclose(got_c, alone_clear, rtol=0, atol=1e-9)


def test_prm_still_plans_with_the_locked_checker():
    chk = _checker()
    scene = load_scene(DATA / "scenes" / "arm7_mesh_table.yaml")
    q = scene.queries[0]
    res = co.plan(chk, q.start, q.goal, planner="PRM", time=5.0, seed=3)
    assert res.solved
    # An independent dense re-check of the returned path.
    from cspace_ompl.scene._validate import validate_path

    assert validate_path(chk, res.path).valid
