"""One scene model for both readers: Scene, Query, PlannerSettings, ModelCache.

The project's scene format (:mod:`._scene`) and the MoveIt import
(:mod:`._moveit_problem`) both build these, so neither reader imports the other
for its data types. :func:`make_checker` builds a scene's
:class:`~cspace_ompl.collision.RobotChecker`, placing the errors of the layers
below (World, joint group) in the scene file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_int
from ..errors import ModelError, SceneError

__all__ = ["CartesianQuery", "ModelCache", "PlannerSettings", "Query", "Scene", "make_checker"]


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
class CartesianQuery:
    """One Cartesian-path query of a scene (``cartesian:``, scene/_cartesian_queries.py).

    Attributes
    ----------
    name, link : str
    start : ndarray, shape (d,)
    waypoints : list
        Poses, positions and :class:`~cspace_ompl.cartesian.Delta` moves.
    options : dict
        Keyword arguments of :func:`~cspace_ompl.cartesian_path` (max_step, ...).
    expect : dict
        ``fraction`` (checked within :data:`FRACTION_SLACK`) and ``stop_reason``.
    """

    name: str
    link: str
    start: np.ndarray
    waypoints: list
    options: dict = field(default_factory=dict)
    expect: dict = field(default_factory=dict)
    scene: Scene | None = field(default=None, repr=False)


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
    objects : dict
        MoveIt collision object id → names of its obstacles (a MoveIt scene's; a
        project scene's obstacles are each their own object), kept up to date by
        :meth:`apply_diff`.
    attached_objects : dict
        Object id → names of the shapes attached at run time by diffs.
    object_poses : dict
        Object id → its own pose (4, 4) in the root frame (MoveIt objects; a MOVE
        moves the object's shapes rigidly from it).
    robot_state : RobotState or None
        The MoveIt scene's robot state: the link frames diffs are posed in.
    """

    file: str
    name: str
    model: Any
    checker: Any
    queries: list[Query]
    planner: PlannerSettings
    expect: dict = field(default_factory=dict)
    srdf: Any = None
    objects: dict = field(default_factory=dict, repr=False)
    attached_objects: dict = field(default_factory=dict, repr=False)
    object_poses: dict = field(default_factory=dict, repr=False)
    robot_state: Any = field(default=None, repr=False)
    cartesian: list[CartesianQuery] = field(default_factory=list)  # ``cartesian:`` queries

    @property
    def world(self):
        """The checker's world (edit it between plans; see ``World.move``)."""
        return self.checker.world

    def apply_diff(self, doc_or_file):
        """Apply a MoveIt ``PlanningScene`` diff (``is_diff: true``); see
        :func:`~cspace_ompl.scene.apply_planning_scene`."""
        from ._moveit_diff import apply_planning_scene

        return apply_planning_scene(self, doc_or_file)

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
        which = check_int(which, "query index", error=SceneError)
        if not -len(self.queries) <= which < len(self.queries):
            extra = " (its cartesian queries run with cartesian_path)" if self.cartesian else ""
            raise SceneError(
                f"query {which} does not exist: the scene has {len(self.queries)} planning "
                f"quer{'y' if len(self.queries) == 1 else 'ies'}{extra}",
                file=self.file,
                hint="pick a query by its index or name",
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

    def cartesian_query(self, which: int | str = 0) -> CartesianQuery:
        """A Cartesian query by index or name."""
        if isinstance(which, str):
            for q in self.cartesian:
                if q.name == which:
                    return q
            raise SceneError(
                f"no cartesian query named '{which}'",
                file=self.file,
                hint=f"cartesian queries: {', '.join(q.name for q in self.cartesian) or 'none'}",
            )
        which = check_int(which, "cartesian query index", error=SceneError)
        if not -len(self.cartesian) <= which < len(self.cartesian):
            raise SceneError(
                f"cartesian query {which} does not exist: the scene has {len(self.cartesian)}",
                file=self.file,
                hint="pick a cartesian query by its index or name",
            )
        return self.cartesian[which]

    def cartesian_path(self, query: int | str = 0, **overrides):
        """Run one Cartesian query; keyword arguments override its options
        (see :func:`~cspace_ompl.cartesian_path`)."""
        from ..cartesian import cartesian_path

        q = self.cartesian_query(query)
        kw = {**q.options, **overrides}
        return cartesian_path(self.checker, q.start, q.waypoints, link=q.link, **kw)

    def plan_all(self, **overrides) -> list:
        """Plan every query in order with the scene's settings; one PlanResult each."""
        return [self.plan(q.name, **overrides) for q in self.queries]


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


def make_checker(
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
    """The scene's RobotChecker; World and group problems are placed in the scene file."""
    from ..collision import DEFAULT_RESOLUTION, RobotChecker, World

    try:
        world = World(obstacles, padding=obstacle_padding)
    except SceneError as exc:
        raise exc.relocate(file=file) from None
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
            raise exc.relocate(file=file, element=key, kind=SceneError) from None
        raise
