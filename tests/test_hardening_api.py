"""Hardening II, in process: the API walk, the loaders' rules, the planner's limits."""

from __future__ import annotations

import importlib
import inspect
import re
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from wallclock import promise, wall_bound

import cspace_ompl as co
from cspace_ompl import _limits
from cspace_ompl._yaml import load_json, load_yaml
from cspace_ompl.errors import CspaceError, InputError, PlanningError, SceneError

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = [
    "cspace_ompl",
    "cspace_ompl.topology",
    "cspace_ompl.spaces",
    "cspace_ompl.robot",
    "cspace_ompl.collision",
    "cspace_ompl.scene",
    "cspace_ompl.planning",
    "cspace_ompl.geometry2d",
]
WRONG = [None, "abc", 5, -1.5, float("nan"), [1, 2], {"a": 1}, object(), np.zeros((2, 2, 2)), True]


def _public_callables():
    seen, out = set(), []
    for name in PACKAGES:
        mod = importlib.import_module(name)
        for attr in mod.__all__:
            obj = getattr(mod, attr)
            if not callable(obj) or id(obj) in seen:
                continue
            if isinstance(obj, type) and issubclass(obj, BaseException):
                continue
            seen.add(id(obj))
            out.append((f"{name}.{attr}", obj))
    return out


def _arity(fn) -> int:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return 1
    params = [
        p
        for p in sig.parameters.values()
        if p.default is p.empty and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
    ]
    return max(1, len(params))


def test_public_api_walk_with_wrong_types_raises_only_cspace_errors(tmp_path, monkeypatch):
    """Every public callable, called with wrong types at every position."""
    monkeypatch.chdir(tmp_path)  # a call that takes "abc" as a path writes it here
    from cspace_ompl.planning import PLANNERS

    leaks = []
    calls = 0
    registry = dict(PLANNERS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for label, fn in _public_callables():
            k = _arity(fn)
            for bad in WRONG:
                for args in ([bad] * k, [bad] + [1.0] * (k - 1), [1.0] * (k - 1) + [bad]):
                    calls += 1
                    try:
                        fn(*args)
                    except CspaceError:
                        pass
                    except Exception as exc:
                        leaks.append(f"{label}{tuple(args)!r:.80}: {type(exc).__name__}: {exc}")
    PLANNERS.clear()
    PLANNERS.update(registry)
    _limits.reset_limits()
    print(f"\nAPI walk: {calls} calls")
    assert calls > 3000
    assert not leaks, "\n".join(leaks[:30])


def test_the_named_api_rows():
    """The calls the issue lists: each raises a CspaceError subclass."""
    from cspace_ompl.collision import RobotChecker, World
    from cspace_ompl.robot import load_robot

    spec = co.torus(2)
    with pytest.raises(PlanningError, match="seed 'abc' is not an integer"):
        co.plan(spec, [0, 0], [1, 1], seed="abc")
    with pytest.raises(PlanningError, match="64 bits"):
        co.plan(spec, [0, 0], [1, 1], seed=2**64)
    with pytest.raises(CspaceError):
        load_robot(None)
    with pytest.raises(InputError, match="sequence of Obstacle"):
        World(5)
    with pytest.raises(InputError, match="not an Obstacle"):
        World([1, 2])
    chk = RobotChecker(load_robot(ROOT / "robots" / "planar_2r.urdf"))
    q = np.zeros(2)
    with pytest.raises(InputError):
        chk.check_motion(q, q[:1])
    with pytest.raises(InputError):
        chk.is_valid("abc")
    for kw in (
        {"time": "1"},
        {"time": -1},
        {"time": float("nan")},
        {"time": True},
        {"goal_tolerance": "x"},
        {"resolution": 0},
        {"simplify": "yes"},
        {"params": [1]},
        {"planner": 5},
    ):
        with pytest.raises(PlanningError):
            co.plan(spec, [0, 0], [1, 1], **kw)


def test_time_above_the_cap_is_clamped_with_one_warning():
    spec = co.torus(2)
    _limits.set_limit("max_time_s", 3)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = co.plan(spec, [0, 0], [1, 1], time=1e308, seed=1)
    finally:
        _limits.reset_limits()
    # the clamped 3 s limit (with the scheduling margin of wallclock.py), not 1e308 s
    assert res.solved and res.total_time_s < wall_bound(promise(3.0))
    msgs = [str(w.message) for w in caught]
    assert len(msgs) == 1 and "above the 3 s cap" in msgs[0]


def test_a_slow_start_check_ends_the_query_within_its_time():
    spec = co.torus(2)

    checks = []

    def slow(q):
        checks.append(1)
        time.sleep(0.4)
        return True

    t0 = time.perf_counter()
    res = co.plan(spec, [0, 0], [1, 1], is_valid=slow, time=0.2)
    took = time.perf_counter() - t0
    assert not res.solved
    assert res.status == "time limit reached while checking the start"
    assert len(checks) == 1  # one check, not the start and the goal and a plan
    assert took < wall_bound(0.4 + promise(0.2))  # that check, then the plan's promise

    calls = []

    def slow_goal(q):
        calls.append(1)
        time.sleep(0.25 if len(calls) == 2 else 0.0)
        return True

    res = co.plan(spec, [0, 0], [1, 1], is_valid=slow_goal, time=0.2)
    assert res.status == "time limit reached while checking the goal"


@pytest.mark.parametrize(
    "planner, params, word",
    [
        ("FMT", {"radius_multiplier": -5}, r"\(0, inf\]"),
        ("KPIECE1", {"border_fraction": 7}, r"\(0, 1\]"),
        ("KPIECE1", {"border_fraction": 0}, r"\(0, 1\]"),
        ("RRT", {"range": -1}, r"\[0, inf\]"),
        ("RRT", {"range": float("nan")}, "not finite"),
        ("RRT", {"range": float("inf")}, "not finite"),
        ("RRT", {"range": True}, "not a number"),
        ("RRT", {"goal_bias": 1.5}, r"\[0, 1\]"),
        ("FMT", {"num_samples": 2.5}, "not an integer"),
        ("FMT", {"num_samples": 0}, "out of range"),
        ("PRM", {"max_nearest_neighbors": "10"}, "not a number"),
        ("RRT", {"intermediate_states": 1}, "true or false"),
        ("RRT", {5: 1}, "not a string"),
        ("RRT", {"no_such_thing": 1}, "no parameter"),
    ],
)
def test_planner_parameters_are_validated_before_ompl(planner, params, word):
    with pytest.raises(PlanningError, match=word) as err:
        co.plan(co.torus(2), [0, 0], [1, 1], planner=planner, params=params, time=0.5)
    assert planner in str(err.value) or "no parameter" in word or "string" in word


def test_valid_planner_parameters_still_plan():
    res = co.plan(
        co.torus(2),
        [0, 0],
        [1, 1],
        planner="FMT",
        params={"radius_multiplier": 1.5, "num_samples": 500.0},
        seed=2,
        time=2,
    )
    # OMPL's compound distance is the sum over components: the geodesic on T² is 2
    assert res.solved and res.length == pytest.approx(2.0, rel=0.05)


# -- the YAML loader -------------------------------------------------------------------------
def _load(text):
    return load_yaml(text, "f.yaml", "scene", SceneError)


def test_yaml12_floats_and_other_scalars():
    d = _load("a: 1e-3\nb: -2E+3\nc: .5\nd: 1_000\ne: '1e-3'\nf: 0x10\ng: .inf\nh: 1:30\ni: 010\n")
    assert d == {
        "a": 0.001,
        "b": -2000.0,
        "c": 0.5,
        "d": 1000,
        "e": "1e-3",
        "f": 16,
        "g": float("inf"),
        "h": "1:30",
        "i": 10,
    }


def test_duplicate_keys_give_both_lines():
    with pytest.raises(SceneError, match=r"duplicate key 'x' \(first on line 2, again on line 4\)"):
        _load("a: 1\nx: 1\nb: 2\nx: 3\n")
    with pytest.raises(SceneError, match="duplicate key 'k'"):
        _load("outer:\n  - {k: 1, k: 2}\n")
    assert _load("base: &b {k: 1}\nd: {<<: *b, k: 2}\n")["d"] == {"k": 2}  # merges override


def test_an_alias_bomb_is_refused_in_milliseconds():
    lines = ['a0: &a0 ["x","x","x","x","x","x","x","x","x","x"]']
    for k in range(1, 10):
        lines.append(f"a{k}: &a{k} [" + ",".join([f"*a{k - 1}"] * 10) + "]")
    text = "\n".join(lines) + "\n"
    t0 = time.process_time()  # CPU time: a loaded machine does not stretch it
    with pytest.raises(SceneError, match="alias"):
        _load(text)
    assert time.process_time() - t0 < 0.5  # 1e10 leaves, refused after a few dozen nodes


def test_recursive_alias_depth_and_digits():
    with pytest.raises(SceneError, match="recursive"):
        _load("a: &x [1, *x]\n")
    with pytest.raises(SceneError, match="max_depth"):
        _load("a: " + "[" * 1000 + "]" * 1000 + "\n")
    with pytest.raises(SceneError, match="5000 digits"):
        _load("a: " + "7" * 5000 + "\n")
    with pytest.raises(SceneError, match="300 digits"):  # hex digits count too (soak find)
        _load("a: 0x" + "f" * 300 + "\n")
    assert _load("a: " + "[" * 60 + "]" * 60 + "\n")["a"] is not None
    _limits.set_limit("max_depth", 1000)  # libyaml's own limit
    try:
        assert _load("a: " + "[" * 500 + "]" * 500 + "\n")
    finally:
        _limits.reset_limits()


def test_node_cap_counts_expanded_aliases():
    _limits.set_limit("max_yaml_nodes", 1000)
    try:
        with pytest.raises(SceneError, match="max_yaml_nodes"):
            _load("a: &a [" + ",".join(["1"] * 100) + "]\nb: [" + ",".join(["*a"] * 20) + "]\n")
        assert len(_load("a: [" + ",".join(["1"] * 500) + "]\n")["a"]) == 500
    finally:
        _limits.reset_limits()


def test_json_caps():
    with pytest.raises(SceneError, match="max_depth"):
        load_json("[" * 100_000 + "]" * 100_000, "p.json", SceneError)
    with pytest.raises(SceneError, match="digits"):
        load_json("[" + "9" * 5000 + "]", "p.json", SceneError)
    assert load_json('{"a": "[[[[[[[["}', "p.json", SceneError) == {"a": "[[[[[[[["}
    assert load_json('{"a": 1}\n{"a": 2}\n', "p.json", SceneError) == [{"a": 1}, {"a": 2}]


def test_limits_from_the_environment_and_bad_limits(monkeypatch):
    monkeypatch.setenv("CSPACE_OMPL_MAX_DEPTH", "3")
    with pytest.raises(SceneError, match="deeper than 3"):
        _load("a: [[[[1]]]]\n")
    monkeypatch.setenv("CSPACE_OMPL_MAX_DEPTH", "lots")
    with pytest.raises(InputError, match="not a number"):
        _limits.get_limit("max_depth")
    with pytest.raises(InputError, match="unknown limit"):
        _limits.set_limit("max_everything", 3)
    with pytest.raises(InputError, match="OMPL's clock"):
        _limits.set_limit("max_time_s", 1e10)


# -- readers -----------------------------------------------------------------------------------
def test_readers_refuse_what_is_not_a_regular_file(tmp_path):
    from cspace_ompl._readers import read_bounded

    fifo = tmp_path / "f"
    import os

    os.mkfifo(fifo)
    for p, word in ((fifo, "FIFO"), ("/dev/zero", "character device"), (tmp_path, "directory")):
        with pytest.raises(SceneError, match=word):
            read_bounded(p, kind="scene", limit="max_yaml_mb", error=SceneError)
    big = tmp_path / "big.yaml"
    with open(big, "wb") as fh:
        fh.truncate(17 * 2**20)
    with pytest.raises(SceneError, match="over the 16 MiB limit"):
        read_bounded(big, kind="scene", limit="max_yaml_mb", error=SceneError)


def test_xml_in_another_encoding_is_refused_by_name(tmp_path):
    from cspace_ompl.robot import load_robot

    text = '<?xml version="1.0" encoding="ISO-8859-1"?>\n<robot name="r"><link name="a"/></robot>'
    (tmp_path / "latin.urdf").write_bytes(text.encode("latin-1"))
    with pytest.raises(CspaceError, match="declares encoding 'ISO-8859-1'"):
        load_robot(tmp_path / "latin.urdf")
    utf16 = '<robot name="&x;"><link name="a"/></robot>'.encode("utf-16-le")  # no BOM
    (tmp_path / "le.urdf").write_bytes(utf16)
    with pytest.raises(CspaceError, match="UTF-16"):
        load_robot(tmp_path / "le.urdf")
    (tmp_path / "bad.urdf").write_bytes(b'<robot name="\xff"><link name="a"/></robot>')
    with pytest.raises(CspaceError, match="not valid UTF-8"):
        load_robot(tmp_path / "bad.urdf")


# -- meshes and scale ------------------------------------------------------------------------------
def test_mesh_validation_drops_degenerate_faces_with_a_warning():
    from cspace_ompl.collision._mesh_check import validate_mesh

    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], float)
    f = np.array([[0, 1, 2], [0, 0, 1], [0, 1, 3]])  # the last is collinear: zero area
    with pytest.warns(UserWarning, match="dropped 2 degenerate face"):
        _, kept = validate_mesh(v, f, "mesh m")
    assert kept.tolist() == [[0, 1, 2]]
    with pytest.raises(CspaceError, match="out of range"):
        validate_mesh(v, np.array([[0, 1, 4]]), "mesh m")
    with pytest.raises(CspaceError, match="out of range"):
        validate_mesh(v, np.array([[0, -1, 2]]), "mesh m")
    with pytest.raises(CspaceError, match="max_coordinate"):
        validate_mesh(v * 1e5, np.array([[0, 1, 2]]), "mesh m")
    _limits.set_limit("max_mesh_faces", 1)
    try:
        with pytest.raises(CspaceError, match="max_mesh_faces"):
            validate_mesh(v, f, "mesh m")
    finally:
        _limits.reset_limits()


def test_the_largest_real_mesh_size_is_under_the_cap():
    # example-robot-data's go1 trunk.dae is 28.8 MB: the default cap must admit it.
    assert _limits.get_limit("max_mesh_mb") * 2**20 > 28.8e6 * 2


def test_scene_magnitudes_are_capped():
    from cspace_ompl.collision import Obstacle, World

    pose = np.eye(4)
    pose[0, 3] = 2e4
    with pytest.raises(SceneError, match="max_coordinate"):
        World([Obstacle("far", "box", (1, 1, 1), pose)])
    with pytest.raises(SceneError, match="max_coordinate"):
        World([Obstacle("big", "sphere", (1e5,))])
    _limits.set_limit("max_obstacles", 3)
    try:
        with pytest.raises(SceneError, match="max_obstacles"):
            World([Obstacle(f"o{i}", "sphere", (0.1,)) for i in range(4)])
    finally:
        _limits.reset_limits()


def test_a_long_chain_loads_in_bounded_time_or_is_refused_by_name(tmp_path):
    from cspace_ompl.collision import RobotChecker
    from cspace_ompl.robot import load_robot

    def chain(n):
        parts = ['<robot name="chain">', '<link name="l0"/>']
        for i in range(1, n + 1):
            parts.append(
                f'<link name="l{i}"><collision><geometry><box size="0.01 0.01 0.01"/>'
                "</geometry></collision></link>"
                f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
                f'<child link="l{i}"/><origin xyz="0 0 0.01"/><axis xyz="0 0 1"/>'
                '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            )
        parts.append("</robot>")
        p = tmp_path / f"chain{n}.urdf"
        p.write_text("\n".join(parts))
        return p

    with pytest.raises(CspaceError, match="max_links"):
        load_robot(chain(10_000))
    m = load_robot(chain(300))
    chk = RobotChecker(m, joints=["j1", "j2"])  # 300 links: no recursion limit, few pairs
    assert chk.is_valid([0.0, 0.0])
    # links below j2 move together; l1 moves against them: the pairs say exactly that
    assert all("l1" in p or "l0" in p for p in chk.self_pairs)
    _limits.set_limit("max_self_pairs", 100)
    try:
        with pytest.raises(CspaceError, match="max_self_pairs"):
            RobotChecker(m, joints=["j1", "j2"])
    finally:
        _limits.reset_limits()


def test_package_names_dot_and_dotdot_are_refused(tmp_path):
    from cspace_ompl.robot import resolve_resource

    (tmp_path / "root" / "pkg").mkdir(parents=True)
    (tmp_path / "root" / "pkg" / "m.stl").write_text("solid\nendsolid\n")
    (tmp_path / "outside.stl").write_text("solid\nendsolid\n")
    urdf = tmp_path / "root" / "pkg" / "r.urdf"
    for uri in ("package://../outside.stl", "package://./pkg/m.stl", "package://../root/x"):
        with pytest.raises(CspaceError, match="refused"):
            resolve_resource(uri, urdf, [tmp_path / "root"])
    with pytest.raises(CspaceError, match="climbs out"):
        resolve_resource("package://pkg/../../outside.stl", urdf, [tmp_path / "root"])
    got = resolve_resource("package://pkg/m.stl", urdf, [tmp_path / "root"])
    assert got == (tmp_path / "root" / "pkg" / "m.stl").resolve()


def test_validate_path_tiny_steps_are_refused_before_allocating():
    from cspace_ompl.scene import load_scene, validate_path

    scene = load_scene(ROOT / "tests" / "data" / "scenes" / "2r_narrow.yaml")
    path = np.array([[0.0, 0.0], [3.0, 3.0]])
    for step in (0, -1, float("nan"), float("inf"), 1e-300, "x"):
        with pytest.raises(CspaceError):
            validate_path(scene.checker, path, joint_step=step)
    _limits.set_limit("max_check_states", 1000)
    try:
        with pytest.raises(SceneError, match="max_check_states"):
            validate_path(scene.checker, path, joint_step=1e-3)
    finally:
        _limits.reset_limits()
    # the batched dense check gives the verdict the unbatched one gave: it hits a post
    report = validate_path(scene.checker, np.array([[0.0, 0.0], [0.0, 2.2]]), joint_step=1e-3)
    assert report.states_checked > 2000
    assert report.valid == all(scene.checker.is_valid([0.0, t]) for t in np.linspace(0, 2.2, 2201))


def test_locked_checker_keeps_prm_working_from_two_threads():
    from cspace_ompl.collision import RobotChecker
    from cspace_ompl.robot import load_robot

    chk = RobotChecker(load_robot(ROOT / "robots" / "planar_2r.urdf"))
    results = []

    def run():
        results.append(co.plan(chk, [0, 0], [2, 1], planner="PRM", time=1.0, seed=1).solved)

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert results == [True, True]


def test_bounded_loader_as_a_plain_pyyaml_loader_applies_the_same_rules():
    """``yaml.load(text, Loader=BoundedLoader)`` (no streaming builder) refuses the same."""
    import yaml

    from cspace_ompl._yaml import BoundedLoader, YamlLimitError

    assert yaml.load("a: 1e-3\nb: 010\n", Loader=BoundedLoader) == {"a": 0.001, "b": 10}
    bomb = 'a0: &a0 ["x","x","x","x","x","x","x","x","x","x"]\n' + "".join(
        f"a{k}: &a{k} [" + ",".join([f"*a{k - 1}"] * 10) + "]\n" for k in range(1, 9)
    )
    for text, word in (
        (bomb, "alias"),
        ("a: 1\na: 2\n", "duplicate key"),
        ("a: " + "[" * 100 + "]" * 100, "max_depth"),
        ("a: &x [1, *x]\n", "recursive"),
        ("a: " + "5" * 100 + "\n", "digits"),
    ):
        with pytest.raises(YamlLimitError, match=word):
            yaml.load(text, Loader=BoundedLoader)


# -- the guard converts only argument errors (Hardening III) ---------------------------------
def test_a_fault_inside_plan_comes_out_as_itself(monkeypatch):
    """A KeyError raised from OMPL's solve() is the library's bug: it is not relabelled."""
    from cspace_ompl._ompl import og

    def broken(self, *args):
        raise KeyError("internal-bug")

    monkeypatch.setattr(og.SimpleSetup, "solve", broken)
    with pytest.raises(KeyError, match="internal-bug") as info:
        co.plan(co.torus(2), [0, 0], [1, 1], seed=1, time=0.5)
    assert not isinstance(info.value, CspaceError)


def test_a_fault_inside_a_robot_checker_comes_out_as_itself(monkeypatch):
    """The library's own checker failing inside plan() or a method is a bug, not the
    user's checker: the exception comes out as itself (a user's checker still gets
    the PlanningError that names it)."""
    from cspace_ompl.collision import RobotChecker, _diagnostics
    from cspace_ompl.collision._fast import FastPath
    from cspace_ompl.robot import load_robot

    chk = RobotChecker(load_robot(ROOT / "robots" / "planar_2r.urdf"))
    q = np.zeros(2)
    assert chk.clearance(q) == float("inf")  # an empty world: nothing to measure

    def broken(*args, **kwargs):
        raise IndexError("internal-bug")

    monkeypatch.setattr(_diagnostics, "clearance", broken)
    with pytest.raises(IndexError, match="internal-bug"):
        chk.clearance(q)
    monkeypatch.setattr(FastPath, "check_state", broken)
    with pytest.raises(IndexError, match="internal-bug"):  # the start check
        co.plan(chk, q, [1.0, 1.0], seed=1, time=0.5)

    calls = []

    def users_checker(q):  # fails during OMPL's search, not at the endpoints
        calls.append(1)
        if len(calls) > 2:
            raise ZeroDivisionError("user-bug")
        return True

    with pytest.raises(PlanningError, match="validity checker raised ZeroDivisionError"):
        co.plan(co.torus(2), [0, 0], [2, 2], is_valid=users_checker, seed=1, time=0.5)


def test_internal_error_in_the_cli_is_exit_3_with_one_line(monkeypatch, capsys):
    """The KeyError from OMPL's solve() in ``plan``: its row says internal error, one
    line says so on stderr, exit 3. A fault outside any row (``info``): one line from
    the top level, exit 3, and the traceback itself under ``--debug``."""
    from cspace_ompl._ompl import og
    from cspace_ompl.cli import main
    from cspace_ompl.robot import _urdf

    scene = str(ROOT / "tests" / "data" / "scenes" / "2r_narrow.yaml")
    urdf = str(ROOT / "robots" / "planar_2r.urdf")
    assert main(["plan", scene, "--time", "0.5"]) == 0
    assert main(["info", urdf]) == 0
    capsys.readouterr()

    def broken(*args, **kwargs):
        raise KeyError("internal-bug")

    monkeypatch.setattr(og.SimpleSetup, "solve", broken)
    assert main(["plan", scene, "--time", "0.5"]) == 3
    err = [ln for ln in capsys.readouterr().err.splitlines() if "internal error" in ln]
    assert len(err) == 1, err
    assert "KeyError: 'internal-bug'" in err[0] and "a bug in cspace_ompl" in err[0]
    assert "please report it" in err[0]

    monkeypatch.setattr(_urdf, "_parse_urdf", broken)
    assert main(["info", urdf]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    line = err[0]
    assert line.startswith("cspace-ompl: internal error: KeyError: 'internal-bug' at ")
    assert re.search(r"at cspace_ompl/robot/_urdf\.py:\d+ in parse_urdf", line), line
    assert "this is a bug in cspace_ompl" in line and "not a problem with your input" in line
    assert "please report it" in line and "--debug" in line
    with pytest.raises(KeyError, match="internal-bug"):  # --debug: the traceback
        main(["--debug", "info", urdf])


def test_a_call_that_does_not_fit_the_signature_is_an_input_error(monkeypatch):
    from cspace_ompl.collision import World
    from cspace_ompl.scene import ModelCache

    with pytest.raises(InputError, match=r"plan\(\): got an unexpected keyword argument 'tiem'"):
        co.plan(co.torus(2), [0, 0], [1, 1], tiem=1.0)
    with pytest.raises(InputError, match=r"torus\(\): missing a required argument: 'n'"):
        co.torus()
    with pytest.raises(InputError, match="unexpected keyword argument 'colour'"):
        co.torus(2, colour="red")
    with pytest.raises(InputError, match=r"World\(\): too many positional arguments"):
        World([], 0.0, 1)
    with pytest.raises(InputError, match=r"ModelCache\(\): too many positional arguments"):
        ModelCache(1)
    with pytest.raises(InputError, match=r"ik\(\): missing"):
        co.ik(1)
    # a user's check that cannot take its arguments is refused before planning
    with pytest.raises(PlanningError, match="check_motion cannot be called with 2"):
        co.plan(co.torus(2), [0, 0], [1, 1], is_valid=lambda q: True, check_motion=lambda a: 1)
    # a TypeError raised inside the function is not the call's fault: it is not converted
    from cspace_ompl.spaces import _spec

    def broken(*args, **kwargs):
        raise TypeError("internal-bug")

    monkeypatch.setattr(_spec, "CircleComponent", broken)
    with pytest.raises(TypeError, match="internal-bug") as info:
        co.torus(2)
    assert not isinstance(info.value, CspaceError)


def test_the_library_s_own_calls_are_never_relabelled():
    """A facade called from cspace_ompl's own code with a wrong signature is a bug of
    the library: the TypeError stays a TypeError."""
    code = "def call():\n    return co.torus(2, colour='red')\n"
    inside = {"__name__": "cspace_ompl.some_module", "co": co}
    exec(compile(code, "<library>", "exec"), inside)
    with pytest.raises(TypeError) as info:
        inside["call"]()
    assert not isinstance(info.value, CspaceError)
    outside = {"__name__": "user_code", "co": co}
    exec(compile(code, "<user>", "exec"), outside)
    with pytest.raises(InputError):
        outside["call"]()


def test_public_classes_are_not_patched_in_place():
    """Methods are the classes' own functions, called directly by the library and by
    OMPL; only a constructor has the signature facade. Public objects still pickle."""
    import pickle

    from cspace_ompl._threadsafe import unlocked_method
    from cspace_ompl.collision import RobotChecker, _checker
    from cspace_ompl.robot import load_robot

    assert co.RobotChecker is RobotChecker is _checker.RobotChecker
    for name, fn in vars(RobotChecker).items():
        if callable(fn) and name != "__init__":
            assert not getattr(fn, "__cspace_guarded__", False), name
    chk = RobotChecker(load_robot(ROOT / "robots" / "planar_2r.urdf"))
    raw, _ = unlocked_method(chk, "is_valid")
    assert raw is vars(RobotChecker)["is_valid"].__wrapped_unlocked__  # no layer between
    assert raw.__qualname__ == "RobotChecker.is_valid"
    for obj in (
        co.torus(2),
        co.World([co.Obstacle("b", "box", (0.1, 0.1, 0.1))]),
        co.plan(co.torus(2), [0, 0], [1, 1], seed=1),
        co.PoseGoal("hand", [0.4, 0.1, 0.5]),
        chk.model,
    ):
        back = pickle.loads(pickle.dumps(obj))
        assert type(back) is type(obj)
    assert pickle.loads(pickle.dumps(co.plan)) is co.plan
    assert pickle.loads(pickle.dumps(co.topology.wrap_angle)) is co.topology.wrap_angle


def test_prismatic_joints_read_as_no_limit_get_their_travel_from_the_workspace(tmp_path):
    """pybullet_data's cube_no_rotation.urdf (prismatic limits lower > upper, which URDF
    reads as "no limit") made RobotChecker fail inside the reach analysis."""
    from cspace_ompl.collision import RobotChecker
    from cspace_ompl.robot import load_robot

    joints = []
    for name, parent, child, axis in (
        ("x_to_world", "world", "x", "1 0 0"),
        ("y_to_x", "x", "y", "0 1 0"),
        ("z_to_y", "y", "z", "0 0 1"),
    ):
        joints.append(
            f'<link name="{child}"/><joint name="{name}" type="prismatic"><parent link="{parent}"/>'
            f'<child link="{child}"/><axis xyz="{axis}"/>'
            '<limit effort="0" lower="1" upper="-1" velocity="1000"/></joint>'
        )
    urdf = tmp_path / "cube_no_rotation.urdf"
    urdf.write_text(
        '<robot name="cube"><link name="world"/>' + "".join(joints) + '<link name="cube">'
        '<collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision></link>'
        '<joint name="spin" type="continuous"><parent link="z"/><child link="cube"/>'
        '<axis xyz="0 1 0"/></joint></robot>'
    )
    with pytest.warns(co.QuirkWarning, match="read as no limit"):
        model = load_robot(urdf, workspace=[[-2, -2, -2], [2, 2, 2]])
    wall = np.eye(4)
    wall[:3, 3] = [0.5, 0.0, 0.0]
    world = co.World([co.Obstacle("wall", "box", (0.1, 3.0, 3.0), wall)])
    chk = RobotChecker(model, world)
    # the travel of each slide is the workspace's (its diagonal, 4·√3), so a point
    # on the cube moves 1 m per metre of slide; the spin turns the cube's corner
    lo, hi = (np.array(b) for b in zip(*((c.lower, c.upper) for c in chk.spec.components[:3])))
    np.testing.assert_allclose(hi, 4 * np.sqrt(3)) and np.testing.assert_allclose(lo, -hi)
    np.testing.assert_allclose(chk.motion_radii[:3], 1.0)
    np.testing.assert_allclose(chk.motion_radii[3], np.sqrt(3) * 0.1)
    start, goal = np.array([0.0, 0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0, 0.0])
    assert chk.is_valid(start) and chk.is_valid(goal) and not chk.is_valid([0.5, 0, 0, 0])
    res = co.plan(chk, start, goal, seed=1, time=5.0)
    assert res.solved
    dense = chk.spec.densify(res.path, 0.005)
    assert chk.is_valid_batch(dense).all()  # an independent dense re-check
    assert res.length > 1.0 + 1e-6  # round the wall, not through it


#: Methods that take an OMPL state and are called by OMPL's callbacks: the bindings
#: check the state's type (a TypeError that names it), at no cost on the hot path.
OMPL_STATE_METHODS = {"OmplSpace.config_from_state", "OmplSpace.reals_from_state"}


def test_public_methods_with_wrong_types_raise_only_cspace_errors(tmp_path, monkeypatch):
    """The methods of the public objects a user holds, wrong types at every position."""
    from cspace_ompl.planning import Limits, retime
    from cspace_ompl.robot import Kinematics, load_robot, parse_srdf
    from cspace_ompl.topology import ChordKDTree, TorusKDTree

    monkeypatch.chdir(tmp_path)  # writers called with "abc" write here
    arm = load_robot(ROOT / "robots" / "arm7.urdf")
    far = np.eye(4)
    far[:3, 3] = [5, 5, 0]
    chk = co.RobotChecker(
        load_robot(ROOT / "robots" / "planar_2r.urdf"),
        co.World([co.Obstacle("b", "box", (0.1, 0.1, 0.1), far)]),
    )
    res = co.plan(chk, [0, 0], [1, 1], seed=1, time=10)
    lim = {"joint1": 1.0, "joint2": 1.0}
    objects = [
        co.torus(2), co.se2(), co.se3(), co.so3(), co.box([0, 0], [1, 1]), arm, Kinematics(arm),
        chk, chk.world, chk.group, co.Obstacle("b", "box", (0.1, 0.1, 0.1)), res,
        co.OmplSpace(co.torus(2)), co.load_scene(ROOT / "tests/data/scenes/2r_narrow.yaml"),
        TorusKDTree(np.zeros((3, 2))), ChordKDTree(np.zeros((3, 2))),
        retime(chk.spec, res.path, checker=chk, limits=Limits(lim, lim)),
        co.PoseGoal("hand", [0.4, 0.1, 0.5]), parse_srdf(ROOT / "robots" / "arm7.srdf"),
    ]  # fmt: skip
    leaks, calls = [], 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for obj in objects:
            for name in dir(obj):
                label = f"{type(obj).__name__}.{name}"
                meth = getattr(obj, name)
                if name.startswith("_") or not callable(meth) or isinstance(meth, type):
                    continue
                positional = [
                    p
                    for p in inspect.signature(meth).parameters.values()
                    if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
                ]
                if label in OMPL_STATE_METHODS or not positional:
                    continue  # a method that takes no argument has no type to get wrong
                k = _arity(meth)
                for bad in WRONG:
                    for args in ([bad] * k, [bad] + [1.0] * (k - 1), [1.0] * (k - 1) + [bad]):
                        calls += 1
                        try:
                            meth(*args)
                        except CspaceError:
                            pass
                        except Exception as exc:
                            leaks.append(f"{label}: {type(exc).__name__}: {str(exc)[:80]}")
    print(f"\nmethod walk: {calls} calls on {len(objects)} objects")
    assert calls > 2500
    assert not leaks, "\n".join(sorted(set(leaks))[:40])
