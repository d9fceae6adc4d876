"""MoveIt planning problems from YAML: ``PlanningScene`` and ``MotionPlanRequest``.

Reads the YAML that MoveIt's tools (and MotionBenchMaker, through robowflex)
write for the ``moveit_msgs/PlanningScene`` and ``moveit_msgs/MotionPlanRequest``
messages, and turns it into this project's terms: :class:`Obstacle` objects
posed in the robot's root frame, allowed-collision pairs, joint values and
joint-space goals.

================================ ==============================================
message part                     becomes
================================ ==============================================
``world.collision_objects[]``    one :class:`Obstacle` per primitive and mesh;
                                 an object with one shape is named ``id``, one
                                 with several ``id/0``, ``id/1``, ... (primitives
                                 first, then meshes, in file order)
``allowed_collision_matrix``     the pairs whose entry is true; an object id is
                                 expanded to the names of all its obstacles
``robot_state.joint_state``      ``{name: position}``
``goal_constraints[]``           one :class:`JointGoal` each; with position or
                                 orientation constraints a ``ConstraintSet``
                                 (:mod:`._moveit_goals`)
================================ ==============================================

Poses compose as in MoveIt ≥ 1.1.6, which added the object ``pose`` (older
files lack it; it defaults to the identity):

.. math:: T_{root,shape} = T_{root,frame} \\, T_{frame,object} \\, T_{object,shape}

:math:`T_{root,frame}` is the identity for the frames ``""``, ``world``,
``/world`` and the robot's root link; for another link it is that link's pose
at the scene's robot state (joints it does not list at
:meth:`~cspace_ompl.robot.RobotModel.default_config`). Points and quaternions
may be mappings (``{x, y, z[, w]}``) or flow lists (``[x, y, z[, w]]``, as
robowflex writes them); quaternions are ``(x, y, z, w)``.

MoveIt's cylinder and cone ``dimensions`` put the **height first**
(``[height, radius]``); obstacles take ``(radius, length)``. Both have their
axis along the local z axis, a cone's tip at ``+height/2``.

Choices
-------
* A quaternion whose norm differs from 1 by more than ``1e-6`` is normalised
  with a :class:`UserWarning`: rounded YAML dumps are common and the intent is
  clear. A zero quaternion is an error.
* A joint constraint without ``tolerance_above`` or ``tolerance_below`` gets
  :data:`DEFAULT_JOINT_TOLERANCE` on that side.
* ``allowed_planning_time`` of 0 (the message default) means "not given".

Refused
-------
What would change the geometry or the problem and is not modelled raises a
:class:`~cspace_ompl.errors.SceneError` naming its key path; nothing is
dropped silently. In scenes: collision-object operations other than ADD,
planes, mesh ``resource`` files, unknown primitive types, non-zero
``link_padding``, ``link_scale`` other than 1, an octomap whose ``id`` is not ``OcTree``,
non-identity ``fixed_frame_transforms``, attached objects, multi-DoF joint
states, true default ACM entries. In requests: visibility goals, joint and
visibility path constraints (position/orientation path constraints are read by
:mod:`._moveit_goals`), trajectory constraints, reference trajectories.
Unknown keys are refused with a "did you mean". Metadata (names, colours,
headers, velocities, scaling factors, workspace parameters...) is accepted and
ignored.

Files are read with ``yaml.safe_load`` only: tags such as ``!!python/object``
are refused, and YAML syntax errors are reported with their line.
"""

from __future__ import annotations

import difflib
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._quirks import warn_quirk
from ..collision._world import Obstacle
from ..errors import SceneError
from ..robot import JointType
from ._fields import Doc, as_list, as_mapping, check_keys, join, read_yaml
from ._moveit_keys import ATTACHED_KEYS as _ATTACHED_KEYS
from ._moveit_keys import OBJECT_KEYS as _OBJECT_KEYS

__all__ = [
    "DEFAULT_JOINT_TOLERANCE",
    "JointGoal",
    "MoveItRequest",
    "MoveItScene",
    "load_motion_plan_request",
    "load_planning_scene",
]

#: Tolerance (radians or metres) of a joint-constraint side that is not given.
DEFAULT_JOINT_TOLERANCE = 1e-3

_IDENTITY_TOL = 1e-9  # slack of an "identity" fixed frame transform
_ROOT_FRAMES = ("", "world", "/world")

_SCENE_KEYS = tuple(
    "name robot_state robot_model_name fixed_frame_transforms allowed_collision_matrix "
    "link_padding link_scale object_colors world is_diff header".split()
)
_STATE_KEYS = ("joint_state", "multi_dof_joint_state", "attached_collision_objects", "is_diff")
_MULTI_DOF_KEYS = ("header", "joint_names", "transforms", "twist", "wrench")
_JOINT_STATE_KEYS = ("header", "name", "position", "velocity", "effort")
_ACM_KEYS = ("entry_names", "entry_values", "default_entry_names", "default_entry_values")
_REQUEST_KEYS = tuple(
    "workspace_parameters start_state goal_constraints path_constraints trajectory_constraints "
    "reference_trajectories pipeline_id planner_id group_name num_planning_attempts "
    "allowed_planning_time max_velocity_scaling_factor max_acceleration_scaling_factor "
    "cartesian_speed_limited_link cartesian_speed_end_effector_link max_cartesian_speed".split()
)
_CONSTRAINT_LISTS = tuple(
    "joint_constraints position_constraints orientation_constraints visibility_constraints".split()
)
_JOINT_CONSTRAINT_KEYS = ("joint_name", "position", "tolerance_above", "tolerance_below", "weight")

_PRIMITIVE_CODES = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone", 5: "prism"}
_DIMENSION_HINTS = {
    "box": "box dimensions are [x, y, z]",
    "sphere": "sphere dimensions are [radius]",
    "cylinder": "cylinder dimensions are [height, radius] (MoveIt puts the height first)",
    "cone": "cone dimensions are [height, radius] (MoveIt puts the height first)",
}
_DIMENSIONS = {"box": 3, "sphere": 1, "cylinder": 2, "cone": 2}
_OPERATIONS = {0: "ADD", 1: "REMOVE", 2: "APPEND", 3: "MOVE"}


@dataclass
class MoveItScene:
    """A planning scene, in the robot's root frame.

    Attributes
    ----------
    file : str
    name : str
        The scene's ``name`` ("" when missing).
    obstacles : list of Obstacle
        Poses in the robot's root frame; names as in the module docstring.
    allowed : list of (str, str)
        Allowed-collision pairs of link or obstacle names, ready for
        :class:`~cspace_ompl.collision.RobotChecker`'s ``acm``.
    joint_state : dict of str to float
        ``robot_state.joint_state``: joint name → position.
    state : RobotState
        The whole ``robot_state`` (multi-DoF transforms too).
    frames : dict of str to ndarray (4, 4)
        Named frames in the root frame: fixed frames, object ids, subframes.
    attached : list of AttachedObject
        ``robot_state.attached_collision_objects``, posed in their links' frames.
    link_padding, link_scale : dict of str to float
        Per-link padding (m) and scale (non-neutral entries only).
    objects : dict of str to list of str
        Per collision object id, the names of its obstacles (for diffs).
    """

    file: str
    name: str
    obstacles: list[Obstacle] = field(default_factory=list)
    allowed: list[tuple[str, str]] = field(default_factory=list)
    joint_state: dict[str, float] = field(default_factory=dict)
    state: RobotState | None = None
    frames: dict[str, np.ndarray] = field(default_factory=dict)
    attached: list = field(default_factory=list)
    link_padding: dict[str, float] = field(default_factory=dict)
    link_scale: dict[str, float] = field(default_factory=dict)
    objects: dict[str, list[str]] = field(default_factory=dict)


@dataclass
class RobotState:
    """A ``moveit_msgs/RobotState`` as read (attached objects resolved later, with frames).

    Attributes
    ----------
    joints : dict of str to float
        ``joint_state``: name → position.
    multi_dof : dict of str to ndarray (4, 4)
        ``multi_dof_joint_state``: joint name → transform (planar and floating
        joints, such as the SRDF's virtual joint).
    attached : list of (str, dict)
        ``attached_collision_objects`` entries with their key paths.
    """

    joints: dict[str, float] = field(default_factory=dict)
    multi_dof: dict[str, np.ndarray] = field(default_factory=dict)
    attached: list[tuple[str, Any]] = field(default_factory=list)
    where: str = ""


@dataclass
class JointGoal:
    """One goal of joint constraints, met when ``position − below ≤ q ≤ position + above``.

    Attributes
    ----------
    values : dict of str to float
        Joint name → target position.
    tolerances : dict of str to (float, float)
        Joint name → ``(below, above)``, both ≥ 0.
    """

    values: dict[str, float]
    tolerances: dict[str, tuple[float, float]]


@dataclass
class MoveItRequest:
    """A motion plan request with joint-space goals.

    Attributes
    ----------
    file : str
    group : str or None
        ``group_name`` (None when missing or empty).
    start : dict of str to float
        ``start_state.joint_state``; may list joints outside the group.
    goals : list of JointGoal
        One per ``goal_constraints`` entry; meeting any one solves the request.
    planner_id : str or None
    allowed_planning_time : float or None
        Seconds; None when missing or 0.
    start_state : RobotState
        The whole ``start_state`` (multi-DoF transforms, attached objects).
    workspace : ndarray (2, 3) or None
        ``workspace_parameters`` ``[min_corner, max_corner]``; None when
        missing or all zero (the message default).
    """

    file: str
    group: str | None
    start: dict[str, float]
    goals: list[JointGoal]
    planner_id: str | None = None
    allowed_planning_time: float | None = None
    start_state: RobotState | None = None
    workspace: np.ndarray | None = None
    scaling: tuple[float, float] = (1.0, 1.0)  # max velocity/acceleration scaling; 0 means 1
    path_constraints: Any = None  # a ConstraintSet (_moveit_goals.py), or None


_at = join  # the key path ``where`` extended by a key or a list index


class _Doc(Doc):
    """A MoveIt message dump: :class:`~._fields.Doc` with the messages' conventions
    (null is an empty mapping or list, booleans may be 0/1, points may be mappings)."""

    def mapping(self, v: Any, where: str, keys=None) -> dict:
        """``v`` as a mapping (null is empty), its keys checked against ``keys``."""
        d = {} if v is None else as_mapping(v, where, self.file)
        if keys is not None:
            check_keys(d, keys, where, self.file)
        return d

    def sub(self, d: Mapping, key: str, where: str, keys=None) -> dict:
        return self.mapping(d.get(key), _at(where, key), keys)

    def items(self, d: Mapping, key: str, where: str) -> list:
        """``d[key]`` as a list; missing or null is empty."""
        v = d.get(key)
        return [] if v is None else as_list(v, _at(where, key), self.file)

    def flag(self, v: Any, where: str) -> bool:
        """A boolean as MoveIt dumps write it: true/false, or 0/1."""
        if isinstance(v, bool) or (isinstance(v, int) and v in (0, 1)):
            return bool(v)
        raise self.fail(where, f"expected true or false, got {v!r}", "write true or false")

    def vector(self, v: Any, names: str, where: str, required: str = "") -> list[float]:
        """A point ``{x, y, z}`` or ``[x, y, z]``; with ``names="xyzw"``, a quaternion.

        Mapping components default to 0 (the message default), except ``required`` ones.
        """
        if isinstance(v, Mapping):
            check_keys(v, list(names), where, self.file)
            for k in required:
                if k not in v:
                    raise self.fail(where, f"'{k}' is missing", f"give {', '.join(names)}")
            return [self.number(v.get(k, 0.0), _at(where, k)) for k in names]
        if not isinstance(v, (list, tuple)) or len(v) != len(names):
            raise self.fail(where, f"expected {len(names)} numbers ({', '.join(names)}), got {v!r}")
        return [self.number(x, _at(where, i)) for i, x in enumerate(v)]

    def rotation(self, v: Any, where: str) -> np.ndarray:
        """The (3, 3) rotation of a quaternion (x, y, z, w), normalised with a warning."""
        return self.unit_rotation(self.vector(v, "xyzw", where, required="w"), where)

    def pose(self, v: Any, where: str, keys=("position", "orientation")) -> np.ndarray:
        """A ``Pose`` (or, with ``keys=("translation", "rotation")``, a ``Transform``), 4×4."""
        d = self.mapping(v, where, keys)
        t = np.eye(4)
        if d.get(keys[0]) is not None:
            t[:3, 3] = self.vector(d[keys[0]], "xyz", _at(where, keys[0]))
        if d.get(keys[1]) is not None:
            t[:3, :3] = self.rotation(d[keys[1]], _at(where, keys[1]))
        return t

    def _named_values(self, d: Mapping, where: str, names_key: str, values_key: str):
        """``(name, value, value's key path)`` of two parallel lists, names unique."""
        names = self.items(d, names_key, where)
        values = self.items(d, values_key, where)
        if len(names) != len(values):
            raise self.fail(
                _at(where, values_key),
                f"{len(names)} joint names but {len(values)} {values_key}",
                f"give one {values_key.rstrip('s')} per name",
            )
        seen: set[str] = set()
        for i, (n, v) in enumerate(zip(names, values)):
            n = self.text(n, f"{where}.{names_key}[{i}]")
            if n in seen:
                raise self.fail(f"{where}.{names_key}[{i}]", f"joint '{n}' is listed twice")
            seen.add(n)
            yield n, v, f"{where}.{values_key}[{i}]"

    def robot_state(self, v: Any, where: str) -> RobotState:
        """A ``RobotState``: joint positions, multi-DoF transforms, attached objects."""
        state = self.mapping(v, where, _STATE_KEYS)
        out = RobotState(where=where)
        for i, a in enumerate(self.items(state, "attached_collision_objects", where)):
            aw = f"{where}.attached_collision_objects[{i}]"
            out.attached.append((aw, self.mapping(a, aw, _ATTACHED_KEYS)))
        mw = _at(where, "multi_dof_joint_state")
        multi = self.sub(state, "multi_dof_joint_state", where, _MULTI_DOF_KEYS)
        for n, t, tw in self._named_values(multi, mw, "joint_names", "transforms"):
            out.multi_dof[n] = self.pose(t, tw, ("translation", "rotation"))
        js = self.sub(state, "joint_state", where, _JOINT_STATE_KEYS)
        for n, p, pw in self._named_values(js, _at(where, "joint_state"), "name", "position"):
            out.joints[n] = self.number(p, pw)
        return out


# -- planning scene ----------------------------------------------------------------------
def config_from_transform(joint_type: str, t: np.ndarray) -> list[float]:
    """Coordinates of a planar (x, y, yaw) or floating (x, y, z, qx, qy, qz, qw) joint."""
    from ..topology import quaternion_from_matrix

    if joint_type == JointType.PLANAR:
        yaw = float(np.arctan2(t[1, 0], t[0, 0]))
        return [float(t[0, 3]), float(t[1, 3]), yaw]
    q = quaternion_from_matrix(t[:3, :3])
    return [*map(float, t[:3, 3]), *map(float, q)]


def full_config(model, joints: Mapping[str, float], multi_dof: Mapping[str, np.ndarray]):
    """The model's full configuration at a robot state (unlisted joints at their default)."""
    q = model.default_config()
    for comp, sl in zip(model.spec.components, model.spec.slices):
        if comp.name in joints and sl.stop - sl.start == 1:
            q[sl] = joints[comp.name]
        elif comp.name in multi_dof:
            jt = model.joint_by_name[comp.name].type
            if jt in JointType.BASE:
                q[sl] = config_from_transform(jt, multi_dof[comp.name])
    return q


class _Frames:
    """Poses, in the robot's root frame, of the frames that objects are given in.

    Known frames: the root (``""``, ``world``, ``/world``, the root link, the
    virtual joint's parent frame), every robot link at the scene's robot state,
    the ``fixed_frame_transforms`` children, and, once read, every collision
    object (its id) and its subframes (``id/name``).
    """

    def __init__(self, doc: _Doc, model, state: RobotState | None = None) -> None:
        self.doc, self.model = doc, model
        self.state = state if state is not None else RobotState()
        self.named: dict[str, np.ndarray] = {}
        self._links: dict[str, np.ndarray] | None = None

    def add(self, name: str, pose: np.ndarray, where: str) -> None:
        if name in self.named or (self.model is not None and name in self.model.links):
            raise self.doc.fail(where, f"frame '{name}' is defined twice", "rename the frame")
        self.named[name] = pose

    def link_poses(self) -> dict[str, np.ndarray]:
        if self._links is None:
            from ..robot import Kinematics

            q = full_config(self.model, self.state.joints, self.state.multi_dof)
            kin = Kinematics(self.model)
            self._links = dict(zip(kin.link_names, kin.link_poses(q)))
        return self._links

    def pose(self, frame: str, where: str) -> np.ndarray:
        if frame in _ROOT_FRAMES:
            return np.eye(4)
        if frame in self.named:
            return self.named[frame]
        link = frame.lstrip("/")  # tf's old leading slash
        if link in self.named:
            return self.named[link]
        if self.model is None:
            raise self.doc.fail(
                where,
                f"frame '{frame}' cannot be resolved without the robot model",
                "pass model= (the robot) to resolve link frames, or give poses in 'world'",
            )
        if link == self.model.root:
            return np.eye(4)
        if link not in self.model.links:
            known = [*self.model.links, *self.named]
            close = difflib.get_close_matches(link, known, n=1)
            raise self.doc.fail(
                where,
                f"frame '{frame}' is neither the root '{self.model.root}', a link of "
                f"robot '{self.model.name}', a fixed frame nor an object",
                f"did you mean '{close[0]}'?" if close else "use 'world' or a link name",
            )
        return self.link_poses()[link]


def operation_code(doc: _Doc, v: Any, where: str) -> int:
    """A ``CollisionObject.operation``: 0-3, a name (ADD, REMOVE, APPEND, MOVE) in any
    case, or ROS 2's byte rendering ``b'\\x00'``."""
    code = v
    if isinstance(v, str):
        m = re.fullmatch(r"b'\\x([0-9a-fA-F]{2})'", v.strip())
        names = {s: k for k, s in _OPERATIONS.items()}
        code = int(m.group(1), 16) if m else names.get(v.strip().upper(), v)
    if isinstance(code, bool) or not isinstance(code, (int, str)) or code not in _OPERATIONS:
        raise doc.fail(
            where, f"unknown operation {v!r}", "use ADD (0), REMOVE (1), APPEND (2) or MOVE (3)"
        )
    return int(code)


def _check_operation(doc: _Doc, v: Any, where: str) -> None:
    """A full scene takes ADD only (the other operations edit a scene: a diff)."""
    code = operation_code(doc, v, where)
    if code != 0:
        raise doc.fail(
            where,
            f"operation {_OPERATIONS[code]} ({code}) is not supported in a full scene, only ADD is",
            "give the final scene, every object added (operation: 0), or apply the edits as "
            "a diff (is_diff: true; --scene-diff, apply_planning_scene)",
        )


def _primitive(doc: _Doc, v: Any, where: str) -> tuple[str, tuple[float, ...]]:
    """A ``SolidPrimitive`` as ``(kind, obstacle size)``."""
    p = doc.mapping(v, where, ("type", "dimensions", "polygon"))
    t = p.get("type")
    kind = t.strip().lower() if isinstance(t, str) else None
    if isinstance(t, int) and not isinstance(t, bool):
        kind = _PRIMITIVE_CODES.get(t)
    if kind not in _DIMENSIONS:
        raise doc.fail(
            _at(where, "type"),
            f"primitive type {t!r} is not supported",
            "use BOX (1), SPHERE (2), CYLINDER (3) or CONE (4), or their names",
        )
    dims = doc.items(p, "dimensions", where)
    if len(dims) != _DIMENSIONS[kind]:
        raise doc.fail(
            _at(where, "dimensions"),
            f"a {kind} needs {_DIMENSIONS[kind]} dimension(s), got {len(dims)}",
            _DIMENSION_HINTS[kind],
        )
    d = [doc.number(x, f"{where}.dimensions[{i}]", positive=True) for i, x in enumerate(dims)]
    if kind in ("cylinder", "cone"):
        return kind, (d[1], d[0])  # MoveIt's [height, radius] → (radius, length)
    return kind, tuple(d)


def _mesh(doc: _Doc, v: Any, where: str) -> tuple[np.ndarray, np.ndarray]:
    """A ``shape_msgs/Mesh`` as ``(vertices (V, 3), faces (F, 3))``."""
    m = doc.mapping(v, where)
    if "resource" in m:
        raise doc.fail(
            _at(where, "resource"),
            "mesh resources (file references) are not supported",
            "inline the mesh as vertices and triangles",
        )
    check_keys(m, ("vertices", "triangles"), where, doc.file)
    verts = [
        doc.vector(p, "xyz", f"{where}.vertices[{i}]")
        for i, p in enumerate(doc.items(m, "vertices", where))
    ]
    tris = []
    for i, t in enumerate(doc.items(m, "triangles", where)):
        tw = f"{where}.triangles[{i}]"
        if isinstance(t, Mapping):  # {vertex_indices: [i, j, k]}, or robowflex's [i, j, k]
            t = doc.mapping(t, tw, ("vertex_indices",)).get("vertex_indices")
            tw = _at(tw, "vertex_indices")
        idx = as_list(t, tw, doc.file)
        ints = all(isinstance(k, int) and not isinstance(k, bool) for k in idx)
        if len(idx) != 3 or not ints or not all(0 <= k < len(verts) for k in idx):
            raise doc.fail(
                tw,
                f"{idx!r} is not 3 indices into the {len(verts)} vertices",
                f"give three integers in 0..{max(len(verts) - 1, 0)}",
            )
        tris.append(idx)
    if not verts or not tris:
        raise doc.fail(
            where,
            "a mesh needs vertices and triangles",
            "give vertices: [[x, y, z], ...] and triangles: [[i, j, k], ...]",
        )
    return np.array(verts, dtype=float), np.array(tris, dtype=np.int64)


def _subframes(doc: _Doc, obj: Mapping, where: str, frames: _Frames, oid: str, base) -> None:
    """Register the object's frame (its id) and its subframes (``id/name``)."""
    names = doc.items(obj, "subframe_names", where)
    poses = doc.items(obj, "subframe_poses", where)
    if len(names) != len(poses):
        raise doc.fail(
            _at(where, "subframe_poses"),
            f"{len(names)} subframe names but {len(poses)} subframe poses",
            "give one pose per subframe name",
        )
    if oid in frames.named:
        raise doc.fail(
            _at(where, "id"), f"object id '{oid}' is used twice", "give every object its own id"
        )
    frames.add(oid, base, _at(where, "id"))
    for i, (n, p) in enumerate(zip(names, poses)):
        n = doc.text(n, f"{where}.subframe_names[{i}]")
        frames.add(f"{oid}/{n}", base @ doc.pose(p, f"{where}.subframe_poses[{i}]"), where)


_OCTOMAP_WITH_POSE_KEYS = ("header", "origin", "octomap")
_OCTOMAP_KEYS = ("header", "binary", "id", "resolution", "data")
#: The obstacle name of a scene's octomap (MoveIt's own id for it).
OCTOMAP_NAME = "<octomap>"


def octomap_obstacle(doc: _Doc, world: Mapping, frames: _Frames, where: str = "world"):
    """The ``world.octomap`` (an ``OctomapWithPose``) as an :class:`OctoMap` obstacle
    named ``<octomap>``, posed at ``origin`` in ``header.frame_id``; None without data.

    ``binary: true`` maps are OctoMap's binary stream; ``binary: false`` ones its full
    probability stream (leaves at occupancy >= 0.5 are occupied). ``data`` holds int8
    values (-128..127; 0..255 is read too); ``id`` must be ``OcTree``.
    """
    from .._octomap_format import leaves_from_binary, leaves_from_full
    from ..collision import OctoMap

    at = _at(where, "octomap")
    wp = doc.sub(world, "octomap", where, _OCTOMAP_WITH_POSE_KEYS)
    msg = doc.sub(wp, "octomap", at, _OCTOMAP_KEYS)
    if not msg.get("data"):
        return None
    mw = _at(at, "octomap")
    tree = doc.text(msg.get("id") or "OcTree", _at(mw, "id"))
    if tree != "OcTree":
        raise doc.fail(
            _at(mw, "id"),
            f"octree type {tree!r} is not supported (only OcTree)",
            "publish the map as an OcTree (octomap_server's default)",
        )
    res = doc.number(msg.get("resolution"), _at(mw, "resolution"), positive=True)
    binary = doc.flag(msg.get("binary", True), _at(mw, "binary"))
    raw = msg["data"]
    try:
        values = np.asarray(raw if isinstance(raw, (list, tuple)) else list(raw))
        ok = values.ndim == 1 and np.issubdtype(values.dtype, np.integer)
    except (TypeError, ValueError):
        ok = False
    if not ok or values.min() < -128 or values.max() > 255:
        raise doc.fail(
            _at(mw, "data"),
            "octomap data must be a list of int8 values (-128..127)",
            "give the message's data field as it is published",
        )
    frame = doc.sub(wp, "header", at).get("frame_id") or ""
    frame = doc.text(frame, _at(at, "header.frame_id"))
    pose = frames.pose(frame, _at(at, "header.frame_id")) @ doc.pose(
        wp.get("origin"), _at(at, "origin")
    )
    decode = leaves_from_binary if binary else leaves_from_full
    data = decode(values, res, file=doc.file, element=_at(mw, "data"))
    return OctoMap(OCTOMAP_NAME, data, pose, source=f"{doc.file}:{_at(mw, 'data')}")


def _collision_object(
    doc: _Doc, v: Any, where: str, frames: _Frames, default_frame: str = "", register=True
):
    """``(id, obstacles)`` of one ``CollisionObject`` (poses in the root frame)."""
    obj = doc.mapping(v, where, _OBJECT_KEYS)
    if obj.get("id") in (None, ""):
        raise doc.fail(_at(where, "id"), "the collision object has no id", "give it an id")
    oid = doc.text(obj["id"], _at(where, "id"))
    if obj.get("operation") is not None:
        _check_operation(doc, obj["operation"], _at(where, "operation"))
    if doc.items(obj, "planes", where):
        raise doc.fail(
            _at(where, "planes"),
            "planes (half-spaces) are not supported",
            "replace each plane by a large thin box",
        )
    frame = doc.sub(obj, "header", where).get("frame_id") or default_frame
    frame = doc.text(frame, _at(where, "header.frame_id"))
    base = frames.pose(frame, _at(where, "header.frame_id"))
    base = base @ doc.pose(obj.get("pose"), _at(where, "pose"))
    if register:
        _subframes(doc, obj, where, frames, oid, base)
    shapes = []  # (key path, Obstacle keyword arguments)
    for kind, poses in (("primitives", "primitive_poses"), ("meshes", "mesh_poses")):
        items, item_poses = doc.items(obj, kind, where), doc.items(obj, poses, where)
        if len(item_poses) != len(items):
            raise doc.fail(
                _at(where, poses),
                f"{len(items)} {kind} but {len(item_poses)} {poses}",
                f"give one pose per entry of {kind}",
            )
        for i, (item, item_pose) in enumerate(zip(items, item_poses)):
            iw = f"{where}.{kind}[{i}]"
            pose = base @ doc.pose(item_pose, f"{where}.{poses}[{i}]")
            if kind == "primitives":
                k, size = _primitive(doc, item, iw)
                shapes.append((iw, {"kind": k, "size": size, "pose": pose}))
            else:
                vs, fs = _mesh(doc, item, iw)
                kw = {"kind": "mesh", "size": (1.0, 1.0, 1.0), "vertices": vs, "faces": fs}
                shapes.append((iw, {**kw, "pose": pose}))
    if not shapes:
        raise doc.fail(
            where,
            f"collision object '{oid}' has no primitives or meshes",
            "give its shapes, or remove the object",
        )
    out = []
    for k, (shape_where, kw) in enumerate(shapes):
        try:
            out.append(Obstacle(oid if len(shapes) == 1 else f"{oid}/{k}", **kw))
        except SceneError as exc:
            raise exc.relocate(file=doc.file, element=shape_where, kind=SceneError) from None
    return oid, out


def _world(doc: _Doc, world: Mapping, frames: _Frames):
    """``(obstacles, {object id: obstacle names})`` of a ``PlanningSceneWorld``."""
    from ._obstacle_stream import ObstacleTable, consume  # compact, consumed as read

    obstacles = ObstacleTable()
    names_of: dict[str, list[str]] = {}
    taken: dict[str, str] = {}
    octo = octomap_obstacle(doc, world, frames)
    if octo is not None:
        obstacles.append(octo)
        names_of[octo.name] = [octo.name]
        taken[octo.name] = "world.octomap"
    items = doc.items(world, "collision_objects", "world")
    for i, v in consume(items, world.get("collision_objects")):
        where = f"world.collision_objects[{i}]"
        oid, obs = _collision_object(doc, v, where, frames)
        if oid in names_of:
            raise doc.fail(
                _at(where, "id"),
                f"object id '{oid}' is used twice",
                "give every collision object its own id",
            )
        for o in obs:
            if o.name in taken:
                raise doc.fail(
                    _at(where, "id"),
                    f"obstacle name '{o.name}' is also that of {taken[o.name]}",
                    "rename one of the objects",
                )
            taken[o.name] = where
        names_of[oid] = [o.name for o in obs]
        obstacles.extend(obs)
    return obstacles, names_of


def _allowed_pairs(doc: _Doc, acm: Mapping, names_of: Mapping[str, list[str]]):
    """The allowed pairs of an ``AllowedCollisionMatrix``, object ids expanded."""
    where = "allowed_collision_matrix"
    names = [
        doc.text(n, f"{where}.entry_names[{i}]")
        for i, n in enumerate(doc.items(acm, "entry_names", where))
    ]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise doc.fail(f"{where}.entry_names", f"{dup} listed twice", "list each name once")
    rows = doc.items(acm, "entry_values", where)
    if len(rows) != len(names):
        raise doc.fail(
            f"{where}.entry_values",
            f"{len(names)} entry names but {len(rows)} rows: the matrix must be square",
            "give one row per entry name",
        )
    matrix = []
    for i, row in enumerate(rows):
        rw = f"{where}.entry_values[{i}]"
        if isinstance(row, Mapping):  # {enabled: [...]}, or robowflex's plain list
            row = doc.mapping(row, rw, ("enabled",)).get("enabled")
            rw = _at(rw, "enabled")
        row = as_list(row, rw, doc.file)
        if len(row) != len(names):
            raise doc.fail(
                rw,
                f"{len(row)} values, expected {len(names)}",
                "the matrix must be square: one value per entry name",
            )
        matrix.append([doc.flag(x, f"{rw}[{j}]") for j, x in enumerate(row)])
    pairs = []
    for i, j in zip(*np.triu_indices(len(names), 1)):
        if matrix[i][j] != matrix[j][i]:
            raise doc.fail(
                f"{where}.entry_values[{i}]",
                f"not symmetric: ({names[i]}, "
                f"{names[j]}) is {matrix[i][j]} but ({names[j]}, {names[i]}) is "
                f"{matrix[j][i]}",
                "make both entries equal",
            )
        if matrix[i][j]:
            pairs += [
                (a, b)
                for a in names_of.get(names[i], [names[i]])
                for b in names_of.get(names[j], [names[j]])
            ]
    dnames = doc.items(acm, "default_entry_names", where)
    for i, v in enumerate(doc.items(acm, "default_entry_values", where)):
        if doc.flag(v, f"{where}.default_entry_values[{i}]"):
            name = dnames[i] if i < len(dnames) else f"#{i}"
            raise doc.fail(
                f"{where}.default_entry_values[{i}]",
                f"default entry '{name}' allows collisions with everything, which is not supported",
                "list its allowed pairs in entry_names/entry_values instead",
            )
    return pairs


def _link_values(doc: _Doc, scene: Mapping, model) -> tuple[dict, dict]:
    """``link_padding`` and ``link_scale`` as ``{link: value}`` (neutral entries dropped)."""
    out: list[dict] = []
    for key, field_, neutral in (("link_padding", "padding", 0.0), ("link_scale", "scale", 1.0)):
        values = {}
        for i, v in enumerate(doc.items(scene, key, "")):
            e = doc.mapping(v, f"{key}[{i}]", ("link_name", field_))
            name = doc.text(e.get("link_name", ""), f"{key}[{i}].link_name")
            x = doc.number(
                e.get(field_, neutral),
                f"{key}[{i}].{field_}",
                **({"nonnegative": True} if key == "link_padding" else {"positive": True}),
            )
            if x == neutral:
                continue
            if model is not None and name not in model.links:
                raise doc.fail(
                    f"{key}[{i}].link_name",
                    f"robot '{model.name}' has no link '{name}'",
                    "name a link of the robot",
                )
            values[name] = x
        out.append(values)
    return out[0], out[1]


def _fixed_frames(doc: _Doc, scene: Mapping, frames: _Frames) -> None:
    """``fixed_frame_transforms``: each child frame, posed from its parent frame."""
    for i, v in enumerate(doc.items(scene, "fixed_frame_transforms", "")):
        w = f"fixed_frame_transforms[{i}]"
        e = doc.mapping(v, w, ("header", "child_frame_id", "transform"))
        parent = doc.text(doc.sub(e, "header", w).get("frame_id") or "", f"{w}.header.frame_id")
        child = doc.text(e.get("child_frame_id") or "", f"{w}.child_frame_id").lstrip("/")
        t = doc.pose(e.get("transform"), f"{w}.transform", ("translation", "rotation"))
        identity = np.allclose(t, np.eye(4), rtol=0.0, atol=_IDENTITY_TOL)
        robot_frame = child in _ROOT_FRAMES or (
            frames.model is not None and (child in frames.model.links or child == frames.model.root)
        )
        if robot_frame:
            if not identity:
                raise doc.fail(
                    f"{w}.child_frame_id",
                    f"the fixed frame transform would move '{child}', a frame of the robot",
                    "give the fixed frame a new name: the robot's own frames follow its state",
                )
            continue  # the frame is the robot's own (MoveIt writes the planning frame here)
        frames.add(child, frames.pose(parent, f"{w}.header.frame_id") @ t, f"{w}.child_frame_id")


def check_state_joints(doc: _Doc, state: RobotState, model) -> None:
    """Every named joint exists; multi-DoF states name planar, floating or fixed joints.

    A state for a fixed joint (a fixed virtual joint has no variable) is
    ignored, as MoveIt ignores it, with a warning when it is not the identity.
    """
    unknown = [n for n in state.joints if n not in model.joint_by_name]
    if unknown:
        raise doc.fail(
            _at(state.where, "joint_state.name"),
            f"robot '{model.name}' has no joint(s) {', '.join(unknown)}",
            f"use joints of {model.file}: {', '.join(model.dof_joints)}",
        )
    where = _at(state.where, "multi_dof_joint_state.joint_names")
    for name, t in list(state.multi_dof.items()):
        j = model.joint_by_name.get(name)
        if j is None:
            warn_quirk(
                f"robot '{model.name}' has no joint '{name}' (multi-DoF states set planar and "
                "floating joints, such as the SRDF's virtual joint); its transform is ignored, "
                "as MoveIt ignores it",
                file=doc.file,
                element=where,
            )
            del state.multi_dof[name]
            continue
        if j.type == JointType.FIXED:
            if not np.allclose(t, np.eye(4), rtol=0.0, atol=_IDENTITY_TOL):
                warn_quirk(
                    f"joint '{name}' is fixed, so its non-identity transform is ignored "
                    "(as MoveIt ignores it)",
                    file=doc.file,
                    element=where,
                )
            del state.multi_dof[name]
        elif j.type not in JointType.BASE:
            raise doc.fail(
                where,
                f"joint '{name}' is {j.type}, not planar or floating",
                "give its position in joint_state",
            )


def attached_objects(doc: _Doc, state: RobotState, frames: _Frames) -> list:
    """The state's ``attached_collision_objects`` as :class:`AttachedObject` (link frames)."""
    from ..robot import AttachedObject, Geometry

    out = []
    for where, v in state.attached:
        a = doc.mapping(v, where, _ATTACHED_KEYS)
        link = doc.text(a.get("link_name") or "", _at(where, "link_name"))
        if frames.model is None or link not in frames.model.links:
            raise doc.fail(
                _at(where, "link_name"),
                f"'{link}' is not a link of the robot",
                "attach the object to a robot link",
            )
        oid, obs = _collision_object(
            doc, a.get("object"), _at(where, "object"), frames, default_frame=link, register=False
        )
        to_link = np.linalg.inv(frames.pose(link, _at(where, "link_name")))
        shapes = []
        for o in obs:
            mesh = (o.vertices, o.faces) if o.vertices is not None else None
            shapes.append(
                Geometry(o.kind, o.size, to_link @ o.pose, filename=o.filename, mesh=mesh)
            )
        touch = [
            doc.text(t, f"{where}.touch_links[{i}]")
            for i, t in enumerate(doc.items(a, "touch_links", where))
        ]
        missing = [t for t in touch if t not in frames.model.links]
        if missing:
            raise doc.fail(
                _at(where, "touch_links"),
                f"touch links {missing} are not links of the robot",
                "name links of the robot",
            )
        out.append(AttachedObject(oid, link, shapes, tuple(touch)))
    return out


def load_planning_scene(path: str | os.PathLike[str], *, model=None, data=None) -> MoveItScene:
    """Read a ``moveit_msgs/PlanningScene`` YAML file.

    Parameters
    ----------
    path : path
        The YAML file.
    model : RobotModel, optional
        The robot: resolves objects whose ``header.frame_id`` is a link other
        than the root, and checks that every ``robot_state`` joint exists.
        Needed for attached objects and multi-DoF states.
    data : optional
        The file's YAML, already read.

    Returns
    -------
    MoveItScene

    Raises
    ------
    SceneError
        YAML syntax errors and refused tags, unknown keys, malformed values,
        unknown frames or joints, and every unsupported feature (see the module
        docstring). The error's ``element`` is the key path.

    Warns
    -----
    UserWarning
        For a quaternion that is not of unit norm (it is normalised).
    """
    doc = _Doc(os.fspath(path))
    if data is None:
        data = read_yaml(path, "planning scene")
    if data is None:
        raise doc.fail("", "the planning scene file is empty", "write a PlanningScene message")
    scene = doc.mapping(data, "", _SCENE_KEYS)
    state = doc.robot_state(scene.get("robot_state"), "robot_state")
    if model is not None:
        check_state_joints(doc, state, model)
    elif state.multi_dof or state.attached:
        raise doc.fail(
            "robot_state",
            "multi-DoF joint states and attached objects need the robot model",
            "pass model= (the robot)",
        )
    padding, scale = _link_values(doc, scene, model)
    frames = _Frames(doc, model, state)
    _fixed_frames(doc, scene, frames)
    obstacles, names_of = _world(
        doc, doc.sub(scene, "world", "", ("collision_objects", "octomap")), frames
    )
    attached = attached_objects(doc, state, frames)
    acm = doc.sub(scene, "allowed_collision_matrix", "", _ACM_KEYS)
    name = scene.get("name")
    return MoveItScene(
        doc.file,
        "" if name is None else str(name),
        obstacles,
        _allowed_pairs(doc, acm, names_of),
        state.joints,
        state=state,
        frames=frames.named,
        attached=attached,
        link_padding=padding,
        link_scale=scale,
        objects=names_of,
    )


# -- motion plan request -----------------------------------------------------------------
_PATH_HINT = (
    "path constraints take one position and/or one orientation constraint; remove the "
    "rest (a joint can be kept in a range by narrowing its limits in the URDF, or held "
    "by leaving it out of the planning group)"
)


def _refuse(doc: _Doc, c: Mapping, where: str, keys, what: str, hint: str = _PATH_HINT) -> None:
    for key in keys:
        if doc.items(c, key, where):
            raise doc.fail(_at(where, key), f"{what} are not supported", hint)


def _joint_goal(doc: _Doc, v: Any, where: str) -> JointGoal:
    c = doc.mapping(v, where, ("name", *_CONSTRAINT_LISTS))
    pose = any(doc.items(c, k, where) for k in _CONSTRAINT_LISTS[1:])  # _moveit_goals.py
    constraints = doc.items(c, "joint_constraints", where)
    if not constraints and not pose:
        raise doc.fail(
            _at(where, "joint_constraints"),
            "the goal has no joint constraints",
            "give joint_constraints: [{joint_name: ..., position: ...}, ...]",
        )
    values: dict[str, float] = {}
    tolerances: dict[str, tuple[float, float]] = {}
    for i, jv in enumerate(constraints):
        w = f"{where}.joint_constraints[{i}]"
        jc = doc.mapping(jv, w, _JOINT_CONSTRAINT_KEYS)
        for key in ("joint_name", "position"):
            if jc.get(key) is None:
                raise doc.fail(w, f"'{key}' is missing", f"add '{key}:'")
        name = doc.text(jc["joint_name"], f"{w}.joint_name")
        if name in values:
            raise doc.fail(
                f"{w}.joint_name",
                f"joint '{name}' is constrained twice",
                "give one constraint per joint",
            )
        values[name] = doc.number(jc["position"], f"{w}.position")
        below, above = (
            DEFAULT_JOINT_TOLERANCE
            if jc.get(k) is None
            else doc.number(jc[k], f"{w}.{k}", nonnegative=True)
            for k in ("tolerance_below", "tolerance_above")
        )
        tolerances[name] = (below, above)
        if jc.get("weight") is not None:
            doc.number(jc["weight"], f"{w}.weight")
    if pose:  # position/orientation constraints, bound to the robot later
        from ._moveit_goals import constraint_set

        return constraint_set(doc, c, where, JointGoal(values, tolerances))
    return JointGoal(values, tolerances)


def load_motion_plan_request(path: str | os.PathLike[str]) -> MoveItRequest:
    """Read a ``moveit_msgs/MotionPlanRequest`` YAML file (joint and pose goals).

    Parameters
    ----------
    path : path
        The YAML file.

    Returns
    -------
    MoveItRequest

    Raises
    ------
    SceneError
        YAML problems and unknown keys; no goal, or a goal without any
        constraint; visibility goals, joint and visibility path constraints,
        trajectory constraints, reference trajectories; malformed position or
        orientation constraints (:mod:`._moveit_goals`).
        The error's ``element`` is the key path.
    """
    doc = _Doc(os.fspath(path))
    data = read_yaml(path, "motion plan request")
    if data is None:
        raise doc.fail("", "the request file is empty", "write a MotionPlanRequest message")
    req = doc.mapping(data, "", _REQUEST_KEYS)
    start = doc.robot_state(req.get("start_state"), "start_state")
    workspace = _workspace(doc, req.get("workspace_parameters"))
    path_c = doc.sub(req, "path_constraints", "", ("name", *_CONSTRAINT_LISTS))
    _refuse(
        doc,
        path_c,
        "path_constraints",
        _CONSTRAINT_LISTS[::3],
        "joint and visibility path constraints",
    )
    path_set = None  # position/orientation path constraints: _moveit_goals.py
    if any(doc.items(path_c, k, "path_constraints") for k in _CONSTRAINT_LISTS[1:3]):
        from ._moveit_goals import constraint_set

        path_set = constraint_set(doc, path_c, "path_constraints", JointGoal({}, {}))
    traj = req.get("trajectory_constraints")
    if isinstance(traj, Mapping):
        traj = doc.mapping(traj, "trajectory_constraints", ("constraints",)).get("constraints")
    if traj:
        _refuse(
            doc,
            {"trajectory_constraints": traj},
            "",
            ["trajectory_constraints"],
            "trajectory constraints",
            "remove trajectory_constraints: plan to the goal, with path_constraints for "
            "what must hold along the whole motion",
        )
    if req.get("reference_trajectories"):
        raise doc.fail(
            "reference_trajectories",
            "reference trajectories are not supported",
            "remove reference_trajectories",
        )
    goals = doc.items(req, "goal_constraints", "")
    if not goals:
        raise doc.fail(
            "goal_constraints",
            "the request has no goal",
            "give goal_constraints: [{joint_constraints: [...]}]",
        )
    t = req.get("allowed_planning_time")
    time = None if t is None else doc.number(t, "allowed_planning_time", nonnegative=True)
    group, planner = (
        None if req.get(k) in (None, "") else doc.text(req[k], k)
        for k in ("group_name", "planner_id")
    )
    return MoveItRequest(
        file=doc.file,
        group=group,
        start=start.joints,
        goals=[_joint_goal(doc, g, f"goal_constraints[{i}]") for i, g in enumerate(goals)],
        planner_id=planner,
        allowed_planning_time=time or None,
        start_state=start,
        workspace=workspace,
        scaling=tuple(  # type: ignore[arg-type]
            doc.number(req.get(k, 0.0), k, nonnegative=True) or 1.0
            for k in ("max_velocity_scaling_factor", "max_acceleration_scaling_factor")
        ),
        path_constraints=path_set,
    )


def _workspace(doc: _Doc, v: Any) -> np.ndarray | None:
    """``workspace_parameters`` as ``[[xmin, ymin, zmin], [xmax, ymax, zmax]]`` (None if unset)."""
    w = "workspace_parameters"
    d = doc.mapping(v, w, ("header", "min_corner", "max_corner"))
    lo = doc.vector(d.get("min_corner") or {}, "xyz", _at(w, "min_corner"))
    hi = doc.vector(d.get("max_corner") or {}, "xyz", _at(w, "max_corner"))
    box = np.array([lo, hi], dtype=float)
    if not box.any():
        return None
    if np.any(box[0] > box[1]):
        raise doc.fail(w, f"min_corner {lo} exceeds max_corner {hi}", "swap the corners")
    return box
