"""One obstacle of a world: a primitive or a mesh, with its pose.

:class:`Obstacle` lives apart from :mod:`._world` so that the compact
:class:`~._obstacle_table.ObstacleTable` can hand out obstacles without importing the
world (no import cycle).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._checks import check_array, check_path, check_str
from ..errors import SceneError
from ._shapes import Shape, load_mesh, shape_from_primitive

__all__ = ["Obstacle"]

_SIZES = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2, "cone": 2}


@dataclass
class Obstacle:
    """One obstacle.

    Attributes
    ----------
    name : str
    kind : {"box", "sphere", "cylinder", "capsule", "cone", "mesh"}
    size : tuple
        box (x, y, z); sphere (r,); cylinder, capsule and cone (radius, length),
        length along the local z axis (a cone's apex at +length/2); mesh: scale
        (sx, sy, sz).
    pose : ndarray (4, 4)
        Pose in the world (the robot's root frame).
    filename : str, optional
        Mesh file, for meshes.
    vertices, faces : ndarray, optional
        An in-memory mesh (V, 3) and (F, 3), instead of a file.
    """

    name: str
    kind: str
    size: tuple
    pose: np.ndarray = field(default_factory=lambda: np.eye(4))
    filename: str | None = None
    vertices: np.ndarray | None = field(default=None, repr=False)
    faces: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        check_str(self.name, "obstacle name", error=SceneError)
        if not isinstance(self.kind, str) or self.kind not in (*_SIZES, "mesh"):
            raise SceneError(
                f"obstacle kind {self.kind!r} is not supported",
                element=f"obstacle '{self.name}'",
                hint="use box, sphere, cylinder, capsule or mesh",
            )
        where = f"obstacle '{self.name}' size"
        size = tuple(np.atleast_1d(check_array(self.size, where, finite=False, error=SceneError)))
        size = tuple(float(s) for s in size)
        want = _SIZES.get(self.kind, 3)
        if len(size) != want:
            raise SceneError(
                f"{self.kind} needs {want} size values, got {len(size)}",
                element=f"obstacle '{self.name}'",
                hint={
                    "box": "size: [x, y, z]",
                    "sphere": "size: [radius]",
                    "cylinder": "size: [radius, length]",
                    "capsule": "size: [radius, length]",
                    "cone": "size: [radius, length]",
                    "mesh": "scale: [sx, sy, sz]",
                }[self.kind],
            )
        if (
            not all(np.isfinite(size))
            or (self.kind != "mesh" and min(size) <= 0)
            or (self.kind == "mesh" and min(abs(s) for s in size) == 0)
        ):
            raise SceneError(
                f"{self.kind} size {list(size)} must be finite and positive",
                element=f"obstacle '{self.name}'",
                hint="give positive sizes",
            )
        self.size = size
        self.pose = check_array(self.pose, f"obstacle '{self.name}' pose", error=SceneError)
        if self.filename is not None:
            check_path(self.filename, "filename", error=SceneError)
        if self.pose.shape != (4, 4) or not np.all(np.isfinite(self.pose)):
            raise SceneError("pose must be a finite 4×4 matrix", element=f"obstacle '{self.name}'")
        if self.kind == "mesh":
            self._check_mesh()

    def _check_mesh(self) -> None:
        where = f"obstacle '{self.name}'"
        if self.vertices is None:
            if not self.filename:
                raise SceneError(
                    "a mesh obstacle needs a file, or vertices and faces",
                    element=where,
                    hint="give file: path/to/mesh.stl",
                )
            return
        v = check_array(self.vertices, f"{where} vertices", finite=False, error=SceneError)
        f = None if self.faces is None else np.asarray(self.faces)
        if f is not None and f.dtype == object:
            f = None
        ok = (
            v.ndim == 2
            and v.shape[1] == 3
            and np.all(np.isfinite(v))
            and f is not None
            and f.ndim == 2
            and f.shape[1] == 3
            and len(f) > 0
            and np.issubdtype(f.dtype, np.integer)
            and f.min() >= 0
            and f.max() < len(v)
        )
        if not ok:
            raise SceneError(
                "mesh vertices must be (V, 3) finite numbers and faces (F, 3) indices into them",
                element=where,
                hint="check the mesh's vertex and triangle lists",
            )
        self.vertices = v * np.asarray(self.size)
        self.faces = f.astype(np.int64)

    def shape(self, padding: float = 0.0) -> Shape:
        mesh = None
        if self.kind == "mesh":
            if self.vertices is not None:
                mesh = (self.vertices, self.faces)
            else:
                mesh = load_mesh(self.filename, self.size, element=f"obstacle '{self.name}'")
        return shape_from_primitive(self.kind, self.size, self.pose, padding, mesh)
