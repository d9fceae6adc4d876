"""OctoMap's serialised octrees: the binary stream (``.bt``), the full map (``.ot``).

An ``OcTree`` of resolution ``res`` has depth 16: the root cube spans ``2^16``
cells per axis, its lower corner at ``-2^15 · res``; a node at depth ``d``
spans ``2^(16 - d)`` cells, and child ``i`` (0..7) takes the upper half along
x if ``i & 1``, along y if ``i & 2``, along z if ``i & 4``. Leaf centres of
the finest level sit at ``(floor(x / res) + 0.5) · res``.

**Binary stream** (``OcTree::writeBinaryData``; the bytes of a ``.bt`` file
after its ``data`` line, or the ``data`` of an octomap_msgs ``Octomap`` with
``binary: true``): the inner nodes in pre-order, two bytes each -- children
0-3, then 4-7 -- with two bits per child, bit ``2i`` first:

==========  ===========================================
bits        child
==========  ===========================================
``0, 0``    unknown (no node)
``1, 0``    a free leaf
``0, 1``    an occupied leaf
``1, 1``    an inner node (its record follows, in order)
==========  ===========================================

**Full map** (``OcTree::writeData``; a ``.ot`` file after ``data``, or a
message with ``binary: false``): every node in pre-order as its log-odds
(float32, little-endian) and one byte whose bit ``i`` says that child ``i``
exists. A leaf is occupied when its log-odds is at least
``log(p / (1 - p))`` for the occupancy threshold ``p`` (OctoMap's default 0.5).

:func:`read_octomap` reads either file; :func:`leaves_from_binary` and
:func:`leaves_from_full` decode the streams into occupied leaves (their lower
corner in finest cells, and depth); :func:`binary_from_leaves` writes a
binary stream (python-fcl's ``fcl.OcTree(res, data)`` reads it: the exact
reference of the collision checker). Streams are parsed without recursion and
refuse truncation, trailing bytes and nodes deeper than 16 by name.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._limits import get_int_limit, limit_hint
from .errors import SceneError

__all__ = [
    "DEPTH",
    "OctomapData",
    "binary_from_leaves",
    "leaves_from_binary",
    "leaves_from_full",
    "read_octomap",
    "voxels_from_leaves",
]

#: The depth of every OctoMap OcTree.
DEPTH = 16
_HALF = 1 << (DEPTH - 1)  # key of the origin: cell i spans [(i - 2^15) res, (i - 2^15 + 1) res)


@dataclass
class OctomapData:
    """An occupancy octree, decoded.

    Attributes
    ----------
    resolution : float
        Edge of the finest cells (m).
    keys : ndarray (L, 3) int64
        Lower corner of every occupied leaf, in finest cells (0 .. 2^16).
    depths : ndarray (L,) int64
        Each leaf's depth (16: a finest cell; less: a pruned block).
    binary : bytes
        The binary stream of the occupied leaves (as read, or written from them).
    """

    resolution: float
    keys: np.ndarray
    depths: np.ndarray
    binary: bytes

    def voxels(self) -> np.ndarray:
        """Centres (V, 3) of the finest occupied cells (pruned blocks expanded), m."""
        return (voxels_from_leaves(self.keys, self.depths) - _HALF + 0.5) * self.resolution


def _fail(msg: str, file, element=None, hint=None):
    return SceneError(msg, file=file, element=element, hint=hint)


def read_octomap(path, *, file=None, element=None, threshold: float = 0.5) -> OctomapData:
    """Read an OctoMap ``.bt`` (binary) or ``.ot`` (full probability) file.

    Parameters
    ----------
    path : path
        A regular file under ``max_cloud_mb``.
    threshold : float
        Occupancy probability at or above which a full map's leaf is occupied
        (binary maps store occupied leaves as such).

    Raises
    ------
    SceneError
        Not an OctoMap file, a tree other than ``OcTree``, a bad header, a
        truncated or malformed stream, more leaves than ``max_cloud_points``.
    """
    from ._readers import read_bounded

    p = Path(path)
    raw = read_bounded(p, kind="octomap", limit="max_cloud_mb", error=SceneError)
    where = {"file": file or p, "element": element}
    head, body = _split_header(raw, where)
    first = head[0] if head else ""
    fields = {}
    for line in head[1:]:
        if line.startswith("#") or not line.strip():
            continue
        key, _, value = line.partition(" ")
        fields[key.strip()] = value.strip()
    if first.startswith("# Octomap OcTree binary file"):
        binary = True
    elif first.startswith("# Octomap OcTree file"):
        binary = False
    else:
        raise _fail(
            "not an OctoMap file (the first line is not '# Octomap OcTree binary file' "
            "or '# Octomap OcTree file')",
            hint="give a .bt or .ot file written by OctoMap",
            **where,
        )
    tree_id = fields.get("id", "OcTree")
    if tree_id != "OcTree":
        raise _fail(
            f"octree type {tree_id!r} is not supported (only OcTree)",
            hint="convert the map to a plain OcTree (octomap's convert_octree)",
            **where,
        )
    res = _resolution(fields.get("res"), where)
    if binary:
        return leaves_from_binary(body, res, **where)
    return leaves_from_full(body, res, threshold=threshold, **where)


def _split_header(raw: bytes, where: dict) -> tuple[list[str], bytes]:
    """The header lines up to ``data`` and the bytes after its newline."""
    pos, lines = 0, []
    while True:
        end = raw.find(b"\n", pos)
        if end < 0 or len(lines) > 64:
            raise _fail(
                "no 'data' line in the first 64 header lines",
                hint="an OctoMap file has a text header ending in a line 'data'",
                **where,
            )
        line = raw[pos:end].decode("ascii", errors="replace").rstrip("\r")
        pos = end + 1
        if line.strip() == "data":
            return lines, raw[pos:]
        lines.append(line)


def _resolution(value, where: dict) -> float:
    try:
        res = float(value)
    except (TypeError, ValueError):
        res = math.nan
    if not (math.isfinite(res) and 1e-6 <= res <= 1e3):
        raise _fail(
            f"resolution {value!r} must be a number between 1e-6 and 1000 m",
            element=where.get("element") or "res",
            hint="the header needs a line 'res 0.05'",
            file=where["file"],
        )
    return res


def _bits(stream: np.ndarray) -> np.ndarray:
    """(R, 8) child codes 0..3 of R two-byte records (bit 2i + 2 · bit 2i+1)."""
    rec = stream.reshape(-1, 2).astype(np.int64)
    out = np.empty((len(rec), 8), dtype=np.int64)
    for i in range(4):
        for half in (0, 1):
            byte = rec[:, half]
            out[:, 4 * half + i] = ((byte >> (2 * i)) & 1) + 2 * ((byte >> (2 * i + 1)) & 1)
    return out


_FREE, _OCC, _INNER = 1, 2, 3  # codes: bit 2i set = 1, bit 2i+1 set = 2
_CHILD = np.array([[(i >> a) & 1 for a in range(3)] for i in range(8)], dtype=np.int64)


def _walk(
    children: np.ndarray, where: dict, what: str, deepest: int
) -> tuple[np.ndarray, np.ndarray]:
    """Depth and lower key of every record of a pre-order stream.

    ``children`` (R, 8) bool: which children of record r are records themselves
    (in order); ``deepest``: the largest depth a record may have (binary: 15,
    whose record describes the finest leaves; full: 16). Returns ``(depth
    (R,), key (R, 3))``; raises on truncation, trailing records and records
    past ``deepest``.
    """
    R = len(children)
    depth = np.zeros(R, dtype=np.int64)
    key = np.zeros((R, 3), dtype=np.int64)
    counts = children.sum(axis=1).tolist()
    kids = [np.flatnonzero(row).tolist() for row in children] if R else []
    stack = [(0, 0, 0, 0)]  # (depth, kx, ky, kz) of nodes whose record comes next
    for r in range(R):
        if not stack:
            raise _fail(
                f"{what}: {R - r} node record(s) after the end of the tree (byte "
                f"{r * (2 if what == 'binary stream' else 5)})",
                hint="the data holds one tree; check that it was not concatenated or padded",
                **where,
            )
        d, kx, ky, kz = stack.pop()
        depth[r] = d
        key[r] = kx, ky, kz
        if counts[r]:
            if d >= deepest:
                raise _fail(
                    f"{what}: a node at depth {d} has children below depth {deepest} "
                    f"(an OcTree has depth {DEPTH})",
                    hint="the data is not an OctoMap OcTree stream",
                    **where,
                )
            h = 1 << (DEPTH - d - 1)
            for i in reversed(kids[r]):
                b = _CHILD[i]
                stack.append((d + 1, kx + h * int(b[0]), ky + h * int(b[1]), kz + h * int(b[2])))
    if stack:
        raise _fail(
            f"{what} is truncated: {len(stack)} node(s) announced but not in the data",
            hint="the file or message was cut short; write it again",
            **where,
        )
    return depth, key


def _leaves(depth, key, occupied: np.ndarray, where: dict):
    """Occupied children (R, 8 mask) of records at (depth, key) as leaves."""
    r, i = np.nonzero(occupied)
    d = depth[r] + 1
    h = np.left_shift(1, DEPTH - d)
    keys = key[r] + _CHILD[i] * h[:, None]
    _cap_leaves(d, where)
    return np.ascontiguousarray(keys), d


def _cap_leaves(depths: np.ndarray, where: dict) -> None:
    cap = get_int_limit("max_cloud_points")
    total = float(np.sum(np.power(8.0, DEPTH - depths))) if len(depths) else 0.0
    if total > cap:
        raise _fail(
            f"the octomap has {total:,.0f} occupied cells of the finest size (pruned blocks "
            f"expanded), over the {cap:,} limit (max_cloud_points)",
            hint=limit_hint("max_cloud_points"),
            **where,
        )


def leaves_from_binary(data, resolution: float, *, file=None, element=None) -> OctomapData:
    """Decode a binary stream (bytes, or int8 values as in an octomap_msgs message).

    An empty stream is an empty tree.
    """
    where = {"file": file, "element": element}
    stream = (
        np.frombuffer(bytes(data), dtype=np.uint8)
        if not isinstance(data, np.ndarray)
        else (np.asarray(data).astype(np.int64).astype(np.uint8))
    )
    if len(stream) % 2:
        raise _fail(
            f"binary stream of {len(stream)} bytes is truncated (records are 2 bytes)",
            hint="the file or message was cut short; write it again",
            **where,
        )
    if not len(stream):
        return OctomapData(resolution, np.zeros((0, 3), np.int64), np.zeros(0, np.int64), b"")
    codes = _bits(stream)
    depth, key = _walk(codes == _INNER, where, "binary stream", DEPTH - 1)
    keys, depths = _leaves(depth, key, codes == _OCC, where)
    return OctomapData(resolution, keys, depths, stream.tobytes())


def leaves_from_full(
    data, resolution: float, *, threshold: float = 0.5, file=None, element=None
) -> OctomapData:
    """Decode a full-probability stream; leaves at or above ``threshold`` are occupied."""
    where = {"file": file, "element": element}
    raw = (
        bytes(data)
        if not isinstance(data, np.ndarray)
        else (np.asarray(data).astype(np.int64).astype(np.uint8).tobytes())
    )
    if not (0.0 < threshold < 1.0):
        raise _fail(f"occupancy threshold {threshold} must lie in (0, 1)", **where)
    if not raw:
        return OctomapData(resolution, np.zeros((0, 3), np.int64), np.zeros(0, np.int64), b"")
    if len(raw) % 5:  # every node is a record: its value and one byte of child flags
        raise _fail(
            f"full-probability stream of {len(raw)} bytes is truncated (records are 5 bytes)",
            hint="the file or message was cut short; write it again",
            **where,
        )
    rec = np.frombuffer(raw, dtype=np.dtype([("v", "<f4"), ("c", "u1")]))
    children = ((rec["c"][:, None].astype(np.int64) >> np.arange(8)) & 1).astype(bool)
    depth, key = _walk(children, where, "full-probability stream", DEPTH)
    value = rec["v"].astype(float)
    if not np.all(np.isfinite(value)):
        raise _fail("full-probability stream holds a log-odds that is not finite", **where)
    leaf = ~children.any(axis=1)
    occ = leaf & (value >= math.log(threshold / (1.0 - threshold)))
    d = depth[occ]
    _cap_leaves(d, where)
    keys = np.ascontiguousarray(key[occ])
    return OctomapData(resolution, keys, d, binary_from_leaves(keys, d))


def voxels_from_leaves(keys: np.ndarray, depths: np.ndarray) -> np.ndarray:
    """Lower keys (V, 3) of the finest cells of the leaves (pruned blocks expanded)."""
    keys = np.asarray(keys, dtype=np.int64).reshape(-1, 3)
    depths = np.asarray(depths, dtype=np.int64)
    out = [keys[depths == DEPTH]]
    for d in np.unique(depths[depths < DEPTH]).tolist():
        n = 1 << (DEPTH - d)
        grid = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3)
        out.append((keys[depths == d][:, None, :] + grid[None]).reshape(-1, 3))
    return np.concatenate(out) if out else np.zeros((0, 3), np.int64)


def binary_from_leaves(keys: np.ndarray, depths: np.ndarray | None = None) -> bytes:
    """A binary stream whose occupied leaves are ``keys`` (lower corners in finest
    cells, (L, 3)) at ``depths`` (L,; default 16); nothing else is known.

    Leaves must not overlap. Only occupied and unknown children are written (a
    collision check cares for nothing else).
    """
    keys = np.asarray(keys, dtype=np.int64).reshape(-1, 3)
    depths = np.full(len(keys), DEPTH, np.int64) if depths is None else np.asarray(depths)
    if not len(keys):
        return b""
    out = bytearray()
    # pre-order without recursion: a stack of (depth, lower key, leaf indices inside)
    stack = [(0, np.zeros(3, np.int64), np.arange(len(keys)))]
    while stack:
        d, lo, idx = stack.pop()
        h = 1 << (DEPTH - d - 1)
        k = keys[idx]
        child = (
            ((k[:, 0] - lo[0]) >= h) + 2 * ((k[:, 1] - lo[1]) >= h) + 4 * ((k[:, 2] - lo[2]) >= h)
        )
        codes = [0] * 8
        inner = []
        for i in range(8):
            sel = idx[child == i]
            if not len(sel):
                continue
            if len(sel) == 1 and depths[sel[0]] == d + 1:
                codes[i] = 2  # an occupied leaf: bits (0, 1)
            else:
                codes[i] = 3
                inner.append((d + 1, lo + _CHILD[i] * h, sel))
        b0 = sum(((c & 1) << (2 * i)) | ((c >> 1) << (2 * i + 1)) for i, c in enumerate(codes[:4]))
        b1 = sum(((c & 1) << (2 * i)) | ((c >> 1) << (2 * i + 1)) for i, c in enumerate(codes[4:]))
        out += bytes((b0, b1))
        stack.extend(reversed(inner))
    return bytes(out)


def keys_from_points(points: np.ndarray, resolution: float) -> np.ndarray:
    """The finest cells (lower keys (N, 3)) holding each point (m), as OctoMap's
    ``coordToKey``: ``floor(x / res) + 2^15``."""
    return (np.floor(np.asarray(points, dtype=float) / resolution) + _HALF).astype(np.int64)


def write_bt(path: str | os.PathLike[str], keys, resolution: float, depths=None) -> None:
    """Write a ``.bt`` file of occupied leaves (for tests and conversions)."""
    data = binary_from_leaves(keys, depths)
    codes = _bits(np.frombuffer(data, np.uint8)) if data else np.zeros((0, 8), np.int64)
    nodes = len(codes) + int(np.sum((codes == _OCC) | (codes == _FREE)))  # OctoMap checks it
    head = (
        "# Octomap OcTree binary file\n# written by cspace_ompl\nid OcTree\n"
        f"size {nodes}\nres {resolution!r}\ndata\n"
    )
    Path(path).write_bytes(head.encode("ascii") + data)
