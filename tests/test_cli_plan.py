"""cspace-ompl plan / validate: JSON rows, error rows, exit codes, shared models."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from wallclock import promise, wall_bound

from cspace_ompl.cli import main

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "tests" / "data" / "scenes"
KEYS = {
    "problem",
    "query",
    "solved",
    "exact",
    "planner",
    "metric",
    "plan_time_s",
    "simplify_time_s",
    "joint_names",
    "path",
    "length",
    "validity_checks",
    "motion_checks",
}


def run_cli(*args: str):
    return subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", *args],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )


def test_whole_suite_in_one_process():
    files = sorted(SCENES.glob("*.yaml"))
    proc = run_cli("plan", *map(str, files), "--json")
    rows = [json.loads(line) for line in proc.stdout.splitlines()]  # stdout is only JSON
    assert proc.returncode == 2  # some scenes exist to prove clear errors
    expect_error = {
        str(f) for f in files if "error" in (yaml.safe_load(f.read_text()).get("expect") or {})
    }
    errored = {r["problem"] for r in rows if "error" in r}
    assert errored == expect_error
    for r in rows:
        if "error" not in r:
            assert KEYS <= set(r)
            assert len(r["joint_names"]) == len(r["path"][0]) if r["path"] else True
    urdfs = set()
    for f in files:
        data = yaml.safe_load(f.read_text())
        block = data.get("robot") or data.get("moveit") or {}
        urdfs.add((f.parent / block["urdf"]).resolve())
    loaded = int(proc.stderr.split(" robot model(s) loaded")[0].split()[-1])
    assert loaded == len(urdfs)  # each distinct robot model parsed once


def test_plan_json_row_and_angles_wrapped(capsys):
    assert main(["plan", str(SCENES / "2r_seam.yaml"), "--json", "--seed", "3"]) == 0
    rows = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert [r["query"] for r in rows] == ["across_seam", "elbow_across_pi"]
    r = rows[0]
    assert r["solved"] is True and r["exact"] is True and r["seed"] == 3
    assert r["joint_names"] == ["joint1", "joint2"]
    assert r["path"][-1][0] == pytest.approx(-0.1)  # angles in [-pi, pi)
    assert r["length"] == pytest.approx(0.2, abs=1e-6)


def test_overrides_reach_the_planner(capsys):
    args = [
        "plan",
        str(SCENES / "2r_seam.yaml"),
        "--json",
        "--planner",
        "RRT",
        "--time",
        "0.5",
        "--metric",
        "naive",
        "--no-simplify",
        "--resolution",
        "0.05",
    ]
    assert main(args) == 0
    rows = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert all(r["planner"] == "RRT" and r["metric"] == "naive" for r in rows)
    assert all(r["simplify_time_s"] == 0.0 for r in rows)
    assert all(r["total_time_s"] < wall_bound(promise(0.5)) for r in rows)  # wallclock.py


def test_unsolved_is_not_an_error(capsys):
    assert main(["plan", str(SCENES / "2r_unsolvable.yaml"), "--json"]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["solved"] is False and row["exact"] is False


def test_error_rows_and_the_batch_goes_on(tmp_path, capsys):
    bad = tmp_path / "broken.yaml"
    bad.write_text("robot:\n  urdf: x.urdf\n queries: [}\n")
    code = main(
        [
            "plan",
            str(bad),
            str(SCENES / "2r_start_in_collision.yaml"),
            str(SCENES / "2r_empty.yaml"),
            "--json",
        ]
    )
    assert code == 2
    rows = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert rows[0]["problem"] == str(bad) and "YAML syntax error" in rows[0]["error"]
    assert "line 3" in rows[0]["error"]
    assert "link 'link2' hits obstacle 'post'" in rows[1]["error"]
    assert rows[2]["solved"] is True


def test_text_table(capsys):
    assert main(["plan", str(SCENES / "2r_seam.yaml")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["problem", "query", "solved", "length", "time_s", "states", "edges"]
    assert "across_seam" in out[1] and "yes" in out[1]


def test_bad_flags_are_clear(capsys):
    assert main(["plan", str(SCENES / "2r_seam.yaml"), "--planner", "RRTConect"]) == 2
    err = capsys.readouterr().err
    assert "unknown planner 'RRTConect'" in err and "RRTConnect" in err
    assert main(["plan", str(SCENES / "2r_seam.yaml"), "--time", "-1"]) == 2


def test_validate_good_and_bad_paths(tmp_path, capsys):
    scene = str(SCENES / "2r_narrow.yaml")
    assert main(["plan", scene, "--json"]) == 0
    row_text = capsys.readouterr().out
    good = tmp_path / "good.json"
    good.write_text(row_text)
    assert main(["validate", scene, "--path", str(good)]) == 0
    assert capsys.readouterr().out.startswith("valid:")
    row = json.loads(row_text)
    # a straight line through the posts: both ends valid, the segment is not
    bad = tmp_path / "bad.json"
    bad.write_text(
        json.dumps({"joint_names": row["joint_names"], "path": [row["path"][0], row["path"][-1]]})
    )
    assert main(["validate", scene, "--path", str(bad), "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["valid"] is False and report["bad_segment"] == 0
    assert "hits obstacle 'post_" in report["reason"]
    # a waypoint in collision, columns given in another order
    worse = tmp_path / "worse.json"
    worse.write_text(
        json.dumps({"joint_names": ["joint2", "joint1"], "path": [[2.2, 0.0], [0.0, 0.3]]})
    )
    assert main(["validate", scene, "--path", str(worse)]) == 1
    assert "invalid: waypoint 1" in capsys.readouterr().out
    missing = tmp_path / "missing.json"
    missing.write_text(json.dumps({"joint_names": ["joint1"], "path": [[0.0]]}))
    assert main(["validate", scene, "--path", str(missing)]) == 2
    assert "no column for joint2" in capsys.readouterr().err


def test_moveit_pair_on_the_command_line(capsys):
    moveit = ROOT / "tests" / "data" / "moveit"
    pair = f"{moveit / 'table.scene.yaml'}:{moveit / 'table.request.yaml'}"
    args = [
        "plan",
        pair,
        "--urdf",
        str(ROOT / "robots" / "arm7.urdf"),
        "--srdf",
        str(ROOT / "robots" / "arm7.srdf"),
        "--json",
    ]
    assert main(args) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["solved"] and row["joint_names"] == [f"joint{i}" for i in range(1, 8)]
    assert main(["plan", pair, "--json"]) == 2  # no --urdf: a clear error row
    err_row = json.loads(capsys.readouterr().out)
    assert "needs --urdf" in err_row["error"]
