"""FROZEN COPY of ``cspace_ompl/collision/_kernels.py`` before the kernel restructure
(main at 7797e49), for ``benchmarks/bench_kernels.py`` only: the library never imports
it. Its entry points take the old argument lists; the new packed buffers still hold
every old slot at the old numbers (``F``, ``I``, ``B``, with ``T`` a view of ``I``'s
head and the old scratch buffers ``SF``, ``SB`` being ``F`` and ``B``).

Compiled kernels of the fast checker (numba): FK, sphere tests, classification.

One call classifies a whole batch of configurations (all the states of an
edge, say). For each state it computes the robot's link poses, places the
outer and inner spheres of every shape (see :mod:`._spheres`) and decides:

* ``FREE`` -- every (shape, obstacle) and checked (shape, shape) pair is
  provably apart: no outer sphere of the shape reaches the obstacle;
* ``HIT`` -- some pair provably collides: an inner sphere of a primitive, or
  a surface point (a zero-radius inner sphere) of a mesh, reaches more than
  :data:`HIT_MARGIN` into an exactly known obstacle; or the inner spheres of
  two primitives overlap by more than that;
* ``UNSURE`` -- neither: the flagged candidate pairs go to FCL, whose verdict
  is final.

Pairs closer than :data:`FREE_MARGIN` are never declared free, and
penetrations shallower than :data:`HIT_MARGIN` never declared hits, so that
rounding (ours or FCL's contact tolerance) cannot make the two disagree.

The data come packed in a few flat arrays (see :class:`._fast.FastPath`), and
the outputs are written into buffers the caller owns: the per-call cost is
then one dispatch, not dozens of array conversions.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from cspace_ompl.collision._codes import (  # compile-time constants for numba
    CHECK_FREE,
    CHECK_GROW,
    CHECK_HIT,
    CHECK_OUT,
    CHECK_UNSURE,
    FREE,
    FREE_MARGIN,
    GF_BC,
    GF_BR,
    GF_LOCAL,
    HIT,
    HIT_MARGIN,
    J_FLOAT,
    J_PLANAR,
    J_PRISM,
    J_ROT,
    JF_AXIS,
    JF_FRAME,
    JF_MULT,
    JF_OFF,
    JF_ORIG,
    O_AABB,
    O_BOX,
    O_CYLINDER,
    O_SPHERE,
    OF_HI,
    OF_KIND,
    OF_LO,
    OF_PAR,
    P_BOX,
    P_CAPSULE,
    P_SPHERE,
    P_VERTS,
    S_ANGLE,
    S_BASE,
    S_GF,
    S_GI,
    S_GIDX,
    S_HI,
    S_JF,
    S_JI,
    S_LO,
    S_NLINKS,
    S_OF,
    S_OPAR,
    S_OPK,
    S_OPOSE,
    S_PACT,
    S_PAIRS,
    S_PAIRWITH,
    S_PC,
    S_PC0,
    S_PK,
    S_PPAR,
    S_PSTART,
    S_PV,
    S_PVERTS,
    S_QTS0,
    S_RADII,
    S_RG,
    S_RP,
    S_SI,
    S_SKIP,
    S_SO,
    S_STARTS,
    S_WACT,
    S_WC0,
    UNSURE,
)

__all__ = [
    "FREE",
    "FREE_MARGIN",
    "HIT",
    "HIT_MARGIN",
    "UNSURE",
    "check_edge",
    "check_state",
    "classify",
    "interpolate_edge",
]


@njit(cache=True)
def _motion(jf, kind, full, col, m):
    """The joint's motion M(q) as a flat 4x4 into ``m``."""
    for a in range(16):
        m[a] = 0.0
    m[0] = m[5] = m[10] = m[15] = 1.0
    if kind == J_ROT:
        x, y, z = jf[JF_AXIS], jf[JF_AXIS + 1], jf[JF_AXIS + 2]
        ang = jf[JF_MULT] * full[col] + jf[JF_OFF]
        s, c = np.sin(ang), np.cos(ang)
        t = 1.0 - c
        m[0], m[1], m[2] = c + t * x * x, t * x * y - s * z, t * x * z + s * y
        m[4], m[5], m[6] = t * x * y + s * z, c + t * y * y, t * y * z - s * x
        m[8], m[9], m[10] = t * x * z - s * y, t * y * z + s * x, c + t * z * z
    elif kind == J_PRISM:
        v = jf[JF_MULT] * full[col] + jf[JF_OFF]
        m[3], m[7], m[11] = v * jf[JF_AXIS], v * jf[JF_AXIS + 1], v * jf[JF_AXIS + 2]
    elif kind == J_PLANAR:
        c, s = np.cos(full[col + 2]), np.sin(full[col + 2])
        f = jf[JF_FRAME : JF_FRAME + 9]
        # F · Rz(yaw) · Fᵀ and F · (x, y, 0)
        for a in range(3):
            for b in range(3):
                m[4 * a + b] = (
                    f[3 * a] * (c * f[3 * b] - s * f[3 * b + 1])
                    + f[3 * a + 1] * (s * f[3 * b] + c * f[3 * b + 1])
                    + f[3 * a + 2] * f[3 * b + 2]
                )
            m[4 * a + 3] = f[3 * a] * full[col] + f[3 * a + 1] * full[col + 1]
    elif kind == J_FLOAT:
        qx, qy, qz, qw = full[col + 3], full[col + 4], full[col + 5], full[col + 6]
        n = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
        m[0] = 1 - 2 * (qy * qy + qz * qz)
        m[1] = 2 * (qx * qy - qz * qw)
        m[2] = 2 * (qx * qz + qy * qw)
        m[4] = 2 * (qx * qy + qz * qw)
        m[5] = 1 - 2 * (qx * qx + qz * qz)
        m[6] = 2 * (qy * qz - qx * qw)
        m[8] = 2 * (qx * qz - qy * qw)
        m[9] = 2 * (qy * qz + qx * qw)
        m[10] = 1 - 2 * (qx * qx + qy * qy)
        m[3], m[7], m[11] = full[col], full[col + 1], full[col + 2]


@njit(cache=True, inline="always")
def _aff_mul(a, b, out):
    """out = a @ b for flat 4x4 rigid transforms: rows 0..2 only (the last is 0 0 0 1)."""
    for i in range(3):
        a0, a1, a2, a3 = a[4 * i], a[4 * i + 1], a[4 * i + 2], a[4 * i + 3]
        out[4 * i] = a0 * b[0] + a1 * b[4] + a2 * b[8]
        out[4 * i + 1] = a0 * b[1] + a1 * b[5] + a2 * b[9]
        out[4 * i + 2] = a0 * b[2] + a1 * b[6] + a2 * b[10]
        out[4 * i + 3] = a0 * b[3] + a1 * b[7] + a2 * b[11] + a3


@njit(cache=True, inline="always")
def forward_kinematics(full, ji, jf, links, t, m):
    """Flat frame poses ``links`` (F, 16) of one full configuration (frame 0 = root).

    The table is the compact one :class:`._fast.FastPath` builds: one row per
    joint that moves with the group, from its parent frame through a constant
    transform (the joint origin, the fixed joints above it, and a rotation taking
    the joint axis to z), so revolute and prismatic joints act about or along z.
    """
    for f in range(links.shape[0]):
        links[f, 12], links[f, 13], links[f, 14], links[f, 15] = 0.0, 0.0, 0.0, 1.0
    links[0, 0], links[0, 1], links[0, 2], links[0, 3] = 1.0, 0.0, 0.0, 0.0
    links[0, 4], links[0, 5], links[0, 6], links[0, 7] = 0.0, 1.0, 0.0, 0.0
    links[0, 8], links[0, 9], links[0, 10], links[0, 11] = 0.0, 0.0, 1.0, 0.0
    for j in range(ji.shape[0]):
        parent, child, kind, col = ji[j, 0], ji[j, 1], ji[j, 2], ji[j, 3]
        _aff_mul(links[parent], jf[j, JF_ORIG : JF_ORIG + 16], t)
        out = links[child]
        if kind == J_ROT:  # about z: T · Rz(angle)
            ang = jf[j, JF_MULT] * full[col] + jf[j, JF_OFF]
            sn, cs = np.sin(ang), np.cos(ang)
            for i in range(3):
                x, y = t[4 * i], t[4 * i + 1]
                out[4 * i] = cs * x + sn * y
                out[4 * i + 1] = cs * y - sn * x
                out[4 * i + 2] = t[4 * i + 2]
                out[4 * i + 3] = t[4 * i + 3]
        elif kind == J_PRISM:  # along z
            v = jf[j, JF_MULT] * full[col] + jf[j, JF_OFF]
            for i in range(3):
                out[4 * i] = t[4 * i]
                out[4 * i + 1] = t[4 * i + 1]
                out[4 * i + 2] = t[4 * i + 2]
                out[4 * i + 3] = t[4 * i + 3] + v * t[4 * i + 2]
        else:
            _motion(jf[j], kind, full, col, m)
            _aff_mul(t, m, out)


@njit(cache=True, inline="always")
def _shape_pose(links, gi, gf, g, out):
    """World pose of robot shape g (flat 4x4) from the frame poses."""
    _aff_mul(links[gi[g, 0]], gf[g, GF_LOCAL : GF_LOCAL + 16], out)
    out[12], out[13], out[14], out[15] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True, inline="always")
def _place(p, c, out):
    """out = p · c for a flat 4x4 pose and a point."""
    for i in range(3):
        out[i] = p[4 * i] * c[0] + p[4 * i + 1] * c[1] + p[4 * i + 2] * c[2] + p[4 * i + 3]


@njit(cache=True, inline="always")
def _place_spheres(pose, g, starts, so, si, oc, ic):
    """World centres of shape g's outer and inner spheres (only when needed)."""
    for q in range(starts[0, g], starts[0, g + 1]):
        _place(pose, so[q], oc[q])
    for q in range(starts[1, g], starts[1, g + 1]):
        _place(pose, si[q], ic[q])


@njit(cache=True, inline="always")
def _sd(x0, x1, x2, of):
    """Signed distance from a world point to an obstacle (AABB kinds: a lower bound)."""
    kind = int(of[OF_KIND])
    if kind >= O_AABB:
        qx = max(of[OF_LO] - x0, x0 - of[OF_HI])
        qy = max(of[OF_LO + 1] - x1, x1 - of[OF_HI + 1])
        qz = max(of[OF_LO + 2] - x2, x2 - of[OF_HI + 2])
        ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
        return np.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)
    x = of[0] * x0 + of[1] * x1 + of[2] * x2 + of[3]
    y = of[4] * x0 + of[5] * x1 + of[6] * x2 + of[7]
    z = of[8] * x0 + of[9] * x1 + of[10] * x2 + of[11]
    if kind == O_SPHERE:
        return np.sqrt(x * x + y * y + z * z) - of[OF_PAR]
    if kind == O_BOX:
        qx, qy, qz = abs(x) - of[OF_PAR], abs(y) - of[OF_PAR + 1], abs(z) - of[OF_PAR + 2]
        ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
        return np.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)
    if kind == O_CYLINDER:
        dr = np.sqrt(x * x + y * y) - of[OF_PAR]
        dz = abs(z) - of[OF_PAR + 1]
        odr, odz = max(dr, 0.0), max(dz, 0.0)
        return np.sqrt(odr * odr + odz * odz) + min(max(dr, dz), 0.0)
    zc = min(max(z, -of[OF_PAR + 1]), of[OF_PAR + 1])  # capsule
    return np.sqrt(x * x + y * y + (z - zc) * (z - zc)) - of[OF_PAR]


@njit(cache=True, inline="always")
def _dist(a, b):
    dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def _quat_trans(p, qt):
    """FCL's placement of a flat pose: quaternion (w, x, y, z) then translation."""
    m00, m01, m02 = p[0], p[1], p[2]
    m10, m11, m12 = p[4], p[5], p[6]
    m20, m21, m22 = p[8], p[9], p[10]
    tr = m00 + m11 + m22
    if tr > 0:
        s = np.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s
    elif m00 > m11 and m00 > m22:
        s = np.sqrt(1.0 + m00 - m11 - m22) * 2
        w, x, y, z = (m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s
    elif m11 > m22:
        s = np.sqrt(1.0 + m11 - m00 - m22) * 2
        w, x, y, z = (m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s
    else:
        s = np.sqrt(1.0 + m22 - m00 - m11) * 2
        w, x, y, z = (m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s
    qt[0], qt[1], qt[2], qt[3] = w, x, y, z
    qt[4], qt[5], qt[6] = p[3], p[7], p[11]


@njit(cache=True)
def _classify_arrays(
    Q,
    base,
    gidx,
    ji,
    jf,
    n_links,
    gi,
    gf,
    starts,
    so,
    si,
    of,
    skip,
    pairs,
    pstart,
    pk,
    pv,
    pverts,
    ppar,
    pc_,
    opk,
    opose,
    opar,
    stop_at_hit,
    status,
    wc,
    pc,
    poses,
    qts,
):
    """Classify the N group configurations ``Q`` (N, d) into the caller's buffers.

    Parameters (packed by :class:`._fast.FastPath`)
    ----------
    base, gidx : the full configuration and where the group's columns go
    ji (J, 4) int, jf (J, 30) : joints -- parent, child, type, column; origin,
        axis, mimic multiplier and offset, planar frame
    gi (G, 4) int, gf (G, 20) : shapes -- link, proves hits vs obstacles, vs
        shapes; local pose, bounding sphere
    starts (4, G + 1) int : outer and inner sphere ranges per shape
    so (S, 4), si (T, 4) : outer and inner spheres (centre, radius), shape frame
    of (M, 26) : obstacles -- inverse pose, parameters, kind, AABB
    skip (G, M) bool : ACM-allowed (shape, obstacle) pairs
    pairs (P, 2) int : checked self-collision shape pairs
    status (>= N,) int8, wc (>= N, G, M) bool, pc (>= N, P) bool,
    pstart (G + 1,) int, pk (R,) int, pv (R, 2) int, pverts (V, 3), ppar (R, 3),
    pc_ (R, 4) : the convex parts of every shape (mesh parts: vertex ranges of
        ``pverts``; primitives: one part with parameters), with bounding spheres,
        for the separation proofs of pairs the spheres leave undecided
    opk (M,) int, opose (M, 16), opar (M, 3) : every obstacle (or its AABB) as a
        convex part
    poses (>= N, G, 16), qts (>= N, G, 7) : outputs; ``qts`` holds, for UNSURE
        states, each shape's quaternion (w, x, y, z) and translation for FCL

    Returns
    -------
    int
        The number of states classified (less than N only when ``stop_at_hit``
        stopped at a HIT, which is then the last classified state).
    """
    n = Q.shape[0]
    G = gi.shape[0]
    M = of.shape[0]
    P = pairs.shape[0]
    full = base.copy()
    links = np.empty((n_links, 16))
    t = np.empty(16)
    m = np.empty(16)
    gc = np.empty((G, 3))
    oc = np.empty((so.shape[0], 3))
    ic = np.empty((si.shape[0], 3))
    placed = np.zeros(G, dtype=np.bool_)
    pcw = np.empty((pk.shape[0], 3))  # world centres of the parts of placed shapes
    wgap = np.empty((G, M))
    wlev = np.empty((G, M), dtype=np.int8)
    pgap = np.empty(P)
    plev = np.empty(P, dtype=np.int8)
    dg = np.zeros(G)
    dp = np.zeros(P)
    wact = np.ones((G, M), np.bool_)
    pact = np.ones(P, np.bool_)
    wst = np.empty((G, M), np.int64)
    pst = np.empty(P, np.int64)
    for s in range(n):
        # one state as the edge check evaluates it, without the skip (limit 0)
        st, _ = _eval_state(
            Q[s], full, gidx, ji, jf, gi, gf, starts, so, si, of, skip, pairs, pstart, pk,
            pv, pverts, ppar, pc_, opk, opose, opar, dg, dp, 0, links, t, m, poses[s], gc,
            oc, ic, placed, pcw, wc[s], pc[s], wgap, wlev, pgap, plev, wact, pact, wst, pst,
        )  # fmt: skip
        status[s] = st
        if st == UNSURE:
            for g in range(G):
                _quat_trans(poses[s, g], qts[s, g])
        if st == HIT and stop_at_hit:
            return s + 1
    return n


@njit(cache=True, inline="always")
def _angle_step(ai, bi, naive):
    """The signed step of an angle from ai to bi under the metric's interpolation:
    OMPL's shorter arc (wrapped), or the difference of the values in [0, 2π) (naive)."""
    two_pi = 2.0 * np.pi
    if naive:
        return (bi % two_pi) - (ai % two_pi)
    x = ((bi + np.pi) % two_pi - np.pi) - ((ai + np.pi) % two_pi - np.pi)
    if abs(x) > np.pi:
        x = x - two_pi if x > 0 else x + two_pi
    return x


@njit(cache=True)
def interpolate_edge(a, b, ts, angle_mask, naive):
    """States ``a + t·δ`` for every t: δ the metric's step (OMPL's shorter-arc rule,
    or the naive difference in [0, 2π)), angles wrapped to [-π, π). No SE(3)."""
    two_pi = 2.0 * np.pi
    d = b - a
    for i in range(a.shape[0]):
        if angle_mask[i]:
            d[i] = _angle_step(a[i], b[i], naive)
    out = np.empty((ts.shape[0], a.shape[0]))
    for k in range(ts.shape[0]):
        for i in range(a.shape[0]):
            v = a[i] + ts[k] * d[i]
            if angle_mask[i]:
                v = (v + np.pi) % two_pi - np.pi
            out[k, i] = v
    return out


@njit(cache=True)
def _clearance_arrays(
    Q, base, gidx, ji, jf, n_links, gi, gf, starts, so, si, of, skip, pairs, out, wb, pb
):
    """Lower bounds on every state's clearance (m), into ``out`` (>= N,).

    The smallest gap between any outer sphere and any obstacle (exact signed
    distances; AABB distances for meshes and cones, which are smaller) or
    between the outer spheres of a checked self-collision pair. The shapes lie
    inside their outer spheres, so the true clearance -- to obstacles and
    between checked links -- is at least this. It is negative or zero whenever
    something may touch.
    """
    n = Q.shape[0]
    G = gi.shape[0]
    M = of.shape[0]
    P = pairs.shape[0]
    full = base.copy()
    links = np.empty((n_links, 16))
    t = np.empty(16)
    m = np.empty(16)
    pose = np.empty((G, 16))
    gc = np.empty((G, 3))
    oc = np.empty((so.shape[0], 3))
    ic = np.empty((si.shape[0], 3))
    for s in range(n):
        for k in range(gidx.shape[0]):
            full[gidx[k]] = Q[s, k]
        forward_kinematics(full, ji, jf, links, t, m)
        for g in range(G):
            _shape_pose(links, gi, gf, g, pose[g])
            _place(pose[g], gf[g, GF_BC : GF_BC + 3], gc[g])
            _place_spheres(pose[g], g, starts, so, si, oc, ic)
        best = np.inf
        for g in range(G):
            for k in range(M):
                wb[s, g, k] = np.inf
                if skip[g, k]:
                    continue
                coarse = _sd(gc[g, 0], gc[g, 1], gc[g, 2], of[k]) - gf[g, GF_BR]
                if coarse > 0.25:  # far: the coarse bound is good enough
                    wb[s, g, k] = coarse
                else:
                    fine = np.inf
                    for q in range(starts[0, g], starts[0, g + 1]):
                        d = _sd(oc[q, 0], oc[q, 1], oc[q, 2], of[k]) - so[q, 3]
                        if d < fine:
                            fine = d
                    wb[s, g, k] = fine
                if wb[s, g, k] < best:
                    best = wb[s, g, k]
        for p in range(P):
            a, b = pairs[p, 0], pairs[p, 1]
            coarse = _dist(gc[a], gc[b]) - gf[a, GF_BR] - gf[b, GF_BR]
            if coarse > 0.25:
                pb[s, p] = coarse
            else:
                fine = np.inf
                for qa in range(starts[0, a], starts[0, a + 1]):
                    for qb in range(starts[0, b], starts[0, b + 1]):
                        d = _dist(oc[qa], oc[qb]) - so[qa, 3] - so[qb, 3]
                        if d < fine:
                            fine = d
                pb[s, p] = fine
            if pb[s, p] < best:
                best = pb[s, p]
        out[s] = best


@njit(cache=True)
def edge_bound(a, b, radii, angle_mask, pair_with, naive):
    """Bound on robot-point motion along the edge a → b: ``Σ r_i |Δq_i|``, with
    angles stepping the metric's way and SE(2) (x, y) pairs as one Euclidean step
    (``pair_with[i] = j`` marks x column i paired with y column j). No SE(3)."""
    total = 0.0
    skip = np.zeros(a.shape[0], dtype=np.bool_)
    for i in range(a.shape[0]):
        if skip[i]:
            continue
        j = pair_with[i]
        if j >= 0:
            dx, dy = b[i] - a[i], b[j] - a[j]
            total += np.sqrt(dx * dx + dy * dy)
            skip[j] = True
            continue
        d = b[i] - a[i]
        if angle_mask[i]:
            d = _angle_step(a[i], b[i], naive)
        total += radii[i] * abs(d)
    return total


# -- separation proofs for convex parts (GJK) ------------------------------------------
#
# A mesh is split into connected parts; every triangle lies in its part's convex hull,
# so two parts whose hulls are more than FREE_MARGIN apart cannot have touching
# triangles -- which is all FCL tests for meshes. GJK only chooses the direction v:
# the proof is the gap min over the Minkowski difference of p·v/|v|, computed from
# exact support points, so a poor direction can only cost a proof, never make one
# wrong.


#: GJK steps spent on one pair of parts before it is left to FCL.
GJK_ITERATIONS = 24

#: How far the edge check refines the gap of the pair that limits its skip, for
#: (shape, obstacle) pairs and for self pairs: 1 -- sphere covers, 2 -- GJK on the
#: convex parts. (Self pairs rarely limit the skip -- few joints move one shape
#: against the other -- and their GJK costs more than the states it saves.)
REFINE_LEVEL = 2
REFINE_LEVEL_SELF = 1

#: At most this many refinements per evaluated state (measured: 3-8 cost the same).
REFINE_BUDGET = 4


@njit(cache=True)
def _support(kind, verts, v0, v1, pose, par, dx, dy, dz, out):
    """Support point of a placed convex part in direction d, into out (3,).

    kind P_VERTS: hull of verts[v0:v1] (shape frame) placed by ``pose`` (flat 4x4);
    P_SPHERE/P_BOX/P_CAPSULE/P_CYLINDER: the primitive with parameters ``par``
    (radius; half extents; radius, half length) placed by ``pose``.
    """
    # direction in the part's frame: Rᵀ d
    lx = pose[0] * dx + pose[4] * dy + pose[8] * dz
    ly = pose[1] * dx + pose[5] * dy + pose[9] * dz
    lz = pose[2] * dx + pose[6] * dy + pose[10] * dz
    px = py = pz = 0.0
    if kind == P_VERTS:
        best = -np.inf
        for i in range(v0, v1):
            d = verts[i, 0] * lx + verts[i, 1] * ly + verts[i, 2] * lz
            if d > best:
                best = d
                px, py, pz = verts[i, 0], verts[i, 1], verts[i, 2]
    elif kind == P_BOX:
        px = par[0] if lx >= 0 else -par[0]
        py = par[1] if ly >= 0 else -par[1]
        pz = par[2] if lz >= 0 else -par[2]
    else:
        n = np.sqrt(lx * lx + ly * ly + lz * lz)
        if kind == P_SPHERE:
            if n > 0:
                px, py, pz = par[0] * lx / n, par[0] * ly / n, par[0] * lz / n
        elif kind == P_CAPSULE:
            pz = par[1] if lz >= 0 else -par[1]
            if n > 0:
                px, py, pz = par[0] * lx / n, par[0] * ly / n, pz + par[0] * lz / n
        else:  # cylinder: axial end plus the rim in the radial direction
            pz = par[1] if lz >= 0 else -par[1]
            r = np.sqrt(lx * lx + ly * ly)
            if r > 0:
                px, py = par[0] * lx / r, par[0] * ly / r
    out[0] = pose[0] * px + pose[1] * py + pose[2] * pz + pose[3]
    out[1] = pose[4] * px + pose[5] * py + pose[6] * pz + pose[7]
    out[2] = pose[8] * px + pose[9] * py + pose[10] * pz + pose[11]


@njit(cache=True)
def _tri_closest(ax, ay, az, bx, by, bz, cx, cy, cz):
    """Projection of the origin on the plane of abc if it falls inside the
    triangle: (inside, px, py, pz)."""
    e0x, e0y, e0z = bx - ax, by - ay, bz - az
    e1x, e1y, e1z = cx - ax, cy - ay, cz - az
    nx = e0y * e1z - e0z * e1y
    ny = e0z * e1x - e0x * e1z
    nz = e0x * e1y - e0y * e1x
    nn = nx * nx + ny * ny + nz * nz
    if nn <= 1e-300:
        return False, 0.0, 0.0, 0.0
    s = (ax * nx + ay * ny + az * nz) / nn
    px, py, pz = s * nx, s * ny, s * nz
    for ux, uy, uz, wx, wy, wz in (
        (ax, ay, az, bx, by, bz),
        (bx, by, bz, cx, cy, cz),
        (cx, cy, cz, ax, ay, az),
    ):
        qx = (wy - uy) * (pz - uz) - (wz - uz) * (py - uy)
        qy = (wz - uz) * (px - ux) - (wx - ux) * (pz - uz)
        qz = (wx - ux) * (py - uy) - (wy - uy) * (px - ux)
        if qx * nx + qy * ny + qz * nz < 0:
            return False, 0.0, 0.0, 0.0
    return True, px, py, pz


@njit(cache=True)
def _closest_on_simplex(W, k, v):
    """Closest point to the origin on the hull of W[:k] (k <= 4), by trying every
    vertex, edge and face; W is reduced to the supporting sub-simplex. Returns the
    new k, or 0 when the origin is inside the tetrahedron."""
    best = np.inf
    mask = 0
    bx = by = bz = 0.0
    for i in range(k):
        d = W[i, 0] ** 2 + W[i, 1] ** 2 + W[i, 2] ** 2
        if d < best:
            best, mask, bx, by, bz = d, 1 << i, W[i, 0], W[i, 1], W[i, 2]
    for i in range(k):
        for j in range(i + 1, k):
            ex, ey, ez = W[j, 0] - W[i, 0], W[j, 1] - W[i, 1], W[j, 2] - W[i, 2]
            den = ex * ex + ey * ey + ez * ez
            if den <= 0:
                continue
            t = -(W[i, 0] * ex + W[i, 1] * ey + W[i, 2] * ez) / den
            if 0.0 < t < 1.0:
                px, py, pz = W[i, 0] + t * ex, W[i, 1] + t * ey, W[i, 2] + t * ez
                d = px * px + py * py + pz * pz
                if d < best:
                    best, mask, bx, by, bz = d, (1 << i) | (1 << j), px, py, pz
    for i in range(k):
        for j in range(i + 1, k):
            for m in range(j + 1, k):
                ok, px, py, pz = _tri_closest(
                    W[i, 0], W[i, 1], W[i, 2], W[j, 0], W[j, 1], W[j, 2], W[m, 0], W[m, 1], W[m, 2]
                )
                if ok:
                    d = px * px + py * py + pz * pz
                    if d < best:
                        best, mask, bx, by, bz = d, (1 << i) | (1 << j) | (1 << m), px, py, pz
    if k == 4 and mask != 15:
        # is the origin inside the tetrahedron? (each face separates it from nothing)
        inside = True
        for f in range(4):
            i0, i1, i2 = (f + 1) % 4, (f + 2) % 4, (f + 3) % 4
            e0x, e0y, e0z = W[i1, 0] - W[i0, 0], W[i1, 1] - W[i0, 1], W[i1, 2] - W[i0, 2]
            e1x, e1y, e1z = W[i2, 0] - W[i0, 0], W[i2, 1] - W[i0, 1], W[i2, 2] - W[i0, 2]
            nx = e0y * e1z - e0z * e1y
            ny = e0z * e1x - e0x * e1z
            nz = e0x * e1y - e0y * e1x
            so = -(W[i0, 0] * nx + W[i0, 1] * ny + W[i0, 2] * nz)
            sv = (W[f, 0] - W[i0, 0]) * nx + (W[f, 1] - W[i0, 1]) * ny + (W[f, 2] - W[i0, 2]) * nz
            if so * sv < 0:
                inside = False
                break
        if inside:
            return 0
    v[0], v[1], v[2] = bx, by, bz
    n = 0
    for i in range(k):
        if mask & (1 << i):
            W[n, 0], W[n, 1], W[n, 2] = W[i, 0], W[i, 1], W[i, 2]
            n += 1
    return n


@njit(cache=True)
def separation_gap(
    ka, verts, a0, a1, pose_a, par_a, kb, b0, b1, pose_b, par_b, ca, cb, target=FREE_MARGIN
):
    """A lower bound (m) on the distance between two placed convex parts (GJK).

    It stops as soon as the bound exceeds ``target`` (default FREE_MARGIN: a
    separation proof), or when GJK converges or runs out of steps; the result
    is positive and above FREE_MARGIN only when the parts are provably that far
    apart, otherwise the best bound found (possibly negative). ``ca``, ``cb``
    are world points inside the parts (their centres), which seed the direction.
    """
    W = np.empty((4, 3))
    v = np.empty(3)
    sa = np.empty(3)
    sb = np.empty(3)
    v[0], v[1], v[2] = ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]
    if v[0] == 0 and v[1] == 0 and v[2] == 0:
        v[0] = 1.0
    k = 0
    best = -np.inf
    for _ in range(GJK_ITERATIONS):
        nv = np.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
        if nv < 1e-12:
            return best
        # w = support of A − B in direction −v
        _support(ka, verts, a0, a1, pose_a, par_a, -v[0], -v[1], -v[2], sa)
        _support(kb, verts, b0, b1, pose_b, par_b, v[0], v[1], v[2], sb)
        w0, w1, w2 = sa[0] - sb[0], sa[1] - sb[1], sa[2] - sb[2]
        gap = (w0 * v[0] + w1 * v[1] + w2 * v[2]) / nv
        if gap > best:
            best = gap
        if best > target:
            return best
        if nv - gap < 1e-9 * max(nv, 1.0):  # converged: this is the distance
            return best
        W[k, 0], W[k, 1], W[k, 2] = w0, w1, w2
        k += 1
        k = _closest_on_simplex(W, k, v)
        if k == 0:
            return -1.0  # overlapping hulls
    return best


@njit(cache=True)
def bisection_order(n):
    """Indices 1..n: n first, then the midpoints of [0, n], level by level."""
    out = np.empty(n, dtype=np.int64)
    out[0] = n
    k = 1
    a = np.empty(2 * n + 2, dtype=np.int64)  # every split adds two intervals
    b = np.empty(2 * n + 2, dtype=np.int64)
    a[0], b[0] = 0, n
    head, tail = 0, 1
    while head < tail:
        lo, hi = a[head], b[head]
        head += 1
        if hi - lo < 2:
            continue
        m = (lo + hi) // 2
        out[k] = m
        k += 1
        a[tail], b[tail] = lo, m
        tail += 1
        a[tail], b[tail] = m, hi
        tail += 1
    return out


# -- edges: discrete states, skipped where clearance proves them free ----------------------
#
# An edge is checked at states k/n, k = 1..n (n from the global motion bound and the
# resolution). Each evaluated FREE state also yields lower bounds on its pair gaps (the
# bounding sphere, the sphere cover, or a GJK gap). Between states j steps apart a
# point of shape g moves at most j·δ_g (its own motion bound per step), and the gap of
# a self pair shrinks at most j·δ_p, so every state within (gap - 2·FREE_MARGIN) / δ of
# an evaluated one is provably free -- the verdict FCL would give it -- and is skipped.


@njit(cache=True)
def _per_step(d, radii, pair_with, n, out):
    """out[r] = (Σ_i radii[r, i] |d_i|, SE(2) x, y pairs as one Euclidean step) / n."""
    for r in range(radii.shape[0]):
        total = 0.0
        i = 0
        while i < d.shape[0]:
            j = pair_with[i]
            if j >= 0:
                total += radii[r, i] * np.sqrt(d[i] * d[i] + d[j] * d[j])
                i += 1
                while i == j:  # the y column was counted with x
                    i += 1
                continue
            total += radii[r, i] * abs(d[i])
            i += 1
        out[r] = total * (1.0 + 1e-9) / n


@njit(cache=True, inline="always")
def _steps_within(gap, delta, limit):
    """How many steps of size ``delta`` keep a gap > FREE_MARGIN (at most ``limit``)."""
    if delta <= 0.0:
        return limit
    r = (gap - 2.0 * FREE_MARGIN) / delta
    if r <= 0.0:
        return 0
    if r >= limit:
        return limit
    return int(r)


@njit(cache=True)
def _outer_gap_obstacle(g, k, starts, so, oc, ofk):
    best = np.inf
    for q in range(starts[0, g], starts[0, g + 1]):
        d = _sd(oc[q, 0], oc[q, 1], oc[q, 2], ofk) - so[q, 3]
        if d < best:
            best = d
    return best


@njit(cache=True)
def _outer_gap_pair(a, b, starts, so, oc, gc, gf):
    best = np.inf
    for qa in range(starts[0, a], starts[0, a + 1]):
        lb = _dist(oc[qa], gc[b]) - so[qa, 3] - gf[b, GF_BR]
        if lb >= best:
            continue
        for qb in range(starts[0, b], starts[0, b + 1]):
            d = _dist(oc[qa], oc[qb]) - so[qa, 3] - so[qb, 3]
            if d < best:
                best = d
    return best


@njit(cache=True)
def _parts_gap_obstacle(
    pose, g, k, pstart, pk, pv, pverts, ppar, pc_, pcw, opk, opose, opar, ofk, target
):
    """A lower bound on the gap between shape g's convex parts and obstacle k."""
    centre = np.empty(3)
    best = np.inf
    for r in range(pstart[g], pstart[g + 1]):
        coarse = _sd(pcw[r, 0], pcw[r, 1], pcw[r, 2], ofk) - pc_[r, 3]
        if coarse > target:
            if coarse < best:
                best = coarse
            continue
        centre[0], centre[1], centre[2] = opose[k, 3], opose[k, 7], opose[k, 11]
        gap = separation_gap(
            pk[r],
            pverts,
            pv[r, 0],
            pv[r, 1],
            pose,
            ppar[r],
            opk[k],
            0,
            0,
            opose[k],
            opar[k],
            pcw[r],
            centre,
            target,
        )
        gap = max(gap, coarse)
        if gap < best:
            best = gap
        if best <= FREE_MARGIN:
            return best
    return best


@njit(cache=True)
def _parts_gap_pair(pose_a, a, pose_b, b, pstart, pk, pv, pverts, ppar, pc_, pcw, target):
    """A lower bound on the gap between the convex parts of shapes a and b."""
    best = np.inf
    for ra in range(pstart[a], pstart[a + 1]):
        for rb in range(pstart[b], pstart[b + 1]):
            coarse = _dist(pcw[ra], pcw[rb]) - pc_[ra, 3] - pc_[rb, 3]
            if coarse > target:
                if coarse < best:
                    best = coarse
                continue
            gap = separation_gap(
                pk[ra],
                pverts,
                pv[ra, 0],
                pv[ra, 1],
                pose_a,
                ppar[ra],
                pk[rb],
                pv[rb, 0],
                pv[rb, 1],
                pose_b,
                ppar[rb],
                pcw[ra],
                pcw[rb],
                target,
            )
            gap = max(gap, coarse)
            if gap < best:
                best = gap
            if best <= FREE_MARGIN:
                return best
    return best


@njit(cache=True, inline="always")
def _place_once(g, pose, starts, so, si, oc, ic, pstart, pc_, pcw, placed):
    if not placed[g]:
        _place_spheres(pose[g], g, starts, so, si, oc, ic)
        for r in range(pstart[g], pstart[g + 1]):
            _place(pose[g], pc_[r], pcw[r])
        placed[g] = True


@njit(cache=True)
def _eval_state(
    q,
    full,
    gidx,
    ji,
    jf,
    gi,
    gf,
    starts,
    so,
    si,
    of,
    skip,
    pairs,
    pstart,
    pk,
    pv,
    pverts,
    ppar,
    pc_,
    opk,
    opose,
    opar,
    dg,
    dp,
    limit,
    links,
    t,
    m,
    pose,
    gc,
    oc,
    ic,
    placed,
    pcw,
    wc_row,
    pc_row,
    wgap,
    wlev,
    pgap,
    plev,
    wact,
    pact,
    wst,
    pst,
):
    """Classify one state as :func:`classify` does; for a FREE state also return how
    many steps either side of it are provably free (0..limit). Returns (status, steps).

    Every pair's gap gets a lower bound on the way (level 0: bounding spheres,
    1: sphere covers, 2: convex parts). For a FREE state the pair allowing the
    fewest steps is then refined, level by level, until it is fully refined --
    so no pair is refined unless it limits the skip. Pairs not marked active
    (``wact``, ``pact``) are known to be free here and are not looked at.
    """
    G = gi.shape[0]
    M = of.shape[0]
    P = pairs.shape[0]
    for k in range(gidx.shape[0]):
        full[gidx[k]] = q[k]
    forward_kinematics(full, ji, jf, links, t, m)
    for g in range(G):
        _shape_pose(links, gi, gf, g, pose[g])
        _place(pose[g], gf[g, GF_BC : GF_BC + 3], gc[g])
        placed[g] = False
    st = FREE
    for g in range(G):
        for k in range(M):
            wc_row[g, k] = False
            wgap[g, k] = np.inf
            wlev[g, k] = 2
        if st == HIT:
            continue
        for k in range(M):
            if skip[g, k] or not wact[g, k]:
                continue
            ofk = of[k]
            coarse = _sd(gc[g, 0], gc[g, 1], gc[g, 2], ofk) - gf[g, GF_BR]
            wgap[g, k] = coarse
            wlev[g, k] = 0
            if coarse > FREE_MARGIN:
                continue
            _place_once(g, pose, starts, so, si, oc, ic, pstart, pc_, pcw, placed)
            if gi[g, 1] and ofk[OF_KIND] < O_AABB:
                for qq in range(starts[1, g], starts[1, g + 1]):
                    if _sd(ic[qq, 0], ic[qq, 1], ic[qq, 2], ofk) < si[qq, 3] - HIT_MARGIN:
                        st = HIT
                        break
                if st == HIT:
                    break
            gap = max(coarse, _outer_gap_obstacle(g, k, starts, so, oc, ofk))
            wgap[g, k] = gap
            wlev[g, k] = 1
            if gap > FREE_MARGIN:
                continue
            gp = _parts_gap_obstacle(
                pose[g],
                g,
                k,
                pstart,
                pk,
                pv,
                pverts,
                ppar,
                pc_,
                pcw,
                opk,
                opose,
                opar,
                ofk,
                FREE_MARGIN,
            )
            wgap[g, k] = max(gap, gp)
            wlev[g, k] = 2
            if gp > FREE_MARGIN:
                continue
            wc_row[g, k] = True
            st = UNSURE
    for p in range(P):
        pc_row[p] = False
        pgap[p] = np.inf
        plev[p] = 2
        if st == HIT or not pact[p]:
            continue
        a, b = pairs[p, 0], pairs[p, 1]
        coarse = _dist(gc[a], gc[b]) - gf[a, GF_BR] - gf[b, GF_BR]
        pgap[p] = coarse
        plev[p] = 0
        if coarse > FREE_MARGIN:
            continue
        _place_once(a, pose, starts, so, si, oc, ic, pstart, pc_, pcw, placed)
        _place_once(b, pose, starts, so, si, oc, ic, pstart, pc_, pcw, placed)
        if gi[a, 2] and gi[b, 2]:
            for qa in range(starts[1, a], starts[1, a + 1]):
                for qb in range(starts[1, b], starts[1, b + 1]):
                    if _dist(ic[qa], ic[qb]) < si[qa, 3] + si[qb, 3] - HIT_MARGIN:
                        st = HIT
                        break
                if st == HIT:
                    break
            if st == HIT:
                continue
        gap = max(coarse, _outer_gap_pair(a, b, starts, so, oc, gc, gf))
        pgap[p] = gap
        plev[p] = 1
        if gap > FREE_MARGIN:
            continue
        gp = _parts_gap_pair(
            pose[a], a, pose[b], b, pstart, pk, pv, pverts, ppar, pc_, pcw, FREE_MARGIN
        )
        pgap[p] = max(gap, gp)
        plev[p] = 2
        if gp > FREE_MARGIN:
            continue
        pc_row[p] = True
        st = UNSURE
    if st != FREE or limit == 0:
        return st, 0
    # the skip: refine the limiting pair until it is refined fully (or the budget ends);
    # the steps each pair allows are computed once and updated where refined
    for g in range(G):
        for k in range(M):
            if dg[g] <= 0.0 or skip[g, k] or not wact[g, k]:
                wst[g, k] = limit
            else:
                wst[g, k] = _steps_within(wgap[g, k], dg[g], limit)
    for p in range(P):
        if dp[p] <= 0.0 or not pact[p]:
            pst[p] = limit
        else:
            pst[p] = _steps_within(pgap[p], dp[p], limit)
    for _ in range(REFINE_BUDGET + 1):
        best, second, bw, bg, bk = limit, limit, -1, -1, -1
        for g in range(G):
            for k in range(M):
                s_ = wst[g, k]
                if s_ < second:
                    if s_ < best:
                        second = best
                        best, bw, bg, bk = s_, 1, g, k
                    else:
                        second = s_
        for p in range(P):
            s_ = pst[p]
            if s_ < second:
                if s_ < best:
                    second = best
                    best, bw, bg, bk = s_, 2, p, 0
                else:
                    second = s_
        if bw < 0 or best >= limit:
            return FREE, limit
        if _ == REFINE_BUDGET:
            return FREE, best
        if bw == 1:
            g, k = bg, bk
            if wlev[g, k] >= REFINE_LEVEL:
                return FREE, best
            _place_once(g, pose, starts, so, si, oc, ic, pstart, pc_, pcw, placed)
            if wlev[g, k] == 0:
                wgap[g, k] = max(wgap[g, k], _outer_gap_obstacle(g, k, starts, so, oc, of[k]))
                wlev[g, k] = 1
                wst[g, k] = _steps_within(wgap[g, k], dg[g], limit)
            else:
                want = (second + 1) * dg[g] + 2.0 * FREE_MARGIN
                gp = _parts_gap_obstacle(
                    pose[g],
                    g,
                    k,
                    pstart,
                    pk,
                    pv,
                    pverts,
                    ppar,
                    pc_,
                    pcw,
                    opk,
                    opose,
                    opar,
                    of[k],
                    want,
                )
                wgap[g, k] = max(wgap[g, k], gp)
                wlev[g, k] = 2
                wst[g, k] = _steps_within(wgap[g, k], dg[g], limit)
        else:
            p = bg
            if plev[p] >= REFINE_LEVEL_SELF:
                return FREE, best
            a, b = pairs[p, 0], pairs[p, 1]
            _place_once(a, pose, starts, so, si, oc, ic, pstart, pc_, pcw, placed)
            _place_once(b, pose, starts, so, si, oc, ic, pstart, pc_, pcw, placed)
            if plev[p] == 0:
                pgap[p] = max(pgap[p], _outer_gap_pair(a, b, starts, so, oc, gc, gf))
                plev[p] = 1
                pst[p] = _steps_within(pgap[p], dp[p], limit)
            else:
                want = (second + 1) * dp[p] + 2.0 * FREE_MARGIN
                gp = _parts_gap_pair(
                    pose[a], a, pose[b], b, pstart, pk, pv, pverts, ppar, pc_, pcw, want
                )
                pgap[p] = max(pgap[p], gp)
                plev[p] = 2
                pst[p] = _steps_within(pgap[p], dp[p], limit)


@njit(cache=True)
def _check_edge_arrays(
    a, b, radii, resolution, naive, angle_mask, pair_with, lo, hi, rg, rp, base, gidx,
    ji, jf, n_links, gi, gf, starts, so, si, of, skip, pairs, pstart, pk, pv, pverts,
    ppar, pc_, opk, opose, opar, wc0, pc0, qts0, proven, wact, pact, resume, counts,
):  # fmt: skip
    """Check the n states k/n (k = 1..n) of the edge a → b, skipping proven-free ones.

    ``n = max(1, ceil(bound / resolution))`` with the global motion bound of
    :func:`edge_bound` (``radii``), as ``RobotChecker.motion_states`` has it; it
    goes to ``counts[3]``. States are visited end first, then in bisection order;
    the start state a is evaluated for its clearance only (it is assumed valid).
    Returns a code:
    0 -- every state is free; 1 -- some state is a HIT; 2 -- some state is out of
    bounds; 3 -- a state is UNSURE: its candidate pairs and FCL placements are in
    row 0 of ``wc``, ``pc``, ``qts``, for FCL to decide. Most UNSURE states of an
    edge are collisions, so the check stops there; if FCL finds the state free,
    call again with ``resume = counts[2]`` to go on (``proven`` (>= n + 1) keeps
    what is known between the calls). ``counts[0]`` counts the states evaluated.
    4 -- ``proven`` is too short for n + 1 states: grow it and call again.

    Edge-level culling: once both ends are evaluated, a pair whose end gaps add
    up to more than n steps of its motion (``g0 + gn > n·δ``) is free at every
    state between -- ``gap(k) >= max(g0 - k·δ, gn - (n - k)·δ)`` -- and is
    marked inactive in ``wact``/``pact`` (which, like ``proven``, persist between
    resumed calls) for the rest of the edge.
    """
    bound = edge_bound(a, b, radii, angle_mask, pair_with, naive)
    if not np.isfinite(bound) or bound / resolution > 1e9:
        return CHECK_OUT
    n = max(1, int(np.ceil(bound / resolution - 1e-9)))
    counts[3] = n
    if n + 1 > proven.shape[0]:
        return CHECK_GROW
    two_pi = 2.0 * np.pi
    dim = a.shape[0]
    d = b - a
    for i in range(dim):
        if angle_mask[i]:
            d[i] = _angle_step(a[i], b[i], naive)
    if resume == 0:
        counts[0] = 0
        # bounds, on every state (as the plain check does)
        for k in range(1, n + 1):
            tk = k / n
            for i in range(dim):
                v = a[i] + tk * d[i]
                if angle_mask[i]:
                    if not np.isfinite(v):
                        return CHECK_OUT
                elif not (v >= lo[i] and v <= hi[i]):  # NaN fails too
                    return CHECK_OUT
        for k in range(n + 1):
            proven[k] = False
    G = gi.shape[0]
    dg = np.empty(G)
    dp = np.empty(pairs.shape[0])
    _per_step(d, rg, pair_with, n, dg)
    _per_step(d, rp, pair_with, n, dp)
    full = base.copy()
    links = np.empty((n_links, 16))
    t = np.empty(16)
    m = np.empty(16)
    pose = np.empty((G, 16))
    gc = np.empty((G, 3))
    oc = np.empty((so.shape[0], 3))
    ic = np.empty((si.shape[0], 3))
    placed = np.zeros(G, dtype=np.bool_)
    pcw = np.empty((pk.shape[0], 3))
    q = np.empty(dim)
    wgap = np.empty((G, of.shape[0]))
    wlev = np.empty((G, of.shape[0]), dtype=np.int8)
    pgap = np.empty(pairs.shape[0])
    plev = np.empty(pairs.shape[0], dtype=np.int8)
    wend = np.empty((G, of.shape[0]))
    pend = np.empty(pairs.shape[0])
    wst = np.empty((G, of.shape[0]), dtype=np.int64)
    pst = np.empty(pairs.shape[0], dtype=np.int64)
    end_free = False
    if resume == 0:
        wact[:, :] = True
        pact[:] = True
    order = bisection_order(n)
    for step in range(resume, n + 1):
        if step == 0:
            idx = n
        elif step == 1:
            if n < 3:
                continue  # its clearance could prove at most the one state left
            idx = 0
        else:
            idx = order[step - 1]
        if proven[idx]:
            continue
        tk = idx / n
        for i in range(dim):
            v = a[i] + tk * d[i]
            if angle_mask[i]:
                v = (v + np.pi) % two_pi - np.pi
            q[i] = v
        st, s_ = _eval_state(
            q, full, gidx, ji, jf, gi, gf, starts, so, si, of, skip, pairs, pstart, pk,
            pv, pverts, ppar, pc_, opk, opose, opar, dg, dp, n, links, t, m, pose, gc, oc,
            ic, placed, pcw, wc0, pc0, wgap, wlev, pgap, plev, wact, pact, wst, pst,
        )  # fmt: skip
        counts[0] += 1
        proven[idx] = True
        if step == 0 and st == FREE:
            wend[:, :] = wgap
            pend[:] = pgap
            end_free = True
        elif step == 1 and st == FREE and end_free:
            for g in range(G):
                span = n * dg[g] + 4.0 * FREE_MARGIN
                for k in range(of.shape[0]):
                    if wgap[g, k] + wend[g, k] > span:
                        wact[g, k] = False
            for p in range(pairs.shape[0]):
                if pgap[p] + pend[p] > n * dp[p] + 4.0 * FREE_MARGIN:
                    pact[p] = False
        if idx != 0:  # the start is assumed valid: only its clearance is used
            if st == HIT:
                return CHECK_HIT
            if st == UNSURE:
                for g in range(G):
                    _quat_trans(pose[g], qts0[g])
                counts[2] = step + 1
                return CHECK_UNSURE
        for k in range(max(1, idx - s_), min(n, idx + s_) + 1):
            proven[k] = True
    return CHECK_FREE


@njit(cache=True)
def _check_state_arrays(
    q, lo, hi, base, gidx, ji, jf, n_links, gi, gf, starts, so, si, of, skip, pairs,
    pstart, pk, pv, pverts, ppar, pc_, opk, opose, opar, wc0, pc0, qts0,
):  # fmt: skip
    """One state, as :func:`classify` decides it: 0 free, 1 HIT, 2 not finite or
    out of bounds, 3 UNSURE (candidate pairs and FCL placements in row 0 of
    ``wc``, ``pc``, ``qts``). One compiled call for the planner's single checks."""
    for i in range(q.shape[0]):
        v = q[i]
        if not (np.isfinite(v) and v >= lo[i] and v <= hi[i]):
            return CHECK_OUT
    G = gi.shape[0]
    M = of.shape[0]
    P = pairs.shape[0]
    full = base.copy()
    links = np.empty((n_links, 16))
    t = np.empty(16)
    m = np.empty(16)
    pose = np.empty((G, 16))
    gc = np.empty((G, 3))
    oc = np.empty((so.shape[0], 3))
    ic = np.empty((si.shape[0], 3))
    placed = np.zeros(G, dtype=np.bool_)
    pcw = np.empty((pk.shape[0], 3))
    wgap = np.empty((G, M))
    wlev = np.empty((G, M), dtype=np.int8)
    pgap = np.empty(P)
    plev = np.empty(P, dtype=np.int8)
    dg = np.zeros(G)
    dp = np.zeros(P)
    st, _ = _eval_state(
        q, full, gidx, ji, jf, gi, gf, starts, so, si, of, skip, pairs, pstart, pk, pv,
        pverts, ppar, pc_, opk, opose, opar, dg, dp, 0, links, t, m, pose, gc, oc, ic,
        placed, pcw, wc0, pc0, wgap, wlev, pgap, plev, np.ones((G, M), np.bool_),
        np.ones(P, np.bool_), np.empty((G, M), np.int64), np.empty(P, np.int64),
    )  # fmt: skip
    if st == HIT:
        return CHECK_HIT
    if st == UNSURE:
        for g in range(G):
            _quat_trans(pose[g], qts0[g])
        return CHECK_UNSURE
    return CHECK_FREE


# -- packed entry points: the calls from Python ------------------------------------------
# Each slices its views of the model out of the flat buffers (see ._codes) and calls
# the array kernels above; the views cost nothing, the call from Python a few arguments.


@njit(cache=True, inline="always")
def _v1(buf, T, k):
    o = T[k, 0]
    return buf[o : o + T[k, 1]]


@njit(cache=True, inline="always")
def _v2(buf, T, k):
    o = T[k, 0]
    return buf[o : o + T[k, 1] * T[k, 2]].reshape((T[k, 1], T[k, 2]))


@njit(cache=True)
def check_edge(a, b, resolution, naive, resume, F, I, B, T, SF, SB, counts, proven):
    """The edge a → b at ``resolution`` from the packed model (see ``_check_edge_arrays``).

    Returns a ``CHECK_*`` code; ``counts`` as there, and for ``CHECK_UNSURE`` the
    candidate pairs and FCL placements in the ``S_WC0``, ``S_PC0``, ``S_QTS0`` slots.
    """
    return _check_edge_arrays(
        a, b, _v1(F, T, S_RADII), resolution, naive, _v1(B, T, S_ANGLE),
        _v1(I, T, S_PAIRWITH), _v1(F, T, S_LO), _v1(F, T, S_HI), _v2(F, T, S_RG),
        _v2(F, T, S_RP), _v1(F, T, S_BASE), _v1(I, T, S_GIDX), _v2(I, T, S_JI),
        _v2(F, T, S_JF), I[T[S_NLINKS, 0]], _v2(I, T, S_GI), _v2(F, T, S_GF),
        _v2(I, T, S_STARTS), _v2(F, T, S_SO), _v2(F, T, S_SI), _v2(F, T, S_OF),
        _v2(B, T, S_SKIP), _v2(I, T, S_PAIRS), _v1(I, T, S_PSTART), _v1(I, T, S_PK),
        _v2(I, T, S_PV), _v2(F, T, S_PVERTS), _v2(F, T, S_PPAR), _v2(F, T, S_PC),
        _v1(I, T, S_OPK), _v2(F, T, S_OPOSE), _v2(F, T, S_OPAR), _v2(SB, T, S_WC0),
        _v1(SB, T, S_PC0), _v2(SF, T, S_QTS0), proven, _v2(SB, T, S_WACT),
        _v1(SB, T, S_PACT), resume, counts,
    )  # fmt: skip


@njit(cache=True)
def check_state(q, F, I, B, T, SF, SB):
    """One state from the packed model: a ``CHECK_*`` code (see ``_check_state_arrays``)."""
    return _check_state_arrays(
        q, _v1(F, T, S_LO), _v1(F, T, S_HI), _v1(F, T, S_BASE), _v1(I, T, S_GIDX),
        _v2(I, T, S_JI), _v2(F, T, S_JF), I[T[S_NLINKS, 0]], _v2(I, T, S_GI),
        _v2(F, T, S_GF), _v2(I, T, S_STARTS), _v2(F, T, S_SO), _v2(F, T, S_SI),
        _v2(F, T, S_OF), _v2(B, T, S_SKIP), _v2(I, T, S_PAIRS), _v1(I, T, S_PSTART),
        _v1(I, T, S_PK), _v2(I, T, S_PV), _v2(F, T, S_PVERTS), _v2(F, T, S_PPAR),
        _v2(F, T, S_PC), _v1(I, T, S_OPK), _v2(F, T, S_OPOSE), _v2(F, T, S_OPAR),
        _v2(SB, T, S_WC0), _v1(SB, T, S_PC0), _v2(SF, T, S_QTS0),
    )  # fmt: skip


@njit(cache=True)
def classify(Q, stop_at_hit, F, I, B, T, status, wc, pc, poses, qts):
    """A batch of states from the packed model (see ``_classify_arrays``)."""
    return _classify_arrays(
        Q, _v1(F, T, S_BASE), _v1(I, T, S_GIDX), _v2(I, T, S_JI), _v2(F, T, S_JF),
        I[T[S_NLINKS, 0]], _v2(I, T, S_GI), _v2(F, T, S_GF), _v2(I, T, S_STARTS),
        _v2(F, T, S_SO), _v2(F, T, S_SI), _v2(F, T, S_OF), _v2(B, T, S_SKIP),
        _v2(I, T, S_PAIRS), _v1(I, T, S_PSTART), _v1(I, T, S_PK), _v2(I, T, S_PV),
        _v2(F, T, S_PVERTS), _v2(F, T, S_PPAR), _v2(F, T, S_PC), _v1(I, T, S_OPK),
        _v2(F, T, S_OPOSE), _v2(F, T, S_OPAR), stop_at_hit, status, wc, pc, poses, qts,
    )  # fmt: skip


@njit(cache=True)
def clearance_bound(Q, F, I, B, T, out, wb, pb):
    """Clearance lower bounds from the packed model (see ``_clearance_arrays``)."""
    _clearance_arrays(
        Q, _v1(F, T, S_BASE), _v1(I, T, S_GIDX), _v2(I, T, S_JI), _v2(F, T, S_JF),
        I[T[S_NLINKS, 0]], _v2(I, T, S_GI), _v2(F, T, S_GF), _v2(I, T, S_STARTS),
        _v2(F, T, S_SO), _v2(F, T, S_SI), _v2(F, T, S_OF), _v2(B, T, S_SKIP),
        _v2(I, T, S_PAIRS), out, wb, pb,
    )  # fmt: skip
