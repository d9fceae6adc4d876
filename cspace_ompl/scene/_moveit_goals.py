"""MoveIt ``goal_constraints`` with position and orientation constraints, as plan() goals.

Reading happens in two steps, because the request file is read before the robot
is known: :func:`constraint_set` checks one ``Constraints`` message and keeps it
as a :class:`ConstraintSet`; :func:`goal_from_moveit` binds the request's goals to
the robot and returns a goal object for :func:`~cspace_ompl.plan`.

=========================== ==========================================================
message part                becomes
=========================== ==========================================================
``position_constraints[]``  the point ``T_link · target_point_offset`` must lie in the
                            union of ``constraint_region.primitives`` (box ``[x, y, z]``,
                            sphere ``[r]``, cylinder ``[height, radius]``, axis z) posed
                            by ``primitive_poses`` in ``header.frame_id``
``orientation_constraints`` ``D = R_tᵀ R_link`` with ``R_t`` = ``orientation`` in the
                            header frame; each component of D's XYZ Euler angles
                            (``parameterization: 0``, the default, and MoveIt 1) or of
                            its rotation vector (``1``) within
                            ``absolute_{x,y,z}_axis_tolerance``
``joint_constraints``       ``position − below ≤ q ≤ position + above``
several ``goal_constraints`` alternatives: meeting any one solves the request
``visibility_constraints``  refused (a clear error)
``path_constraints``        a :class:`~cspace_ompl.planning.PathConstraint` (one
                            orientation and/or one thin box or small sphere, see
                            :func:`path_constraint_from_moveit`)
=========================== ==========================================================

``header.frame_id`` may be ``""``, ``world``, ``/world``, the root link, any
robot link, a ``fixed_frame_transforms`` child, a collision object's id or one of
its subframes (``id/name``), world or attached (:func:`goal_frames`). A link
frame is evaluated at each state (it may move with the group); fixed frames and
world objects are static; an attached object and its subframes move with their
link, so they are evaluated at each state like that link's frame. Each
constraint is rewritten, exactly, into its frame's link (or the root): region
poses ``P → T·P`` and target orientation ``R_q → R_T·R_q``, with ``T`` the
frame's pose in that link.
Vectors may be mappings ``{x, y, z}`` or lists ``[x, y, z]``.

IK aims at the centre of the first primitive of the first position constraint,
with the orientation of an orientation constraint on the same link and frame;
every constraint is then checked exactly on the goal samples and on the last
state of the path.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import CspaceError, SceneError
from ..topology import quaternion_normalize

__all__ = [
    "ConstraintSet",
    "GoalFrame",
    "constraint_set",
    "goal_frames",
    "goal_from_moveit",
    "path_constraint_from_moveit",
]

_ROOT_FRAMES = ("", "world", "/world")
_POSITION_KEYS = (
    "header link_name target_point_offset constraint_region weight".split()
)  # fmt: skip
_ORIENTATION_KEYS = tuple(
    "header orientation link_name absolute_x_axis_tolerance absolute_y_axis_tolerance "
    "absolute_z_axis_tolerance parameterization weight".split()
)
_REGION_KEYS = ("primitives", "primitive_poses", "meshes", "mesh_poses")
_KINDS = {1: "box", 2: "sphere", 3: "cylinder"}
_DIMS = {"box": 3, "sphere": 1, "cylinder": 2}
_PARAMETERIZATION = {0: "xyz_euler", 1: "rotation_vector"}


@dataclass
class PositionConstraint:
    link: str
    frame: str
    offset: np.ndarray  # (3,) in the link frame
    region: list  # [(kind, dims, pose 4x4 in frame)]
    where: str


@dataclass
class OrientationConstraint:
    link: str
    frame: str
    quaternion: np.ndarray  # (4,) x, y, z, w, in the frame
    tolerances: np.ndarray  # (3,)
    parameterization: str
    where: str


@dataclass
class ConstraintSet:
    """One ``goal_constraints`` entry with position/orientation constraints (unbound)."""

    where: str
    joints: Any  # the reader's JointGoal (values, tolerances), possibly empty
    positions: list = field(default_factory=list)
    orientations: list = field(default_factory=list)


def _frame(doc, c: Mapping, where: str) -> str:
    header = doc.mapping(c.get("header"), f"{where}.header", ("frame_id", "stamp", "seq"))
    f = header.get("frame_id", "")
    return "" if f is None else doc.text(f, f"{where}.header.frame_id").lstrip("/")


def _region_primitive(doc, v, where: str) -> tuple[str, tuple]:
    p = doc.mapping(v, where, ("type", "dimensions", "polygon"))
    t = p.get("type")
    kind = t.strip().lower() if isinstance(t, str) else None
    if isinstance(t, int) and not isinstance(t, bool):
        kind = _KINDS.get(t)
    if kind not in _DIMS:
        raise doc.fail(
            f"{where}.type",
            f"constraint region primitive {t!r} is not supported",
            "use BOX (1), SPHERE (2) or CYLINDER (3)",
        )
    dims = doc.items(p, "dimensions", where)
    if len(dims) != _DIMS[kind]:
        raise doc.fail(
            f"{where}.dimensions",
            f"a {kind} needs {_DIMS[kind]} dimension(s), got {len(dims)}",
            "box [x, y, z], sphere [radius], cylinder [height, radius]",
        )
    return kind, tuple(
        doc.number(x, f"{where}.dimensions[{i}]", positive=True) for i, x in enumerate(dims)
    )


def _position(doc, v, where: str) -> PositionConstraint:
    c = doc.mapping(v, where, _POSITION_KEYS)
    if c.get("link_name") is None:
        raise doc.fail(where, "'link_name' is missing", "add link_name: <the link to place>")
    link = doc.text(c["link_name"], f"{where}.link_name")
    off = c.get("target_point_offset")
    offset = (
        np.zeros(3)
        if off is None
        else np.array(doc.vector(off, "xyz", f"{where}.target_point_offset"))
    )
    region = doc.mapping(c.get("constraint_region"), f"{where}.constraint_region", _REGION_KEYS)
    rw = f"{where}.constraint_region"
    if doc.items(region, "meshes", rw):
        raise doc.fail(f"{rw}.meshes", "mesh constraint regions are not supported",
                       "use box, sphere or cylinder primitives")  # fmt: skip
    prims = doc.items(region, "primitives", rw)
    poses = doc.items(region, "primitive_poses", rw)
    if not prims:
        raise doc.fail(f"{rw}.primitives", "the constraint region is empty",
                       "give primitives and primitive_poses, e.g. a small sphere")  # fmt: skip
    if len(poses) != len(prims):
        raise doc.fail(f"{rw}.primitive_poses",
                       f"{len(prims)} primitives but {len(poses)} primitive_poses",
                       "give one pose per primitive")  # fmt: skip
    shapes = [
        (*_region_primitive(doc, p, f"{rw}.primitives[{i}]"),
         doc.pose(poses[i], f"{rw}.primitive_poses[{i}]"))
        for i, p in enumerate(prims)
    ]  # fmt: skip
    if c.get("weight") is not None:
        doc.number(c["weight"], f"{where}.weight")
    return PositionConstraint(link, _frame(doc, c, where), offset, shapes, where)


def _orientation(doc, v, where: str) -> OrientationConstraint:
    c = doc.mapping(v, where, _ORIENTATION_KEYS)
    if c.get("link_name") is None:
        raise doc.fail(where, "'link_name' is missing", "add link_name: <the link to turn>")
    link = doc.text(c["link_name"], f"{where}.link_name")
    if c.get("orientation") is None:
        raise doc.fail(where, "'orientation' is missing", "add orientation: [x, y, z, w]")
    q = np.array(doc.vector(c["orientation"], "xyzw", f"{where}.orientation", required="w"))
    if not np.any(q):
        raise doc.fail(f"{where}.orientation", "the zero quaternion is not a rotation",
                       "give a unit quaternion (x, y, z, w)")  # fmt: skip
    tols = []
    for axis in "xyz":
        k = f"absolute_{axis}_axis_tolerance"
        if c.get(k) is None:
            raise doc.fail(where, f"'{k}' is missing", f"add {k}: <radians>")
        tols.append(doc.number(c[k], f"{where}.{k}", positive=True))
    par = c.get("parameterization", 0)
    if isinstance(par, bool) or not isinstance(par, int) or par not in _PARAMETERIZATION:
        raise doc.fail(f"{where}.parameterization", f"unknown parameterization {par!r}",
                       "use 0 (XYZ Euler angles) or 1 (rotation vector)")  # fmt: skip
    if c.get("weight") is not None:
        doc.number(c["weight"], f"{where}.weight")
    return OrientationConstraint(
        link, _frame(doc, c, where), quaternion_normalize(q), np.array(tols),
        _PARAMETERIZATION[par], where,
    )  # fmt: skip


def constraint_set(doc, c: Mapping, where: str, joints) -> ConstraintSet:
    """Check one ``Constraints`` message that has pose constraints (``doc``: the reader's
    checked-access helper, ``joints``: its joint part already read)."""
    vis = doc.items(c, "visibility_constraints", where)
    if vis:
        raise doc.fail(
            f"{where}.visibility_constraints",
            "visibility constraints are not supported",
            "remove them; give position, orientation or joint constraints",
        )
    out = ConstraintSet(where, joints)
    for i, p in enumerate(doc.items(c, "position_constraints", where)):
        out.positions.append(_position(doc, p, f"{where}.position_constraints[{i}]"))
    for i, o in enumerate(doc.items(c, "orientation_constraints", where)):
        out.orientations.append(_orientation(doc, o, f"{where}.orientation_constraints[{i}]"))
    return out


# -- binding to the robot -----------------------------------------------------------------
def _region_violation(shapes, p_frame: np.ndarray) -> float:
    """0 inside the union of the primitives, else the distance to the nearest one."""
    best = np.inf
    for kind, dims, pose in shapes:
        local = pose[:3, :3].T @ (p_frame - pose[:3, 3])
        if kind == "box":
            out = np.maximum(np.abs(local) - 0.5 * np.asarray(dims), 0.0)
            d = float(np.linalg.norm(out))
        elif kind == "sphere":
            d = max(0.0, float(np.linalg.norm(local)) - dims[0])
        else:  # cylinder [height, radius], axis z
            dz = max(0.0, abs(local[2]) - 0.5 * dims[0])
            dr = max(0.0, float(np.linalg.norm(local[:2])) - dims[1])
            d = float(np.hypot(dz, dr))
        best = min(best, d)
    return best


def _axis_violation(orient: OrientationConstraint, r_link: np.ndarray, r_frame: np.ndarray):
    from ..ik._target import axis_errors
    from ..topology import matrix_from_quaternion

    r_t = r_frame @ matrix_from_quaternion(orient.quaternion)
    e = axis_errors(r_t.T @ r_link, orient.parameterization)
    return float(np.sum(np.maximum(np.abs(e) - orient.tolerances, 0.0)))


@dataclass(frozen=True)
class GoalFrame:
    """A named frame a constraint may be given in: ``pose`` (4, 4) relative to the
    robot link ``link`` (moves with it), or to the root when ``link`` is None."""

    link: str | None
    pose: np.ndarray


def goal_frames(named: Mapping, sources=()) -> dict[str, GoalFrame]:
    """Named frames for goal and path constraints.

    Parameters
    ----------
    named : mapping of str to ndarray (4, 4)
        The planning scene's static frames in the root frame
        (:attr:`MoveItScene.frames`: fixed frames, world object ids and subframes).
    sources : sequence of (doc, RobotState, frames)
        Where attached objects come from (the scene's and the request's robot
        state), with the reader's document (for key paths) and the ``_Frames``
        resolving their header frames at that state. Each object id and subframe
        ``id/name`` becomes a frame fixed to its ``link_name``.
    """
    from ._fields import join as _at
    from ._moveit_keys import ATTACHED_KEYS as _ATTACHED_KEYS
    from ._moveit_keys import OBJECT_KEYS as _OBJECT_KEYS

    out = {name: GoalFrame(None, np.asarray(t, dtype=float)) for name, t in named.items()}
    for doc, state, frames in sources:
        for where, v in () if state is None else state.attached:
            a = doc.mapping(v, where, _ATTACHED_KEYS)
            link = doc.text(a.get("link_name") or "", _at(where, "link_name"))
            ow = _at(where, "object")
            obj = doc.mapping(a.get("object"), ow, _OBJECT_KEYS)
            oid = doc.text(obj.get("id") or "", _at(ow, "id"))
            frame = doc.sub(obj, "header", ow).get("frame_id") or link
            base = frames.pose(doc.text(frame, _at(ow, "header.frame_id")), ow)
            base = base @ doc.pose(obj.get("pose"), _at(ow, "pose"))
            to_link = np.linalg.inv(frames.pose(link, _at(where, "link_name")))
            out[oid] = GoalFrame(link, to_link @ base)
            names = doc.items(obj, "subframe_names", ow)
            for i, (n, p) in enumerate(zip(names, doc.items(obj, "subframe_poses", ow))):
                n = doc.text(n, f"{ow}.subframe_names[{i}]")
                sub = base @ doc.pose(p, f"{ow}.subframe_poses[{i}]")
                out[f"{oid}/{n}"] = GoalFrame(link, to_link @ sub)
    return out


def _in_frame(name: str, model, frames, where: str, file) -> tuple[str, np.ndarray | None]:
    """``(link or "", T)``: a constraint frame as a robot link (or the root, ``""``)
    and the frame's pose in it (None for the link itself)."""
    if name in _ROOT_FRAMES or name == model.root:
        return "", None
    if frames and name in frames:  # first: an attached object is also a link, at its
        f = frames[name]  # parent's origin, while its frame is the object's pose
        return (f.link or ""), f.pose
    if name in model.links:
        return name, None
    known = sorted(frames or ())
    raise SceneError(
        f"frame '{name}' is neither 'world', a link of robot '{model.name}', a fixed "
        "frame nor a collision object (or subframe)",
        file=file,
        element=f"{where}.header.frame_id",
        hint="use 'world', a link" + (f", or one of: {', '.join(known)}" if known else ""),
    )


def _resolve(cset: ConstraintSet, model, frames, file) -> ConstraintSet:
    """The same constraints with every ``header.frame_id`` a robot link or the root:
    region poses ``P → T·P`` and target rotations ``R_q → R_T·R_q`` (exact)."""
    from ..topology import matrix_from_quaternion, quaternion_from_matrix

    positions, orientations = [], []
    for c in cset.positions:
        link, t = _in_frame(c.frame, model, frames, c.where, file)
        region = c.region if t is None else [(k, d, t @ pose) for k, d, pose in c.region]
        positions.append(replace(c, frame=link if t is not None else c.frame, region=region))
    for c in cset.orientations:
        link, t = _in_frame(c.frame, model, frames, c.where, file)
        if t is not None:
            q = quaternion_from_matrix(t[:3, :3] @ matrix_from_quaternion(c.quaternion))
            c = replace(c, frame=link, quaternion=np.asarray(q, dtype=float))
        orientations.append(c)
    return replace(cset, positions=positions, orientations=orientations)


class _Checks:
    """The constraints of one set as ``check(q_full, poses) -> violation`` callables."""

    def __init__(self, model, kin, cset: ConstraintSet, file):
        self.index = kin.link_index
        self.root = model.root
        for c in [*cset.positions, *cset.orientations]:
            for name, what in ((c.link, "link_name"), (c.frame, "header.frame_id")):
                if name in _ROOT_FRAMES or name == model.root:
                    continue
                if name not in model.links:
                    raise SceneError(
                        f"'{name}' is not a link of robot '{model.name}'",
                        file=file,
                        element=f"{c.where}.{what}",
                        hint="use 'world' or a link of the robot",
                    )

    def _pose(self, poses, name):
        if name in _ROOT_FRAMES or name == self.root:
            return np.eye(4)
        return poses[self.index[name]]

    def position(self, c: PositionConstraint):
        def check(q_full, poses):
            t_link, t_frame = self._pose(poses, c.link), self._pose(poses, c.frame)
            p = t_link[:3, :3] @ c.offset + t_link[:3, 3]
            p_frame = t_frame[:3, :3].T @ (p - t_frame[:3, 3])
            return _region_violation(c.region, p_frame)

        return check

    def orientation(self, c: OrientationConstraint):
        def check(q_full, poses):
            r_link = self._pose(poses, c.link)[:3, :3]
            return _axis_violation(c, r_link, self._pose(poses, c.frame)[:3, :3])

        return check


def _frame_link(name: str, model) -> str | None:
    return None if name in _ROOT_FRAMES or name == model.root else name


def _bind_set(cset: ConstraintSet, model, kin, joints, held, file, frames=None):
    from ..planning import ConstraintGoal, PoseGoal

    cset = _resolve(cset, model, frames, file)
    checks_of = _Checks(model, kin, cset, file)
    checks = [checks_of.position(c) for c in cset.positions]
    checks += [checks_of.orientation(c) for c in cset.orientations]
    pos = cset.positions[0] if cset.positions else None
    link = pos.link if pos is not None else cset.orientations[0].link
    frame = pos.frame if pos is not None else cset.orientations[0].frame
    ori = next((o for o in cset.orientations if o.link == link and o.frame == frame), None)
    kw: dict = {}
    position = None
    if pos is not None:
        kind, dims, pose = pos.region[0]
        position = pose[:3, 3]
        # the ball IK accepts contains the primitive; the region check is exact
        kw["position_tolerance"] = float(np.linalg.norm(dims)) if kind != "sphere" else dims[0]
        kw["offset"] = pos.offset
    if ori is not None:
        kw["orientation_tolerance"] = ori.tolerances
        kw["parameterization"] = ori.parameterization
    ranges = {}
    for name, value in cset.joints.values.items():
        below, above = cset.joints.tolerances[name]
        if name in joints:
            ranges[name] = (value - below, value + above)
        elif name in held and not (value - below <= held[name] <= value + above):
            raise SceneError(
                f"joint '{name}' outside the group is held at {held[name]:g}, outside its "
                f"goal range [{value - below:g}, {value + above:g}]",
                file=file,
                element=f"{cset.where}.joint_constraints",
                hint="constrain the group's joints, or change the start state",
            )
    try:
        target = PoseGoal(
            link,
            position,
            None if ori is None else ori.quaternion,
            frame=_frame_link(frame, model),
            **kw,
        )
    except CspaceError as exc:
        raise exc.relocate(file=file, element=cset.where, kind=SceneError) from None
    return ConstraintGoal(target, checks, ranges, description=cset.where)


def goal_from_moveit(goals, model, joints, state, file, kin=None, frames=None):
    """The plan() goal of a request's ``goal_constraints``, or None for one joint goal.

    Parameters
    ----------
    goals : list
        The reader's goals: joint goals (``values``, ``tolerances``) and
        :class:`ConstraintSet` objects.
    model : RobotModel
    joints : list of str
        The planning group.
    state : mapping
        Held joint values (the scene's robot state with the request's start).
    file : str
        The request file, for errors.
    frames : mapping of str to GoalFrame, optional
        Named frames besides the root and the links (:func:`goal_frames`).

    Returns
    -------
    None, a ConstraintGoal, a JointGoal, or an AnyGoal of them.
    """
    from ..planning import AnyGoal, JointGoal
    from ..robot import Kinematics

    if len(goals) == 1 and not isinstance(goals[0], ConstraintSet):
        return None
    kin = kin or Kinematics(model)
    out = []
    for i, g in enumerate(goals):
        where = f"goal_constraints[{i}]"
        if isinstance(g, ConstraintSet):
            out.append(_bind_set(g, model, kin, joints, state, file, frames))
            continue
        missing = [j for j in joints if j not in g.values]
        if missing:
            raise SceneError(
                f"the goal gives no value for {', '.join(missing)}",
                file=file,
                element=f"{where}.joint_constraints",
                hint="give every joint of the planning group",
            )
        q = [g.values[j] for j in joints]
        tol = min(min(b, a) for n, (b, a) in g.tolerances.items() if n in joints)
        out.append(JointGoal(q, tol))
    return out[0] if len(out) == 1 else AnyGoal(out)


#: A box side (or sphere diameter) of a path position constraint at most this wide
#: (m) is held at its centre as an equality; wider sides are only checked.
HOLD_WIDTH = 0.02


def path_constraint_from_moveit(cset: ConstraintSet, model, file, frames=None):
    """A :class:`~cspace_ompl.planning.PathConstraint` from ``path_constraints``.

    One orientation and/or one position constraint, on the same link and frame.
    The orientation is held at its centre, with an axis whose tolerance is π or
    more left free (the tolerances are checked on the rotation vector; for the
    small tolerances of path constraints XYZ Euler angles agree with it to second
    order). A position region is one box or sphere: box sides at most
    :data:`HOLD_WIDTH` wide are held at the centre (tolerance half the narrowest
    held side), a small sphere holds all three axes (tolerance ``r/√3``, the
    inscribed cube); the whole region is also checked at every state.
    """
    from ..planning import PathConstraint
    from ..robot import Kinematics

    where = "path_constraints"
    cset = _resolve(cset, model, frames, file)
    if len(cset.positions) > 1 or len(cset.orientations) > 1:
        raise SceneError(
            "several position or orientation path constraints are not supported",
            file=file, element=where, hint="keep one of each, on the same link",
        )  # fmt: skip
    pos = cset.positions[0] if cset.positions else None
    ori = cset.orientations[0] if cset.orientations else None
    if pos is not None and ori is not None and (pos.link, pos.frame) != (ori.link, ori.frame):
        raise SceneError(
            "the position and orientation path constraints name different links or frames",
            file=file, element=where, hint="constrain one link, in one frame",
        )  # fmt: skip
    first = pos or ori
    kin = Kinematics(model)
    checks_of = _Checks(model, kin, cset, file)
    kw: dict = {"link": first.link, "frame": _frame_link(first.frame, model)}
    if ori is not None:
        kw["orientation"] = ori.quaternion
        kw["orientation_tolerance"] = ori.tolerances
    if pos is not None:
        if len(pos.region) != 1 or pos.region[0][0] not in ("box", "sphere"):
            raise SceneError(
                "a path position constraint must be one box or sphere",
                file=file, element=f"{pos.where}.constraint_region",
                hint="give one primitive: a thin box (a plane or line) or a small sphere",
            )  # fmt: skip
        kind, dims, pose = pos.region[0]
        widths = np.array(dims * 3 if kind == "sphere" else dims, dtype=float)
        if kind == "sphere":
            widths *= 2.0
        held = widths <= HOLD_WIDTH
        if not held.any():
            raise SceneError(
                f"the path position region is wider than {HOLD_WIDTH} m in every direction",
                file=file, element=f"{pos.where}.constraint_region",
                hint="a path region must be thin along a held axis (a plane, a line, a point)",
            )  # fmt: skip
        tol = float(np.min(widths[held])) / 2
        kw["position_tolerance"] = tol / np.sqrt(3) if kind == "sphere" else tol
        kw["position"] = pose[:3, 3]
        kw["position_axes"] = pose[:3, :3].T[held]
        kw["offset"] = pos.offset
        kw["checks"] = (checks_of.position(pos),)
    try:
        return PathConstraint(**kw)
    except CspaceError as exc:
        raise exc.relocate(file=file, element=where, kind=SceneError) from None
