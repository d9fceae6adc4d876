"""A robot checker in another process: its recipe, its fingerprint, and keeping it in step.

A :class:`~cspace_ompl.collision.RobotChecker` holds FCL objects and compiled
buffers, which cannot be sent to another process; what it was built from can.
:func:`checker_recipe` is that: the robot model, the planning group, the world
(pickled as arrays: :meth:`World.__getstate__`), the allowed collisions (the
SRDF's and the ACM's, already merged), the self-collision switch, padding,
resolution, modes, and the objects attached at run time. :func:`checker_from_recipe`
builds the same checker there; mesh arrays, sphere covers, pair tables and the
ahead-of-time kernels come from the disk model cache (:mod:`cspace_ompl._diskcache`),
so a replica of the 7-DoF mesh arm costs about 50 ms, not a cold load.
``pickle.dumps(checker)`` goes through the recipe (:meth:`RobotChecker.__reduce__`).

A replica follows its original's edits without a rebuild:

* :func:`world_update` -- what a replica at world version ``v`` needs: the
  obstacles of the rows edited since ``v`` (``World.changes_since``) and the
  names of all of them; the whole world when the log does not reach back.
* :func:`apply_world_update` -- replays that on the replica's world by name
  (remove the names that are gone, move or re-pad or replace the edited ones,
  add the new ones). Row order may differ from the original's (removal swaps
  rows), which no verdict depends on.
* :func:`attached_state` / :func:`apply_attached` -- the run-time attachments in
  order; a replica whose list differs detaches (drops) its own and attaches the
  original's again, by ``pose_in_link``.

:func:`fingerprint` hashes what a verdict depends on -- robot, group, pairs,
settings, world contents (order-free), attachments -- so the two ends can prove
they agree after an update (:func:`world_digest` is its world part).
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

__all__ = [
    "apply_attached",
    "apply_update",
    "apply_world_update",
    "attached_state",
    "checker_from_recipe",
    "checker_recipe",
    "fingerprint",
    "world_digest",
    "world_update",
]


def checker_recipe(chk) -> dict[str, Any]:
    """Plain, picklable data that :func:`checker_from_recipe` rebuilds ``chk`` from."""
    with chk.world._lock:
        return {
            "class": type(chk),  # pickled by reference (no import of _checker here)
            "model": chk.model,
            "group": chk.group,
            "world": chk.world,
            "acm": sorted(tuple(sorted(p)) for p in chk.allowed),
            "self_collision": chk._self_collision,
            "padding": chk.padding,
            "resolution": chk.resolution,
            "mode": chk.mode,
            "motion": chk.motion,
            "attached": attached_state(chk),
        }


def checker_from_recipe(recipe: dict[str, Any]):
    """The :class:`RobotChecker` a :func:`checker_recipe` describes."""
    chk = recipe["class"](
        recipe["model"],
        recipe["world"],
        joints=recipe["group"],
        acm=[tuple(p) for p in recipe["acm"]],
        self_collision=recipe["self_collision"],
        padding=recipe["padding"],
        resolution=recipe["resolution"],
        mode=recipe["mode"],
        motion=recipe["motion"],
    )
    apply_attached(chk, recipe["attached"])
    return chk


# -- the world ---------------------------------------------------------------------
def world_update(world, since: int | None) -> dict[str, Any]:
    """What a replica at version ``since`` (None: it has nothing) needs to reach
    ``world.version``: ``{version, names, rows: [(Obstacle, own padding)], full}``."""
    with world._lock:
        rows = None if since is None else world.changes_since(since)
        M = len(world)
        if rows is None:
            rows = range(M)
        picked = sorted(r for r in rows if r < M)
        return {
            "version": world.version,
            "padding": world.padding,
            "names": list(world.names),
            "rows": [(world.obstacles[r], float(world._own[r])) for r in picked],
            "full": since is None or world.changes_since(since) is None,
        }


def _same_geometry(a, b) -> bool:
    if a.kind != b.kind or tuple(a.size) != tuple(b.size):
        return False
    if a.kind != "mesh":
        return True
    if a.filename != b.filename:
        return False
    if (a.vertices is None) != (b.vertices is None):
        return False
    return a.vertices is None or (
        np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
    )


def apply_world_update(world, update: dict[str, Any]) -> None:
    """Replay :func:`world_update`'s ``update`` on a replica's ``world``, by name."""
    if update["padding"] != world.padding:
        raise ValueError("the world padding of a replica cannot change")  # our bug
    keep = set(update["names"])
    for name in [n for n in world.names if n not in keep]:
        world.remove(name)
    for ob, pad in update["rows"]:
        if ob.name in world:
            mine = world.obstacle(ob.name)
            if not _same_geometry(mine, ob):
                world.remove(ob.name)
                world.add(ob, padding=pad)
                continue
            if not np.array_equal(mine.pose, ob.pose):
                world.move(ob.name, ob.pose)
            if world.own_padding(ob.name) != pad:
                world.set_padding(ob.name, pad)
        else:
            world.add(ob, padding=pad)


def world_digest(world) -> str:
    """SHA-256 over the world's obstacles by name (kind, size, pose, paddings), order-free."""
    h = hashlib.sha256()
    with world._lock:
        names = list(world.names)
        kind, size, pose = world.obstacles.arrays()
        own = world._own[: len(names)]
        order = np.argsort(np.array(names, dtype=object), kind="stable") if names else []
        h.update(repr(world.padding).encode())
        for i in order:
            h.update(names[i].encode() + b"\0")
            h.update(kind[i].tobytes() + size[i].tobytes() + pose[i].tobytes() + own[i].tobytes())
            mesh = world.obstacles.mesh(i)
            if mesh is not None:
                h.update(str(mesh.filename).encode())
                if mesh.vertices is not None:
                    h.update(np.ascontiguousarray(mesh.vertices).tobytes())
                    h.update(np.ascontiguousarray(mesh.faces).tobytes())
    return h.hexdigest()


# -- attachments -------------------------------------------------------------------
def attached_state(chk) -> list[tuple]:
    """The run-time attachments, in order: ``(Obstacle, link, pose_in_link, touch_links)``."""
    return [
        (e.obstacle, e.link, e.pose_in_link.copy(), tuple(e.touch_links))
        for e in chk._attach.entries.values()
    ]


def _attached_key(state) -> list[tuple]:
    return [(ob.name, link, T.tobytes(), touch) for ob, link, T, touch in state]


def apply_attached(chk, state: list[tuple]) -> None:
    """Make ``chk``'s run-time attachments those of ``state`` (same order)."""
    if _attached_key(attached_state(chk)) == _attached_key(state):
        return
    for name in list(chk._attach.entries):
        chk.detach(name, back_to_world=False)
    for ob, link, T, touch in state:
        chk.attach(ob, link, pose_in_link=T, touch_links=touch)


def apply_update(chk, update: dict[str, Any], attached: list[tuple]) -> None:
    """Bring a replica to its original's world (:func:`world_update`) and attachments.

    Attachments that differ are dropped first (an object detached back into the
    original's world comes back through the world update), then the world is
    replayed, then the original's attachments are made again, in order.
    """
    if _attached_key(attached_state(chk)) != _attached_key(attached):
        for name in list(chk._attach.entries):
            chk.detach(name, back_to_world=False)
    apply_world_update(chk.world, update)
    apply_attached(chk, attached)


# -- proof of agreement ------------------------------------------------------------
def fingerprint(chk) -> str:
    """SHA-256 over what ``chk``'s verdicts depend on (see the module docstring)."""
    h = hashlib.sha256()
    spec = chk.spec
    parts = [
        chk.model.name,
        str(chk.model.file),
        repr(spec.columns),
        repr(sorted(tuple(sorted(p)) for p in chk.allowed)),
        repr(list(chk.self_pairs)),
        repr(list(chk.shape_names)),
        repr(list(chk.shape_link)),
        repr((chk._self_collision, chk.padding, chk.resolution, chk.mode, chk.motion)),
        repr(_attached_key(attached_state(chk))),
        world_digest(chk.world),
    ]
    for p in parts:
        h.update(p.encode() + b"\0")
    for a in (chk._radii, chk._lo, chk._hi, chk._local, chk._radius):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    h.update(np.ascontiguousarray(chk.group.base, dtype=float).tobytes())  # fixed joints
    h.update(np.ascontiguousarray(chk.group.index).tobytes())
    return h.hexdigest()
