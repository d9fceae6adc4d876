"""Objects attached to a link, and per-link padding and scale: a derived robot model.

MoveIt's ``attached_collision_objects`` are shapes fixed to a robot link: they
move with it, and are checked against the world and against the robot's
links, except the link they are attached to and their ``touch_links``. Here
each attached object becomes a link of its own (named as the object), joined
to its link by a fixed joint, so kinematics, the compiled fast path and FCL
treat it like any other link. The adjacency rules (rigid bodies, adjacent
bodies) do not apply to it: only the attach link and the touch links are
exempt (see :func:`~cspace_ompl.robot.adjacent_link_pairs`).

MoveIt's ``link_padding`` and ``link_scale`` change one link's geometry:
padding inflates each shape as the checker's ``padding`` does; scale
multiplies each shape's dimensions (a mesh is scaled about its own frame's
origin), as MoveIt's ``bodies::Body::setScale`` does.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_instance, check_mapping, check_real, check_sequence, check_str
from ..errors import ModelError
from ._joint_types import JointType
from ._model import RobotModel
from ._urdf import Geometry, JointData, LinkData

__all__ = ["AttachedObject", "derived_model"]


@dataclass
class AttachedObject:
    """Shapes fixed to a robot link.

    Attributes
    ----------
    name : str
        The object's id; it is also the name of its link (for allowed pairs).
    link : str
        The link it is attached to.
    shapes : list of Geometry
        Poses (``origin``) in the link's frame.
    touch_links : tuple of str
        Links it may touch (never checked against it), besides ``link``.
    """

    name: str
    link: str
    shapes: list[Geometry]
    touch_links: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        check_str(self.name, "name")
        check_str(self.link, "link")
        for g in check_sequence(self.shapes, "shapes", what="Geometry objects"):
            check_instance(g, Geometry, "an attached shape")
        for t in check_sequence(self.touch_links, "touch_links", what="link names"):
            check_str(t, "a touch link")


def _scaled(g: Geometry, s: float) -> Geometry:
    if g.kind == "mesh":
        if g.mesh is not None:
            v, f = g.mesh
            return dataclasses.replace(g, mesh=(np.asarray(v) * s, f))
        return dataclasses.replace(g, size=tuple(x * s for x in g.size))
    return dataclasses.replace(g, size=tuple(x * s for x in g.size))


def derived_model(
    model: RobotModel,
    attached: Sequence[AttachedObject] = (),
    link_padding: Mapping[str, float] | None = None,
    link_scale: Mapping[str, float] | None = None,
) -> RobotModel:
    """A copy of ``model`` with attached objects and per-link padding and scale.

    The configuration space is unchanged (attached objects add fixed joints
    only), so configurations, groups and specs of ``model`` apply as they are.

    Raises
    ------
    ModelError
        An unknown link, an object named like a link, a negative padding or a
        non-positive scale.
    """
    check_instance(model, RobotModel, "model")
    for obj in check_sequence(attached, "attached", what="AttachedObject objects"):
        check_instance(obj, AttachedObject, "an attached object")
    for kind, values in (("link_padding", link_padding), ("link_scale", link_scale)):
        if values is not None:
            for name, v in check_mapping(values, kind, what="a mapping of link names").items():
                check_str(name, f"a link name in {kind}")
                check_real(v, f"{kind}['{name}']", finite=False, error=ModelError)
    if not attached and not link_padding and not link_scale:
        return model
    out = copy.copy(model)
    out.links = dict(model.links)
    out.joints = list(model.joints)
    out.attached = dict(getattr(model, "attached", {}))
    for kind, values in (("link_padding", link_padding or {}), ("link_scale", link_scale or {})):
        for name, v in values.items():
            if name not in out.links:
                raise ModelError(
                    f"{kind} names link '{name}', which robot '{model.name}' lacks",
                    file=model.file,
                    element=kind,
                    hint="use a link of the robot",
                )
            v = float(v)
            bad = not np.isfinite(v) or (v < 0 if kind == "link_padding" else v <= 0)
            if bad:
                raise ModelError(
                    f"{kind} {v} of link '{name}' is out of range",
                    file=model.file,
                    element=kind,
                    hint="give a padding >= 0 (metres) or a scale > 0",
                )
            link = out.links[name]
            if kind == "link_padding":
                cols = [dataclasses.replace(g, padding=g.padding + v) for g in link.collisions]
            else:
                cols = [_scaled(g, v) for g in link.collisions]
            out.links[name] = LinkData(name, cols)
    for obj in attached:
        if obj.link not in out.links:
            raise ModelError(
                f"object '{obj.name}' is attached to link '{obj.link}', which robot "
                f"'{model.name}' lacks",
                file=model.file,
                element=f"attached object '{obj.name}'",
                hint="attach it to a link of the robot",
            )
        if obj.name in out.links and obj.name not in out.attached:
            raise ModelError(
                f"attached object '{obj.name}' has the name of a link",
                file=model.file,
                element=f"attached object '{obj.name}'",
                hint="rename the object",
            )
        unknown = [t for t in obj.touch_links if t not in out.links]
        if unknown:
            raise ModelError(
                f"attached object '{obj.name}': touch_links {unknown} are not links",
                file=model.file,
                element=f"attached object '{obj.name}'",
                hint="name links of the robot",
            )
        if obj.name in out.attached:  # re-attached: replace it
            out.joints = [j for j in out.joints if j.child != obj.name]
        out.links[obj.name] = LinkData(obj.name, list(obj.shapes))
        out.joints.append(
            JointData(
                f"{obj.name}/attach",
                JointType.FIXED,
                obj.link,
                obj.name,
                np.eye(4),
                np.array([1.0, 0.0, 0.0]),
                virtual=True,
            )
        )
        out.attached[obj.name] = obj
    out.joint_by_name = {j.name: j for j in out.joints}
    return out
