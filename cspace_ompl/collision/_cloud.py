"""Sensor data as obstacles: point clouds (spheres) and octomaps (occupied boxes).

A :class:`PointCloud` is N points in its sensor's frame, each the centre of a
sphere of one ``radius``; an :class:`OctoMap` is the occupied leaves of an
OctoMap OcTree, each an axis-aligned box (in the map's frame) of the leaf size
(pruned blocks are expanded to cells of the resolution). Either is **one
world row** (one name, one pose: the sensor's, or the map's origin), so it is
added, moved, padded and removed like any obstacle (:class:`~._world.World`),
and its elements are never rows of their own.

**The structure** (:class:`CloudGrid`, built once per cloud in its own frame):
a dense grid of cubic cells of edge ``h`` over the elements' bounds (plus one
empty cell around them), the elements sorted by cell with a start index per
cell (a CSR list), and per cell the distance from the cell to the nearest
occupied cell (``h`` times the Euclidean distance transform of the occupancy
dilated by one cell: two closed cells at integer offset ``v`` are
``h · |max(|v| - 1, 0)|`` apart). For a ball of centre ``x`` and radius ``s``
the kernels take, in order:

1. ``max(cell distance at x, distance from x to the elements' box) - r_b - s``,
   a lower bound on the gap in one look-up (``r_b``: the element's bounding
   radius, ``r`` or ``a √3``);
2. the exact gaps of the elements in the cells the ball reaches, so a
   state's cost grows with the points near the robot, not with N.

``benchmarks/bench_pointcloud.py`` measures this grid against a voxel hash and
a k-d tree (``--structures``).

**Exactness.** The compiled checks prove pairs free (every gap above
``FREE_MARGIN``) or hits (an element deeper than ``HIT_MARGIN`` into an inner
sphere of the robot shape); a pair left undecided goes to FCL: the robot
shape's FCL object against the elements near it (``fcl.Sphere`` of the
padded radius, ``fcl.Box`` of the padded leaf), or, for an unpadded octomap,
against ``fcl.OcTree`` built from its binary stream.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .._cloud_files import check_points
from ..errors import InputError, SceneError
from ._codes import E_BOX, E_SPHERE
from ._obstacle import Obstacle
from ._shapes import Shape

__all__ = ["CloudGrid", "CloudShape", "OctoMap", "PointCloud", "self_filter", "voxel_downsample"]

#: Largest number of grid cells of one cloud (the cell edge grows to keep within it).
MAX_CELLS = 1 << 22


class CloudGrid:
    """Elements sorted into a dense grid of cells, with a distance bound per cell.

    Parameters
    ----------
    centres : ndarray (E, 3)
        Element centres in the cloud's frame.
    size : float
        The elements' half extent (sphere radius, box half edge) before padding;
        it sets the default cell edge ``h = max(size, 5 mm)``.
    cell : float, optional
        The cell edge instead (it grows when the grid would exceed
        :data:`MAX_CELLS`).

    Attributes
    ----------
    elements : ndarray (E, 3)
        The centres, sorted by cell.
    order : ndarray (E,) int64
        ``elements[i]`` is ``centres[order[i]]``.
    origin : ndarray (3,)
        Lower corner of cell (0, 0, 0).
    h : float
    dims : ndarray (3,) int64
    starts : ndarray (nx·ny·nz + 1,) int64
        Elements of cell ``(i, j, l)`` (flat ``(i·ny + j)·nz + l``) are
        ``elements[starts[c] : starts[c + 1]]``.
    dist : ndarray (nx·ny·nz,)
        Distance (m) from each cell to the nearest occupied cell (0 next to one).
    cdist : ndarray (nx·ny·nz,)
        A lower bound on the distance from each cell's centre to the nearest
        element centre (exact next to an occupied cell).
    lo, hi : ndarray (3,)
        Bounds of the element centres.
    """

    def __init__(self, centres: np.ndarray, size: float, cell: float | None = None) -> None:
        pts = np.ascontiguousarray(np.asarray(centres, dtype=float).reshape(-1, 3))
        h = float(cell) if cell is not None else max(float(size), 0.005)
        if len(pts):
            lo, hi = pts.min(axis=0), pts.max(axis=0)
        else:
            lo = hi = np.zeros(3)
        while True:
            dims = np.floor((hi - lo) / h).astype(np.int64) + 3  # one empty cell each side
            if float(np.prod(dims.astype(float))) <= MAX_CELLS:
                break
            h *= 1.25
        self.h, self.dims, self.lo, self.hi = h, dims, lo, hi
        self.origin = lo - h
        nx, ny, nz = (int(d) for d in dims)
        ijk = np.floor((pts - self.origin) / h).astype(np.int64)
        np.clip(ijk, 0, dims - 1, out=ijk)
        flat = (ijk[:, 0] * ny + ijk[:, 1]) * nz + ijk[:, 2]
        order = np.argsort(flat, kind="stable")
        self.order = order  # sorted element i is centres[order[i]]
        self.elements = np.ascontiguousarray(pts[order])
        counts = np.bincount(flat, minlength=nx * ny * nz)
        self.starts = np.zeros(nx * ny * nz + 1, dtype=np.int64)
        np.cumsum(counts, out=self.starts[1:])
        self.dist, self.cdist = self._distance_field(counts.reshape(nx, ny, nz) > 0)

    def _distance_field(self, occ: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(dist, cdist)`` per cell: the distance from the cell to the nearest
        occupied cell, and a lower bound on the distance from the cell's centre to
        the nearest element centre -- exact (a k-d tree query) on the cells next
        to an occupied one, ``dist`` elsewhere."""
        if not occ.any():
            far = np.full(occ.size, 1e9)
            return far, far.copy()
        from scipy import ndimage
        from scipy.spatial import cKDTree

        grown = ndimage.binary_dilation(occ, structure=np.ones((3, 3, 3), bool))
        dist = np.ascontiguousarray(ndimage.distance_transform_edt(~grown).ravel() * self.h)
        cdist = dist.copy()
        band = np.flatnonzero(grown.ravel())
        ny, nz = int(self.dims[1]), int(self.dims[2])
        ijk = np.column_stack([band // (ny * nz), (band // nz) % ny, band % nz])
        centres = self.origin + (ijk + 0.5) * self.h
        d, _ = cKDTree(self.elements).query(centres)
        cdist[band] = d * (1 - 1e-12) - 1e-12  # rounding can only lower a bound
        return dist, cdist

    @property
    def n_cells(self) -> int:
        return int(np.prod(self.dims))

    def near(self, x: np.ndarray, reach: float) -> np.ndarray:
        """Indices (into :attr:`elements`) of the centres within ``reach`` of ``x`` (3,)."""
        if not len(self.elements):
            return np.zeros(0, dtype=np.int64)
        x = np.asarray(x, dtype=float)
        a = np.floor((x - reach - self.origin) / self.h)
        b = np.floor((x + reach - self.origin) / self.h)
        a = np.maximum(a, 0).astype(np.int64)
        b = np.minimum(b, self.dims - 1).astype(np.int64)
        if np.any(b < a):
            return np.zeros(0, dtype=np.int64)
        ny, nz = int(self.dims[1]), int(self.dims[2])
        ii, jj, ll = np.meshgrid(*(np.arange(a[k], b[k] + 1) for k in range(3)), indexing="ij")
        cells = ((ii * ny + jj) * nz + ll).ravel()
        s, e = self.starts[cells], self.starts[cells + 1]
        n = e - s
        total = int(n.sum())
        if not total:
            return np.zeros(0, dtype=np.int64)
        keep = n > 0
        s, n = s[keep], n[keep]
        idx = np.repeat(s - np.cumsum(n) + n, n) + np.arange(total)
        d = np.linalg.norm(self.elements[idx] - x, axis=1)
        return idx[d <= reach]


def voxel_downsample(points: np.ndarray, voxel: float) -> np.ndarray:
    """One point per occupied cube of edge ``voxel``: the centroid of its points
    (PCL's ``VoxelGrid``). Returns (K, 3), K <= N."""
    voxel = _positive(voxel, "voxel", "voxel_downsample()")
    pts = check_points(points, what="voxel_downsample(): points")
    if not len(pts):
        return pts.copy()
    key = np.floor(pts / voxel).astype(np.int64)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    out = np.zeros((len(counts), 3))
    np.add.at(out, inverse, pts)
    return out / counts[:, None]


def _positive(value, what: str, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
        raise InputError(f"{what} {value!r} of '{name}' is not a number", hint="give metres, > 0")
    v = float(value)
    if not (np.isfinite(v) and v > 0):
        raise InputError(f"{what} {v} of '{name}' must be finite and > 0", hint="give metres")
    return v


class _Elements(Obstacle):
    """What point clouds and octomaps share: element centres, a grid, a shape."""

    _element = E_SPHERE

    def _init(self, name, kind, size, pose, centres, source) -> None:
        self.name = str(name)
        self.kind = kind
        self.size = (float(size),)
        self.pose = np.eye(4) if pose is None else np.array(pose, dtype=float)
        if self.pose.shape != (4, 4) or not np.all(np.isfinite(self.pose)):
            raise SceneError("pose must be a finite 4×4 matrix", element=f"obstacle '{name}'")
        self.filename = source
        self.vertices = None
        self.faces = None
        self._centres = centres
        self._grid: CloudGrid | None = None

    @property
    def centres(self) -> np.ndarray:
        """Element centres (N, 3) in the cloud's own frame (read-only)."""
        out = self._centres.view()
        out.setflags(write=False)
        return out

    def __len__(self) -> int:
        return len(self._centres)

    def world_points(self) -> np.ndarray:
        """Element centres (N, 3) in the world frame."""
        return self._centres @ self.pose[:3, :3].T + self.pose[:3, 3]

    @property
    def grid(self) -> CloudGrid:
        """The spatial structure (built on first use, then kept)."""
        if self._grid is None:
            self._grid = CloudGrid(self._centres, self.size[0])
        return self._grid

    def _half(self, padding: float) -> float:
        """The padded element size: sphere radius, or box half edge."""
        return self.size[0] + float(padding)

    def shape(self, padding: float = 0.0) -> CloudShape:
        half = self._half(padding)
        reach = half if self._element == E_SPHERE else half * np.sqrt(3.0)
        g = self.grid
        if len(self._centres):
            lo, hi = g.lo - half, g.hi + half
        else:
            lo = hi = np.zeros(3)
        corners = np.array([[(lo, hi)[i >> a & 1][a] for a in range(3)] for i in range(8)])
        center = 0.5 * (lo + hi)
        return CloudShape(
            self.kind,
            None,
            self.pose,
            center,
            float(np.linalg.norm(hi - lo) / 2),
            corners,
            None,
            (half,),
            cloud=self,
            half=half,
            reach=reach,
            padding=float(padding),
        )

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, {len(self)} elements, size {self.size[0]:g})"

    def __eq__(self, other) -> bool:
        return self is other

    __hash__ = object.__hash__


class PointCloud(_Elements):
    """A point cloud obstacle: every point the centre of a sphere of ``radius``.

    Parameters
    ----------
    name : str
    points : array (N, 3)
        In the sensor's frame (``pose`` places them in the world). May be empty
        (a :class:`UserWarning` says so: a sensor that saw nothing).
    radius : float
        Sphere radius (m), > 0 (default 1 cm).
    pose : (4, 4) array, optional
        The sensor's pose in the world (default identity).
    voxel : float, optional
        Down-sample first: one point (the centroid) per cube of this edge.

    Attributes
    ----------
    points : ndarray (N, 3)
        The (down-sampled) points in the sensor frame.
    dropped : int
        Points removed by :func:`self_filter` on the way to this cloud (0 if none).

    Raises
    ------
    SceneError
        Not (N, 3) finite numbers, coordinates beyond ``max_coordinate``, more
        than ``max_cloud_points`` points.
    InputError
        A radius or voxel that is not a positive number.
    """

    _element = E_SPHERE

    def __init__(self, name, points, radius=0.01, pose=None, *, voxel=None, source=None) -> None:
        where = f"obstacle '{name}'"
        r = _positive(radius, "radius", name)
        pts = check_points(points, element=where, file=source)
        if voxel is not None:
            pts = voxel_downsample(pts, _positive(voxel, "voxel", name))
        if not len(pts):
            warnings.warn(
                f"point cloud '{name}' is empty: it collides with nothing",
                UserWarning,
                stacklevel=2,
            )
        self._init(name, "pointcloud", r, pose, np.ascontiguousarray(pts), source)
        self.dropped = 0

    @property
    def points(self) -> np.ndarray:
        return self.centres

    @property
    def radius(self) -> float:
        return self.size[0]

    @classmethod
    def from_file(cls, name, path, radius=0.01, pose=None, *, voxel=None, file=None):
        """A cloud read from a ``.npy``, ``.ply`` or ``.pcd`` file (see
        :mod:`cspace_ompl._cloud_files`); ``file`` names the scene file for errors."""
        from .._cloud_files import read_points

        pts = read_points(path, file=file, element=f"obstacle '{name}'")
        return cls(name, pts, radius, pose, voxel=voxel, source=str(path))


class OctoMap(_Elements):
    """An octomap obstacle: the occupied cells of an OctoMap OcTree, as boxes.

    Parameters
    ----------
    name : str
    data : OctomapData
        The decoded tree (:func:`cspace_ompl._octomap_format.read_octomap`,
        ``leaves_from_binary``).
    pose : (4, 4) array, optional
        The map's origin in the world.

    The boxes are the cells of edge ``resolution`` (pruned blocks expanded),
    axis-aligned in the map's frame. Padding grows every edge by twice the
    padding, as for a box obstacle.
    """

    _element = E_BOX

    def __init__(self, name, data, pose=None, *, source=None) -> None:
        from .._octomap_format import OctomapData

        if not isinstance(data, OctomapData):
            raise InputError(
                f"OctoMap '{name}': data must be an OctomapData, not {type(data).__name__}",
                hint="read the map with OctoMap.from_file(name, 'map.bt') (or read_octomap)",
            )
        self.data = data
        cells = data.voxels()
        if not len(cells):
            warnings.warn(
                f"octomap '{name}' has no occupied cells: it collides with nothing",
                UserWarning,
                stacklevel=2,
            )
        self._init(name, "octomap", data.resolution / 2, pose, np.ascontiguousarray(cells), source)
        self.dropped = 0

    @property
    def resolution(self) -> float:
        return self.data.resolution

    @classmethod
    def from_file(cls, name, path, pose=None, *, threshold: float = 0.5, file=None):
        """An octomap read from a ``.bt`` or ``.ot`` file."""
        from .._octomap_format import read_octomap

        data = read_octomap(path, file=file, element=f"obstacle '{name}'", threshold=threshold)
        return cls(name, data, pose, source=str(path))

    def fcl_octree(self):
        """``fcl.OcTree`` of the map (the exact reference; unpadded), or None if empty."""
        import fcl

        if not self.data.binary:
            return None
        return fcl.OcTree(self.resolution, np.frombuffer(self.data.binary, np.int8).tolist())


@dataclass
class CloudShape(Shape):
    """The world shape of a cloud row: its bounds (``vertices`` are the corners of
    the padded elements' box, in the cloud's frame), its grid, and FCL tests.

    ``half`` is the padded element size (sphere radius, box half edge), ``reach``
    the radius of a ball around an element centre that holds the element."""

    cloud: object = None
    half: float = 0.0
    reach: float = 0.0
    padding: float = 0.0
    _fcl_elem: object = field(default=None, repr=False, compare=False)

    @property
    def element(self) -> int:
        return self.cloud._element

    @property
    def grid(self) -> CloudGrid:
        return self.cloud.grid

    def exact_geometry(self):
        """An FCL geometry for the whole row (an unpadded octomap's OcTree), or None."""
        if self.cloud.kind == "octomap" and self.padding == 0.0:
            if self.geometry is None:
                self.geometry = self.cloud.fcl_octree()
            return self.geometry
        return None

    def _element_object(self):
        if self._fcl_elem is None:
            import fcl

            geom = (
                fcl.Sphere(self.half)
                if self.element == E_SPHERE
                else fcl.Box(2 * self.half, 2 * self.half, 2 * self.half)
            )
            self._fcl_elem = fcl.CollisionObject(
                geom, fcl.Transform(np.ascontiguousarray(self.local[:3, :3]), np.zeros(3))
            )
        return self._fcl_elem

    def candidates(self, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
        """Elements (indices into the grid's sorted elements) whose bounding ball
        meets one of the world balls ``centres`` (k, 3), ``radii`` (k,)."""
        g = self.grid
        R, t = self.local[:3, :3], self.local[:3, 3]
        local = (np.asarray(centres, dtype=float).reshape(-1, 3) - t) @ R
        radii = np.asarray(radii, dtype=float).reshape(-1)
        if not len(local):
            return np.zeros(0, dtype=np.int64)
        lo, hi = local.min(axis=0) - radii.max(), local.max(axis=0) + radii.max()
        mid, span = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo) / 2)
        idx = g.near(mid, span + self.reach)
        if not len(idx):
            return idx
        pts = g.elements[idx]
        d = np.linalg.norm(pts[:, None, :] - local[None], axis=2) - radii[None] - self.reach
        return idx[(d <= 0).any(axis=1)]

    def collides(self, obj, centres, radii, request) -> bool:
        """Whether the FCL object ``obj`` (placed), covered by the world balls
        ``centres``/``radii``, touches the padded elements (FCL's verdict)."""
        import fcl

        exact = self.exact_geometry()
        if exact is not None:
            from ._shapes import fcl_transform

            whole = fcl.CollisionObject(exact, fcl_transform(self.local))
            return bool(fcl.collide(obj, whole, request, fcl.CollisionResult()))
        idx = self.candidates(centres, radii)
        if not len(idx):
            return False
        elem = self._element_object()
        world = self.grid.elements[idx] @ self.local[:3, :3].T + self.local[:3, 3]
        for p in world:
            elem.setTranslation(p)
            if fcl.collide(obj, elem, request, fcl.CollisionResult()):
                return True
        return False

    def collides_elements(self, obj, idx, request) -> bool:
        """FCL's verdict on ``obj`` against the elements ``idx`` (indices into the
        grid's sorted elements) alone."""
        import fcl

        if not len(idx):
            return False
        elem = self._element_object()
        for p in self.grid.elements[idx] @ self.local[:3, :3].T + self.local[:3, 3]:
            elem.setTranslation(p)
            if fcl.collide(obj, elem, request, fcl.CollisionResult()):
                return True
        return False

    def depth(self, obj, request, centres, radii) -> float:
        """Minus the largest penetration depth FCL's contacts report between ``obj``
        and the elements it touches (0 when it touches none, or reports none)."""
        import fcl

        idx = self.candidates(centres, radii)
        elem = self._element_object()
        best = 0.0
        for p in self.grid.elements[idx] @ self.local[:3, :3].T + self.local[:3, 3]:
            elem.setTranslation(p)
            res = fcl.CollisionResult()
            if fcl.collide(obj, elem, request, res):
                best = min(best, -max((c.penetration_depth for c in res.contacts), default=0.0))
        return float(best)

    def distance(self, obj, centre, radius, request) -> float:
        """FCL's distance from ``obj`` (within the world ball ``centre``/``radius``)
        to the nearest element (``inf`` for an empty cloud; <= 0 in contact)."""
        import fcl

        g = self.grid
        if not len(g.elements):
            return float("inf")
        R, t = self.local[:3, :3], self.local[:3, 3]
        x = (np.asarray(centre, dtype=float) - t) @ R
        out = np.abs(x - np.clip(x, g.lo, g.hi))
        extra = max(float(np.linalg.norm(out)), g.h)
        elem = self._element_object()
        while True:
            idx = g.near(x, radius + self.reach + extra)
            if len(idx):
                best = float("inf")
                for p in g.elements[idx] @ R.T + t:
                    elem.setTranslation(p)
                    d = float(fcl.distance(obj, elem, request, fcl.DistanceResult()))
                    best = min(best, d)
                if best <= extra:  # nothing farther can be nearer
                    return best
            extra *= 2.0


def self_filter(cloud: PointCloud, checker, q, margin: float = 0.02):
    """The cloud without the points within ``margin`` of the robot's links at ``q``.

    As MoveIt's depth self-filter: a point is dropped when a ball of radius
    ``margin`` around it touches any of the robot's collision shapes at
    configuration ``q`` (FCL's verdict, attached objects included). Returns
    ``(cloud, dropped)``: a new :class:`PointCloud` (same name, radius and pose;
    its ``dropped`` attribute says how many went) and the count.
    """
    import fcl

    from ._shapes import fcl_transform

    if not isinstance(cloud, PointCloud):
        raise InputError(
            f"self_filter takes a PointCloud, got {type(cloud).__name__}",
            hint="PointCloud(name, points, radius, pose)",
        )
    m = _positive(margin, "margin", cloud.name)
    q = checker._as_batch(q)[:1]
    pts = cloud.world_points()
    keep = np.ones(len(pts), dtype=bool)
    if len(pts) and checker.shapes:
        poses = checker.shape_poses(q)[0]
        probe = fcl.CollisionObject(fcl.Sphere(m), fcl.Transform())
        req = fcl.CollisionRequest()
        grid = CloudGrid(pts, m)
        for g, shape in enumerate(checker.shapes):
            obj = checker.objects[g]
            obj.setTransform(fcl_transform(poses[g]))
            c = poses[g][:3, :3] @ shape.center + poses[g][:3, 3]
            for i in grid.near(c, shape.radius + m).tolist():
                k = int(grid.order[i])
                if keep[k]:
                    probe.setTranslation(grid.elements[i])
                    keep[k] = not fcl.collide(obj, probe, req, fcl.CollisionResult())
    out = PointCloud(
        cloud.name, cloud.points[keep], cloud.radius, cloud.pose, source=cloud.filename
    )
    dropped = int((~keep).sum())
    out.dropped = dropped
    return out, dropped
