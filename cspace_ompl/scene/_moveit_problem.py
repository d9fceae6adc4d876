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

import numpy as np

from ..errors import CspaceError, SceneError
from ._fields import as_list, as_mapping, as_str, check_keys, join
from ._scene import ModelCache, PlannerSettings, Query, Scene, _expect, _make_checker, _planner

__all__ = ["load_moveit_block", "load_moveit_problem"]

MOVEIT_KEYS = ("scene", "request", "urdf", "srdf", "package_roots", "start", "goal")


def _group_config(values: dict, joints: list[str], spec, what: str, file, element) -> np.ndarray:
    missing = [j for j in joints if j not in values]
    if missing:
        raise SceneError(
            f"{what} gives no value for {', '.join(missing)}",
            file=file,
            element=element,
            hint="give every joint of the planning group",
        )
    out = []
    for comp in spec.components:
        v = values[comp.name]
        out.extend(np.atleast_1d(np.asarray(v, dtype=float)).tolist())
    return np.array(out)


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
) -> Scene:
    """Load a MoveIt problem.

    Parameters
    ----------
    scene_file, request_file : path
        The PlanningScene and MotionPlanRequest YAML files.
    urdf, srdf : path
        The robot; the SRDF maps the request's group to joints.
    package_roots : sequence of paths
    cache : ModelCache, optional
    planner : PlannerSettings, optional
        Defaults: the request's ``planner_id`` and ``allowed_planning_time`` when
        they name a registered planner and a positive time.
    start, goal : str, optional
        SRDF group-state names replacing the request's start or goal.
    """
    from ._moveit import load_motion_plan_request, load_planning_scene

    cache = cache if cache is not None else ModelCache()
    model = cache.model(Path(urdf), package_roots=[Path(p) for p in package_roots])
    srdf_obj = cache.srdf(Path(srdf)) if srdf is not None else None
    ps = load_planning_scene(scene_file, model=model)
    req = load_motion_plan_request(request_file)
    rfile = str(request_file)
    if req.group:
        if srdf_obj is None:
            raise SceneError(
                f"the request plans for group '{req.group}' but no SRDF was given",
                file=rfile,
                element="group_name",
                hint="pass the robot's SRDF",
            )
        try:
            joints = srdf_obj.group_joints(req.group, model)
        except CspaceError as exc:
            raise SceneError(exc.message, file=rfile, element="group_name", hint=exc.hint) from None
    else:
        joints = list(model.dof_joints)
    for key, values in (("robot_state.joint_state", ps.joint_state),):
        unknown = [n for n in values if n not in model.joint_by_name]
        if unknown:
            raise SceneError(
                f"joint(s) {', '.join(unknown)} not in the robot",
                file=str(scene_file),
                element=key,
                hint="check the robot model",
            )
    unknown = [n for n in req.start if n not in model.joint_by_name]
    if unknown:
        raise SceneError(
            f"start_state names joint(s) {', '.join(unknown)}, which the robot lacks",
            file=rfile,
            element="start_state.joint_state.name",
            hint="check the request against the URDF",
        )
    state = dict(ps.joint_state)
    state.update(req.start)
    group_set = set(joints)
    fixed = {n: v for n, v in state.items() if n not in group_set and n in model.dof_joints}
    checker = _make_checker(
        model,
        ps.obstacles,
        str(scene_file),
        joints=joints,
        fixed=fixed,
        srdf=srdf_obj,
        acm=ps.allowed,
        self_collision=True,
        padding=0.0,
        obstacle_padding=0.0,
        resolution=resolution,
    )
    spec = checker.spec
    if start is not None:
        start_values = _state(srdf_obj, req.group, start, rfile, "start")
    else:
        start_values = state
    q_start = _group_config(
        start_values, joints, spec, "the start state", rfile, "start_state.joint_state"
    )
    from ._moveit_goals import goal_from_moveit

    goal_obj = None  # pose goals and alternatives (scene/_moveit_goals.py)
    if goal is None:
        goal_obj = goal_from_moveit(req.goals, model, checker.group.joints, state, rfile)
    if goal is not None:
        goal_values = _state(srdf_obj, req.group, goal, rfile, "goal")
        tol = None
    elif goal_obj is not None:
        goal_values, tol = None, None
    else:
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
    q_goal = goal_obj
    if goal_values is not None:
        q_goal = _group_config(
            goal_values, joints, spec, "the goal", rfile, "goal_constraints[0].joint_constraints"
        )
    if planner is None:
        from ..planning import PLANNERS

        planner = PlannerSettings()
        if req.planner_id and req.planner_id.split("kConfigDefault")[0] in PLANNERS:
            planner.name = req.planner_id.split("kConfigDefault")[0]
        if req.allowed_planning_time and req.allowed_planning_time > 0:
            planner.time = float(req.allowed_planning_time)
    label = name or Path(request_file).stem.replace(".request", "")
    query = Query(label, q_start, q_goal, tol, {})
    if req.path_constraints is not None:  # scene/_moveit_goals.py
        from ._moveit_goals import path_constraint_from_moveit

        query.path_constraint = path_constraint_from_moveit(req.path_constraints, model, rfile)
    scene = Scene(
        str(scene_file), label, model, checker, [query], planner, dict(expect or {}), srdf_obj
    )
    query.scene = scene
    return scene


def _state(srdf, group, name, file, what):
    if srdf is None or group is None:
        raise SceneError(
            f"{what} '{name}' names a group state, but there is no SRDF group",
            file=file,
            element=what,
            hint="pass the robot's SRDF and a request with group_name",
        )
    try:
        return srdf.state(group, name)
    except CspaceError as exc:
        raise SceneError(exc.message, file=file, element=what, hint=exc.hint) from None


def load_moveit_block(data: dict, file: str, base: Path, cache: ModelCache, resolution) -> Scene:
    """A scene file whose ``moveit:`` block names the MoveIt files (paths relative to it)."""
    block = as_mapping(data["moveit"], "moveit", file)
    check_keys(block, MOVEIT_KEYS, "moveit", file, required=("scene", "request", "urdf"))
    paths = {
        k: base / as_str(block[k], join("moveit", k), file)
        for k in ("scene", "request", "urdf", "srdf")
        if k in block
    }
    roots = [
        base / as_str(r, f"moveit.package_roots[{i}]", file)
        for i, r in enumerate(as_list(block.get("package_roots", []), "moveit.package_roots", file))
    ]
    planner = _planner(data.get("planner"), file) if "planner" in data else None
    scene = load_moveit_problem(
        paths["scene"],
        paths["request"],
        urdf=paths["urdf"],
        srdf=paths.get("srdf"),
        package_roots=roots,
        cache=cache,
        planner=planner,
        start=as_str(block["start"], "moveit.start", file) if "start" in block else None,
        goal=as_str(block["goal"], "moveit.goal", file) if "goal" in block else None,
        resolution=resolution or (planner.resolution if planner else None),
        expect=_expect(data.get("expect", {}), "expect", file),
        name=str(data.get("name", Path(file).stem)),
    )
    scene.file = file
    if "self_collision" in data or "workspace" in data:
        raise SceneError(
            "self_collision and workspace come from the MoveIt files",
            file=file,
            element="self_collision" if "self_collision" in data else "workspace",
            hint="remove the key from the scene file",
        )
    return scene
