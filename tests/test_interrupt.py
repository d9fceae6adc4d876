"""Ctrl-C during plan stops cleanly: finished rows are kept, exit status 130."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

from conftest import default_sigint

ROOT = Path(__file__).resolve().parents[1]


def test_ctrl_c_during_plan_keeps_finished_rows():
    scenes = [str(ROOT / "tests" / "data" / "scenes" / "2r_narrow.yaml")] * 40
    proc = subprocess.Popen(
        [sys.executable, "-m", "cspace_ompl.cli", "plan", *scenes, "--json", "--time", "1.0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        preexec_fn=default_sigint,  # Ctrl-C works even under a background job
    )
    rows = []
    deadline = time.time() + 120
    while len(rows) < 3 and time.time() < deadline:  # wait until some rows are out
        line = proc.stdout.readline()
        if line:
            rows.append(json.loads(line))
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    rows += [json.loads(x) for x in out.splitlines()]
    assert proc.returncode == 130, err
    assert 3 <= len(rows) < 40  # stopped early, every printed row is whole JSON
    assert all(r["problem"].endswith("2r_narrow.yaml") for r in rows)
    assert "interrupted" in err and "Traceback" not in err and "leaked" not in err
