"""MoveIt ``PlanningScene`` diffs (``is_diff: true``) applied to a loaded scene.

:func:`apply_planning_scene` edits a :class:`~cspace_ompl.scene.Scene` in place, as
MoveIt's ``PlanningScene::setPlanningSceneDiffMsg`` does, through the live world and
the checker's run-time attachments (no checker rebuild):

=====================================================  ==================================
message part                                           effect
=====================================================  ==================================
``world.collision_objects[]`` ``operation: ADD`` (0)   adds the object; an ADD of an id
                                                       that exists replaces that object
``... REMOVE`` (1)                                     removes every obstacle of the id
``... APPEND`` (2)                                     adds shapes to the object (named
                                                       ``id/k``, k continuing); an id
                                                       that does not exist is added
``... MOVE`` (3)                                       moves the object rigidly to its
                                                       new ``pose``; or, without
                                                       ``pose``, sets its shapes' poses
                                                       (``primitive_poses`` then
                                                       ``mesh_poses``, in order)
``robot_state.attached_collision_objects[]``           ``object.operation`` ADD
                                                       attaches: the object's shapes
                                                       (posed in ``link_name``'s frame
                                                       unless a ``header.frame_id``
                                                       says otherwise), or, with no
                                                       shapes, the world object of that
                                                       id at its pose; REMOVE detaches
                                                       it back into the world at its
                                                       pose
``robot_state.joint_state``                            the state whose link frames the
                                                       diff's poses are given in (on
                                                       top of the scene's robot state)
=====================================================  ==================================

Operations are numbers 0-3 or names in any case. Refused with a clear error (naming
the key path): a message without ``is_diff: true``, and in a diff an allowed collision
matrix, link padding or scale, fixed frame transforms, planes
and mesh ``resource`` files (as in full scenes). Object ids of the scene file are
known (``Scene.objects``); in a project scene every obstacle is an object of its own.
Goal frames stay those of the loaded files.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import check_path
from ..errors import CspaceError, InputError, SceneError
from ._fields import read_yaml
from ._moveit import (
    _OPERATIONS,
    _SCENE_KEYS,
    RobotState,
    _at,
    _collision_object,
    _Doc,
    _Frames,
    check_state_joints,
    octomap_obstacle,
    operation_code,
)
from ._moveit_keys import ATTACHED_KEYS, OBJECT_KEYS

__all__ = ["DiffReport", "apply_planning_scene"]

ADD, REMOVE, APPEND, MOVE = 0, 1, 2, 3


@dataclass
class DiffReport:
    """What a diff did: object ids per operation, and the world version after it."""

    file: str
    added: list[str] = field(default_factory=list)
    removed: list[str] = field(default_factory=list)
    appended: list[str] = field(default_factory=list)
    moved: list[str] = field(default_factory=list)
    attached: list[str] = field(default_factory=list)
    detached: list[str] = field(default_factory=list)
    world_version: int = 0


def apply_planning_scene(scene, doc_or_file, *, data: Any = None) -> DiffReport:
    """Apply a MoveIt ``PlanningScene`` diff to ``scene`` (see the module docstring).

    Parameters
    ----------
    scene : Scene
        Edited in place: its checker's world and attached objects.
    doc_or_file : path or mapping
        A YAML file holding the message, or the message already parsed.

    Raises
    ------
    SceneError
        Not a diff, refused parts, unknown ids, frames or links, bad values;
        the error names the file and the key path.
    """
    if not all(hasattr(scene, a) for a in ("checker", "model", "robot_state")):  # a Scene
        raise InputError(f"scene {type(scene).__name__} is not a Scene", hint="pass a loaded Scene")
    if isinstance(doc_or_file, Mapping):
        file, data = "<planning scene diff>", doc_or_file
    else:
        file = os.fspath(check_path(doc_or_file, "doc_or_file"))
        data = read_yaml(file, "planning scene diff") if data is None else data
    doc = _Doc(file)
    if data is None:
        raise doc.fail("", "the planning scene diff is empty", "write a PlanningScene message")
    msg = doc.mapping(data, "", _SCENE_KEYS)
    if msg.get("is_diff") is not True:
        raise doc.fail(
            "is_diff",
            "this planning scene is not a diff (is_diff: true is missing)",
            "set is_diff: true to edit the loaded scene, or load the file as the scene",
        )
    _refuse_whole_scene_parts(doc, msg)
    state = doc.robot_state(msg.get("robot_state"), "robot_state")
    model = scene.model
    check_state_joints(doc, state, model)
    base = scene.robot_state if scene.robot_state is not None else RobotState()
    merged = RobotState(
        joints={**base.joints, **state.joints},
        multi_dof={**base.multi_dof, **state.multi_dof},
        attached=state.attached,
        where="robot_state",
    )
    frames = _Frames(doc, model, merged)
    report = DiffReport(file)
    edit = _Editor(doc, scene, frames, report)
    world = doc.sub(msg, "world", "", ("collision_objects", "octomap"))
    for i, v in enumerate(doc.items(world, "collision_objects", "world")):
        edit.collision_object(v, f"world.collision_objects[{i}]")
    octo = octomap_obstacle(doc, world, frames)
    if octo is not None:  # as MoveIt: a diff's octomap replaces the scene's
        w = scene.checker.world
        edit._do("world.octomap", _replace_octomap, w, octo)
        report.added.append(octo.name)
    for where, v in state.attached:
        edit.attached_object(v, where)
    report.world_version = scene.checker.world.version
    return report


def _replace_octomap(world, octo) -> None:
    if octo.name in world:
        world.remove(octo.name)
    world.add(octo)


def _refuse_whole_scene_parts(doc: _Doc, msg: Mapping) -> None:
    acm = msg.get("allowed_collision_matrix") or {}
    if isinstance(acm, Mapping) and any(acm.get(k) for k in acm):
        raise doc.fail(
            "allowed_collision_matrix",
            "an allowed collision matrix in a diff is not supported",
            "put the allowed pairs in the scene file",
        )
    for key in ("link_padding", "link_scale", "fixed_frame_transforms"):
        if msg.get(key):
            raise doc.fail(key, f"{key} in a diff is not supported", f"put {key} in the scene file")


class _Editor:
    """The edits of one diff, each placed in the diff file if it fails."""

    def __init__(self, doc: _Doc, scene, frames: _Frames, report: DiffReport) -> None:
        self.doc, self.scene, self.frames, self.report = doc, scene, frames, report
        self.checker = scene.checker
        self.world = scene.checker.world

    # -- the scene's objects ------------------------------------------------------------
    def _names(self, oid: str) -> list[str]:
        """The obstacles of object ``oid`` in the world (empty if none)."""
        names = self.scene.objects.get(oid)
        if names is None:
            return [oid] if oid in self.world else []
        return [n for n in names if n in self.world]

    def _ids(self) -> str:
        ids = sorted({*self.scene.objects, *self.world.names})
        return ", ".join(ids[:10]) + (", ..." if len(ids) > 10 else "") if ids else "none"

    def _do(self, where: str, fn, *args):
        try:
            return fn(*args)
        except CspaceError as exc:
            raise exc.relocate(file=self.doc.file, element=where, kind=SceneError) from None

    def _object(self, v: Any, where: str) -> tuple[str, dict, int]:
        obj = self.doc.mapping(v, where, OBJECT_KEYS)
        if obj.get("id") in (None, ""):
            raise self.doc.fail(_at(where, "id"), "the collision object has no id", "give it an id")
        oid = self.doc.text(obj["id"], _at(where, "id"))
        op = operation_code(self.doc, obj.get("operation", 0), _at(where, "operation"))
        return oid, {k: x for k, x in obj.items() if k != "operation"}, op

    def _shapes(self, obj: dict, where: str, default_frame: str = ""):
        """The object's obstacles in the root frame."""
        _, obs = _collision_object(
            self.doc, obj, where, self.frames, default_frame=default_frame, register=False
        )
        return obs

    def _has_shapes(self, obj: dict) -> bool:
        return bool(obj.get("primitives") or obj.get("meshes"))

    # -- world.collision_objects ----------------------------------------------------------
    def collision_object(self, v: Any, where: str) -> None:
        oid, obj, op = self._object(v, where)
        names = self._names(oid)
        if op == APPEND and not names:
            op = ADD  # MoveIt: appending to an object that does not exist adds it
        if op == ADD:
            obs = self._shapes(obj, where)
            for n in names:  # an ADD of an existing id replaces the object
                self._do(where, self.world.remove, n)
            for o in obs:
                self._do(where, self.world.add, o)
            self.scene.objects[oid] = [o.name for o in obs]
            self.scene.object_poses[oid] = self._base(obj, where)
            self.report.added.append(oid)
            return
        if not names:
            raise self.doc.fail(
                _at(where, "id"),
                f"{_OPERATIONS[op]}: the scene has no object '{oid}'",
                f"objects: {self._ids()}",
            )
        if op == REMOVE:
            for n in names:
                self._do(where, self.world.remove, n)
            self.scene.objects.pop(oid, None)
            self.scene.object_poses.pop(oid, None)
            self.report.removed.append(oid)
        elif op == APPEND:
            obs = self._shapes({**obj, "id": f"{oid}/+"}, where)
            k, taken = len(names), set(self.world.names)
            for o in obs:
                while f"{oid}/{k}" in taken:
                    k += 1
                o.name = f"{oid}/{k}"
                taken.add(o.name)
                self._do(where, self.world.add, o)
            self.scene.objects[oid] = [*names, *(o.name for o in obs)]
            self.report.appended.append(oid)
        else:
            self._move(oid, obj, names, where)
            self.report.moved.append(oid)

    def _move(self, oid: str, obj: dict, names: list[str], where: str) -> None:
        frame = self.doc.sub(obj, "header", where).get("frame_id") or ""
        frame = self.doc.text(frame, _at(where, "header.frame_id"))
        base = self.frames.pose(frame, _at(where, "header.frame_id"))
        if obj.get("pose") is not None:  # rigidly, from its pose to the new one
            new = base @ self.doc.pose(obj.get("pose"), _at(where, "pose"))
            old = self._object_pose(oid, names)
            delta = new @ np.linalg.inv(old)
            for n in names:
                self._do(where, self.world.move, n, delta @ self.world.obstacle(n).pose)
            self.scene.object_poses[oid] = new
            return
        poses = [
            base @ self.doc.pose(p, f"{where}.{key}[{i}]")
            for key in ("primitive_poses", "mesh_poses")
            for i, p in enumerate(self.doc.items(obj, key, where))
        ]
        if len(poses) != len(names):
            raise self.doc.fail(
                _at(where, "pose"),
                f"MOVE of '{oid}' gives {len(poses)} shape poses for its {len(names)} shapes",
                "give the object's new pose (pose:), or one pose per shape",
            )
        for n, T in zip(names, poses):
            self._do(where, self.world.move, n, T)

    def _base(self, obj: dict, where: str, default_frame: str = "") -> np.ndarray:
        """The object's own pose in the root frame: its frame's pose times ``pose``."""
        frame = self.doc.sub(obj, "header", where).get("frame_id") or default_frame
        frame = self.doc.text(frame, _at(where, "header.frame_id"))
        base = self.frames.pose(frame, _at(where, "header.frame_id"))
        return base @ self.doc.pose(obj.get("pose"), _at(where, "pose"))

    def _object_pose(self, oid: str, names: list[str]) -> np.ndarray:
        pose = self.scene.object_poses.get(oid)
        if pose is None:  # a project scene's obstacle: its own pose
            pose = self.world.obstacle(names[0]).pose
        return pose

    # -- robot_state.attached_collision_objects --------------------------------------------
    def attached_object(self, v: Any, where: str) -> None:
        doc = self.doc
        a = doc.mapping(v, where, ATTACHED_KEYS)
        link = doc.text(a.get("link_name") or "", _at(where, "link_name"))
        if link not in self.scene.model.links:
            raise doc.fail(
                _at(where, "link_name"),
                f"'{link}' is not a link of the robot",
                "attach the object to a robot link",
            )
        oid, obj, op = self._object(a.get("object"), _at(where, "object"))
        touch = tuple(
            doc.text(t, f"{where}.touch_links[{i}]")
            for i, t in enumerate(doc.items(a, "touch_links", where))
        )
        T_link = self.frames.pose(link, _at(where, "link_name"))
        to_link = np.linalg.inv(T_link)
        chk = self.checker
        if op == ADD:
            if self._has_shapes(obj):
                obs = self._shapes(obj, _at(where, "object"), default_frame=link)
                for n in self._names(oid):  # the world object of that id is replaced
                    self._do(where, self.world.remove, n)
                self.scene.objects.pop(oid, None)
                self.scene.object_poses.pop(oid, None)
                for o in obs:
                    self._do(where, chk.attach, o, link, None, to_link @ o.pose, touch)
                names = [o.name for o in obs]
            else:  # attach the world object of that id where it is
                names = self._names(oid)
                if not names:
                    raise doc.fail(
                        _at(where, "object.id"),
                        f"object '{oid}' has no shapes and the world has no object of that id",
                        "give its shapes, or add it to the world first",
                    )
                for n in names:
                    pose = to_link @ self.world.obstacle(n).pose
                    self._do(where, chk.attach, n, link, None, pose, touch)
                self.scene.objects.pop(oid, None)
                self.scene.object_poses.pop(oid, None)
            self.scene.attached_objects[oid] = names
            self.report.attached.append(oid)
        elif op == REMOVE:
            names = self.scene.attached_objects.pop(oid, None) or [oid]
            for n in names:
                ob = self._do(where, chk.detach, n, None, False)
                ob.pose = T_link @ ob.pose  # into the world where it is now
                self._do(where, self.world.add, ob)
            self.scene.objects[oid] = list(names)
            self.scene.object_poses.pop(oid, None)  # its shapes' own poses from now on
            self.report.detached.append(oid)
        else:
            raise doc.fail(
                _at(where, "object.operation"),
                f"attached objects take ADD or REMOVE, not {_OPERATIONS[op]}",
                "detach (REMOVE) and attach (ADD) again",
            )
