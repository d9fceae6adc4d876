"""The project's scene format: a robot, obstacles, queries, planner settings, expectations.

See the README ("Scene files") for a complete example. Paths inside a scene
are relative to the scene file. Loading validates every key and raises a
:class:`~cspace_ompl.errors.SceneError` naming the file, the key path and what
was expected. A ``moveit:`` block instead points at a MoveIt PlanningScene and
MotionPlanRequest (see :mod:`cspace_ompl.scene._moveit_problem`).

Quaternions are ``[x, y, z, w]``. A non-unit quaternion is normalised, with a
warning; a zero quaternion is an error.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_instance, check_path, check_real, check_str
from ..errors import CspaceError, SceneError
from ._fields import Doc, join, read_yaml
from ._model import ModelCache, PlannerSettings, Query, Scene, make_checker
from ._pose_goals import is_pose_goal, parse_path_constraint, parse_pose_goal
from ._settings import (  # noqa: F401 (the keys are re-exported)
    EXPECT_KEYS,
    PLANNER_KEYS,
    VIRTUAL_JOINT_KEYS,
    expectations,
    planner_settings,
    virtual_joint_setting,
)

__all__ = ["ModelCache", "PlannerSettings", "Query", "Scene", "load_scene", "pose_matrix"]

TOP_KEYS = (
    "name",
    "description",
    "robot",
    "workspace",
    "obstacles",
    "self_collision",
    "queries",
    "planner",
    "expect",
    "moveit",
    "attached",
    "cartesian",  # straight-line moves: scene/_cartesian_queries.py
)
ROBOT_KEYS = (
    "urdf",
    "srdf",
    "package_roots",
    "base",
    "group",
    "joints",
    "fixed",
    "bounds",
    "rot_weight",
    "allow_absolute",
    "virtual_joint",
)
OBSTACLE_KEYS = (
    "name", "type", "size", "radius", "length", "file", "scale", "pose", "voxel", "threshold",
)  # fmt: skip
SELF_KEYS = ("enabled", "padding", "obstacle_padding", "allowed", "pairs")
SELF_PAIRS = ("auto", "srdf")
QUERY_KEYS = ("name", "start", "goal", "tolerance", "expect", "path_constraint")
OBSTACLE_TYPES = ("box", "sphere", "cylinder", "capsule", "cone", "mesh", "pointcloud", "octomap")


def pose_matrix(pose, path: str, file) -> np.ndarray:
    """A 4×4 pose from ``{xyz: [...], quat: [x, y, z, w]}`` or ``{xyz, rpy}``."""
    check_str(path, "path")
    if file is not None:
        check_path(file, "file")
    return _pose(Doc(file), pose, path)


def _pose(doc: Doc, pose, path: str) -> np.ndarray:
    from ..topology import matrix_from_quaternion, quaternion_from_euler

    m = np.eye(4)
    if pose is None:
        return m
    pose = doc.mapping(pose, path)
    doc.keys(pose, ("xyz", "quat", "rpy"), path)
    if "quat" in pose and "rpy" in pose:
        raise doc.fail(path, "give either quat or rpy, not both", "keep one of them")
    m[:3, 3] = doc.numbers(pose.get("xyz", [0, 0, 0]), 3, join(path, "xyz"))
    if "quat" in pose:
        q = doc.numbers(pose["quat"], 4, join(path, "quat"), "quaternion values")
        m[:3, :3] = doc.unit_rotation(q, join(path, "quat"), stacklevel=4)
    elif "rpy" in pose:
        rpy = doc.numbers(pose["rpy"], 3, join(path, "rpy"))
        m[:3, :3] = matrix_from_quaternion(quaternion_from_euler(np.array(rpy)))
    return m


def _obstacle(d, i: int, base: Path, file, path: str | None = None):
    """Obstacle ``i`` of a scene file named ``file`` (for callers without a Doc)."""
    return _read_obstacle(Doc(file), d, i, base, path)


def _read_obstacle(doc: Doc, d, i: int, base: Path, path: str | None = None):
    from ..collision import Obstacle

    path = path or f"obstacles[{i}]"
    d = doc.mapping(d, path)
    doc.keys(d, OBSTACLE_KEYS, path, required=("name", "type"))
    name = doc.text(d["name"], join(path, "name"))
    kind = doc.text(d["type"], join(path, "type"), OBSTACLE_TYPES)
    pose = _pose(doc, d.get("pose"), join(path, "pose"))
    allowed = {
        "box": ("size",),
        "sphere": ("radius",),
        "cylinder": ("radius", "length"),
        "capsule": ("radius", "length"),
        "cone": ("radius", "length"),
        "mesh": ("file", "scale"),
        "pointcloud": ("file", "radius", "voxel"),
        "octomap": ("file", "threshold"),
    }[kind]
    for key in ("size", "radius", "length", "file", "scale", "voxel", "threshold"):
        if key in d and key not in allowed:
            raise doc.fail(
                join(path, key), f"a {kind} has no '{key}'", f"a {kind} takes {', '.join(allowed)}"
            )
    if kind == "box":
        if "size" not in d:
            raise doc.fail(path, "missing key 'size'", "size: [x, y, z]")
        size = doc.numbers(d["size"], 3, join(path, "size"))
        for j, s in enumerate(size):
            if s <= 0:
                raise doc.fail(
                    join(join(path, "size"), j),
                    f"box size {size} must be positive",
                    "give three positive edge lengths",
                )
        return Obstacle(name, kind, tuple(size), pose)
    if kind in ("pointcloud", "octomap"):
        return _sensor_obstacle(doc, d, kind, name, pose, base, path)
    if kind == "mesh":
        if "file" not in d:
            raise doc.fail(
                path, "missing key 'file'", "file: meshes/thing.stl (relative to the scene)"
            )
        mesh = (base / doc.text(d["file"], join(path, "file"))).resolve()
        if not mesh.is_file():
            raise doc.fail(
                join(path, "file"),
                f"mesh file {d['file']!r} does not exist (looked for {mesh})",
                "check the mesh path",
            )
        scale = doc.numbers(d.get("scale", [1, 1, 1]), 3, join(path, "scale"))
        return Obstacle(name, kind, tuple(scale), pose, filename=str(mesh))
    need = allowed
    vals = []
    for key in need:
        if key not in d:
            raise doc.fail(path, f"missing key '{key}'", f"a {kind} needs {' and '.join(need)}")
        vals.append(doc.number(d[key], join(path, key), positive=True))
    return Obstacle(name, kind, tuple(vals), pose)


def _sensor_obstacle(doc: Doc, d, kind: str, name: str, pose, base: Path, path: str):
    """A ``pointcloud`` (``file`` .npy/.ply/.pcd, ``radius`` default 0.01 m, optional
    ``voxel``) or ``octomap`` (``file`` .bt/.ot, optional ``threshold``) obstacle; the
    file is relative to the scene file and ``pose`` is the sensor's (the map's origin)."""
    from ..collision import OctoMap, PointCloud

    if "file" not in d:
        hint = "file: scans/table.pcd" if kind == "pointcloud" else "file: maps/room.bt"
        raise doc.fail(path, "missing key 'file'", f"{hint} (relative to the scene)")
    f = (base / doc.text(d["file"], join(path, "file"))).resolve()
    if kind == "octomap":
        thr = doc.number(d.get("threshold", 0.5), join(path, "threshold"), positive=True)
        if not thr < 1:
            raise doc.fail(join(path, "threshold"), f"threshold {thr} must be below 1", "0.5")
        return OctoMap.from_file(name, f, pose, threshold=thr, file=doc.file)
    radius = doc.number(d.get("radius", 0.01), join(path, "radius"), positive=True)
    voxel = doc.number(d["voxel"], join(path, "voxel"), positive=True) if "voxel" in d else None
    return PointCloud.from_file(name, f, radius, pose, voxel=voxel, file=doc.file)


def _config(doc: Doc, value, spec, what: str, path: str, srdf, group: str | None) -> np.ndarray:
    """A start or goal: a list in column order, a {joint: value} mapping, or a group state."""
    if isinstance(value, str):
        if srdf is None or group is None:
            raise doc.fail(
                path,
                f"'{value}' names a group state, but the scene has no SRDF group",
                "add robot.srdf and robot.group",
            )
        try:
            value = srdf.state(group, value)
        except CspaceError as exc:
            raise exc.relocate(file=doc.file, element=path, kind=SceneError) from None
    if isinstance(value, Mapping):
        out = []
        names = [c.name for c in spec.components]
        for key in value:
            if key not in names:
                raise doc.fail(
                    join(path, str(key)),
                    f"joint '{key}' is not in the planning group",
                    f"the group's joints are {', '.join(names)}",
                )
        for comp in spec.components:
            if comp.name not in value:
                raise doc.fail(
                    path,
                    f"{what} gives no value for joint '{comp.name}'",
                    f"give all of {', '.join(names)}",
                )
            v = value[comp.name]
            n = comp.n_coords
            if n == 1:
                out.append(doc.number(v, join(path, comp.name)))
            else:
                out.extend(doc.numbers(v, n, join(path, comp.name)))
        return np.array(out)
    if isinstance(value, (list, tuple)):
        vals = doc.numbers(value, spec.n_coords, path, f"values (columns {list(spec.columns)})")
        return np.array(vals)
    raise doc.fail(
        path,
        f"expected a list of {spec.n_coords} numbers, a mapping or a group state name",
        "write a list in column order, {joint: value}, or a group state name",
    )


ATTACHED_KEYS = (*OBSTACLE_KEYS, "link", "touch_links")


def _attached(doc: Doc, items, base: Path) -> list:
    """``attached: [...]``: obstacles fixed to a link, posed in the link's frame."""
    from ..robot import AttachedObject, Geometry

    out = []
    for i, d in enumerate(doc.sequence(items, "attached")):
        path = f"attached[{i}]"
        d = doc.mapping(d, path)
        doc.keys(d, ATTACHED_KEYS, path, required=("name", "type", "link"))
        link = doc.text(d["link"], join(path, "link"))
        touch = tuple(
            doc.text(t, f"{path}.touch_links[{k}]")
            for k, t in enumerate(doc.sequence(d.get("touch_links", []), join(path, "touch_links")))
        )
        shape = {k: v for k, v in d.items() if k not in ("link", "touch_links")}
        o = _read_obstacle(doc, shape, i, base, path)
        mesh = (o.vertices, o.faces) if o.vertices is not None else None
        geom = Geometry(o.kind, o.size, o.pose, filename=o.filename, mesh=mesh)
        out.append(AttachedObject(o.name, link, [geom], touch))
    return out


def load_scene(
    path: str | os.PathLike[str],
    cache: ModelCache | None = None,
    resolution: float | None = None,
    self_collision: str | None = None,
) -> Scene:
    """Load a scene file (project format, or one with a ``moveit:`` block).

    Parameters
    ----------
    path : path
    cache : ModelCache, optional
        Share robot models between scenes.
    resolution : float, optional
        Edge-check resolution in metres, overriding the scene's ``planner.resolution``.
    self_collision : {"auto", "on", "off"}, optional
        Override the scene's self-collision setting (``auto``: also the sampled
        Always/Default pairs; ``on``: the SRDF's and adjacent pairs only).

    Raises
    ------
    SceneError, ModelError
        Anything wrong with the file, its robot or its obstacles.
    """
    check_path(path, "path")
    if cache is not None:
        check_instance(cache, ModelCache, "cache")
    if resolution is not None:
        check_real(resolution, "resolution")
    if self_collision is not None:
        check_str(self_collision, "self_collision", choices=("auto", "on", "off"))
    doc = Doc(path)
    cache = cache if cache is not None else ModelCache()
    base = Path(path).resolve().parent
    from ._obstacle_stream import ObstacleSink, read_obstacles  # compact, streamed

    sink = ObstacleSink(lambda o, i: _read_obstacle(doc, o, i, base), doc.file)
    data = read_yaml(path, sinks={"obstacles": sink})
    if data is None:
        raise SceneError(
            "the scene file is empty",
            file=doc.file,
            hint="a scene needs robot: and queries: (or moveit:)",
        )
    data = doc.mapping(data, "")
    doc.keys(data, TOP_KEYS, "")
    if "moveit" in data:
        from ._moveit_problem import load_moveit_block

        if "cartesian" in data:
            raise doc.fail(
                "cartesian",
                "cartesian queries cannot be combined with 'moveit'",
                "run a MoveIt GetCartesianPath request with `cspace-ompl cartesian "
                "SCENE.yaml:REQUEST.yaml`",
            )
        for key in ("robot", "obstacles", "queries"):
            if key in data:
                raise doc.fail(
                    key,
                    f"'{key}' cannot be combined with 'moveit'",
                    "remove it: the MoveIt files define it",
                )
        return load_moveit_block(data, doc.file, base, cache, resolution, self_collision)
    doc.keys(data, TOP_KEYS, "", required=("robot",))
    if "queries" not in data and "cartesian" not in data:
        raise doc.fail("", "missing key 'queries'", "add 'queries:' (or 'cartesian:')")
    robot = doc.mapping(data["robot"], "robot")
    doc.keys(robot, ROBOT_KEYS, "robot", required=("urdf",))
    urdf = base / doc.text(robot["urdf"], "robot.urdf")
    kw = _model_options(doc, data, robot, base)
    srdf = cache.srdf(base / doc.text(robot["srdf"], "robot.srdf")) if "srdf" in robot else None
    if "virtual_joint" in robot:
        vj = virtual_joint_setting(doc, robot["virtual_joint"], srdf)
        if vj is not None:
            kw["virtual_joint"] = vj
    base_model = model = cache.model(urdf, **kw)
    if "attached" in data:
        from ..robot import derived_model

        model = derived_model(model, _attached(doc, data["attached"], base))
    group_name, joints = _group(doc, robot, srdf, model)
    fixed = doc.mapping(robot.get("fixed", {}), "robot.fixed")
    obstacles = read_obstacles(data, "obstacles", doc.file, sink.build, sink=sink)
    sc = _self_collision(doc, data.get("self_collision", {}), srdf, self_collision)
    planner = planner_settings(doc, data.get("planner"))
    allowed = sc["allowed"]
    if sc["enabled"] and sc["pairs"] == "auto":
        from ..collision import auto_disabled_pairs

        auto = auto_disabled_pairs(base_model, padding=sc["padding"])
        allowed = [*allowed, *((a, b) for a, b, _ in auto)]
    checker = make_checker(
        model,
        obstacles,
        doc.file,
        joints=joints,
        fixed=fixed,
        srdf=srdf,
        acm=allowed,
        self_collision=sc["enabled"],
        padding=sc["padding"],
        obstacle_padding=sc["obstacle_padding"],
        resolution=resolution or planner.resolution,
    )
    queries = []
    if "queries" in data:
        queries = _queries(doc, data["queries"], checker.spec, model, srdf, group_name)
    cartesian = []
    if "cartesian" in data:
        from ._cartesian_queries import parse_cartesian_queries

        def start_of(v, p):
            return _config(doc, v, checker.spec, "start", p, srdf, group_name)

        cartesian = parse_cartesian_queries(doc, data["cartesian"], model, start_of)
    scene = Scene(
        doc.file,
        str(data.get("name", Path(doc.file).stem)),
        model,
        checker,
        queries,
        planner,
        expectations(doc, data.get("expect", {}), "expect"),
        srdf,
        cartesian=cartesian,
    )
    for q in [*queries, *cartesian]:
        q.scene = scene
    return scene


def _model_options(doc: Doc, data: dict, robot: dict, base: Path) -> dict[str, Any]:
    """The RobotModel options of ``robot:`` (and the top-level ``workspace``)."""
    roots = [
        base / doc.text(r, f"robot.package_roots[{i}]")
        for i, r in enumerate(doc.sequence(robot.get("package_roots", []), "robot.package_roots"))
    ]
    kw: dict[str, Any] = {"package_roots": roots}
    if "base" in robot:
        kw["base"] = doc.text(robot["base"], "robot.base", ("se2", "se3"))
    if "workspace" in data:
        ws = doc.sequence(data["workspace"], "workspace")
        form = "write [[xmin, ymin, zmin], [xmax, ymax, zmax]]"
        if len(ws) != 2:
            raise doc.fail(
                "workspace", "workspace needs [[xmin, ymin, zmin], [xmax, ymax, zmax]]", form
            )
        lo = doc.numbers(ws[0], 3, "workspace[0]")
        hi = doc.numbers(ws[1], 3, "workspace[1]")
        if any(a > b for a, b in zip(lo, hi)):
            raise doc.fail("workspace", f"workspace minimum {lo} exceeds maximum {hi}", form)
        kw["workspace"] = [lo, hi]
    if "bounds" in robot:
        b = doc.mapping(robot["bounds"], "robot.bounds")
        kw["bounds"] = {
            k: [
                doc.numbers(p, 2, f"robot.bounds.{k}[{i}]")
                for i, p in enumerate(doc.sequence(v, f"robot.bounds.{k}"))
            ]
            for k, v in b.items()
        }
    if "rot_weight" in robot:
        kw["rot_weight"] = doc.number(robot["rot_weight"], "robot.rot_weight", nonnegative=True)
    if "allow_absolute" in robot:
        kw["allow_absolute"] = doc.boolean(robot["allow_absolute"], "robot.allow_absolute")
    return kw


def _group(doc: Doc, robot: dict, srdf, model) -> tuple[str | None, list[str] | None]:
    """``(group name, joints)`` from ``robot.group`` (via the SRDF) or ``robot.joints``."""
    if "group" in robot and "joints" in robot:
        raise doc.fail("robot", "give either robot.group or robot.joints", "keep one of them")
    if "group" in robot:
        group_name = doc.text(robot["group"], "robot.group")
        if srdf is None:
            raise doc.fail(
                "robot.group",
                "robot.group needs robot.srdf",
                "add srdf: path/to/robot.srdf, or list robot.joints",
            )
        try:
            return group_name, srdf.group_joints(group_name, model)
        except CspaceError as exc:
            raise exc.relocate(file=doc.file, element="robot.group", kind=SceneError) from None
    if "joints" in robot:
        joints = [
            doc.text(j, f"robot.joints[{i}]")
            for i, j in enumerate(doc.sequence(robot["joints"], "robot.joints"))
        ]
        return None, joints
    return None, None


def _self_collision(doc: Doc, sc, srdf, override: str | None) -> dict:
    """The ``self_collision`` block: enabled, pairs, padding, obstacle_padding, allowed."""
    if sc == "auto":
        sc = {"enabled": True, "pairs": "auto"}
    sc = doc.mapping(sc, "self_collision")
    doc.keys(sc, SELF_KEYS, "self_collision")
    default_pairs = "srdf" if srdf is not None else "auto"
    pairs = doc.text(sc.get("pairs", default_pairs), "self_collision.pairs", SELF_PAIRS)
    if override is not None:  # the command line's --self-collision
        sc = {**sc, "enabled": override != "off"}
        pairs = "auto" if override == "auto" else "srdf"
    allowed = [
        tuple(doc.sequence(p, f"self_collision.allowed[{i}]"))
        for i, p in enumerate(doc.sequence(sc.get("allowed", []), "self_collision.allowed"))
    ]
    for i, p in enumerate(allowed):
        if len(p) != 2 or not all(isinstance(x, str) for x in p):
            raise doc.fail(
                f"self_collision.allowed[{i}]",
                "an allowed pair is two names",
                "write [link_a, link_b]",
            )
    return {
        "enabled": doc.boolean(sc.get("enabled", True), "self_collision.enabled"),
        "pairs": pairs,
        "padding": doc.number(sc.get("padding", 0.0), "self_collision.padding", nonnegative=True),
        "obstacle_padding": doc.number(
            sc.get("obstacle_padding", 0.0), "self_collision.obstacle_padding", nonnegative=True
        ),
        "allowed": allowed,
    }


def _queries(doc: Doc, items, spec, model, srdf, group_name) -> list[Query]:
    """The ``queries`` list: start, goal (a configuration or a pose goal), tolerance..."""
    from .._ranges import check_count

    queries = []
    for i, qd in enumerate(check_count(doc.sequence(items, "queries"), doc.file)):
        path = f"queries[{i}]"
        qd = doc.mapping(qd, path)
        doc.keys(qd, QUERY_KEYS, path, required=("start", "goal"))

        def cfg(v, p, what="goal"):
            return _config(doc, v, spec, what, p, srdf, group_name)

        start = cfg(qd["start"], join(path, "start"), "start")
        if is_pose_goal(qd["goal"]):  # a pose or alternatives: scene/_pose_goals.py
            goal = parse_pose_goal(qd["goal"], model, join(path, "goal"), doc.file, cfg)
        else:
            goal = cfg(qd["goal"], join(path, "goal"))
        tol = None
        if "tolerance" in qd:
            tol = doc.number(qd["tolerance"], join(path, "tolerance"), nonnegative=True)
        expect = expectations(doc, qd.get("expect", {}), join(path, "expect"))
        name = doc.text(qd.get("name", f"q{i}"), join(path, "name"))
        query = Query(name, start, goal, tol, expect)
        if "path_constraint" in qd:  # scene/_pose_goals.py
            pc, pc_path = qd["path_constraint"], join(path, "path_constraint")
            query.path_constraint = parse_path_constraint(pc, model, pc_path, doc.file)
        queries.append(query)
    if not queries:
        raise doc.fail("queries", "the scene has no queries", "add at least one {start, goal}")
    names = [q.name for q in queries]
    if len(set(names)) != len(names):
        raise doc.fail("queries", "query names must be unique", "rename the duplicates")
    return queries
