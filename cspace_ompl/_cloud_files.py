"""Point cloud files: ``.npy``, ``.ply`` and ``.pcd``, read into (N, 3) arrays.

Every file goes through the bounded reader (a regular file under
``max_cloud_mb``) and is parsed here, without third-party readers:

=========  =====================================================================
format     what is read
=========  =====================================================================
``.npy``   an (N, 3) array of real numbers (``numpy.load``, pickles refused)
``.ply``   the ``x y z`` properties of the ``vertex`` element; ``ascii``,
           ``binary_little_endian`` and ``binary_big_endian``; other vertex
           properties are skipped (list properties on vertices are refused),
           elements after the vertices are not read
``.pcd``   the ``x y z`` fields; ``DATA ascii``, ``binary`` and
           ``binary_compressed`` (LZF, decompressed here); ``VIEWPOINT`` is not
           applied (give the sensor pose as the cloud's pose)
=========  =====================================================================

Refused with an error that names the file and the problem: a truncated body,
a count that disagrees with the data, missing or extra columns, NaN or
infinite coordinates, coordinates beyond ``max_coordinate``, more points than
``max_cloud_points``. An empty cloud is valid (sensors return them).
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from ._limits import get_int_limit, get_limit, limit_hint
from .errors import SceneError

__all__ = ["CLOUD_SUFFIXES", "check_points", "lzf_decompress", "read_points"]

#: File name endings read by :func:`read_points`.
CLOUD_SUFFIXES = (".npy", ".ply", ".pcd")


def read_points(path: str | os.PathLike[str], *, file=None, element=None) -> np.ndarray:
    """The points (N, 3) float64 of a ``.npy``, ``.ply`` or ``.pcd`` file.

    Raises
    ------
    SceneError
        An unknown suffix, a file that is not regular or over ``max_cloud_mb``,
        a malformed or truncated file, NaN or infinite values, the wrong column
        count, more than ``max_cloud_points`` points.
    """
    from ._readers import read_bounded

    p = Path(path)
    where = {"file": file or p, "element": element}
    suffix = p.suffix.lower()
    if suffix not in CLOUD_SUFFIXES:
        raise SceneError(
            f"point cloud file {p.name!r} has an unknown type",
            hint=f"give a {', '.join(CLOUD_SUFFIXES)} file",
            **where,
        )
    raw = read_bounded(p, kind="point cloud", limit="max_cloud_mb", error=SceneError)
    reader = {".npy": _npy, ".ply": _ply, ".pcd": _pcd}[suffix]
    pts = reader(raw, where)
    return check_points(pts, **where)


def check_points(points, *, file=None, element=None, what: str = "point cloud") -> np.ndarray:
    """``points`` as a C-contiguous (N, 3) float64 array, or a clear error.

    Checks the shape, finiteness, ``max_coordinate`` and ``max_cloud_points``.
    """
    where = {"file": file, "element": element}
    try:
        pts = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise SceneError(
            f"{what} points are not numbers", hint="give an (N, 3) array of x, y, z", **where
        ) from None
    if pts.ndim == 1 and pts.size == 0:
        pts = pts.reshape(0, 3)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise SceneError(
            f"{what} has shape {list(pts.shape)}; points need 3 columns (x, y, z)",
            hint="give an (N, 3) array",
            **where,
        )
    cap = get_int_limit("max_cloud_points")
    if len(pts) > cap:
        raise SceneError(
            f"{what} has {len(pts):,} points, over the {cap:,} limit (max_cloud_points)",
            hint="down-sample it (voxel=...), or " + limit_hint("max_cloud_points"),
            **where,
        )
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise SceneError(
            f"{what} point {i} is {pts[i].tolist()} ({int(bad.sum()):,} points are NaN or "
            "infinite)",
            hint="drop the invalid points (a depth sensor's NaN pixels) before loading",
            **where,
        )
    big = get_limit("max_coordinate")
    if len(pts) and float(np.abs(pts).max()) > big:
        i = int(np.argmax(np.abs(pts).max(axis=1)))
        raise SceneError(
            f"{what} point {i} is {pts[i].tolist()}, beyond the {big:g} m limit (max_coordinate)",
            hint="check the units (metres), or " + limit_hint("max_coordinate"),
            **where,
        )
    return np.ascontiguousarray(pts)


def _fail(msg: str, where: dict, hint: str | None = None) -> SceneError:
    return SceneError(msg, hint=hint, **where)


# -- .npy ------------------------------------------------------------------------------
def _npy(raw: bytes, where: dict) -> np.ndarray:
    try:
        arr = np.load(io.BytesIO(raw), allow_pickle=False)
    except ValueError as exc:  # pickled objects, a bad header, a short body
        raise _fail(
            f"not a readable .npy array ({exc})", where, "save it with numpy.save"
        ) from None
    except (OSError, EOFError) as exc:
        raise _fail(f".npy file is truncated or not an array ({exc})", where) from None
    if not isinstance(arr, np.ndarray) or not (
        np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)
    ):
        raise _fail(
            f".npy array has dtype {getattr(arr, 'dtype', '?')}, not real numbers",
            where,
            "save an (N, 3) float array",
        )
    return arr


# -- .ply ------------------------------------------------------------------------------
_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
    "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip


def _header(raw: bytes, end_marker: bytes, where: dict, kind: str, max_lines: int = 256):
    """(lines, body offset) of a text header ending in the line ``end_marker``
    (``end_marker`` may be a prefix, as PCD's ``DATA ...`` line)."""
    pos, lines = 0, []
    while len(lines) < max_lines:
        end = raw.find(b"\n", pos)
        if end < 0:
            break
        line = raw[pos:end].rstrip(b"\r").decode("ascii", errors="replace")
        pos = end + 1
        lines.append(line)
        if line.strip().encode().startswith(end_marker):
            return lines, pos
    raise _fail(
        f"{kind} header has no '{end_marker.decode()}' line (in its first {max_lines} lines)",
        where,
        f"give a {kind} file with a complete header",
    )


def _ply(raw: bytes, where: dict) -> np.ndarray:
    if not raw.startswith(b"ply"):
        raise _fail("not a PLY file (it does not start with 'ply')", where)
    lines, body = _header(raw, b"end_header", where, "PLY")
    fmt = None
    elements: list[list] = []  # [name, count, [(prop, dtype or None for lists)]]
    for n, line in enumerate(lines[1:-1], start=2):
        parts = line.split()
        if not parts or parts[0] in ("comment", "obj_info"):
            continue
        if parts[0] == "format" and len(parts) >= 2:
            fmt = parts[1]
        elif parts[0] == "element" and len(parts) == 3:
            try:
                count = int(parts[2])
            except ValueError:
                count = -1
            if count < 0:
                raise _fail(f"PLY header line {n}: bad element count {parts[2]!r}", where)
            elements.append([parts[1], count, []])
        elif parts[0] == "property" and elements:
            if len(parts) >= 5 and parts[1] == "list":
                elements[-1][2].append((parts[4], None))
            elif len(parts) == 3 and parts[1] in _PLY_TYPES:
                elements[-1][2].append((parts[2], _PLY_TYPES[parts[1]]))
            else:
                raise _fail(f"PLY header line {n}: cannot read {line!r}", where)
        else:
            raise _fail(f"PLY header line {n}: cannot read {line!r}", where)
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise _fail(
            f"PLY format {fmt!r} is not supported",
            where,
            "use ascii, binary_little_endian or binary_big_endian",
        )
    skip_rows = 0
    skip_bytes = 0
    for name, count, props in elements:
        if name == "vertex":
            return _ply_vertices(
                raw,
                body,
                fmt,
                count,
                props=props,
                skip_rows=skip_rows,
                skip_bytes=skip_bytes,
                where=where,
            )
        if any(t is None for _, t in props):
            raise _fail(
                f"PLY element {name!r} with list properties comes before the vertices",
                where,
                "write the vertex element first",
            )
        skip_rows += count
        skip_bytes += count * sum(np.dtype(t).itemsize for _, t in props)
    raise _fail("PLY file has no 'vertex' element", where)


def _ply_vertices(raw, body, fmt, count, *, props, skip_rows, skip_bytes, where) -> np.ndarray:
    names = [p for p, _ in props]
    for axis in ("x", "y", "z"):
        if axis not in names:
            raise _fail(
                f"PLY vertices have no '{axis}' property (they have {names})",
                where,
                "give x, y, z vertex properties",
            )
    if any(t is None for _, t in props):
        raise _fail("PLY vertices with list properties are not supported", where)
    _cap(count, where)
    if fmt == "ascii":
        text = raw[body:].decode("ascii", errors="replace").split("\n")
        rows = [r for r in text[skip_rows : skip_rows + count]]
        if len(rows) < count:
            raise _fail(f"PLY file is truncated: {len(rows)} of {count} vertex rows", where)
        try:
            vals = np.array([r.split() for r in rows], dtype=float)
        except ValueError:
            bad = next(i for i, r in enumerate(rows) if len(r.split()) != len(props))
            raise _fail(
                f"PLY vertex row {bad} has {len(rows[bad].split())} values, expected {len(props)}",
                where,
            ) from None
        if count and (vals.ndim != 2 or vals.shape[1] != len(props)):
            raise _fail(f"PLY vertex rows do not have {len(props)} values each", where)
        vals = vals.reshape(count, len(props))
        return vals[:, [names.index(a) for a in "xyz"]]
    order = "<" if fmt == "binary_little_endian" else ">"
    dt = np.dtype([(p, order + t) for p, t in props])
    start = body + skip_bytes
    need = count * dt.itemsize
    if len(raw) - start < need:
        raise _fail(
            f"PLY file is truncated: {max(len(raw) - start, 0):,} bytes for {count:,} vertices "
            f"of {dt.itemsize} bytes",
            where,
        )
    rec = np.frombuffer(raw, dtype=dt, count=count, offset=start)
    return np.column_stack([rec["x"], rec["y"], rec["z"]]).astype(float)


def _cap(count: int, where: dict) -> None:
    cap = get_int_limit("max_cloud_points")
    if count > cap:
        raise _fail(
            f"point cloud has {count:,} points, over the {cap:,} limit (max_cloud_points)",
            where,
            "down-sample it, or " + limit_hint("max_cloud_points"),
        )


# -- .pcd ------------------------------------------------------------------------------
_PCD_TYPES = {
    ("F", 4): "f4", ("F", 8): "f8", ("I", 1): "i1", ("I", 2): "i2", ("I", 4): "i4",
    ("I", 8): "i8", ("U", 1): "u1", ("U", 2): "u2", ("U", 4): "u4", ("U", 8): "u8",
}  # fmt: skip


def _pcd(raw: bytes, where: dict) -> np.ndarray:
    lines, body = _header(raw, b"DATA", where, "PCD")
    head: dict[str, list[str]] = {}
    for line in lines:
        parts = line.split()
        if parts and not parts[0].startswith("#"):
            head[parts[0].upper()] = parts[1:]
    fields = head.get("FIELDS", [])
    n = len(fields)
    sizes = head.get("SIZE", [])
    types = head.get("TYPE", [])
    counts = head.get("COUNT", ["1"] * n)
    if not fields or len(sizes) != n or len(types) != n or len(counts) != n:
        raise _fail(
            f"PCD header: FIELDS ({n}), SIZE ({len(sizes)}), TYPE ({len(types)}) and COUNT "
            f"({len(counts)}) must list the same number of entries",
            where,
        )
    try:
        dts = [_PCD_TYPES[(t.upper(), int(s))] for t, s in zip(types, sizes)]
        counts_i = [int(c) for c in counts]
        points = (
            int(head["POINTS"][0])
            if "POINTS" in head
            else (int(head["WIDTH"][0]) * int(head.get("HEIGHT", ["1"])[0]))
        )
    except (KeyError, ValueError, IndexError):
        raise _fail(
            "PCD header: cannot read SIZE/TYPE/COUNT/POINTS", where, "check the header lines"
        ) from None
    if points < 0 or min(counts_i) < 1:
        raise _fail("PCD header: negative POINTS or a COUNT below 1", where)
    for axis in ("x", "y", "z"):
        if axis not in fields:
            raise _fail(f"PCD fields {fields} have no '{axis}'", where, "give x, y, z fields")
        if counts_i[fields.index(axis)] != 1:
            raise _fail(f"PCD field '{axis}' has COUNT {counts_i[fields.index(axis)]}", where)
    _cap(points, where)
    mode = head["DATA"][0].lower() if head.get("DATA") else ""
    cols = []  # (name, dtype, count)
    for name, dt, c in zip(fields, dts, counts_i):
        cols.append((name, dt, c))
    if mode == "ascii":
        return _pcd_ascii(raw[body:], cols, points, where)
    if mode == "binary":
        dt = np.dtype([(f"{k}_{name}", "<" + t, (c,)) for k, (name, t, c) in enumerate(cols)])
        need = points * dt.itemsize
        if len(raw) - body < need:
            raise _fail(
                f"PCD file is truncated: {len(raw) - body:,} bytes for {points:,} points of "
                f"{dt.itemsize} bytes",
                where,
            )
        rec = np.frombuffer(raw, dtype=dt, count=points, offset=body)
        return np.column_stack(
            [rec[f"{fields.index(a)}_{a}"][:, 0].astype(float) for a in "xyz"]
        ).reshape(points, 3)
    if mode == "binary_compressed":
        return _pcd_compressed(raw[body:], cols, points, where)
    raise _fail(
        f"PCD DATA {mode!r} is not supported", where, "use ascii, binary or binary_compressed"
    )


def _pcd_ascii(body: bytes, cols, points: int, where: dict) -> np.ndarray:
    width = sum(c for _, _, c in cols)
    rows = [r for r in body.decode("ascii", errors="replace").split("\n") if r.strip()]
    if len(rows) < points:
        raise _fail(f"PCD file is truncated: {len(rows)} of {points} point rows", where)
    rows = rows[:points]
    try:
        vals = np.array([r.split() for r in rows], dtype=float).reshape(points, -1)
    except ValueError:
        bad = next((i for i, r in enumerate(rows) if len(r.split()) != width), 0)
        raise _fail(
            f"PCD point row {bad} has {len(rows[bad].split())} values, expected {width}",
            where,
        ) from None
    if vals.shape[1] != width:
        raise _fail(f"PCD point rows have {vals.shape[1]} values, expected {width}", where)
    offset = {}
    o = 0
    for name, _, c in cols:
        offset[name] = o
        o += c
    return vals[:, [offset[a] for a in "xyz"]]


def _pcd_compressed(body: bytes, cols, points: int, where: dict) -> np.ndarray:
    if len(body) < 8:
        raise _fail("PCD binary_compressed data is truncated (no size words)", where)
    csize, usize = np.frombuffer(body[:8], dtype="<u4").tolist()
    width = sum(np.dtype(t).itemsize * c for _, t, c in cols)
    if usize != width * points:
        raise _fail(
            f"PCD binary_compressed: {usize:,} uncompressed bytes, but {points:,} points of "
            f"{width} bytes need {width * points:,}",
            where,
        )
    if len(body) - 8 < csize:
        raise _fail(
            f"PCD file is truncated: {len(body) - 8:,} of {csize:,} compressed bytes", where
        )
    data = lzf_decompress(body[8 : 8 + csize], usize, where)
    # column-major: every field's values for all points, one field after the other
    out = {}
    o = 0
    for name, t, c in cols:
        n = np.dtype(t).itemsize * c * points
        out[name] = np.frombuffer(data, dtype="<" + t, count=c * points, offset=o)
        o += n
    return np.column_stack([out[a].astype(float) for a in "xyz"]).reshape(points, 3)


def lzf_decompress(src: bytes, size: int, where: dict | None = None) -> bytes:
    """LZF (liblzf's format, as PCL writes it) decompressed into exactly ``size`` bytes.

    A control byte ``c < 32`` starts a literal run of ``c + 1`` bytes; otherwise
    ``c >> 5`` is a length (7: one more length byte follows) and the next byte
    completes a back-reference ``((c & 31) << 8) + byte + 1`` bytes behind,
    copying ``length + 2`` bytes (which may overlap what they copy).
    """
    where = where or {"file": None, "element": None}
    out = bytearray(size)
    ip, op, n = 0, 0, len(src)
    try:
        while ip < n:
            ctrl = src[ip]
            ip += 1
            if ctrl < 32:
                run = ctrl + 1
                if ip + run > n or op + run > size:
                    raise IndexError
                out[op : op + run] = src[ip : ip + run]
                ip += run
                op += run
                continue
            length = ctrl >> 5
            if length == 7:
                length += src[ip]
                ip += 1
            ref = op - ((ctrl & 31) << 8) - src[ip] - 1
            ip += 1
            length += 2
            if ref < 0 or op + length > size:
                raise IndexError
            if ref + length <= op:
                out[op : op + length] = out[ref : ref + length]
            else:  # overlapping: repeats the last (op - ref) bytes
                for k in range(length):
                    out[op + k] = out[ref + k]
            op += length
    except IndexError:
        raise _fail(
            "PCD binary_compressed data is corrupt or truncated (LZF)",
            where,
            "write the file again (pcl::io::savePCDFileBinaryCompressed)",
        ) from None
    if op != size:
        raise _fail(
            f"PCD binary_compressed data decompresses to {op:,} bytes, expected {size:,}",
            where,
        )
    return bytes(out)
