"""Executors: serial, a spawned process pool and a Dask LocalCluster give the same rows."""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import time
from pathlib import Path

import pytest

from cspace_ompl.bench.compare import TIMING_KEYS, derive_seed
from cspace_ompl.bench.executors import (
    DASK_CONNECT_TIMEOUT,
    DaskExecutor,
    ProcessPoolExecutor,
    SerialExecutor,
    make_executor,
)
from cspace_ompl.cli.bench import add_bench_commands
from cspace_ompl.errors import CliError, InputError

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "tests" / "data" / "scenes"
SWEEP = [
    "compare",
    str(SCENES / "2r_seam.yaml"),
    str(SCENES / "3r_seam.yaml"),
    "--planners",
    "RRTConnect,RRT",  # deterministic for a seed
    "--runs",
    "2",
    "--time",
    "1",
    "--seed",
    "5",
    "--json",
]

#: A usage error on the command line: the CLI's own (CliError) or the library's
#: refusal of an argument it was given (InputError); both exit with status 2.
USAGE_ERRORS = (CliError, InputError)


def run_json(argv: list[str]) -> dict:
    parser = argparse.ArgumentParser()
    add_bench_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert args.func(args) == 0
    return json.loads(buf.getvalue())


def without_timing(rows):
    return [{k: v for k, v in r.items() if k not in TIMING_KEYS} for r in rows]


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as c:
        yield c


def test_serial_pool_and_dask_rows_are_identical(cluster):
    serial = run_json(SWEEP)
    pool = run_json([*SWEEP, "--workers", "2"])
    dask = run_json([*SWEEP, "--dask", cluster.scheduler_address])
    # (2 + 1) queries × 2 planners × 2 metrics × 2 runs
    assert len(serial["rows"]) == 3 * 2 * 2 * 2
    assert without_timing(serial["rows"]) == without_timing(pool["rows"])
    assert without_timing(serial["rows"]) == without_timing(dask["rows"])
    assert serial["settings"]["executor"] == "serial"
    assert dask["settings"]["executor"] == f"dask ({cluster.scheduler_address})"
    # statistics that do not involve wall time agree too
    for key in ("success_rate", "length_median", "long_way_share"):
        assert [s[key] for s in serial["summary"]] == [s[key] for s in dask["summary"]]
    assert [r["length_ratio"] for r in serial["ratios"]] == [
        r["length_ratio"] for r in pool["ratios"]
    ]


def test_bench_on_dask_builds_the_database(cluster, tmp_path):
    import sqlite3

    log, db = tmp_path / "d.log", tmp_path / "d.db"
    parser = argparse.ArgumentParser()
    add_bench_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(
        [
            *("bench", str(SCENES / "3r_seam.yaml"), "--planners", "RRTConnect,RRT"),
            *("--runs", "2", "--time", "0.5", "--log", str(log), "--db", str(db)),
            *("--dask", cluster.scheduler_address),
        ]
    )
    with contextlib.redirect_stdout(io.StringIO()):
        assert args.func(args) == 0
    con = sqlite3.connect(db)
    try:
        assert con.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 2 * 2 * 2
        names = [r[0] for r in con.execute("SELECT name FROM experiments ORDER BY id")]
    finally:
        con.close()
    assert names == ["3r_seam/all_joints_across_pi/wrapped", "3r_seam/all_joints_across_pi/naive"]


def _seed_tasks(n):
    return [dict(seed0=1, scene="s", query="q", planner="p", run=i) for i in range(n)]


def _executors(cluster):
    yield SerialExecutor()
    yield ProcessPoolExecutor(2)
    yield DaskExecutor(cluster.scheduler_address)


def test_results_come_back_in_task_order_and_interrupts_keep_them(cluster):
    tasks = _seed_tasks(12)
    expected = [derive_seed(**t) for t in tasks]
    for ex in _executors(cluster):
        with ex:
            outcome = ex.run(derive_seed, tasks)
            assert outcome.results == expected and not outcome.partial, ex.description

            def stop_after_three(done, total, index, result):
                if done == 3:
                    raise KeyboardInterrupt  # Ctrl-C in the main thread

            outcome = ex.run(derive_seed, tasks, stop_after_three)
        assert outcome.partial, ex.description
        assert len(outcome.results) >= 3 and outcome.indices == sorted(outcome.indices)
        assert outcome.results == [expected[i] for i in outcome.indices]


def crash_or_fail(i: int, crash: int = -1, fail: int = -1) -> int:
    """A task for the executor tests: dies like a segfault at ``crash``, raises at
    ``fail`` (module level, so spawned workers can import it)."""
    if i == crash:
        os._exit(70)  # no cleanup, no exception: what a crash inside C++ looks like
    if i == fail:
        raise ValueError(f"task {i} is broken")
    time.sleep(0.05)
    return i


def test_a_failing_task_is_a_result_and_the_sweep_goes_on(cluster):
    tasks = [dict(i=i, fail=4) for i in range(8)]
    for ex in _executors(cluster):
        with ex:
            outcome = ex.run(
                crash_or_fail, tasks, on_failure=lambda t, e: ("failed", t["i"], str(e))
            )
            assert not outcome.partial and outcome.error is None, ex.description
            assert outcome.results[:4] == [0, 1, 2, 3] and outcome.results[5:] == [5, 6, 7]
            tag, i, text = outcome.results[4]
            assert (tag, i) == ("failed", 4) and "task 4 is broken" in text, ex.description
            if isinstance(ex, DaskExecutor):  # the message says what to check on the workers
                assert "failed on a Dask worker" in text and "same paths" in text
            # without on_failure the sweep stops there, and keeps what finished
            outcome = ex.run(crash_or_fail, tasks)
        assert outcome.partial and "task 4 failed" in outcome.error, ex.description
        assert 4 not in outcome.indices
        assert outcome.results == outcome.indices  # each result is its own index


def test_a_dead_worker_process_stops_the_sweep_without_losing_what_finished():
    tasks = [dict(i=i, crash=5) for i in range(12)]
    with ProcessPoolExecutor(2) as ex:
        t0 = time.monotonic()
        outcome = ex.run(crash_or_fail, tasks)
    assert outcome.partial is True and outcome.total == 12
    assert "a worker process died" in outcome.error and "--workers 1" in outcome.error
    assert 5 not in outcome.indices and outcome.results == outcome.indices
    assert outcome.indices == sorted(outcome.indices)
    # it returned, no hang on the broken pool: spawning two workers and 0.6 s of tasks
    # take a few seconds; 60 s is a margin for a loaded machine, not a speed goal
    assert time.monotonic() - t0 < 60


def test_unreachable_scheduler_is_a_quick_clear_error():
    t0 = time.perf_counter()
    with pytest.raises(USAGE_ERRORS) as err:
        run_json([*SWEEP, "--dask", "tcp://127.0.0.1:1"])
    # a refused port answers at once; the bound is twice the connect timeout (5 s)
    assert time.perf_counter() - t0 < 2 * DASK_CONNECT_TIMEOUT
    assert "cannot reach the Dask scheduler at 'tcp://127.0.0.1:1'" in str(err.value)
    assert "dask scheduler" in str(err.value)  # the fix
    with pytest.raises(InputError, match="missing port"):
        make_executor(dask="nonsense")


def test_executor_flags_are_checked():
    with pytest.raises(InputError, match="either --workers or --dask"):
        make_executor(workers=2, dask="tcp://127.0.0.1:8786")
    with pytest.raises(InputError, match="at least 1"):
        make_executor(workers=0)
    with pytest.raises(InputError, match="not safe"):
        ProcessPoolExecutor(2, start_method="fork")
    assert isinstance(make_executor(workers=1), SerialExecutor)
