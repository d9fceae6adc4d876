"""The ``plan`` and ``validate`` subcommands of ``cspace-ompl``.

``plan`` loads every problem, sharing robot models between them, plans every
query and prints one row per query: a table, or with ``--json`` one JSON
object per line on stdout (progress and logs go to stderr). No problem ends
the batch: a problem or query that cannot be run (a
:class:`~cspace_ompl.errors.CspaceError`: bad input) gives an error row, and
one that fails with any other exception (our bug) an error row with
``internal: true``. Exit status: 3 if any row is internal, else 2 if any row
is an error, else 0 (unsolved is not an error); 130 on Ctrl-C.
"""

from __future__ import annotations

import json
import os
import sys

from .._seeds import SEED_HELP, check_seed
from ..errors import CliError, CspaceError

__all__ = ["add_scene_commands", "run_plan", "run_validate"]

from ._problem import _add_problem_args, load_problem


def add_scene_commands(sub) -> None:
    p = sub.add_parser("plan", help="plan the queries of scene files or MoveIt problems")
    p.add_argument(
        "problems",
        nargs="+",
        metavar="PROBLEM",
        help="a scene .yaml, or a MoveIt pair SCENE.yaml:REQUEST.yaml",
    )
    p.add_argument("--planner", help="planner name (default: the scene's, or RRTConnect)")
    p.add_argument("--time", type=float, help="seconds for planning plus simplification")
    p.add_argument("--seed", type=int, help=f"random seed ({SEED_HELP})")
    p.add_argument("--metric", choices=("wrapped", "naive"), help="wrapped (true) or naive")
    p.add_argument("--no-simplify", action="store_true", help="skip path simplification")
    p.add_argument("--json", action="store_true", help="one JSON object per query on stdout")
    p.add_argument(
        "--motion",
        choices=("discrete", "exact"),
        default="discrete",
        help="edge checks at the resolution (default), or certified by clearance",
    )
    p.add_argument(
        "--portfolio",
        type=int,
        metavar="N",
        help="N attempts of every query at once (this process and N-1 warm workers); the "
        "first exact solution wins",
    )
    p.add_argument(
        "--deterministic",
        action="store_true",
        help="with --portfolio: run every attempt to its end, keep the lowest-numbered solved",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=int, metavar="N", help="spread the queries over N local processes"
    )
    where.add_argument(
        "--dask", metavar="ADDRESS", help="send the queries to a Dask cluster (tcp://host:8786)"
    )
    _add_problem_args(p)
    from .retime import add_retime_command, add_trajectory_args

    add_trajectory_args(p)
    p.set_defaults(func=run_plan)
    add_retime_command(sub)

    v = sub.add_parser("validate", help="re-check a path densely against a problem")
    v.add_argument("problem", metavar="PROBLEM", help="a scene .yaml or SCENE.yaml:REQUEST.yaml")
    v.add_argument(
        "--path",
        required=True,
        metavar="PATH.json",
        help='a plan --json row, {"joint_names", "path"}, or a list of waypoints',
    )
    v.add_argument("--query", help="which query's row to take from a multi-row file")
    v.add_argument(
        "--metric",
        choices=("wrapped", "naive"),
        default=None,
        help="how waypoints are joined (default: the row's metric, else wrapped)",
    )
    v.add_argument(
        "--joint-step",
        type=float,
        default=0.005,
        help="largest per-joint step (rad or m) of the re-check (default 0.005)",
    )
    v.add_argument("--json", action="store_true", help="print the report as JSON")
    _add_problem_args(v)
    v.set_defaults(func=run_validate)


class _Progress:
    """A progress line on stderr for batches of more than a few problems."""

    def __init__(self, total: int) -> None:
        self.total = total
        self.on = total > 3
        self.tty = sys.stderr.isatty()

    def step(self, done: int, label: str) -> None:
        if not self.on:
            return
        width = 24
        fill = int(width * done / self.total)
        bar = "#" * fill + "-" * (width - fill)
        line = f"[{bar}] {done}/{self.total} {label}"
        if self.tty:
            sys.stderr.write("\r" + line[:100].ljust(100))
            if done == self.total:
                sys.stderr.write("\n")
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()


def _emit(row: dict, as_json: bool, table: list) -> None:
    if as_json:
        sys.stdout.write(json.dumps(row) + "\n")
        sys.stdout.flush()
    else:
        table.append(row)


def _print_table(rows: list) -> None:
    head = ("problem", "query", "solved", "length", "time_s", "states", "edges")
    out = [head]
    for r in rows:
        if "error" in r:
            out.append((r["problem"], str(r["query"] or "-"), "ERROR", "-", "-", "-", "-"))
            continue
        length = "-" if r["length"] is None else f"{r['length']:.4f}"
        out.append(
            (
                r["problem"],
                r["query"],
                "yes" if r["solved"] else "no",
                length,
                f"{r['total_time_s']:.3f}",
                str(r["validity_checks"]),
                str(r["motion_checks"]),
            )
        )
    widths = [max(len(row[i]) for row in out) for i in range(len(head))]
    for row in out:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())
    for r in rows:
        if "error" in r:
            where = "" if r["problem"] in r["error"] else f"{r['problem']}: "
            print(f"error: {where}{r['error']}")


def run_plan(args) -> int:
    from ..scene import ModelCache, error_row, result_row
    from ..scene._run import cartesian_skip_note
    from .retime import check_timing_flags, trajectory_summary, trajectory_value

    if args.trajectory:
        check_timing_flags(args)  # before any work: the flags, and toppra installed
    if args.time is not None and not args.time > 0:
        raise CliError(f"--time {args.time} must be > 0")
    if args.resolution is not None and not args.resolution > 0:
        raise CliError(f"--resolution {args.resolution} must be > 0")
    if args.planner is not None:
        from ..planning import get_planner

        get_planner(args.planner)  # an unknown name lists the valid ones before any work
    overrides = {}
    if args.planner:
        overrides["planner"] = args.planner
    if args.time is not None:
        overrides["time"] = args.time
    if args.seed is not None:
        overrides["seed"] = check_seed(args.seed, "--seed", CliError)
    if args.metric:
        overrides["metric"] = args.metric
    if args.no_simplify:
        overrides["simplify"] = False
    _check_parallel_flags(args, overrides)
    if args.workers not in (None, 1) or args.dask is not None:
        return _run_plan_workers(args, overrides)
    cache = ModelCache()
    status = 0
    rows: list = []
    progress = _Progress(len(args.problems))

    internal: list[str] = []  # the messages of internal-error rows
    startup = 0.0  # --portfolio: starting the worker pool and its replicas

    def failed(problem: str, query: str | None, exc: Exception) -> None:
        nonlocal status
        row = error_row(problem, query, exc)
        if isinstance(exc, CspaceError):
            status = max(status, 2)
        else:  # our bug: say so in the row; the other problems still run
            from ..bench.compare import internal_error_message

            if getattr(args, "debug", False):
                raise exc
            row["error"] = internal_error_message(exc)
            row["internal"] = True
            internal.append(row["error"])
            status = 3
        _emit(row, args.json, rows)

    try:
        for k, problem in enumerate(args.problems):
            try:
                scene = load_problem(problem, args, cache)
            except Exception as exc:
                failed(problem, None, exc)
                progress.step(k + 1, problem)
                continue
            note = cartesian_skip_note(problem, [c.name for c in scene.cartesian], "plan")
            if note:
                print(note, file=sys.stderr)
            for q in scene.queries:
                try:
                    res = scene.plan(q.name, **overrides)
                    row = result_row(problem, q.name, res)
                    if "portfolio" in res.extra:
                        row["portfolio"] = _portfolio_summary(res.extra["portfolio"])
                        startup += res.extra["portfolio"]["startup_s"]
                    if args.trajectory:
                        row["trajectory"] = trajectory_value(args, scene, res)
                    _emit(row, args.json, rows)
                except Exception as exc:
                    failed(problem, q.name, exc)
            progress.step(k + 1, problem)
    except KeyboardInterrupt:
        if not args.json:
            _print_table(rows)
        print(
            f"cspace-ompl: interrupted; {len(rows) if not args.json else 'the'} finished rows "
            "were written",
            file=sys.stderr,
        )
        return 130
    if not args.json:
        _print_table(rows)
        trajectory_summary(rows)
    if startup:
        print(
            f"cspace-ompl: portfolio: {startup:.2f} s starting worker processes and their "
            "robot replicas (not in the plan times)",
            file=sys.stderr,
        )
    if cache.loads:
        print(
            f"cspace-ompl: {cache.loads} robot model(s) loaded for {len(args.problems)} problem(s)",
            file=sys.stderr,
        )
    if internal:
        print(
            f"cspace-ompl: internal error in {len(internal)} row(s) (run with --debug for the "
            f"traceback); the first: {internal[0]}",
            file=sys.stderr,
        )
    return status


def _check_parallel_flags(args, overrides: dict) -> None:
    """``--portfolio``, ``--deterministic``, ``--workers`` and ``--dask``: values and
    combinations, before any work."""
    if args.portfolio is not None:
        from ..parallel import MAX_PORTFOLIO

        if not 1 <= args.portfolio <= MAX_PORTFOLIO:
            raise CliError(f"--portfolio {args.portfolio} must be from 1 to {MAX_PORTFOLIO}")
        overrides["portfolio"] = args.portfolio
    if args.deterministic:
        if args.portfolio is None:
            raise CliError("--deterministic needs --portfolio N")
        overrides["deterministic"] = True
    if args.workers is not None and args.workers < 1:
        raise CliError(f"--workers {args.workers} must be at least 1")
    if args.workers not in (None, 1) or args.dask is not None:
        flag = "--workers" if args.dask is None else "--dask"
        if args.portfolio is not None:
            raise CliError(
                f"--portfolio and {flag} do not go together",
                hint="--workers N plans N queries at once; --portfolio N plans one query N "
                "ways at once",
            )
        if args.trajectory:
            raise CliError(
                f"--trajectory is not available with {flag}",
                hint="time the paths afterwards with `cspace-ompl retime`",
            )


def _portfolio_summary(info: dict) -> dict:
    """The ``portfolio`` field of a ``plan --json`` row."""
    keys = ("attempt", "planner", "seed", "where", "solved", "lost", "time_s", "error")
    return {
        "winner": info["winner"],
        "mode": info["mode"],
        "startup_s": info["startup_s"],
        "attempts": [{k: a[k] for k in keys} for a in info["attempts"]],
    }


def _run_plan_workers(args, overrides: dict) -> int:
    """``plan --workers N`` / ``--dask ADDRESS``: the problems' queries in worker
    processes, rows streamed in problem and query order (:mod:`cspace_ompl.parallel`)."""
    from .._limits import limit_overrides
    from ..parallel import plan_problems
    from ._problem import load_problem_from_options

    options = {
        "urdf": args.urdf,
        "srdf": args.srdf,
        "package_root": list(args.package_root),
        "resolution": args.resolution,
        "self_collision": args.self_collision,
        "motion": args.motion,
        "scene_diff": list(args.scene_diff),
        # absolute: a worker need not share this process's working folder
        "pointcloud": [os.path.abspath(f) for f in getattr(args, "pointcloud", None) or ()],
        "pointcloud_radius": getattr(args, "pointcloud_radius", 0.01),
        "limits": limit_overrides(),
    }
    rows: list = []
    status = 0
    internal: list[str] = []

    def on_row(row: dict) -> None:
        nonlocal status
        if "error" in row:
            status = max(status, 3 if row.get("internal") else 2)
            if row.get("internal"):
                internal.append(row["error"])
        _emit(row, args.json, rows)

    try:
        plan_problems(args.problems, [None] * len(args.problems), load_problem_from_options,
                      options, overrides, workers=args.workers, dask=args.dask,
                      on_row=on_row)  # fmt: skip
    except KeyboardInterrupt:
        if not args.json:
            _print_table(rows)
        print("cspace-ompl: interrupted; the finished rows were written", file=sys.stderr)
        return 130
    if not args.json:
        _print_table(rows)
    if internal:
        print(
            f"cspace-ompl: internal error in {len(internal)} row(s) (run with --workers 1 "
            f"--debug for the traceback); the first: {internal[0]}",
            file=sys.stderr,
        )
    return status


def run_validate(args) -> int:
    from ..scene import ModelCache, path_from_json, validate_path
    from ..scene._validate import load_path_document, metric_of

    metric = args.metric or metric_of(load_path_document(args.path))  # bounded, before the robot
    scene = load_problem(args.problem, args, ModelCache())
    path = path_from_json(args.path, scene.spec.columns, args.query)
    report = validate_path(scene.checker, path, metric=metric, joint_step=args.joint_step)
    if args.json:
        print(json.dumps(report.as_dict()))
    else:
        print(report.message())
    return 0 if report.valid else 1
