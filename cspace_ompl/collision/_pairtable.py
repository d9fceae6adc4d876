"""Gap tables for the self pairs that move with at most two joints.

The wrist link of an arm against its hand and fingers is near in almost every
state: their bounding spheres and sphere covers overlap, so every state
evaluation ran GJK on their convex parts (a third of a classification). Yet
their relative pose depends on two joints only. This module tabulates, once per
robot, a lower bound on such a pair's gap over a grid of those joints; a state
evaluation then proves the pair free with one lookup (see
``_kernels._table_gap``).

**Why it is exact.** Let ``rp[p, i]`` be the pair's motion radius of group
coordinate i (``_reach.shape_motion_radii``: how fast the pair's gap can shrink
per unit of coordinate i; zero for a coordinate that moves both shapes rigidly,
or neither). The edge check's skip already relies on ``|gap(q) - gap(q')| <= Σ_i
rp[p, i] |q_i - q'_i|`` along the edge. With only the columns ``c`` where
``rp[p, c] > 0`` changing the gap,

``gap(q) >= T[nearest grid point g] - Σ_c rp[p, c] |q_c - g_c|``

where ``T[g]`` is a lower bound at any configuration whose columns ``c`` equal
``g`` -- the best of the bounding spheres, the sphere covers and GJK on the convex
parts (which hold the meshes' triangles), less 1e-9 m. The result is used only
when it exceeds ``FREE_MARGIN``, like every other separation proof; otherwise
the pair goes the usual way (covers, GJK, FCL). Out of the grid the nearest
point is the edge of the grid and the loss term grows: weaker, still a bound.

**Which pairs.** Pairs with one or two such columns, in a group whose joints are
all one-coordinate joints (revolute, continuous, prismatic: no SE(2)/SE(3)
component, whose quaternion or paired columns the radii do not bound one by
one), with finite radii. A continuous joint's grid spans [-π, π] (the kernels'
states are wrapped there).

**Size and cost.** At most :data:`MAX_TABLES` pairs per robot (the fewest
joints and the shortest radii first), :data:`BUDGET_WORK` GJK support vertices to
build them and :data:`BUDGET_POINTS` grid points in all,
at most :data:`TABLE_POINTS` per pair, split
between the two columns so that the largest loss ``Σ rp_c h_c / 2`` is smallest
(``n_c ∝ rp_c · range_c``). Built by the compiled kernel ``pair_tables`` (AOT
or JIT) in well under a second, and kept in the model cache (``pair_table``
entries, keyed by every model array the tables depend on and by the code);
without a cache it is rebuilt, with the same values. Under ``NUMBA_DISABLE_JIT=1``
(kernels as plain Python; tens of thousands of GJK runs would take minutes) and
with ``CSPACE_OMPL_PAIR_TABLES=off`` (before/after comparisons of ``cspace-ompl
perf``) no table is built: every pair goes the usual way.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from ..robot import JointType
from . import _codes as C

__all__ = [
    "BUDGET_POINTS", "BUDGET_WORK", "MAX_TABLES", "TABLE_POINTS", "fill_tables", "pair_costs",
    "table_layout",
]  # fmt: skip

#: Grid points per tabulated pair (float64 each).
TABLE_POINTS = 1 << 14
#: Grid points per robot, all tables together: the build runs GJK at each of them,
#: and a humanoid has dozens of pairs that move with two joints (fingers, toes), so
#: without this budget loading a registry robot took up to five times longer (G1 with
#: hands: 10 s -> 47 s cold). The arm's four wrist tables use all of it (0.2 s).
BUDGET_POINTS = 4 * TABLE_POINTS
#: Tables per robot at most; the pairs whose gap moves with the fewest joints and the
#: shortest radii (the nearest pairs: those GJK sees in almost every state) first.
MAX_TABLES = 6
#: GJK work per robot for all its tables: grid points times the pair's support
#: vertices per point (:func:`pair_costs`). The arm7_mesh's four wrist tables need
#: 2.9e7 (0.2 s); a robot with bigger hulls (a flying arm's 27 s build without it)
#: tabulates only the pairs that fit, in the order above.
BUDGET_WORK = 6e7


def pair_costs(pairs: np.ndarray, pstart: np.ndarray, pv: np.ndarray) -> np.ndarray:
    """GJK support vertices per grid point of each self pair (P,): every part of one
    shape against every part of the other, each run touching both parts' vertices
    (a primitive counts as one)."""
    nv = np.maximum(pv[:, 1] - pv[:, 0], 1).astype(float)
    parts = np.diff(pstart)
    verts = np.array([nv[pstart[s] : pstart[s + 1]].sum() for s in range(len(parts))])
    a, b = pairs[:, 0], pairs[:, 1]
    return parts[b] * verts[a] + parts[a] * verts[b]


_ONE_DOF = JointType.ONE_DOF


def table_layout(
    checker, rp: np.ndarray, lo: np.ndarray, hi: np.ndarray, angle: np.ndarray, cost=None
):
    """The grids: ``(pti (P, PTI_WIDTH) int64, ptf (P, PTF_WIDTH), total points, q0 (d,))``.

    ``pti[p] = (offset or -1, c0, c1 or -1, n0, n1)``; ``ptf[p]`` the grid's lowest
    value, step and inverse step and the pair's radius, per column; ``q0`` the
    value of every other coordinate while tabulating (the middle of its bounds).
    """
    P = rp.shape[0]
    pti = np.full((P, C.PTI_WIDTH), -1, dtype=np.int64)
    ptf = np.zeros((P, C.PTF_WIDTH))
    span_lo = np.where(np.isfinite(lo), lo, -math.pi)
    span_hi = np.where(np.isfinite(hi), hi, math.pi)
    q0 = 0.5 * (span_lo + span_hi)
    model, spec = checker.model, checker.spec
    if any(model.joint_by_name[c.name].type not in _ONE_DOF for c in spec.components):
        return pti, ptf, 0, q0
    if any(c.quaternion_slice is not None or c.hypot_pair is not None for c in spec.components):
        return pti, ptf, 0, q0  # pragma: no cover - not for one-coordinate joints
    # a column's grid: finite bounds, or an angle's [-π, π]
    usable = (np.isfinite(lo) & np.isfinite(hi)) | np.asarray(angle, dtype=bool)
    candidates = []
    for p in range(P):
        r = rp[p]
        if not np.all(np.isfinite(r)):
            continue
        cols = np.flatnonzero(r > 0)
        if not 1 <= len(cols) <= 2 or not np.all(usable[cols]):
            continue
        candidates.append((len(cols), float(np.sum(r[cols])), p, cols))
    candidates.sort(key=lambda t: t[:3])
    chosen = candidates[:MAX_TABLES]
    points = min(TABLE_POINTS, BUDGET_POINTS // max(len(chosen), 1))
    if cost is not None:  # drop the pairs whose GJK work would pass the budget
        kept, work = [], 0.0
        for cand in chosen:
            w = points * float(cost[cand[2]])
            if work + w <= BUDGET_WORK:
                kept.append(cand)
                work += w
        chosen = kept
    total = 0
    for _, _, p, cols in sorted(chosen, key=lambda t: t[2]):
        r = rp[p]
        ranges = span_hi[cols] - span_lo[cols]
        weight = np.maximum(r[cols] * ranges, 1e-12)
        if len(cols) == 1:
            sizes = [points]
        else:
            n0 = round(math.sqrt(points * weight[0] / weight[1]))
            n0 = min(max(n0, 2), points // 2)
            sizes = [n0, points // n0]
        row_i = [total, cols[0], -1, sizes[0], 1]
        for k, c in enumerate(cols):
            n = sizes[k]
            h = ranges[k] / (n - 1)
            base = C.PTF_LO0 if k == 0 else C.PTF_LO1
            ptf[p, base : base + 4] = (span_lo[c], h, 1.0 / h, r[c])
            if k == 1:
                row_i[2], row_i[4] = cols[1], n
        pti[p] = row_i
        total += sizes[0] * (sizes[1] if len(cols) == 2 else 1)
    return pti, ptf, total, q0


def _pure_python() -> bool:
    """Whether the kernels run as plain Python (``NUMBA_DISABLE_JIT=1``, debugging)."""
    import sys

    cfg = sys.modules.get("numba.core.config")
    return bool(cfg is not None and getattr(cfg, "DISABLE_JIT", False))


def _switched_off() -> bool:
    """``CSPACE_OMPL_PAIR_TABLES=off``: no tables (for before/after runs of ``perf``)."""
    import os

    return os.environ.get("CSPACE_OMPL_PAIR_TABLES", "").strip().lower() in ("off", "0", "no")


def _key(fast, q0: np.ndarray) -> str:
    """The cache key: every packed model array the tables depend on, and the code."""
    from .._diskcache import content_key
    from ._modelcache import _code_digest

    h = hashlib.sha256()
    for a in (
        fast.base, fast.gidx, fast.ji, fast.jf, fast.gi, fast.gf, fast.starts, fast.so,
        fast.pairs, fast.pstart, fast.pk, fast.pv, fast.pverts, fast.ppar, fast.pc_,
        fast.pti, fast.ptf, q0,
    ):  # fmt: skip
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype}{a.shape}".encode())
        h.update(a.tobytes())
    code = _code_digest("_kernels.py", "_codes.py", "_pairtable.py")
    return content_key("pair_table", [], model=h.hexdigest(), code=code)


def fill_tables(fast, build, q0: np.ndarray) -> str:
    """Fill ``fast.pt`` (a view of the packed floats): from the cache, else by
    ``build(q0, F, I, B)`` (the ``pair_tables`` kernel), then stored. Returns
    ``"cached"``, ``"built"`` or ``"none"`` (no pair is tabulated)."""
    from .._diskcache import load_arrays, save_arrays

    n = int(np.sum(np.where(fast.pti[:, C.PTI_OFF] >= 0, 1, 0)))
    if n and (_pure_python() or _switched_off()):
        fast.pti[:, C.PTI_OFF] = -1
        n = 0
    if n == 0:
        return "none"
    key = _key(fast, q0)
    hit = load_arrays("pair_table", key, {"pt": ("f", fast.pt.shape)})
    if hit is not None:
        fast.pt[:] = hit["pt"]
        return "cached"
    # the build runs in the kernels' scratch; put every buffer back as it was (the
    # table aside), so that built or cached, the packed buffers are the same bits
    before = fast.F.copy(), fast.I.copy(), fast.B.copy()
    build(np.ascontiguousarray(q0, dtype=float), fast.F, fast.I, fast.B)
    table = np.array(fast.pt)
    fast.F[:], fast.I[:], fast.B[:] = before
    fast.pt[:] = table
    save_arrays("pair_table", key, {"pt": table})
    return "built"


def table_bounds(fast, Q: np.ndarray) -> np.ndarray:
    """The tables' lower bounds on every self pair's gap at states Q (N, d), (N, P)
    (-inf for a pair without a table): the kernels' lookup, in numpy (for tests and
    benchmarks)."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    pti, ptf, pt = fast.pti, fast.ptf, fast.pt
    out = np.full((len(Q), len(pti)), -np.inf)
    for p in np.flatnonzero(pti[:, C.PTI_OFF] >= 0):
        off, c0, c1, n0, n1 = (int(v) for v in pti[p, :5])
        idx = np.zeros(len(Q), dtype=np.int64)
        loss = np.zeros(len(Q))
        for c, n, base in ((c0, n0, C.PTF_LO0), (c1, n1, C.PTF_LO1)):
            if c < 0:
                continue
            lo, h, inv, r = ptf[p, base : base + 4]
            x = Q[:, c]
            t = (x - lo) * inv + 0.5
            i = np.where(t >= 1.0, np.minimum(np.floor(np.nan_to_num(t)), n - 1), 0)
            i = i.astype(np.int64)
            loss += r * np.abs(x - (lo + i * h))
            idx = idx * n + i
        out[:, p] = pt[off + idx] - loss
    return out
