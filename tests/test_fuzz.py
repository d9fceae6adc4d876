"""Fuzzing: every input either loads or raises a CspaceError, and nothing else.

URDF, scene and MoveIt fuzzers run in a subprocess, so that a crash of a C
extension (a segfault in lxml, FCL or OMPL) fails the test instead of killing
the test run. Examples are derived from the shipped files by random mutations
(hypothesis, fixed derandomised profile).
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import cspace_ompl as co
from cspace_ompl import topology as T
from cspace_ompl.errors import CspaceError

ROOT = Path(__file__).resolve().parents[1]


def _cap_address_space() -> None:  # runs in the child
    import resource

    cap = 3 * 2**30  # a normal plan maps about 550 MB; Linux ignores RLIMIT_RSS
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))


def run_fuzzer(body: str, examples: int, capped: bool = False) -> str:
    script = (
        textwrap.dedent(
            """
        import sys, tempfile, os, random, copy, math
        from pathlib import Path
        from hypothesis import given, settings, strategies as st, HealthCheck
        from cspace_ompl.errors import CspaceError
        ROOT = Path(sys.argv[1])
        EXAMPLES = int(sys.argv[2])
        TMP = Path(tempfile.mkdtemp())
        counts = {"ok": 0, "error": 0}
        """
        )
        + textwrap.dedent(body)
        + textwrap.dedent(
            """
        print("OK", counts["ok"], counts["error"])
        """
        )
    )
    proc = subprocess.run(
        [sys.executable, "-c", script, str(ROOT), str(examples)],
        capture_output=True,
        text=True,
        timeout=900,
        preexec_fn=_cap_address_space if capped else None,
    )
    assert proc.returncode == 0, (
        f"exit {proc.returncode}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    )
    assert "leaked" not in proc.stderr
    last = proc.stdout.strip().splitlines()[-1]
    assert last.startswith("OK")
    return last


URDF_FUZZ = """
from lxml import etree
from cspace_ompl.robot import load_robot
from cspace_ompl.collision import RobotChecker
JUNK = ["", "nan", "inf", "-inf", "-1", "0", "1e308", "1 2", "a b c", "0 0 0", "-5 -5 -5",
        "1 nan 1", "package://nope/x.stl", "../../../../etc/passwd", "/etc/hostname", "screw",
        "<", "&amp;", "\\u00e9", "1" * 400]
SOURCES = [ROOT / "robots" / n for n in ("arm7.urdf", "mobile_manipulator.urdf",
                                          "planar_2r.urdf", "arm7_mesh.urdf")]
TREES = [etree.parse(str(p)) for p in SOURCES]

def mutate(tree, ops):
    root = copy.deepcopy(tree.getroot())
    elements = list(root.iter())
    for kind, a, b in ops:
        el = elements[a % len(elements)]
        if el.getparent() is None and kind in ("delete", "dup"):
            continue
        if kind == "attr" and el.attrib:
            key = sorted(el.attrib)[b % len(el.attrib)]
            el.set(key, JUNK[(a + b) % len(JUNK)])
        elif kind == "delattr" and el.attrib:
            del el.attrib[sorted(el.attrib)[b % len(el.attrib)]]
        elif kind == "delete":
            el.getparent().remove(el)
            elements = list(root.iter())
        elif kind == "dup":
            el.getparent().append(copy.deepcopy(el))
            elements = list(root.iter())
        elif kind == "unknown":
            etree.SubElement(el, ["gazebo", "capsule", "transmission", "foo"][b % 4])
            elements = list(root.iter())
        elif kind == "swap":
            p, c = el.find("parent"), el.find("child")
            if p is not None and c is not None:
                p.set("link", c.get("link") or ""); c.set("link", "base" if b % 2 else "link0")
    return etree.tostring(root)

ops = st.lists(st.tuples(st.sampled_from(["attr", "delattr", "delete", "dup", "unknown", "swap"]),
                         st.integers(0, 10_000), st.integers(0, 100)), min_size=1, max_size=6)

@settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(st.integers(0, len(TREES) - 1), ops)
def fuzz(which, o):
    data = mutate(TREES[which], o)
    path = TMP / "robots" / "fuzz.urdf"
    path.parent.mkdir(exist_ok=True)
    if not (path.parent / "arm7_description").exists():
        os.symlink(ROOT / "robots" / "arm7_description", path.parent / "arm7_description")
    path.write_bytes(data)
    try:
        m = load_robot(path, workspace=[[-2, -2, -2], [2, 2, 2]])
        if m.spec is not None:
            RobotChecker(m).is_valid(m.default_config())
        counts["ok"] += 1
    except CspaceError:
        counts["error"] += 1

fuzz()
"""


def test_urdf_fuzzing_only_raises_cspace_errors():
    out = run_fuzzer(URDF_FUZZ, 150)
    ok, errors = map(int, out.split()[1:])
    assert ok + errors >= 150 and ok > 0 and errors > 0  # both outcomes are exercised


SCENE_FUZZ = """
import yaml, numpy as np
from cspace_ompl.scene import load_scene
VALUES = [None, 0, -1, 1.5, float("nan"), float("inf"), "", "x", [], [1], [1, 2, 3], {}, {"a": 1},
          True, "ready", [[0, 0, 0], [1, 1, 1]], "../../../robots/planar_2r.urdf", 10**30]
SOURCES = sorted((ROOT / "tests" / "data" / "scenes").glob("*.yaml"))
DOCS = [(p, yaml.safe_load(p.read_text())) for p in SOURCES]

def paths(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield prefix + (k,)
            yield from paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield prefix + (i,)
            yield from paths(v, prefix + (i,))

def apply(doc, path, value, delete):
    parent = doc
    for k in path[:-1]:
        parent = parent[k]
    if delete and isinstance(parent, dict):
        del parent[path[-1]]
    else:
        parent[path[-1]] = value

@settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(st.integers(0, len(DOCS) - 1),
       st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, len(VALUES) - 1), st.booleans()),
                min_size=1, max_size=4),
       st.booleans())
def fuzz(which, muts, garbage):
    src, doc = DOCS[which]
    doc = copy.deepcopy(doc)
    for where, v, delete in muts:
        ps = list(paths(doc))
        if not ps:
            break
        apply(doc, ps[where % len(ps)], copy.deepcopy(VALUES[v]), delete)
    out = src.parent / f".fuzz_{os.getpid()}.yaml"
    text = yaml.safe_dump(doc) if not garbage else yaml.safe_dump(doc)[: (where * 7) % 200] + ": ["
    out.write_text(text)
    try:
        scene = load_scene(out)
        scene.plan(time=0.05)
        counts["ok"] += 1
    except CspaceError:
        counts["error"] += 1
    finally:
        out.unlink()

fuzz()
"""


def test_scene_fuzzing_only_raises_cspace_errors():
    out = run_fuzzer(SCENE_FUZZ, 120)
    ok, errors = map(int, out.split()[1:])
    assert ok > 0 and errors > 0


MOVEIT_FUZZ = """
import yaml
from cspace_ompl.scene import load_moveit_problem
from cspace_ompl.scene._moveit import load_planning_scene, load_motion_plan_request
VALUES = [None, 0, 2, 4, 7, -1, 1.5, float("nan"), "", "box", "REMOVE", [], [1], [0, 0, 0, 0],
          {}, {"x": 1}, True, [[1, 2], [3]], {"enabled": [True]}]
M = ROOT / "tests" / "data" / "moveit"
DOCS = {k: yaml.safe_load((M / f"{k}.yaml").read_text())
        for k in ("table.scene", "table.request", "shelf.scene", "shelf.request")}

def paths(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield prefix + (k,)
            yield from paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield prefix + (i,)
            yield from paths(v, prefix + (i,))

@settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(st.sampled_from(sorted(DOCS)), st.lists(st.tuples(st.integers(0, 10**6),
       st.integers(0, len(VALUES) - 1), st.booleans()), min_size=1, max_size=4))
def fuzz(which, muts):
    doc = copy.deepcopy(DOCS[which])
    for where, v, delete in muts:
        ps = list(paths(doc))
        if not ps:
            break
        path = ps[where % len(ps)]
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        if delete and isinstance(parent, dict):
            del parent[path[-1]]
        else:
            parent[path[-1]] = copy.deepcopy(VALUES[v])
    out = TMP / f"{which}.yaml"
    out.write_text(yaml.safe_dump(doc))
    kind = which.split(".")[0]
    scene = out if which.endswith("scene") else M / f"{kind}.scene.yaml"
    request = out if which.endswith("request") else M / f"{kind}.request.yaml"
    try:
        load_moveit_problem(scene, request, urdf=ROOT / "robots" / "arm7.urdf",
                            srdf=ROOT / "robots" / "arm7.srdf")
        counts["ok"] += 1
    except CspaceError:
        counts["error"] += 1

fuzz()
"""


def test_moveit_fuzzing_only_raises_cspace_errors():
    out = run_fuzzer(MOVEIT_FUZZ, 120)
    ok, errors = map(int, out.split()[1:])
    assert ok > 0 and errors > 0


HOSTILE_FUZZ = """
import random, time
sys.path.insert(0, str(ROOT / "tests"))
from hostile import MOVEIT, bad_mesh_ply, hostile_yaml, moveit_sources, scene_sources
from cspace_ompl.collision import load_mesh
from cspace_ompl.scene import load_moveit_problem, load_scene
import warnings
warnings.simplefilter("ignore")
SCENES = scene_sources()
MOVE = moveit_sources()
worst = 0.0
for i in range(EXAMPLES):
    rng = random.Random(i)
    t0 = time.perf_counter()
    kind = i % 3
    try:
        if kind == 0:
            src, doc = SCENES[rng.randrange(len(SCENES))]
            p = TMP / "s.yaml"
            p.write_text(hostile_yaml(doc, rng))
            load_scene(p).plan(time=0.05)
        elif kind == 1:
            which = sorted(MOVE)[rng.randrange(len(MOVE))]
            p = TMP / f"{which}.yaml"
            p.write_text(hostile_yaml(MOVE[which], rng))
            base = which.split(".")[0]
            scene = p if which.endswith("scene") else MOVEIT / f"{base}.scene.yaml"
            request = p if which.endswith("request") else MOVEIT / f"{base}.request.yaml"
            load_moveit_problem(scene, request, urdf=ROOT / "robots" / "arm7.urdf",
                                srdf=ROOT / "robots" / "arm7.srdf")
        else:
            p = TMP / f"m{i}.ply"
            p.write_bytes(bad_mesh_ply(rng))
            load_mesh(str(p))
        counts["ok"] += 1
    except CspaceError:
        counts["error"] += 1
    worst = max(worst, time.perf_counter() - t0)
print("WORST", round(worst, 3))
"""


def test_hostile_fuzzing_alias_bombs_deep_nesting_bad_meshes_huge_numbers():
    """Alias bombs, deep nests, 5000-digit integers, wrong types at every key, bad meshes:
    each input loads or raises a CspaceError, in a subprocess capped at 3 GB of address
    space (a crash, a MemoryError or a RecursionError fails the test)."""
    out = run_fuzzer(HOSTILE_FUZZ, 150, capped=True)
    ok, errors = map(int, out.split()[1:])
    assert ok + errors == 150 and ok > 0 and errors > 0


numbers = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True, width=64)


def _finite_or_cspace(fn, *args):
    """The call returns finite numbers, or raises a CspaceError (never anything else)."""
    try:
        out = np.asarray(fn(*args), dtype=float)
    except CspaceError:
        return None
    assert np.all(np.isfinite(out)), (fn.__name__, args, out)
    return out


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(
    st.lists(numbers, min_size=1, max_size=8),
    st.lists(numbers, min_size=1, max_size=8),
    st.floats(0, 1),
)
def test_topology_functions_on_wild_numbers(a, b, t):
    a = np.array(a)
    b = np.array(b[: len(a)] + [0.0] * (len(a) - len(b[: len(a)])))
    out = _finite_or_cspace(T.wrap_angle, a)
    if out is not None:
        assert np.all((out >= -np.pi) & (out < np.pi))
    d = _finite_or_cspace(T.circle_distance, a, b)
    if d is not None:
        assert np.all((d >= 0) & (d <= np.pi))
    _finite_or_cspace(T.torus_distance, a, b)
    _finite_or_cspace(T.circle_interpolate, a, b, t)
    _finite_or_cspace(T.unwrap_angles, a)
    q1, q2 = np.resize(a, 4), np.resize(b, 4)
    n = _finite_or_cspace(T.quaternion_normalize, q1)
    if n is not None:
        assert abs(np.linalg.norm(n) - 1) < 1e-9
    _finite_or_cspace(T.rotation_angle, q1, q2)
    _finite_or_cspace(T.quaternion_slerp, q1, q2, t)
    _finite_or_cspace(T.se2_compose, np.resize(a, 3), np.resize(b, 3))
    _finite_or_cspace(T.se3_distance, np.resize(a, 7), np.resize(b, 7))


def test_zero_and_denormal_quaternions():
    import pytest

    for q in ([0, 0, 0, 0], [0.0, -0.0, 0.0, 0.0]):
        with pytest.raises(co.InputError):
            T.quaternion_normalize(q)
        with pytest.raises(co.InputError):
            T.rotation_angle(q, [0, 0, 0, 1])
    tiny = np.array([5e-324, 0, 0, 5e-324])
    np.testing.assert_allclose(T.quaternion_normalize(tiny), [2**-0.5, 0, 0, 2**-0.5])
    assert T.rotation_angle(tiny, [0, 0, 0, 1]) == np.pi / 2


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.sampled_from(
            [
                "info",
                "plan",
                "validate",
                "cobs",
                "minkowski",
                "slices",
                "perf",
                "srdf",
                "--samples",
                "retime",
                "--trajectory",
                "--dt",
                "--max-acceleration",
                "joint1=-1",
                "--json",
                "--time",
                "-1",
                "0",
                "nan",
                "--seed",
                "x",
                "--path",
                "--planner",
                "RRT",
                "nope.yaml",
                "robots/arm7.urdf",
                "tests/data/scenes/2r_seam.yaml",
                "--resolution",
                "1e9",
                "--base",
                "se4",
                "--obstacle=1,2",
                "--k",
                "--states",
                "ik",
                "--link",
                "hand",
                "--xyz",
                "cartesian",
                "--delta",
                "tests/data/scenes/ur6_cartesian_limit.yaml",
            ]
        ),
        min_size=1,
        max_size=5,
    )
)
def test_cli_never_crashes(argv):
    """Random command lines for every command: exit 0, 1 (validate: an invalid path),
    2 (usage or CspaceError); never a traceback."""
    if "perf" in argv:
        return  # minutes long by design
    if "view" in argv or "explore" in argv:
        return  # they serve until Ctrl-C; their flag errors are tested in test_view.py
    from cspace_ompl.cli import build_parser

    commands = set(build_parser()._subparsers._group_actions[0].choices)
    assert commands <= {
        "info",
        "plan",
        "validate",
        "cobs",
        "minkowski",
        "slices",
        "perf",
        "srdf",
        "compare",
        "bench",
        "retime",
        "view",
        "explore",
        "ik",
        "cartesian",
    }, "a new command: add it to this fuzzer"
    from cspace_ompl.cli import main

    try:
        code = main(argv)
    except SystemExit as exc:  # argparse usage errors
        code = exc.code
    assert code in (0, 1, 2), (argv, code)
