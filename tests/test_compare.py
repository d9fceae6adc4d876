"""The wrapped-vs-naive sweep: row values, statistics, report, errors, clean CLI output."""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import default_sigint

import cspace_ompl as co
from cspace_ompl.bench.compare import (
    ROW_KEYS,
    derive_seed,
    long_way,
    make_tasks,
    paired_ratios,
    summarize,
)
from cspace_ompl.cli.bench import add_bench_commands
from cspace_ompl.errors import CliError, InputError, SceneError

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "tests" / "data" / "scenes"
SEAM = str(SCENES / "2r_seam.yaml")
SEAM3 = str(SCENES / "3r_seam.yaml")
SUMMARY_KEYS = {
    "planner",
    "metric",
    "runs",
    "errors",
    "internal_errors",
    "success_rate",
    "untimed",
    "length_median",
    "length_iqr",
    "time_median_s",
    "time_p95_s",
    "long_way_share",
    "duration_median_s",
    "validity_checks_median",
    "motion_checks_median",
}

# Runs the real CLI; registers the bench commands if cli.py does not (yet).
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


def run_command(argv: list[str]) -> int:
    parser = argparse.ArgumentParser()
    add_bench_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


def without_timing(rows):
    from cspace_ompl.bench.compare import TIMING_KEYS

    return [{k: v for k, v in r.items() if k not in TIMING_KEYS} for r in rows]


def by_key(rows):
    return {(r["scene"], r["query"], r["planner"], r["metric"], r["run"]): r for r in rows}


@pytest.fixture(scope="module")
def seam_sweep(tmp_path_factory):
    """compare --json --out on 2r_seam, RRTConnect and RRT, 3 runs (serial, in-process)."""
    out = tmp_path_factory.mktemp("compare") / "report"
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = run_command(
            [
                "compare",
                SEAM,
                "--planners",
                "RRTConnect,RRT",
                "--runs",
                "3",
                "--time",
                "1",
                "--seed",
                "3",
                "--json",
                "--out",
                str(out),
            ]
        )
    return status, buf.getvalue(), out


def test_json_is_one_object_with_every_row(seam_sweep):
    status, stdout, _ = seam_sweep
    assert status == 0
    assert stdout.count("\n") == 1
    payload = json.loads(stdout)
    assert set(payload) == {"rows", "summary", "ratios", "partial", "settings"}
    assert payload["partial"] is False
    # 1 scene × 2 queries × 2 planners × 2 metrics × 3 runs
    assert len(payload["rows"]) == 1 * 2 * 2 * 2 * 3 == payload["settings"]["tasks"]
    for row in payload["rows"]:
        assert tuple(row) == ROW_KEYS
        assert row["error"] is None and row["internal"] is False
        assert row["duration_error"] is None  # a torus path is always timed
        assert row["time_s"] >= row["plan_time_s"] > 0
    assert [(s["planner"], s["metric"]) for s in payload["summary"]] == [
        ("RRTConnect", "wrapped"),
        ("RRTConnect", "naive"),
        ("RRT", "wrapped"),
        ("RRT", "naive"),
    ]
    for s in payload["summary"]:
        assert set(s) == SUMMARY_KEYS
        assert 0.0 <= s["success_rate"] <= 1.0
        assert s["runs"] == 6


def test_seam_lengths_and_long_way(seam_sweep):
    rows = json.loads(seam_sweep[1])["rows"]
    seam = [r for r in rows if r["query"] == "across_seam"]
    for r in seam:
        assert r["solved"]
        if r["metric"] == "wrapped":
            assert r["length"] == pytest.approx(0.2, abs=1e-6)
            assert r["long_way"] is False
        else:
            # the long way: at least 2π − 0.2 ≈ 6.08; the post at (-1.2, -1.2)
            # makes the naive twin fold its elbow on the way, so it is longer
            assert 2 * math.pi - 0.2 - 1e-6 <= r["length"] < 4 * math.pi
            assert r["long_way"] is True
    # 3.0 → -3.0 crosses π, which the naive chart [0, 2π) does not cut: no loss
    elbow = [r for r in rows if r["query"] == "elbow_across_pi"]
    for r in elbow:
        assert r["length"] == pytest.approx(2 * math.pi - 6.0, abs=1e-6)
        assert r["long_way"] is False


def test_pairs_share_seeds_and_ratios_exceed_one(seam_sweep):
    payload = json.loads(seam_sweep[1])
    rows = by_key(payload["rows"])
    for (scene, query, planner, metric, run), r in rows.items():
        twin = rows[(scene, query, planner, "naive" if metric == "wrapped" else "wrapped", run)]
        assert r["seed"] == twin["seed"] == derive_seed(3, scene, query, planner, run)
    ratios = {r["planner"]: r for r in payload["ratios"]}
    assert set(ratios) == {"RRTConnect", "RRT"}
    for r in ratios.values():
        assert r["length_ratio"] > 1 and r["length_ratio_ci"][0] > 1
        assert r["length_ratio_ci"][0] <= r["length_ratio"] <= r["length_ratio_ci"][1]
        assert r["length_pairs"] == 6 and r["time_pairs"] == 6
        assert r["time_ratio"] > 0 and len(r["time_ratio_ci"]) == 2
        # execution time (TOPP-RA, 2 rad/s² here): the naive 2π swing costs seconds
        assert r["duration_pairs"] == 6 and r["duration_ratio"] > 1.5
    for row in payload["rows"]:
        assert row["duration_s"] > 0
    naive_share = {(s["planner"], s["metric"]): s["long_way_share"] for s in payload["summary"]}
    assert naive_share[("RRTConnect", "naive")] == pytest.approx(0.5)  # across_seam only
    assert naive_share[("RRTConnect", "wrapped")] == 0.0


def test_report_and_figures_written(seam_sweep):
    _, stdout, out = seam_sweep
    saved = json.loads((out / "rows.json").read_text())
    printed = json.loads(stdout)
    assert saved["summary"] == printed["summary"] and saved["ratios"] == printed["ratios"]
    # rows.jsonl: every row, appended as its run finished (serial: in task order)
    streamed = [json.loads(x) for x in (out / "rows.jsonl").read_text().splitlines()]
    assert without_timing(streamed) == without_timing(printed["rows"])
    report = (out / "report.md").read_text()
    assert "| RRTConnect | wrapped | 6 | 100% |" in report
    assert "## Naive / wrapped ratios" in report and "bootstrap" in report
    for name in (
        "length_boxplot.png",
        "time_boxplot.png",
        "torus_2r_seam_across_seam.png",
        "torus_2r_seam_elbow_across_pi.png",
    ):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name
        assert f"]({name})" in report


def test_torus_figure_draws_wrapped_across_the_edge_and_naive_the_long_way():
    from cspace_ompl.bench.report import cspace_occupancy, figure_torus_paths

    spec = co.torus(2, names=["joint1", "joint2"])
    wrapped = np.array([[0.1, 1.0], [-0.1, 1.2]])
    naive = np.array([[0.1, 1.0], [-0.1, 1.2]])

    class Free:
        def __init__(self):
            self.spec = spec

        def is_valid_batch(self, q):
            return np.ones(len(q), dtype=bool)  # everything free

    occ = cspace_occupancy(Free(), 40)
    assert occ.shape == (40, 40) and not occ.any()
    fig = figure_torus_paths(
        occ, spec.columns, wrapped, naive, title="t", wrapped_label="w", naive_label="n"
    )
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    xw = lines["w"].get_xdata()
    # two pieces, one at each vertical edge: never a segment across the square
    pieces = [p for p in np.split(xw, np.nonzero(np.isnan(xw))[0]) if np.isfinite(p).any()]
    assert len(pieces) == 2
    assert all(np.nanmax(p) - np.nanmin(p) < 0.2 for p in pieces)
    xn = lines["n"].get_xdata()
    assert xn.max() - xn.min() > 2 * math.pi - 0.3  # the naive sweep crosses the square
    assert ax.get_xlabel() == "joint1 (rad)" and ax.get_title()


def test_long_way_unit():
    spec = co.torus(2)
    short = np.array([[0.1, 0.0], [-0.1, 0.0]])
    assert long_way(spec, short, "wrapped") is False
    assert long_way(spec, short, "naive") is True  # 0.1 → 2π − 0.1 through π
    across_pi = np.array([[3.0, 0.0], [-3.0, 0.0]])
    assert long_way(spec, across_pi, "naive") is False  # 3.0 → 3.28 in [0, 2π)
    winding = np.array([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0], [6.0, 0.0]])
    assert long_way(spec, winding, "wrapped") is True  # three geodesic steps, net 6 rad
    se2 = co.se2((-1, -1), (1, 1))
    assert long_way(se2, np.array([[0, 0, 0.3], [0.5, 0, -0.3]]), "naive") is True
    assert long_way(se2, np.array([[0, 0, 0.3], [0.5, 0, -0.3]]), "wrapped") is False


def _row(scene, planner, metric, run, *, length, time_s, solved=True, lw=False):
    return dict(
        scene=scene,
        query="q",
        planner=planner,
        metric=metric,
        run=run,
        seed=run,
        solved=solved,
        length=length if solved else None,
        time_s=time_s,
        plan_time_s=time_s,
        simplify_time_s=0.0,
        validity_checks=10 * run,
        motion_checks=run,
        long_way=lw if solved else None,
        error=None,
    )


def test_summary_and_ratio_statistics_on_known_rows():
    rows = []
    for run in range(8):
        rows.append(_row("a", "P", "wrapped", run, length=1.0 + run, time_s=0.1))
        # naive: exactly 3 × longer, twice slower; run 7 unsolved
        rows.append(
            _row(
                "a",
                "P",
                "naive",
                run,
                length=3.0 * (1.0 + run),
                time_s=0.2,
                solved=run != 7,
                lw=True,
            )
        )
    summary = {s["metric"]: s for s in summarize(rows)}
    assert summary["wrapped"]["success_rate"] == 1.0
    assert summary["naive"]["success_rate"] == pytest.approx(7 / 8)
    assert summary["wrapped"]["length_median"] == pytest.approx(4.5)
    assert summary["wrapped"]["length_iqr"] == pytest.approx(3.5)  # q75 6.25 − q25 2.75
    assert summary["naive"]["long_way_share"] == 1.0
    assert summary["wrapped"]["time_p95_s"] == pytest.approx(0.1)
    assert summary["wrapped"]["validity_checks_median"] == pytest.approx(35.0)
    (ratio,) = paired_ratios(rows, resamples=500, seed=1)
    # the length ratio uses the 7 pairs solved under both metrics
    assert ratio["length_pairs"] == 7 and ratio["time_pairs"] == 8
    assert ratio["length_ratio"] == pytest.approx(3.0)
    assert ratio["length_ratio_ci"] == pytest.approx([3.0, 3.0])
    assert ratio["time_ratio"] == pytest.approx(2.0)
    # same generator seed, same interval
    assert paired_ratios(rows, resamples=500, seed=1) == [ratio]
    assert paired_ratios(rows[:2:2], resamples=10)[0]["length_ratio"] is None


def test_bootstrap_keeps_strata_and_covers_the_ratio():
    rng = np.random.default_rng(0)
    rows = []
    for scene, scale in (("small", 1.0), ("large", 10.0)):
        for run in range(15):
            w = scale * (1 + 0.1 * rng.random())
            rows.append(_row(scene, "P", "wrapped", run, length=w, time_s=0.1))
            rows.append(
                _row(
                    scene, "P", "naive", run, length=2.5 * w * (1 + 0.2 * rng.random()), time_s=0.1
                )
            )
    (r,) = paired_ratios(rows, resamples=2000, seed=0)
    lo, hi = r["length_ratio_ci"]
    assert lo < r["length_ratio"] < hi
    assert 1.5 < lo and hi < 10


def test_tasks_cover_the_grid_and_seeds_ignore_the_metric():
    from cspace_ompl.scene import load_scene

    scene = load_scene(SEAM)
    tasks = make_tasks([(SEAM, scene)], ["RRTConnect", "PRM"], 4, 0.5, 9)
    assert len(tasks) == 2 * 2 * 2 * 4
    keys = [(t["query"], t["planner"], t["metric"], t["run"]) for t in tasks]
    assert keys == [
        (q, p, m, r)
        for q in ("across_seam", "elbow_across_pi")
        for p in ("RRTConnect", "PRM")
        for m in ("wrapped", "naive")
        for r in range(4)
    ]
    seeds = {(t["query"], t["planner"], t["run"]): set() for t in tasks}
    for t in tasks:
        seeds[(t["query"], t["planner"], t["run"])].add(t["seed"])
    assert all(len(s) == 1 for s in seeds.values())
    assert len({t["seed"] for t in tasks}) == len(seeds)
    assert derive_seed(9, "2r_seam", "across_seam", "PRM", 0) == derive_seed(
        9, "2r_seam", "across_seam", "PRM", 0
    )
    assert 0 <= derive_seed(1, "x", "y", "z", 0) < 2**32


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--planners", "RRTConnect,Nope"], "unknown planner 'Nope'"),
        (["--runs", "0"], "--runs 0 must be at least 1"),
        (["--time", "0"], "--time 0.0 must be a positive"),
        (["--workers", "0"], "--workers 0 must be at least 1"),
    ],
)
def test_bad_flags_are_clear_errors(argv, needle):
    with pytest.raises(USAGE_ERRORS) as err:
        run_command(["compare", SEAM, *argv])
    assert needle in str(err.value)
    if "planner" in needle:
        assert "RRTConnect" in str(err.value) and "BITstar" in str(err.value)  # the valid ones


def test_unwritable_out_and_missing_scene_fail_before_running(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    t0 = time.process_time()
    with pytest.raises(USAGE_ERRORS) as err:
        run_command(["compare", SEAM, "--out", str(blocker / "report")])
    assert "cannot create the output folder" in str(err.value) and str(blocker) in str(err.value)
    with pytest.raises(USAGE_ERRORS, match="not a folder"):
        run_command(["compare", SEAM, "--out", str(blocker)])
    with pytest.raises(SceneError):
        run_command(["compare", str(tmp_path / "missing.yaml")])
    # CPU time, not wall time (a loaded machine): loading the scene once costs ~1 s, the
    # 120 default runs it refused before would cost over 10
    assert time.process_time() - t0 < 10  # nothing was planned


def test_duplicate_scene_names_are_refused():
    with pytest.raises(USAGE_ERRORS, match="unique name"):
        run_command(["compare", SEAM, SEAM])


def _cli(args, **kw):
    return subprocess.Popen(
        [sys.executable, "-c", DRIVER, *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


def test_cli_json_stdout_is_clean_with_a_process_pool():
    proc = _cli(
        [
            *("compare", SEAM, "--planners", "RRTConnect", "--runs", "2", "--time", "1"),
            *("--json", "--workers", "2"),
        ]
    )
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert out.count("\n") == 1
    payload = json.loads(out)  # nothing but the one object: no OMPL log on stdout
    assert len(payload["rows"]) == 2 * 2 * 2
    assert "process pool (2 workers, spawn)" in payload["settings"]["executor"]
    assert "leaked" not in err
    assert "Info:" not in err and "Warning:" not in err


def test_ctrl_c_keeps_finished_rows_in_order():
    # A sweep of ~25 s; Ctrl-C to the whole process group (as a terminal sends it)
    proc = _cli(
        [
            *("compare", SEAM, SEAM3, "--planners", "PRMstar", "--runs", "20", "--time", "0.2"),
            *("--json", "--workers", "2"),
        ],
        start_new_session=True,
        preexec_fn=default_sigint,  # Ctrl-C works even under a background job
    )
    lines = []
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        lines.append(line)
        if line.startswith("[") or not line:
            break
    time.sleep(0.5)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    err = "".join(lines) + err
    assert proc.returncode == 130, err
    payload = json.loads(out)
    assert payload["partial"] is True
    total = payload["settings"]["tasks"]
    assert total == 3 * 2 * 20
    rows = payload["rows"]
    assert 0 < len(rows) < total
    order = [
        (q, m, r)
        for q in ("across_seam", "elbow_across_pi", "all_joints_across_pi")
        for m in ("wrapped", "naive")
        for r in range(20)
    ]
    index = [order.index((r["query"], r["metric"], r["run"])) for r in rows]
    assert index == sorted(index)
    assert "partial: true" in err and "leaked" not in err


def _json_sweep(argv: list[str]) -> tuple[int, dict]:
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = run_command(argv)
    assert buf.getvalue().count("\n") == 1  # one JSON object, whatever happened
    return status, json.loads(buf.getvalue())


def test_an_internal_error_in_one_run_is_a_row_and_the_sweep_goes_on(monkeypatch, tmp_path):
    """A bug in one run (a KeyError out of the row's own computations) becomes that
    run's row, marked internal; every other run still plans; exit status 3."""
    from cspace_ompl.bench import compare

    real = compare.long_way

    def buggy(spec, path, metric, *a, **k):
        if metric == "naive" and not buggy.raised:  # the first naive run only
            buggy.raised = True
            raise KeyError("injected-bug")
        return real(spec, path, metric, *a, **k)

    buggy.raised = False
    monkeypatch.setattr(compare, "long_way", buggy)
    out = tmp_path / "out"
    argv = ["compare", SEAM, "--planners", "RRTConnect", "--runs", "2", "--time", "1"]
    status, payload = _json_sweep([*argv, "--seed", "3", "--json", "--out", str(out)])
    assert status == 3
    rows = payload["rows"]
    assert len(rows) == payload["settings"]["tasks"] == 2 * 2 * 2 and payload["partial"] is False
    bad = [r for r in rows if r["internal"]]
    assert len(bad) == 1 and bad[0]["metric"] == "naive"
    assert bad[0]["error"].startswith("internal error: KeyError: 'injected-bug'")
    assert "test_compare.py" not in bad[0]["error"] and "report it" in bad[0]["error"]
    # what was measured before the fault stays in the row
    assert bad[0]["solved"] is True and bad[0]["length"] > 2 * math.pi - 0.2 - 1e-6
    good = [r for r in rows if not r["internal"]]
    assert all(r["error"] is None and r["solved"] and r["duration_s"] > 0 for r in good)
    naive = next(s for s in payload["summary"] if s["metric"] == "naive")
    assert naive["internal_errors"] == 1 and naive["errors"] == 1
    streamed = [json.loads(x) for x in (out / "rows.jsonl").read_text().splitlines()]
    assert len(streamed) == 8 and sum(r["internal"] for r in streamed) == 1
    assert "internal error" in (out / "report.md").read_text()


def test_a_sweep_that_stops_early_prints_its_finished_rows_as_partial(monkeypatch, tmp_path):
    """The sweep's own machinery fails after 3 runs (here the progress line): the JSON
    object still comes out, partial, with the 3 rows; rows.jsonl has them; exit 3."""
    from cspace_ompl.cli import bench as cli_bench

    real = cli_bench._Progress.__call__

    def failing(self, done, total, index, result):
        if done == 3:
            raise OSError("injected: stderr is gone")
        return real(self, done, total, index, result)

    monkeypatch.setattr(cli_bench._Progress, "__call__", failing)
    out = tmp_path / "out"
    argv = ["compare", SEAM, "--planners", "RRTConnect", "--runs", "3", "--time", "1", "--json"]
    status, payload = _json_sweep([*argv, "--out", str(out)])
    assert status == 3
    assert payload["partial"] is True and payload["settings"]["tasks"] == 12
    assert [(r["query"], r["metric"], r["run"]) for r in payload["rows"]] == [
        ("across_seam", "wrapped", 0),
        ("across_seam", "wrapped", 1),
        ("across_seam", "wrapped", 2),
    ]
    assert all(r["solved"] and r["length"] == pytest.approx(0.2, abs=1e-6) for r in payload["rows"])
    assert len((out / "rows.jsonl").read_text().splitlines()) == 3
    assert json.loads((out / "rows.json").read_text())["partial"] is True


def test_a_query_no_run_could_plan_is_refused_before_the_sweep(tmp_path):
    bad = str(SCENES / "2r_start_in_collision.yaml")
    t0 = time.process_time()
    with pytest.raises(SceneError) as err:
        run_command(["compare", SEAM, bad, "--runs", "50", "--time", "5", "--out", str(tmp_path)])
    msg = str(err.value)
    assert "2r_start_in_collision.yaml" in msg and "queries.bad_start.start" in msg
    assert "link 'link2' hits obstacle 'post'" in msg and "before the sweep" in msg
    assert time.process_time() - t0 < 20  # CPU time: nothing was planned (200 s of runs)
    assert not (tmp_path / "rows.jsonl").exists()
