"""cspace-ompl info: the joint table, DoF and topology, text and JSON; errors exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cspace_ompl.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_info_json(capsys):
    assert main(["info", str(ROOT / "robots" / "mobile_manipulator.urdf"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["dof"] == 7 and out["topology"] == "SE(2) × S¹ × I³"
    rows = {r["name"]: r for r in out["joints"]}
    assert set(rows["base"]) == {"name", "type", "subspace", "lower", "upper", "wraps"}
    assert rows["wrist"] == {
        "name": "wrist",
        "type": "continuous",
        "subspace": "S¹",
        "lower": pytest.approx(-3.141592653589793),
        "upper": pytest.approx(3.141592653589793),
        "wraps": True,
    }
    assert rows["elbow"]["wraps"] is False and rows["elbow"]["subspace"] == "I"


def test_info_text_and_virtual_base(capsys):
    assert main(["info", str(ROOT / "robots" / "arm7.urdf"), "--base", "se3"]) == 0
    out = capsys.readouterr().out
    assert "DoF 14, topology SE(3) × I⁸" in out
    assert "finger_joint2" in out and "mimic(finger_joint1)" in out
    assert out.splitlines()[2].split()[:6] == [
        "joint",
        "type",
        "subspace",
        "lower",
        "upper",
        "wraps",
    ]


def test_info_package_root(tmp_path, capsys):
    """package:// meshes resolve through --package-root (root that contains the package)."""
    import shutil

    urdf = tmp_path / "urdf" / "arm.urdf"
    urdf.parent.mkdir()
    shutil.copy(ROOT / "robots" / "arm7_mesh.urdf", urdf)
    assert main(["info", str(urdf)]) == 2  # meshes not found without the root
    err = capsys.readouterr().err
    assert "not found" in err and "package root" in err
    assert main(["info", str(urdf), "--package-root", str(ROOT / "robots"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["dof"] == 8


def test_info_errors_exit_2_with_one_line(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot><link name='a'></robot>")
    proc = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "info", str(bad)], capture_output=True, text=True
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "malformed XML" in lines[0] and str(bad) in lines[0]
    dbg = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "--debug", "info", str(bad)],
        capture_output=True,
        text=True,
    )
    assert dbg.returncode != 0 and "Traceback" in dbg.stderr


def test_info_starts_fast():
    t = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "info", str(ROOT / "robots" / "arm7.urdf")],
        capture_output=True,
        text=True,
    )
    elapsed = time.perf_counter() - t
    assert proc.returncode == 0, proc.stderr
    # not a timing assertion: the heavy modules must simply not be imported
    probe = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from cspace_ompl.cli import main; main(['info', sys.argv[1]]); "
            "heavy = ('yourdfpy', 'trimesh', 'fcl', 'ompl', 'matplotlib', 'shapely'); "
            "print(sorted(m for m in heavy if m in sys.modules))",
            str(ROOT / "robots" / "arm7.urdf"),
        ],
        capture_output=True,
        text=True,
    )
    assert probe.stdout.strip().splitlines()[-1] == "[]", probe.stdout
    assert elapsed < 30  # sanity bound only
