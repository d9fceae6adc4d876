"""One seed range for every seed argument and flag (red-team finding 13, issue 23):
``--seed -1`` failed on ``ik`` (exit 3) and ``plan`` ("bad argument") although the hint
allowed seeds down to -2**63."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl._seeds import SEED_MAX, SEED_MIN, check_seed, numpy_seed, rng_from_seed
from cspace_ompl.cli import main
from cspace_ompl.errors import InputError, PlanningError

ROOT = Path(__file__).resolve().parents[1]
R2 = ROOT / "robots" / "planar_2r.urdf"


def test_the_range_and_its_refusals():
    for s in (SEED_MIN, -1, 0, 1, SEED_MAX):
        assert check_seed(s) == s
    assert check_seed(np.int64(-5)) == -5 and check_seed(None) is None
    for bad in (SEED_MIN - 1, SEED_MAX + 1):
        with pytest.raises(InputError, match=r"does not fit in 64 bits .*-2\*\*63 to 2\*\*64 - 1"):
            check_seed(bad, "--seed")
    for bad in ("7", 1.0, True):
        with pytest.raises(InputError, match="is not an integer"):
            check_seed(bad)


def test_numpy_seeds_are_one_to_one_and_keep_the_old_streams():
    edges = [SEED_MIN, SEED_MIN + 1, -2, -1, 0, 1, SEED_MAX - 1, SEED_MAX]
    mapped = [numpy_seed(s) for s in edges]
    assert len(set(mapped)) == len(edges) and min(mapped) >= 0
    assert numpy_seed(12) == 12  # non-negative seeds keep their numpy streams
    a = rng_from_seed(12).random(3)
    np.testing.assert_array_equal(a, np.random.default_rng(12).random(3))
    assert not np.array_equal(rng_from_seed(-1).random(3), rng_from_seed(SEED_MAX).random(3))


def test_plan_accepts_negative_seeds_and_repeats_them():
    """A negative seed seeds OMPL and numpy (the shortcutter, the goal samples) alike."""
    spec = co.torus(2)

    def free(q):
        return not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6)

    runs = [co.plan(spec, [1.0, 0.0], [3.0, 0.3], free, seed=s, time=5.0) for s in (-1, -1, 7)]
    assert all(r.solved for r in runs)
    np.testing.assert_array_equal(runs[0].path, runs[1].path)
    assert runs[0].seed == -1
    with pytest.raises(PlanningError, match="64 bits"):
        co.plan(spec, [1.0, 0.0], [3.0, 0.3], free, seed=SEED_MIN - 1)


def test_ik_accepts_negative_seeds():
    model = co.load_robot(ROOT / "robots" / "arm7.urdf")
    a = co.ik(model, "hand", [0.4, 0.1, 0.5], rng=-3, n_solutions=2)
    b = co.ik(model, "hand", [0.4, 0.1, 0.5], rng=-3, n_solutions=2)
    assert a.success and [s.q.tolist() for s in a.solutions] == [s.q.tolist() for s in b.solutions]
    with pytest.raises(InputError, match=r"rng .* does not fit in 64 bits"):
        co.ik(model, "hand", [0.4, 0.1, 0.5], rng=SEED_MAX + 1)


@pytest.fixture()
def scene(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(f"robot: {{urdf: {R2}}}\nqueries: [{{start: [0, 0], goal: [1, 0]}}]\n")
    return f


@pytest.mark.parametrize("seed", [str(SEED_MIN), "-1", str(SEED_MAX)])
def test_cli_seeds_over_the_whole_range(scene, seed, capsys):
    assert main(["plan", str(scene), "--seed", seed, "--time", "1"]) == 0
    capsys.readouterr()
    rc = main(["ik", str(R2), "--link", "link2", "--xyz", "0.5", "0.5", "0", "--seed", seed])
    assert rc in (0, 1)  # solved or unreachable: never an internal error
    assert "error" not in capsys.readouterr().err


@pytest.mark.parametrize("seed", [str(SEED_MIN - 1), str(SEED_MAX + 1)])
def test_cli_seeds_outside_the_range_are_one_line(scene, seed, capsys):
    for argv in (["plan", str(scene)], ["ik", str(R2), "--link", "link2", "--xyz", "1", "0", "0"]):
        assert main([*argv, "--seed", seed]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"--seed {seed} does not fit in 64 bits" in err[0], err
        assert "-2**63 to 2**64 - 1" in err[0]


def test_scene_file_seeds_take_the_same_range(tmp_path):
    from cspace_ompl.errors import SceneError
    from cspace_ompl.scene import load_scene

    def scene_with(seed: str):
        f = tmp_path / "s.yaml"
        f.write_text(
            f"robot: {{urdf: {R2}}}\nplanner: {{seed: {seed}, time: 1.0}}\n"
            "queries: [{start: [0, 0], goal: [1, 0]}]\n"
        )
        return load_scene(f)

    assert scene_with("-1").planner.seed == -1
    assert scene_with(str(SEED_MIN)).planner.seed == SEED_MIN
    a, b = scene_with("-1").plan(), scene_with("-1").plan()
    assert a.solved and np.array_equal(a.path, b.path)  # a negative seed is a seed
    with pytest.raises(SceneError, match=r"planner\.seed.*does not fit in 64 bits"):
        scene_with(str(SEED_MAX + 1))
    with pytest.raises(SceneError, match=r"planner\.seed.*is not an integer"):
        scene_with("true")
