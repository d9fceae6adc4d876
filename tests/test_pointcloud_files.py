"""Point cloud and octomap files: every reader on files written here, and bad files.

The readers are our own (``cspace_ompl/_cloud_files.py``,
``cspace_ompl/_octomap_format.py``); the files are written by this test (PLY and
PCD by hand, LZF by a small compressor below), and the octomaps are checked
against python-fcl's ``fcl.OcTree`` and, when it is installed, pyoctomap.
"""

from __future__ import annotations

import struct
import warnings

import numpy as np
import pytest

from cspace_ompl import _limits
from cspace_ompl._cloud_files import lzf_decompress, read_points
from cspace_ompl._octomap_format import (
    binary_from_leaves,
    keys_from_points,
    leaves_from_binary,
    read_octomap,
    write_bt,
)
from cspace_ompl.collision import OctoMap, PointCloud
from cspace_ompl.errors import SceneError

RNG = np.random.default_rng(7)
PTS = RNG.uniform(-1, 1, (257, 3))


@pytest.fixture(autouse=True)
def _limits_reset():
    yield
    _limits.reset_limits()


# -- writers used by the tests ------------------------------------------------------------
def _ply(path, pts, fmt="ascii", extra=True):
    props = ["x", "y", "z"] + (["intensity"] if extra else [])
    head = ["ply", f"format {fmt} 1.0", "comment written by a test", f"element vertex {len(pts)}"]
    head += [f"property float {p}" for p in props]
    head += ["element face 1", "property list uchar int vertex_indices", "end_header"]
    vals = np.column_stack([pts, np.arange(len(pts))]) if extra else pts
    body = b""
    if fmt == "ascii":
        body = (
            "\n".join(" ".join(f"{v:.9g}" for v in row) for row in vals) + "\n3 0 1 2\n"
        ).encode()
    else:
        order = "<" if fmt == "binary_little_endian" else ">"
        body = vals.astype(order + "f4").tobytes() + struct.pack(order + "Biii", 3, 0, 1, 2)
    path.write_bytes(("\n".join(head) + "\n").encode() + body)


def _lzf_compress(data: bytes) -> bytes:
    """A small, valid LZF compressor (greedy, 3-byte hash) for the tests."""
    out, lit, i, table = bytearray(), bytearray(), 0, {}

    def flush():
        while lit:
            chunk = lit[:32]
            out.append(len(chunk) - 1)
            out.extend(chunk)
            del lit[: len(chunk)]

    n = len(data)
    while i < n:
        key = data[i : i + 3]
        ref = table.get(key) if len(key) == 3 else None
        table[key] = i
        if ref is not None and i - ref - 1 < 8192:
            length = 3
            while i + length < n and length < 264 and data[ref + length] == data[i + length]:
                length += 1
            flush()
            off = i - ref - 1
            ln = length - 2
            if ln < 7:
                out.append((ln << 5) | (off >> 8))
            else:
                out.append((7 << 5) | (off >> 8))
                out.append(ln - 7)
            out.append(off & 0xFF)
            i += length
        else:
            lit.append(data[i])
            i += 1
    flush()
    return bytes(out)


def _pcd(path, pts, mode="ascii", extra=True):
    fields = ["x", "y", "z"] + (["rgb"] if extra else [])
    n = len(pts)
    head = [
        "# .PCD v0.7 - written by a test",
        "VERSION 0.7",
        "FIELDS " + " ".join(fields),
        "SIZE " + " ".join(["4"] * len(fields)),
        "TYPE " + " ".join(["F"] * len(fields)),
        "COUNT " + " ".join(["1"] * len(fields)),
        f"WIDTH {n}",
        "HEIGHT 1",
        "VIEWPOINT 0 0 0 1 0 0 0",
        f"POINTS {n}",
        f"DATA {mode}",
    ]
    vals = np.column_stack([pts, np.ones(n)]) if extra else np.asarray(pts)
    vals = vals.astype("<f4")
    if mode == "ascii":
        body = ("\n".join(" ".join(f"{v:.9g}" for v in row) for row in vals) + "\n").encode()
    elif mode == "binary":
        body = vals.tobytes()
    else:  # column-major, then LZF
        raw = np.ascontiguousarray(vals.T).tobytes()
        comp = _lzf_compress(raw)
        body = struct.pack("<II", len(comp), len(raw)) + comp
    path.write_bytes(("\n".join(head) + "\n").encode() + body)


# -- point clouds ------------------------------------------------------------------------
def test_npy(tmp_path):
    f = tmp_path / "c.npy"
    np.save(f, PTS.astype(np.float32))
    np.testing.assert_allclose(read_points(f), PTS, atol=1e-6)


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
def test_ply(tmp_path, fmt):
    f = tmp_path / "c.ply"
    _ply(f, PTS, fmt)
    np.testing.assert_allclose(read_points(f), PTS, atol=1e-6)


@pytest.mark.parametrize("mode", ["ascii", "binary", "binary_compressed"])
def test_pcd(tmp_path, mode):
    f = tmp_path / "c.pcd"
    _pcd(f, PTS, mode)
    np.testing.assert_allclose(read_points(f), PTS, atol=1e-6)


def test_lzf_round_trip_with_overlapping_references():
    data = b"abcabcabcabcabcabc" * 50 + bytes(range(256)) + b"\x00" * 300
    comp = _lzf_compress(data)
    assert len(comp) < len(data)  # back-references were written (and overlap)
    assert lzf_decompress(comp, len(data)) == data


def test_pointcloud_from_file_and_voxels(tmp_path):
    f = tmp_path / "c.pcd"
    dense = np.repeat(PTS, 4, axis=0) + RNG.normal(0, 1e-4, (4 * len(PTS), 3))
    _pcd(f, dense, "binary")
    cloud = PointCloud.from_file("scan", f, 0.02, voxel=0.01)
    # points closer than a voxel collapse into one (their centroid)
    assert len(PTS) <= len(cloud) < len(dense)
    assert cloud.radius == 0.02 and cloud.kind == "pointcloud"


@pytest.mark.parametrize(
    ("write", "needle"),
    [
        (lambda f: f.write_bytes(b"\x93NUMPY\x01\x00v\x00{'descr': '<f8', 'fortran_order'"), "npy"),
        (lambda f: np.save(f, np.zeros((5, 2))), "3 columns"),
        (lambda f: np.save(f, np.array([[0.0, 1.0, np.nan]])), "NaN"),
        (lambda f: np.save(f, np.array([[0.0, 1.0, 2e9]])), "max_coordinate"),
    ],
)
def test_bad_npy(tmp_path, write, needle):
    f = tmp_path / "c.npy"
    write(f)
    with pytest.raises(SceneError, match=needle) as err:
        read_points(f)
    assert "c.npy" in str(err.value)


def test_bad_ply_and_pcd(tmp_path):
    f = tmp_path / "c.ply"
    _ply(f, PTS, "binary_little_endian")
    f.write_bytes(f.read_bytes()[:-500])
    with pytest.raises(SceneError, match="truncated"):
        read_points(f)
    g = tmp_path / "c.pcd"
    _pcd(g, PTS, "binary")
    g.write_bytes(g.read_bytes()[:-10])
    with pytest.raises(SceneError, match="truncated"):
        read_points(g)
    _pcd(g, PTS, "binary_compressed")
    g.write_bytes(g.read_bytes()[:-3])
    with pytest.raises(SceneError, match=r"truncated|corrupt"):
        read_points(g)
    _pcd(g, PTS, "ascii")
    text = g.read_text().splitlines()
    text[20] = "0.1 0.2"  # a row with the wrong column count
    g.write_text("\n".join(text) + "\n")
    with pytest.raises(SceneError, match="row 9 has 2 values, expected 4"):
        read_points(g)
    _pcd(g, np.array([[0.0, np.nan, 1.0]]), "ascii")
    with pytest.raises(SceneError, match="NaN"):
        read_points(g)
    (tmp_path / "c.xyz").write_text("1 2 3\n")
    with pytest.raises(SceneError, match="unknown type"):
        read_points(tmp_path / "c.xyz")


def test_caps_name_their_limit(tmp_path):
    f = tmp_path / "c.npy"
    np.save(f, PTS)
    _limits.set_limit("max_cloud_points", 100)
    with pytest.raises(SceneError, match="max_cloud_points") as err:
        read_points(f)
    assert "--limit max_cloud_points" in str(err.value)
    _limits.reset_limits()
    _limits.set_limit("max_cloud_mb", 0.001)
    with pytest.raises(SceneError, match="max_cloud_mb"):
        read_points(f)


def test_not_a_regular_file(tmp_path):
    d = tmp_path / "d.npy"
    d.mkdir()
    with pytest.raises(SceneError, match="directory"):
        read_points(d)


def test_empty_cloud_loads_with_a_warning(tmp_path):
    f = tmp_path / "empty.npy"
    np.save(f, np.zeros((0, 3)))
    with pytest.warns(UserWarning, match="empty"):
        cloud = PointCloud.from_file("empty", f)
    assert len(cloud) == 0


# -- octomaps ----------------------------------------------------------------------------
RES = 0.05


def _octo_points():
    # scattered cells, plus a solid 4x4x4 block aligned to a depth-14 node (pruned)
    scattered = RNG.uniform(-0.6, 0.6, (60, 3))
    block = np.stack(np.meshgrid(*[np.arange(4)] * 3, indexing="ij"), -1).reshape(-1, 3) + 0.5
    return np.concatenate([scattered, 0.8 + block * RES])


def _pruned_leaves(points):
    """Finest occupied cells, with every full aligned 2x2x2 group merged (as OctoMap
    prunes)."""
    keys = np.unique(keys_from_points(points, RES), axis=0)
    depths = np.full(len(keys), 16)
    for d in range(15, 10, -1):
        size = 1 << (16 - d)
        parent = keys // size * size
        merged_keys, merged_depths = [], []
        groups = {}
        for k, dd, p in zip(keys, depths, parent):
            groups.setdefault(tuple(p), []).append((tuple(k), dd))
        for p, items in groups.items():
            if len(items) == 8 and all(dd == d + 1 for _, dd in items):
                merged_keys.append(p)
                merged_depths.append(d)
            else:
                for k, dd in items:
                    merged_keys.append(k)
                    merged_depths.append(dd)
        keys, depths = np.array(merged_keys), np.array(merged_depths)
    return keys, depths


def test_bt_round_trip_and_fcl(tmp_path):
    import fcl

    pts = _octo_points()
    keys, depths = _pruned_leaves(pts)
    assert (depths < 16).any()  # the block was merged into one leaf
    f = tmp_path / "m.bt"
    write_bt(f, keys, RES, depths)
    data = read_octomap(f)
    assert sorted(map(tuple, data.keys)) == sorted(map(tuple, keys))
    cells = data.voxels()
    want = np.unique((keys_from_points(pts, RES) - 32768 + 0.5) * RES, axis=0)
    np.testing.assert_allclose(np.unique(cells, axis=0), want, atol=1e-9)
    # python-fcl reads the same stream: a small sphere at each cell centre collides,
    # one between cells does not
    tree = fcl.CollisionObject(
        fcl.OcTree(RES, np.frombuffer(data.binary, np.int8).tolist()), fcl.Transform()
    )
    probe = fcl.CollisionObject(fcl.Sphere(RES / 10), fcl.Transform())
    for c in cells[::7]:
        probe.setTranslation(c)
        assert fcl.collide(probe, tree, fcl.CollisionRequest(), fcl.CollisionResult())
    probe.setTranslation(np.array([3.0, 3.0, 3.0]))
    assert not fcl.collide(probe, tree, fcl.CollisionRequest(), fcl.CollisionResult())


def test_bt_and_ot_against_pyoctomap(tmp_path):
    po = pytest.importorskip("pyoctomap")
    t = po.OcTree(RES)
    for p in _octo_points():
        t.updateNode(p.tolist(), True)
    t.updateNode([2.0, 2.0, 2.0], False)  # a free leaf: not an obstacle
    t.updateInnerOccupancy()
    t.writeBinary(str(tmp_path / "m.bt"))
    t.write(str(tmp_path / "m.ot"))
    want = []
    for leaf in t.begin_leafs():
        if t.isNodeOccupied(leaf.current_node):
            want.append((*np.round(np.array(leaf.getCoordinate()) / RES * 2).astype(int),
                         round(leaf.getSize() / RES)))  # fmt: skip
    for name in ("m.bt", "m.ot"):
        d = read_octomap(tmp_path / name)
        size = np.left_shift(1, 16 - d.depths)
        centre2 = 2 * (d.keys - 32768) + size[:, None]  # twice the centre, in cells
        got = [(*c, s) for c, s in zip(centre2.tolist(), size.tolist())]
        assert sorted(got) == sorted(want), name
    # our writer's file reads back in OctoMap itself
    d = read_octomap(tmp_path / "m.bt")
    write_bt(tmp_path / "ours.bt", d.keys, RES, d.depths)
    t2 = po.OcTree(RES)
    assert t2.readBinary(str(tmp_path / "ours.bt"))
    assert sum(1 for leaf in t2.begin_leafs() if t2.isNodeOccupied(leaf.current_node)) == len(want)


def test_bad_octomaps(tmp_path):
    keys, depths = _pruned_leaves(_octo_points())
    f = tmp_path / "m.bt"
    write_bt(f, keys, RES, depths)
    raw = f.read_bytes()
    f.write_bytes(raw[:-6])
    with pytest.raises(SceneError, match="truncated"):
        read_octomap(f)
    f.write_bytes(raw + b"\x00\x00")
    with pytest.raises(SceneError, match="after the end of the tree"):
        read_octomap(f)
    f.write_bytes(raw.replace(b"id OcTree", b"id ColorOcTree"))
    with pytest.raises(SceneError, match="ColorOcTree"):
        read_octomap(f)
    f.write_bytes(raw.replace(b"res 0.05", b"res -1"))
    with pytest.raises(SceneError, match="resolution"):
        read_octomap(f)
    f.write_bytes(b"hello\n" + raw)
    with pytest.raises(SceneError, match="not an OctoMap file"):
        read_octomap(f)
    # a node at depth 15 claiming children below the finest level
    deep = bytearray(binary_from_leaves(np.array([[0, 0, 0]])))
    deep[-2:] = b"\xff\xff"
    with pytest.raises(SceneError, match="depth"):
        leaves_from_binary(bytes(deep) + b"\x00" * 32, RES)
    _limits.set_limit("max_cloud_points", 10)
    f.write_bytes(raw)
    with pytest.raises(SceneError, match="max_cloud_points"):
        read_octomap(f)


def test_octomap_obstacle_and_empty_map(tmp_path):
    keys, depths = _pruned_leaves(_octo_points())
    f = tmp_path / "m.bt"
    write_bt(f, keys, RES, depths)
    m = OctoMap.from_file("map", f)
    assert len(m) == len(np.unique(keys_from_points(_octo_points(), RES), axis=0))
    assert m.size == (RES / 2,)
    write_bt(f, np.zeros((0, 3), np.int64), RES)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        empty = OctoMap.from_file("map", f)
    assert len(empty) == 0 and any("no occupied" in str(x.message) for x in w)
