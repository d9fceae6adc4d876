"""Meshes are read through a bounded reader and validated before FCL sees them.

FCL trusts its input: a face index out of range or negative is read past the
vertex buffer (a segfault), a vertex near 1e300 overflows its bounding-volume
arithmetic (a segfault), and a 200 MB mesh can end in ``std::bad_alloc``
(an abort). So every mesh -- from a file named by a URDF or a scene, or given
inline in a MoveIt scene -- passes :func:`validate_mesh` first:

* faces an ``(F, 3)`` integer array with every index in ``0 .. V-1``;
* vertices a finite ``(V, 3)`` array whose magnitudes (after scaling) stay
  within ``max_coordinate`` (1e4 m by default, the URDF cap);
* at most ``max_mesh_vertices`` vertices and ``max_mesh_faces`` faces;
* degenerate faces (a repeated index, or zero area) are dropped with one
  warning; a mesh with no face left is refused.

:func:`read_mesh_file` reads the file with the ``max_mesh_mb`` size cap (64 MiB:
the largest real mesh seen, in example-robot-data, is a 28.8 MB COLLADA
file). COLLADA (``.dae``) is XML, so it gets the URDF rules: UTF-8 only, and
no DTD or entity declarations, checked on the bytes before any parser runs.
"""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np

from .._limits import get_int_limit, get_limit, limit_hint
from .._readers import check_xml_encoding, read_bounded
from ..errors import ModelError

__all__ = ["load_mesh_arrays", "read_mesh_file", "validate_mesh"]


def read_mesh_file(path, file=None, element=None) -> bytes:
    """The bytes of a mesh file, bounded; COLLADA files pass the XML checks too."""
    p = Path(path)
    what = f"mesh {p.name}"
    data = read_bounded(p, kind="mesh", limit="max_mesh_mb", error=ModelError)
    if p.suffix.lower() == ".dae":
        check_xml_encoding(data, p, "COLLADA mesh", ModelError)
        for token in (b"<!DOCTYPE", b"<!ENTITY"):
            at = data.find(token)
            if at >= 0:
                n_line = data[:at].count(b"\n") + 1
                line = f"line {n_line}"
                raise ModelError(
                    f"{what} declares a DTD or XML entities ({token.decode()}), which are "
                    "refused: they can read local files or expand to gigabytes",
                    file=file or p,
                    element=f"{element}: {line}" if element else line,
                    hint="re-export the mesh without a DOCTYPE",
                )
    return data


def load_mesh_arrays(path, file=None, element=None) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices (V, 3) float, faces (F, 3) int64)`` of a mesh file, unvalidated.

    The file is read by :func:`read_mesh_file` and parsed by trimesh from
    memory, so trimesh never opens the path itself.
    """
    p = Path(path)
    data = read_mesh_file(p, file, element)  # refusals first: trimesh takes seconds to import
    import trimesh

    loaded = trimesh.load(
        io.BytesIO(data), file_type=p.suffix.lower().lstrip("."), force="mesh", process=False
    )
    verts = np.asarray(loaded.vertices, dtype=float)
    faces = np.asarray(loaded.faces)
    return verts, faces


def validate_mesh(
    verts, faces, what: str, file=None, element=None
) -> tuple[np.ndarray, np.ndarray]:
    """Check a mesh for FCL; return ``(vertices float64 (V, 3), faces int64 (F, 3))``.

    Parameters
    ----------
    verts : array_like, shape (V, 3)
        Vertex positions (already scaled), in metres.
    faces : array_like, shape (F, 3)
        Vertex indices of each triangle.
    what : str
        The mesh's name for messages (``"mesh arm.stl"``).

    Raises
    ------
    ModelError
        Wrong shapes, out-of-range or negative indices, non-finite or huge
        vertices, too many vertices or faces, no non-degenerate face.
    """

    def fail(msg: str, hint: str) -> ModelError:
        return ModelError(f"{what}: {msg}", file=file, element=element, hint=hint)

    v = np.asarray(verts)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3 or v.dtype.kind not in "fiu":
        raise fail(f"vertices have shape {v.shape}, expected (V, 3) numbers", "export triangles")
    if f.ndim != 2 or f.shape[1] != 3 or (f.size and f.dtype.kind not in "iu"):
        raise fail(f"faces have shape {f.shape}, expected (F, 3) indices", "export triangles")
    max_v, max_f = get_int_limit("max_mesh_vertices"), get_int_limit("max_mesh_faces")
    if len(v) > max_v:
        raise fail(
            f"{len(v):,} vertices, over the {max_v:,} limit (max_mesh_vertices)",
            limit_hint("max_mesh_vertices"),
        )
    if len(f) > max_f:
        raise fail(
            f"{len(f):,} faces, over the {max_f:,} limit (max_mesh_faces)",
            limit_hint("max_mesh_faces"),
        )
    if len(f) == 0 or len(v) < 3:
        raise fail("has no triangles", "export the mesh with its faces")
    v = v.astype(float, copy=False)
    if not np.all(np.isfinite(v)):
        raise fail("has non-finite vertices (NaN or infinity)", "repair the mesh")
    cap = get_limit("max_coordinate")
    big = float(np.max(np.abs(v)))
    if big > cap:
        raise fail(
            f"a vertex coordinate of {big:.3g} m is beyond the {cap:g} m limit (max_coordinate)",
            "check the mesh's units and scale, or " + limit_hint("max_coordinate"),
        )
    lo, hi = int(f.min()), int(f.max())
    if lo < 0 or hi >= len(v):
        bad = lo if lo < 0 else hi
        raise fail(
            f"face index {bad} is out of range for {len(v)} vertices",
            f"every face index must lie in 0..{len(v) - 1}; repair the mesh",
        )
    f = f.astype(np.int64, copy=False)
    tri = v[f]
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    keep = ~repeated & (area2 > 0)
    dropped = int(len(f) - keep.sum())
    if dropped == len(f):
        raise fail("every face is degenerate (zero area)", "repair the mesh")
    if dropped:
        warnings.warn(
            f"{what}: dropped {dropped} degenerate face(s) of {len(f)}",
            stacklevel=3,
        )
        f = f[keep]
    return v, np.ascontiguousarray(f)
