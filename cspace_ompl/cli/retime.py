"""Trajectories on the command line: ``plan --trajectory`` and ``retime``.

``plan ... --trajectory`` adds to every JSON row the key ``trajectory``:
``{"t", "q", "qd", "qdd", "duration", "dt", "stops", "blends"}`` (``null`` when
the query is unsolved). ``retime PROBLEM --path PATH.json`` times a given path,
re-checked against the problem's obstacles, and can write the MoveIt
``RobotTrajectory`` YAML, a CSV and a PNG figure.

Limits: velocities from the URDF; the scene's ``planner.trajectory`` block,
then ``--limits joint_limits.yaml``, then ``--max-velocity`` and
``--max-acceleration NAME=VALUE`` override them in that order. A MoveIt
request's scaling factors apply unless ``--scaling`` is given.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

__all__ = ["add_retime_command", "add_trajectory_args", "timed", "trajectory_summary"]


def add_trajectory_args(p: argparse.ArgumentParser, flag: bool = True) -> None:
    """The timing flags (``--trajectory`` itself only when ``flag``)."""
    if flag:
        p.add_argument(
            "--trajectory",
            action="store_true",
            help="time each solved path (TOPP-RA, re-checked) and add it to the JSON rows",
        )
    p.add_argument("--dt", type=float, default=0.01, help="trajectory sample period (s, 0.01)")
    p.add_argument("--limits", metavar="YAML", help="MoveIt joint_limits.yaml")
    p.add_argument(
        "--max-acceleration",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="acceleration limit of a joint (rad/s² or m/s²); repeatable",
    )
    p.add_argument(
        "--max-velocity",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="velocity limit of a joint, overriding the URDF's; repeatable",
    )
    p.add_argument(
        "--scaling",
        type=float,
        nargs=2,
        metavar=("V", "A"),
        help="velocity and acceleration scaling factors in [0, 1] (0 means 1)",
    )
    p.add_argument("--no-blend", action="store_true", help="stop at every waypoint")


def _limits(args, scene) -> list:
    from ..planning._limits import limits_from_pairs, read_joint_limits

    out = []
    if getattr(scene.planner, "trajectory", None) is not None:
        out.append(scene.planner.trajectory)
    if args.limits:
        out.append(read_joint_limits(args.limits)[0])
    out.append(limits_from_pairs(args.max_velocity, "velocity"))
    out.append(limits_from_pairs(args.max_acceleration, "acceleration"))
    return out


def _scaling(args, scene):
    if args.scaling is not None:
        return tuple(args.scaling)
    return getattr(scene.planner, "scaling", None)


def check_timing_flags(args) -> None:
    """The timing flags' values, before any file is read or path timed: ``--dt`` in
    its range, ``--scaling`` factors, and every ``NAME=VALUE`` limit's value; and
    that toppra (the ``traj`` extra) is installed."""
    from .._optional import require
    from ..planning._limits import limits_from_pairs, scaling_factors
    from ..planning._trajectory import check_dt

    require("toppra", feature="timing a path (TOPP-RA)")
    check_dt(args.dt, "--dt")
    if args.scaling is not None:
        scaling_factors(tuple(args.scaling), "--scaling")
    limits_from_pairs(args.max_velocity, "velocity")
    limits_from_pairs(args.max_acceleration, "acceleration")


def timed(args, scene, path, metric: str):
    """The :class:`~cspace_ompl.planning.Trajectory` of ``path`` under the flags."""
    from ..planning import retime

    check_timing_flags(args)
    return retime(
        scene.spec,
        path,
        checker=scene.checker,
        limits=_limits(args, scene),
        scaling=_scaling(args, scene),
        dt=args.dt,
        metric=metric,
        blend=not args.no_blend,
    )


def trajectory_value(args, scene, res):
    """The ``trajectory`` value of a ``plan --json`` row: a dict, or None if unsolved."""
    if not res.solved:
        return None
    return timed(args, scene, res.path, res.metric).to_dict()


def trajectory_summary(rows: list) -> None:
    """One line per timed row, printed under the ``plan`` table."""
    for r in rows:
        tr = r.get("trajectory")
        if tr:
            print(
                f"trajectory {r['problem']} {r['query']}: {tr['duration']:.3f} s, "
                f"{len(tr['t'])} samples, {tr['stops']} stops, {tr['blends']} blends"
            )


def add_retime_command(sub) -> None:
    from ._problem import _add_problem_args

    p = sub.add_parser("retime", help="time a path (TOPP-RA), re-checked against a problem")
    p.add_argument("problem", metavar="PROBLEM", help="a scene .yaml or SCENE.yaml:REQUEST.yaml")
    p.add_argument(
        "--path",
        required=True,
        metavar="PATH.json",
        help='a plan --json row, {"joint_names", "path"}, or a list of waypoints',
    )
    p.add_argument("--query", help="which query's row to take from a multi-row file")
    p.add_argument(
        "--metric", choices=("wrapped", "naive"), help="how waypoints are joined (default: row's)"
    )
    add_trajectory_args(p, flag=False)
    p.add_argument("--moveit", metavar="OUT.yaml", help="write a MoveIt RobotTrajectory")
    p.add_argument(
        "--wrap", action="store_true", help="wrap continuous joints to [-π, π) in the MoveIt file"
    )
    p.add_argument("--csv", metavar="OUT.csv", help="write t, q, qd, qdd as CSV")
    p.add_argument("--figure", metavar="OUT.png", help="plot q, qd, qdd per joint with limits")
    p.add_argument("--json", action="store_true", help="print the trajectory as one JSON object")
    _add_problem_args(p)
    p.set_defaults(func=run_retime)


def _row_metric(path: str, query: str | None) -> str:
    try:
        text = Path(path).read_text()
        try:
            rows = json.loads(text)
        except ValueError:  # JSON lines, as plan --json prints them
            rows = [json.loads(line) for line in text.splitlines() if line.strip()]
        if not isinstance(rows, list):
            rows = [rows]
    except (OSError, ValueError):
        return "wrapped"
    for r in rows:
        if isinstance(r, dict) and (query is None or r.get("query") == query):
            return str(r.get("metric", "wrapped"))
    return "wrapped"


def run_retime(args) -> int:
    from ..planning._trajectory_io import check_output
    from ..robot import JointType
    from ..scene._scene import ModelCache
    from ..scene._validate import path_from_json
    from ._problem import load_problem

    check_timing_flags(args)
    for flag, out, kind in (("--moveit", args.moveit, "yaml"), ("--csv", args.csv, "csv"),
                            ("--figure", args.figure, "figure")):  # fmt: skip
        if out:  # refused now, not after the whole retime
            check_output(out, flag, kind)
    scene = load_problem(args.problem, args, ModelCache())
    path = path_from_json(args.path, scene.spec.columns, args.query)
    metric = args.metric or _row_metric(args.path, args.query)
    tr = timed(args, scene, path, metric)
    from ..planning._trajectory_io import write_csv, write_figure, write_moveit

    if args.moveit:
        write_moveit(tr, args.moveit, wrap=args.wrap)
    if args.csv:
        write_csv(tr, args.csv)
    if args.figure:
        prismatic = [j.name for j in scene.model.joints if j.type == JointType.PRISMATIC]
        write_figure(tr, args.figure, title=f"{Path(args.problem).name}", prismatic=prismatic)
    if args.json:
        out = {"problem": args.problem, "joint_names": list(tr.columns), "metric": metric}
        out["retime_s"] = tr.retime_s
        out["trajectory"] = tr.to_dict()
        sys.stdout.write(json.dumps(out) + "\n")
    else:
        print(
            f"timed: {tr.duration:.3f} s, {len(tr.t)} samples every {tr.dt:g} s, "
            f"{tr.stops} stops, {tr.blends} blends, {tr.states_checked} states re-checked, "
            f"retimed in {tr.retime_s * 1e3:.1f} ms"
        )
    return 0
