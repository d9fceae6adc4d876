"""The ``compare`` and ``bench`` subcommands of ``cspace-ompl``.

``compare SCENE... --planners RRTConnect,RRT,PRM --runs N --time S`` runs every
query of every scene with every planner under both metrics, ``N`` paired runs
each, and prints the rows, the summary per (planner, metric) and the
naive/wrapped ratios: a table, or with ``--json`` exactly one JSON object on
stdout (progress goes to stderr). ``--out DIR`` also writes ``report.md``,
``rows.json`` (the same object) and the figures, and appends every row to
``rows.jsonl`` the moment its run finishes.

``bench SCENE... --log FILE.log [--db FILE.db]`` runs ``ompl.tools.Benchmark``
once per (scene, query, metric) and writes OMPL's own log format; ``--db``
builds the Planner Arena SQLite database with ``ompl_benchmark_statistics``.

Both take ``--workers N`` (a local process pool) or ``--dask ADDRESS`` (a Dask
cluster). Every input is checked before any planning starts (flags, output
paths, scenes, and every query's start and goal), and that is the only exit
status 2. Once the sweep runs, no run ends it: a failed run is a row. Exit
status: 0 when every row is a result (unsolved, untimed and runs that failed
for a reason of their own included); 3 when a row holds an internal error or the
sweep stopped early (a worker process died): what finished is written, marked
partial; 130 on Ctrl-C, likewise written and marked partial.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from .._seeds import SEED_HELP, check_seed
from ..errors import CliError

__all__ = ["add_bench_commands", "run_bench", "run_compare"]

DEFAULT_PLANNERS = "RRTConnect,RRT,PRM"

#: Planners ``bench`` refuses, and why (checked on the ompl 2.0.1 wheel).
BENCH_UNSUPPORTED = {
    "BITstar": "inside ompl.tools.Benchmark it keeps the SpaceInformation referenced "
    "forever, so nanobind reports leaked OMPL objects at exit",
}

#: Bootstrap resamples of the ratio intervals.
BOOTSTRAP_RESAMPLES = 2000


def _add_sweep_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenes", nargs="+", metavar="SCENE", help="scene .yaml files")
    p.add_argument(
        "--planners",
        default=DEFAULT_PLANNERS,
        help=f"comma-separated planner names (default {DEFAULT_PLANNERS})",
    )
    p.add_argument("--runs", type=int, default=10, help="runs per planner and metric (default 10)")
    p.add_argument(
        "--time", type=float, default=1.0, help="seconds per run, planning + simplification"
    )
    p.add_argument(
        "--seed", type=int, default=1, help=f"sweep seed ({SEED_HELP}); run seeds derive from it"
    )
    p.add_argument("--no-simplify", action="store_true", help="skip path simplification")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local worker processes")
    where.add_argument(
        "--dask", metavar="ADDRESS", help="Dask scheduler address, e.g. tcp://host:8786"
    )


def add_bench_commands(sub) -> None:
    """Register ``compare`` and ``bench`` on an argparse subparsers object."""
    p = sub.add_parser(
        "compare",
        help="wrapped vs naive topology: paired runs, summary, ratios, report",
        description="Plan every query of the scenes with each planner under the wrapped "
        "(true) and the naive metric, N paired runs each.",
    )
    _add_sweep_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", metavar="DIR", help="write report.md, rows.json and figures here")
    p.set_defaults(func=run_compare)

    b = sub.add_parser(
        "bench",
        help="ompl.tools.Benchmark logs (OMPL's format) and their SQLite database",
        description="One ompl.tools.Benchmark per scene, query and metric, written as one "
        "OMPL log file (experiments concatenated).",
    )
    _add_sweep_args(b)
    b.add_argument("--log", required=True, metavar="FILE.log", help="benchmark log to write")
    b.add_argument(
        "--db", metavar="FILE.db", help="also build the SQLite database (Planner Arena format)"
    )
    b.add_argument(
        "--metric",
        choices=("wrapped", "naive", "both"),
        default="both",
        help="which spaces to benchmark (default both)",
    )
    b.set_defaults(func=run_bench)


# -- input checks ---------------------------------------------------------------------------


def _planners(text: str) -> list[str]:
    from ..errors import PlanningError
    from ..planning import get_planner, planner_names

    names = [t.strip() for t in str(text).split(",") if t.strip()]
    if not names:
        raise CliError("--planners is empty", hint=f"give names from {', '.join(planner_names())}")
    out = []
    for name in names:
        try:
            info = get_planner(name)
        except PlanningError:
            raise CliError(
                f"unknown planner {name!r}",
                element="--planners",
                hint=f"use one of {', '.join(planner_names())}",
            ) from None
        if info.name not in out:
            out.append(info.name)
    return out


def _check_numbers(args) -> None:
    if args.runs < 1:
        raise CliError(f"--runs {args.runs} must be at least 1", hint="e.g. --runs 10")
    if not (math.isfinite(args.time) and args.time > 0):
        raise CliError(f"--time {args.time} must be a positive number of seconds")
    if args.workers is not None and args.workers < 1:
        raise CliError(f"--workers {args.workers} must be at least 1")
    check_seed(args.seed, "--seed", CliError)


def _probe_dir(path: Path) -> None:
    try:
        with tempfile.NamedTemporaryFile(dir=path, prefix=".cspace-probe-"):
            pass
    except OSError as exc:
        raise CliError(
            f"cannot write into the output folder ({exc.strerror or exc})",
            file=path,
            hint="choose a writable folder",
        ) from None


def _prepare_out_dir(path: str) -> Path:
    """Create ``--out DIR`` (and parents) now, and prove it is writable."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise CliError("exists and is not a folder", file=out, element="--out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CliError(
            f"cannot create the output folder ({exc.strerror or exc})",
            file=out,
            element="--out",
            hint="give a folder whose parent is a writable directory",
        ) from None
    _probe_dir(out)
    return out


def _check_out_file(path: str, flag: str) -> Path:
    """Prove that ``path`` can be written, without leaving a file behind."""
    p = Path(path)
    if p.is_dir():
        raise CliError("is a folder, not a file", file=p, element=flag)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise CliError(
            "the folder it goes in does not exist or is not a folder",
            file=p,
            element=flag,
            hint="create the folder first, or choose another path",
        )
    existed = p.exists()
    try:
        with open(p, "a"):
            pass
    except OSError as exc:
        raise CliError(f"cannot be written ({exc.strerror or exc})", file=p, element=flag) from None
    if not existed:
        p.unlink()
    return p


def _load_scenes(paths, tool: str = "compare") -> list[tuple[str, Any]]:
    from ..scene import ModelCache, load_scene
    from ..scene._run import cartesian_skip_note

    cache = ModelCache()
    scenes = []
    seen: dict[str, str] = {}
    for path in paths:
        scene = load_scene(path, cache=cache)
        note = cartesian_skip_note(path, [c.name for c in scene.cartesian], tool)
        if note:
            print(note, file=sys.stderr)
        if not scene.queries:
            raise CliError(
                "the scene has no planning queries (only cartesian ones)",
                file=path,
                hint="give scenes with queries:, or run `cspace-ompl cartesian` on this one",
            )
        if scene.name in seen:
            raise CliError(
                f"scene name '{scene.name}' is used by {seen[scene.name]} too",
                file=path,
                hint="give every scene a unique name: (rows are paired by scene name)",
            )
        seen[scene.name] = path
        scenes.append((path, scene))
    return scenes


class _Progress:
    """Progress on stderr: one rewritten line on a terminal, else a line per ~5%."""

    def __init__(self, total: int, what: str) -> None:
        self.total = total
        self.what = what
        self.tty = sys.stderr.isatty()
        self.every = max(1, total // 20)

    def __call__(self, done: int, total: int, index: int, result: dict) -> None:
        label = f"{result.get('scene')}/{result.get('query')} {result.get('planner', '')}"
        label = f"{label} {result.get('metric')}".replace("  ", " ")
        line = f"[{done}/{total}] {self.what}: {label}"
        if self.tty:
            sys.stderr.write("\r" + line[:110].ljust(110) + ("\n" if done == total else ""))
        elif done % self.every == 0 or done == total:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()


def _ompl_version() -> str:
    try:
        from importlib.metadata import version

        return version("ompl")
    except Exception:  # pragma: no cover - metadata missing
        return "unknown"


# -- compare --------------------------------------------------------------------------------


def run_compare(args: argparse.Namespace) -> int:
    """``cspace-ompl compare``: the paired wrapped-vs-naive sweep."""
    from ..bench.compare import check_queries, failed_row, make_tasks, run_task
    from ..bench.executors import make_executor
    from ..bench.report import torus_problem, write_report

    planners = _planners(args.planners)
    _check_numbers(args)
    if args.out:  # the report's figures, before the sweep rather than after it
        from .._optional import require

        require("matplotlib", feature="the figures of --out")
    out = _prepare_out_dir(args.out) if args.out else None
    scenes = _load_scenes(args.scenes)
    check_queries(scenes, "compare")
    simplify = not args.no_simplify
    tasks = make_tasks(scenes, planners, args.runs, args.time, args.seed, simplify=simplify)
    if out is not None:  # keep the paths the torus figures draw
        torus = {s.name for _, s in scenes if torus_problem(s.spec)}
        for t, (_, scene) in zip(tasks, _task_scenes(tasks, scenes)):
            t["keep_path"] = scene.name in torus and t["planner"] == planners[0]
    row_log = _RowLog(out / "rows.jsonl") if out is not None else None
    progress = _Progress(len(tasks), "compare")

    def finished(done: int, total: int, index: int, row: dict) -> None:
        if row_log is not None:
            row_log.append(row)
        progress(done, total, index, row)

    with make_executor(args.workers, args.dask) as executor:
        print(f"cspace-ompl: compare: {len(tasks)} runs on {executor.description}", file=sys.stderr)
        outcome = executor.run(run_task, tasks, finished, on_failure=failed_row)
    if row_log is not None:
        row_log.close()
    paths = {}
    rows = []
    for row in outcome.results:
        path = row.pop("path", None)
        if path is not None:
            key = (row["scene"], row["query"], row["planner"], row["metric"], row["run"])
            paths[key] = path
        rows.append(_row_fields(row))
    payload, stats_error = _compare_payload(rows, outcome, scenes, planners, tasks, args, executor)
    # the rows first: a Ctrl-C while the figures are drawn must not lose them
    if out is not None:
        (out / "rows.json").write_text(json.dumps(payload, indent=1) + "\n")
    if args.json:
        sys.stdout.write(json.dumps(payload) + "\n")
        sys.stdout.flush()
    else:
        _print_compare(payload)
    if out is not None and not stats_error:
        written = write_report(out, payload, scenes={s.name: s for _, s in scenes}, paths=paths)
        print(
            f"cspace-ompl: wrote {out / 'rows.json'} and {len(written)} report file(s) in {out}",
            file=sys.stderr,
        )
    return _sweep_status(rows, outcome, len(tasks), "runs", stats_error)


def _row_fields(row: dict) -> dict:
    from ..bench.compare import ROW_KEYS

    return {k: row.get(k) for k in ROW_KEYS}


class _RowLog:
    """``--out DIR/rows.jsonl``: one JSON line per finished row, written as it finishes
    (in the order runs finish), so a crash loses nothing that finished."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            self.file = open(path, "w")  # kept open for the whole sweep
        except OSError as exc:
            raise CliError(f"cannot be written ({exc.strerror or exc})", file=path) from None

    def append(self, row: dict) -> None:
        if self.file is None:
            return
        try:
            self.file.write(json.dumps(_row_fields(row)) + "\n")
            self.file.flush()
        except OSError as exc:  # a full disk must not stop the sweep: rows.json still follows
            print(
                f"cspace-ompl: warning: {self.path}: cannot append rows ({exc.strerror or exc}); "
                "no further rows go there",
                file=sys.stderr,
            )
            self.close()

    def close(self) -> None:
        f, self.file = self.file, None
        if f is not None:
            with contextlib.suppress(OSError):
                f.close()


def _compare_payload(rows, outcome, scenes, planners, tasks, args, executor):
    """The ``--json`` object, and an internal-error message if the statistics failed
    (the rows are then printed with empty ``summary`` and ``ratios``)."""
    from ..bench.compare import internal_error_message, paired_ratios, summarize

    stats_error = None
    try:
        summary = summarize(rows)
        ratios = paired_ratios(rows, resamples=BOOTSTRAP_RESAMPLES, seed=args.seed)
    except Exception as exc:  # a bug in the statistics must not lose the rows
        stats_error = internal_error_message(exc)
        summary, ratios = [], []
    payload = {
        "rows": rows,
        "summary": summary,
        "ratios": ratios,
        "partial": bool(outcome.partial),
        "settings": {
            "scenes": [str(p) for p, _ in scenes],
            "planners": planners,
            "metrics": ["wrapped", "naive"],
            "runs": args.runs,
            "time_s": args.time,
            "seed": args.seed,
            "simplify": not args.no_simplify,
            "executor": executor.description,
            "tasks": len(tasks),
            "bootstrap": {
                "resamples": BOOTSTRAP_RESAMPLES,
                "level": 0.95,
                "method": "percentile, pairs resampled within each (scene, query)",
                "seed": args.seed,
            },
            "ompl_version": _ompl_version(),
        },
    }
    return payload, stats_error


def _sweep_status(rows, outcome, total: int, what: str, stats_error: str | None = None) -> int:
    """The exit status of a sweep, with its stderr lines (see the module docstring).

    130 after Ctrl-C; else 3 if the sweep stopped early, a row holds an internal
    error or the statistics failed; else 0 -- unsolved, untimed and runs that failed
    for a reason of their own are results.
    """
    internal = [r for r in rows if r.get("internal")]
    failed = [r for r in rows if r.get("error") and not r.get("internal")]
    if failed:
        print(
            f"cspace-ompl: {len(failed)} of {len(rows)} {what} failed for a reason of their own "
            f"(their rows say why), e.g. {failed[0]['error']}",
            file=sys.stderr,
        )
    if internal:
        print(
            f"cspace-ompl: internal error in {len(internal)} of {len(rows)} {what}; "
            f"the first: {internal[0]['error']}",
            file=sys.stderr,
        )
    if stats_error:
        print(f"cspace-ompl: {stats_error}", file=sys.stderr)
    if outcome.error:
        print(
            f"cspace-ompl: internal error: the sweep stopped early: {outcome.error}; "
            f"{len(rows)} of {total} {what} finished and were written (partial: true)",
            file=sys.stderr,
        )
        return 3
    if outcome.partial:
        print(
            f"cspace-ompl: interrupted; {len(rows)} of {total} {what} finished and were "
            "written (partial: true)",
            file=sys.stderr,
        )
        return 130
    return 3 if internal or stats_error else 0


def _task_scenes(tasks, scenes):
    by_path = {os.path.abspath(p): (p, s) for p, s in scenes}
    return [by_path[t["scene_path"]] for t in tasks]


def _table(head, body) -> list[str]:
    table = [tuple(head), *[tuple(r) for r in body]]
    widths = [max(len(r[i]) for r in table) for i in range(len(head))]
    return ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in table]


def _print_compare(payload: dict) -> None:
    from ..bench.report import fmt_ci, fmt_num, fmt_pct

    body = [
        (
            s["planner"],
            s["metric"],
            str(s["runs"]),
            fmt_pct(s["success_rate"]),
            fmt_num(s["length_median"]),
            fmt_num(s["length_iqr"]),
            fmt_num(s["time_median_s"]),
            fmt_num(s["time_p95_s"]),
            fmt_pct(s["long_way_share"]),
            fmt_num(s.get("duration_median_s")),
        )
        for s in payload["summary"]
    ]
    head = ("planner", "metric", "runs", "success", "length", "iqr", "time_s", "p95_s", "long_way")
    head += ("exec_s",)
    print("\n".join(_table(head, body)))
    print()
    body = [
        (
            r["planner"],
            fmt_num(r["length_ratio"], 2),
            fmt_ci(r["length_ratio_ci"]),
            fmt_num(r["time_ratio"], 2),
            fmt_ci(r["time_ratio_ci"]),
            fmt_num(r.get("duration_ratio"), 2),
            fmt_ci(r.get("duration_ratio_ci")),
        )
        for r in payload["ratios"]
    ]
    head = ("planner", "length naive/wrapped", "95% CI", "time naive/wrapped", "95% CI")
    head += ("execution naive/wrapped", "95% CI")
    print("\n".join(_table(head, body)))
    untimed = [r for r in payload["rows"] if r.get("duration_error")]
    if untimed:
        print(
            f"\n{len(untimed)} solved run(s) not timed (exec_s), e.g. "
            f"{untimed[0]['scene']} {untimed[0]['metric']}: {untimed[0]['duration_error']}"
        )
    errors = [r for r in payload["rows"] if r["error"]]
    if errors:
        print(f"\n{len(errors)} run(s) failed, e.g. {errors[0]['scene']}: {errors[0]['error']}")


# -- bench ----------------------------------------------------------------------------------


def run_bench(args: argparse.Namespace) -> int:
    """``cspace-ompl bench``: ompl.tools.Benchmark logs and, with --db, their database."""
    from ..bench.compare import check_queries
    from ..bench.executors import make_executor
    from ..bench.ompl_benchmark import bench_task, build_database, failed_result, make_bench_tasks

    planners = _planners(args.planners)
    _check_bench_planners(planners)
    _check_numbers(args)
    log = _check_out_file(args.log, "--log")
    db = _check_out_file(args.db, "--db") if args.db else None
    if db is not None and db.resolve() == log.resolve():
        raise CliError("--db and --log name the same file", file=log)
    scenes = _load_scenes(args.scenes, "bench")
    check_queries(scenes, "bench", joint_goals_only=True)
    metrics = ("wrapped", "naive") if args.metric == "both" else (args.metric,)
    tasks = make_bench_tasks(
        scenes,
        planners,
        args.runs,
        args.time,
        args.seed,
        metrics=metrics,
        simplify=not args.no_simplify,
    )
    with make_executor(args.workers, args.dask) as executor:
        print(
            f"cspace-ompl: bench: {len(tasks)} benchmark(s) of {len(planners)} planner(s) × "
            f"{args.runs} runs on {executor.description}",
            file=sys.stderr,
        )
        outcome = executor.run(
            bench_task, tasks, _Progress(len(tasks), "bench"), on_failure=failed_result
        )
    results = outcome.results
    logs = [r["log"] for r in results if r["log"]]
    log.write_text("".join(logs))
    lines = [f"wrote {log}: {len(logs)} experiment(s), one OMPL log each, concatenated"]
    for r in results:
        if r["partial"]:
            state = "partial"
        elif r["error"]:
            state = "error: " + r["error"]
        else:
            state = "ok"
        lines.append(f"  {r['experiment'] or r['scene'] + '/' + r['query']}: {state}")
    if db is not None and logs:
        build_database(logs, db)
        lines.append(f"wrote {db}: " + _db_summary(db))
    elif db is not None:
        lines.append(f"no database written: no experiment finished ({db})")
    print("\n".join(lines))
    return _sweep_status(results, outcome, len(tasks), "benchmark(s)")


def _check_bench_planners(planners: list[str]) -> None:
    """Refuse planner sets that cannot share one Benchmark.

    BITstar leaks inside a Benchmark (:data:`BENCH_UNSUPPORTED`). The informed
    planners need the Python path-length objective on the shared SimpleSetup;
    with it, a PRM-family planner in the same Benchmark deadlocks (checked:
    BITstar, AORRTC or InformedRRTstar followed by PRM or PRMstar never
    returns), presumably PRM's second thread waiting for a GIL that the thread
    joining it holds.
    """
    from ..planning import get_planner

    refused = [p for p in planners if p in BENCH_UNSUPPORTED]
    if refused:
        raise CliError(
            f"{refused[0]} cannot run in bench: {BENCH_UNSUPPORTED[refused[0]]}",
            element="--planners",
            hint=f"compare {refused[0]} with `cspace-ompl compare`, which plans it run by run",
        )
    infos = [get_planner(p) for p in planners]
    informed = [i.name for i in infos if i.informed]
    threaded = [i.name for i in infos if i.multithreaded]
    if informed and threaded:
        raise CliError(
            f"{', '.join(informed)} and {', '.join(threaded)} cannot share one OMPL Benchmark "
            "(the Python path-length objective the informed planners need deadlocks the "
            "PRM family's second thread)",
            element="--planners",
            hint="benchmark them with two bench commands, e.g. --planners "
            f"{','.join(informed)} and --planners {','.join(threaded)}",
        )


def _db_summary(db: Path) -> str:
    import sqlite3

    con = sqlite3.connect(db)
    try:
        n_exp = con.execute("SELECT COUNT(*) FROM experiments").fetchone()[0]
        rows = con.execute(
            "SELECT plannerConfigs.name, COUNT(*), SUM(runs.solved) FROM runs "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
            "GROUP BY plannerConfigs.name ORDER BY plannerConfigs.name"
        ).fetchall()
    finally:
        con.close()
    parts = [f"{name} {int(solved or 0)}/{n} solved" for name, n, solved in rows]
    total = sum(n for _, n, _ in rows)
    return f"{n_exp} experiment(s), {total} runs ({'; '.join(parts)})"
