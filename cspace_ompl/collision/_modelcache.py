"""The robot's preprocessed collision model on disk: mesh arrays, sphere covers, parts.

Two kinds of entries in the model cache (:mod:`cspace_ompl._diskcache`: ``.npz``
without pickle, checksummed, keyed by content and the library version):

* ``mesh`` -- the vertices and faces of one mesh file at one scale, keyed by
  the file's bytes (and the reader's source). A hit skips ``import trimesh``
  (about a second) and the parse.
* ``collision_model`` -- for one list of robot shapes (keyed by their kinds,
  sizes and geometry bytes, and the source of the code that computes it):
  every shape's outer and inner sphere covers and the vertex sets of its
  convex parts. A hit skips the k-means covers and the connected-components
  split (and ``import scipy``).

A miss computes and stores; an unwritable or disabled cache (``off``) only
means the work is redone, never an error. Verdicts cannot depend on the cache:
an entry holds exactly the arrays the computation returns.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

import numpy as np

from .._diskcache import content_key, load_arrays, save_arrays

__all__ = ["cached_mesh", "cached_shape_model", "shape_digest"]


@functools.lru_cache(maxsize=4)
def _code_digest(*names: str) -> str:
    """SHA-256 of the modules that compute an entry: a change of the code is a new key."""
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for name in names:
        try:
            h.update((here / name).read_bytes())
        except OSError:
            h.update(b"missing")
    return h.hexdigest()


def cached_mesh(path: str, scale, file=None, element=None) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and faces (F, 3) of a mesh file, scaled, through the cache."""
    from ._shapes import _MESH_CACHE, load_mesh

    scale = tuple(float(s) for s in scale)
    mem = (str(path), scale)
    if mem in _MESH_CACHE:
        return _MESH_CACHE[mem]
    key = content_key("mesh", [path], scale=scale, code=_code_digest("_shapes.py"))
    hit = load_arrays("mesh", key, _MESH_LAYOUT)
    if hit is not None and _valid_mesh(hit["vertices"], hit["faces"]):
        out = (np.asarray(hit["vertices"], dtype=float), np.asarray(hit["faces"], dtype=np.int64))
        _MESH_CACHE[mem] = out
        return out
    verts, faces = load_mesh(path, scale, file, element)
    save_arrays("mesh", key, {"vertices": verts, "faces": faces})
    return verts, faces


#: The layout of a ``mesh`` entry: float vertices (V, 3), integer faces (F, 3).
_MESH_LAYOUT = {"vertices": ("f", (None, 3)), "faces": ("iu", (None, 3))}


def _valid_mesh(vertices: np.ndarray, faces: np.ndarray) -> bool:
    """A cached mesh the reader could have returned: finite vertices, faces indexing
    them (else the entry is a miss, not the mesh file's fault)."""
    if not np.all(np.isfinite(vertices)):
        return False
    return faces.size == 0 or (int(faces.min()) >= 0 and int(faces.max()) < len(vertices))


def shape_digest(shapes) -> str:
    """SHA-256 over the shapes' kinds, sizes, centres, radii and mesh arrays."""
    h = hashlib.sha256()
    for s in shapes:
        h.update(f"{s.kind}|{tuple(s.size)!r}|{s.radius!r}|".encode())
        h.update(np.ascontiguousarray(s.center, dtype=float).tobytes())
        if s.vertices is not None:
            h.update(np.ascontiguousarray(s.vertices, dtype=float).tobytes())
            h.update(np.ascontiguousarray(s.faces, dtype=np.int64).tobytes())
    return h.hexdigest()


def cached_shape_model(shapes, compute):
    """Per shape ``(outer (k, 4), inner (j, 4), parts [list of (n, 3)])`` through the cache.

    ``compute(shape)`` returns that triple for one shape; it runs only on a miss.
    """
    key = content_key(
        "collision_model",
        [],
        shapes=shape_digest(shapes),
        n=len(shapes),
        code=_code_digest("_fast.py", "_spheres.py", "_modelcache.py"),
    )
    G = len(shapes)
    hit = load_arrays("collision_model", key, _model_layout(G))
    if hit is not None and _valid(hit, G):
        out = []
        so, si, pv = hit["outer"], hit["inner"], hit["part_verts"]
        so_n, si_n, parts_n, part_len = (
            hit["outer_n"],
            hit["inner_n"],
            hit["parts_n"],
            hit["part_len"],
        )
        o = i = p = v = 0
        for g in range(G):
            outer = so[o : o + so_n[g]]
            inner = si[i : i + si_n[g]]
            parts = []
            for _ in range(int(parts_n[g])):
                n = int(part_len[p])
                parts.append(pv[v : v + n])
                v += n
                p += 1
            out.append((outer, inner, parts))
            o += int(so_n[g])
            i += int(si_n[g])
        return out
    out = [compute(s) for s in shapes]
    parts_flat = [p for _, _, parts in out for p in parts]
    save_arrays(
        "collision_model",
        key,
        {
            "outer": np.concatenate([o for o, _, _ in out]) if out else np.zeros((0, 4)),
            "inner": np.concatenate([i for _, i, _ in out]) if out else np.zeros((0, 4)),
            "outer_n": np.array([len(o) for o, _, _ in out], dtype=np.int64),
            "inner_n": np.array([len(i) for _, i, _ in out], dtype=np.int64),
            "parts_n": np.array([len(p) for _, _, p in out], dtype=np.int64),
            "part_len": np.array([len(p) for p in parts_flat], dtype=np.int64),
            "part_verts": np.concatenate(parts_flat) if parts_flat else np.zeros((0, 3)),
        },
    )
    return out


def _model_layout(G: int) -> dict:
    """The layout of a ``collision_model`` entry for G shapes: spheres (k, 4) as
    centre and radius, per-shape counts (G,), part lengths and vertices (n, 3)."""
    return {
        "outer": ("f", (None, 4)),
        "inner": ("f", (None, 4)),
        "outer_n": ("iu", (G,)),
        "inner_n": ("iu", (G,)),
        "parts_n": ("iu", (G,)),
        "part_len": ("iu", (None,)),
        "part_verts": ("f", (None, 3)),
    }


def _valid(hit: dict, G: int) -> bool:
    """The counts are non-negative and add up to the arrays they split."""
    counts = ("outer_n", "inner_n", "parts_n", "part_len")
    if any(hit[k].size and int(hit[k].min()) < 0 for k in counts):
        return False
    return (
        len(hit["outer_n"]) == G
        and len(hit["inner_n"]) == G
        and len(hit["parts_n"]) == G
        and int(hit["outer_n"].sum()) == len(hit["outer"])
        and int(hit["inner_n"].sum()) == len(hit["inner"])
        and int(hit["parts_n"].sum()) == len(hit["part_len"])
        and int(hit["part_len"].sum()) == len(hit["part_verts"])
    )
