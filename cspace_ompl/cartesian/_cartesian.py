""":func:`cartesian_path`: a straight (or screw) move of a link, tracked by IK.

The stages, each of which may cut the path short (the earliest cut wins and names
the stop reason):

1. the waypoints are resolved to root-frame tool poses and joined by a
   :class:`~._line.CartesianLine`, cut into steps of at most ``max_step`` metres and
   ``max_rotation_step`` radians;
2. :class:`~._track.Tracker` follows it, one IK solve per step seeded by the
   previous configuration (``"ik"``, ``"jump"``, ``"joint_limit"``);
3. every edge is re-checked for collisions at ``validate``'s density
   (``"collision"``);
4. MoveIt 2's jump thresholds are applied to the remaining path (``"jump"``).

The fraction is MoveIt's: with ``n`` waypoints, the line parameter ``s ∈ [0, n]``
of the last state kept, over ``n``.
"""

from __future__ import annotations

import contextlib
import math
import threading
import time as _time
import weakref
from dataclasses import dataclass

import numpy as np

from .._ranges import check_step
from ..errors import InputError
from ..ik._solve import IkSolver
from ..ik._target import AXES, PoseTarget
from ._checks import absolute_jump, first_colliding_edge, relative_jump
from ._line import CartesianLine
from ._result import CartesianResult
from ._track import Tracker
from ._waypoints import resolve_waypoints

__all__ = ["MIN_STEPS_FOR_JUMP_THRESHOLD", "ROTATION_STEP_PER_METRE", "cartesian_path"]

#: MoveIt 2's ``MaxEEFStep(step)``: 3.5 rad of rotation per metre of translation step
#: (2 degrees per centimetre), the default ``max_rotation_step``.
ROTATION_STEP_PER_METRE = 3.5
#: MoveIt 2 cuts every segment into at least this many steps when the relative jump
#: threshold is on (fewer steps make the mean step meaningless).
MIN_STEPS_FOR_JUMP_THRESHOLD = 10
#: Fractions of the tolerances a configuration on the path (``STATE``) and the
#: joint-space midpoint of each step (``MIDPOINT``) must meet: the error along a
#: step is nearly parabolic, largest near its middle.
STATE, MIDPOINT = 0.1, 0.5


#: One IkSolver per (checker, thread), re-aimed with ``set_target``: building one costs
#: more than tracking a short line (chains, layout and limit margins).
_SOLVERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _solver(checker, target: PoseTarget) -> IkSolver:
    per = _SOLVERS.setdefault(checker, {})
    key = threading.get_ident()
    solver = per.get(key)
    if solver is None:
        solver = per[key] = IkSolver(checker, target)
    else:
        solver.set_target(target)
    return solver


def _as_checker(robot):
    from ..collision import RobotChecker
    from ..robot._group import JointGroup
    from ..robot._model import RobotModel

    if isinstance(robot, RobotModel):
        return RobotChecker(robot)
    if isinstance(robot, JointGroup):
        return RobotChecker(robot.model, joints=robot)
    if callable(getattr(robot, "is_valid_batch", None)) and hasattr(robot, "group"):
        return robot
    raise InputError(
        f"cartesian_path() takes a RobotChecker, a RobotModel or a JointGroup, got "
        f"{type(robot).__name__}",
        hint="build one with co.RobotChecker(co.load_robot(...), world)",
    )


def _threshold(value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{what} {value!r} is not a number", hint="give a number >= 0 (0: off)")
    x = float(value)
    if not (math.isfinite(x) and x >= 0):
        raise InputError(f"{what} {value!r} must be finite and >= 0", hint="0 disables it")
    return x


def _orientation_mode(orientation_tolerance, free_axis, position_only):
    """``(angle tolerance, free axis, position only)`` from a scalar or per-axis tolerance
    (an axis at π or more is free; two free axes leave the position only)."""
    tol = np.asarray(orientation_tolerance, dtype=float)
    if tol.shape not in ((), (3,)) or not np.all(tol > 0) or np.any(np.isnan(tol)):
        raise InputError(
            f"orientation_tolerance {orientation_tolerance!r} must be one angle > 0 or three "
            "[rx, ry, rz]"
        )
    if free_axis is not None and free_axis not in AXES:
        raise InputError(f"free_axis {free_axis!r} is not one of x, y, z")
    if tol.shape == ():
        return float(tol), free_axis, bool(position_only)
    wide = [a for a, t in zip("xyz", tol) if t >= np.pi]
    if len(wide) >= 2:
        return float(np.min(tol)), None, True
    if len(wide) == 1:
        free_axis = wide[0]
    return float(min(t for a, t in zip("xyz", tol) if a not in wide)), free_axis, position_only


def _frame_pose(checker, frame, q_full) -> np.ndarray:
    model = checker.model
    if frame in (None, "", "world", "/world", model.root):
        return np.eye(4)
    if frame not in model.links:
        raise InputError(
            f"frame '{frame}' is not a link of robot '{model.name}'",
            hint=f"use the root ('{model.root}') or one of: {', '.join(sorted(model.links))}",
        )
    return checker.kin.link_pose(q_full, frame)


def cartesian_path(
    checker,
    start,
    waypoints,
    *,
    link: str,
    offset=None,
    frame: str | None = None,
    interpolation: str = "linear",
    max_step: float = 0.005,
    max_rotation_step: float | None = None,
    position_tolerance: float = 1e-3,
    orientation_tolerance=0.01,
    free_axis: str | None = None,
    position_only: bool = False,
    jump_threshold: float = 0.0,
    revolute_jump_threshold: float = 0.0,
    prismatic_jump_threshold: float = 0.0,
    max_joint_rate: float = 20.0,
    avoid_collisions: bool = True,
    joint_step: float = 0.005,
) -> CartesianResult:
    """Move the tool of ``link`` through ``waypoints`` on straight lines (or screws).

    Parameters
    ----------
    checker : RobotChecker, RobotModel or JointGroup
        The robot, its group and its obstacles (a model gets a checker with
        self-collision only).
    start : array_like, shape (d,)
        The group's start configuration.
    waypoints : sequence
        Poses (4×4, or ``[x, y, z, qx, qy, qz, qw]``), positions ``[x, y, z]`` (the
        orientation held) or :class:`Delta` moves, in ``frame``
        (see :mod:`cspace_ompl.cartesian._waypoints`).
    link : str
        The link to move; its tool is the link frame times ``offset``.
    offset : array_like, shape (3,) or (4, 4), optional
        The tool point (or frame) in the link frame.
    frame : str, optional
        A link the absolute waypoints are given in, posed at ``start`` (default:
        the root/world frame).
    interpolation : {"linear", "screw"}
        A straight line with SLERP (MoveIt's), or a constant twist (MPlib's screw).
    max_step, max_rotation_step : float
        The largest step of the tool (m) and of its rotation (rad) between states;
        ``max_rotation_step`` defaults to ``3.5 × max_step`` (MoveIt 2's
        ``MaxEEFStep``).
    position_tolerance, orientation_tolerance : float
        The bound on the tool error along the path (m, rad): every state meets a
        tenth of it and the midpoint of every step half of it.
        ``orientation_tolerance`` may be per axis ``[rx, ry, rz]``: an axis at π or
        more is free (as a MoveIt orientation tolerance), otherwise the smallest
        bounds the angle.
    free_axis : {"x", "y", "z"}, optional
        Rotation about this tool axis is free (its direction follows the SLERP).
    position_only : bool
        Only the tool point follows the line.
    jump_threshold : float
        MoveIt 2's relative threshold: cut before a step longer than this factor
        times the mean step (0 disables it); every segment then has at least 10 steps.
    revolute_jump_threshold, prismatic_jump_threshold : float
        MoveIt 2's absolute thresholds (rad, m; 0 disables), on the true metric:
        a continuous joint crossing ±π moves by its short arc.
    max_joint_rate : float
        The joints may move at most this many rad (or m) per metre of tool travel
        (a tool rotation counts as ``max_step / max_rotation_step`` metres per
        radian: 20 rad/m is 0.1 rad per 5 mm step, 5.7 rad per radian of tool
        rotation); faster is a jump, even when continuous (the wrist spinning by a
        singularity), and stops the path with ``"jump"``.
    avoid_collisions : bool
        Check every edge at ``validate``'s density (``joint_step`` and the
        checker's resolution) and stop before the first one in collision.

    Returns
    -------
    CartesianResult
        ``solved`` when the whole motion was followed (``fraction == 1``); otherwise
        the valid prefix, ``approximate``, with ``stop_reason``.
    """
    t0 = _time.perf_counter()
    checker = _as_checker(checker)
    # the scene may not change while the line is tracked (see World.pinned); the
    # result records it, and its trajectory() refuses to re-check against a later one
    pin = getattr(checker, "pinned", None)
    with pin("cartesian_path()") if callable(pin) else contextlib.nullcontext():
        stamp = getattr(checker, "scene_version", None)
        spec = checker.spec
        q0 = spec.check_config(start, "start")
        opt = _settings(
            max_step=max_step,
            max_rotation_step=max_rotation_step,
            position_tolerance=position_tolerance,
            orientation_tolerance=orientation_tolerance,
            free_axis=free_axis,
            position_only=position_only,
            jump_threshold=jump_threshold,
            revolute_jump_threshold=revolute_jump_threshold,
            prismatic_jump_threshold=prismatic_jump_threshold,
            max_joint_rate=max_joint_rate,
        )
        target = PoseTarget(
            link,
            np.zeros(3),
            None if opt.position_only else np.array([0.0, 0.0, 0.0, 1.0]),
            position_tolerance=opt.tol_p,  # LM stops at 1% of it; the tracker accepts STATE
            orientation_tolerance=opt.tol_o,
            free_axis=None if opt.position_only else opt.free_axis,
            offset=offset,
        )
        solver = _solver(checker, target)
        q0_full = checker.group.full_from_group(q0)
        start_pose = solver.tool_pose(q0_full)
        poses = resolve_waypoints(waypoints, start_pose, _frame_pose(checker, frame, q0_full))
        line = CartesianLine(poses, interpolation)
        checks0 = checker.state_checks
        if avoid_collisions and not checker.is_valid(q0):
            Q, s, reason, solves = q0[None], np.zeros(1), "collision", 0
        else:
            Q, s, reason, solves = _track_and_cut(checker, solver, line, q0_full, opt,
                                                  avoid_collisions, joint_step)  # fmt: skip
        fraction = float(s[-1]) / line.n_segments
        if fraction >= 1.0 - 1e-12:
            fraction, reason = 1.0, None
        _, ep, eo = solver.solve_pose(checker.group.full_from_group(Q[-1]), poses[-1], max_iter=0)
        pose_error = {"position": float(ep), "orientation": float(eo)}
        solved = reason is None
        total = _time.perf_counter() - t0
        return CartesianResult(
            solved=solved,
            approximate=not solved and len(Q) > 1,
            status="Cartesian path complete" if solved else f"Cartesian path stopped ({reason})",
            path=Q,
            columns=spec.columns,
            length=spec.length(Q),
            plan_time_s=total,
            simplify_time_s=0.0,
            total_time_s=total,
            validity_checks=checker.state_checks - checks0,
            motion_checks=max(0, len(Q) - 1) if avoid_collisions else 0,
            planner="cartesian",
            metric="wrapped",
            seed=None,
            spec=spec,
            extra={
                "checker": checker,
                "pose_error": pose_error,
                "ik_solves": solves,
                **({} if stamp is None else {"world_version": stamp[0], "scene_version": stamp}),
            },
            fraction=fraction,
            stop_reason=reason,
            link=link,
            tool=target.tool,
            line=line,
            s=np.asarray(s, dtype=float),
            pose_error=pose_error,
        )


@dataclass(frozen=True)
class _Settings:
    """The checked numbers of one :func:`cartesian_path` call."""

    max_step: float
    max_rot: float
    tol_p: float
    tol_o: float
    free_axis: str | None
    position_only: bool
    jump: float
    revolute: float
    prismatic: float
    rate: float


def _settings(*, max_step, max_rotation_step, position_tolerance, orientation_tolerance,
              free_axis, position_only, jump_threshold, revolute_jump_threshold,
              prismatic_jump_threshold, max_joint_rate) -> _Settings:  # fmt: skip
    step = check_step(max_step, "max_step", floor=1e-5, unit=" m")
    if max_rotation_step is None:
        max_rotation_step = ROTATION_STEP_PER_METRE * step
    tol_o, free_axis, position_only = _orientation_mode(
        orientation_tolerance, free_axis, position_only
    )
    return _Settings(
        max_step=step,
        max_rot=check_step(max_rotation_step, "max_rotation_step", floor=1e-5, unit=" rad"),
        tol_p=check_step(position_tolerance, "position_tolerance", floor=1e-7, unit=" m"),
        tol_o=tol_o,
        free_axis=free_axis,
        position_only=position_only,
        jump=_threshold(jump_threshold, "jump_threshold"),
        revolute=_threshold(revolute_jump_threshold, "revolute_jump_threshold"),
        prismatic=_threshold(prismatic_jump_threshold, "prismatic_jump_threshold"),
        rate=check_step(max_joint_rate, "max_joint_rate", floor=1e-3),
    )


def _track_and_cut(checker, solver, line, q0_full, opt: _Settings, avoid_collisions: bool,
                   joint_step: float):  # fmt: skip
    """Stages 2-4: ``(Q (N, d) wrapped, s (N,), stop reason, IK solves)``; each cut keeps
    the states before the first failure, so the last cut names the reason."""
    spec = checker.spec
    steps = line.steps(opt.max_step, opt.max_rot,
                       MIN_STEPS_FOR_JUMP_THRESHOLD if opt.jump > 0 else 1)  # fmt: skip
    tracker = Tracker(
        solver,
        step_position=STATE * opt.tol_p,
        step_orientation=STATE * opt.tol_o,
        mid_position=MIDPOINT * opt.tol_p,
        mid_orientation=MIDPOINT * opt.tol_o,
        max_joint_rate=opt.rate,
        rotation_scale=opt.max_step / opt.max_rot,
    )
    track = tracker.run(q0_full, line, steps)
    Q, s, reason = np.atleast_2d(spec.wrap(track.q)), track.s, track.stop_reason
    if avoid_collisions:
        i = first_colliding_edge(checker, Q, joint_step)
        if i is not None:
            Q, s, reason = Q[: i + 1], s[: i + 1], "collision"
    jumps = (
        relative_jump(spec, Q, opt.jump),
        absolute_jump(spec, checker.model, Q, opt.revolute, opt.prismatic),
    )
    cuts = [j for j in jumps if j is not None]
    if cuts:
        j = min(cuts)
        Q, s, reason = Q[:j], s[:j], "jump"
    return Q, s, reason, track.solves
