"""The naive baseline: what a user writes from OMPL's and FCL's Python docs.

Per state: yourdfpy ``update_cfg`` and ``get_transform`` for every link, one
``setTransform`` per collision object, then FCL broad-phase collisions of the
robot against the world and between the checked link pairs. It is the
performance reference of the project and, being built from yourdfpy's parse
and FK rather than ours, also an *independent* oracle for tests.

yourdfpy treats planar and floating joints as fixed; a planar or floating
joint at the root (or a virtual base) is composed on top of its FK here.
"""

from __future__ import annotations

import io
from collections.abc import Iterable

import numpy as np

from ..collision._shapes import fcl_transform, load_mesh, shape_from_primitive
from ..collision._world import World
from ..robot import JointType
from ..robot._model import RobotModel
from ..topology import matrix_from_quaternion

__all__ = ["NaiveChecker"]


def _base_motion(model: RobotModel, joint, values: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    if joint.type == JointType.PLANAR:
        c, s = np.cos(values[2]), np.sin(values[2])
        m[:2, :2] = [[c, -s], [s, c]]
        m[:2, 3] = values[:2]
    else:
        m[:3, :3] = matrix_from_quaternion(values[3:7])
        m[:3, 3] = values[:3]
    return m


class NaiveChecker:
    """Per-state validity through yourdfpy FK and per-link FCL calls.

    Parameters
    ----------
    model : RobotModel
        Used for its file, package roots and joint layout only; the geometry
        and kinematics come from yourdfpy.
    world : World
    self_pairs : iterable of (str, str)
        Link pairs to check for self-collision (e.g. the fast checker's list).
    group_index, base_config : ndarray
        How a group configuration maps into the full one (a
        :class:`~cspace_ompl.robot.JointGroup`'s ``index`` and ``base``).
    """

    def __init__(
        self, model: RobotModel, world: World, self_pairs: Iterable = (), group=None
    ) -> None:
        import fcl
        import yourdfpy

        from ..robot._resources import resolve_resource

        self.model = model
        self.world = world
        self.group = group
        file = model.file

        def handler(fname: str) -> str:
            return str(resolve_resource(fname, file, model.package_roots))

        self.urdf = yourdfpy.URDF.load(
            io.BytesIO(model._data.data),
            filename_handler=handler,
            build_scene_graph=True,
            load_meshes=False,
            load_collision_meshes=False,
        )
        self.root = self.urdf.base_link
        self.objects: list = []
        self.object_link: list[str] = []
        self.local: list[np.ndarray] = []
        for link in self.urdf.robot.links:
            for col in link.collisions:
                g = col.geometry
                origin = col.origin if col.origin is not None else np.eye(4)
                if g.box is not None:
                    shape = shape_from_primitive("box", g.box.size, origin)
                elif g.sphere is not None:
                    shape = shape_from_primitive("sphere", (g.sphere.radius,), origin)
                elif g.cylinder is not None:
                    shape = shape_from_primitive(
                        "cylinder", (g.cylinder.radius, g.cylinder.length), origin
                    )
                else:
                    scale = g.mesh.scale if g.mesh.scale is not None else (1.0, 1.0, 1.0)
                    scale = np.broadcast_to(np.asarray(scale, dtype=float), (3,))
                    mesh = load_mesh(handler(g.mesh.filename), scale)
                    shape = shape_from_primitive("mesh", None, origin, 0.0, mesh)
                self.objects.append(fcl.CollisionObject(shape.geometry, fcl.Transform()))
                self.object_link.append(link.name)
                self.local.append(origin)
        self.manager = fcl.DynamicAABBTreeCollisionManager()
        self.manager.registerObjects(self.objects)
        self.manager.setup()
        pairs = {frozenset(p) for p in self_pairs}
        self.pair_objects = [
            (i, j)
            for i in range(len(self.objects))
            for j in range(i + 1, len(self.objects))
            if frozenset((self.object_link[i], self.object_link[j])) in pairs
        ]
        self._fcl = fcl
        # a planar/floating joint at the root is invisible to yourdfpy's FK
        self.base_joint = next(
            (j for j in model.joints if j.parent == model.root and j.type in JointType.BASE),
            None,
        )
        self.calls = 0

    def _full(self, q: np.ndarray) -> np.ndarray:
        if self.group is None:
            return np.asarray(q, dtype=float)
        return self.group.full_from_group(q)

    def link_transforms(self, q) -> dict[str, np.ndarray]:
        """Link poses (root frame) through yourdfpy, for a group configuration."""
        full = self._full(q)
        spec = self.model._spec
        cfg = {}
        base = np.eye(4)
        for comp, sl in zip(spec.components, spec.slices):
            if self.base_joint is not None and comp.name == self.base_joint.name:
                o = self.base_joint.origin
                base = o @ _base_motion(self.model, self.base_joint, full[sl]) @ np.linalg.inv(o)
            else:
                cfg[comp.name] = float(full[sl][0])
        self.urdf.update_cfg(cfg)
        root = self.model.root
        out = {}
        for link in self.urdf.robot.links:
            t = self.urdf.get_transform(frame_to=link.name, frame_from=self.root)
            out[link.name] = base @ t
        if self.base_joint is not None and self.base_joint.virtual:
            out[root] = np.eye(4)
        return out

    def is_valid(self, q) -> bool:
        """In bounds, and FCL finds no robot–world or checked self contact."""
        self.calls += 1
        fcl = self._fcl
        spec = self.group.spec if self.group is not None else self.model.spec
        if not spec.in_bounds(q, tol=1e-9):
            return False
        transforms = self.link_transforms(q)
        for obj, link, local in zip(self.objects, self.object_link, self.local):
            obj.setTransform(fcl_transform(transforms[link] @ local))
        self.manager.update()
        if len(self.world):
            cdata = fcl.CollisionData(fcl.CollisionRequest(), fcl.CollisionResult())
            self.manager.collide(self.world.manager, cdata, fcl.defaultCollisionCallback)
            if cdata.result.is_collision:
                return False
        req = fcl.CollisionRequest()
        for i, j in self.pair_objects:
            if fcl.collide(self.objects[i], self.objects[j], req, fcl.CollisionResult()):
                return False
        return True
