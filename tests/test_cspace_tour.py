"""The C-space tour example runs end to end and writes its figures."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np

TOUR = Path(__file__).resolve().parents[1] / "examples" / "cspace_tour.py"
FIGURES = {
    "minkowski.png": (720, 768),
    "translation_cobstacle.png": (720, 768),
    "se2_slices.png": (576, 2016),
    "arm_cspace.png": (792, 1344),
    "planned_path.png": (720, 1080),
    "slerp_vs_euler.png": (648, 1440),
}


def test_tour_writes_every_figure(tmp_path):
    from matplotlib.image import imread

    out = tmp_path / "tour"
    proc = subprocess.run(
        [sys.executable, str(TOUR), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,  # the default output folder must not matter
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no warnings, no OMPL log, no leak lines at exit
    assert sorted(p.name for p in out.iterdir()) == sorted(FIGURES)
    for name, shape in FIGURES.items():
        path = out / name
        assert path.stat().st_size > 5000, name
        assert str(path) in proc.stdout  # listed among the written files
        img = imread(path)
        assert img.shape[:2] == shape, name
        assert float(np.var(img[..., :3])) > 1e-3, f"{name} is blank"
    text = proc.stdout
    # The numbers the tour prints are the ones the issue is about.
    assert "the band wraps across θ1 = 0 ≡ 2π: True" in text
    assert re.search(r"vs the analytic map at 100 x 100: (\d+) of 10000 cells differ", text)
    differ = int(re.search(r"100 x 100: (\d+) of", text).group(1))
    assert differ <= 10
    assert "crosses the seam θ2 = 0 ≡ 2π: True" in text
    lengths = re.search(
        r"wrapped solved=True, length ([\d.]+).*naive solved=True, length ([\d.]+)", text
    )
    assert lengths and float(lengths.group(1)) < float(lengths.group(2))
    assert "2 free component(s)" in text
    assert "-> (4.71, 1.0): False" in text
    assert "-> (4.71, 0.0): True (without crossing θ1 = 0: False)" in text
