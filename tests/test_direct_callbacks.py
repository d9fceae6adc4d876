"""The direct checker callbacks and the one-call state read (issue: Performance II).

``plan()`` hands OMPL callbacks that call a RobotChecker's undecorated
``is_valid``/``check_motion`` under its lock and read states with one
``serialize`` call into a reused buffer. These tests prove that this changes
no value: the state reads equal OMPL's own index reads on every component
type, the callbacks give the public methods' verdicts through OMPL, and a
seeded plan returns the same path either way.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl._ompl import og
from cspace_ompl.planning import _callbacks
from cspace_ompl.scene import load_scene
from cspace_ompl.spaces import OmplSpace

DATA = Path(__file__).resolve().parent / "data"

SPECS = {
    "T2xI": lambda: co.circle("a") * co.interval("x", -1.0, 2.0) * co.circle("b"),
    "SE2": lambda: co.se2(),
    "SE3xS1": lambda: co.se3() * co.circle(),
    "box": lambda: co.box([-1.0, -2.0], [1.0, 2.0]),
}


@pytest.mark.parametrize("metric", ["wrapped", "naive"])
@pytest.mark.parametrize("name", sorted(SPECS))
def test_state_reads_equal_index_reads(name, metric):
    spec = SPECS[name]()
    osp = OmplSpace(spec, metric)
    assert osp.state_reader() is not None  # the serialised layout was recognised
    read = osp.state_reader()
    state = osp.space.allocState()
    for q in spec.sample(np.random.default_rng(3), 40):
        osp.state_from_config(q, state)
        ref = np.array([osp.space.getValueAddressAtIndex(state, i) for i in range(osp.n_reals)])
        got = osp.reals_from_state(state)
        assert np.array_equal(got, ref)
        assert np.array_equal(read(state), ref)
    # reals_from_state returns a new array each time; the reader reuses its buffer
    assert osp.reals_from_state(state) is not osp.reals_from_state(state)
    assert read(state) is read(state)


@pytest.fixture(scope="module")
def table():
    scene = load_scene(DATA / "scenes" / "arm7_mesh_table.yaml")
    return scene.checker, scene.queries[0]


def _setups(chk):
    osp = OmplSpace(chk.spec)
    out = {}
    for direct in (False, True):
        _callbacks.DIRECT_CALLBACKS = direct
        try:
            ss = og.SimpleSetup(osp.space)
            si = ss.getSpaceInformation()
            st, ed = _callbacks.make_callbacks(
                si, osp, chk, chk.is_valid, chk.check_motion, "wrapped", float("inf")
            )
        finally:
            _callbacks.DIRECT_CALLBACKS = True
        si.setStateValidityChecker(st)
        si.setMotionValidator(ed)
        si.setup()
        out[direct] = (ss, si, st, ed)
    return osp, out


def test_direct_callbacks_give_the_public_verdicts(table):
    chk, _ = table
    osp, setups = _setups(chk)
    assert type(setups[True][2]).__name__ == "_DirectStateChecker"
    assert type(setups[True][3]).__name__ == "_DirectEdgeValidator"
    assert type(setups[False][2]) is _callbacks.StateChecker
    rng = np.random.default_rng(11)
    Q = chk.spec.sample(rng, 600)
    states = [osp.state_from_config(q) for q in Q]
    expected = [chk.is_valid(q) for q in Q]
    assert 0 < sum(expected) < len(expected)  # both verdicts occur
    for direct in (False, True):
        si = setups[direct][1]
        assert [si.isValid(s) for s in states] == expected
    valid = Q[np.array(expected)]
    edges = [(valid[i], valid[i + 1]) for i in range(0, min(len(valid) - 1, 120), 2)]
    exp_e = [chk.check_motion(a, b) for a, b in edges]
    assert 0 < sum(exp_e) < len(exp_e)
    pairs = [(osp.state_from_config(a), osp.state_from_config(b)) for a, b in edges]
    for direct in (False, True):
        si = setups[direct][1]
        assert [si.checkMotion(a, b) for a, b in pairs] == exp_e


def test_a_seeded_plan_is_the_same_with_direct_callbacks(table):
    chk, q = table
    results = {}
    for direct in (False, True):
        _callbacks.DIRECT_CALLBACKS = direct
        try:
            results[direct] = co.plan(chk, q.start, q.goal, time=5.0, seed=4)
        finally:
            _callbacks.DIRECT_CALLBACKS = True
    a, b = results[False], results[True]
    assert a.solved and b.solved
    assert a.motion_checks == b.motion_checks
    np.testing.assert_array_equal(a.path, b.path)


def test_a_plain_function_checker_keeps_the_public_path(table):
    chk, _ = table
    osp = OmplSpace(chk.spec)
    ss = og.SimpleSetup(osp.space)
    si = ss.getSpaceInformation()
    seen = []

    def is_valid(q):
        seen.append(q)
        return True

    st, ed = _callbacks.make_callbacks(si, osp, None, is_valid, None, "wrapped", float("inf"))
    assert type(st) is _callbacks.StateChecker and ed is None
    si.setStateValidityChecker(st)
    si.setup()
    s1 = osp.state_from_config(np.full(chk.spec.n_coords, 0.1))
    s2 = osp.state_from_config(np.full(chk.spec.n_coords, 0.2))
    assert si.isValid(s1) and si.isValid(s2)
    # a user function may keep its argument: each call gets its own array
    assert seen[0] is not seen[1]
    np.testing.assert_allclose(seen[0], 0.1)


def test_phase_split_times_the_direct_callbacks_and_restores_them(table):
    from cspace_ompl.bench.perf_startup import phase_split

    chk, q = table
    patched = [
        (_callbacks.StateChecker, "__call__"),
        (_callbacks._DirectStateChecker, "__call__"),
        (_callbacks.EdgeValidator, "checkMotion"),
        (_callbacks._DirectEdgeValidator, "checkMotion"),
    ]
    before = [cls.__dict__[name] for cls, name in patched]
    from cspace_ompl.planning import _plan

    verify = _plan._dense_verify
    ph = phase_split(chk, q, seed=4, time_limit=5.0)
    assert ph["solved"]
    assert _plan._dense_verify is verify  # skipped in the timed run only, restored
    assert 0.0 <= ph["dense_recheck_ms"] <= ph["total_ms"]
    # every OMPL callback went through the timed direct path: one kernel call or more
    # per check, and the parts fit inside the planning time
    assert ph["checks"] > 0 and ph["kernel_calls"] >= ph["checks"]
    parts = ph["state_evaluations_ms"] + ph["fcl_ms"] + ph["checker_python_ms"]
    assert 0 < parts <= ph["total_ms"]
    for (cls, name), fn in zip(patched, before):
        assert cls.__dict__[name] is fn, f"{cls.__name__}.{name} was not restored"
    assert "is_valid" not in chk.__dict__ and "_state_free" not in chk.__dict__
