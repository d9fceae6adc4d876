"""The self-pair gap tables are lower bounds of FCL's distance, and change no verdict."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cspace_ompl.collision import RobotChecker
from cspace_ompl.collision._pairtable import table_bounds
from cspace_ompl.collision._shapes import fcl_transform
from cspace_ompl.scene import ModelCache, load_scene

PERF = Path(__file__).parent / "data" / "perf"
CACHE = ModelCache()
FREE_MARGIN = 1e-5


@pytest.fixture(scope="module")
def scene():
    return load_scene(PERF / "bookshelf_small_1.yaml", cache=CACHE)


def _pair_distance(chk, Q, p):
    """FCL's distance (and collision) between the two shapes of self pair p, per state."""
    import fcl

    a, b = (int(v) for v in chk._fast.pairs[p])
    poses = chk.shape_poses(Q)
    oa, ob = chk.objects[a], chk.objects[b]
    dist, hit = np.empty(len(Q)), np.empty(len(Q), dtype=bool)
    for s in range(len(Q)):
        oa.setTransform(fcl_transform(poses[s, a]))
        ob.setTransform(fcl_transform(poses[s, b]))
        hit[s] = fcl.collide(oa, ob, fcl.CollisionRequest(), fcl.CollisionResult())
        dist[s] = fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult())
    return dist, hit


def _near_contact(chk, p, rng, n):
    """10 n states where self pair p is within a few mm of contact or just in it: n
    contact points between a free and a colliding state of the pair's two columns
    (bisection on FCL), each moved by -20..+20 mm of the pair's motion bound (the
    true distance moves a third of that or less)."""
    fast = chk._fast
    c0, c1 = int(fast.pti[p, 1]), int(fast.pti[p, 2])
    cols = [c for c in (c0, c1) if c >= 0]
    r = fast.rp[p, cols]
    out = []
    tries = found = 0
    while found < n and tries < 200 * n:
        tries += 1
        q_free = chk.spec.sample(rng, 1)[0]
        q_hit = q_free.copy()
        q_hit[cols] = chk.spec.sample(rng, 1)[0][cols]
        _, h = _pair_distance(chk, np.stack([q_free, q_hit]), p)
        if h[0] or not h[1]:
            continue
        found += 1
        lo, hi = 0.0, 1.0  # free at lo, colliding at hi
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            _, hm = _pair_distance(chk, (q_free + mid * (q_hit - q_free))[None], p)
            lo, hi = (lo, mid) if hm[0] else (mid, hi)
        step = q_hit - q_free
        rate = float(np.sum(r * np.abs(step[cols])))  # metres of bound per unit of t
        for mm in (-20, -10, -5, -2, -1, -0.3, 0.3, 1, 5, 20):
            t = hi + mm * 1e-3 / rate if mm > 0 else lo + mm * 1e-3 / rate
            out.append(q_free + np.clip(t, 0.0, 1.0) * step)
    return np.array(out)


def test_pairs_of_the_wrist_are_tabulated(scene):
    """The wrist link against link 7, the hand and both fingers: two joints each."""
    fast = scene.checker._fast
    names = scene.checker.kin.link_names
    link = [names[li] for li in scene.checker.shape_link]
    tab = {(link[a], link[b]) for p, (a, b) in enumerate(fast.pairs) if fast.pti[p, 0] >= 0}
    assert tab == {
        ("link5", "link7"),
        ("link5", "hand"),
        ("link5", "finger_left"),
        ("link5", "finger_right"),
    }
    assert fast.table_source in ("built", "cached")
    assert np.all(np.isfinite(fast.pt))


def test_table_bound_never_exceeds_fcl_distance(scene):
    """Random states and near-contact states (within 5 mm of contact, both sides)
    of every tabulated pair: bound <= FCL's mesh distance; colliding states never
    get a bound above the free margin; and the bound proves most random states."""
    chk = scene.checker
    fast = chk._fast
    rng = np.random.default_rng(15)
    proven = near = hits = 0
    for p in np.flatnonzero(fast.pti[:, 0] >= 0):
        Q = np.concatenate([chk.spec.sample(rng, 150), _near_contact(chk, p, rng, 8)])
        tb = table_bounds(fast, Q)[:, p]
        dist, hit = _pair_distance(chk, Q, p)
        assert np.all(tb[~hit] <= dist[~hit] + 1e-9), (p, np.max(tb[~hit] - dist[~hit]))
        assert np.all(tb[hit] <= FREE_MARGIN)
        near += int(np.sum(~hit & (dist < 5e-3)))
        hits += int(np.sum(hit))
        proven += int(np.sum(tb[:150] > FREE_MARGIN))
    assert near >= 120 and hits >= 100  # near-contact states are really there
    assert proven > 0.7 * 150 * 4  # the tables do their job


def test_verdicts_near_self_contact_equal_fcl(scene):
    """States and edges grazing the wrist's self contacts: the same verdicts as the
    numpy+FCL reference, with and without the tables; the colliding ones found."""
    chk = scene.checker
    fast = chk._fast
    ref = RobotChecker(
        chk.model, chk.world, joints=chk.group, srdf=None, acm=list(chk.allowed), mode="numpy"
    )
    rng = np.random.default_rng(3)
    Q = np.concatenate([_near_contact(chk, p, rng, 6) for p in np.flatnonzero(fast.pti[:, 0] >= 0)])
    exact = ref.is_valid_batch(Q)
    assert np.sum(~exact) > 20 and np.sum(exact) > 20
    try:
        for on in (True, False):
            fast.use_pair_tables(on)
            assert np.array_equal(chk.is_valid_batch(Q), exact)
            assert np.array_equal(np.array([chk.is_valid(q) for q in Q]), exact)
            # short edges across the contact: from each state to the next one
            for a, b in zip(Q[:-1:3], Q[1::3]):
                want = bool(np.all(ref.is_valid_batch(chk.motion_states(a, b))))
                assert chk.check_motion(a, b) == want
    finally:
        fast.use_pair_tables(True)


def test_tables_need_no_cache(scene, monkeypatch):
    """With the cache off the tables are built, to the same values."""
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", "off")
    chk = scene.checker
    again = RobotChecker(chk.model, chk.world, joints=chk.group, srdf=None, acm=list(chk.allowed))
    assert again._fast.table_source == "built"
    assert np.array_equal(again._fast.pt, chk._fast.pt)


def test_tables_through_the_cache_and_a_corrupt_entry(scene, monkeypatch, tmp_path):
    """Stored on a miss, loaded on a hit (the same values), and a tampered entry is
    refused by its checksum and rebuilt."""
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", str(tmp_path))
    chk = scene.checker

    def fresh():
        return RobotChecker(
            chk.model, chk.world, joints=chk.group, srdf=None, acm=list(chk.allowed)
        )._fast

    first = fresh()
    assert first.table_source == "built"
    (entry,) = (tmp_path / "pair_table").glob("*.npz")
    second = fresh()
    assert second.table_source == "cached"
    assert np.array_equal(second.pt, first.pt)
    # built or cached, the packed buffers are the same bits (the build's scratch is undone)
    for name in ("F", "I", "B"):
        assert np.array_equal(getattr(second, name), getattr(first, name)), name
    with np.load(entry) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["pt"] = arrays["pt"] + 1.0  # larger bounds: unsafe if it were used
    np.savez(entry, **arrays)
    third = fresh()
    assert third.table_source == "built"
    assert np.array_equal(third.pt, first.pt)


def test_table_build_stays_within_its_budget(monkeypatch):
    """A robot with many two-joint pairs or big hulls tabulates only what fits the
    budget (a registry humanoid or flying arm took up to five times longer to load
    without it), and every table built is still a lower bound of FCL's distance."""
    import sysconfig
    import warnings

    from cspace_ompl.collision import _codes as C
    from cspace_ompl.collision import _pairtable as PT
    from cspace_ompl.robot import load_robot

    share = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"
    corpus = share / "example-robot-data" / "robots"
    if not corpus.is_dir():
        pytest.skip("example-robot-data is in the test extra: pip install -e .[test]")
    urdf = corpus / "g1_description" / "urdf" / "g1_29dof_with_hand_rev_1_0.urdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = load_robot(urdf, package_roots=[share], workspace=[[-2, -2, -2], [2, 2, 2]])
        chk = RobotChecker(model)
    fast = chk._fast
    tab = np.flatnonzero(fast.pti[:, C.PTI_OFF] >= 0)
    rp = fast.rp
    candidates = [
        p for p in range(len(rp)) if np.all(np.isfinite(rp[p])) and 1 <= np.sum(rp[p] > 0) <= 2
    ]
    assert len(candidates) > PT.MAX_TABLES  # the budget has something to cut
    assert 0 < len(tab) <= PT.MAX_TABLES
    points = fast.pti[tab, C.PTI_N0] * np.maximum(fast.pti[tab, C.PTI_N1], 1)
    cost = PT.pair_costs(fast.pairs, fast.pstart, fast.pv)[tab]
    assert float(np.sum(points * cost)) <= PT.BUDGET_WORK
    assert int(np.sum(points)) <= PT.BUDGET_POINTS
    # the tables kept are lower bounds of FCL's distance on random states
    rng = np.random.default_rng(2)
    Q = chk.spec.sample(rng, 40)
    bounds = PT.table_bounds(fast, Q)
    for p in tab:
        dist, _ = _pair_distance(chk, Q, int(p))
        assert np.all(bounds[:, p] <= dist + 1e-9)
