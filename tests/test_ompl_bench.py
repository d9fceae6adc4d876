"""``bench``: ompl.tools.Benchmark logs in OMPL's format and their SQLite database."""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import default_sigint

from cspace_ompl.bench.ompl_benchmark import split_benchmark_log, statistics_command
from cspace_ompl.cli.bench import add_bench_commands
from cspace_ompl.errors import CliError, InputError

ROOT = Path(__file__).resolve().parents[1]
SEAM = str(ROOT / "tests" / "data" / "scenes" / "2r_seam.yaml")

DRIVER = """
import argparse, sys
from cspace_ompl import cli
from cspace_ompl.cli.bench import add_bench_commands
_build = cli.build_parser
def build():
    p = _build()
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
    if "compare" not in sub.choices:
        add_bench_commands(sub)
    return p
cli.build_parser = build
sys.exit(cli.main(sys.argv[1:]))
"""

#: A usage error on the command line: the CLI's own (CliError) or the library's
#: refusal of an argument it was given (InputError); both exit with status 2.
USAGE_ERRORS = (CliError, InputError)


def run_command(argv: list[str]) -> tuple[int, str]:
    parser = argparse.ArgumentParser()
    add_bench_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = args.func(args)
    return status, buf.getvalue()


def db_runs(db: Path) -> list[tuple]:
    con = sqlite3.connect(db)
    try:
        return con.execute(
            "SELECT experiments.name, experiments.metric, experiments.sweep_seed,"
            " plannerConfigs.name,"
            " runs.solved, runs.simplified_solution_length FROM runs"
            " JOIN experiments ON runs.experimentid = experiments.id"
            " JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id ORDER BY runs.id"
        ).fetchall()
    finally:
        con.close()


@pytest.fixture(scope="module")
def serial_bench(tmp_path_factory):
    d = tmp_path_factory.mktemp("bench")
    log, db = d / "seam.log", d / "seam.db"
    status, out = run_command(
        [
            *("bench", SEAM, "--planners", "RRTConnect,RRT", "--runs", "3", "--time", "0.5"),
            *("--log", str(log), "--db", str(db)),
        ]
    )
    return status, out, log, db


def test_database_has_one_row_per_run(serial_bench):
    status, out, _, db = serial_bench
    assert status == 0
    con = sqlite3.connect(db)
    try:
        tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        assert {"experiments", "runs", "plannerConfigs", "enums", "progress"} <= tables
        names = [r[0] for r in con.execute("SELECT name FROM experiments ORDER BY id")]
        planners = {r[0] for r in con.execute("SELECT name FROM plannerConfigs")}
        runcount = {r[0] for r in con.execute("SELECT runcount FROM experiments")}
    finally:
        con.close()
    assert names == [
        "2r_seam/across_seam/wrapped",
        "2r_seam/across_seam/naive",
        "2r_seam/elbow_across_pi/wrapped",
        "2r_seam/elbow_across_pi/naive",
    ]
    assert planners == {"geometric_RRTConnect", "geometric_RRT"}
    assert runcount == {3}
    runs = db_runs(db)
    # 2 queries × 2 metrics × 2 planners × 3 runs
    assert len(runs) == 2 * 2 * 2 * 3
    per = {}
    for name, metric, _, planner, solved, length in runs:
        per.setdefault((name, planner), []).append((solved, length))
        assert name.endswith("/" + metric)
    assert all(len(v) == 3 for v in per.values())
    for (name, _), values in per.items():
        for solved, length in values:
            assert solved == 1
            if name == "2r_seam/across_seam/wrapped":
                assert length == pytest.approx(0.2, abs=1e-4)
            elif name == "2r_seam/across_seam/naive":
                assert length >= 2 * 3.14159 - 0.2  # the long way round
    # both metrics of a query start from the same seed (the sweep_seed property:
    # the log's "random seed" line is OMPL's first seed in the process)
    seeds = {name: seed for name, _, seed, *_ in runs}
    assert seeds["2r_seam/across_seam/wrapped"] == seeds["2r_seam/across_seam/naive"]
    assert "24 runs" in out and "4 experiment(s)" in out


def test_log_is_ompl_format_one_experiment_per_part(serial_bench):
    _, _, log, _ = serial_bench
    text = log.read_text()
    parts = split_benchmark_log(text)
    assert len(parts) == 4
    for part in parts:
        assert part.startswith("OMPL version")
        assert "\n2 planners\ngeometric_RRTConnect\n" in part
        assert "metric VARCHAR(16) = " in part and "3 runs per planner" in part


def test_statistics_tool_reads_one_experiment_per_file(serial_bench, tmp_path):
    # Why bench --db splits the log: handed the concatenation, the tool keeps the first.
    _, _, log, _ = serial_bench
    db = tmp_path / "concat.db"
    proc = subprocess.run(
        [*statistics_command(), "-d", str(db), str(log)], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    con = sqlite3.connect(db)
    try:
        assert con.execute("SELECT COUNT(*) FROM experiments").fetchone()[0] == 1
    finally:
        con.close()


def test_process_pool_gives_the_same_benchmarks_and_clean_output(serial_bench, tmp_path):
    _, _, _, serial_db = serial_bench
    log, db = tmp_path / "pool.log", tmp_path / "pool.db"
    proc = subprocess.run(
        [
            *(sys.executable, "-c", DRIVER, "bench", SEAM, "--planners", "RRTConnect,RRT"),
            *("--runs", "3", "--time", "0.5", "--log", str(log), "--db", str(db)),
            *("--workers", "2"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert proc.returncode == 0, proc.stderr
    assert "leaked" not in proc.stderr
    assert proc.stdout.startswith(f"wrote {log}: 4 experiment(s)")
    assert "Info:" not in proc.stdout and "Debug:" not in proc.stdout  # no OMPL log
    pool, serial = db_runs(db), db_runs(serial_db)
    assert len(pool) == len(serial) == 24
    # RRTConnect and RRT are deterministic for a seed: the same runs, in the same order
    for a, b in zip(pool, serial):
        assert a[:5] == b[:5]
        assert a[5] == pytest.approx(b[5], rel=1e-6)


def test_bad_inputs_are_clear_errors(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    base = ["bench", SEAM, "--planners", "RRT", "--runs", "1", "--time", "0.2"]
    with pytest.raises(USAGE_ERRORS, match="does not exist or is not a folder"):
        run_command([*base, "--log", str(blocker / "x.log")])
    with pytest.raises(USAGE_ERRORS, match="is a folder"):
        run_command([*base, "--log", str(tmp_path)])
    with pytest.raises(USAGE_ERRORS, match="same file"):
        run_command([*base, "--log", str(tmp_path / "a.log"), "--db", str(tmp_path / "a.log")])
    with pytest.raises(USAGE_ERRORS, match="unknown planner 'rrtx'") as err:
        run_command(["bench", SEAM, "--planners", "rrtx", "--log", str(tmp_path / "b.log")])
    assert "RRTConnect" in str(err.value)
    b_log = str(tmp_path / "b.log")
    with pytest.raises(USAGE_ERRORS, match="cannot share one OMPL Benchmark") as err:
        run_command(["bench", SEAM, "--planners", "AORRTC,PRM", "--log", b_log])
    assert "two bench commands" in str(err.value)
    with pytest.raises(USAGE_ERRORS, match="BITstar cannot run in bench"):
        run_command(["bench", SEAM, "--planners", "RRT,BITstar", "--log", b_log])
    with pytest.raises(USAGE_ERRORS, match="--runs 0"):
        run_command(["bench", SEAM, "--runs", "0", "--log", str(tmp_path / "b.log")])
    assert not (tmp_path / "a.log").exists() and not (tmp_path / "b.log").exists()


def test_an_internal_error_in_one_benchmark_is_reported_and_the_rest_runs(monkeypatch, tmp_path):
    """A bug (a KeyError) inside one Benchmark: that experiment says "internal error",
    the other three are in the log and the database, and the exit status is 3."""
    from cspace_ompl.bench import ompl_benchmark

    real = ompl_benchmark._run_benchmark

    def buggy(scene, query, metric, planners, **kw):
        if (query, metric) == ("across_seam", "naive"):
            raise KeyError("injected-bug")
        return real(scene, query, metric, planners, **kw)

    monkeypatch.setattr(ompl_benchmark, "_run_benchmark", buggy)
    log, db = tmp_path / "b.log", tmp_path / "b.db"
    status, out = run_command(
        [
            *("bench", SEAM, "--planners", "RRTConnect", "--runs", "2", "--time", "0.5"),
            *("--log", str(log), "--db", str(db)),
        ]
    )
    assert status == 3
    assert "2r_seam/across_seam/naive: error: internal error: KeyError: 'injected-bug'" in out
    assert "2r_seam/elbow_across_pi/naive: ok" in out
    names = [r[0] for r in db_runs(db)]
    assert sorted(set(names)) == [
        "2r_seam/across_seam/wrapped",
        "2r_seam/elbow_across_pi/naive",
        "2r_seam/elbow_across_pi/wrapped",
    ]
    assert len(names) == 3 * 2 and len(split_benchmark_log(log.read_text())) == 3


def test_pose_goals_and_bad_starts_are_refused_before_the_sweep(tmp_path):
    from cspace_ompl.errors import SceneError

    scenes = ROOT / "tests" / "data" / "scenes"
    log = str(tmp_path / "x.log")
    for scene, needle in (
        ("arm7_pose_goal.yaml", "bench plans joint-space goals only"),
        ("2r_start_in_collision.yaml", "the start of query 'bad_start' is invalid"),
    ):
        with pytest.raises(SceneError, match=needle) as err:
            run_command(["bench", SEAM, str(scenes / scene), "--runs", "100", "--log", log])
        assert scene in str(err.value)
    assert not (tmp_path / "x.log").exists()  # refused before anything ran


def test_ctrl_c_keeps_the_finished_runs(tmp_path):
    log = tmp_path / "int.log"
    proc = subprocess.Popen(
        [
            *(sys.executable, "-c", DRIVER, "bench", SEAM, "--planners", "PRMstar"),
            *("--runs", "20", "--time", "0.15", "--log", str(log)),
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=default_sigint,  # Ctrl-C works even under a background job
    )
    # "cspace-ompl: bench: 4 benchmark(s) ...", then "[1/4] ..." once the first Benchmark
    # is done; other lines (a warning) may come between on a loaded or cold machine
    seen = []
    deadline = time.monotonic() + 120  # a hang fails; 20 runs of 0.15 s take about 4 s
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        seen.append(line)
        if line.startswith("[") or not line:
            break
    assert any("cspace-ompl: bench: 4 benchmark(s)" in x for x in seen), seen
    assert seen[-1].startswith("[1/4]"), seen
    time.sleep(2.0)  # into the second Benchmark (20 runs of 0.15 s: at least 3 s)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "leaked" not in err
    parts = split_benchmark_log(log.read_text())
    assert "Experiment 2r_seam/across_seam/wrapped\n" in parts[0]
    assert "\n20 runs\n" in parts[0]
    if len(parts) == 1:  # a loaded machine: no run of the second finished in time
        return
    assert len(parts) == 2
    # the interrupted Benchmark keeps the runs it finished, under a marked name
    assert "Experiment 2r_seam/across_seam/naive/partial\n" in parts[1]
    finished = int(parts[1].split("\ngeometric_PRMstar\n")[1].split(" runs\n")[0].split("\n")[-1])
    assert 0 < finished < 20
    assert "2r_seam/across_seam/naive: partial" in out
