"""What a checker says about one state beyond valid/invalid: why, and how far.

:func:`collisions` lists every reason a configuration is invalid (bounds,
link–obstacle and link–link contacts, from FCL's narrow phase on every pair),
each a :class:`Collision`: the sentence, with the links and the obstacle as
data, so a caller never has to parse names back out of it;
:func:`clearance` is the smallest robot–obstacle distance, negative inside (the
largest penetration depth FCL's contact query reports). The checker's
``collisions``, ``explain`` and ``clearance`` methods call these with its state.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ._shapes import fcl_transform

__all__ = ["Collision", "clearance", "collisions"]


class Collision(str):
    """One reason a configuration is invalid: the sentence, and who is involved.

    A ``str`` (``"link 'a' hits obstacle 'b'"``), so lists of them print,
    compare and serialise as before, with the parts as attributes: match on
    these, never on the text (a name may contain ``link '...'`` itself).

    Attributes
    ----------
    kind : {"obstacle", "self", "bounds", "nonfinite"}
    links : tuple of str
        The robot links in contact: one for ``"obstacle"``, two for
        ``"self"``, none otherwise.
    obstacle : str or None
        The obstacle's name (kind ``"obstacle"``).
    """

    kind: str
    links: tuple[str, ...]
    obstacle: str | None

    def __new__(cls, text: str, kind: str, links=(), obstacle: str | None = None):
        self = super().__new__(cls, text)
        self.kind = kind
        self.links = tuple(links)
        self.obstacle = obstacle
        return self

    def __reduce__(self):  # pickles whole (process pools), not as a plain str
        return (Collision, (str(self), self.kind, self.links, self.obstacle))


def collisions(chk, q) -> list[Collision]:
    """Every reason ``q`` is invalid: bounds, link–obstacle and link–link contacts."""
    Q = chk._as_batch(q)
    if len(Q) != 1:
        raise InputError("collisions() takes one configuration")
    out = []
    if not np.all(np.isfinite(Q)):
        return [Collision("configuration contains NaN or infinity", "nonfinite")]
    for comp, sl in zip(chk.spec.components, chk.spec.slices):
        msg = comp.bounds_violation(Q[0, sl])
        if msg:
            out.append(Collision(f"out of bounds: {msg}", "bounds"))
    if not chk.shapes:
        return out
    fcl = chk._fcl
    poses = chk.shape_poses(Q)[0]
    for g, obj in enumerate(chk.objects):
        obj.setTransform(fcl_transform(poses[g]))
    from ._cloud_check import collides_row

    seen = set()  # keyed with the kind: an obstacle may share a link's name
    for g in range(len(chk.objects)):
        lname = chk.shape_names[g]
        for m in range(len(chk.world)):
            if chk._world_skip[g, m]:
                continue
            if collides_row(chk, g, m):
                oname = chk.world.names[m]
                if ("obstacle", lname, oname) not in seen:
                    seen.add(("obstacle", lname, oname))
                    text = f"link '{lname}' hits obstacle '{oname}'"
                    out.append(Collision(text, "obstacle", (lname,), oname))
    for a, b in chk._pair_shapes.tolist():
        if fcl.collide(chk.objects[a], chk.objects[b], chk._request, fcl.CollisionResult()):
            la = chk.shape_names[a]
            lb = chk.shape_names[b]
            if ("self", la, lb) not in seen:
                seen.add(("self", la, lb))
                text = f"link '{la}' hits link '{lb}' (self-collision)"
                out.append(Collision(text, "self", (la, lb)))
    return out


def clearance(chk, q) -> float:
    """Smallest distance (m) from the robot to any obstacle at ``q``.

    Negative when in collision: minus the largest penetration depth FCL's
    contact query reports (exact for primitive pairs; per-triangle for
    meshes). FCL's signed-distance query is not used: it never returns on
    some touching pairs (concentric spheres). ``inf`` in an empty world.
    Self-collision is not included.
    """
    Q = chk._as_batch(q)
    if not len(chk.world) or not chk.shapes:
        return math.inf
    fcl = chk._fcl
    poses = chk.shape_poses(Q[:1])[0]
    best = math.inf
    dreq = fcl.DistanceRequest()
    creq = fcl.CollisionRequest(enable_contact=True, num_max_contacts=16)
    from ._cloud_check import cover, distance_row

    for g, obj in enumerate(chk.objects):
        obj.setTransform(fcl_transform(poses[g]))
        for m, wobj in enumerate(chk.world.objects):
            if chk._world_skip[g, m]:
                continue
            d = distance_row(chk, g, m, dreq)
            if d > 0:
                best = min(best, d)
                continue
            cloud = chk.world.cloud_shape(m)
            if cloud is not None and cloud.exact_geometry() is None:
                best = min(best, cloud.depth(obj, creq, *cover(chk, g)))  # the deepest element
                continue
            res = fcl.CollisionResult()
            if fcl.collide(obj, wobj, creq, res):
                depth = max((c.penetration_depth for c in res.contacts), default=0.0)
                best = min(best, -float(depth))
            else:
                best = min(best, 0.0)
    return best
