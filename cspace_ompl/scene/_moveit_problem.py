"""A MoveIt PlanningScene + MotionPlanRequest (+ URDF, SRDF) as a :class:`Scene`.

* The planning group is the request's ``group_name``, mapped to joints through
  the SRDF ``<group>``.
* The start is the scene's ``robot_state`` updated by the request's
  ``start_state`` (MoveIt applies the request's state on top of the scene's);
  joints outside the group are held at those values.
* The goal is the first ``goal_constraints`` entry's joint constraints. MoveIt
  joint constraints are boxes ``[position − below, position + above]``; the
  goal is the L1 ball of radius ``min`` over the group's tolerances, which lies
  inside that box, so every state that reaches it satisfies all constraints.
* Goals with position/orientation constraints, and several alternative
  ``goal_constraints``, become pose goals and alternatives
  (:func:`~cspace_ompl.scene._moveit_goals.goal_from_moveit`).
* SRDF ``<group_state>`` names may replace the start or the goal (``start:`` /
  ``goal:`` in the scene file's ``moveit:`` block).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .._checks import (
    check_array,
    check_instance,
    check_path,
    check_real,
    check_sequence,
    check_str,
)
from .._quirks import warn_quirk
from ..errors import CspaceError, InputError, SceneError
from ..robot import JointType
from ..robot._attached import derived_model
from ..robot._group import fix_start_bounds
from ._fields import Doc, join
from ._model import ModelCache, PlannerSettings, Query, Scene, make_checker
from ._settings import expectations, planner_settings, virtual_joint_setting

__all__ = ["load_moveit_block", "load_moveit_problem"]

MOVEIT_KEYS = (
    "scene",
    "request",
    "urdf",
    "srdf",
    "package_roots",
    "start",
    "goal",
    "virtual_joint",
)

#: Bounds of a planar/floating virtual joint when the request gives no workspace (m).
DEFAULT_WORKSPACE = ((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0))


def _held_values(model, state, group: set[str], file) -> dict:
    """Values of the joints outside the group, from the merged robot state.

    Values for joints that are fixed in the URDF (not mimic followers) are
    ignored, with one warning naming them; planar and floating joints take
    their multi-DoF transform.
    """
    from ._moveit import config_from_transform

    fixed: dict = {}
    ignored = []
    for n, v in state.joints.items():
        if n in group:
            continue
        if n in model.dof_joints:
            fixed[n] = v
        elif (j := model.joint_by_name[n]).type == JointType.FIXED and j.mimic is None:
            ignored.append(n)
    for n, t in state.multi_dof.items():
        if n not in group and n in model.dof_joints:
            fixed[n] = config_from_transform(model.joint_by_name[n].type, t)
    if ignored:
        warn_quirk(
            f"values are given for {', '.join(ignored)}, fixed in {model.file}; ignored",
            file=file,
            element="joint_state",
        )
    return fixed


def _group_config(
    values: dict, joints: list[str], spec, what: str, file, element, multi_dof=None
) -> np.ndarray:
    from ._moveit import config_from_transform

    multi_dof = multi_dof or {}
    missing = [j for j in joints if j not in values and j not in multi_dof]
    if missing:
        raise SceneError(
            f"{what} gives no value for {', '.join(missing)}",
            file=file,
            element=element,
            hint="give every joint of the planning group",
        )
    out = []
    for comp in spec.components:
        if comp.name in values:
            v = values[comp.name]
            out.extend(np.atleast_1d(np.asarray(v, dtype=float)).tolist())
        else:
            kind = JointType.PLANAR if comp.n_coords == 3 else JointType.FLOATING
            out.extend(config_from_transform(kind, multi_dof[comp.name]))
    return np.array(out)


def _virtual_joint(spec_vj, srdf_obj, base_model, file):
    """The virtual joint to use: the SRDF's (``from_srdf``), an override, or none."""
    if spec_vj in (None, "none"):
        return None
    if spec_vj == "from_srdf":
        if srdf_obj is None or not srdf_obj.virtual_joints:
            return None
        vj = dict(srdf_obj.virtual_joints[0])
        if vj["child_link"] not in base_model.links:
            warn_quirk(
                f"virtual joint '{vj['name']}' attaches link '{vj['child_link']}', which "
                f"{base_model.file} lacks; it is ignored (as srdfdom ignores it)",
                file=srdf_obj.file,
            )
            return None
        return vj
    vj = dict(spec_vj)
    vj.setdefault("name", "virtual_joint")
    vj.setdefault("parent_frame", "world")
    vj.setdefault("child_link", base_model.root)
    return vj


def _base_bounds(vj, workspace, states) -> dict | None:
    """Translation bounds of a planar/floating virtual joint: the workspace, widened to
    contain the transforms the states give it (held joints need not be planned)."""
    if vj is None or vj["type"] == JointType.FIXED:
        return None
    box = np.array(workspace if workspace is not None else DEFAULT_WORKSPACE, dtype=float)
    for st in states:
        t = st.multi_dof.get(vj["name"]) if st is not None else None
        if t is not None:
            box[0] = np.minimum(box[0], t[:3, 3])
            box[1] = np.maximum(box[1], t[:3, 3])
    n = 2 if vj["type"] == JointType.PLANAR else 3
    return {vj["name"]: box[:, :n].T.tolist()}


def _check_problem_arguments(scene_file, request_file, urdf, srdf, package_roots, cache, planner):
    check_path(scene_file, "scene_file")
    check_path(request_file, "request_file")
    check_path(urdf, "urdf")
    if srdf is not None:
        check_path(srdf, "srdf")
    for root in check_sequence(package_roots, "package_roots", what="folders"):
        check_path(root, "a package root")
    if cache is not None:
        check_instance(cache, ModelCache, "cache")
    if planner is not None:
        check_instance(planner, PlannerSettings, "planner")


def load_moveit_problem(
    scene_file: str | os.PathLike[str],
    request_file: str | os.PathLike[str],
    *,
    urdf: str | os.PathLike[str],
    srdf: str | os.PathLike[str] | None = None,
    package_roots=(),
    cache: ModelCache | None = None,
    planner: PlannerSettings | None = None,
    start: str | None = None,
    goal: str | None = None,
    resolution: float | None = None,
    expect: dict | None = None,
    name: str | None = None,
    self_collision: str | bool = True,
    virtual_joint="from_srdf",
    workspace=None,
) -> Scene:
    """Load a MoveIt problem.

    Parameters
    ----------
    scene_file, request_file : path
        The PlanningScene and MotionPlanRequest YAML files.
    urdf, srdf : path
        The robot; the SRDF maps the request's group to joints, and its
        ``<virtual_joint>`` becomes the root joint.
    package_roots : sequence of paths
    cache : ModelCache, optional
    planner : PlannerSettings, optional
        Defaults: the request's ``planner_id`` and ``allowed_planning_time`` when
        they name a registered planner and a positive time.
    start, goal : str, optional
        SRDF group-state names replacing the request's start or goal.
    self_collision : bool or "auto"
        ``True``: the SRDF's disabled pairs and the adjacent ones; ``"auto"``:
        also the sampled Always/Default pairs (:func:`auto_disabled_pairs`);
        ``False``: no self-collision.
    virtual_joint : "from_srdf", "none" or mapping
        The root joint: the SRDF's ``<virtual_joint>``, none, or
        ``{name, type, parent_frame, child_link}``.
    workspace : array_like (2, 3), optional
        Bounds of a planar/floating virtual joint when the request has no
        ``workspace_parameters`` (default :data:`DEFAULT_WORKSPACE`).
    """
    from ._moveit import load_motion_plan_request

    _check_problem_arguments(scene_file, request_file, urdf, srdf, package_roots, cache, planner)
    for label, value in (("start", start), ("goal", goal), ("name", name)):
        if value is not None:
            check_str(value, label)
    if resolution is not None:
        check_real(resolution, "resolution")
    if not isinstance(self_collision, bool) and not (
        isinstance(self_collision, str) and self_collision == "auto"
    ):
        raise InputError(f"self_collision {self_collision!r} is not True, False or 'auto'")
    if workspace is not None:
        check_array(workspace, "workspace", shape=(2, 3))
    parts = _load_parts(
        scene_file, request_file, load_motion_plan_request, urdf=urdf, srdf=srdf,
        package_roots=package_roots, cache=cache, virtual_joint=virtual_joint,
        workspace=workspace, self_collision=self_collision, resolution=resolution,
    )  # fmt: skip
    req, srdf_obj, sdoc, rdoc, model, ps, state, full, frames, joints, checker = parts
    rfile = rdoc.file
    spec = checker.spec
    q_start = _start(rdoc, start, srdf_obj, req, state, joints, spec)
    # constraint frames: fixed frames, objects and their subframes (attached ones move)
    named = _goal_frames(sdoc, rdoc, model, ps, state, frames)
    q_goal, tol = _goal(
        rdoc,
        req,
        goal,
        srdf_obj=srdf_obj,
        full=full,
        checker=checker,
        state=state,
        joints=joints,
        named=named,
    )
    if planner is None:
        planner = _request_planner(req)
    planner.scaling = req.scaling
    label = name or Path(request_file).stem.replace(".request", "")
    query = Query(label, q_start, q_goal, tol, {})
    if req.path_constraints is not None:  # scene/_moveit_goals.py
        from ._moveit_goals import path_constraint_from_moveit

        query.path_constraint = path_constraint_from_moveit(req.path_constraints, full, rfile,
                                                            frames=named)  # fmt: skip
    scene = Scene(
        str(scene_file), label, full, checker, [query], planner, dict(expect or {}), srdf_obj
    )
    scene.objects = {k: list(v) for k, v in ps.objects.items()}
    scene.object_poses = {k: ps.frames[k] for k in ps.objects if k in ps.frames}
    scene.robot_state = ps.state
    query.scene = scene
    return scene


class _Parts(NamedTuple):
    """What both MoveIt loaders build before their queries (:func:`_load_parts`)."""

    req: Any  # the request (MotionPlanRequest or GetCartesianPath)
    srdf: Any  # the SRDF, or None
    sdoc: Any  # the planning scene file, for error messages
    rdoc: Any  # the request file, for error messages
    model: Any  # the robot with its virtual joint
    ps: Any  # the planning scene
    state: Any  # the start state
    full: Any  # the robot with the scene's attached objects
    frames: Any  # the start state's frames
    joints: list  # the group's joints
    checker: Any  # the RobotChecker


def _load_parts(
    scene_file, request_file, read_request, *, urdf, srdf, package_roots, cache, virtual_joint,
    workspace, self_collision, resolution,
) -> _Parts:  # fmt: skip
    """The robot, the planning scene, the start state and the checker of a MoveIt pair:
    ``read_request(request_file)`` reads the request (its ``workspace`` is used when
    set, else ``workspace``)."""
    from ._fields import read_yaml
    from ._moveit import _Doc, load_planning_scene

    cache = cache if cache is not None else ModelCache()
    roots = [Path(p) for p in package_roots]
    base_model = cache.model(Path(urdf), package_roots=roots)
    srdf_obj = cache.srdf(Path(srdf)) if srdf is not None else None
    req = read_request(request_file)
    rfile = os.fspath(request_file)
    scene_data = read_yaml(scene_file, "planning scene")
    sdoc = _Doc(str(scene_file))
    scene_state = None
    if isinstance(scene_data, dict):
        scene_state = sdoc.robot_state(scene_data.get("robot_state"), "robot_state")
    vj = _virtual_joint(virtual_joint, srdf_obj, base_model, rfile)
    kw: dict = {}
    if vj is not None:
        kw["virtual_joint"] = vj
        ws = req.workspace if req.workspace is not None else workspace
        bounds = _base_bounds(vj, ws, [scene_state, req.start_state])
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
        full,
        ps.obstacles,
        str(scene_file),
        joints=joints,
        fixed=fixed,
        srdf=srdf_obj,
        acm=[*ps.allowed, *(pairs or [])],
        self_collision=bool(self_collision),
        padding=0.0,
        obstacle_padding=0.0,
        resolution=resolution,
    )
    return _Parts(req, srdf_obj, sdoc, rdoc, model, ps, state, full, frames, joints, checker)


def _start(rdoc, start, srdf_obj, req, state, joints, spec) -> np.ndarray:
    """The start configuration: a group state by name, or the start state's values."""
    if start is not None:
        values, multi = _state(rdoc, srdf_obj, req.group, start, "start"), {}
    else:
        values, multi = state.joints, state.multi_dof
    where = "start_state.joint_state"
    q = _group_config(values, joints, spec, "the start state", rdoc.file, where, multi)
    return fix_start_bounds(spec, q, rdoc.file, "start_state")


def _start_state_model(rdoc, req, ps, model):
    """The start state (the scene's state overlaid by the request's) and the model
    with the attached objects, link padding and scale of both."""
    from ._moveit import _Frames, attached_objects, check_state_joints

    check_state_joints(rdoc, req.start_state, model)
    state = type(req.start_state)(
        joints={**ps.state.joints, **req.start_state.joints},
        multi_dof={**ps.state.multi_dof, **req.start_state.multi_dof},
        attached=req.start_state.attached,
        where="start_state",
    )
    frames = _Frames(rdoc, model, state)
    frames.named = dict(ps.frames)
    attached = {a.name: a for a in ps.attached}
    attached.update({a.name: a for a in attached_objects(rdoc, state, frames)})
    full = derived_model(model, list(attached.values()), ps.link_padding, ps.link_scale)
    return state, full, frames


def _goal_frames(sdoc, rdoc, model, ps, state, frames) -> dict:
    """The frames goal constraints may name: fixed frames, objects and their subframes
    in the scene's state and in the request's start state (``_moveit_goals.goal_frames``)."""
    from ._moveit import _Frames
    from ._moveit_goals import goal_frames

    sframes = _Frames(sdoc, model, ps.state)
    sframes.named = dict(ps.frames)
    return goal_frames(ps.frames, [(sdoc, ps.state, sframes), (rdoc, state, frames)])


def _group_joints(req, srdf_obj, full, rfile) -> list[str]:
    """The planning group's joints: the SRDF group of the request, or every DoF joint."""
    if not req.group:
        return [j for j in full.dof_joints if not full.joint_by_name[j].virtual]
    if srdf_obj is None:
        raise SceneError(
            f"the request plans for group '{req.group}' but no SRDF was given",
            file=rfile,
            element="group_name",
            hint="pass the robot's SRDF",
        )
    try:
        return srdf_obj.group_joints(req.group, full)
    except CspaceError as exc:
        raise exc.relocate(file=rfile, element="group_name", kind=SceneError) from None


def _goal(rdoc, req, goal, *, srdf_obj, full, checker, state, joints, named):
    """``(goal, tolerance)``: a group state by name, a pose goal (``_moveit_goals``),
    or the request's joint constraints."""
    from ._moveit_goals import goal_from_moveit

    rfile, spec, group_set = rdoc.file, checker.spec, set(joints)
    if goal is not None:
        goal_values, tol = _state(rdoc, srdf_obj, req.group, goal, "goal"), None
    else:
        goal_obj = goal_from_moveit(req.goals, full, checker.group.joints, state.joints, rfile,
                                    frames=named)  # fmt: skip
        if goal_obj is not None:  # pose goals and alternatives
            return goal_obj, None
        if len(req.goals) > 1:
            raise SceneError(
                f"{len(req.goals)} alternative goal_constraints are not supported",
                file=rfile,
                element="goal_constraints",
                hint="keep one goal constraint set per request",
            )
        g = req.goals[0]
        outside = [n for n in g.values if n not in group_set]
        if outside:
            raise SceneError(
                f"goal constrains joint(s) {', '.join(outside)} outside group '{req.group}'",
                file=rfile,
                element="goal_constraints[0].joint_constraints",
                hint="constrain the group's joints only",
            )
        goal_values = g.values
        tol = min(min(b, a) for n, (b, a) in g.tolerances.items() if n in group_set)
    where = "goal_constraints[0].joint_constraints"
    return _group_config(goal_values, joints, spec, "the goal", rfile, where), tol


def _request_planner(req) -> PlannerSettings:
    """Planner defaults from the request: its ``planner_id`` and ``allowed_planning_time``
    when they name a registered planner and a positive time."""
    from ..planning import PLANNERS

    planner = PlannerSettings()
    if req.planner_id and req.planner_id.split("kConfigDefault")[0] in PLANNERS:
        planner.name = req.planner_id.split("kConfigDefault")[0]
    if req.allowed_planning_time and req.allowed_planning_time > 0:
        planner.time = float(req.allowed_planning_time)
    return planner


def _state(doc, srdf, group, name, what):
    """The values of SRDF group state ``name`` (the request's ``what``: start or goal)."""
    if srdf is None or group is None:
        raise doc.fail(
            what,
            f"{what} '{name}' names a group state, but there is no SRDF group",
            "pass the robot's SRDF and a request with group_name",
        )
    try:
        return srdf.state(group, name)
    except CspaceError as exc:
        raise exc.relocate(file=doc.file, element=what, kind=SceneError) from None


def load_moveit_block(
    data: dict, file: str, base: Path, cache: ModelCache, resolution, self_collision=None
) -> Scene:
    """A scene file whose ``moveit:`` block names the MoveIt files (paths relative to it).

    The file may also say ``self_collision: auto`` (or true/false), and
    ``moveit.virtual_joint: from_srdf`` (the default), ``none`` or a mapping.
    """
    doc = Doc(file)
    block = doc.mapping(data["moveit"], "moveit")
    doc.keys(block, MOVEIT_KEYS, "moveit", required=("scene", "request", "urdf"))
    paths = {
        k: base / doc.text(block[k], join("moveit", k))
        for k in ("scene", "request", "urdf", "srdf")
        if k in block
    }
    roots = [
        base / doc.text(r, f"moveit.package_roots[{i}]")
        for i, r in enumerate(doc.sequence(block.get("package_roots", []), "moveit.package_roots"))
    ]
    if "workspace" in data:
        raise doc.fail(
            "workspace",
            "the workspace comes from the MoveIt request (workspace_parameters)",
            "remove the key from the scene file",
        )
    sc = data.get("self_collision", True)
    if sc not in (True, False, "auto"):
        raise doc.fail(
            "self_collision",
            f"self_collision {sc!r}: a MoveIt problem takes true, false or auto",
            "the SRDF and the scene's ACM give the pairs; auto adds the sampled ones",
        )
    if self_collision is not None:
        sc = {"auto": "auto", "on": True, "off": False}[self_collision]
    vj = block.get("virtual_joint", "from_srdf")
    if vj != "from_srdf":
        vj = virtual_joint_setting(doc, vj, None)
    planner = planner_settings(doc, data.get("planner")) if "planner" in data else None
    scene = load_moveit_problem(
        paths["scene"],
        paths["request"],
        urdf=paths["urdf"],
        srdf=paths.get("srdf"),
        package_roots=roots,
        cache=cache,
        planner=planner,
        start=doc.text(block["start"], "moveit.start") if "start" in block else None,
        goal=doc.text(block["goal"], "moveit.goal") if "goal" in block else None,
        resolution=resolution or (planner.resolution if planner else None),
        expect=expectations(doc, data.get("expect", {}), "expect"),
        name=str(data.get("name", Path(file).stem)),
        self_collision=sc,
        virtual_joint=vj if vj is not None else "none",
    )
    scene.file = file
    return scene
