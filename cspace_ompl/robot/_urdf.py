"""Reading a URDF into plain data, with an error for everything that is wrong.

This is the strict front end of robot loading: it checks the whole file
(names, types, numbers, references, the tree structure, mimic chains, mesh
files) and produces :class:`UrdfData`, so that nothing downstream -- yourdfpy
included -- ever meets a file it could crash on. Every error names the file,
the element and a fix.

It is as lenient as urdfdom 6 where urdfdom is lenient, with one
:class:`~cspace_ompl.QuirkWarning` each: a ``<collision>`` or ``<visual>``
element urdfdom cannot parse (an unknown geometry kind, a mesh ``scale`` of 4
values) is dropped, and a joint limit beyond the ``max_coordinate`` cap means
"no limit". yourdfpy gets the bytes without the dropped elements.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from lxml import etree

from .._checks import check_bool, check_path, check_sequence
from .._limits import get_limit, limit_hint
from .._quirks import grouped_quirks, warn_quirk
from ..errors import ModelError
from ._joint_types import JOINT_TYPES, JointType
from ._resources import resolve_resource
from ._xml import read_xml

__all__ = ["Geometry", "JointData", "LinkData", "UrdfData", "parse_urdf"]

GEOMETRY_TYPES = ("box", "cylinder", "sphere", "mesh")


def _cap() -> float:
    """The magnitude cap on every URDF number (metres or radians): ``max_coordinate``.

    Anything larger is a typo, and would overflow later arithmetic -- except a
    joint limit, where a number over the cap is read as "no limit" (files write
    ±999999, ±1e16 or ±1.79e308 for that).
    """
    return get_limit("max_coordinate")


class _Unparsable(ModelError):
    """A value urdfdom cannot parse either: missing, not numbers, the wrong count, NaN.

    In a joint it refuses the file, as urdfdom does (:func:`parse_urdf` raises
    it as a plain :class:`ModelError`). In a ``<collision>`` or ``<visual>``
    element (with an unknown geometry kind, a missing attribute or a mesh
    without a filename) urdfdom 6 drops that element and keeps the file, and
    so does :func:`parse_urdf`, with a warning.
    """


@dataclass(frozen=True)
class Geometry:
    """One ``<collision>`` element.

    ``kind`` is box, cylinder, sphere or mesh (attached objects may also be
    capsules and cones); ``size`` is (x, y, z) for a box, (radius, length) for
    a cylinder, capsule or cone, (radius,) for a sphere and the scale (sx, sy,
    sz) for a mesh. ``origin`` is the 4×4 pose in the link frame.
    """

    kind: str
    size: tuple[float, ...]
    origin: np.ndarray = field(repr=False)
    filename: str | None = None  # resolved mesh path
    uri: str | None = None  # mesh URI as written
    #: an in-memory mesh ``(vertices (V, 3), faces (F, 3))`` instead of a file
    mesh: tuple | None = field(default=None, repr=False, compare=False)
    padding: float = 0.0  # extra padding of this shape (MoveIt's link_padding), metres


@dataclass
class LinkData:
    name: str
    collisions: list[Geometry] = field(default_factory=list)


@dataclass
class JointData:
    """One joint. ``origin`` is parent-link → joint frame; ``axis`` is a unit vector."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray = field(repr=False)
    axis: np.ndarray = field(repr=False)
    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    mimic: tuple[str, float, float] | None = None  # (leader, multiplier, offset)
    virtual: bool = False
    #: ``"no limit"`` for a revolute or prismatic joint read as unlimited (a
    #: revolute one becomes continuous; a prismatic one takes its bounds from
    #: the workspace), ``"held"`` for one turned into a fixed joint.
    quirk: str | None = None
    written_type: str | None = None  # the type in the file, when a quirk changed it
    held: float | None = None  # the value a "held" joint is fixed at


@dataclass
class UrdfData:
    """A validated URDF: links, joints in tree (parent-first) order, the root link."""

    file: str
    name: str
    links: dict[str, LinkData]
    joints: list[JointData]
    root: str
    #: the file's bytes for yourdfpy (re-serialised without dropped elements, if any)
    data: bytes = field(repr=False, default=b"")


def _floats(text: str | None, n: int, what: str, file, element, default=None) -> tuple:
    if text is None:
        if default is None:
            raise _Unparsable(
                f"{what} is missing", file=file, element=element, hint=f"give {n} numbers"
            )
        return default
    parts = text.split()
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        raise _Unparsable(
            f"{what} {text!r} is not {n} numbers",
            file=file,
            element=element,
            hint=f"write {n} space-separated numbers",
        ) from None
    if len(vals) != n:
        raise _Unparsable(
            f"{what} {text!r} has {len(vals)} values, expected {n}",
            file=file,
            element=element,
            hint=f"write {n} space-separated numbers",
        )
    if not all(math.isfinite(v) for v in vals):
        raise _Unparsable(
            f"{what} {text!r} is not finite",
            file=file,
            element=element,
            hint="use finite numbers (no nan or inf)",
        )
    cap = _cap()
    if any(abs(v) > cap for v in vals):
        raise ModelError(
            f"{what} {text!r} is larger than {cap:g} (max_coordinate)",
            file=file,
            element=element,
            hint="use metres and radians of a real robot, or " + limit_hint("max_coordinate"),
        )
    return vals


def _float_attr(el, attr: str, what: str, file, element, default=None):
    text = el.get(attr)
    if text is None:
        if default is None:
            raise _Unparsable(
                f"{what} is missing", file=file, element=element, hint=f"add the '{attr}' attribute"
            )
        return default
    return _floats(text, 1, what, file, element)[0]


def _origin(el, file, element) -> np.ndarray:
    """4×4 transform of an ``<origin xyz rpy>`` element (identity if absent)."""
    from ..topology import matrix_from_quaternion, quaternion_from_euler

    m = np.eye(4)
    if el is None:
        return m
    xyz = _floats(el.get("xyz"), 3, "origin xyz", file, element, default=(0.0, 0.0, 0.0))
    rpy = _floats(el.get("rpy"), 3, "origin rpy", file, element, default=(0.0, 0.0, 0.0))
    m[:3, :3] = matrix_from_quaternion(quaternion_from_euler(np.array(rpy)))
    m[:3, 3] = xyz
    return m


def _geometry(
    col, element: str, file, package_roots, allow_absolute, resolve: bool = True
) -> Geometry:
    """One ``<collision>`` (or ``<visual>``) element as a :class:`Geometry`.

    Raises :class:`_Unparsable` for what urdfdom cannot parse either (the
    caller drops the element), :class:`ModelError` for the rest. With
    ``resolve=False`` (visual elements) a mesh file is not looked up.
    """
    origin = _origin(col.find("origin"), file, element)
    geo = col.find("geometry")
    children = [c for c in geo] if geo is not None else []
    if geo is None or not children:
        raise _Unparsable(
            "has no geometry",
            file=file,
            element=element,
            hint="add <geometry> with a box, cylinder, sphere or mesh",
        )
    shape = children[0]  # urdfdom reads the first one too
    kind = shape.tag
    if kind not in GEOMETRY_TYPES:
        raise _Unparsable(
            f"geometry '{kind}' is not supported",
            file=file,
            element=element,
            hint=f"use one of {', '.join(GEOMETRY_TYPES)}",
        )
    if kind == "box":
        size = _floats(shape.get("size"), 3, "box size", file, element)
        if min(size) <= 0:
            raise ModelError(
                f"box size {size} must be positive",
                file=file,
                element=element,
                hint="give three positive edge lengths",
            )
        return Geometry("box", size, origin)
    if kind == "cylinder":
        r = _float_attr(shape, "radius", "cylinder radius", file, element)
        length = _float_attr(shape, "length", "cylinder length", file, element)
        if r <= 0 or length <= 0:
            raise ModelError(
                f"cylinder radius {r} and length {length} must be positive",
                file=file,
                element=element,
                hint="give positive sizes",
            )
        return Geometry("cylinder", (r, length), origin)
    if kind == "sphere":
        r = _float_attr(shape, "radius", "sphere radius", file, element)
        if r <= 0:
            raise ModelError(
                f"sphere radius {r} must be positive",
                file=file,
                element=element,
                hint="give a positive radius",
            )
        return Geometry("sphere", (r,), origin)
    uri = shape.get("filename")
    if not uri:
        raise _Unparsable(
            "mesh has no filename", file=file, element=element, hint='add filename="package://..."'
        )
    scale = _floats(shape.get("scale"), 3, "mesh scale", file, element, default=(1.0, 1.0, 1.0))
    if min(abs(s) for s in scale) == 0:
        raise ModelError(
            f"mesh scale {scale} has a zero",
            file=file,
            element=element,
            hint="use non-zero scale factors",
        )
    if not resolve:
        return Geometry("mesh", scale, origin, uri=uri)
    path = resolve_resource(uri, file, package_roots, allow_absolute, element)
    return Geometry("mesh", scale, origin, filename=str(path), uri=uri)


def _link(el, name: str, file, package_roots, allow_absolute) -> tuple[LinkData, list]:
    """A ``<link>``'s collision geometry; returns it and the elements urdfdom would drop.

    urdfdom 6 drops a ``<collision>`` or ``<visual>`` element it cannot parse
    (an unknown geometry kind such as ``<plane>`` or ``<cdf>``, a mesh scale
    of 4 values, a missing attribute) and loads the rest of the file. So does
    this reader, with one warning per dropped collision element saying what
    is lost, and one for all dropped visual elements of the file (they are
    drawn only). Everything else wrong in a collision element is an error; in
    a visual element, which nothing here uses, only what urdfdom drops counts.
    """
    link = LinkData(name)
    dropped: list = []
    lost: list[tuple[str, _Unparsable]] = []
    for i, col in enumerate(el.findall("collision")):
        try:
            link.collisions.append(
                _geometry(col, f"link '{name}' collision {i}", file, package_roots, allow_absolute)
            )
        except _Unparsable as exc:
            dropped.append(col)
            lost.append((f"link '{name}' collision {i}", exc))
    for element, exc in lost:
        left = (
            f"link '{name}' has no collision geometry left"
            if not link.collisions
            else f"link '{name}' keeps {len(link.collisions)} other collision element(s)"
        )
        warn_quirk(
            f"{exc.message}: the element is dropped (urdfdom drops it too); {left}",
            file=file,
            element=element,
        )
    for i, vis in enumerate(el.findall("visual")):
        element = f"link '{name}' visual {i}"
        try:
            _geometry(vis, element, file, package_roots, allow_absolute, resolve=False)
        except _Unparsable as exc:
            dropped.append(vis)
            warn_quirk(
                f"{exc.message}: the element is dropped (urdfdom drops it too; it is only drawn)",
                file=file,
                element=element,
                group="visual dropped",
            )
        except ModelError:
            pass  # urdfdom keeps it, and nothing here reads visual geometry
    return link, dropped


def _joint(el, file, names: set[str]) -> JointData:
    name = el.get("name")
    if not name:
        raise ModelError(
            "a <joint> has no name",
            file=file,
            element=f"line {el.sourceline}",
            hint="give every joint a unique name",
        )
    element = f"joint '{name}'"
    if name in names:
        raise ModelError(
            "joint name is used twice",
            file=file,
            element=element,
            hint="give every joint a unique name",
        )
    jtype = el.get("type")
    if jtype not in JOINT_TYPES:
        raise ModelError(
            f"type {jtype!r} is not supported",
            file=file,
            element=element,
            hint=f"use one of {', '.join(JOINT_TYPES)}",
        )
    ends = {}
    for tag in ("parent", "child"):
        sub = el.find(tag)
        if sub is None or not sub.get("link"):
            raise ModelError(
                f"<{tag} link=...> is missing",
                file=file,
                element=element,
                hint=f'add <{tag} link="..."/>',
            )
        ends[tag] = sub.get("link")
    origin = _origin(el.find("origin"), file, element)
    axis_el = el.find("axis")
    axis = np.array(
        _floats(
            axis_el.get("xyz") if axis_el is not None else None,
            3,
            "axis",
            file,
            element,
            default=(1.0, 0.0, 0.0),
        )
    )
    norm = np.linalg.norm(axis)
    if jtype in (*JointType.ONE_DOF, JointType.PLANAR) and norm < 1e-12:
        raise ModelError(
            "axis is the zero vector",
            file=file,
            element=element,
            hint='give a non-zero axis, e.g. xyz="0 0 1"',
        )
    axis = axis / norm if norm > 0 else axis
    lower, upper, velocity, quirk = _joint_limits(el, jtype, file, element)
    mimic = _joint_mimic(el, jtype, file, element)
    j = JointData(
        name, jtype, ends["parent"], ends["child"], origin, axis, lower, upper, velocity, mimic
    )
    if quirk == "no limit":
        j.quirk = quirk
        if jtype == JointType.REVOLUTE:
            j.type, j.written_type = JointType.CONTINUOUS, JointType.REVOLUTE
    return j


def _joint_limits(el, jtype: str, file, element: str):
    """``(lower, upper, velocity, quirk)`` of a joint's ``<limit>``; quirk "no limit" when
    the limits are huge or inverted (read as none, as Bullet does)."""
    lower = upper = velocity = None
    quirk = None
    lim = el.find("limit")
    if jtype in JointType.LIMITED:
        if lim is None:
            raise ModelError(
                f"a {jtype} joint needs a <limit>",
                file=file,
                element=element,
                hint="add <limit lower=... upper=... effort=... velocity=.../>",
            )
        lower = _limit_attr(lim, "lower", file, element)
        upper = _limit_attr(lim, "upper", file, element)
        if math.isinf(lower) or math.isinf(upper):
            quirk = "no limit"
            warn_quirk(
                f"limit [{lim.get('lower')}, {lim.get('upper')}] beyond the {_cap():g} cap "
                "(max_coordinate) is read as no limit (urdfdom accepts any magnitude)",
                file=file,
                element=element,
                group="huge limits",
            )
        elif lower > upper:
            quirk = "no limit"
            warn_quirk(
                f"limit lower {lower:g} > upper {upper:g} is read as no limit (Bullet's "
                "convention; urdfdom accepts it)",
                file=file,
                element=element,
                group="lower > upper",
            )
        if quirk is not None:
            lower = upper = None
    if lim is not None and lim.get("velocity") is not None:
        velocity = _limit_attr(lim, "velocity", file, element)
        if math.isinf(velocity):
            warn_quirk(
                f"velocity {lim.get('velocity')} beyond the {_cap():g} cap (max_coordinate) "
                "is read as no velocity limit",
                file=file,
                element=element,
                group="huge velocity",
            )
            velocity = None
    return lower, upper, velocity, quirk


def _joint_mimic(el, jtype: str, file, element: str):
    """``(leader, multiplier, offset)`` of a joint's ``<mimic>``, or None."""
    mimic = None
    mim = el.find("mimic")
    if mim is not None:
        leader = mim.get("joint")
        if not leader:
            raise ModelError(
                "<mimic> names no joint", file=file, element=element, hint='add joint="LEADER"'
            )
        mult = _float_attr(mim, "multiplier", "mimic multiplier", file, element, default=1.0)
        off = _float_attr(mim, "offset", "mimic offset", file, element, default=0.0)
        if jtype == JointType.FIXED:
            warn_quirk(
                "a fixed joint cannot mimic; the <mimic> tag is ignored (urdfdom ignores it too)",
                file=file,
                element=element,
                group="fixed mimic",
            )
        elif jtype not in JointType.ONE_DOF:
            raise ModelError(
                f"a {jtype} joint cannot mimic",
                file=file,
                element=element,
                hint="only revolute, continuous and prismatic joints can mimic",
            )
        else:
            mimic = (leader, mult, off)
    return mimic


def _limit_attr(lim, attr: str, file, element) -> float:
    """A ``<limit>`` number: missing is 0 (as urdfdom reads it), ±inf past the cap.

    Files write ±999999, ±1e16 or ±1.79e308 for "no limit", and urdfdom accepts
    any magnitude; no real joint travels 1e4 m or rad (``max_coordinate``).
    """
    text = lim.get(attr)
    if text is None:
        return 0.0
    try:
        v = float(text.strip())
    except ValueError:
        raise ModelError(
            f"limit {attr} {text!r} is not a number",
            file=file,
            element=element,
            hint="write a number",
        ) from None
    if math.isnan(v):
        raise ModelError(
            f"limit {attr} {text!r} is not finite",
            file=file,
            element=element,
            hint="use finite numbers (no nan)",
        )
    if abs(v) > _cap():
        return math.copysign(math.inf, v)
    return v


def parse_urdf(
    path: str | os.PathLike[str],
    package_roots: Sequence[str | os.PathLike[str]] = (),
    allow_absolute: bool = False,
) -> UrdfData:
    """Parse and validate a URDF file.

    Raises
    ------
    ModelError
        For malformed XML, entity declarations, unknown joint types, bad
        numbers, dangling or duplicate names, a link with two parents, a
        kinematic loop, several roots, mimic problems and missing meshes.

    Warns
    -----
    QuirkWarning
        For each collision element dropped as urdfdom drops it (an unknown
        geometry kind, numbers it cannot parse), naming what the link has left;
        for dropped visual elements; for limits read as "no limit".
    """
    check_path(path, "path")
    for root in check_sequence(package_roots, "package_roots", what="folders"):
        check_path(root, "a package root")
    check_bool(allow_absolute, "allow_absolute")
    with grouped_quirks():
        try:
            return _parse_urdf(path, package_roots, allow_absolute)
        except _Unparsable as exc:  # outside visual and collision elements: an error
            raise ModelError(
                exc.message, file=exc.file, element=exc.element, hint=exc.hint
            ) from None


def _parse_urdf(path, package_roots, allow_absolute) -> UrdfData:
    file = str(path)
    root_el, data = read_xml(path, "URDF")
    if root_el.tag != "robot":
        raise ModelError(
            f"the root element is <{root_el.tag}>, not <robot>",
            file=file,
            hint="is this a URDF? (xacro files must be expanded first)",
        )
    links: dict[str, LinkData] = {}
    changed = False  # elements dropped: yourdfpy gets the bytes without them
    for el in root_el.findall("link"):
        name = el.get("name")
        if not name:
            raise ModelError(
                "a <link> has no name",
                file=file,
                element=f"line {el.sourceline}",
                hint="give every link a unique name",
            )
        if name in links:
            raise ModelError(
                "link name is used twice",
                file=file,
                element=f"link '{name}'",
                hint="give every link a unique name",
            )
        links[name], dropped = _link(el, name, file, package_roots, allow_absolute)
        for sub in dropped:
            sub.getparent().remove(sub)
            changed = True
    if not links:
        raise ModelError("the robot has no links", file=file, hint="add at least one <link>")
    joints: dict[str, JointData] = {}
    parent_of: dict[str, str] = {}
    for el in root_el.findall("joint"):
        j = _joint(el, file, set(joints))
        for end in (j.parent, j.child):
            if end not in links:
                raise ModelError(
                    f"link '{end}' does not exist",
                    file=file,
                    element=f"joint '{j.name}'",
                    hint="fix the link name",
                )
        if j.child in parent_of:
            raise ModelError(
                f"link '{j.child}' has two parent joints ('{parent_of[j.child]}' and '{j.name}')",
                file=file,
                element=f"joint '{j.name}'",
                hint="URDF describes trees: every link has at most one parent joint",
            )
        parent_of[j.child] = j.name
        joints[j.name] = j
    roots = [n for n in links if n not in parent_of]
    if len(roots) != 1:
        raise ModelError(
            "the joints form a kinematic loop"
            if not roots
            else f"the robot has {len(roots)} root links ({', '.join(sorted(roots)[:5])})",
            file=file,
            hint="connect all links into one tree with a single root",
        )
    ordered = _tree_order(roots[0], joints, file)
    if len(ordered) != len(joints):
        raise ModelError(
            "the joints form a kinematic loop",
            file=file,
            hint="URDF describes trees; remove the joint closing the loop",
        )
    _check_mimic(joints, file)
    name = root_el.get("name") or Path(file).stem
    if changed:  # yourdfpy refuses unknown geometry kinds: hand it what was kept
        data = etree.tostring(root_el, xml_declaration=True, encoding="UTF-8")
    return UrdfData(file, name, links, ordered, roots[0], data)


def _tree_order(root: str, joints: dict[str, JointData], file) -> list[JointData]:
    """Joints in depth-first pre-order from the root, siblings in document order."""
    children: dict[str, list[JointData]] = {}
    for j in joints.values():
        children.setdefault(j.parent, []).append(j)
    order, seen = [], {root}
    stack = list(reversed(children.get(root, [])))
    while stack:
        j = stack.pop()
        if j.child in seen:  # pragma: no cover - excluded by the one-parent rule
            raise ModelError("the joints form a kinematic loop", file=file)
        seen.add(j.child)
        order.append(j)
        stack.extend(reversed(children.get(j.child, [])))
    return order


def _check_mimic(joints: dict[str, JointData], file) -> None:
    """Resolve mimic tags leniently, then hold zero-width joints (both with warnings).

    * a mimic of a joint that does not exist: the joint becomes independent
      (MoveIt logs this and keeps loading);
    * a revolute or prismatic joint whose limits have zero width (lower =
      upper, written or read as 0): held at its only value, as a fixed joint;
    * a mimic of a fixed or held joint: held at ``multiplier · value + offset``.

    A mimic cycle, or a mimic of a planar or floating joint, has no meaning and
    is refused.
    """
    for j in joints.values():
        if j.mimic is not None and j.mimic[0] not in joints:
            warn_quirk(
                f"mimics joint '{j.mimic[0]}', which does not exist; the joint is "
                "independent (as MoveIt makes it)",
                file=file,
                element=f"joint '{j.name}'",
            )
            j.mimic = None
    for j in joints.values():
        if j.mimic is None:
            continue
        seen = [j.name]
        cur = j
        while cur.mimic is not None:
            leader = cur.mimic[0]
            if leader in seen:
                raise ModelError(
                    f"mimic cycle: {' -> '.join([*seen, leader])}",
                    file=file,
                    element=f"joint '{j.name}'",
                    hint="one joint of the cycle must not mimic",
                )
            seen.append(leader)
            cur = joints[leader]
        if cur.type in JointType.BASE:
            raise ModelError(
                f"mimics '{cur.name}', a {cur.type} joint",
                file=file,
                element=f"joint '{j.name}'",
                hint="mimic a revolute, continuous or prismatic joint",
            )
    for j in joints.values():
        if (
            j.mimic is None
            and j.quirk is None
            and j.type in JointType.LIMITED
            and j.lower == j.upper
        ):
            why = f"its limits have zero width ([{j.lower:g}, {j.upper:g}])"
            _hold(j, float(j.lower), file, why, "zero width")
    changed = True
    while changed:  # a follower of a held joint is held too, and so are its followers
        changed = False
        for j in joints.values():
            if j.mimic is not None and joints[j.mimic[0]].type == JointType.FIXED:
                leader = joints[j.mimic[0]]
                value = j.mimic[1] * (leader.held or 0.0) + j.mimic[2]
                _hold(j, value, file, f"it mimics '{leader.name}', a fixed joint", "mimics fixed")
                changed = True


def _hold(j: JointData, value: float, file, why: str, group: str) -> None:
    """Turn ``j`` into a fixed joint at ``value`` (its motion folded into the origin)."""
    from ..topology import matrix_from_quaternion

    motion = np.eye(4)
    if j.type in JointType.ROTATING:
        half = 0.5 * value
        q = np.array([*(np.sin(half) * j.axis), np.cos(half)])
        motion[:3, :3] = matrix_from_quaternion(q)
    elif j.type == JointType.PRISMATIC:
        motion[:3, 3] = value * j.axis
    warn_quirk(
        f"{why}; held at {value:g} as a fixed joint",
        file=file,
        element=f"joint '{j.name}'",
        group="held: " + group,
    )
    j.origin = j.origin @ motion
    j.written_type = j.written_type or j.type
    j.type, j.quirk, j.held, j.mimic = JointType.FIXED, "held", value, None
