"""Third-party robots: every URDF of the example-robot-data wheel, unmodified.

These files were written elsewhere, by other people, for other tools. Each one
must load or be refused with a clear error, and each refusal must be a file
urdfdom's ``check_urdf`` (the cmeel-urdfdom wheel) refuses too. Every loadable
robot then plans one small motion in an empty world with ``self_collision:
auto``: from its mid-range pose (0 for unbounded joints) +0.3 in each joint's
unit, clamped to its limits (RRTConnect, 5 s, seed 1), and the path is
re-checked densely. Moving every joint +0.3 at once folds some hands into their
palms and crosses some humanoids' legs, a real self-collision (MoveIt reports
it too); for those the mirrored motion (-0.3) is planned, and the test prints
which robots needed it. A robot with no movable joint (a quadrotor, a pendulum
whose joints have zero-width limits) moves its only way: on a floating base.
"""

from __future__ import annotations

import os
import subprocess
import sysconfig
import warnings
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.collision import RobotChecker, auto_disabled_pairs
from cspace_ompl.robot import load_robot, parse_srdf
from cspace_ompl.spaces._components import SE3, Interval

PREFIX = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix"
SHARE = PREFIX / "share"
CORPUS = SHARE / "example-robot-data" / "robots"
WORKSPACE = [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]]

pytestmark = pytest.mark.skipif(
    not CORPUS.is_dir(), reason="example-robot-data is in the test extra: pip install -e .[test]"
)

#: Files urdfdom refuses too (a xacro-style stub without links), with our reason.
EXPECTED_REFUSALS = {"ur_description/urdf/ur3.urdf": "the robot has no links"}


def corpus_files() -> list[Path]:
    return sorted(CORPUS.rglob("*.urdf"))


def urdfdom_accepts(path: Path) -> bool:
    env = {**os.environ, "LD_LIBRARY_PATH": str(PREFIX / "lib")}
    proc = subprocess.run(
        [str(PREFIX / "bin" / "check_urdf"), str(path)], capture_output=True, env=env, timeout=60
    )
    return proc.returncode == 0


def matching_srdf(path: Path) -> Path | None:
    srdf = path.parent.parent / "srdf" / f"{path.stem}.srdf"
    return srdf if srdf.is_file() else None


@pytest.fixture(scope="module")
def loaded():
    out, refused = {}, {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", co.QuirkWarning)
        for f in corpus_files():
            rel = str(f.relative_to(CORPUS))
            try:
                out[rel] = load_robot(f, package_roots=[SHARE], workspace=WORKSPACE)
            except co.CspaceError as exc:
                refused[rel] = exc
    return out, refused


def test_every_file_loads_or_is_refused_as_urdfdom_refuses_it(loaded):
    models, refused = loaded
    assert len(corpus_files()) == 69
    assert len(models) == 68 and set(refused) == set(EXPECTED_REFUSALS)
    for rel, exc in refused.items():
        assert EXPECTED_REFUSALS[rel] in exc.message and exc.hint
        assert not urdfdom_accepts(CORPUS / rel), f"{rel}: urdfdom loads it, we refuse it"
    # the quirky files urdfdom accepts load here too (a sample, to keep the test short)
    for rel in ("talos_data/robots/talos_reduced.urdf", "iris_description/robots/iris.urdf"):
        assert urdfdom_accepts(CORPUS / rel) and rel in models


@pytest.mark.parametrize(
    ("rel", "topology", "dof"),
    [
        ("panda_description/urdf/panda.urdf", "I⁸", 8),
        ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", "T²", 2),
        ("kinova_description/robots/kinova.urdf", "T³ × I³", 6),
        ("pr2_description/urdf/pr2.urdf", "T⁴ × I¹⁶", 20),
        ("iris_description/robots/iris.urdf", "T⁴", 4),  # rotors with ±1e16 limits
        ("talos_data/robots/talos_reduced.urdf", "I³²", 32),  # fixed joints that mimic
        ("double_pendulum_description/urdf/double_pendulum.urdf", "{pt}", 0),  # zero width
    ],
)
def test_topology_of_a_handful(loaded, rel, topology, dof):
    model = loaded[0][rel]
    assert (model.topology, model.dof) == (topology, dof)


def test_virtual_joints_of_the_corpus_srdfs(loaded):
    """The SRDFs' virtual joints become root joints: floating (anymal), planar (pr2)."""
    for rel, srdf_rel, kind, top in (
        (
            "anymal_c_simple_description/urdf/anymal.urdf",
            "anymal_c_simple_description/srdf/anymal.srdf",
            "floating",
            "SE(3) × I¹²",
        ),
        (
            "pr2_description/urdf/pr2.urdf",
            "pr2_description/srdf/pr2.srdf",
            "planar",
            "SE(2) × T⁴ × I¹⁶",
        ),
    ):
        srdf = parse_srdf(CORPUS / srdf_rel)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", co.QuirkWarning)
            model = load_robot(
                CORPUS / rel,
                package_roots=[SHARE],
                workspace=WORKSPACE,
                virtual_joint=srdf.virtual_joint(loaded[0][rel]),
            )
        assert model.joints[0].type == kind and model.topology == top


def small_motion(spec, sign: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Mid-range (0 when unbounded) to ``sign · 0.3`` further in every joint, clamped."""
    start, goal = [], []
    d = 0.3 * sign
    for comp in spec.components:
        if isinstance(comp, Interval):
            mid = 0.5 * (comp.lower + comp.upper)
            start.append(mid)
            goal.append(min(max(mid + d, comp.lower), comp.upper))
        elif isinstance(comp, SE3):
            mid = 0.5 * (np.add(comp.lower, comp.upper))
            start.extend([*mid, 0, 0, 0, 1])
            goal.extend([*(mid + d), 0, 0, np.sin(d / 2), np.cos(d / 2)])  # d rad about z
        else:  # a circle
            start.append(0.0)
            goal.append(d)
    return np.array(start), np.array(goal)


def test_loadable_robots_plan_a_small_motion(loaded, tmp_path, monkeypatch):
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", str(tmp_path / "cache"))  # a cold cache
    models, _ = loaded
    planned, failed, mirrored = [], {}, []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", co.QuirkWarning)
        for rel, model in models.items():
            if model.dof == 0:
                model = load_robot(
                    CORPUS / rel, package_roots=[SHARE], workspace=WORKSPACE, base="se3"
                )
            srdf_path = matching_srdf(CORPUS / rel)
            pairs = [(a, b) for a, b, _ in auto_disabled_pairs(model)]
            chk = RobotChecker(model, srdf=parse_srdf(srdf_path) if srdf_path else None, acm=pairs)
            start, goal = small_motion(chk.spec)
            if not chk.is_valid(start):
                failed[rel] = f"start in collision: {chk.explain(start)}"
                continue
            if not chk.is_valid(goal):
                # +0.3 in every joint at once can fold a hand or cross the legs: a real
                # self-collision, so the mirrored motion (-0.3) is tried instead
                why = chk.explain(goal)
                start, goal = small_motion(chk.spec, -1.0)
                mirrored.append(rel)
                if not chk.is_valid(goal):
                    failed[rel] = f"both goals (±0.3) in self-collision: {why}; {chk.explain(goal)}"
                    continue
            res = co.plan(chk, start, goal, planner="RRTConnect", time=5.0, seed=1)
            if not res.solved:
                failed[rel] = "not solved in 5 s"
                continue
            dense = chk.spec.densify(res.path, 0.005)
            assert chk.is_valid_batch(dense).all(), f"{rel}: the path collides when re-checked"
            planned.append(rel)
    share = len(planned) / len(models)
    print(f"\ncorpus: {len(models)} loadable, {len(planned)} planned ({share:.0%})")
    print(f"mirrored (-0.3): {mirrored}")
    for rel, why in failed.items():
        print(f"not planned: {rel}: {why[:300]}")
    assert share >= 0.9, failed


def test_no_corpus_file_is_an_internal_error(capsys):
    """``cspace-ompl info`` on every file (and ``srdf`` on a few): exit 0 or 2, never 3."""
    from cspace_ompl.cli import main

    codes = {}
    for f in corpus_files():
        codes[str(f.relative_to(CORPUS))] = main(["info", str(f), "--package-root", str(SHARE)])
    for rel in ("talos_data/robots/talos_left_arm.urdf", "iris_description/robots/iris.urdf"):
        assert (
            main(["srdf", str(CORPUS / rel), "--samples", "50", "--package-root", str(SHARE)]) == 0
        )
    out = capsys.readouterr()
    assert "internal error" not in out.err
    assert {r for r, c in codes.items() if c != 0} == set(EXPECTED_REFUSALS)
    assert set(codes.values()) <= {0, 2}
    # each quirk is one warning line that names the file and what was assumed
    assert "joint 'gripper_left_inner_double_joint': a fixed joint cannot mimic" in out.err
    assert "is read as no limit" in out.err and "empty package name" in out.err
