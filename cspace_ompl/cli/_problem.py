"""Problem arguments and loading shared by ``plan``, ``validate``, ``retime`` and ``view``."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import CliError

__all__ = ["_add_problem_args", "load_problem", "load_problem_from_options"]


def _add_problem_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--urdf", help="URDF for MoveIt pairs SCENE.yaml:REQUEST.yaml")
    p.add_argument("--srdf", help="SRDF for MoveIt pairs")
    p.add_argument(
        "--package-root",
        action="append",
        default=[],
        metavar="DIR",
        help="package root for MoveIt pairs; repeatable",
    )
    p.add_argument(
        "--resolution",
        type=float,
        metavar="R",
        help="largest robot-point motion (m) between checked states (default 0.01)",
    )
    p.add_argument(
        "--self-collision",
        choices=("auto", "on", "off"),
        default=None,
        help="auto: also disable the sampled Always/Default pairs (MoveIt setup assistant "
        "style, cached); on: SRDF and adjacent pairs only; off: no self-collision "
        "(default: the scene's setting)",
    )
    p.add_argument(
        "--scene-diff",
        action="append",
        default=[],
        metavar="DIFF.yaml",
        help="a MoveIt PlanningScene diff (is_diff: true) applied to every problem before "
        "it is planned or checked; repeatable, applied in order",
    )
    p.add_argument(
        "--pointcloud",
        action="append",
        default=[],
        metavar="FILE",
        help="a point cloud (.npy, .ply, .pcd; x y z in metres, in the frame the problem's "
        "obstacles are posed in: a MoveIt scene's planning frame) added to every problem as "
        "an obstacle; repeatable",
    )
    p.add_argument(
        "--pointcloud-radius",
        type=float,
        default=0.01,
        metavar="R",
        help="radius (m) of the sphere around every point of the --pointcloud clouds "
        "(default 0.01)",
    )


def moveit_pair(problem: str, args) -> tuple[str, str] | None:
    """``(scene file, request file)`` of a ``SCENE.yaml:REQUEST.yaml`` MoveIt pair, or
    None for a scene file; a pair needs ``--urdf``."""
    if ":" not in problem or Path(problem).exists():
        return None
    scene_file, _, request_file = problem.partition(":")
    if not args.urdf:
        raise CliError(
            "a MoveIt pair needs --urdf (and usually --srdf)",
            element=problem,
            hint="add --urdf robot.urdf --srdf robot.srdf --package-root DIR",
        )
    return scene_file, request_file


def moveit_options(args, cache) -> dict:
    """The keyword arguments of the MoveIt pair loaders, from the command's flags."""
    self_collision: str = getattr(args, "self_collision", None) or "on"
    return dict(
        urdf=args.urdf,
        srdf=args.srdf,
        package_roots=args.package_root,
        cache=cache,
        resolution=args.resolution,
        self_collision={"auto": "auto", "on": True, "off": False}.get(self_collision, True),
    )


def load_problem(problem: str, args, cache):
    """A Scene from a scene file or a ``SCENE.yaml:REQUEST.yaml`` MoveIt pair."""
    from ..scene import load_scene

    pair = moveit_pair(problem, args)
    if pair is not None:
        from ..scene import load_moveit_problem

        scene = load_moveit_problem(*pair, **moveit_options(args, cache))
    else:
        scene = load_scene(
            problem,
            cache=cache,
            resolution=args.resolution,
            self_collision=getattr(args, "self_collision", None),
        )
    if getattr(args, "motion", "discrete") == "exact":
        scene.checker.motion = "exact"
    for diff in getattr(args, "scene_diff", None) or ():
        from ..scene import apply_planning_scene

        apply_planning_scene(scene, diff)
    for cloud in _clouds(args):
        if cloud.name in scene.checker.world:
            raise CliError(
                f"the scene already has an obstacle named '{cloud.name}'",
                element="--pointcloud",
                hint="rename the cloud file or the obstacle",
            )
        scene.checker.world.add(cloud)
    return scene


def load_problem_from_options(problem: str, options: dict, cache):
    """:func:`load_problem` with the flags as a plain dict, in a worker process of
    ``plan --workers`` (sent by reference; ``options["limits"]`` are the ``--limit``
    values of the command)."""
    from types import SimpleNamespace

    from .._limits import set_limit

    for name, value in options.get("limits", {}).items():
        set_limit(name, value)
    args = SimpleNamespace(**{k: v for k, v in options.items() if k != "limits"})
    return load_problem(problem, args, cache)


def _clouds(args) -> list:
    """The ``--pointcloud`` clouds, read once per invocation (shared by its problems)."""
    files = getattr(args, "pointcloud", None) or ()
    if not files:
        return []
    cached = getattr(args, "_pointclouds", None)
    if cached is None:
        import math

        from ..collision import PointCloud

        r = args.pointcloud_radius
        if not (isinstance(r, float) and math.isfinite(r) and r > 0):
            raise CliError(
                f"--pointcloud-radius {r} must be a positive number of metres",
                element="--pointcloud-radius",
                hint="e.g. --pointcloud-radius 0.01",
            )
        cached, seen = [], set()
        for i, f in enumerate(files):
            name = f"pointcloud:{Path(f).name}"
            if name in seen:
                name = f"{name}#{i}"
            seen.add(name)
            cached.append(PointCloud.from_file(name, f, r))
        args._pointclouds = cached
    return cached
