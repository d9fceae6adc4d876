"""The ``cartesian`` subcommand: straight-line moves of a link.

Three forms::

    cspace-ompl cartesian SCENE.yaml [--query Q]                  # the scene's cartesian: queries
    cspace-ompl cartesian SCENE.yaml [--query Q] --link L --xyz X Y Z [--quat X Y Z W]
    cspace-ompl cartesian SCENE.yaml [--query Q] --link L --delta DX DY DZ [--delta-frame root]
    cspace-ompl cartesian SCENE.yaml:REQUEST.yaml --urdf F --srdf F --package-root D
                                                  # a MoveIt GetCartesianPath request

With ``--xyz`` or ``--delta`` the move starts at the start of query ``Q`` (a planning
or a cartesian query; default the scene's first). ``--max-step``,
``--max-rotation-step``, ``--jump-threshold`` and ``--offset`` override the query's
own settings. One row per move: a table, or with ``--json`` one JSON object per line
(``problem, query, link, joint_names, path, fraction, stop_reason, pose_error, ...``).
The exit status follows ``plan``: 0 whatever the fraction, 2 for bad input (one line
on stderr), 3 for an internal error.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from functools import partial
from typing import Any

from ..errors import CliError

__all__ = ["add_cartesian_command", "run_cartesian"]


def add_cartesian_command(sub) -> None:
    from ._problem import _add_problem_args
    from .retime import add_trajectory_args

    p = sub.add_parser("cartesian", help="straight-line moves of a link, tracked by IK")
    p.add_argument(
        "problem",
        metavar="PROBLEM",
        help="a scene .yaml, or SCENE.yaml:REQUEST.yaml (a MoveIt GetCartesianPath request)",
    )
    p.add_argument("--query", help="the query to run, or whose start an --xyz/--delta move takes")
    p.add_argument("--link", help="the link to move (with --xyz or --delta)")
    target = p.add_mutually_exclusive_group()
    target.add_argument("--xyz", type=float, nargs=3, metavar=("X", "Y", "Z"),
                        help="go to this tool position (root frame)")  # fmt: skip
    target.add_argument("--delta", type=float, nargs=3, metavar=("DX", "DY", "DZ"),
                        help="move the tool by this much")  # fmt: skip
    p.add_argument("--quat", type=float, nargs=4, metavar=("X", "Y", "Z", "W"),
                   help="with --xyz: the tool orientation (default: kept)")  # fmt: skip
    p.add_argument("--delta-frame", choices=("tool", "root"), default="tool",
                   help="the axes of --delta (default: the tool's)")  # fmt: skip
    p.add_argument("--offset", type=float, nargs=3, metavar=("X", "Y", "Z"),
                   help="the tool point in the link frame")  # fmt: skip
    p.add_argument("--max-step", type=float, metavar="M", help="largest tool step (m, 0.005)")
    p.add_argument("--max-rotation-step", type=float, metavar="RAD",
                   help="largest tool rotation step (rad, default 3.5 x max-step)")  # fmt: skip
    p.add_argument("--jump-threshold", type=float, metavar="F",
                   help="MoveIt's relative jump threshold (0: off)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="one JSON object per move on stdout")
    p.add_argument("--trajectory", action="store_true",
                   help="time each path (TOPP-RA, re-checked) and add it to the rows")  # fmt: skip
    add_trajectory_args(p, flag=False)
    _add_problem_args(p)
    p.set_defaults(func=run_cartesian)


def _load(args, cache):
    """The Scene of a scene file or of a MoveIt pair with a GetCartesianPath request."""
    from ._problem import load_problem, moveit_options, moveit_pair

    problem = args.problem
    pair = moveit_pair(problem, args)
    if pair is not None:
        from ..scene._moveit_cartesian import load_moveit_cartesian

        return load_moveit_cartesian(*pair, **moveit_options(args, cache))
    return load_problem(problem, args, cache)


def _overrides(args) -> dict:
    out: dict = {}
    for flag, key in (("max_step", "max_step"), ("max_rotation_step", "max_rotation_step"),
                      ("jump_threshold", "jump_threshold")):  # fmt: skip
        v = getattr(args, flag)
        if v is not None:
            if not (v >= 0 if key == "jump_threshold" else v > 0):
                bound = ">= 0" if key == "jump_threshold" else "> 0"
                raise CliError(f"--{flag.replace('_', '-')} {v} must be {bound}")
            out[key] = v
    if args.offset is not None:
        out["offset"] = list(args.offset)
    return out


def _adhoc(args, scene):
    """``(name, link, start, waypoints)`` of an --xyz / --delta move."""
    from ..cartesian import Delta

    if not args.link:
        raise CliError("--xyz and --delta need --link", hint="name the link to move")
    if args.quat is not None and args.xyz is None:
        raise CliError("--quat goes with --xyz", hint="give --xyz X Y Z --quat X Y Z W")
    if args.query is None:
        pool = [*scene.queries, *scene.cartesian]
        if not pool:  # pragma: no cover - a loaded scene has a query
            raise CliError("the scene has no query to start from", file=args.problem)
        start, name = pool[0].start, pool[0].name
    else:
        names = [q.name for q in scene.queries]
        q = scene.query(args.query) if args.query in names else scene.cartesian_query(args.query)
        start, name = q.start, q.name
    if args.xyz is not None:
        wp = list(args.xyz) + (list(args.quat) if args.quat is not None else [])
        return f"{name}:xyz", args.link, start, [wp]
    return f"{name}:delta", args.link, start, [Delta(args.delta, None, args.delta_frame)]


def _print_table(rows: list) -> None:
    head = ("query", "link", "fraction", "stop", "states", "pos_err_m", "ori_err_rad", "time_s")
    out = [head]
    for r in rows:
        out.append((
            r["query"], r["link"], f"{r['fraction']:.4f}", str(r["stop_reason"] or "-"),
            str(len(r["path"])), f"{r['pose_error']['position']:.2e}",
            f"{r['pose_error']['orientation']:.2e}", f"{r['time_s']:.4f}",
        ))  # fmt: skip
    widths = [max(len(row[i]) for row in out) for i in range(len(head))]
    for row in out:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())


def run_cartesian(args) -> int:
    from ..scene import ModelCache
    from ..scene._run import cartesian_row
    from .retime import check_timing_flags, timed, trajectory_summary

    if args.trajectory:
        check_timing_flags(args)  # before any work: the flags, and toppra installed
    if args.resolution is not None and not args.resolution > 0:
        raise CliError(f"--resolution {args.resolution} must be > 0")
    overrides = _overrides(args)
    scene = _load(args, ModelCache())
    runs: list[tuple[str, Callable[[], Any]]]
    if args.xyz is not None or args.delta is not None:
        from ..cartesian import cartesian_path

        name, link, start, waypoints = _adhoc(args, scene)
        runs = [(name, lambda: cartesian_path(scene.checker, start, waypoints, link=link,
                                              **overrides))]  # fmt: skip
    else:
        if args.link or args.quat or args.delta_frame != "tool":
            raise CliError("--link, --quat and --delta-frame go with --xyz or --delta",
                           hint="give --xyz X Y Z or --delta DX DY DZ")  # fmt: skip
        if not scene.cartesian:
            raise CliError(
                "the scene has no cartesian queries",
                file=args.problem,
                hint="add cartesian: to the scene, or give --link L and --xyz or --delta",
            )
        chosen = scene.cartesian if args.query is None else [scene.cartesian_query(args.query)]
        runs = [(q.name, partial(scene.cartesian_path, q.name, **overrides)) for q in chosen]
    rows = []
    for name, run in runs:
        res = run()
        row = cartesian_row(args.problem, name, res)
        if args.trajectory:  # the valid prefix of a partial line is timed too
            path = res.path
            row["trajectory"] = (
                timed(args, scene, path, "wrapped").to_dict() if len(path) > 1 else None
            )
        rows.append(row)
        if args.json:
            sys.stdout.write(json.dumps(row) + "\n")
            sys.stdout.flush()
    if not args.json:
        _print_table(rows)
        trajectory_summary(rows)
    return 0
