"""Objects attached to a robot link at run time: :meth:`RobotChecker.attach` and ``detach``.

An attached object is robot geometry: one more shape on its link's frame, checked
against the world and against the robot's shapes, except those of its link, its
``touch_links`` and the links that never move against its link (the rule
:meth:`RobotChecker._self_collision_pairs` applies to every link pair), as MoveIt
checks attached bodies. Nothing of the robot is rebuilt: the object's shape, its
sphere cover and convex parts, its self pairs, its row of the ACM mask and its
motion radii are appended after the robot's own (``G0`` shapes, ``P0`` self pairs),
and the compiled fast path is re-packed (:meth:`FastPath.robot_changed`). The
motion bound grows with the object (the joints above its link now carry it), so
edge checks keep their resolution. The configuration space is unchanged.

The static attached objects of a scene file or a MoveIt ``robot_state`` are links
of a derived robot model (:func:`~cspace_ompl.robot.derived_model`), not these;
they cannot be detached at run time.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from .._checks import check_str
from ..errors import InputError
from ..robot import JointType
from ._obstacle import Obstacle
from ._shapes import PRIMITIVES, Shape, primitive_dims, primitive_geometry

__all__ = ["AttachState", "attach", "detach"]


@dataclass
class _Entry:
    name: str
    link: str
    obstacle: Obstacle  # kind, size and mesh; its pose is the one it was attached at
    pose_in_link: np.ndarray
    touch_links: tuple[str, ...]
    shape: Shape  # padded, posed in the link frame
    model: tuple  # (outer, inner, parts) of the fast path


class AttachState:
    """What a checker had before any attachment, and the objects attached since."""

    def __init__(self, chk) -> None:
        self.G0 = len(chk.shapes)
        self.P0 = len(chk._pair_shapes)
        self.n_pairs0 = len(chk.self_pairs)
        self.reach0 = dict(chk._reach)
        self.radii0 = chk._radii.copy()
        self.steps = None  # the reach walk's joint steps, made on first attach
        self.driven = None  # per component, its driving joints (see _radii_rows)
        self.contrib: dict = {}  # per robot shape, its motion-bound contributions
        self.entries: dict[str, _Entry] = {}
        self.version = 0

    def summary(self) -> dict:
        return {
            e.name: (e.link, e.pose_in_link.copy(), e.touch_links) for e in self.entries.values()
        }


def _link_pose(chk, link: str, q) -> np.ndarray:
    Q = chk._as_batch(q)
    if len(Q) != 1:
        raise InputError("q must be one configuration", hint="give a (d,) array")
    if not np.all(np.isfinite(Q)):
        raise InputError("q contains NaN or infinity", hint="give a finite configuration")
    return chk.kin.link_poses(chk._full(Q))[0, chk.kin.link_index[link]]


def _matrix(T, what: str) -> np.ndarray:
    try:
        M = np.array(T, dtype=float)
    except (TypeError, ValueError):
        M = None
    if M is None or M.shape != (4, 4) or not np.all(np.isfinite(M)):
        raise InputError(f"{what} must be a finite 4x4 matrix", hint="give a homogeneous transform")
    return M


def _busy(chk, what: str) -> None:
    chk.world._editable(what)  # a plan in progress: the robot must not change either


def _check_link(chk, link, what: str) -> str:
    if not isinstance(link, str) or link not in chk.kin.link_index:
        names = ", ".join(chk.kin.link_names[:12])
        raise InputError(
            f"{what}: {link!r} is not a link of robot '{chk.model.name}'",
            hint=f"links: {names}" + (", ..." if len(chk.kin.link_names) > 12 else ""),
        )
    return link


def attach(chk, name_or_shape, link, q, pose_in_link, touch_links) -> np.ndarray:
    """See :meth:`RobotChecker.attach`."""
    _busy(chk, "attach")
    chk._sync_world()
    link = _check_link(chk, link, "attach")
    if isinstance(touch_links, str):
        touch_links = (touch_links,)
    touch = tuple(_check_link(chk, t, "attach: touch_links") for t in touch_links)
    from_world = isinstance(name_or_shape, str)
    if from_world:
        ob = chk.world.obstacle(name_or_shape)
    elif isinstance(name_or_shape, Obstacle):
        ob = name_or_shape
        if ob.name in chk.world:
            raise InputError(
                f"attach: the world has an obstacle named '{ob.name}'",
                hint="attach that one by its name, or give the new object another name",
            )
    else:
        raise InputError(
            f"attach takes an obstacle name or an Obstacle, got {type(name_or_shape).__name__}",
            hint="checker.attach('part', 'hand', q=q), or an Obstacle instead of 'part'",
        )
    name = ob.name
    st = chk._attach
    if name in st.entries or name in chk.model.links:
        raise InputError(
            f"attach: '{name}' is already attached or is the name of a link",
            hint="detach it first, or rename the object",
        )
    if (q is None) == (pose_in_link is None):
        raise InputError(
            "attach: give exactly one of q (the configuration at which the object's world "
            "pose is held) and pose_in_link (its pose in the link frame)",
            hint="checker.attach('part', 'hand', q=q_grasp)",
        )
    if pose_in_link is not None:
        T = _matrix(pose_in_link, "pose_in_link")
    else:
        T = np.linalg.solve(_link_pose(chk, link, q), ob.pose)
    if ob.kind in PRIMITIVES:  # the Obstacle checked its size: only pad it, in the link
        dims, radius = primitive_dims(ob.kind, ob.size, chk.padding)
        shape = Shape(ob.kind, primitive_geometry(ob.kind, dims), T, np.zeros(3), radius,
                      size=dims)  # fmt: skip
    else:
        shape = ob.shape(chk.padding)
        shape = Shape(
            shape.kind, shape.geometry, T, shape.center, shape.radius, shape.vertices,
            shape.faces, shape.size,
        )  # fmt: skip
    from ._fast import _shape_model

    model = _shape_model(shape) if chk._fast is not None else None
    if from_world:
        chk.world.remove(name)
        chk._sync_world()
    st.entries[name] = _Entry(name, link, ob, T, touch, shape, model)
    _rebuild(chk)
    return T.copy()


def detach(chk, name, q, back_to_world: bool):
    """See :meth:`RobotChecker.detach`."""
    check_str(name, "name")
    _busy(chk, "detach")
    chk._sync_world()
    st = chk._attach
    e = st.entries.get(name) if isinstance(name, str) else None
    if e is None:
        if name in getattr(chk.model, "attached", {}):
            raise InputError(
                f"detach: '{name}' is part of the robot model (attached by the scene file "
                "or the robot state), not attached at run time",
                hint="leave it out of the scene's attached objects, or attach it with "
                "checker.attach() to detach it later",
            )
        known = ", ".join(st.entries) or "none"
        raise InputError(f"detach: no object '{name}' is attached", hint=f"attached: {known}")
    out = copy.copy(e.obstacle)  # not replace(): that would scale a mesh again
    out.pose = e.pose_in_link.copy()  # dropped: posed in the link frame
    if back_to_world:
        if q is None:
            raise InputError(
                "detach: back_to_world needs q, the configuration it is let go at",
                hint="checker.detach('part', q=q_place), or back_to_world=False to drop it",
            )
        out.pose = _link_pose(chk, e.link, q) @ e.pose_in_link
        chk.world.add(out)
        chk._sync_world()
    del st.entries[name]
    _rebuild(chk)
    return out


def _rebuild(chk) -> None:
    """The checker's shapes, pairs, masks and radii: the robot's own, then one block
    per attached object; then the fast path re-packed."""
    import fcl

    from ._reach import chain_of, motion_radii, shape_offset

    st = chk._attach
    G0, P0 = st.G0, st.P0
    kin = chk.kin
    del chk.shapes[G0:], chk.shape_link[G0:], chk.objects[G0:], chk.shape_names[G0:]
    del chk._shape_chains[G0:], chk.self_pairs[st.n_pairs0 :]
    pairs = [tuple(p) for p in chk._pair_shapes[:P0].tolist()]
    reach = dict(st.reach0)
    skip_rows = [chk._wskip[:G0]]
    attached_of = {}
    for e in st.entries.values():
        g = len(chk.shapes)
        chk.shapes.append(e.shape)
        chk.shape_link.append(kin.link_index[e.link])
        chk.objects.append(fcl.CollisionObject(e.shape.geometry, fcl.Transform()))
        chk.shape_names.append(e.name)
        attached_of[g] = e
        if st.steps is None:
            from ._reach import _steps

            st.steps = _steps(chk.model)
        chain = chain_of(chk.model, e.link, shape_offset(e.shape), st.steps)
        chk._shape_chains.append(chain)
        for j, d in chain.items():
            reach[j] = max(reach.get(j, 0.0), d)
        row = np.zeros((1, chk._wskip.shape[1]), dtype=bool)
        if e.name in chk._acm_names:  # the ACM names the object: its allowed obstacles
            for name in chk._acm_names:
                if name in chk.world and frozenset((e.name, name)) in chk.allowed:
                    row[0, chk.world.index(name)] = True
        skip_rows.append(row)
        if not chk._self_collision:
            continue
        exempt = {e.link, *e.touch_links}
        mine = chk._moves_with.get(e.link)
        partners = []
        for g2 in range(g):
            other = attached_of.get(g2)
            link2 = kin.link_names[chk.shape_link[g2]]
            name2 = chk.shape_names[g2]
            if other is None and link2 in exempt:
                continue
            if other is not None and (e.name in other.touch_links or other.link in exempt):
                continue
            if chk._moves_with.get(link2) == mine:
                continue  # rigid together: their relative pose never changes
            if frozenset((e.name, name2)) in chk.allowed:
                continue
            pairs.append((g2, g))
            if name2 not in partners:
                partners.append(name2)
        chk.self_pairs.extend((e.name, n) for n in partners)
    G = len(chk.shapes)
    chk._pair_shapes = np.array(pairs, dtype=int).reshape(-1, 2)
    chk._wskip = np.vstack(skip_rows)
    chk._world_skip = chk._wskip[:, : len(chk.world)]
    chk._link_idx = np.array(chk.shape_link, dtype=int)
    chk._local = np.array([s.local for s in chk.shapes]).reshape(G, 4, 4)
    chk._center = np.array([s.center for s in chk.shapes]).reshape(G, 3)
    chk._radius = np.array([s.radius for s in chk.shapes])
    chk._reach = reach
    chk._radii = motion_radii(chk, reach) if st.entries else st.radii0.copy()
    chk._bound_radii = np.ascontiguousarray(chk._radii, dtype=float)
    if G > G0:
        # only the rows of the new shapes and pairs (the robot's own are kept)
        rg, rp = _radii_rows(chk, st, range(G0, G), pairs[P0:])
        chk._rg = np.concatenate([chk._rg[:G0], rg])
        chk._rp = np.concatenate([chk._rp[:P0], rp]).reshape(len(pairs), -1)
    else:
        chk._rg, chk._rp = chk._rg[:G0], chk._rp[:P0]
    st.version += 1
    if chk._fast is not None:
        chk._fast.robot_changed(chk, [e.model for e in st.entries.values()])


def _radii_rows(chk, st, shapes, pairs) -> tuple[np.ndarray, np.ndarray]:
    """:func:`~._reach.shape_motion_radii`'s rows for some shapes and pairs only: the
    motion bound per shape ``Rg`` (n, d) and per self pair ``Rp`` (p, d).

    Per shape, the contribution of each (component, driving joint) above it is made
    once (the robot's own shapes: once per checker); a shape's row is the sum of its
    contributions, a pair's the sum of those of the joints that move one shape and not
    the other, as in ``shape_motion_radii``."""
    if st.driven is None:  # per component: the joints driving it, once per checker
        from ._reach import _driven

        model = chk.model
        st.driven = [
            (comp, sl, [(j, m, model.joint_by_name[j].type == JointType.PRISMATIC)
                        for j, m in _driven(model, comp.name)])
            for comp, sl in zip(chk.spec.components, chk.spec.slices)
        ]  # fmt: skip
    d = chk.spec.n_coords
    keys = [(sl, mult, linear, comp, j) for comp, sl, joints in st.driven
            for j, mult, linear in joints]  # fmt: skip

    def contrib(g) -> tuple[np.ndarray, np.ndarray]:
        """Shape g's contributions, one row per (component, joint) key (K, d), and
        which keys move it (K,)."""
        if g < st.G0 and g in st.contrib:
            return st.contrib[g]
        chain = chk._shape_chains[g]
        rows, moves = np.zeros((len(keys), d)), np.zeros(len(keys), dtype=bool)
        for k, (sl, mult, linear, comp, j) in enumerate(keys):
            if j in chain:
                rows[k, sl] = mult * np.asarray(comp.motion_weights(chain[j], linear))
                moves[k] = True
        if g < st.G0:
            st.contrib[g] = (rows, moves)
        return rows, moves

    new = {g: contrib(g) for g in shapes}
    rg = np.array([new[g][0].sum(axis=0) for g in shapes]).reshape(-1, d)
    if not pairs:
        return rg, np.zeros((0, d))
    ca = [new[a] if a in new else contrib(a) for a, _ in pairs]
    cb = [new[b] if b in new else contrib(b) for _, b in pairs]
    # the joints that move one shape of the pair and not the other (one of the two
    # contributions is zero there)
    one = np.array([ma ^ mb for (_, ma), (_, mb) in zip(ca, cb)])
    both = np.array([ra + rb for (ra, _), (rb, _) in zip(ca, cb)])
    return rg, (one[:, :, None] * both).sum(axis=1).reshape(-1, d)
