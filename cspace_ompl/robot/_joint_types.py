"""The URDF joint types, named once, and the groups of them the layers test for.

A joint's ``type`` stays a plain ``str`` (what the URDF wrote, after the loader's
quirk fixes), so it prints, pickles and compares like one; code compares it with
these names instead of spelling the strings again.

>>> from cspace_ompl.robot import JointType
>>> JointType.REVOLUTE, "prismatic" in JointType.ONE_DOF
('revolute', True)
"""

from __future__ import annotations

__all__ = ["JOINT_TYPES", "JointType"]


class _JointTypeNames:
    """Names of the joint types (plain strings) and the groups the code tests for.

    One read-only instance, :data:`JointType`: a namespace, not a type to call.
    """

    __slots__ = ()

    FIXED = "fixed"
    REVOLUTE = "revolute"
    CONTINUOUS = "continuous"
    PRISMATIC = "prismatic"
    PLANAR = "planar"
    FLOATING = "floating"

    #: One coordinate each: the joints of a kinematic chain.
    ONE_DOF = (REVOLUTE, CONTINUOUS, PRISMATIC)
    #: Joints that turn about their axis.
    ROTATING = (REVOLUTE, CONTINUOUS)
    #: Joints whose URDF limits bound their coordinate.
    LIMITED = (REVOLUTE, PRISMATIC)
    #: Multi-coordinate base joints (SE(2), SE(3)); a URDF or SRDF root joint.
    BASE = (PLANAR, FLOATING)
    #: The types of an SRDF virtual joint.
    VIRTUAL = (FIXED, PLANAR, FLOATING)


    def __setattr__(self, name, value):
        raise AttributeError(f"JointType.{name} is read-only")


#: The joint-type names: ``JointType.REVOLUTE`` ... and the groups ``ONE_DOF`` ...
JointType = _JointTypeNames()

#: Joint types and the number of freedoms each contributes.
JOINT_TYPES = {
    JointType.REVOLUTE: 1,
    JointType.CONTINUOUS: 1,
    JointType.PRISMATIC: 1,
    JointType.PLANAR: 3,
    JointType.FLOATING: 6,
    JointType.FIXED: 0,
}
