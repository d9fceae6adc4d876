"""Which links are rigidly connected or adjacent: pairs never checked for self-collision.

MoveIt's setup assistant never checks "Adjacent" link pairs, and links whose
relative pose cannot change are never in a new contact. This module finds them
from the kinematic tree alone:

* a **rigid body** is a set of links joined by fixed joints (held joints
  included); every pair inside one body is rigidly connected;
* two bodies joined by one moving joint are **adjacent** (the parent and
  child of a joint, with whatever is bolted to either);
* a body without collision geometry is transparent, as in the setup
  assistant: the bodies around it are adjacent to each other;
* an attached object (:mod:`~cspace_ompl.robot._attached`) is exempt only
  against the link it is attached to and its touch links, as in MoveIt.
"""

from __future__ import annotations

from collections.abc import Iterable
from itertools import combinations

from .._checks import check_instance, check_sequence, check_str
from ._joint_types import JointType

__all__ = ["adjacent_link_pairs", "rigid_bodies"]


def _check_model(model) -> None:
    from ._model import RobotModel  # it imports this module

    check_instance(model, RobotModel, "model")


def rigid_bodies(model) -> dict[str, int]:
    """Link name → index of its rigid body (links joined by fixed joints share one)."""
    _check_model(model)
    parent = {name: name for name in model.links}

    def find(x: str) -> str:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for j in model.joints:
        if j.type == JointType.FIXED:
            parent[find(j.child)] = find(j.parent)
    roots: dict[str, int] = {}
    return {name: roots.setdefault(find(name), len(roots)) for name in model.links}


def adjacent_link_pairs(model, links_with_geometry: Iterable[str]) -> set[frozenset]:
    """Link pairs that are rigidly connected or adjacent (see the module docstring).

    Parameters
    ----------
    model : RobotModel
    links_with_geometry : iterable of str
        Links that carry collision geometry; the others are transparent.

    Returns
    -------
    set of frozenset
        ``frozenset((link_a, link_b))`` for every such pair of links with
        geometry.
    """
    _check_model(model)
    geom = set(check_sequence(links_with_geometry, "links_with_geometry", what="link names"))
    for name in geom:
        check_str(name, "a link name")
    attached = getattr(model, "attached", {})
    body = rigid_bodies(model)
    # an attached object is exempt against its link and touch links only
    exempt = {
        frozenset((name, other))
        for name, obj in attached.items()
        for other in (obj.link, *obj.touch_links)
        if other in geom
    }
    geom -= set(attached)
    body_has_geom = {body[name] for name in geom}
    neighbours: dict[int, set[int]] = {b: set() for b in set(body.values())}
    for j in model.joints:
        if j.type != JointType.FIXED:
            a, b = body[j.parent], body[j.child]
            if a != b:
                neighbours[a].add(b)
                neighbours[b].add(a)
    adjacent_bodies = {frozenset((a, b)) for a in neighbours for b in neighbours[a]}
    for b in neighbours:
        if b in body_has_geom:
            continue
        # transparent: what touches it touches each other, through chains of such bodies
        reach, stack = set(), [b]
        seen = {b}
        while stack:
            cur = stack.pop()
            for n in neighbours[cur]:
                if n in seen:
                    continue
                seen.add(n)
                if n in body_has_geom:
                    reach.add(n)
                else:
                    stack.append(n)
        adjacent_bodies |= {frozenset(p) for p in combinations(sorted(reach), 2)}
    members: dict[int, list[str]] = {}
    for name in sorted(geom):
        members.setdefault(body[name], []).append(name)
    out = set()
    for names in members.values():
        out |= {frozenset(p) for p in combinations(names, 2)}
    for pair in adjacent_bodies:
        a, b = tuple(pair)
        out |= {frozenset((x, y)) for x in members.get(a, []) for y in members.get(b, [])}
    return out | exempt
