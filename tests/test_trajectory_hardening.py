"""Red-team findings on ``retime`` (issue 23): sample caps, ranges checked up front,
near-duplicate waypoints, unknown joint names. Inputs are generated in a temp dir; CLI
cases check the exit status and a one-line stderr."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from cspace_ompl import _limits
from cspace_ompl.collision import RobotChecker
from cspace_ompl.errors import CspaceError, TrajectoryError
from cspace_ompl.planning import Limits, retime
from cspace_ompl.planning._limits import limits_from_pairs
from cspace_ompl.robot import load_robot
from cspace_ompl.testing import trajectory_failures

ROOT = Path(__file__).resolve().parents[1]
R2 = ROOT / "robots" / "planar_2r.urdf"
ACC = ("--max-acceleration", "joint1=3", "--max-acceleration", "joint2=3")


@pytest.fixture(scope="module")
def arm2():
    model = load_robot(R2)
    return model, RobotChecker(model)


def _lim(a=3.0, v=None) -> Limits:
    vel = {} if v is None else {"joint1": v, "joint2": v}
    return Limits(vel, {"joint1": a, "joint2": a}, "test")


@pytest.fixture()
def problem(tmp_path):
    (tmp_path / "s.yaml").write_text(
        f"robot: {{urdf: {R2}}}\nqueries: [{{start: [0, 0], goal: [1, 0]}}]\n"
    )
    (tmp_path / "p.json").write_text(json.dumps([[0.0, 0.0], [1.0, 0.5]]))
    return tmp_path


def cli(tmp_path, *args: str):
    """``cspace-ompl retime`` in a subprocess: (exit status, stderr lines)."""
    proc = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "retime", *args],
        capture_output=True, text=True, timeout=600, cwd=tmp_path,
    )  # fmt: skip
    return proc.returncode, [ln for ln in proc.stderr.splitlines() if ln.strip()]


# -- findings 11 and 19: samples capped by duration / dt before allocating --------------
def test_samples_are_capped_before_any_allocation(arm2):
    _, chk = arm2
    path = np.array([[0.0, 0.0], [1.0, 0.5]])
    tr = retime(chk.spec, path, checker=chk, limits=_lim())
    n = len(tr.t)  # about 117 samples of 0.01 s
    _limits.set_limit("max_trajectory_samples", n)
    try:
        assert len(retime(chk.spec, path, checker=chk, limits=_lim()).t) == n  # at the cap
        _limits.set_limit("max_trajectory_samples", n - 1)
        with pytest.raises(TrajectoryError, match="over max_trajectory_samples = "):
            retime(chk.spec, path, checker=chk, limits=_lim())
    finally:
        _limits.reset_limits()
    # dt 1e-7 would make 11.7 M samples (2.6 GB); very slow limits 8.4 TiB: refused
    import tracemalloc

    tracemalloc.start()
    with pytest.raises(TrajectoryError, match=r"1\.\d+e\+07 samples .* max_trajectory_samples"):
        retime(chk.spec, path, checker=chk, limits=_lim(), dt=1e-7)
    slow = _lim(a=1e-6, v=1e-6)
    with pytest.raises(TrajectoryError, match="max_trajectory_samples"):
        retime(chk.spec, path, checker=chk, limits=slow, scaling=(1e-6, 1e-6))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 200e6, peak  # nothing of the refused size was allocated


def test_cli_dt_too_fine_is_refused_naming_the_limit(problem):
    code, err = cli(problem, "s.yaml", "--path", "p.json", "--dt", "1e-7", *ACC)
    assert code == 2 and len(err) == 1, err
    assert "max_trajectory_samples" in err[0] and "--dt" in err[0]


# -- finding 12: the figure's format and every output are checked up front --------------
def test_cli_outputs_are_checked_before_anything_is_read(problem):
    # the problem file does not exist: an error about the output proves it came first
    code, err = cli(problem, "missing.yaml", "--path", "p.json", "--figure", "out.txt", *ACC)
    assert code == 2 and len(err) == 1, err
    assert "--figure out.txt" in err[0] and ".png" in err[0]
    code, err = cli(problem, "missing.yaml", "--path", "p.json", "--csv", str(problem))
    assert code == 2 and len(err) == 1 and "--csv" in err[0] and "is a folder" in err[0]
    code, err = cli(problem, "missing.yaml", "--path", "p.json", "--moveit", "no/such/t.yaml")
    assert code == 2 and len(err) == 1 and "does not exist" in err[0]


# -- finding 20: ranges checked up front, the flag named, no numpy warnings --------------
@pytest.mark.parametrize(
    ("flags", "named"),
    [
        (("--dt", "1e300"), "--dt"),
        (("--dt", "0"), "--dt"),
        (("--scaling", "1e-300", "1e-300"), "--scaling"),
        (("--max-acceleration", "joint1=1e-300"), "--max-acceleration joint1"),
        (("--max-velocity", "joint1=1e300"), "--max-velocity joint1"),
    ],
)
def test_cli_values_out_of_range_name_the_flag(problem, flags, named):
    code, err = cli(problem, "s.yaml", "--path", "p.json", *ACC, *flags)
    assert code == 2 and len(err) == 1, err  # no "warning: overflow" lines
    assert named in err[0] and "bad argument" not in err[0] and "Overflow" not in err[0]


def test_api_ranges_without_numpy_warnings(arm2):
    _, chk = arm2
    path = np.array([[0.0, 0.0], [1.0, 0.5]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a numpy overflow warning fails the test
        for kw, match in (
            ({"dt": 1e300}, "dt"),
            ({"dt": math.nan}, "dt"),
            ({"scaling": 1e-300}, "scaling factor"),
            ({"limits": _lim(a=1e-300)}, "outside"),
        ):
            lim = kw.pop("limits", None)
            with pytest.raises(TrajectoryError, match=match):
                retime(chk.spec, path, checker=chk, limits=lim or _lim(), **kw)
    with pytest.raises(TrajectoryError, match=r"outside \[1e-06, 1e\+06\]"):
        limits_from_pairs(["joint1=1e-9"])


# -- finding 21: near-duplicate waypoints (in the true metric) are merged ---------------
@pytest.mark.parametrize(
    "path",
    [
        [[0.0, 0.0], [1e-11, 0.0], [1.0, 0.5]],
        [[math.pi, 0.0], [-math.pi, 0.0], [math.pi - 1e-12, 0.0], [1.0, 0.5]],
        [[0.0, 0.0], [1.0, 0.5], [1.0 + 1e-11, 0.5]],  # at the end: the goal is kept
        [[0.0, 0.0], [1e-8, 0.0], [1.0, 0.5]],  # above the tolerance: a stop, still timed
        [[0.3, 0.2], [0.3 + 1e-12, 0.2]],  # nothing but the start
    ],
)
def test_near_duplicate_waypoints_are_timed(arm2, path):
    _, chk = arm2
    P = np.array(path)
    tr = retime(chk.spec, P, checker=chk, limits=_lim())
    assert trajectory_failures(tr, P, chk) == []
    np.testing.assert_allclose(chk.spec.wrap(tr.q[0]), chk.spec.wrap(P[0]), atol=1e-12)
    gap = chk.spec.distance(chk.spec.wrap(tr.q[-1]), chk.spec.wrap(P[-1]))
    assert gap <= 1e-9 + 1e-12  # ends on the goal, or within the merge tolerance of it
    if len(P) > 2 or np.linalg.norm(P[-1] - P[0]) > 1e-9:
        assert tr.duration > 0.5  # a real motion was timed


def test_cli_pi_and_minus_pi_waypoints(problem):
    (problem / "seam.json").write_text(
        json.dumps([[math.pi, 0.0], [-math.pi, 0.0], [math.pi - 1e-12, 0.0], [1.0, 0.5]])
    )
    proc = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "retime", "s.yaml", "--path", "seam.json",
         *ACC, "--json"],
        capture_output=True, text=True, timeout=600, cwd=problem,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    tr = json.loads(proc.stdout)["trajectory"]
    assert tr["duration"] > 0 and len(tr["t"]) == len(tr["q"])


# -- finding 22: unknown joint names are refused, with a did-you-mean -------------------
def test_unknown_joint_names_are_refused(arm2, problem):
    _, chk = arm2
    path = np.array([[0.0, 0.0], [1.0, 0.5]])
    extra = limits_from_pairs(["joint1=3", "joint2=3", "jiont2=1"])
    with pytest.raises(TrajectoryError, match="did you mean 'joint2'"):
        retime(chk.spec, path, checker=chk, limits=extra)
    # a MoveIt joint_limits.yaml may list joints of other groups: not strict
    lenient = Limits({}, {"joint1": 3.0, "joint2": 3.0, "other_arm_joint": 1.0}, "file")
    assert retime(chk.spec, path, checker=chk, limits=lenient).duration > 0
    code, err = cli(problem, "s.yaml", "--path", "p.json", *ACC, "--max-acceleration", "nosuch=3")
    assert code == 2 and len(err) == 1 and "'nosuch'" in err[0] and "joint1, joint2" in err[0]
    code, err = cli(problem, "s.yaml", "--path", "p.json", *ACC, "--max-velocity", "joint=3")
    assert code == 2 and len(err) == 1 and "did you mean" in err[0]


def test_scene_trajectory_block_names_are_checked(tmp_path, arm2):
    from cspace_ompl.scene import load_scene

    f = tmp_path / "s.yaml"
    f.write_text(
        f"robot: {{urdf: {R2}}}\nqueries: [{{start: [0, 0], goal: [1, 0.5]}}]\n"
        "planner: {trajectory: {max_acceleration: {joint1: 3, joint_2: 3}}}\n"
    )
    scene = load_scene(f)
    with pytest.raises(CspaceError, match="did you mean 'joint2'"):
        retime(scene.spec, [[0, 0], [1, 0.5]], checker=scene.checker,
               limits=scene.planner.trajectory)  # fmt: skip
