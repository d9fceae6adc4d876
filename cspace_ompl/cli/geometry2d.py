"""The ``cobs``, ``minkowski`` and ``slices`` subcommands of ``cspace-ompl``.

:func:`add_geometry_commands` registers them on the ``subparsers`` object of
the main parser; each parser gets ``func(args) -> int``. Everything heavy
(numpy, scipy, shapely, matplotlib) is imported inside the ``run_*``
functions so that registering the commands costs nothing at start-up.
Problems with the inputs raise :class:`~cspace_ompl.errors.GeometryError`,
which the CLI maps to exit status 2.

Examples::

    cspace-ompl cobs --arm 2r --obstacle=1.2,0.5,0.3 --resolution 200 --png cspace.png
    cspace-ompl cobs --arm nr --lengths 1,0.8,0.5 --obstacle=-1,1,0.4 --npy grid.npy
    cspace-ompl minkowski A.json B.json --reflect-a --json
    cspace-ompl slices robot.json obstacle.json --k 64 --png slices.png
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

from cspace_ompl.errors import GeometryError

__all__ = ["add_geometry_commands", "run_cobs", "run_minkowski", "run_slices"]

_DEFAULT_LENGTHS = {"2r": "1,1", "3r": "1,1,1"}


def add_geometry_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``cobs``, ``minkowski`` and ``slices`` on ``subparsers``.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The object returned by ``parser.add_subparsers()``.
    """
    p = subparsers.add_parser(
        "cobs",
        help="C-space map of a planar n-R arm on the torus",
        description=(
            "Boolean C-space map of a planar arm (base at the origin, relative joint "
            "angles) among circle and polygon obstacles. Cell [i, j, ...] is the "
            "configuration (2*pi*i/R, 2*pi*j/R, ...); True = in collision."
        ),
    )
    p.add_argument("--arm", choices=("2r", "3r", "nr"), default="2r", help="arm type (default 2r)")
    p.add_argument(
        "--lengths",
        metavar="L1,L2,...",
        help="link lengths (default 1,1 for 2r and 1,1,1 for 3r; required for nr)",
    )
    p.add_argument(
        "--obstacle",
        action="append",
        default=[],
        metavar="CX,CY,R",
        help="circle obstacle; repeatable. Write --obstacle=CX,CY,R so negative numbers parse",
    )
    p.add_argument(
        "--obstacle-polygon",
        action="append",
        default=[],
        metavar="FILE.json",
        help='polygon obstacle file {"vertices": [[x, y], ...]}; repeatable',
    )
    p.add_argument("--link-radius", default="0", metavar="RHO", help="capsule radius (default 0)")
    p.add_argument("--resolution", default="200", metavar="R", help="cells per joint (default 200)")
    p.add_argument("--png", metavar="OUT.png", help="write the workspace + C-space figure")
    p.add_argument("--npy", metavar="OUT.npy", help="write the boolean grid (numpy .npy)")
    p.add_argument("--start", metavar="Q1,Q2,...", help="with --goal: report reachability")
    p.add_argument("--goal", metavar="Q1,Q2,...", help="with --start: report reachability")
    p.add_argument(
        "--view",
        choices=("slice", "projection"),
        default="slice",
        help="for n > 2 joints, the PNG shows slices (default: the slice nearest the "
        "theta3.. of --start and of --goal, theta3..=0 without them) or the projection "
        "(blocked iff blocked for every theta3..; start and goal marked as projected)",
    )
    p.set_defaults(func=run_cobs)

    p = subparsers.add_parser(
        "minkowski",
        help="Minkowski sum of two polygons",
        description="Minkowski sum A (+) B of two simple polygons given as JSON files "
        '{"vertices": [[x, y], ...]}.',
    )
    p.add_argument("a", metavar="A.json")
    p.add_argument("b", metavar="B.json")
    p.add_argument("--reflect-a", action="store_true", help="use -A (C-obstacle of robot A)")
    p.add_argument("--png", metavar="OUT.png", help="draw A, B and the sum")
    p.add_argument(
        "--json",
        action="store_true",
        help='print only {"vertices": [[x, y], ...]} of the sum (outer boundary) on stdout',
    )
    p.set_defaults(func=run_minkowski)

    p = subparsers.add_parser(
        "slices",
        help="SE(2) C-obstacle slices of a polygonal robot",
        description="C-obstacles B (+) (-R_theta A) of a rotating robot in K slices "
        "theta_k = 2*pi*k/K over an (x, y) grid of cell centres.",
    )
    p.add_argument("robot", metavar="ROBOT.json", help="robot polygon, reference point = origin")
    p.add_argument("obstacles", metavar="OBST.json", nargs="+", help="obstacle polygon(s)")
    p.add_argument("--k", default="64", metavar="K", help="number of theta slices (default 64)")
    p.add_argument("--resolution", default="200", metavar="N", help="x and y cells (default 200)")
    p.add_argument("--png", metavar="OUT.png", help="draw four slices")
    p.add_argument("--npy", metavar="OUT.npy", help="write the (n_x, n_y, K) occupancy")
    p.set_defaults(func=run_slices)


def run_cobs(args: argparse.Namespace) -> int:
    """``cspace-ompl cobs``: compute, summarise and optionally save an arm C-space map."""
    import numpy as np

    from ..geometry2d import (
        CircleObstacle,
        arm_cspace_grid,
        polygon_from_json,
        torus_components,
        torus_grid_path,
    )

    lengths_text = args.lengths or _DEFAULT_LENGTHS.get(args.arm)
    if lengths_text is None:
        raise GeometryError(
            "needs link lengths", element="--arm nr", hint="add --lengths L1,L2,...,Ln"
        )
    lengths = _floats(lengths_text, "--lengths")
    expected = {"2r": 2, "3r": 3}.get(args.arm)
    if expected is not None and len(lengths) != expected:
        raise GeometryError(
            f"has {len(lengths)} values but --arm {args.arm} has {expected} links",
            element="--lengths",
            hint=f"give {expected} lengths or use --arm nr",
        )
    obstacles: list = []
    for text in args.obstacle:
        cx, cy, r = _floats(text, "--obstacle", count=3)
        obstacles.append(CircleObstacle(cx, cy, r))
    obstacles += [polygon_from_json(f) for f in args.obstacle_polygon]
    link_radius = _floats(args.link_radius, "--link-radius", count=1)[0]
    resolution = _int(args.resolution, "--resolution")
    start = goal = None
    if (args.start is None) != (args.goal is None):
        raise GeometryError(
            "needs both --start and --goal", element="--start/--goal", hint="give both or neither"
        )
    if args.start is not None:
        start = _floats(args.start, "--start", count=len(lengths))
        goal = _floats(args.goal, "--goal", count=len(lengths))
    for flag, path in (("--png", args.png), ("--npy", args.npy)):
        _check_writable(path, flag)
    if args.png and len(lengths) < 2:
        raise GeometryError(
            "needs an arm with at least 2 links", element="--png", hint="drop --png for a 1R arm"
        )

    grid = arm_cspace_grid(obstacles, resolution, lengths=lengths, link_radius=link_radius)
    n = grid.n_joints
    dims = " x ".join([str(resolution)] * n)
    print(f"arm: {n}R, lengths {','.join(f'{v:g}' for v in lengths)}, link radius {link_radius:g}")
    print(f"obstacles: {len(obstacles)}")
    print(f"grid: {dims} cells, cell i = angle 2*pi*i/{resolution}; True = in collision")
    print(f"in collision: {100.0 * grid.occupancy.mean():.2f}% of the cells")
    if grid.base_blocked:
        print(f"whole C-space blocked: {grid.message}")
        print(f"warning: {grid.message}", file=sys.stderr)
    components = torus_components(grid.free)
    print(f"free components on the torus (wrap-around, face neighbours): {components.count}")
    path = None
    if start is not None:
        ls, lg = components.label_at(start), components.label_at(goal)
        if ls == 0 or lg == 0:
            which = " and ".join(name for name, lab in (("start", ls), ("goal", lg)) if lab == 0)
            print(f"reachable: no ({which} in collision at grid resolution)")
        elif ls != lg:
            print("reachable: no (start and goal are in different free components)")
        else:
            print("reachable: yes (same free component)")
            if n == 2:
                path = torus_grid_path(grid.free, start, goal)
    if args.npy:
        _save_npy(args.npy, grid.occupancy)
        print(f"wrote {args.npy}")
    if args.png:
        from ..geometry2d.figures import figure_arm_cspace, save_figure

        configs = None if start is None else np.stack([start, goal])
        fig = figure_arm_cspace(
            grid,
            obstacles,
            configs=configs,
            path=path,
            view=args.view,
            names=None if configs is None else ("start", "goal"),
        )
        save_figure(fig, args.png)
        shown = "" if n == 2 else f" ({args.view} of the {n}-D grid in theta1, theta2)"
        print(f"wrote {args.png}{shown}")
    return 0


def run_minkowski(args: argparse.Namespace) -> int:
    """``cspace-ompl minkowski``: the sum of two polygon files."""
    import json

    from ..geometry2d import minkowski_sum, negated_polygon, polygon_from_json, signed_area

    _check_writable(args.png, "--png")
    a = polygon_from_json(args.a)
    b = polygon_from_json(args.b)
    if args.reflect_a:
        a = negated_polygon(a)
    result = minkowski_sum(a, b)
    if args.json:
        print(json.dumps({"vertices": result.exterior.tolist()}))
        if result.holes:
            print(
                f"note: the sum has {len(result.holes)} hole(s), not included in --json",
                file=sys.stderr,
            )
    else:
        name = "-A" if args.reflect_a else "A"
        print(f"{name}: {len(a)} vertices, area {signed_area(a):.6g}")
        print(f"B: {len(b)} vertices, area {signed_area(b):.6g}")
        print(
            f"{name} (+) B: {len(result.exterior)} vertices, {len(result.holes)} hole(s), "
            f"area {result.area:.6g}"
        )
        for x, y in result.exterior.tolist():
            print(f"  {x:.12g} {y:.12g}")
    if args.png:
        from ..geometry2d.figures import figure_minkowski, save_figure

        save_figure(figure_minkowski(a, b, result, reflect_a=args.reflect_a), args.png)
        if not args.json:
            print(f"wrote {args.png}")
    return 0


def run_slices(args: argparse.Namespace) -> int:
    """``cspace-ompl slices``: SE(2) C-obstacle slices of a polygon robot."""
    from ..geometry2d import cobstacle_slices, polygon_from_json

    k = _int(args.k, "--k")
    resolution = _int(args.resolution, "--resolution")
    for flag, path in (("--png", args.png), ("--npy", args.npy)):
        _check_writable(path, flag)
    robot = polygon_from_json(args.robot)
    obstacles = [polygon_from_json(f) for f in args.obstacles]
    grid = cobstacle_slices(robot, obstacles, k, resolution=resolution)
    x0, x1, y0, y1 = grid.bounds
    frac = grid.occupancy.mean(axis=(0, 1))
    print(f"slices: K = {k}, theta_k = 2*pi*k/{k}")
    print(
        f"grid: {resolution} x {resolution} cell centres over x in [{x0:.4g}, {x1:.4g}], "
        f"y in [{y0:.4g}, {y1:.4g}]"
    )
    print(f"in collision per slice: min {100 * frac.min():.2f}%, max {100 * frac.max():.2f}%")
    print(
        f"theta discretisation band: r_max*pi/K = {grid.band:.4g} "
        f"(r_max = {grid.r_max:.4g}, robot's farthest vertex from its reference point)"
    )
    if args.npy:
        _save_npy(args.npy, grid.occupancy)
        print(f"wrote {args.npy}")
    if args.png:
        from ..geometry2d.figures import figure_se2_slices, save_figure

        shown = sorted({int(i * k / 4) for i in range(4)})
        save_figure(figure_se2_slices(grid, robot, obstacles, slices=shown), args.png)
        print(f"wrote {args.png} (slices {', '.join(map(str, shown))})")
    return 0


def _floats(text: str, flag: str, *, count: int | None = None) -> list[float]:
    """Parse ``"1,2.5,-3"``; GeometryError naming ``flag`` on any problem."""
    parts = [t.strip() for t in str(text).split(",")]
    try:
        values = [float(t) for t in parts]
    except ValueError:
        values = []
    shape = f"{count} comma-separated numbers" if count else "comma-separated numbers"
    if not values or (count is not None and len(values) != count):
        raise GeometryError(
            f"{text!r} is not {shape}",
            element=flag,
            hint=f"write {flag}=" + ",".join(["NUMBER"] * (count or 2)),
        )
    if not all(math.isfinite(v) for v in values):
        raise GeometryError(
            f"{text!r} contains a non-finite number", element=flag, hint="use finite numbers"
        )
    return values


def _int(text: str, flag: str) -> int:
    try:
        return int(str(text).strip())
    except ValueError:
        raise GeometryError(
            f"{text!r} is not an integer", element=flag, hint=f"write {flag} 200"
        ) from None


def _check_writable(path: str | None, flag: str) -> None:
    """Fail before the computation if ``path`` cannot be written (or, for ``--png``,
    if matplotlib, the ``viz`` extra, is missing)."""
    if path is None:
        return
    if flag == "--png":
        from .._optional import require

        require("matplotlib", feature="--png")
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        problem = "is a directory"
    elif not parent.is_dir():
        problem = f"its directory {str(parent)!r} does not exist"
    elif not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        problem = "is not writable"
    else:
        return
    raise GeometryError(
        f"cannot write the {flag} output: {problem}",
        file=p,
        hint="choose a path in an existing, writable directory",
    )


def _save_npy(path: str, array) -> None:
    import numpy as np

    try:
        with open(path, "wb") as fh:
            np.save(fh, array)
    except OSError as exc:
        raise GeometryError(
            f"cannot write the grid ({exc.strerror or exc})",
            file=path,
            hint="choose a path in an existing, writable directory",
        ) from None
