"""Robots from URDF: strict loading, joint → subspace mapping, groups, batched FK, SRDF.

>>> import cspace_ompl.robot as cr
>>> model = cr.load_robot("robots/planar_2r.urdf")
>>> model.topology, model.dof
('T²', 2)
"""

from ._adjacency import adjacent_link_pairs, rigid_bodies
from ._attached import AttachedObject, derived_model
from ._group import JointGroup
from ._joint_types import JOINT_TYPES, JointType
from ._kinematics import Kinematics, rotation_about_axis
from ._model import JointRow, RobotModel, load_robot
from ._resources import resolve_resource
from ._srdf import Srdf, parse_srdf
from ._urdf import Geometry, JointData, LinkData, UrdfData, parse_urdf

__all__ = [
    "JOINT_TYPES",
    "AttachedObject",
    "Geometry",
    "JointData",
    "JointGroup",
    "JointRow",
    "JointType",
    "Kinematics",
    "LinkData",
    "RobotModel",
    "Srdf",
    "UrdfData",
    "adjacent_link_pairs",
    "derived_model",
    "load_robot",
    "parse_srdf",
    "parse_urdf",
    "resolve_resource",
    "rigid_bodies",
    "rotation_about_axis",
]

from .._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # a call that does not fit a signature -> InputError
