"""Triangle meshes for what the viewer draws: URDF visuals, collision shapes, obstacles.

A URDF ``<visual>`` is read with the same locked-down XML parser as the rest
of the URDF (:func:`cspace_ompl.robot._xml.read_xml`: no DTDs, no entities,
no network). Primitives are tessellated here in numpy, so a robot made of
boxes and cylinders draws without importing trimesh (about 1 s); mesh files
go through :func:`cspace_ompl.collision.load_mesh`.

Conventions are URDF's: a box is centred with edges ``(x, y, z)``; a
cylinder, capsule or cone of ``(radius, length)`` is centred on its local z
axis (a cone's apex at ``+length/2``).
"""

from __future__ import annotations

import itertools
import sys
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "MeshPart",
    "collision_parts",
    "mesh_from_primitive",
    "obstacle_parts",
    "visual_parts",
]

DEFAULT_COLOR = (150, 160, 185)


@dataclass
class MeshPart:
    """One drawable piece.

    Attributes
    ----------
    link : str or None
        The link it moves with (None: fixed in the world).
    vertices : ndarray, shape (V, 3)
        In the link frame (origin applied).
    faces : ndarray of int, shape (F, 3)
    color : tuple of 3 ints, 0..255
    name : str
    """

    link: str | None
    vertices: np.ndarray = field(repr=False)
    faces: np.ndarray = field(repr=False)
    color: tuple[int, int, int] = DEFAULT_COLOR
    name: str = ""


def _ring(radius: float, n: int) -> np.ndarray:
    a = 2.0 * np.pi * np.arange(n) / n
    return np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)


def _box(size) -> tuple[np.ndarray, np.ndarray]:
    h = np.asarray(size, dtype=float) / 2.0
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float) * h
    f = np.array(
        [
            [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
            [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
        ]
    )  # fmt: skip
    return v, f


def _lathe(profile: np.ndarray, n: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Closed surface of revolution about z of a profile (K, 2) of (radius, z), bottom first.

    A profile point of radius 0 is a pole (one vertex); an end of radius > 0
    gets a flat cap. Faces wind outwards.
    """
    verts: list[np.ndarray] = []
    rings: list[np.ndarray] = []  # vertex indices of each profile point (1 for a pole)
    for r, z in profile:
        start = sum(len(v) for v in verts)
        if r == 0:
            verts.append(np.array([[0.0, 0.0, z]]))
            rings.append(np.array([start]))
        else:
            verts.append(np.column_stack([_ring(r, n), np.full(n, z)]))
            rings.append(start + np.arange(n))
    faces = []
    for lo, hi in itertools.pairwise(rings):
        if len(lo) == 1 and len(hi) == 1:
            continue
        if len(lo) == 1:  # fan up from a bottom pole
            faces.append(np.stack([np.full(n, lo[0]), np.roll(hi, -1), hi], axis=1))
        elif len(hi) == 1:  # fan to a top pole
            faces.append(np.stack([lo, np.roll(lo, -1), np.full(n, hi[0])], axis=1))
        else:
            a, b = lo, np.roll(lo, -1)
            c, d = hi, np.roll(hi, -1)
            faces.append(np.stack([a, b, d], axis=1))
            faces.append(np.stack([a, d, c], axis=1))
    total = sum(len(v) for v in verts)
    for ring, bottom in ((rings[0], True), (rings[-1], False)):
        if len(ring) == 1:
            continue
        z = profile[0, 1] if bottom else profile[-1, 1]
        verts.append(np.array([[0.0, 0.0, z]]))
        centre = np.full(n, total)
        total += 1
        nxt = np.roll(ring, -1)
        faces.append(np.stack([centre, nxt, ring] if bottom else [centre, ring, nxt], axis=1))
    return np.concatenate(verts), np.concatenate(faces).astype(np.int64)


def _sphere_profile(r: float, z0: float, z1: float, k: int = 8) -> np.ndarray:
    """Profile of a sphere cap of radius r from polar angle z0..z1 (radians)."""
    t = np.linspace(z0, z1, k)
    return np.stack([r * np.sin(t), -r * np.cos(t)], axis=1)


def mesh_from_primitive(kind: str, size) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and faces (F, 3) of a box, sphere, cylinder, capsule or cone."""
    size = tuple(float(s) for s in size)
    if kind == "box":
        return _box(size)
    if kind == "sphere":
        prof = _sphere_profile(size[0], 0.0, np.pi, 12)
        prof[0, 0] = prof[-1, 0] = 0.0
        return _lathe(prof)
    r, length = size[0], size[1]
    if kind == "cylinder":
        return _lathe(np.array([[r, -length / 2], [r, length / 2]]))
    if kind == "cone":
        return _lathe(np.array([[r, -length / 2], [0.0, length / 2]]))
    if kind == "capsule":
        low = _sphere_profile(r, 0.0, np.pi / 2, 6)
        high = _sphere_profile(r, np.pi / 2, np.pi, 6)
        low[:, 1] -= length / 2
        high[:, 1] += length / 2
        prof = np.concatenate([low, high])
        prof[0, 0] = prof[-1, 0] = 0.0
        return _lathe(prof)
    raise ValueError(f"no tessellation for {kind!r}")


def _transformed(v: np.ndarray, pose: np.ndarray) -> np.ndarray:
    return v @ pose[:3, :3].T + pose[:3, 3]


def _rgb(rgba_text: str | None):
    if not rgba_text:
        return None
    try:
        vals = [float(x) for x in rgba_text.split()]
    except ValueError:
        return None
    if len(vals) < 3:
        return None
    return tuple(round(255 * min(max(c, 0.0), 1.0)) for c in vals[:3])


def visual_parts(model) -> list[MeshPart]:
    """The ``<visual>`` geometry of every link of ``model`` (a RobotModel).

    Links without visuals are drawn from their collision geometry. A visual
    that cannot be read (a missing mesh file, a malformed size) is left out
    with one warning line on stderr: the viewer still starts.
    """
    from ..robot import resolve_resource
    from ..robot._xml import read_xml
    from ..topology import matrix_from_quaternion, quaternion_from_euler

    root, _ = read_xml(model.file, "URDF")
    named = {}
    for mat in root.findall("material"):
        c = mat.find("color")
        if mat.get("name") and c is not None:
            named[mat.get("name")] = _rgb(c.get("rgba"))
    parts: list[MeshPart] = []
    skipped = []
    for el in root.findall("link"):
        link = el.get("name")
        if link not in model.links:
            continue
        for i, vis in enumerate(el.findall("visual")):
            try:
                pose = np.eye(4)
                org = vis.find("origin")
                if org is not None:
                    xyz = [float(x) for x in (org.get("xyz") or "0 0 0").split()]
                    rpy = [float(x) for x in (org.get("rpy") or "0 0 0").split()]
                    pose[:3, :3] = matrix_from_quaternion(quaternion_from_euler(np.array(rpy)))
                    pose[:3, 3] = xyz
                geo = vis.find("geometry")
                shape = geo[0] if geo is not None and len(geo) else None
                if shape is None:
                    raise ValueError("no geometry")
                if shape.tag == "mesh":
                    from ..collision import load_mesh

                    path = resolve_resource(
                        shape.get("filename", ""), model.file, model.package_roots, False
                    )
                    scale = [float(x) for x in (shape.get("scale") or "1 1 1").split()]
                    v, f = load_mesh(str(path), scale)
                elif shape.tag == "box":
                    v, f = mesh_from_primitive("box", shape.get("size").split())
                elif shape.tag == "sphere":
                    v, f = mesh_from_primitive("sphere", [shape.get("radius")])
                elif shape.tag == "cylinder":
                    v, f = mesh_from_primitive(
                        "cylinder", [shape.get("radius"), shape.get("length")]
                    )
                else:
                    raise ValueError(f"geometry <{shape.tag}>")
            except Exception as exc:  # one unreadable visual must not stop the viewer
                skipped.append(f"link '{link}' visual {i}: {exc}")
                continue
            mat = vis.find("material")
            color = None
            if mat is not None:
                c = mat.find("color")
                color = _rgb(c.get("rgba")) if c is not None else named.get(mat.get("name"))
            parts.append(
                MeshPart(link, _transformed(v, pose), f, color or DEFAULT_COLOR, f"{link}_{i}")
            )
    drawn = {p.link for p in parts}
    for link, data in model.links.items():
        if link in drawn or not data.collisions:
            continue
        for i, g in enumerate(data.collisions):
            try:
                v, f = _geometry_mesh(g)
            except Exception as exc:  # a broken mesh was already refused at load time
                skipped.append(f"link '{link}' collision {i}: {exc}")
                continue
            parts.append(
                MeshPart(link, _transformed(v, g.origin), f, DEFAULT_COLOR, f"{link}_c{i}")
            )
    if skipped:
        print(
            f"cspace-ompl: {model.file}: {len(skipped)} visual(s) not drawn ({skipped[0]})",
            file=sys.stderr,
        )
    return parts


def _geometry_mesh(g) -> tuple[np.ndarray, np.ndarray]:
    if g.kind == "mesh":
        from ..collision import load_mesh

        return load_mesh(g.filename, g.size)
    if g.kind == "cylinder":
        return mesh_from_primitive("cylinder", g.size)
    return mesh_from_primitive(g.kind, g.size)


def collision_parts(checker) -> list[MeshPart]:
    """The checker's (padded) collision shapes, in their link frames."""
    parts = []
    for g, s in enumerate(checker.shapes):
        link = checker.kin.link_names[checker.shape_link[g]]
        if s.kind == "mesh":
            v, f = s.vertices, s.faces
        else:
            v, f = mesh_from_primitive(s.kind, s.size)
        parts.append(MeshPart(link, _transformed(v, s.local), f, (60, 200, 120), f"col{g}"))
    return parts


#: Colours of the sensor data and attached objects in the viewer.
CLOUD_COLOR = (20, 170, 160)
OCTOMAP_COLOR = (150, 90, 200)
ATTACHED_COLOR = (240, 170, 40)
#: At most this many points (octomap cells) are drawn per cloud (an even subsample).
MAX_DRAWN = 200_000


def cloud_parts(world) -> list[tuple]:
    """The world's point clouds and octomaps, to draw: ``(name, kind, centres (n, 3) in
    the world, rotation (3, 3), element size, colour)``; ``kind`` is ``pointcloud``
    (spheres of that radius) or ``octomap`` (cubes of that half edge, axis-aligned in
    the map's frame). Large clouds are subsampled to :data:`MAX_DRAWN` elements."""
    out = []
    for ob in world.obstacles:
        if ob.kind not in ("pointcloud", "octomap"):
            continue
        pts = ob.world_points()
        if len(pts) > MAX_DRAWN:
            pts = pts[:: -(-len(pts) // MAX_DRAWN)]
        color = CLOUD_COLOR if ob.kind == "pointcloud" else OCTOMAP_COLOR
        out.append((ob.name, ob.kind, pts, ob.pose[:3, :3], ob.size[0], color))
    return out


def attached_parts(checker) -> list[MeshPart]:
    """The objects attached at run time (``checker.attach``), in their link frames."""
    parts = []
    g0 = checker._attach.G0
    for g in range(g0, len(checker.shapes)):
        s = checker.shapes[g]
        link = checker.kin.link_names[checker.shape_link[g]]
        if s.kind == "mesh":
            v, f = s.vertices, s.faces
        else:
            v, f = mesh_from_primitive(s.kind, s.size)
        name = checker.shape_names[g]
        parts.append(MeshPart(link, _transformed(v, s.local), f, ATTACHED_COLOR, name))
    return parts


def obstacle_parts(world) -> list[MeshPart]:
    """Every obstacle of ``world`` as a mesh in the world frame (point clouds and
    octomaps: see :func:`cloud_parts`)."""
    parts = []
    for ob in world.obstacles:
        if ob.kind in ("pointcloud", "octomap"):
            continue
        if ob.kind == "mesh":
            v, f = ob.vertices, ob.faces
        else:
            v, f = mesh_from_primitive(ob.kind, ob.size)
        parts.append(MeshPart(None, _transformed(v, ob.pose), f, (120, 130, 150), ob.name))
    return parts
