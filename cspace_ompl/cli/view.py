"""The ``view`` and ``explore`` subcommands of ``cspace-ompl``.

Both serve a page on ``http://127.0.0.1:N`` (a free port unless ``--port``)
and print the URL on stdout, then serve until Ctrl-C; with ``--screenshot
OUT.png`` they render the page in headless Chromium instead, write the PNG
and exit 0. A missing Chromium is a one-line error and exit 2.

Arguments are checked before any server starts or any render: the
screenshot path, a scene that does not fit the explorer (a pose goal without
``--goal``, a robot that is not an SE(2) body for ``explore se2``).
"""

from __future__ import annotations

import argparse
import sys

from ..errors import CliError

__all__ = ["add_view_commands", "parse_obstacle", "run_explore", "run_view"]

_DEFAULT_LENGTHS = {"2r": (1.0, 1.0), "3r": (1.0, 0.8, 0.6)}
_DEFAULT_OBSTACLES = {
    "2r": ((1.2, 0.6, 0.3), (-0.9, -1.0, 0.25)),
    "3r": ((1.3, 0.5, 0.3), (-0.6, 1.2, 0.25)),
}
_DEFAULT_QUERY = {"2r": ((2.6, 0.6), (-2.6, -0.6)), "3r": ((2.6, 0.6, 0.3), (-2.6, -0.6, -0.3))}


def _add_server_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=0, help="port (default: a free one)")
    p.add_argument(
        "--screenshot",
        metavar="OUT.png",
        help="render the page in headless Chromium at 1280x800, write the PNG and exit",
    )


def add_view_commands(sub) -> None:
    from ._problem import _add_problem_args

    p = sub.add_parser("view", help="show a robot, its scene and a path in the browser (viser)")
    p.add_argument("problem", metavar="PROBLEM", help="a scene .yaml or SCENE.yaml:REQUEST.yaml")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--path", metavar="PATH.json", help="a plan --json row or a list of waypoints")
    g.add_argument("--plan", action="store_true", help="plan the first query and show the path")
    p.add_argument("--query", help="which query (default: the first)")
    p.add_argument(
        "--metric",
        choices=("wrapped", "naive"),
        help="how waypoints are joined (default: the row's, else wrapped)",
    )
    _add_server_args(p)
    _add_problem_args(p)
    p.set_defaults(func=run_view)

    e = sub.add_parser("explore", help="interactive C-space explorer of planar robots")
    e.add_argument(
        "robot",
        choices=("2r", "3r", "se2", "minkowski"),
        help="the 2R or 3R arm, the SE(2) body, or the Minkowski-sum page",
    )
    e.add_argument(
        "--obstacle",
        action="append",
        default=[],
        metavar="CX,CY,R",
        help="a disc obstacle in metres in the base frame; repeatable",
    )
    e.add_argument("--lengths", metavar="L1,L2[,L3]", help="link lengths of the arm")
    e.add_argument("--link-radius", type=float, default=0.05, help="link radius (m)")
    e.add_argument("--urdf", help="a planar arm URDF (link lengths and radius from it)")
    e.add_argument("--scene", help="a scene file of a planar arm or the SE(2) body")
    e.add_argument("--start", metavar="Q1,Q2[,Q3]", help="query start (radians)")
    e.add_argument("--goal", metavar="Q1,Q2[,Q3]", help="query goal (radians)")
    e.add_argument("--resolution", type=int, help="cells per joint (default 128; 48 for 3r)")
    _add_server_args(e)
    e.set_defaults(func=run_explore)


def parse_obstacle(text: str) -> tuple[float, float, float]:
    """``CX,CY,R`` -> three floats, or a :class:`CliError` naming the flag."""
    vals = _floats(text, "--obstacle", 3)
    if not vals[2] > 0:
        raise CliError(
            f"--obstacle {text}: the radius must be > 0", hint="e.g. --obstacle=1,0.5,0.3"
        )
    return vals[0], vals[1], vals[2]


def _floats(text: str, flag: str, count: int | None = None) -> tuple[float, ...]:
    import math

    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise CliError(f"{flag} {text}: not a comma-separated list of numbers") from None
    if count is not None and len(vals) != count:
        raise CliError(f"{flag} {text}: expected {count} numbers, got {len(vals)}")
    if not all(math.isfinite(v) for v in vals):
        raise CliError(f"{flag} {text}: values must be finite")
    return vals


def _serve(page, args, what: str) -> int:
    """Print the URL, then screenshot and exit, or serve until Ctrl-C."""
    if args.screenshot:
        from ..webview import screenshot

        try:
            out = screenshot(page.view.local_url, args.screenshot)
        finally:
            page.stop()
        print(f"wrote {out}")
        return 0
    print(page.url, flush=True)
    print(f"cspace-ompl: serving the {what} at {page.url} (Ctrl-C to stop)", file=sys.stderr)
    from ..webview._server import serve_until_interrupt

    serve_until_interrupt(page)
    return 0


def run_view(args) -> int:
    import numpy as np

    from ..scene import ModelCache
    from ..webview._server import import_viser
    from ._problem import load_problem

    import_viser()
    if args.screenshot:
        from ..webview._screenshot import check_png_target

        check_png_target(args.screenshot)
    scene = load_problem(args.problem, args, ModelCache())
    query = scene.query(args.query if args.query else 0) if scene.queries else None
    metric = args.metric or "wrapped"
    path = note = None
    if args.path:
        from ..scene import path_from_json

        path = path_from_json(args.path, scene.spec.columns, args.query)
    elif args.plan:
        if query is None:
            raise CliError(f"{args.problem}: --plan needs a query in the problem")
        res = scene.plan(query.name)
        metric = args.metric or res.metric
        if res.solved:
            path = res.path
        else:
            goal = _joint_goal(query)
            shown = "its start and goal" if goal is not None else "its start (no goal state)"
            note = f"query '{query.name}' was not solved ({res.status}); showing {shown}"
            print(f"cspace-ompl: {note}", file=sys.stderr)
            if goal is not None:
                path = np.stack([query.start, goal])
    from ..webview import PathViewer

    start = query.start if query is not None and path is None else None
    page = PathViewer(
        scene.checker, path, start=start, metric=metric, host=args.host, port=args.port, note=note
    )
    return _serve(page, args, "viewer")


def _joint_goal(query):
    """The query's goal as a configuration, or None for a pose goal or alternatives."""
    import numpy as np

    return query.goal if isinstance(query.goal, np.ndarray) else None


def run_explore(args) -> int:
    from ..webview._server import import_viser

    import_viser()
    if args.screenshot:
        from ..webview._screenshot import check_png_target

        check_png_target(args.screenshot)
    obstacles = [parse_obstacle(t) for t in args.obstacle]
    if args.robot in ("2r", "3r"):
        page = _arm_explorer(args, obstacles)
    elif args.robot == "se2":
        page = se2_explorer_from_args(args, obstacles)
    else:
        from ..webview import MinkowskiPage

        page = MinkowskiPage(host=args.host, port=args.port)
    return _serve(page, args, f"{args.robot} explorer")


def planar_obstacles(world) -> list:
    """A scene's obstacles as movable planar obstacles (their footprints in z = 0).

    Cylinders, capsules, cones and spheres become discs of their radius, boxes
    their rectangle (x and y edges, rotated by the pose). Meshes are refused
    with a :class:`CliError`.
    """
    import numpy as np

    from ..webview import MovableObstacle

    out = []
    for ob in world.obstacles:
        x, y = float(ob.pose[0, 3]), float(ob.pose[1, 3])
        if ob.kind in ("cylinder", "capsule", "cone", "sphere"):
            out.append(MovableObstacle(x, y, float(ob.size[0])))
        elif ob.kind == "box":
            hx, hy = ob.size[0] / 2, ob.size[1] / 2
            corners = np.array([[-hx, -hy, 0], [hx, -hy, 0], [hx, hy, 0], [-hx, hy, 0]])
            out.append(MovableObstacle(x, y, polygon=(corners @ ob.pose[:3, :3].T)[:, :2]))
        else:
            raise CliError(
                f"obstacle '{ob.name}' is a {ob.kind}: the explorer draws discs and boxes",
                hint="use cylinders, spheres or boxes in planar scenes",
            )
    return out


def _arm_explorer(args, obstacles):
    import numpy as np

    from ..webview import ArmExplorer, MovableObstacle

    n = 2 if args.robot == "2r" else 3
    lengths = _DEFAULT_LENGTHS[args.robot]
    radius = args.link_radius
    start, goal = _DEFAULT_QUERY[args.robot]
    obs = [MovableObstacle(*o) for o in obstacles]
    model = None
    if args.scene:
        from ..scene import load_scene

        scene = load_scene(args.scene)
        model = scene.model
        obs = planar_obstacles(scene.checker.world) + obs
        if scene.queries:
            query = scene.queries[0]
            start, goal = query.start, _joint_goal(query)
            if goal is None and not args.goal:
                raise CliError(
                    f"{args.scene}: query '{query.name}' has a pose goal (or alternatives); "
                    "the explorer plans between joint configurations",
                    hint=f"give --goal {','.join(['Q'] * n)} (radians), or a joint goal in the "
                    "scene",
                )
    elif args.urdf:
        from ..robot import load_robot

        model = load_robot(args.urdf)
    if model is not None:
        from ..geometry2d import link_lengths_from_urdf, link_radius_from_urdf

        lengths = tuple(link_lengths_from_urdf(model))
        radius = float(link_radius_from_urdf(model))
        if len(lengths) != n:
            raise CliError(
                f"{model.file}: the arm has {len(lengths)} joints, not {n}",
                hint=f"use explore {len(lengths)}r",
            )
    if args.lengths:
        lengths = _floats(args.lengths, "--lengths", n)
    if not obs:
        obs = [MovableObstacle(*o) for o in _DEFAULT_OBSTACLES[args.robot]]
    if args.start:
        start = _floats(args.start, "--start", n)
    if args.goal:
        goal = _floats(args.goal, "--goal", n)
    if args.resolution is not None and not 8 <= args.resolution <= 512:
        raise CliError(f"--resolution {args.resolution}: use 8..512")
    return ArmExplorer(
        lengths,
        obs,
        link_radius=radius,
        resolution=args.resolution,
        start=np.asarray(start, dtype=float),
        goal=np.asarray(goal, dtype=float),
        host=args.host,
        port=args.port,
    )


def se2_explorer_from_args(args, discs):
    """The SE(2) explorer of ``cspace-ompl explore se2`` (a scene, discs, or the gap)."""
    import numpy as np

    from ..webview import SE2Explorer
    from ..webview._se2_page import LBODY, disc_polygon

    obstacles = [disc_polygon(*d) for d in discs]
    robot, pose, bounds = LBODY, (-1.5, -0.5, 0.0), (-2.5, 2.5, -2.0, 2.0)
    if args.scene:
        from ..scene import load_scene

        scene = load_scene(args.scene)
        symbols = [c.symbol for c in scene.spec.components]
        if symbols != ["SE(2)"]:
            raise CliError(
                f"{args.scene}: the robot is not an SE(2) body (its C-space is "
                f"{' × '.join(symbols)}: {', '.join(scene.spec.columns)})",
                hint="explore se2 takes a scene whose robot is one body on a planar joint; "
                "for a planar arm use explore 2r or 3r --scene",
            )
        for ob in planar_obstacles(scene.checker.world):
            obstacles.append(disc_polygon(ob.cx, ob.cy, ob.r) if ob.polygon is None else ob.shape())
        if scene.queries:
            pose = tuple(float(v) for v in scene.queries[0].start)
    elif not obstacles:
        obstacles = [
            np.array([[-0.1, 0.35], [0.1, 0.35], [0.1, 2.0], [-0.1, 2.0]]),
            np.array([[-0.1, -2.0], [0.1, -2.0], [0.1, -0.35], [-0.1, -0.35]]),
        ]
    return SE2Explorer(robot, obstacles, bounds=bounds, pose=pose, host=args.host, port=args.port)
