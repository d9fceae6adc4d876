"""The FCL oracle: verdicts, self-collision rules, padding, clearance, edge resolution."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.bench.naive import NaiveChecker
from cspace_ompl.collision import Obstacle, RobotChecker, World, bisection_order
from cspace_ompl.robot import load_robot, parse_srdf

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def pose(x=0.0, y=0.0, z=0.0):
    t = np.eye(4)
    t[:3, 3] = [x, y, z]
    return t


def shelf_world():
    return World(
        [
            Obstacle(
                f"box{i}",
                "box",
                (0.2, 0.2, 0.2),
                pose(0.5 * np.cos(i), 0.5 * np.sin(i), 0.3 + 0.1 * i),
            )
            for i in range(10)
        ]
    )


@pytest.fixture(scope="module")
def arm():
    model = load_robot(ROBOTS / "arm7.urdf")
    return RobotChecker(model, shelf_world(), srdf=ROBOTS / "arm7.srdf")


@pytest.mark.parametrize("name", ["arm7.urdf", "arm7_mesh.urdf"])
def test_verdicts_match_an_independent_fcl_check(name):
    """Same verdicts as yourdfpy FK + per-link FCL calls, on random states."""
    model = load_robot(ROBOTS / name)
    chk = RobotChecker(model, shelf_world(), srdf=ROBOTS / name.replace(".urdf", ".srdf"))
    ref = NaiveChecker(model, chk.world, chk.self_pairs, chk.group)
    Q = chk.spec.sample(np.random.default_rng(5), 300)
    fast = chk.is_valid_batch(Q)
    slow = np.array([ref.is_valid(q) for q in Q])
    assert 0.2 < fast.mean() < 0.9  # both verdicts occur
    np.testing.assert_array_equal(fast, slow)
    np.testing.assert_array_equal([chk.is_valid(q) for q in Q[:50]], fast[:50])


def test_mobile_manipulator_and_free_flyer_verdicts():
    ws = [[-2, -2, 0], [2, 2, 1.5]]
    for name in ("mobile_manipulator.urdf", "free_flyer.urdf", "se2_lbody.urdf"):
        model = load_robot(ROBOTS / name, workspace=ws)
        world = World(
            [
                Obstacle("b", "box", (0.6, 0.6, 1.0), pose(0.5, 0.0, 0.5)),
                Obstacle("s", "sphere", (0.3,), pose(-0.8, 0.6, 0.4)),
            ]
        )
        chk = RobotChecker(model, world)
        ref = NaiveChecker(model, world, chk.self_pairs, chk.group)
        Q = chk.spec.sample(np.random.default_rng(2), 150)
        np.testing.assert_array_equal(chk.is_valid_batch(Q), [ref.is_valid(q) for q in Q])


def test_explain_names_link_and_obstacle():
    model = load_robot(ROBOTS / "planar_2r.urdf")
    chk = RobotChecker(model, World([Obstacle("post", "cylinder", (0.2, 1.0), pose(1.5, 0.0))]))
    assert not chk.is_valid([0.0, 0.0])
    assert chk.explain([0.0, 0.0]) == "link 'link2' hits obstacle 'post'"
    assert chk.explain([np.pi / 2, 0.0]) is None
    with pytest.raises(co.PlanningError, match="link 'link2' hits obstacle 'post'"):
        co.plan(chk, [0.0, 0.0], [np.pi / 2, 0.0])
    with pytest.raises(co.PlanningError, match=r"NaN|nan"):
        co.plan(chk, [np.nan, 0.0], [np.pi / 2, 0.0])


def test_out_of_bounds_start_and_goal(arm):
    lo = arm.spec.components[1].lower
    q = np.zeros(8)
    q[1] = lo - 0.1
    assert not arm.is_valid(q)
    with pytest.raises(co.PlanningError, match=r"'joint2' = .* is outside"):
        co.plan(arm, q, np.zeros(8))
    with pytest.raises(co.PlanningError, match="goal"):
        co.plan(arm, np.zeros(8), q)


def test_clearance_is_exact_for_primitives():
    model = load_robot(ROBOTS / "planar_2r.urdf")
    world = World([Obstacle("ball", "sphere", (0.3,), pose(3.0, 0.0, 0.0))])
    chk = RobotChecker(model, world)
    # the stretched arm's tip sphere (r 0.05) is at x = 2: gap = 3 - 0.3 - 2.05
    assert chk.clearance([0.0, 0.0]) == pytest.approx(0.65, abs=1e-6)
    deep = World([Obstacle("ball", "sphere", (0.3,), pose(2.0, 0.0, 0.0))])
    d = RobotChecker(model, deep).clearance([0.0, 0.0])
    assert d < 0 and d == pytest.approx(-0.35, abs=1e-3)  # penetration depth
    assert RobotChecker(model).clearance([0.0, 0.0]) == np.inf


def test_padding_inflates_the_robot():
    model = load_robot(ROBOTS / "planar_2r.urdf")
    world = World([Obstacle("ball", "sphere", (0.3,), pose(2.4, 0.0, 0.0))])  # gap 0.05
    assert RobotChecker(model, world).is_valid([0.0, 0.0])
    assert not RobotChecker(model, world, padding=0.06).is_valid([0.0, 0.0])
    assert not RobotChecker(model, World(world.obstacles, padding=0.06)).is_valid([0.0, 0.0])


def find_self_collision(chk, pair, rng):
    """A configuration whose only problem is the given link pair touching."""
    for _ in range(40000):
        q = chk.spec.sample(rng)
        hits = chk.collisions(q)
        if hits == [f"link '{pair[0]}' hits link '{pair[1]}' (self-collision)"]:
            return q
    raise AssertionError(f"no configuration found where only {pair} collide")


def test_self_collision_honours_srdf_and_acm():
    model = load_robot(ROBOTS / "arm7.urdf")
    srdf = parse_srdf(ROBOTS / "arm7.srdf")
    full = RobotChecker(model)
    disabled = {frozenset((a, b)) for a, b, _ in srdf.disabled}
    adjacent = {frozenset((j.parent, j.child)) for j in model.joints}
    assert not adjacent & {frozenset(p) for p in full.self_pairs}  # adjacent skipped by default
    with_srdf = RobotChecker(model, srdf=srdf)
    assert not disabled & {frozenset(p) for p in with_srdf.self_pairs}
    # a pair the SRDF leaves enabled, seen colliding...
    pair = (
        next(p for p in with_srdf.self_pairs if p == ("link0", "hand"))
        if ("link0", "hand") in with_srdf.self_pairs
        else with_srdf.self_pairs[0]
    )
    q = find_self_collision(with_srdf, pair, np.random.default_rng(0))
    assert not with_srdf.is_valid(q)
    # ...is not checked once the ACM allows it: the state becomes valid
    acm = {"entry_names": list(pair), "entry_values": [[False, True], [True, False]]}
    allowed = RobotChecker(model, srdf=srdf, acm=acm)
    assert pair not in allowed.self_pairs
    assert allowed.is_valid(q)
    assert RobotChecker(model, srdf=srdf, acm=[pair]).is_valid(q)
    assert RobotChecker(model, self_collision=False).is_valid(q)


def test_disabled_pair_is_never_handed_to_fcl(monkeypatch):
    """Spy on fcl.collide: no call may involve a disabled pair's objects."""
    import fcl

    model = load_robot(ROBOTS / "arm7.urdf")
    srdf = parse_srdf(ROBOTS / "arm7.srdf")
    chk = RobotChecker(model, srdf=srdf)
    links = [chk.kin.link_names[i] for i in chk.shape_link]
    owner = {id(o): links[g] for g, o in enumerate(chk.objects)}
    disabled = {frozenset((a, b)) for a, b, _ in srdf.disabled}
    seen = []
    real = fcl.collide

    def spy(o1, o2, *args):
        a, b = owner.get(id(o1)), owner.get(id(o2))
        if a and b:
            seen.append(frozenset((a, b)))
        return real(o1, o2, *args)

    monkeypatch.setattr(fcl, "collide", spy)
    chk.is_valid_batch(chk.spec.sample(np.random.default_rng(1), 400))
    assert seen  # self-collision pairs were checked...
    assert not set(seen) & disabled  # ...but never a disabled one


def test_bisection_order():
    assert bisection_order(8).tolist() == [8, 4, 2, 6, 1, 3, 5, 7]
    for n in (1, 2, 3, 7, 33):
        assert sorted(bisection_order(n).tolist()) == list(range(1, n + 1))


def test_motion_resolution_is_in_the_workspace():
    model = load_robot(ROBOTS / "planar_2r.urdf")
    chk = RobotChecker(model, resolution=0.01)
    # joint1 moves points up to 2 m + capsule radius away; joint2 up to 1.05 m
    np.testing.assert_allclose(chk._radii, [2.05, 1.05], atol=1e-9)
    states = chk.motion_states([0.0, 0.0], [0.1, 0.0])
    assert len(states) == int(np.ceil(0.205 / 0.01))
    # consecutive checked states (in edge order) move the tip by at most 1 cm
    ordered = np.sort(states[:, 0])
    tip_step = 2.05 * np.diff(np.concatenate([[0.0], ordered]))
    assert tip_step.max() <= 0.01 + 1e-12
    # the naive metric checks the long way round
    long = chk.motion_states([0.1, 0.0], [2 * np.pi - 0.1, 0.0], metric="naive")
    short = chk.motion_states([0.1, 0.0], [2 * np.pi - 0.1, 0.0])
    assert len(long) > 25 * len(short)


def thin_wall_world():
    """A 5 mm wall, 1 m wide and 0.45 m high, at x = 0.5 in front of the arm."""
    return World([Obstacle("wall", "box", (0.005, 1.0, 0.45), pose(0.5, 0.0, 0.225))])


def plain_box_spec(chk):
    """The arm as a user of OMPL's Python docs sets it up: one RealVectorStateSpace(8)."""
    lo = [c.lower for c in chk.spec.components]
    hi = [c.upper for c in chk.spec.components]
    return co.box(lo, hi, name="q")


def test_thin_wall_paths_clip_only_with_the_ompl_default():
    """The arm swings from behind to over a thin wall. Planned as a user of OMPL's
    docs would (one RealVectorStateSpace, states every 1% of its extent), every
    path cuts the wall under a dense re-check (joints move ≤ 0.005 rad between
    checked states); with the 1 cm workspace resolution none does."""
    model = load_robot(ROBOTS / "arm7.urdf")
    chk = RobotChecker(model, thin_wall_world(), srdf=ROBOTS / "arm7.srdf")
    goal = np.array([0, 0.6, 0, -1.2, 0, 1.8, 0, 0.0])  # hand beyond the wall
    start = goal.copy()
    start[0] = 2.8  # the same pose, turned to face backwards
    plain = plain_box_spec(chk)

    def clipped(path):
        return not chk.is_valid_batch(chk.spec.densify(path, 0.005)).all()

    def solve(*args, seed, time):  # a loaded machine gets one longer try, same seed
        r = co.plan(*args, seed=seed, time=time)
        return r if r.solved else co.plan(*args, seed=seed, time=4 * time)

    for seed in range(4):
        r = solve(plain, start, goal, chk.is_valid, seed=seed, time=2.0)
        assert r.solved and clipped(r.path)
        r2 = solve(chk, start, goal, seed=seed, time=5.0)
        assert r2.solved and not clipped(r2.path)


def test_checker_input_errors(arm):
    with pytest.raises(co.InputError, match="expected \\(8,\\)"):
        arm.is_valid([0.0, 1.0])
    with pytest.raises(co.InputError, match="padding"):
        RobotChecker(arm.model, padding=-1)
    with pytest.raises(co.InputError, match="resolution"):
        RobotChecker(arm.model, resolution=0)
    assert not arm.is_valid([np.nan] * 8)


def test_wrong_checker_arguments_are_input_errors(arm):
    """mode=, motion=, padding= and resolution= are arguments, not model problems."""
    for kw, text in (({"mode": "bogus"}, "checker mode"), ({"motion": "bogus"}, "motion check")):
        with pytest.raises(co.InputError, match=text):
            RobotChecker(arm.model, **kw)
