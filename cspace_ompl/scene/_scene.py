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
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import CspaceError, ModelError, SceneError
from ._fields import (
    as_bool,
    as_list,
    as_mapping,
    as_number,
    as_str,
    as_vector,
    check_keys,
    join,
    read_yaml,
)
from ._pose_goals import is_pose_goal, parse_path_constraint, parse_pose_goal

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
OBSTACLE_KEYS = ("name", "type", "size", "radius", "length", "file", "scale", "pose")
SELF_KEYS = ("enabled", "padding", "obstacle_padding", "allowed", "pairs")
SELF_PAIRS = ("auto", "srdf")
VIRTUAL_JOINT_KEYS = ("name", "type", "parent_frame", "child_link")
QUERY_KEYS = ("name", "start", "goal", "tolerance", "expect", "path_constraint")
PLANNER_KEYS = (
    "name", "time", "seed", "simplify", "metric", "resolution", "params", "trajectory"
)  # fmt: skip
EXPECT_KEYS = ("solvable", "max_length", "error")
OBSTACLE_TYPES = ("box", "sphere", "cylinder", "capsule", "cone", "mesh")


@dataclass
class PlannerSettings:
    """Planner settings of a scene (command-line flags override them)."""

    name: str = "RRTConnect"
    time: float = 1.0
    seed: int | None = 1
    simplify: bool = True
    metric: str = "wrapped"
    resolution: float | None = None  # metres of robot-point motion; None: checker default
    params: dict = field(default_factory=dict)
    trajectory: Any = None  # Limits from planner.trajectory (see planning._limits)
    scaling: tuple[float, float] | None = None  # MoveIt velocity/acceleration scaling


@dataclass
class Query:
    """One planning query of a scene."""

    name: str
    start: np.ndarray
    goal: Any  # a configuration (ndarray), or a PoseGoal/AnyGoal (scene/_pose_goals.py)
    tolerance: float | None = None
    expect: dict = field(default_factory=dict)
    scene: Scene | None = field(default=None, repr=False)
    path_constraint: Any = None  # a PathConstraint (scene/_pose_goals.py)


@dataclass
class Scene:
    """A loaded problem: robot checker, queries, planner settings and expectations.

    Attributes
    ----------
    file, name : str
    model : RobotModel
    checker : RobotChecker
        The validity and motion checks; ``checker.spec`` is the planning space.
    queries : list of Query
    planner : PlannerSettings
    expect : dict
        Scene-level expectations (``solvable``, ``max_length``, ``error``),
        overridden per query.
    """

    file: str
    name: str
    model: Any
    checker: Any
    queries: list[Query]
    planner: PlannerSettings
    expect: dict = field(default_factory=dict)
    srdf: Any = None

    @property
    def spec(self):
        return self.checker.spec

    def query(self, which: int | str = 0) -> Query:
        """A query by index or name."""
        if isinstance(which, str):
            for q in self.queries:
                if q.name == which:
                    return q
            raise SceneError(
                f"no query named '{which}'",
                file=self.file,
                hint=f"queries: {', '.join(q.name for q in self.queries)}",
            )
        return self.queries[which]

    def plan(self, query: int | str = 0, **overrides):
        """Plan one query with the scene's settings; keyword arguments override them."""
        from ..planning import plan

        q = self.query(query)
        s = self.planner
        kw = dict(
            planner=s.name,
            time=s.time,
            seed=s.seed,
            simplify=s.simplify,
            metric=s.metric,
            params=s.params or None,
            goal_tolerance=q.tolerance,
        )
        if q.path_constraint is not None:
            kw["path_constraints"] = q.path_constraint
        kw.update(overrides)
        return plan(self.checker, q.start, q.goal, **kw)


def pose_matrix(pose, path: str, file) -> np.ndarray:
    """A 4×4 pose from ``{xyz: [...], quat: [x, y, z, w]}`` or ``{xyz, rpy}``."""
    from ..topology import matrix_from_quaternion, quaternion_from_euler

    m = np.eye(4)
    if pose is None:
        return m
    pose = as_mapping(pose, path, file)
    check_keys(pose, ("xyz", "quat", "rpy"), path, file)
    if "quat" in pose and "rpy" in pose:
        raise SceneError(
            "give either quat or rpy, not both", file=file, element=path, hint="keep one of them"
        )
    m[:3, 3] = as_vector(pose.get("xyz", [0, 0, 0]), 3, join(path, "xyz"), file)
    if "quat" in pose:
        q = np.array(as_vector(pose["quat"], 4, join(path, "quat"), file, "quaternion values"))
        norm = float(np.linalg.norm(q))
        if norm < 1e-12:
            raise SceneError(
                "zero quaternion",
                file=file,
                element=join(path, "quat"),
                hint="give a unit quaternion [x, y, z, w], e.g. [0, 0, 0, 1]",
            )
        if abs(norm - 1.0) > 1e-6:
            warnings.warn(
                f"{file}: {join(path, 'quat')}: quaternion has norm {norm:.6g}; normalised",
                stacklevel=3,
            )
        m[:3, :3] = matrix_from_quaternion(q / norm)
    elif "rpy" in pose:
        rpy = as_vector(pose["rpy"], 3, join(path, "rpy"), file)
        m[:3, :3] = matrix_from_quaternion(quaternion_from_euler(np.array(rpy)))
    return m


def _obstacle(d, i: int, base: Path, file, path: str | None = None):
    from ..collision import Obstacle

    path = path or f"obstacles[{i}]"
    d = as_mapping(d, path, file)
    check_keys(d, OBSTACLE_KEYS, path, file, required=("name", "type"))
    name = as_str(d["name"], join(path, "name"), file)
    kind = as_str(d["type"], join(path, "type"), file, OBSTACLE_TYPES)
    pose = pose_matrix(d.get("pose"), join(path, "pose"), file)
    allowed = {
        "box": ("size",),
        "sphere": ("radius",),
        "cylinder": ("radius", "length"),
        "capsule": ("radius", "length"),
        "cone": ("radius", "length"),
        "mesh": ("file", "scale"),
    }[kind]
    for key in ("size", "radius", "length", "file", "scale"):
        if key in d and key not in allowed:
            raise SceneError(
                f"a {kind} has no '{key}'",
                file=file,
                element=join(path, key),
                hint=f"a {kind} takes {', '.join(allowed)}",
            )
    if kind == "box":
        if "size" not in d:
            raise SceneError("missing key 'size'", file=file, element=path, hint="size: [x, y, z]")
        size = as_vector(d["size"], 3, join(path, "size"), file)
        for j, s in enumerate(size):
            if s <= 0:
                raise SceneError(
                    f"box size {size} must be positive",
                    file=file,
                    element=join(join(path, "size"), j),
                    hint="give three positive edge lengths",
                )
        return Obstacle(name, kind, tuple(size), pose)
    if kind == "mesh":
        if "file" not in d:
            raise SceneError(
                "missing key 'file'",
                file=file,
                element=path,
                hint="file: meshes/thing.stl (relative to the scene)",
            )
        mesh = (base / as_str(d["file"], join(path, "file"), file)).resolve()
        if not mesh.is_file():
            raise SceneError(
                f"mesh file {d['file']!r} does not exist (looked for {mesh})",
                file=file,
                element=join(path, "file"),
                hint="check the mesh path",
            )
        scale = as_vector(d.get("scale", [1, 1, 1]), 3, join(path, "scale"), file)
        return Obstacle(name, kind, tuple(scale), pose, filename=str(mesh))
    need = allowed
    vals = []
    for key in need:
        if key not in d:
            raise SceneError(
                f"missing key '{key}'",
                file=file,
                element=path,
                hint=f"a {kind} needs {' and '.join(need)}",
            )
        vals.append(as_number(d[key], join(path, key), file, positive=True))
    return Obstacle(name, kind, tuple(vals), pose)


def _config(value, spec, what: str, path: str, file, srdf, group: str | None) -> np.ndarray:
    """A start or goal: a list in column order, a {joint: value} mapping, or a group state."""
    if isinstance(value, str):
        if srdf is None or group is None:
            raise SceneError(
                f"'{value}' names a group state, but the scene has no SRDF group",
                file=file,
                element=path,
                hint="add robot.srdf and robot.group",
            )
        try:
            value = srdf.state(group, value)
        except CspaceError as exc:
            raise SceneError(exc.message, file=file, element=path, hint=exc.hint) from None
    if isinstance(value, Mapping):
        out = []
        names = [c.name for c in spec.components]
        for key in value:
            if key not in names:
                raise SceneError(
                    f"joint '{key}' is not in the planning group",
                    file=file,
                    element=join(path, str(key)),
                    hint=f"the group's joints are {', '.join(names)}",
                )
        for comp in spec.components:
            if comp.name not in value:
                raise SceneError(
                    f"{what} gives no value for joint '{comp.name}'",
                    file=file,
                    element=path,
                    hint=f"give all of {', '.join(names)}",
                )
            v = value[comp.name]
            n = comp.n_coords
            if n == 1:
                out.append(as_number(v, join(path, comp.name), file))
            else:
                out.extend(as_vector(v, n, join(path, comp.name), file))
        return np.array(out)
    if isinstance(value, (list, tuple)):
        vals = as_vector(value, spec.n_coords, path, file, f"values (columns {list(spec.columns)})")
        return np.array(vals)
    raise SceneError(
        f"expected a list of {spec.n_coords} numbers, a mapping or a group state name",
        file=file,
        element=path,
        hint="write a list in column order, {joint: value}, or a group state name",
    )


def _expect(d, path: str, file) -> dict:
    d = as_mapping(d, path, file)
    check_keys(d, EXPECT_KEYS, path, file)
    out = {}
    if "solvable" in d:
        out["solvable"] = as_bool(d["solvable"], join(path, "solvable"), file)
    if "max_length" in d:
        out["max_length"] = as_number(
            d["max_length"], join(path, "max_length"), file, positive=True
        )
    if "error" in d:
        out["error"] = as_str(d["error"], join(path, "error"), file)
    return out


def _planner(d, file) -> PlannerSettings:
    from ..planning import planner_names

    s = PlannerSettings()
    if d is None:
        return s
    d = as_mapping(d, "planner", file)
    check_keys(d, PLANNER_KEYS, "planner", file)
    if "name" in d:
        s.name = as_str(d["name"], "planner.name", file, planner_names())
    if "time" in d:
        s.time = as_number(d["time"], "planner.time", file, positive=True)
    if "seed" in d:
        v = d["seed"]
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 0):
            raise SceneError(
                "seed must be a non-negative integer or null",
                file=file,
                element="planner.seed",
                hint="write e.g. seed: 1, or seed: null",
            )
        s.seed = v
    if "simplify" in d:
        s.simplify = as_bool(d["simplify"], "planner.simplify", file)
    if "metric" in d:
        s.metric = as_str(d["metric"], "planner.metric", file, ("wrapped", "naive"))
    if "resolution" in d:
        s.resolution = as_number(d["resolution"], "planner.resolution", file, positive=True)
    if "params" in d:
        s.params = as_mapping(d["params"], "planner.params", file)
    if "trajectory" in d:
        from ..planning._limits import limits_from_block

        s.trajectory = limits_from_block(d["trajectory"], file, "planner.trajectory")
    return s


class ModelCache:
    """Robot models shared by scenes: each distinct URDF is read and parsed once.

    ``loads`` counts the URDF parses. Scenes that differ only in the options
    applied on top of the parse (workspace bounds, base, rotation weight) share
    the parse and get their own cheap :class:`RobotModel` view.
    """

    def __init__(self) -> None:
        self.parsed: dict[tuple, Any] = {}
        self.models: dict[tuple, Any] = {}
        self.srdfs: dict[str, Any] = {}
        self.loads = 0

    def model(self, urdf: Path, *, package_roots=(), allow_absolute: bool = False, **kw):
        from ..robot import RobotModel, parse_urdf

        roots = tuple(str(Path(r).resolve()) for r in package_roots)
        pkey = (str(Path(urdf).resolve()), roots, bool(allow_absolute))
        if pkey not in self.parsed:
            self.parsed[pkey] = parse_urdf(urdf, package_roots, allow_absolute)
            self.loads += 1
        mkey = (pkey, repr(sorted((k, repr(v)) for k, v in kw.items())))
        if mkey not in self.models:
            self.models[mkey] = RobotModel(self.parsed[pkey], package_roots=package_roots, **kw)
        return self.models[mkey]

    def srdf(self, path: Path):
        from ..robot import parse_srdf

        key = str(path.resolve())
        if key not in self.srdfs:
            self.srdfs[key] = parse_srdf(path)
        return self.srdfs[key]


def _virtual_joint_setting(v, srdf, file) -> dict | None:
    """``robot.virtual_joint``: ``from_srdf``, ``none`` or ``{name, type, ...}``."""
    if v == "none":
        return None
    if v == "from_srdf":
        if srdf is None:
            raise SceneError(
                "virtual_joint: from_srdf needs robot.srdf",
                file=file,
                element="robot.virtual_joint",
                hint="add robot.srdf, or give {name: ..., type: planar|floating|fixed}",
            )
        if not srdf.virtual_joints:
            raise SceneError(
                f"{srdf.file} has no <virtual_joint>",
                file=file,
                element="robot.virtual_joint",
                hint="give {name: ..., type: planar|floating|fixed} instead",
            )
        return dict(srdf.virtual_joints[0])
    d = as_mapping(v, "robot.virtual_joint", file)
    check_keys(d, VIRTUAL_JOINT_KEYS, "robot.virtual_joint", file, required=("type",))
    out = {k: as_str(d[k], f"robot.virtual_joint.{k}", file) for k in d}
    as_str(out["type"], "robot.virtual_joint.type", file, ("fixed", "planar", "floating"))
    out.setdefault("name", "virtual_joint")
    out.setdefault("parent_frame", "world")
    return out


ATTACHED_KEYS = (*OBSTACLE_KEYS, "link", "touch_links")


def _attached(items, base: Path, file) -> list:
    """``attached: [...]``: obstacles fixed to a link, posed in the link's frame."""
    from ..robot import AttachedObject, Geometry

    out = []
    for i, d in enumerate(as_list(items, "attached", file)):
        path = f"attached[{i}]"
        d = as_mapping(d, path, file)
        check_keys(d, ATTACHED_KEYS, path, file, required=("name", "type", "link"))
        link = as_str(d["link"], join(path, "link"), file)
        touch = tuple(
            as_str(t, f"{path}.touch_links[{k}]", file)
            for k, t in enumerate(
                as_list(d.get("touch_links", []), join(path, "touch_links"), file)
            )
        )
        shape = {k: v for k, v in d.items() if k not in ("link", "touch_links")}
        o = _obstacle(shape, i, base, file, path)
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
    file = str(path)
    cache = cache if cache is not None else ModelCache()
    base = Path(path).resolve().parent
    from ._obstacle_stream import ObstacleSink, read_obstacles  # compact, streamed

    sink = ObstacleSink(lambda o, i: _obstacle(o, i, base, file), file)
    data = read_yaml(path, sinks={"obstacles": sink})
    if data is None:
        raise SceneError(
            "the scene file is empty",
            file=file,
            hint="a scene needs robot: and queries: (or moveit:)",
        )
    data = as_mapping(data, "", file)
    check_keys(data, TOP_KEYS, "", file)
    if "moveit" in data:
        from ._moveit_problem import load_moveit_block

        for key in ("robot", "obstacles", "queries"):
            if key in data:
                raise SceneError(
                    f"'{key}' cannot be combined with 'moveit'",
                    file=file,
                    element=key,
                    hint="the MoveIt files define it",
                )
        return load_moveit_block(data, file, base, cache, resolution, self_collision)
    check_keys(data, TOP_KEYS, "", file, required=("robot", "queries"))
    robot = as_mapping(data["robot"], "robot", file)
    check_keys(robot, ROBOT_KEYS, "robot", file, required=("urdf",))
    urdf = base / as_str(robot["urdf"], "robot.urdf", file)
    roots = [
        base / as_str(r, f"robot.package_roots[{i}]", file)
        for i, r in enumerate(as_list(robot.get("package_roots", []), "robot.package_roots", file))
    ]
    kw: dict[str, Any] = {"package_roots": roots}
    if "base" in robot:
        kw["base"] = as_str(robot["base"], "robot.base", file, ("se2", "se3"))
    if "workspace" in data:
        ws = as_list(data["workspace"], "workspace", file)
        if len(ws) != 2:
            raise SceneError(
                "workspace needs [[xmin, ymin, zmin], [xmax, ymax, zmax]]",
                file=file,
                element="workspace",
                hint="write [[xmin, ymin, zmin], [xmax, ymax, zmax]]",
            )
        lo = as_vector(ws[0], 3, "workspace[0]", file)
        hi = as_vector(ws[1], 3, "workspace[1]", file)
        if any(a > b for a, b in zip(lo, hi)):
            raise SceneError(
                f"workspace minimum {lo} exceeds maximum {hi}",
                file=file,
                element="workspace",
                hint="write [[xmin, ymin, zmin], [xmax, ymax, zmax]]",
            )
        kw["workspace"] = [lo, hi]
    if "bounds" in robot:
        b = as_mapping(robot["bounds"], "robot.bounds", file)
        kw["bounds"] = {
            k: [
                as_vector(p, 2, f"robot.bounds.{k}[{i}]", file)
                for i, p in enumerate(as_list(v, f"robot.bounds.{k}", file))
            ]
            for k, v in b.items()
        }
    if "rot_weight" in robot:
        kw["rot_weight"] = as_number(
            robot["rot_weight"], "robot.rot_weight", file, nonnegative=True
        )
    if "allow_absolute" in robot:
        kw["allow_absolute"] = as_bool(robot["allow_absolute"], "robot.allow_absolute", file)
    srdf = cache.srdf(base / as_str(robot["srdf"], "robot.srdf", file)) if "srdf" in robot else None
    if "virtual_joint" in robot:
        vj = _virtual_joint_setting(robot["virtual_joint"], srdf, file)
        if vj is not None:
            kw["virtual_joint"] = vj
    model = cache.model(urdf, **kw)
    base_model = model
    if "attached" in data:
        from ..robot import derived_model

        model = derived_model(model, _attached(data["attached"], base, file))
    group_name = None
    joints = None
    if "group" in robot and "joints" in robot:
        raise SceneError(
            "give either robot.group or robot.joints",
            file=file,
            element="robot",
            hint="keep one of them",
        )
    if "group" in robot:
        group_name = as_str(robot["group"], "robot.group", file)
        if srdf is None:
            raise SceneError(
                "robot.group needs robot.srdf",
                file=file,
                element="robot.group",
                hint="add srdf: path/to/robot.srdf, or list robot.joints",
            )
        try:
            joints = srdf.group_joints(group_name, model)
        except CspaceError as exc:
            raise SceneError(exc.message, file=file, element="robot.group", hint=exc.hint) from None
    elif "joints" in robot:
        joints = [
            as_str(j, f"robot.joints[{i}]", file)
            for i, j in enumerate(as_list(robot["joints"], "robot.joints", file))
        ]
    fixed = as_mapping(robot.get("fixed", {}), "robot.fixed", file)
    obstacles = read_obstacles(data, "obstacles", file, sink.build, sink=sink)
    sc = data.get("self_collision", {})
    if sc == "auto":
        sc = {"enabled": True, "pairs": "auto"}
    sc = as_mapping(sc, "self_collision", file)
    check_keys(sc, SELF_KEYS, "self_collision", file)
    pairs = as_str(
        sc.get("pairs", "srdf" if srdf is not None else "auto"),
        "self_collision.pairs",
        file,
        SELF_PAIRS,
    )
    if self_collision is not None:  # the command line's --self-collision
        sc = {**sc, "enabled": self_collision != "off"}
        pairs = "auto" if self_collision == "auto" else "srdf"
    allowed = [
        tuple(as_list(p, f"self_collision.allowed[{i}]", file))
        for i, p in enumerate(as_list(sc.get("allowed", []), "self_collision.allowed", file))
    ]
    for i, p in enumerate(allowed):
        if len(p) != 2 or not all(isinstance(x, str) for x in p):
            raise SceneError(
                "an allowed pair is two names",
                file=file,
                element=f"self_collision.allowed[{i}]",
                hint="write [link_a, link_b]",
            )
    planner = _planner(data.get("planner"), file)
    enabled = as_bool(sc.get("enabled", True), "self_collision.enabled", file)
    padding = as_number(sc.get("padding", 0.0), "self_collision.padding", file, nonnegative=True)
    if enabled and pairs == "auto":
        from ..collision import auto_disabled_pairs

        allowed = [
            *allowed,
            *((a, b) for a, b, _ in auto_disabled_pairs(base_model, padding=padding)),
        ]
    checker = _make_checker(
        model,
        obstacles,
        file,
        joints=joints,
        fixed=fixed,
        srdf=srdf,
        acm=allowed,
        self_collision=enabled,
        padding=padding,
        obstacle_padding=as_number(
            sc.get("obstacle_padding", 0.0),
            "self_collision.obstacle_padding",
            file,
            nonnegative=True,
        ),
        resolution=resolution or planner.resolution,
    )
    spec = checker.spec
    queries = []
    from .._ranges import check_count

    for i, qd in enumerate(check_count(as_list(data["queries"], "queries", file), file)):
        path = f"queries[{i}]"
        qd = as_mapping(qd, path, file)
        check_keys(qd, QUERY_KEYS, path, file, required=("start", "goal"))
        start = _config(qd["start"], spec, "start", join(path, "start"), file, srdf, group_name)
        if is_pose_goal(qd["goal"]):  # a pose or alternatives: scene/_pose_goals.py
            cfg = lambda v, p: _config(v, spec, "goal", p, file, srdf, group_name)  # noqa: E731
            goal = parse_pose_goal(qd["goal"], model, join(path, "goal"), file, cfg)
        else:
            goal = _config(qd["goal"], spec, "goal", join(path, "goal"), file, srdf, group_name)
        tol = None
        if "tolerance" in qd:
            tol = as_number(qd["tolerance"], join(path, "tolerance"), file, nonnegative=True)
        expect = _expect(qd.get("expect", {}), join(path, "expect"), file)
        name = as_str(qd.get("name", f"q{i}"), join(path, "name"), file)
        query = Query(name, start, goal, tol, expect)
        if "path_constraint" in qd:  # scene/_pose_goals.py
            pc, pc_path = qd["path_constraint"], join(path, "path_constraint")
            query.path_constraint = parse_path_constraint(pc, model, pc_path, file)
        queries.append(query)
    if not queries:
        raise SceneError(
            "the scene has no queries",
            file=file,
            element="queries",
            hint="add at least one {start, goal}",
        )
    names = [q.name for q in queries]
    if len(set(names)) != len(names):
        raise SceneError(
            "query names must be unique", file=file, element="queries", hint="rename the duplicates"
        )
    scene = Scene(
        file,
        str(data.get("name", Path(file).stem)),
        model,
        checker,
        queries,
        planner,
        _expect(data.get("expect", {}), "expect", file),
        srdf,
    )
    for q in queries:
        q.scene = scene
    return scene


def _make_checker(
    model,
    obstacles,
    file,
    *,
    joints,
    fixed,
    srdf,
    acm,
    self_collision,
    padding,
    obstacle_padding,
    resolution,
):
    from ..collision import DEFAULT_RESOLUTION, RobotChecker, World

    try:
        world = World(obstacles, padding=obstacle_padding)
    except SceneError as exc:
        raise SceneError(exc.message, file=file, element=exc.element, hint=exc.hint) from None
    try:
        return RobotChecker(
            model,
            world,
            joints=joints,
            fixed=fixed,
            srdf=srdf,
            acm=acm,
            self_collision=self_collision,
            padding=padding,
            resolution=resolution or DEFAULT_RESOLUTION,
        )
    except ModelError as exc:
        # group and fixed-value problems belong to the scene, not to the URDF
        if exc.element in ("group", "fixed"):
            key = "robot.fixed" if exc.element == "fixed" else "robot.joints"
            raise SceneError(exc.message, file=file, element=key, hint=exc.hint) from None
        raise
