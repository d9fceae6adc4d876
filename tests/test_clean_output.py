"""Output stays clean: no OMPL log on stdout, no nanobind leak lines at exit."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PLAN_ALL = """
import numpy as np
import cspace_ompl as co
spec = co.torus(2)
for p in co.planner_names():
    r = co.plan(spec, [0.1, 0.0], [2 * np.pi - 0.1, 0.0], planner=p, seed=1, time=0.2)
    if not r.solved:  # a busy machine (two CPU-bound jobs beside it): one longer try
        r = co.plan(spec, [0.1, 0.0], [2 * np.pi - 0.1, 0.0], planner=p, seed=1, time=2.0)
    assert r.solved, p
# an error raised inside a callback, and one raised by plan() after OMPL objects exist
try:
    co.plan(spec, [0.1, 0.0], [1.0, 1.0], lambda q: 1 / 0 if q[0] > 0.5 else True, time=0.5)
except co.PlanningError:
    pass
try:
    co.plan(spec, [0.1, 0.0], [1.0, 1.0], planner="RRT", params={"nope": 1})
except co.PlanningError:
    pass
kept = co.plan(spec, [0.1, 0.0], [1.0, 1.0], seed=2)  # a result alive at exit
print("DONE")
"""


def test_no_ompl_log_and_no_leak_lines():
    proc = subprocess.run(
        [sys.executable, "-c", PLAN_ALL], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "DONE\n"  # OMPL writes its log to stdout by default: nothing leaked in
    assert "leaked" not in proc.stderr
    assert "Warning" not in proc.stderr and "Error" not in proc.stderr


def test_ompl_log_can_be_turned_on_to_stderr():
    code = (
        "import numpy as np, cspace_ompl as co\n"
        "co.set_ompl_log('info')\n"
        "co.plan(co.torus(2), [0.1, 0.0], [2.0, 0.0], seed=1)\n"
        "co.set_ompl_log(None)\n"
        "co.plan(co.torus(2), [0.1, 0.0], [2.0, 0.0], seed=1)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == ""
    assert "RRTConnect" in proc.stderr  # OMPL's own info lines, on stderr
    assert "leaked" not in proc.stderr


def test_torus_seam_example_prints_both_lengths():
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "torus_seam.py")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    lines = {ln.split(":")[0].strip(): ln for ln in proc.stdout.splitlines() if "length=" in ln}
    wrapped = float(lines["wrapped"].split("length=")[1].split()[0])
    naive = float(lines["naive"].split("length=")[1].split()[0])
    assert abs(wrapped - 0.2) < 1e-3
    assert abs(naive - 6.0832) < 1e-3
    assert "leaked" not in proc.stderr and proc.stderr == ""


def test_packaging_files_present():
    assert (ROOT / "cspace_ompl" / "py.typed").exists()
    assert "BSD 3-Clause" in (ROOT / "LICENSE").read_text()
    text = (ROOT / "pyproject.toml").read_text()
    for dep in ("ompl", "python-fcl", "numpy", "yourdfpy", "hypothesis", "pytest", "[tool.ruff"):
        assert dep in text


def test_readme_scene_example_is_the_shipped_file():
    readme = (ROOT / "README.md").read_text()
    block = readme.split("<!-- scene-example -->\n```yaml\n", 1)[1].split("```", 1)[0]
    assert block == (ROOT / "examples" / "scenes" / "arm_table.yaml").read_text()
    from cspace_ompl.scene import load_scene

    scene = load_scene(ROOT / "examples" / "scenes" / "arm_table.yaml")
    assert [q.name for q in scene.queries] == ["over_the_crate"]
    assert len(scene.checker.world) == 5 and scene.planner.time == 5.0
