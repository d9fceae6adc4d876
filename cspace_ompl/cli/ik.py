"""The ``ik`` subcommand: ``cspace-ompl ik URDF --link L --xyz X Y Z [--quat X Y Z W]``.

Prints the solutions (joint values in the group's column order) and their pose
errors, or ``unreachable``; ``--json`` prints one object
(:meth:`~cspace_ompl.ik.IkResult.to_dict`). An unreachable pose exits 1, bad
input exits 2 (one line on stderr), a solution 0.
"""

from __future__ import annotations

import argparse
import json

from .._seeds import SEED_HELP, check_seed

__all__ = ["add_ik_command", "run_ik"]


def add_ik_command(sub) -> None:
    p = sub.add_parser("ik", help="inverse kinematics of one link of a URDF")
    p.add_argument("urdf", help="the URDF file")
    p.add_argument("--link", required=True, help="the link to place")
    p.add_argument("--xyz", type=float, nargs=3, required=True, metavar=("X", "Y", "Z"))
    p.add_argument("--quat", type=float, nargs=4, metavar=("X", "Y", "Z", "W"), help="orientation")
    p.add_argument("--frame", help="the link the pose is given in (default: the root)")
    p.add_argument(
        "--offset", type=float, nargs=3, metavar=("X", "Y", "Z"), help="tool point in the link"
    )
    p.add_argument("--position-tolerance", type=float, default=1e-3, metavar="M")
    p.add_argument(
        "--orientation-tolerance",
        type=float,
        nargs="+",
        default=[0.01],
        metavar="RAD",
        help="one angle, or three per-axis values",
    )
    p.add_argument("--free-axis", choices=("x", "y", "z"), help="free rotation about this axis")
    p.add_argument("--solutions", type=int, default=1, help="distinct solutions wanted (>= 1)")
    p.add_argument("--seed", type=int, default=0, help=f"random seed of the restarts ({SEED_HELP})")
    p.add_argument("--joints", nargs="+", help="the group (default: every independent joint)")
    p.add_argument("--base", choices=("se2", "se3"), help="add a virtual planar/floating base")
    p.add_argument(
        "--workspace",
        type=float,
        nargs=6,
        metavar=("XMIN", "YMIN", "ZMIN", "XMAX", "YMAX", "ZMAX"),
        help="translation bounds of planar/floating joints",
    )
    p.add_argument("--package-root", action="append", default=[], metavar="DIR", help="repeatable")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run_ik)


def run_ik(args: argparse.Namespace) -> int:
    from ..errors import CliError
    from ..ik import ik
    from ..robot import load_robot

    tol = args.orientation_tolerance
    if len(tol) not in (1, 3):
        raise CliError("--orientation-tolerance takes one angle or three per-axis values")
    if args.solutions < 1:  # before any file is read (0 and -1 used to mean 1)
        raise CliError(
            f"--solutions {args.solutions} must be at least 1", hint="e.g. --solutions 3"
        )
    check_seed(args.seed, "--seed", CliError)
    ws = None if args.workspace is None else [args.workspace[:3], args.workspace[3:]]
    model = load_robot(args.urdf, package_roots=args.package_root, base=args.base, workspace=ws)
    pose = list(args.xyz) + (list(args.quat) if args.quat else [])
    res = ik(
        model,
        args.link,
        pose,
        frame=args.frame,
        offset=args.offset,
        position_tolerance=args.position_tolerance,
        orientation_tolerance=tol[0] if len(tol) == 1 else tol,
        free_axis=args.free_axis,
        n_solutions=args.solutions,
        rng=args.seed,
        joints=args.joints,
    )
    if args.json:
        print(json.dumps(res.to_dict()))
        return 0 if res.success else 1
    if not res.success:
        best = res.best
        detail = (
            f"; closest: position error {best.position_error:.4g} m, "
            f"orientation error {best.orientation_error:.4g} rad"
            if best is not None
            else ""
        )
        print(f"{res.status} after {res.attempts} attempts ({res.time_s * 1e3:.1f} ms){detail}")
        return 1
    print(f"solved: {len(res.solutions)} solution(s) in {res.time_s * 1e3:.1f} ms")
    print("joints: " + " ".join(res.columns))
    for s in res.solutions:
        vals = " ".join(f"{x:.6f}" for x in s.q)
        print(
            f"{vals}  (position error {s.position_error:.2e} m, "
            f"orientation error {s.orientation_error:.2e} rad)"
        )
    return 0
