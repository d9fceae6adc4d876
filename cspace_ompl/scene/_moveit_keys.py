"""The keys of the MoveIt messages that both MoveIt readers walk.

``moveit_msgs/AttachedCollisionObject`` and ``moveit_msgs/CollisionObject``: the
planning-scene reader (:mod:`._moveit`) and the goal-frame resolver
(:mod:`._moveit_goals`) check the same key lists, kept here so that neither
imports the other.
"""

from __future__ import annotations

__all__ = ["ATTACHED_KEYS", "OBJECT_KEYS"]

ATTACHED_KEYS = ("link_name", "object", "touch_links", "detach_posture", "weight")
OBJECT_KEYS = tuple(
    "header pose id type primitives primitive_poses meshes mesh_poses planes plane_poses "
    "subframe_names subframe_poses operation".split()
)
