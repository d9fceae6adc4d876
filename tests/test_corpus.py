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

import warnings
from pathlib import Path

import pytest
from corpus_cases import (
    ERD,
    SHARE,
    WORKSPACE,
    matching_srdf,
    plan_small_motion,
    urdfdom_accepts,
)

import cspace_ompl as co
from cspace_ompl.robot import load_robot, parse_srdf

CORPUS = ERD

pytestmark = pytest.mark.skipif(
    not CORPUS.is_dir(), reason="example-robot-data is in the test extra: pip install -e .[test]"
)

#: Files urdfdom refuses too (a xacro-style stub without links), with our reason.
EXPECTED_REFUSALS = {"ur_description/urdf/ur3.urdf": "the robot has no links"}


def corpus_files() -> list[Path]:
    return sorted(CORPUS.rglob("*.urdf"))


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


#: urdfdom's leniency as met in the other corpora (benchmarks/corpus_sweep.py), written
#: out here: (name, collision geometry of link 'l1', limits of joint 'j2').
QUIRK_CASES = [
    ("plane_implicit", '<plane normal="0 0 1"/>', 'lower="-1" upper="1"'),  # pybullet_data
    ("concave_box", '<cdf filename="concave_box.cdf" scale="1 1 1"/>', 'lower="-1" upper="1"'),
    ("racecar_scale4", '<mesh scale="1 1 1 1" filename="MESH"/>', 'lower="-1" upper="1"'),
    ("ridgeback_999999", '<box size="0.1 0.1 0.1"/>', 'lower="-999999" upper="999999"'),  # rtb
]


@pytest.mark.parametrize(("name", "geometry", "limits"), QUIRK_CASES)
def test_quirks_of_the_other_corpora_load_and_plan(tmp_path, name, geometry, limits):
    """Files urdfdom accepts by dropping an element or reading a huge limit: load, parse in
    yourdfpy, and plan the small motion, like the corpus files."""
    import io

    import yourdfpy

    mesh = Path(__file__).resolve().parents[1] / "robots/arm7_description/meshes/hand.stl"
    (tmp_path / "m.stl").write_bytes(mesh.read_bytes())
    geometry = geometry.replace("MESH", "m.stl")
    box = '<collision><geometry><box size="0.05 0.05 0.2"/></geometry></collision>'
    joint = (
        '<joint name="{n}" type="revolute"><parent link="{a}"/><child link="{b}"/>'
        '<origin xyz="0 0 {z}"/><axis xyz="0 1 0"/><limit {lim} effort="1" velocity="1"/></joint>'
    )
    text = (
        f'<?xml version="1.0"?>\n<robot name="{name}"><link name="base">{box}</link>'
        f"<link name='l1'><visual><geometry>{geometry}</geometry></visual>"
        f"<collision><geometry>{geometry}</geometry></collision></link><link name='l2'>{box}</link>"
        + joint.format(n="j1", a="base", b="l1", z=0.3, lim='lower="-1" upper="1"')
        + joint.format(n="j2", a="l1", b="l2", z=0.3, lim=limits)
        + "</robot>\n"
    )
    p = tmp_path / f"{name}.urdf"
    p.write_text(text)
    assert urdfdom_accepts(p)
    with pytest.warns(co.QuirkWarning) as rec:
        model = load_robot(p)
    quirks = [str(w.message) for w in rec if issubclass(w.category, co.QuirkWarning)]
    if "999999" in limits:
        assert model.topology == "S¹ × I" and len(quirks) == 1 and "no limit" in quirks[0]
    else:
        assert model.links["l1"].collisions == [] and model.topology == "I²"
        assert any("link 'l1' has no collision geometry left" in q for q in quirks)
    u = yourdfpy.URDF.load(io.BytesIO(model._data.data), build_scene_graph=True, load_meshes=False)
    assert {link.name for link in u.robot.links} == {"base", "l1", "l2"}
    ok, why = plan_small_motion(model)
    assert ok, why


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
            ok, why = plan_small_motion(model, matching_srdf(CORPUS / rel))
            if ok:
                planned.append(rel)
                if why == "mirrored":
                    mirrored.append(rel)
            else:
                failed[rel] = why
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
