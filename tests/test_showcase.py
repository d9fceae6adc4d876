"""The showcase set, end to end through the CLI: every file of ``examples/compare/``
through ``compare`` (REPORT.md's own reproduce command, run counts scaled down) and
through ``bench``. No run may end either sweep; the rows and the ratios must be whole."""

from __future__ import annotations

import glob
import json
import re
import shlex
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from cspace_ompl.bench.compare import ROW_KEYS
from cspace_ompl.bench.report import torus_problem

ROOT = Path(__file__).resolve().parents[1]
SHOWCASE = ROOT / "examples" / "compare"
FILES = sorted(SHOWCASE.glob("*.yaml"))
RATIO_KEYS = {
    "planner",
    "length_ratio",
    "length_ratio_ci",
    "length_pairs",
    "time_ratio",
    "time_ratio_ci",
    "time_pairs",
    "duration_ratio",
    "duration_ratio_ci",
    "duration_pairs",
}
#: Scaled-down settings: one run per (problem, planner, metric), a short limit.
RUNS, TIME = "1", "0.5"


def reproduce_command() -> list[str]:
    """The ``cspace-ompl compare ...`` command of REPORT.md's "Reproduce" block."""
    text = (SHOWCASE / "REPORT.md").read_text()
    block = re.search(r"Reproduce.*?```bash\n(.*?)```", text, re.S)
    assert block, "REPORT.md has no ```bash block after 'Reproduce'"
    argv = shlex.split(block.group(1).replace("\\\n", " "))
    assert argv[:2] == ["cspace-ompl", "compare"], argv
    return argv[1:]


def scaled(argv: list[str], out: Path) -> list[str]:
    """``argv`` with --runs and --time scaled down, --out redirected, globs expanded."""
    new = {"--runs": RUNS, "--time": TIME, "--out": str(out)}
    res, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a in new:
            res += [a, new[a]]
            i += 2
            continue
        res += sorted(glob.glob(str(ROOT / a))) if "*" in a else [a]
        i += 1
    return res


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )


def short_way(scene, query) -> float:
    """The true (wrapped-metric) distance from start to goal: no path is shorter."""
    return float(scene.spec.distance(query.start, query.goal))


@pytest.fixture(scope="module")
def scenes():
    from cspace_ompl.scene import ModelCache, load_scene

    cache = ModelCache()
    return {f.stem: load_scene(f, cache=cache) for f in FILES}


def test_report_reproduce_command_runs_every_showcase_file(tmp_path, scenes):
    argv = scaled(reproduce_command(), tmp_path / "results")
    proc = cli(*argv)
    assert proc.returncode == 0, proc.stderr[-3000:]
    payload = json.loads((tmp_path / "results" / "rows.json").read_text())
    s = payload["settings"]
    # the command covers the whole showcase set
    assert sorted(Path(p).name for p in s["scenes"]) == [f.name for f in FILES]
    planners = s["planners"]
    n_queries = sum(len(sc.queries) for sc in scenes.values())
    assert len(payload["rows"]) == s["tasks"] == n_queries * len(planners) * 2 * int(RUNS)
    assert payload["partial"] is False
    assert {r["planner"] for r in payload["ratios"]} == set(planners)
    for ratio in payload["ratios"]:
        assert set(ratio) == RATIO_KEYS
        assert ratio["time_pairs"] == n_queries * int(RUNS)
    for row in payload["rows"]:
        assert tuple(row) == ROW_KEYS
        assert row["error"] is None and row["internal"] is False, row
        scene = scenes[row["scene"]]
        q = scene.query(row["query"])
        if row["solved"]:
            assert row["length"] >= short_way(scene, q) - 1e-6, row
            se3 = any(c.quaternion_slice is not None for c in scene.spec.components)
            untimed = row["metric"] == "naive" and se3
            if untimed:  # naive SE(3): not timed, and the row says why
                assert row["duration_s"] is None and "cannot be timed" in row["duration_error"]
            else:
                assert row["duration_s"] > 0 and row["duration_error"] is None, row
        else:
            assert row["length"] is None and row["duration_s"] is None
        if row["scene"] == "2r_wall_behind" and row["metric"] == "naive":
            assert not row["solved"]  # impossible in the naive chart, by design
    # every finished row was appended as it finished
    streamed = (tmp_path / "results" / "rows.jsonl").read_text().splitlines()
    assert len(streamed) == len(payload["rows"])
    report = (tmp_path / "results" / "report.md").read_text()
    assert "Naive SE(3) runs are not timed" in report
    torus = [f.stem for f in FILES if torus_problem(scenes[f.stem].spec)]
    assert len(torus) == 3  # the three 2R problems: a figure each
    for stem in torus:
        assert list((tmp_path / "results").glob(f"torus_{stem}_*.png")), stem


def test_bench_runs_every_showcase_file(tmp_path, scenes):
    log, db = tmp_path / "showcase.log", tmp_path / "showcase.db"
    proc = cli(
        *("bench", *map(str, FILES), "--planners", "RRTConnect", "--runs", RUNS),
        *("--time", TIME, "--log", str(log), "--db", str(db)),
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    expected = [
        f"{name}/{q.name}/{metric}"
        for name, sc in scenes.items()
        for q in sc.queries
        for metric in ("wrapped", "naive")
    ]
    con = sqlite3.connect(db)
    try:
        names = [r[0] for r in con.execute("SELECT name FROM experiments ORDER BY id")]
        runs = con.execute(
            "SELECT experiments.name, runs.solved, runs.solution_length FROM runs"
            " JOIN experiments ON runs.experimentid = experiments.id"
        ).fetchall()
    finally:
        con.close()
    assert sorted(names) == sorted(expected)
    assert len(runs) == len(expected) * int(RUNS)
    for name, solved, length in runs:
        scene_name, query = name.split("/")[:2]
        if solved and name.endswith("/wrapped"):
            sc = scenes[scene_name]
            assert length >= short_way(sc, sc.query(query)) - 1e-6
    for line in (f"  {e}: ok" for e in expected):
        assert line in proc.stdout
