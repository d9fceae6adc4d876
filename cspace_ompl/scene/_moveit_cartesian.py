"""A MoveIt ``GetCartesianPath`` request (YAML) with a PlanningScene, as a :class:`Scene`.

The request's fields, read as MoveIt 2 defines them (``moveit_msgs/srv/GetCartesianPath``
and ``move_group``'s Cartesian path service):

* ``start_state`` -- applied on top of the scene's ``robot_state`` (as for a plan);
* ``group_name`` -- mandatory, the SRDF group whose joints move;
* ``link_name`` -- the link whose frame follows the waypoints; empty means the tip of
  the group (the tip of its chain, else the child of its last joint);
* ``header.frame_id`` -- the frame of the waypoints: empty, the model's root (or
  the virtual joint's parent frame) for the root frame; ``link_name`` itself for the
  link's *local* frame, each waypoint then relative to the pose reached at the one
  before it (``rotated_target = start_pose * target``); any other link, fixed frame
  or object, transformed once at the start state;
* ``waypoints`` -- ``geometry_msgs/Pose`` values;
* ``max_step`` -- the largest translation step (m), which must be > 0; the rotation
  step is ``3.5 × max_step`` rad (MoveIt 2's ``MaxEEFStep(max_step)``);
* ``jump_threshold`` -- the relative factor (0: off; every segment then has at least
  10 steps); ``prismatic_jump_threshold`` and ``revolute_jump_threshold`` -- the
  absolute ones (0: off);
* ``avoid_collisions`` -- the message default is false, so a request without it is
  not collision-checked (with a warning);
* ``max_velocity_scaling_factor``, ``max_acceleration_scaling_factor`` -- scale the
  trajectory's limits (0 means 1).

Refused with a clear error: non-empty ``path_constraints``, and a positive
``max_cartesian_speed``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .._quirks import warn_quirk
from ..errors import SceneError
from ._model import CartesianQuery, ModelCache, PlannerSettings, Scene, make_checker

__all__ = [
    "CARTESIAN_REQUEST_KEYS",
    "CartesianRequest",
    "load_moveit_cartesian",
    "read_cartesian_request",
]

CARTESIAN_REQUEST_KEYS = (
    "header", "start_state", "group_name", "link_name", "waypoints", "max_step",
    "jump_threshold", "prismatic_jump_threshold", "revolute_jump_threshold",
    "avoid_collisions", "path_constraints", "max_velocity_scaling_factor",
    "max_acceleration_scaling_factor", "cartesian_speed_limited_link", "max_cartesian_speed",
)  # fmt: skip
_CONSTRAINT_KEYS = (
    "name", "joint_constraints", "position_constraints", "orientation_constraints",
    "visibility_constraints",
)  # fmt: skip


class CartesianRequest:
    """A read ``GetCartesianPath`` request (the fields of the module notes).

    Attributes ``group``, ``start_state`` and ``workspace`` (None) let the
    MotionPlanRequest helpers of :mod:`._moveit_problem` take it as they are.
    """

    def __init__(self, file: str) -> None:
        self.file = file
        self.group: str | None = None
        self.link: str = ""
        self.frame: str = ""
        self.waypoints: list[tuple[str, np.ndarray]] = []
        self.max_step = 0.0
        self.jump = self.prismatic = self.revolute = 0.0
        self.avoid_collisions = False
        self.scaling = (1.0, 1.0)
        self.start_state = None
        self.workspace = None


def read_cartesian_request(path: str | os.PathLike[str]) -> CartesianRequest:
    """Read a ``GetCartesianPath`` request YAML (see the module notes).

    Raises
    ------
    SceneError
        Unknown keys, a missing group, no waypoints, ``max_step <= 0``, negative
        thresholds, path constraints, a Cartesian speed limit.
    """
    from ._fields import read_yaml
    from ._moveit import _Doc

    doc = _Doc(os.fspath(path))
    data = read_yaml(path, "Cartesian path request")
    if data is None:
        raise doc.fail("", "the request file is empty", "write a GetCartesianPath request")
    d = doc.mapping(data, "", CARTESIAN_REQUEST_KEYS)
    out = CartesianRequest(doc.file)
    out.start_state = doc.robot_state(d.get("start_state"), "start_state")
    if d.get("group_name") in (None, ""):
        raise doc.fail("group_name", "the request names no group (MoveIt: INVALID_GROUP_NAME)",
                       "give group_name: an SRDF group")  # fmt: skip
    out.group = doc.text(d["group_name"], "group_name")
    out.link = doc.text(d.get("link_name") or "", "link_name")
    header = doc.sub(d, "header", "", ("frame_id", "stamp", "seq"))
    out.frame = doc.text(header.get("frame_id") or "", "header.frame_id")
    wps = doc.items(d, "waypoints", "")
    if not wps:
        raise doc.fail("waypoints", "the request has no waypoints", "give one pose or more")
    out.waypoints = [(f"waypoints[{i}]", doc.pose(w, f"waypoints[{i}]")) for i, w in enumerate(wps)]
    if "max_step" not in d:
        raise doc.fail("max_step", "max_step is missing (MoveIt needs it > 0)",
                       "give max_step: 0.005 (metres)")  # fmt: skip
    out.max_step = doc.number(d["max_step"], "max_step")
    if not out.max_step > 0:
        raise doc.fail("max_step", f"max_step {out.max_step} must be > 0 (MoveIt refuses it)",
                       "give the largest step in metres, e.g. 0.005")  # fmt: skip
    for key, attr in (("jump_threshold", "jump"), ("prismatic_jump_threshold", "prismatic"),
                      ("revolute_jump_threshold", "revolute")):  # fmt: skip
        setattr(out, attr, doc.number(d.get(key, 0.0), key, nonnegative=True))
    if "avoid_collisions" in d:
        out.avoid_collisions = doc.flag(d["avoid_collisions"], "avoid_collisions")
    else:
        warn_quirk(
            "avoid_collisions is not given: MoveIt's message default is false, so the "
            "path is not checked for collisions (add avoid_collisions: true)",
            file=doc.file,
            element="avoid_collisions",
        )
    pc = doc.sub(d, "path_constraints", "", _CONSTRAINT_KEYS)
    if any(doc.items(pc, k, "path_constraints") for k in _CONSTRAINT_KEYS[1:]):
        raise doc.fail("path_constraints", "path constraints on a Cartesian path are not supported",
                       "remove them: the line itself fixes the link's motion")  # fmt: skip
    if doc.number(d.get("max_cartesian_speed", 0.0), "max_cartesian_speed") > 0:
        raise doc.fail("max_cartesian_speed", "a Cartesian speed limit is not supported",
                       "remove max_cartesian_speed (or set it to 0)")  # fmt: skip
    out.scaling = tuple(  # type: ignore[assignment]
        doc.number(d.get(k, 0.0), k, nonnegative=True) or 1.0
        for k in ("max_velocity_scaling_factor", "max_acceleration_scaling_factor")
    )
    return out


def _tip_link(srdf_obj, group: str, model, joints: list[str]) -> str:
    """The group's tip: the tip of its (last) chain, else the child of its last joint."""
    chains = [m for m in (srdf_obj.groups.get(group, []) if srdf_obj else []) if m[0] == "chain"]
    if chains:
        return chains[-1][2]
    return model.joint_by_name[joints[-1]].child


def _waypoints(req: CartesianRequest, link: str, model, frames, named) -> list:
    """The waypoints as cartesian_path takes them (root-frame poses, or tool Deltas)."""
    from ..cartesian import Delta

    frame = req.frame
    if frame == link:  # MoveIt's local reference frame: relative to the pose reached
        return [Delta(t[:3, 3], t[:3, :3], "tool") for _, t in req.waypoints]
    if frame in ("", "world", "/world", model.root) or frame.lstrip("/") == model.root:
        base = np.eye(4)
    elif frame in named:
        g = named[frame]
        base = g.pose if g.link is None else frames.pose(g.link, "header.frame_id") @ g.pose
    else:
        base = frames.pose(frame, "header.frame_id")
    return [base @ t for _, t in req.waypoints]


def load_moveit_cartesian(
    scene_file: str | os.PathLike[str],
    request_file: str | os.PathLike[str],
    *,
    urdf: str | os.PathLike[str],
    srdf: str | os.PathLike[str] | None = None,
    package_roots=(),
    cache: ModelCache | None = None,
    resolution: float | None = None,
    self_collision: str | bool = True,
    virtual_joint="from_srdf",
    name: str | None = None,
) -> Scene:
    """Load a PlanningScene and a ``GetCartesianPath`` request as a :class:`Scene` with one
    Cartesian query (``scene.cartesian[0]``) and no planning queries.

    Parameters as :func:`~cspace_ompl.scene.load_moveit_problem`.
    """
    from ._fields import read_yaml
    from ._moveit import _Doc, load_planning_scene
    from ._moveit_problem import (
        _base_bounds,
        _goal_frames,
        _group_joints,
        _held_values,
        _start,
        _start_state_model,
        _virtual_joint,
    )

    cache = cache if cache is not None else ModelCache()
    roots = [Path(p) for p in package_roots]
    base_model = cache.model(Path(urdf), package_roots=roots)
    srdf_obj = cache.srdf(Path(srdf)) if srdf is not None else None
    req = read_cartesian_request(request_file)
    rfile = req.file
    scene_data = read_yaml(scene_file, "planning scene")
    sdoc = _Doc(str(scene_file))
    scene_state = None
    if isinstance(scene_data, dict):
        scene_state = sdoc.robot_state(scene_data.get("robot_state"), "robot_state")
    vj = _virtual_joint(virtual_joint, srdf_obj, base_model, rfile)
    kw: dict = {}
    if vj is not None:
        kw["virtual_joint"] = vj
        bounds = _base_bounds(vj, None, [scene_state, req.start_state])
        if bounds:
            kw["bounds"] = bounds
    model = cache.model(Path(urdf), package_roots=roots, **kw) if kw else base_model
    ps = load_planning_scene(scene_file, model=model, data=scene_data)
    rdoc = _Doc(rfile)
    state, full, frames = _start_state_model(rdoc, req, ps, model)
    joints = _group_joints(req, srdf_obj, full, rfile)
    fixed = _held_values(full, state, set(joints), rfile)
    pairs = None
    if self_collision == "auto":
        from ..collision import auto_disabled_pairs

        pairs = [(a, b) for a, b, _ in auto_disabled_pairs(model, progress=True)]
    checker = make_checker(
        full, ps.obstacles, str(scene_file), joints=joints, fixed=fixed, srdf=srdf_obj,
        acm=[*ps.allowed, *(pairs or [])], self_collision=bool(self_collision), padding=0.0,
        obstacle_padding=0.0, resolution=resolution,
    )  # fmt: skip
    q_start = _start(rdoc, None, srdf_obj, req, state, joints, checker.spec)
    link = req.link or _tip_link(srdf_obj, req.group, full, joints)
    if link not in full.links:
        raise SceneError(
            f"link '{link}' is not a link of robot '{full.name}'",
            file=rfile,
            element="link_name",
            hint="name a link of the group's chain",
        )
    named = _goal_frames(sdoc, rdoc, model, ps, state, frames)
    waypoints = _waypoints(req, link, full, frames, named)
    options = {
        "max_step": req.max_step,
        "jump_threshold": req.jump,
        "revolute_jump_threshold": req.revolute,
        "prismatic_jump_threshold": req.prismatic,
        "avoid_collisions": req.avoid_collisions,
    }
    label = name or Path(request_file).stem.replace(".request", "")
    planner = PlannerSettings()
    planner.scaling = req.scaling
    query = CartesianQuery(label, link, q_start, waypoints, options, {})
    scene = Scene(
        str(scene_file), label, full, checker, [], planner, {}, srdf_obj, cartesian=[query]
    )
    query.scene = scene
    return scene
