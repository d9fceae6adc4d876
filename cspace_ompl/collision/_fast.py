"""Packing a robot checker into flat arrays for the compiled kernels.

:class:`FastPath` holds everything :func:`._kernels.classify` needs -- the
kinematic tree, the shapes with their sphere covers, the obstacles with their
exact parameters and bounds, the ACM and the self-collision pairs -- and calls
it. Building it costs milliseconds, except for the first one of a process
without the ahead-of-time kernels: that one compiles the JIT kernels (or loads
them from numba's disk cache, about a second), so that no query's time limit
pays for it (see :mod:`._provider`).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..robot import JointType
from . import _codes as C
from ._shapes import Shape
from ._spheres import inner_spheres, outer_spheres, surface_probes
from ._surface_cover import PC_WIDTH, SS_WIDTH, surface_cover

__all__ = ["FastPath", "fast_path_available"]

_JTYPE = {
    JointType.FIXED: 0,
    JointType.REVOLUTE: 1,
    JointType.CONTINUOUS: 1,
    JointType.PRISMATIC: 2,
    JointType.PLANAR: 3,
    JointType.FLOATING: 4,
}
_OKIND = {"sphere": 0, "box": 1, "cylinder": 2, "capsule": 3}
_EXACT_ROBOT = ("sphere", "box", "cylinder", "capsule")
_PART_KIND = {
    "sphere": C.P_SPHERE,
    "box": C.P_BOX,
    "cylinder": C.P_CYLINDER,
    "capsule": C.P_CAPSULE,
    "cone": C.P_CYLINDER,
}
_FAR = 1e9  # where free obstacle rows sit (never reached: they are skipped)


def fast_path_available() -> bool:
    """Whether compiled kernels exist: an ahead-of-time build, or numba to JIT them."""
    import importlib.util

    from ._provider import kernels

    if importlib.util.find_spec("numba") is not None:
        return True
    try:  # pragma: no cover - numba is a dependency
        kernels()
    except ImportError:
        return False
    return True  # pragma: no cover


#: The packed slots a FastPath reads or writes after packing, as attributes (views).
_VIEWS = (
    ("base", C.S_BASE), ("jf", C.S_JF), ("gf", C.S_GF), ("so", C.S_SO), ("si", C.S_SI),
    ("of", C.S_OF), ("pverts", C.S_PVERTS), ("ppar", C.S_PPAR), ("pc_", C.S_PC),
    ("opose", C.S_OPOSE), ("opar", C.S_OPAR), ("rg", C.S_RG), ("rp", C.S_RP),
    ("lo", C.S_LO), ("hi", C.S_HI), ("gidx", C.S_GIDX), ("ji", C.S_JI),
    ("gi", C.S_GI), ("starts", C.S_STARTS), ("pairs", C.S_PAIRS),
    ("pstart", C.S_PSTART), ("pk", C.S_PK), ("pv", C.S_PV), ("opk", C.S_OPK),
    ("pair_with", C.S_PAIRWITH), ("skip", C.S_SKIP), ("angle_mask", C.S_ANGLE),
    ("wact", C.S_WACT), ("pact", C.S_PACT), ("counts", C.S_COUNTS),
    ("pt", C.S_PT), ("ptf", C.S_PTF), ("pti", C.S_PTI), ("clf", C.S_CLF),
    ("clhit", C.S_CLHIT), ("clhitn", C.S_CLHITN),
    ("radii", C.S_RADII), ("wc0", C.S_WC0), ("pc0", C.S_PC0), ("qts0", C.S_QTS0),
    ("_gd", C.S_GD),
)  # fmt: skip
_VIEWED = frozenset(slot for _, slot in _VIEWS)
_VIEW_NAME = {slot: name for name, slot in _VIEWS}
#: Slots that an attach or detach never changes: the kinematics, the world's rows,
#: the clouds' grids, the self-pair tables (of the robot's own pairs) and scratch
#: whose size depends on none of the robot's shapes, pairs or parts. The others
#: ("robot-side") are laid out with room to spare and refilled in place.
_ROBOT_STABLE = frozenset({
    C.S_BASE, C.S_JF, C.S_OF, C.S_OPOSE, C.S_OPAR, C.S_LO, C.S_HI, C.S_CLF, C.S_CLE,
    C.S_CLD, C.S_PT, C.S_CLPOSE, C.S_CLPAR, C.S_FULL, C.S_LINKS, C.S_TM, C.S_Q, C.S_GW,
    C.S_GIDX, C.S_JI, C.S_OPK, C.S_PAIRWITH, C.S_NLINKS, C.S_CLI, C.S_CLS, C.S_COUNTS,
    C.S_CLHIT, C.S_CLHITN, C.S_ANGLE,
})  # fmt: skip


class _Fill:
    """A scratch slot of :meth:`FastPath._pack`: its shape and its first value (0 or
    1), without an array of its own to copy."""

    __slots__ = ("shape", "size", "value")

    def __init__(self, shape, value) -> None:
        self.shape = shape if isinstance(shape, tuple) else (int(shape),)
        self.size = math.prod(self.shape)
        self.value = value


def _obstacle_params(shape) -> tuple[np.ndarray, np.ndarray]:
    """(inverse pose (4, 4), params (4,): p0, p1, p2, kind code)."""
    inv = np.linalg.inv(shape.local)
    par = np.zeros(4)
    kind = _OKIND.get(shape.kind, 10)
    par[3] = kind
    if shape.kind == "sphere":
        par[0] = shape.size[0]
    elif shape.kind == "box":
        par[:3] = np.asarray(shape.size) / 2
    elif shape.kind in ("cylinder", "capsule"):
        par[0], par[1] = shape.size[0], shape.size[1] / 2
    return inv, par


class FastPath:
    """The compiled classification of states for one :class:`RobotChecker`.

    Output buffers are owned here and reused between calls (so a FastPath is
    not thread-safe, like its checker).
    """

    def __init__(self, checker) -> None:
        from ._provider import kernels

        K = kernels()
        self.provider = K.name
        kin = checker.kin
        group = checker.group
        self.base = np.ascontiguousarray(group.base, dtype=float)
        self.gidx = np.ascontiguousarray(group.index, dtype=np.int64)
        self.ji, self.jf, self._frame_of, self._rel = _compact_kinematics(
            kin._steps, self.base, self.gidx
        )
        self.n_links = int(self.ji[:, 1].max()) + 1 if len(self.ji) else 1
        from ._modelcache import cached_shape_model

        self._models = list(cached_shape_model(checker.shapes, _shape_model))
        self._robot_rows(checker)
        M = len(checker.world)
        self.M = M
        self.Mcap = M + max(8, M // 4)  # free rows, so that adding obstacles is O(1)
        self._world_rows(checker)
        self.pairs = np.ascontiguousarray(checker._pair_shapes.reshape(-1, 2), dtype=np.int64)
        self._convex_parts(checker.shapes, [m[2] for m in self._models])
        self.P = len(self.pairs)
        self.angle_mask = np.ascontiguousarray(checker.spec.wrapped_mask, dtype=np.bool_)
        self.interpolate_edge = K.interpolate_edge
        self.edge_bound = K.edge_bound
        self._classify = K.classify
        self._check_edge = K.check_edge
        self._check_state = K.check_state
        self._clearance_bound = K.clearance_bound
        # the edge kernel's motion bounds and bounds
        self.rg = np.ascontiguousarray(checker._rg)
        self.rp = np.ascontiguousarray(checker._rp, dtype=float).reshape(
            len(self.pairs), checker.spec.n_coords
        )
        self.pair_with = np.ascontiguousarray(checker._se2_yaw, dtype=np.int64)
        self.lo = np.ascontiguousarray(checker._lo, dtype=float)
        self.hi = np.ascontiguousarray(checker._hi, dtype=float)
        self.proven = np.zeros(256, dtype=np.bool_)
        from ._pairtable import fill_tables, pair_costs, table_layout

        self.pti, self.ptf, n_pt, q0 = table_layout(
            checker, self.rp, self.lo, self.hi, self.angle_mask,
            pair_costs(self.pairs, self.pstart, self.pv),
        )  # fmt: skip
        self.pt = np.zeros(max(n_pt, 1))
        self._pack(checker)
        #: where the self-pair gap tables came from: "cached", "built" or "none"
        self.table_source = fill_tables(self, K.pair_tables, q0)
        self._table_off = self.pti[:, C.PTI_OFF].copy()
        # the robot as built: attached objects are shapes and pairs after these
        self.G0, self.P0 = self.G, self.P
        self._pti0, self._ptf0 = self.pti.copy(), self.ptf.copy()
        self._rows0 = (self.gi.copy(), self.gf.copy(), self.so.copy(), self.si.copy())
        nv = int(self.pv[:, 1].max()) if len(self.pv) else 0
        self._parts0 = (
            self.pstart.copy(), self.pk.copy(), self.pv.copy(), self.ppar.copy(),
            self.pc_.copy(), self.pverts[:nv].copy(), self.pverts.copy(),
        )  # fmt: skip
        self._reserve(64)

    # -- rows of the packed model ---------------------------------------------------------
    def _robot_rows(self, checker) -> None:
        """Per robot shape: frame, flags, local pose and bounding sphere (``gi``, ``gf``)
        and the sphere covers (``so``, ``si``, ``starts``), from ``self._models``. The
        robot's own rows are made once; attached objects' rows are appended."""
        shapes = checker.shapes
        G = len(shapes)
        base = getattr(self, "_rows0", None)
        g0 = 0 if base is None else len(base[0])
        gi = np.zeros((G - g0, 4), dtype=np.int64)
        gf = np.zeros((G - g0, C.GF_WIDTH))
        so, si = [], []
        for g in range(g0, G):
            shape, link = shapes[g], checker.shape_link[g]
            # inner spheres prove hits against obstacles for primitives and
            # meshes (a mesh's surface points), against other shapes for
            # primitives only
            exact = shape.kind in _EXACT_ROBOT
            r = g - g0
            gi[r] = (self._frame_of[link], 1, int(exact), 0)
            gf[r, C.GF_LOCAL : C.GF_LOCAL + 16] = (self._rel[link] @ shape.local).ravel()
            gf[r, C.GF_BC : C.GF_BC + 3] = shape.center
            gf[r, C.GF_BR] = shape.radius * (1 + 1e-12) + 1e-12
            so.append(self._models[g][0])
            si.append(self._models[g][1])
        if base is not None:
            gi = np.concatenate([base[0], gi])
            gf = np.concatenate([base[1], gf])
            so, si = [base[2], *so], [base[3], *si]
        self.G = G
        self.gi, self.gf = gi, gf
        self.so = np.ascontiguousarray(np.concatenate(so) if so else np.zeros((0, 4)))
        self.si = np.ascontiguousarray(np.concatenate(si) if si else np.zeros((0, 4)))
        self.starts = np.zeros((4, G + 1), dtype=np.int64)
        self.starts[0, 1:] = np.cumsum([len(m[0]) for m in self._models[:G]])
        self.starts[1, 1:] = np.cumsum([len(m[1]) for m in self._models[:G]])

    def _world_rows(self, checker) -> None:
        """The obstacle rows (``of``, ``opk``, ``opose``, ``opar``) and the ACM mask
        ``skip`` (G, Mcap) for every obstacle; rows past the world's end are free
        (skipped by every kernel loop)."""
        cap, G = self.Mcap, self.G
        self.of = np.zeros((cap, C.OF_WIDTH))
        self.opk = np.zeros(cap, dtype=np.int64)
        self.opose = np.zeros((cap, 16))
        self.opar = np.zeros((cap, 3))
        self.skip = np.ones((G, cap), dtype=np.bool_)
        world = checker.world
        M = len(world)
        self.skip[:, :M] = checker._world_skip.reshape(G, M)
        lo, hi = world.aabb_lo, world.aabb_hi
        self._cloud_slots(world)
        for k in range(cap):
            if k < M:
                self._write_obstacle(k, world.shapes[k], lo[k], hi[k])
            else:
                self._free_obstacle(k)

    def _write_obstacle(self, k: int, shape, lo, hi) -> None:
        """Obstacle row k: its exact parameters, bounds and convex part."""
        inv, par = _obstacle_params(shape)
        row = self.of[k]
        row[:] = 0.0
        row[C.OF_INV : C.OF_INV + 16] = inv.ravel()
        row[C.OF_PAR : C.OF_PAR + 3] = par[:3]
        row[C.OF_KIND] = par[3]
        row[C.OF_LO : C.OF_LO + 3] = lo
        row[C.OF_HI : C.OF_HI + 3] = hi
        if k in self._cloud_of:  # a point cloud or octomap: its grid's pose and sizes
            c = self._cloud_of[k]
            row[C.OF_KIND] = C.O_CLOUD
            row[C.OF_PAR] = c
            f = self.clf[c]
            f[C.CLF_HALF], f[C.CLF_RB] = shape.half, shape.reach
            f[C.CLF_ROT : C.CLF_ROT + 9] = shape.local[:3, :3].ravel()
            f[C.CLF_T : C.CLF_T + 3] = shape.local[:3, 3]
        if shape.kind in ("sphere", "box", "cylinder", "capsule"):
            self.opk[k] = _PART_KIND[shape.kind]
            self.opose[k] = shape.local.ravel()
            size = shape.size
            self.opar[k] = (
                np.asarray(size) / 2
                if shape.kind == "box"
                else (size[0], 0.0, 0.0)
                if shape.kind == "sphere"
                else (size[0], size[1] / 2, 0.0)
            )
        else:  # its axis-aligned bounding box
            pose = np.eye(4)
            pose[:3, 3] = 0.5 * (np.asarray(lo) + np.asarray(hi))
            self.opk[k] = C.P_BOX
            self.opose[k] = pose.ravel()
            self.opar[k] = 0.5 * (np.asarray(hi) - np.asarray(lo))

    def _cloud_slots(self, world) -> None:
        """The grids of the world's point clouds and octomaps (the ``S_CL*`` slots):
        per cloud its grid numbers (``clf``, ``cli``), all element centres (``cle``),
        cell starts (``cls``) and cell distances (``cld``), back to back. Poses and
        padded sizes are written per row by :meth:`_write_obstacle`."""
        rows = [k for k in range(len(world)) if world.cloud_shape(k) is not None]
        n = len(rows)
        self.clf = np.zeros((n, C.CLF_WIDTH))
        self.cli = np.zeros((n, C.CLI_WIDTH), dtype=np.int64)
        cle, cls, cld = [np.zeros((0, 3))], [np.zeros(0, np.int64)], [np.zeros(0)]
        e_off = c_off = d_off = 0
        self._cloud_of, self._cloud_grid, self._cloud_eoff = {}, {}, []
        self.hits_ok = False
        for c, k in enumerate(rows):
            shape = world.cloud_shape(k)
            g = shape.grid
            self.clf[c, C.CLF_O : C.CLF_O + 3] = g.origin
            self.clf[c, C.CLF_H], self.clf[c, C.CLF_INV] = g.h, 1.0 / g.h
            self.clf[c, C.CLF_LO : C.CLF_LO + 3] = g.lo
            self.clf[c, C.CLF_HI : C.CLF_HI + 3] = g.hi
            self.cli[c, C.CLI_NX : C.CLI_NX + 3] = g.dims
            self.cli[c, C.CLI_COFF], self.cli[c, C.CLI_DOFF] = c_off, d_off
            self.cli[c, C.CLI_KIND] = shape.element
            cle.append(g.elements)
            cls.append(g.starts + e_off)
            cld.append(np.column_stack([g.dist, g.cdist]).ravel())  # per cell, both
            e_off += len(g.elements)
            c_off += len(g.starts)
            d_off += 2 * g.n_cells
            self._cloud_of[k] = c
            self._cloud_grid[k] = id(g)
            self._cloud_eoff.append(e_off - len(g.elements))
        self.cle = np.ascontiguousarray(np.concatenate(cle))
        self.cls = np.ascontiguousarray(np.concatenate(cls))
        self.cld = np.ascontiguousarray(np.concatenate(cld))

    def _clouds_changed(self, world, rows) -> bool:
        """Whether an edit of ``rows`` changed which grid sits in which row."""
        M = len(world)
        for k in rows:
            shape = world.cloud_shape(k) if k < M else None
            if (None if shape is None else id(shape.grid)) != self._cloud_grid.get(k):
                return True
        return False

    def _surface_slots(self, checker):
        """``(rows, mids, mid ranges, row ranges, pieces, piece ranges)`` of the shapes'
        surface covers (see :mod:`._surface_cover`), global: parts counted per shape,
        middle-sphere ranges per row of ``so``, row ranges per middle sphere, piece
        ranges per row. Built only once the world has a cloud (and kept per shape);
        empty otherwise."""
        if not self._cloud_of:
            return (
                np.zeros((0, SS_WIDTH)), np.zeros((0, 4)),
                np.zeros(len(self.so) + 1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                np.zeros((0, PC_WIDTH)), np.zeros(1, dtype=np.int64),
            )  # fmt: skip
        cache = self.__dict__.setdefault("_ss_cache", {})
        rows, mids, tris = [], [], []
        mranges, rranges, pranges = ([np.zeros(1, dtype=np.int64)] for _ in range(3))
        n = w = t = 0
        for g, shape in enumerate(checker.shapes[: self.G]):
            key = (g, id(shape))
            if key not in cache:
                cache[key] = surface_cover(shape, self._models[g][0], self._models[g][2])
            r, mid, mr, rr, tri, pr = cache[key]
            rows.append(r)
            mids.append(mid)
            tris.append(tri)
            mranges.append(mr[1:] + w)
            rranges.append(rr[1:] + n)
            pranges.append(pr[1:] + t)
            n += len(r)
            w += len(mid)
            t += len(tri)
        return tuple(np.concatenate(a) for a in (rows, mids, mranges, rranges, tris, pranges))

    def _free_obstacle(self, k: int) -> None:
        """A free row: a point box far away, skipped for every shape."""
        self.of[k] = 0.0
        self.of[k, C.OF_KIND] = C.O_AABB
        self.of[k, C.OF_LO : C.OF_LO + 3] = _FAR
        self.of[k, C.OF_HI : C.OF_HI + 3] = _FAR
        self.opk[k] = C.P_BOX
        self.opose[k] = np.eye(4).ravel()
        self.opose[k, [3, 7, 11]] = _FAR
        self.opar[k] = 0.0
        self.skip[:, k] = True

    # -- edits: the world's, and attached objects -----------------------------------------
    def refresh_obstacles(self, checker, rows) -> None:
        """Bring the obstacle rows in line with the checker's world after edits.

        ``rows`` are the world rows edited (``World.changes_since``), or None for
        all. Only those rows are rewritten -- exact parameters, bounds, convex
        part, ACM column, GJK warm starts -- unless the world outgrew the free
        rows, when the obstacle rows are rebuilt with room to spare (amortised
        O(1) per added obstacle).
        """
        world = checker.world
        M = len(world)
        if M > self.Mcap:
            self.Mcap = M + max(16, M // 2)
            self.M = M
            self._world_rows(checker)
            self._pack(checker)
            self._reserve(self.cap)
            return
        if rows is None:
            rows = range(self.Mcap)
        lo, hi = world._lo, world._hi  # rows < M are live
        if self._clouds_changed(world, rows):  # a cloud added, removed or moved to a row
            self._cloud_slots(world)
            self._pack(checker)
            rows = sorted(set(rows) | set(self._cloud_of))
        gd = self._gd
        R = len(self.pk)
        skip = checker._world_skip
        for k in rows:
            if k >= self.Mcap:
                continue
            if k < M:
                self._write_obstacle(k, world.shapes[k], lo[k], hi[k])
                self.skip[:, k] = skip[:, k]
            else:
                self._free_obstacle(k)
            gd[k : R * self.Mcap : self.Mcap] = 0.0  # no warm start from the old obstacle
        self.M = M

    def robot_changed(self, checker, models) -> None:
        """Re-pack after attaching or detaching objects: ``checker.shapes`` are the
        robot's own ``G0`` shapes, then the attached ones, whose ``(outer, inner,
        parts)`` are ``models``; ``checker._pair_shapes`` the ``P0`` self pairs, then
        the attached objects' pairs. The robot's own rows and pair tables are kept."""
        self._models = self._models[: self.G0] + list(models)
        self._robot_rows(checker)
        M = len(checker.world)
        skip = np.ones((self.G, self.Mcap), dtype=np.bool_)
        skip[:, :M] = checker._world_skip
        self.skip = skip
        self.pairs = np.ascontiguousarray(checker._pair_shapes.reshape(-1, 2), dtype=np.int64)
        self.P = len(self.pairs)
        self._convex_parts(checker.shapes, [m[2] for m in self._models])
        self.rg = np.ascontiguousarray(checker._rg)
        self.rp = np.ascontiguousarray(checker._rp, dtype=float).reshape(self.P, -1)
        extra = self.P - self.P0
        on = bool(np.array_equal(self.pti[: self.P0, C.PTI_OFF], self._table_off[: self.P0]))
        self.pti = np.concatenate([self._pti0, np.full((extra, C.PTI_WIDTH), -1, np.int64)])
        self.ptf = np.concatenate([self._ptf0, np.zeros((extra, C.PTF_WIDTH))])
        self._table_off = self.pti[:, C.PTI_OFF].copy()
        if not on:
            self.pti[:, C.PTI_OFF] = -1
        self._pack(checker, refill=True)  # the pair tables stay in place (or are copied)
        self._reserve(0)  # grows on demand (classify), not on every attach

    def _pack(self, checker, refill: bool = False) -> None:
        """The static arrays and every kernel scratch array into the flat buffers
        ``F`` (floats), ``I`` (integers; the slot table ``T`` at its head) and ``B``
        (booleans) (see :mod:`._codes`). The attributes become views of the
        buffers.

        Robot-side slots (those that depend on the robot's shapes, self pairs and
        convex parts) get room to grow by half (at least 256 entries) beyond their
        size. ``refill``: only those slots are rewritten, in place, when they fit
        their room (:meth:`_refill`; an attach or detach), so the obstacle rows, the
        clouds and the buffers themselves are not copied again."""
        G, M, P = self.G, self.Mcap, self.P
        ss, sm, smr, ssr, sp, spr = self._surface_slots(checker)
        floats = {
            C.S_BASE: self.base, C.S_JF: self.jf, C.S_GF: self.gf, C.S_SO: self.so,
            C.S_SI: self.si, C.S_OF: self.of, C.S_PVERTS: self.pverts, C.S_PPAR: self.ppar,
            C.S_PC: self.pc_, C.S_OPOSE: self.opose, C.S_OPAR: self.opar, C.S_RG: self.rg,
            C.S_RP: self.rp, C.S_LO: self.lo, C.S_HI: self.hi,
            C.S_RADII: np.asarray(checker._bound_radii, dtype=float),
            C.S_PT: self.pt, C.S_PTF: self.ptf, C.S_CLF: self.clf, C.S_CLE: self.cle,
            C.S_CLD: self.cld,
            # scratch
            C.S_CLPOSE: _Fill((3, 16), 0), C.S_CLPAR: _Fill((1, 3), 0),
            C.S_SS: ss, C.S_SM: sm, C.S_SP: sp,
            C.S_QTS0: _Fill((G, 7), 0), C.S_FULL: _Fill(len(self.base), 0),
            C.S_LINKS: _Fill((self.n_links, 16), 0), C.S_TM: _Fill((2, 16), 0),
            C.S_POSE: _Fill((G, 16), 0), C.S_GC: _Fill((G, 3), 0),
            C.S_OC: _Fill((len(self.so), 3), 0), C.S_IC: _Fill((len(self.si), 3), 0),
            C.S_PCW: _Fill((len(self.pk), 3), 0), C.S_WGAP: _Fill((G, M), 0),
            C.S_WEND: _Fill((G, M), 0), C.S_PGAP: _Fill(P, 0), C.S_PEND: _Fill(P, 0),
            C.S_DG: _Fill(G, 0), C.S_DP: _Fill(P, 0), C.S_Q: _Fill(len(self.gidx), 0),
            C.S_GW: _Fill((7, 3), 0), C.S_PVT: self._pverts_t(),
            C.S_GD: _Fill((len(self.pk) * (M + len(self.pk)), 3), 0),
        }  # fmt: skip
        ints = {
            C.S_GIDX: self.gidx, C.S_JI: self.ji, C.S_GI: self.gi, C.S_STARTS: self.starts,
            C.S_PAIRS: self.pairs, C.S_PSTART: self.pstart, C.S_PK: self.pk, C.S_PV: self.pv,
            C.S_OPK: self.opk, C.S_PAIRWITH: self.pair_with,
            C.S_NLINKS: np.array([self.n_links]), C.S_PTI: self.pti, C.S_CLI: self.cli,
            C.S_CLS: self.cls, C.S_SSR: ssr, C.S_SMR: smr, C.S_SPR: spr,
            # scratch
            C.S_WLEV: _Fill((G, M), 0), C.S_PLEV: _Fill(P, 0), C.S_WST: _Fill((G, M), 0),
            C.S_PST: _Fill(P, 0), C.S_COUNTS: _Fill(4, 0),
            C.S_CLHIT: _Fill((C.CLHIT_CAP, 3), 0), C.S_CLHITN: _Fill(1, 0),
        }  # fmt: skip
        bools = {
            C.S_SKIP: self.skip, C.S_ANGLE: self.angle_mask,
            C.S_WALL: _Fill((G, M), 1), C.S_PALL: _Fill(P, 1),
            # scratch
            C.S_WACT: _Fill((G, M), 1), C.S_PACT: _Fill(P, 1), C.S_WC0: _Fill((G, M), 0),
            C.S_PC0: _Fill(P, 0), C.S_PLACED: _Fill(G, 0), C.S_SSM: _Fill(len(ss) + len(sm), 0),
        }  # fmt: skip
        groups = (floats, ints, bools)
        if refill and self._refill(groups):
            return
        T = [(0, 0, 0, 0)] * C.N_SLOTS
        caps = {}
        views = {}
        bufs = []
        for group, dtype, head in zip(groups, (float, np.int64, bool), (0, C.T_SIZE, 0)):
            group = {
                k: a if isinstance(a, _Fill) else np.asarray(a, dtype) for k, a in group.items()
            }
            # robot-side slots get room to grow (attached objects refill them in place)
            room = {k: int(a.size) + (0 if k in _ROBOT_STABLE else max(256, int(a.size) // 2))
                    for k, a in group.items()}  # fmt: skip
            total = head + sum(room.values())
            buf = np.zeros(max(total, 1), dtype=dtype)
            off = head
            for slot, a in group.items():
                n = int(a.size)
                shape = (*a.shape, 1, 1, 1)[:3] if len(a.shape) else (1, 1, 1)
                T[slot] = (off, *shape)
                caps[slot] = room[slot]
                if not isinstance(a, _Fill):
                    buf[off : off + n] = a.reshape(-1)
                elif a.value:  # scratch starts as zeros (the buffer's own) or ones
                    buf[off : off + room[slot]] = a.value  # its room too: refills keep it
                if slot in _VIEWED:
                    views[slot] = buf[off : off + n].reshape(a.shape)
                off += room[slot]
            bufs.append(buf)
        self.F, self.I, self.B = bufs
        self._caps = caps
        self._offs = {slot: int(t[0]) for slot, t in enumerate(T)}
        self.I[: C.T_SIZE] = np.array(T, dtype=np.int64).reshape(-1)
        self.T = self.I[: C.T_SIZE].reshape(C.N_SLOTS, 4)
        for name, slot in _VIEWS:
            setattr(self, name, views[slot])

    def _pverts_t(self) -> np.ndarray:
        """``pverts`` transposed (3, n), contiguous; kept while ``pverts`` is the same
        array (an attached primitive adds no vertices)."""
        cached = self.__dict__.get("_pvt_of")
        if cached is None or cached[0] is not self.pverts:
            cached = self._pvt_of = (self.pverts, np.ascontiguousarray(self.pverts.T))
        return cached[1]

    def _refill(self, groups) -> bool:
        """Rewrite the robot-side slots in place, in the room :meth:`_pack` left them:
        their shapes in the slot table and their values; of their scratch, the GJK
        warm starts of the attached objects' parts are zeroed, as a fresh pack
        leaves them (the robot's own parts keep theirs against the obstacles). The
        all-true masks were filled over their whole room by :meth:`_pack`; other
        scratch is written by the kernels before it is read (``wact``/``pact`` at the
        start of each edge). The world's rows, the clouds and the kinematics stay as they are.
        False (nothing written) when a slot outgrew its room."""
        caps = getattr(self, "_caps", None)
        if caps is None:
            return False
        todo, shapes = [], []
        for group, buf, dtype in zip(groups, (self.F, self.I, self.B), (float, np.int64, bool)):
            for slot, a in group.items():
                if slot in _ROBOT_STABLE:
                    continue
                fill = isinstance(a, _Fill)
                if not fill:
                    a = np.asarray(a, dtype)
                if a.size > caps[slot]:
                    return False
                todo.append(slot)
                shapes.append((*a.shape, 1, 1, 1)[:3] if len(a.shape) else (1, 1, 1))
                if fill and slot not in _VIEWED and slot != C.S_GD:
                    continue  # scratch: its new shape in the table is all it needs
                off = self._offs[slot]
                view = buf[off : off + a.size]
                if not fill:
                    view[:] = a.reshape(-1)
                elif slot == C.S_GD:  # rows r·Mcap + k (part r, obstacle k), then part pairs
                    view[3 * len(self._parts0[1]) * self.Mcap :] = 0.0
                if slot in _VIEWED:
                    setattr(self, _VIEW_NAME[slot], view.reshape(a.shape))
        self.T[todo, 1:] = shapes
        return True

    def _convex_parts(self, shapes, mesh_parts) -> None:
        """Convex parts for the separation proofs: a primitive is one part; a mesh
        is split into its connected components, each standing for its convex hull
        (which holds its triangles). Obstacles are parts too (see
        :meth:`_write_obstacle`): exact primitives, or the axis-aligned box around a
        mesh or a cone."""
        K = C
        pstart, pk, pv, ppar, pcen, verts = [0], [], [], [], [], []
        nverts = 0
        base = getattr(self, "_parts0", None)
        if base is not None:  # the robot's own parts, then the attached objects'
            g0 = len(base[0]) - 1
            nverts = len(base[5])
            shapes, mesh_parts = shapes[g0:], mesh_parts[g0:]
        for shape, parts in zip(shapes, mesh_parts):
            if shape.kind == "mesh":
                for part in parts:
                    lo, hi = part.min(axis=0), part.max(axis=0)
                    c = 0.5 * (lo + hi)
                    pk.append(K.P_VERTS)
                    pv.append((nverts, nverts + len(part)))
                    ppar.append((0.0, 0.0, 0.0))
                    pcen.append((*c, float(np.max(np.linalg.norm(part - c, axis=1))) + 1e-12))
                    verts.append(part)
                    nverts += len(part)
            else:
                size = shape.size
                if shape.kind == "box":
                    par = tuple(np.asarray(size) / 2)
                elif shape.kind == "sphere":
                    par = (size[0], 0.0, 0.0)
                else:  # cylinder, capsule; a cone lies inside its cylinder
                    par = (size[0], size[1] / 2, 0.0)
                pk.append(_PART_KIND[shape.kind])
                pv.append((0, 0))
                ppar.append(par)
                pcen.append((*shape.center, shape.radius))
            pstart.append(len(pk))
        pstart = np.array(pstart, dtype=np.int64)
        pk = np.array(pk, dtype=np.int64)
        pv = np.array(pv, dtype=np.int64).reshape(-1, 2)
        ppar = np.array(ppar, dtype=float).reshape(-1, 3)
        pcen = np.array(pcen, dtype=float).reshape(-1, 4)
        if base is None:
            self.pstart, self.pk, self.pv, self.ppar, self.pc_ = pstart, pk, pv, ppar, pcen
            self.pverts = np.ascontiguousarray(np.concatenate(verts) if verts else np.zeros((1, 3)))
            return
        # after the robot's own: part indices continue from its last part
        self.pstart = np.concatenate([base[0], pstart[1:] + base[0][-1]])
        self.pk = np.concatenate([base[1], pk])
        self.pv = np.concatenate([base[2], pv])
        self.ppar = np.concatenate([base[3], ppar])
        self.pc_ = np.concatenate([base[4], pcen])
        if verts:
            self.pverts = np.ascontiguousarray(np.concatenate([base[5], *verts]))
        else:
            self.pverts = base[6]  # no new vertices (the (1, 3) stand-in when none)

    def use_pair_tables(self, on: bool) -> None:
        """Switch the self-pair gap tables on (as built) or off (every pair the way
        it went before them), for the old-versus-new benchmarks."""
        self.pti[:, C.PTI_OFF] = self._table_off if on else -1

    def _reserve(self, n: int) -> None:
        self.cap = n
        self.status = np.zeros(n, dtype=np.int8)
        self.wc = np.zeros((n, self.G, self.Mcap), dtype=np.bool_)
        self.pc = np.zeros((n, self.P), dtype=np.bool_)
        self.poses = np.zeros((n, self.G, 16))
        self.qts = np.zeros((n, self.G, 7))

    def classify(self, Q: np.ndarray, stop_at_hit: bool = False):
        """Classify states; returns ``(count, status, wc, pc, poses)`` views of the buffers.

        ``count`` states were classified (fewer than ``len(Q)`` only after a HIT
        with ``stop_at_hit``); the arrays hold them in their first ``count`` rows.
        """
        Q = np.ascontiguousarray(Q, dtype=float)
        if len(Q) > self.cap:
            self._reserve(max(len(Q), 2 * self.cap))
        self.hits_ok = False  # the cloud hit list is the last state's only
        count = self._classify(
            Q, bool(stop_at_hit), self.F, self.I, self.B,
            self.status, self.wc, self.pc, self.poses, self.qts,
        )  # fmt: skip
        return count, self.status, self.wc, self.pc, self.poses

    def check_edge(self, a, b, radii, resolution: float, naive: bool, resume: int = 0):
        """The states of the edge a → b at ``resolution`` (``counts[3]`` of them), with
        proven-free ones skipped (see the kernel). Returns ``(code, evaluated)`` with a
        ``CHECK_*`` code: free, a hit, out of bounds, or UNSURE (a state whose candidate
        pairs and FCL placements are in ``wc0``, ``pc0``, ``qts0``: decide it with
        FCL, then call again with ``resume=self.counts[2]`` if it is free).
        ``radii`` must be the checker's bound radii (packed as ``self.radii``)."""
        a = np.ascontiguousarray(a, dtype=float)
        b = np.ascontiguousarray(b, dtype=float)
        self.hits_ok = True
        while True:
            code = self._check_edge(
                a, b, float(resolution), bool(naive), int(resume), self.F, self.I, self.B,
                self.proven,
            )  # fmt: skip
            if code != C.CHECK_GROW:
                return code, int(self.counts[0])
            self.proven = np.zeros(max(int(self.counts[3]) + 1, 2 * len(self.proven)), bool)

    def check_state(self, q: np.ndarray) -> int:
        """One state: a ``CHECK_*`` code (UNSURE: FCL decides, from ``wc0``, ``pc0``,
        ``qts0``)."""
        self.hits_ok = True
        return self._check_state(q, self.F, self.I, self.B)

    def cloud_hits(self, g: int, k: int):
        """The elements of cloud row k (indices into its grid's sorted elements) that
        the last UNSURE state of :meth:`check_state` or :meth:`check_edge` could not
        separate from robot shape g, or None when unknown (after :meth:`classify`, or
        an overflowing list): FCL then decides the pair on these alone."""
        n = int(self.clhitn[0])
        c = self._cloud_of.get(k)
        if not self.hits_ok or c is None or n > C.CLHIT_CAP:
            return None
        h = self.clhit[:n]
        sel = h[(h[:, 0] == g) & (h[:, 1] == k), 2]
        return np.unique(sel) - self._cloud_eoff[c]

    def raw_calls(self, a, b, q) -> dict:
        """The compiled entry points called with their arguments ready, for
        ``benchmarks/bench_dispatch.py``."""
        ce, cs = self._check_edge, self._check_state
        F, I, B, proven = self.F, self.I, self.B, self.proven
        return {
            "check_edge": lambda: ce(a, b, 0.01, False, 0, F, I, B, proven),
            "check_state": lambda: cs(q, F, I, B),
        }

    def clearance_bound(self, Q: np.ndarray):
        """Lower bounds on the clearance of each state: ``(overall (N,), per obstacle
        pair (N, G, M), per self pair (N, P))`` (see the kernel)."""
        Q = np.ascontiguousarray(np.atleast_2d(Q), dtype=float)
        out = np.empty(len(Q))
        wb = np.empty((len(Q), self.G, self.Mcap))
        pb = np.empty((len(Q), self.P))
        self._clearance_bound(Q, self.F, self.I, self.B, out, wb, pb)
        return out, wb, pb


def _shape_model(shape):
    """One shape's ``(outer spheres (k, 4), inner spheres (j, 4), convex parts)``: the
    part of the fast path's model that depends on the shape alone (and is cached)."""
    if shape.kind != "mesh":  # kind and size only: attached primitives reuse them
        return _primitive_model(shape.kind, tuple(shape.size))
    return _shape_model_of(shape)


@functools.lru_cache(maxsize=256)
def _primitive_model(kind: str, size: tuple):
    out = _shape_model_of(Shape(kind, None, np.eye(4), np.zeros(3), 0.0, size=size))
    for a in out[:2]:
        a.setflags(write=False)
    return out


def _shape_model_of(shape):
    exact = shape.kind in _EXACT_ROBOT
    size = shape.size if shape.kind != "mesh" else ()
    c, r = outer_spheres(shape.kind, size, shape.vertices, shape.faces)
    outer = np.column_stack([c, r]).reshape(-1, 4)
    if exact:
        c, r = inner_spheres(shape.kind, size)
    elif shape.kind == "mesh":
        c = surface_probes(shape.vertices)
        r = np.zeros(len(c))
    else:
        c, r = np.zeros((0, 3)), np.zeros(0)
    inner = np.column_stack([c, r]).reshape(-1, 4)
    parts = _mesh_parts(shape.vertices, shape.faces) if shape.kind == "mesh" else []
    return outer, inner, parts


def _compact_kinematics(steps, base: np.ndarray, gidx: np.ndarray):
    """The kinematic table of the kernels: only joints that move with the group.

    Every other joint (fixed, or held at its ``base`` value) is folded into a
    constant transform: a link hangs from the frame of its nearest moving
    ancestor joint (or the root, frame 0) at a constant offset ``rel``. Revolute
    and prismatic joints get their axis turned to z: ``Rot(a, θ) = B·Rz(θ)·Bᵀ``
    with ``B·z = a``, ``B`` folded into the constant before the joint and ``Bᵀ``
    into the offsets after it. Returns ``(ji, jf, frame_of, rel)``: the table
    rows (parent frame, frame, kind, column) and floats, and per link its frame
    index and offset (4x4).
    """
    from ..robot._kinematics import frame_with_z
    from ._provider import kernels

    K = kernels()

    group_cols = set(int(c) for c in gidx)
    frame_of = {0: 0}
    rel = {0: np.eye(4)}
    rows_i, rows_f = [], []
    m = np.empty(16)
    for parent, child, origin, jtype, axis, source, pframe in steps:
        kind = _JTYPE[jtype]
        col, mult, off, cols = 0, 1.0, 0.0, []
        if isinstance(source, tuple):  # mimic: (leader column, multiplier, offset)
            col, mult, off = source
            cols = [col]
        elif isinstance(source, slice):
            col = source.start
            cols = list(range(source.start, source.stop))
        row = np.zeros(C.JF_WIDTH)
        row[C.JF_AXIS : C.JF_AXIS + 3] = axis
        row[C.JF_MULT] = mult
        row[C.JF_OFF] = off
        row[C.JF_FRAME : C.JF_FRAME + 9] = (np.eye(3) if pframe is None else pframe).ravel()
        before = rel[parent] @ np.asarray(origin, dtype=float)
        if not any(c in group_cols for c in cols):  # constant for the group
            motion = np.eye(4)
            if kind != C.J_FIXED:
                K.motion(row, kind, base, col, m)
                motion = m.reshape(4, 4).copy()
            frame_of[child] = frame_of[parent]
            rel[child] = before @ motion
            continue
        after = np.eye(4)
        if kind in (C.J_ROT, C.J_PRISM):
            turn = np.eye(4)
            turn[:3, :3] = frame_with_z(np.asarray(axis, dtype=float))
            before = before @ turn
            after = turn.T
        row[C.JF_ORIG : C.JF_ORIG + 16] = before.ravel()
        frame = len(rows_i) + 1
        rows_i.append((frame_of[parent], frame, kind, col))
        rows_f.append(row)
        frame_of[child] = frame
        rel[child] = after
    ji = np.array(rows_i, dtype=np.int64).reshape(-1, 4)
    jf = np.array(rows_f, dtype=float).reshape(-1, C.JF_WIDTH)
    return np.ascontiguousarray(ji), np.ascontiguousarray(jf), frame_of, rel


def _mesh_parts(vertices: np.ndarray, faces: np.ndarray) -> list[np.ndarray]:
    """The vertex sets of a mesh's connected components (vertices merged at 1 nm)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    key = np.round(np.asarray(vertices) / 1e-9).astype(np.int64)
    uniq, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    f = inverse[np.asarray(faces)]
    rows = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    cols = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(uniq), len(uniq)))
    n, labels = connected_components(graph, directed=False)
    first = np.zeros(len(uniq), dtype=np.int64)
    first[inverse[::-1]] = np.arange(len(inverse))[::-1]  # a representative original vertex
    points = np.asarray(vertices)[first]
    used = np.zeros(len(uniq), dtype=bool)
    used[f.ravel()] = True
    return [points[(labels == c) & used] for c in range(n) if np.any((labels == c) & used)]
