"""A reduced soak run (the full one is benchmarks/soak.py): memory, errors, clean exit."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_reduced_soak():
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "benchmarks" / "soak.py"),
            "--n2r",
            "400",
            "--n7",
            "40",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "leaked" not in proc.stderr and proc.stderr.strip() == ""
    out = json.loads(proc.stdout)
    assert out["unexpected"] == 0, out["errors"]
    assert out["2r"]["queries"] == 400 and out["7dof"]["queries"] == 40
    assert out["2r"]["solved"] > 200  # most random 2R queries are solvable
    assert out["rss_growth_after_warmup_pct"] < 10.0, out
