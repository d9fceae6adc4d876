"""FCL geometry from URDF and scene shapes, with optional padding.

Padding ``p`` (metres) inflates a shape for the validity check:

========= ===========================================================
shape     padded shape
========= ===========================================================
sphere    radius ``r + p`` (the exact offset)
capsule   radius ``r + p`` (the exact offset)
cylinder  radius ``r + p`` and length ``l + 2p`` (contains the exact
          offset, which has rounded rims)
cone      radius ``r + p`` and length ``l + 2p`` (a larger cone; close to,
          not exactly, the offset)
box       every edge ``+ 2p`` (contains the exact offset, which has
          rounded edges and corners)
mesh      every vertex moved ``p`` along its vertex normal (close to the
          offset surface for smooth, convex-ish meshes; not a guarantee
          near sharp concave features)
========= ===========================================================

Every shape also reports a bounding sphere ``(centre, radius)`` in its own
frame, used to bound how far a shape can move along an edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import check_array, check_instance, check_real, check_str
from ..errors import InputError, ModelError

__all__ = [
    "PRIMITIVES",
    "Shape",
    "fcl_transform",
    "primitive_dims",
    "primitive_geometry",
    "shape_from_geometry",
    "shape_from_primitive",
]

#: The shapes FCL has a closed form for (everything but meshes).
PRIMITIVES = ("box", "sphere", "cylinder", "capsule", "cone")


@dataclass
class Shape:
    """An FCL geometry with its pose in the owning frame (a link, or the world).

    Attributes
    ----------
    kind : str
    geometry : fcl.CollisionGeometry
    local : ndarray (4, 4)
        Pose of the geometry in the link (or world) frame.
    center, radius : ndarray (3,), float
        Bounding sphere in the geometry's own frame.
    vertices, faces : ndarray or None
        The (padded, scaled) triangle mesh, for meshes.
    size : tuple
        The padded dimensions: box (x, y, z); sphere (r,); cylinder, capsule,
        cone (radius, length); () for meshes.
    """

    kind: str
    geometry: object
    local: np.ndarray
    center: np.ndarray
    radius: float
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None
    size: tuple = ()

    def world_aabb(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds (lo, hi) of the shape placed at ``local``."""
        rot, t = self.local[:3, :3], self.local[:3, 3]
        if self.kind == "box":
            h = np.asarray(self.size) / 2
            ext = np.abs(rot) @ h
            return t - ext, t + ext
        if self.kind == "sphere":
            r = self.size[0]
            return t - r, t + r
        if self.kind in ("cylinder", "capsule", "cone"):
            r, hl = self.size[0], self.size[1] / 2
            axis = rot[:, 2] * hl
            ends = np.stack([t - axis, t + axis])
            pad = r  # the disc (or cap) of radius r around each end
            return ends.min(axis=0) - pad, ends.max(axis=0) + pad
        pts = self.vertices @ rot.T + t
        return pts.min(axis=0), pts.max(axis=0)


def fcl_transform(m: np.ndarray):
    """An ``fcl.Transform`` from a 4×4 matrix."""
    import fcl

    return fcl.Transform(np.ascontiguousarray(m[:3, :3]), np.ascontiguousarray(m[:3, 3]))


def shape_from_primitive(
    kind: str,
    size,
    local: np.ndarray,
    padding: float = 0.0,
    mesh: tuple[np.ndarray, np.ndarray] | None = None,
) -> Shape:
    """Build a padded FCL shape.

    Parameters
    ----------
    kind : {"box", "sphere", "cylinder", "capsule", "cone", "mesh"}
    size : tuple
        box (x, y, z); sphere (r,); cylinder, capsule and cone (radius, length)
        with the length along the local z axis (URDF's and FCL's convention); for a mesh,
        ignored (pass ``mesh=(vertices, faces)`` already scaled).
    local : (4, 4)
    padding : float
    """
    _check_primitive(kind, size, local, padding, mesh)
    p = float(padding)
    if kind in PRIMITIVES:
        dims, radius = primitive_dims(kind, size, p)
        return Shape(kind, primitive_geometry(kind, dims), local, np.zeros(3), radius, size=dims)
    import fcl

    if kind == "mesh":
        from ._mesh_check import validate_mesh

        verts, faces = validate_mesh(*mesh, "mesh")
        if p:
            verts = verts + p * _vertex_normals(verts, faces)
        model = fcl.BVHModel()
        model.beginModel(len(verts), len(faces))
        model.addSubModel(
            np.ascontiguousarray(verts, dtype=float), np.ascontiguousarray(faces, dtype=np.int32)
        )
        model.endModel()
        lo, hi = verts.min(axis=0), verts.max(axis=0)
        center = 0.5 * (lo + hi)
        radius = float(np.max(np.linalg.norm(verts - center, axis=1)))
        return Shape(kind, model, local, center, radius, verts, faces)
    raise ModelError(
        f"shape kind {kind!r} is not supported", hint="use box, sphere, cylinder, capsule or mesh"
    )


_N_SIZES = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2, "cone": 2}


def _check_primitive(kind, size, local, padding, mesh) -> None:
    """The arguments of :func:`shape_from_primitive`, by type and shape."""
    check_str(kind, "kind", choices=(*_N_SIZES, "mesh"))
    check_array(local, "local", shape=(4, 4))
    check_real(padding, "padding", lo=0.0)
    if kind == "mesh":
        if not isinstance(mesh, (tuple, list)) or len(mesh) != 2:
            raise InputError("a mesh shape needs mesh=(vertices, faces)", hint="pass both arrays")
        check_array(mesh[0], "mesh vertices", shape=(None, 3), finite=False)
        return
    dims = check_array(size, f"{kind} size", shape=(_N_SIZES[kind],))
    if np.any(dims < 0):
        raise InputError(f"{kind} size {dims.tolist()} is negative", hint="give sizes >= 0")


def primitive_dims(kind: str, size, padding: float) -> tuple[tuple[float, ...], float]:
    """``(padded dims, bounding-sphere radius)`` of a primitive (see the module table).

    ``dims``: box (x, y, z); sphere (r,); cylinder, capsule and cone (radius, length).
    """
    p = float(padding)
    if kind == "box":
        dims = np.asarray(size, dtype=float) + 2 * p
        return tuple(dims.tolist()), float(np.linalg.norm(dims) / 2)
    if kind == "sphere":
        r = float(size[0]) + p
        return (r,), r
    r = float(size[0]) + p
    if kind == "capsule":
        length = float(size[1])
        return (r, length), length / 2 + r
    if kind in ("cylinder", "cone"):
        length = float(size[1]) + 2 * p
        return (r, length), float(np.hypot(r, length / 2))
    raise ModelError(
        f"shape kind {kind!r} is not supported", hint="use box, sphere, cylinder, capsule or mesh"
    )


def primitive_geometry(kind: str, dims: tuple[float, ...]):
    """The FCL geometry of a primitive of padded ``dims`` (from :func:`primitive_dims`)."""
    import fcl

    return {
        "box": fcl.Box,
        "sphere": fcl.Sphere,
        "cylinder": fcl.Cylinder,
        "capsule": fcl.Capsule,
        "cone": fcl.Cone,
    }[kind](*dims)


def _vertex_normals(verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals."""
    tri = verts[faces]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    vn = np.zeros_like(verts)
    for k in range(3):
        np.add.at(vn, faces[:, k], fn)
    norm = np.linalg.norm(vn, axis=1, keepdims=True)
    return vn / np.where(norm > 0, norm, 1.0)


_MESH_CACHE: dict[tuple[str, tuple[float, ...]], tuple[np.ndarray, np.ndarray]] = {}


def load_mesh(path: str, scale=(1.0, 1.0, 1.0), file=None, element=None):
    """Vertices and faces of a mesh file (STL, OBJ, DAE, ... via trimesh), scaled.

    Results are cached per (path, scale): numpy arrays, not FCL objects.
    """
    key = (str(path), tuple(float(s) for s in scale))
    if key in _MESH_CACHE:
        return _MESH_CACHE[key]
    from ._mesh_check import load_mesh_arrays, validate_mesh

    try:
        verts, faces = load_mesh_arrays(path, file, element)
    except ModelError:
        raise
    except Exception as exc:  # trimesh raises many kinds of errors on bad files
        raise ModelError(
            f"cannot read mesh {path}: {type(exc).__name__}: {exc}",
            file=file,
            element=element,
            hint="use a valid STL, OBJ or DAE file",
        ) from None
    with np.errstate(all="ignore"):
        verts = verts * np.asarray(scale, dtype=float)
    verts, faces = validate_mesh(verts, faces, f"mesh {path}", file, element)
    if np.linalg.det(np.diag(scale)) < 0:  # a mirroring scale flips the winding
        faces = faces[:, ::-1]
    _MESH_CACHE[key] = (verts, faces)
    return verts, faces


def shape_from_geometry(geom, padding: float = 0.0, file=None, element=None) -> Shape:
    """A padded :class:`Shape` from a URDF :class:`~cspace_ompl.robot.Geometry`."""
    from ..robot import Geometry

    check_instance(geom, Geometry, "geom")
    padding = check_real(padding, "padding", lo=0.0) + getattr(geom, "padding", 0.0)
    if geom.kind == "mesh":
        mesh = getattr(geom, "mesh", None)
        if mesh is None:
            mesh = load_mesh(geom.filename, geom.size, file, element)
        return shape_from_primitive("mesh", None, geom.origin, padding, mesh)
    if geom.kind == "cylinder":
        return shape_from_primitive("cylinder", geom.size, geom.origin, padding)
    return shape_from_primitive(geom.kind, geom.size, geom.origin, padding)
