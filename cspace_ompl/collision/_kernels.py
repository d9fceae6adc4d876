"""Compiled kernels of the fast checker (numba): FK, sphere tests, classification.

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

**Layout.** The data come packed in three flat arrays ``F``, ``I``, ``B`` (see
:class:`._fast.FastPath` and :mod:`._codes`), which also hold every scratch
array the kernels use: an entry point allocates nothing. It slices its views
out of them once and bundles them into two NamedTuples, :data:`Model` (the
robot, the obstacles, the pair lists) and :data:`Work` (scratch and the
persistent edge state), which it passes on. The call from Python thus costs
one dispatch of a few arguments.

**Inner loops** address rows by index (``pose[g, i]``, ``_sd(x, y, z, of, k)``)
instead of taking row views (``pose[g]``): every view is a reference-counted
array in numba, and the atomic count updates were two fifths of the time of a
state evaluation before.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit
from numba.core import cgutils, config, types
from numba.extending import intrinsic

from ._codes import (  # compile-time constants for numba
    CHECK_FREE,
    CHECK_GROW,
    CHECK_HIT,
    CHECK_OUT,
    CHECK_UNSURE,
    CLF_H,
    CLF_HALF,
    CLF_HI,
    CLF_INV,
    CLF_LO,
    CLF_O,
    CLF_RB,
    CLF_ROT,
    CLF_T,
    CLHIT_CAP,
    CLI_COFF,
    CLI_DOFF,
    CLI_KIND,
    CLI_NX,
    CLI_NY,
    CLI_NZ,
    E_BOX,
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
    N_SLOTS,
    O_AABB,
    O_BOX,
    O_CLOUD,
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
    PTF_H0,
    PTF_H1,
    PTF_INV0,
    PTF_INV1,
    PTF_LO0,
    PTF_LO1,
    PTF_R0,
    PTF_R1,
    PTI_C0,
    PTI_C1,
    PTI_N0,
    PTI_N1,
    PTI_OFF,
    S_ANGLE,
    S_BASE,
    S_CLD,
    S_CLE,
    S_CLF,
    S_CLHIT,
    S_CLHITN,
    S_CLI,
    S_CLPAR,
    S_CLPOSE,
    S_CLS,
    S_COUNTS,
    S_DG,
    S_DP,
    S_FULL,
    S_GC,
    S_GD,
    S_GF,
    S_GI,
    S_GIDX,
    S_GW,
    S_HI,
    S_IC,
    S_JF,
    S_JI,
    S_LINKS,
    S_LO,
    S_OC,
    S_OF,
    S_OPAR,
    S_OPK,
    S_OPOSE,
    S_PACT,
    S_PAIRS,
    S_PAIRWITH,
    S_PALL,
    S_PC,
    S_PC0,
    S_PCW,
    S_PEND,
    S_PGAP,
    S_PK,
    S_PLACED,
    S_PLEV,
    S_POSE,
    S_PPAR,
    S_PST,
    S_PSTART,
    S_PT,
    S_PTF,
    S_PTI,
    S_PV,
    S_PVT,
    S_Q,
    S_QTS0,
    S_RADII,
    S_RG,
    S_RP,
    S_SI,
    S_SKIP,
    S_SM,
    S_SMR,
    S_SO,
    S_SP,
    S_SPR,
    S_SS,
    S_SSM,
    S_SSR,
    S_STARTS,
    S_TM,
    S_WACT,
    S_WALL,
    S_WC0,
    S_WEND,
    S_WGAP,
    S_WLEV,
    S_WST,
    UNSURE,
)

__all__ = [
    "FREE",
    "FREE_MARGIN",
    "HIT",
    "HIT_MARGIN",
    "UNSURE",
    "Model",
    "Work",
    "check_edge",
    "check_state",
    "classify",
    "interpolate_edge",
    "pair_tables",
]

#: The static model, as views of ``F``, ``I``, ``B`` (shapes in :class:`._fast.FastPath`):
#: kinematics (``base``, ``gidx``, ``ji``, ``jf``), shapes (``gi``, ``gf``) with their
#: sphere covers (``starts``, ``so``, ``si``), obstacles (``of``), the ACM (``skip``),
#: self pairs (``pairs``), convex parts (``pstart`` .. ``pcp``; obstacles: ``opk`` ..
#: ``opar``), bounds (``lo``, ``hi``), motion radii (``radii``, ``rg``, ``rp``), the
#: metric (``angle``, ``pair_with``), all-true pair masks (``wall``, ``pall``), and the
#: self-pair gap tables (``pt``, ``ptf``, ``pti``; see :mod:`._pairtable`), and the point
#: clouds' grids (``clf``, ``cle``, ``cld``, ``cli``, ``cls``; see :mod:`._cloud`).
Model = namedtuple(
    "Model",
    (
        "base", "gidx", "ji", "jf", "gi", "gf", "starts", "so", "si", "of", "skip",
        "pairs", "pstart", "pk", "pv", "pvt", "ppar", "pcp", "opk", "opose", "opar",
        "lo", "hi", "radii", "rg", "rp", "angle", "pair_with", "wall", "pall", "pt", "ptf",
        "pti", "clf", "cle", "cld", "cli", "cls", "ss", "ssr", "sm", "smr", "sp", "spr",
    ),
)  # fmt: skip

#: Scratch of the kernels and the state an edge check keeps between resumed calls
#: (``wact``, ``pact``, ``counts``), as views of ``F``, ``I``, ``B``; ``wc0``, ``pc0``,
#: ``qts0`` hold an UNSURE state's candidate pairs and FCL placements.
Work = namedtuple(
    "Work",
    (
        "full", "links", "tm", "pose", "gc", "oc", "ic", "pcw", "wgap", "wend", "pgap",
        "pend", "dg", "dp", "q", "gw", "gd", "wlev", "plev", "wst", "pst", "placed", "wact",
        "pact", "wc0", "pc0", "qts0", "counts", "clpose", "clpar", "clhit", "clhitn", "ssm",
    ),
)  # fmt: skip


@intrinsic
def _borrowed(typingctx, arr):
    """The same array without its reference count (meminfo and parent NULL).

    Every array view numba makes (a row, a NamedTuple field) increments and later
    decrements its owner's reference count atomically; with the count gone these
    become no-ops. Safe only for arrays that outlive the compiled call and are
    never returned or stored from it: the buffers an entry point is given.
    """
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        ary = context.make_array(arr)(context, builder, value=args[0])
        ary.meminfo = cgutils.get_null_value(ary.meminfo.type)
        ary.parent = cgutils.get_null_value(ary.parent.type)
        return ary._getvalue()

    return arr(arr), codegen


def _view_codegen(ndim):
    def codegen(context, builder, signature, args):
        from numba.np.arrayobj import populate_array

        buf_t, ret_t = signature.args[0], signature.return_type
        src = context.make_array(buf_t)(context, builder, value=args[0])
        out = context.make_array(ret_t)(context, builder)
        itemsize = context.get_abi_sizeof(context.get_data_type(buf_t.dtype))
        intp_t = context.get_value_type(types.intp)
        size = intp_t(itemsize)
        dims = list(args[2 : 2 + ndim])
        strides = [size] if ndim == 1 else [builder.mul(dims[1], size), size]
        populate_array(
            out,
            data=builder.gep(src.data, [args[1]]),
            shape=dims,
            strides=strides,
            itemsize=size,
            meminfo=None,
        )
        return out._getvalue()

    return codegen


@intrinsic
def _view1(typingctx, buf, off, d0):
    """``buf[off : off + d0]`` as a C-contiguous array without a reference count
    (built in place: no slice arithmetic, no reshape call)."""
    if not (isinstance(buf, types.Array) and buf.ndim == 1):
        return None
    ret = types.Array(buf.dtype, 1, "C")
    return ret(buf, types.intp, types.intp), _view_codegen(1)


@intrinsic
def _view2(typingctx, buf, off, d0, d1):
    """``buf[off : off + d0 * d1].reshape(d0, d1)`` likewise: numba's reshape calls
    a C helper, which made building the 57 views of an entry point cost microseconds."""
    if not (isinstance(buf, types.Array) and buf.ndim == 1):
        return None
    ret = types.Array(buf.dtype, 2, "C")
    return ret(buf, types.intp, types.intp, types.intp), _view_codegen(2)


if config.DISABLE_JIT:  # pure Python (NUMBA_DISABLE_JIT=1, for debugging): plain views

    def _borrowed(arr):
        return arr

    def _view1(buf, off, d0):
        return buf[off : off + d0]

    def _view2(buf, off, d0, d1):
        return buf[off : off + d0 * d1].reshape((d0, d1))


@njit(cache=True, inline="always")
def _v1(buf, T, k):
    return _view1(buf, T[k, 0], T[k, 1])


@njit(cache=True, inline="always")
def _v2(buf, T, k):
    return _view2(buf, T[k, 0], T[k, 1], T[k, 2])


@njit(cache=True, inline="always")
def _table(I):
    return _view2(I, 0, N_SLOTS, 4)


@njit(cache=True, inline="always")
def _model(F, I, B):
    F, I, B = _borrowed(F), _borrowed(I), _borrowed(B)
    T = _table(I)
    return Model(
        _v1(F, T, S_BASE), _v1(I, T, S_GIDX), _v2(I, T, S_JI), _v2(F, T, S_JF),
        _v2(I, T, S_GI), _v2(F, T, S_GF), _v2(I, T, S_STARTS), _v2(F, T, S_SO),
        _v2(F, T, S_SI), _v2(F, T, S_OF), _v2(B, T, S_SKIP), _v2(I, T, S_PAIRS),
        _v1(I, T, S_PSTART), _v1(I, T, S_PK), _v2(I, T, S_PV), _v2(F, T, S_PVT),
        _v2(F, T, S_PPAR), _v2(F, T, S_PC), _v1(I, T, S_OPK), _v2(F, T, S_OPOSE),
        _v2(F, T, S_OPAR), _v1(F, T, S_LO), _v1(F, T, S_HI), _v1(F, T, S_RADII),
        _v2(F, T, S_RG), _v2(F, T, S_RP), _v1(B, T, S_ANGLE), _v1(I, T, S_PAIRWITH),
        _v2(B, T, S_WALL), _v1(B, T, S_PALL), _v1(F, T, S_PT), _v2(F, T, S_PTF),
        _v2(I, T, S_PTI), _v2(F, T, S_CLF), _v2(F, T, S_CLE), _v1(F, T, S_CLD),
        _v2(I, T, S_CLI), _v1(I, T, S_CLS), _v2(F, T, S_SS), _v1(I, T, S_SSR),
        _v2(F, T, S_SM), _v1(I, T, S_SMR), _v2(F, T, S_SP), _v1(I, T, S_SPR),
    )  # fmt: skip


@njit(cache=True, inline="always")
def _work(F, I, B):
    F, I, B = _borrowed(F), _borrowed(I), _borrowed(B)
    T = _table(I)
    return Work(
        _v1(F, T, S_FULL), _v2(F, T, S_LINKS), _v2(F, T, S_TM), _v2(F, T, S_POSE),
        _v2(F, T, S_GC), _v2(F, T, S_OC), _v2(F, T, S_IC), _v2(F, T, S_PCW),
        _v2(F, T, S_WGAP), _v2(F, T, S_WEND), _v1(F, T, S_PGAP), _v1(F, T, S_PEND),
        _v1(F, T, S_DG), _v1(F, T, S_DP), _v1(F, T, S_Q), _v2(F, T, S_GW), _v2(F, T, S_GD),
        _v2(I, T, S_WLEV), _v1(I, T, S_PLEV), _v2(I, T, S_WST), _v1(I, T, S_PST),
        _v1(B, T, S_PLACED), _v2(B, T, S_WACT), _v1(B, T, S_PACT), _v2(B, T, S_WC0),
        _v1(B, T, S_PC0), _v2(F, T, S_QTS0), _v1(I, T, S_COUNTS), _v2(F, T, S_CLPOSE),
        _v2(F, T, S_CLPAR), _v2(I, T, S_CLHIT), _v1(I, T, S_CLHITN), _v1(B, T, S_SSM),
    )  # fmt: skip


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
def _aff(A, ia, oa, Bm, ib, ob, C, ic, oc):
    """C[ic, oc:oc+12] = A[ia, oa:] · Bm[ib, ob:] for flat 4x4 rigid transforms stored
    in rows of 2-D arrays (rows 0..2 of the matrices; the last is 0 0 0 1)."""
    for i in range(3):
        a0, a1 = A[ia, oa + 4 * i], A[ia, oa + 4 * i + 1]
        a2, a3 = A[ia, oa + 4 * i + 2], A[ia, oa + 4 * i + 3]
        C[ic, oc + 4 * i] = a0 * Bm[ib, ob] + a1 * Bm[ib, ob + 4] + a2 * Bm[ib, ob + 8]
        C[ic, oc + 4 * i + 1] = a0 * Bm[ib, ob + 1] + a1 * Bm[ib, ob + 5] + a2 * Bm[ib, ob + 9]
        C[ic, oc + 4 * i + 2] = a0 * Bm[ib, ob + 2] + a1 * Bm[ib, ob + 6] + a2 * Bm[ib, ob + 10]
        C[ic, oc + 4 * i + 3] = (
            a0 * Bm[ib, ob + 3] + a1 * Bm[ib, ob + 7] + a2 * Bm[ib, ob + 11] + a3
        )


@njit(cache=True)
def forward_kinematics(full, ji, jf, links, tm):
    """Flat frame poses ``links`` (F, 16) of one full configuration (frame 0 = root).

    The table is the compact one :class:`._fast.FastPath` builds: one row per
    joint that moves with the group, from its parent frame through a constant
    transform (the joint origin, the fixed joints above it, and a rotation taking
    the joint axis to z), so revolute and prismatic joints act about or along z.
    ``tm`` (2, 16) is scratch.
    """
    for f in range(links.shape[0]):
        links[f, 12], links[f, 13], links[f, 14], links[f, 15] = 0.0, 0.0, 0.0, 1.0
    links[0, 0], links[0, 1], links[0, 2], links[0, 3] = 1.0, 0.0, 0.0, 0.0
    links[0, 4], links[0, 5], links[0, 6], links[0, 7] = 0.0, 1.0, 0.0, 0.0
    links[0, 8], links[0, 9], links[0, 10], links[0, 11] = 0.0, 0.0, 1.0, 0.0
    for j in range(ji.shape[0]):
        parent, child, kind, col = ji[j, 0], ji[j, 1], ji[j, 2], ji[j, 3]
        _aff(links, parent, 0, jf, j, JF_ORIG, tm, 0, 0)
        if kind == J_ROT:  # about z: T · Rz(angle)
            ang = jf[j, JF_MULT] * full[col] + jf[j, JF_OFF]
            sn, cs = np.sin(ang), np.cos(ang)
            for i in range(3):
                x, y = tm[0, 4 * i], tm[0, 4 * i + 1]
                links[child, 4 * i] = cs * x + sn * y
                links[child, 4 * i + 1] = cs * y - sn * x
                links[child, 4 * i + 2] = tm[0, 4 * i + 2]
                links[child, 4 * i + 3] = tm[0, 4 * i + 3]
        elif kind == J_PRISM:  # along z
            v = jf[j, JF_MULT] * full[col] + jf[j, JF_OFF]
            for i in range(3):
                links[child, 4 * i] = tm[0, 4 * i]
                links[child, 4 * i + 1] = tm[0, 4 * i + 1]
                links[child, 4 * i + 2] = tm[0, 4 * i + 2]
                links[child, 4 * i + 3] = tm[0, 4 * i + 3] + v * tm[0, 4 * i + 2]
        else:  # planar, floating: rare, so the general motion matrix
            _motion(jf[j], kind, full, col, tm[1])
            _aff(tm, 0, 0, tm, 1, 0, links, child, 0)


@njit(cache=True, inline="always")
def _place(P, ip, X, ix, ox, out, io):
    """out[io, :3] = P[ip] · X[ix, ox:ox+3] for a flat 4x4 pose row and a point."""
    x0, x1, x2 = X[ix, ox], X[ix, ox + 1], X[ix, ox + 2]
    for i in range(3):
        r = 4 * i
        out[io, i] = P[ip, r] * x0 + P[ip, r + 1] * x1 + P[ip, r + 2] * x2 + P[ip, r + 3]


@njit(cache=True, inline="always")
def _pose_shapes(md, wk, pose):
    """World poses (flat 4x4, ``pose`` (G, 16)) and bounding-sphere centres of every shape."""
    gi, gf, gc, links, placed = md.gi, md.gf, wk.gc, wk.links, wk.placed
    for g in range(gi.shape[0]):
        _aff(links, gi[g, 0], 0, gf, g, GF_LOCAL, pose, g, 0)
        pose[g, 12], pose[g, 13], pose[g, 14], pose[g, 15] = 0.0, 0.0, 0.0, 1.0
        _place(pose, g, gf, g, GF_BC, gc, g)
        placed[g] = False


@njit(cache=True, inline="always")
def _sd(x0, x1, x2, of, k):
    """Signed distance from a world point to obstacle k (AABB kinds: a lower bound)."""
    kind = int(of[k, OF_KIND])
    if kind >= O_AABB:
        qx = max(of[k, OF_LO] - x0, x0 - of[k, OF_HI])
        qy = max(of[k, OF_LO + 1] - x1, x1 - of[k, OF_HI + 1])
        qz = max(of[k, OF_LO + 2] - x2, x2 - of[k, OF_HI + 2])
        ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
        return np.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)
    x = of[k, 0] * x0 + of[k, 1] * x1 + of[k, 2] * x2 + of[k, 3]
    y = of[k, 4] * x0 + of[k, 5] * x1 + of[k, 6] * x2 + of[k, 7]
    z = of[k, 8] * x0 + of[k, 9] * x1 + of[k, 10] * x2 + of[k, 11]
    if kind == O_SPHERE:
        return np.sqrt(x * x + y * y + z * z) - of[k, OF_PAR]
    if kind == O_BOX:
        qx = abs(x) - of[k, OF_PAR]
        qy = abs(y) - of[k, OF_PAR + 1]
        qz = abs(z) - of[k, OF_PAR + 2]
        ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
        return np.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)
    if kind == O_CYLINDER:
        dr = np.sqrt(x * x + y * y) - of[k, OF_PAR]
        dz = abs(z) - of[k, OF_PAR + 1]
        odr, odz = max(dr, 0.0), max(dz, 0.0)
        return np.sqrt(odr * odr + odz * odz) + min(max(dr, dz), 0.0)
    zc = min(max(z, -of[k, OF_PAR + 1]), of[k, OF_PAR + 1])  # capsule
    return np.sqrt(x * x + y * y + (z - zc) * (z - zc)) - of[k, OF_PAR]


@njit(cache=True, inline="always")
def _far(x0, x1, x2, of, k, r):
    """Whether ``_sd(x, of, k) > r`` (r >= 0) provably holds, decided on squared
    distances where that saves the square root (AABB, box, sphere). The squared
    test asks for a relative 1e-9 more than r², so rounding can only make it say
    no -- and a no sends the pair on to the finer tests, never to a wrong verdict."""
    kind = int(of[k, OF_KIND])
    if kind >= O_AABB:
        ox = max(of[k, OF_LO] - x0, x0 - of[k, OF_HI], 0.0)
        oy = max(of[k, OF_LO + 1] - x1, x1 - of[k, OF_HI + 1], 0.0)
        oz = max(of[k, OF_LO + 2] - x2, x2 - of[k, OF_HI + 2], 0.0)
        return ox * ox + oy * oy + oz * oz > r * r * (1.0 + 1e-9)
    x = of[k, 0] * x0 + of[k, 1] * x1 + of[k, 2] * x2 + of[k, 3]
    y = of[k, 4] * x0 + of[k, 5] * x1 + of[k, 6] * x2 + of[k, 7]
    z = of[k, 8] * x0 + of[k, 9] * x1 + of[k, 10] * x2 + of[k, 11]
    if kind == O_BOX:
        ox = max(abs(x) - of[k, OF_PAR], 0.0)
        oy = max(abs(y) - of[k, OF_PAR + 1], 0.0)
        oz = max(abs(z) - of[k, OF_PAR + 2], 0.0)
        return ox * ox + oy * oy + oz * oz > r * r * (1.0 + 1e-9)
    if kind == O_SPHERE:
        rs = r + of[k, OF_PAR]
        return x * x + y * y + z * z > rs * rs * (1.0 + 1e-9)
    return _sd(x0, x1, x2, of, k) > r


@njit(cache=True, inline="always")
def _dist(A, ia, Bm, ib):
    """Distance between the points A[ia, :3] and Bm[ib, :3]."""
    dx, dy, dz = A[ia, 0] - Bm[ib, 0], A[ia, 1] - Bm[ib, 1], A[ia, 2] - Bm[ib, 2]
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def _quat_trans(pose, qts):
    """FCL's placement of every shape: quaternion (w, x, y, z) then translation,
    from the flat poses ``pose`` (G, 16) into ``qts`` (G, 7)."""
    for g in range(pose.shape[0]):
        m00, m01, m02 = pose[g, 0], pose[g, 1], pose[g, 2]
        m10, m11, m12 = pose[g, 4], pose[g, 5], pose[g, 6]
        m20, m21, m22 = pose[g, 8], pose[g, 9], pose[g, 10]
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
        qts[g, 0], qts[g, 1], qts[g, 2], qts[g, 3] = w, x, y, z
        qts[g, 4], qts[g, 5], qts[g, 6] = pose[g, 3], pose[g, 7], pose[g, 11]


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


@njit(cache=True, fastmath={"nnan", "nsz"})
def _max_projection(vt, v0, v1, lx, ly, lz):
    """max over i in [v0, v1) of vt[:, i] · l (vertices are finite: no NaN to keep)."""
    best = -np.inf
    for i in range(v0, v1):
        best = max(best, vt[0, i] * lx + vt[1, i] * ly + vt[2, i] * lz)
    return best


@njit(cache=True, inline="always")
def _support(kind, vt, v0, v1, P, ip, par, ir, dx, dy, dz, out, io):
    """Support point of a placed convex part in direction d, into ``out[io]``.

    kind P_VERTS: hull of the vertices ``vt[:, v0:v1]`` (rows x, y, z; shape frame)
    placed by the flat pose ``P[ip]``; P_SPHERE/P_BOX/P_CAPSULE/P_CYLINDER: the
    primitive with parameters ``par[ir]`` (radius; half extents; radius, half
    length) placed by ``P[ip]``.
    """
    # direction in the part's frame: Rᵀ d
    lx = P[ip, 0] * dx + P[ip, 4] * dy + P[ip, 8] * dz
    ly = P[ip, 1] * dx + P[ip, 5] * dy + P[ip, 9] * dz
    lz = P[ip, 2] * dx + P[ip, 6] * dy + P[ip, 10] * dz
    px = py = pz = 0.0
    if kind == P_VERTS:
        # the largest projection first (a branch-free max over rows: vectorised),
        # then the first vertex reaching it -- the same products, so the same bits
        best = _max_projection(vt, v0, v1, lx, ly, lz)
        found = False
        for i in range(v0, v1):
            if vt[0, i] * lx + vt[1, i] * ly + vt[2, i] * lz >= best:
                px, py, pz = vt[0, i], vt[1, i], vt[2, i]
                found = True
                break
        if not found:  # only if the two computations rounded apart: the plain search
            best = -np.inf
            for i in range(v0, v1):
                d = vt[0, i] * lx + vt[1, i] * ly + vt[2, i] * lz
                if d > best:
                    best = d
                    px, py, pz = vt[0, i], vt[1, i], vt[2, i]
    elif kind == P_BOX:
        px = par[ir, 0] if lx >= 0 else -par[ir, 0]
        py = par[ir, 1] if ly >= 0 else -par[ir, 1]
        pz = par[ir, 2] if lz >= 0 else -par[ir, 2]
    else:
        n = np.sqrt(lx * lx + ly * ly + lz * lz)
        r0 = par[ir, 0]
        if kind == P_SPHERE:
            if n > 0:
                px, py, pz = r0 * lx / n, r0 * ly / n, r0 * lz / n
        elif kind == P_CAPSULE:
            pz = par[ir, 1] if lz >= 0 else -par[ir, 1]
            if n > 0:
                px, py, pz = r0 * lx / n, r0 * ly / n, pz + r0 * lz / n
        else:  # cylinder: axial end plus the rim in the radial direction
            pz = par[ir, 1] if lz >= 0 else -par[ir, 1]
            r = np.sqrt(lx * lx + ly * ly)
            if r > 0:
                px, py = r0 * lx / r, r0 * ly / r
    out[io, 0] = P[ip, 0] * px + P[ip, 1] * py + P[ip, 2] * pz + P[ip, 3]
    out[io, 1] = P[ip, 4] * px + P[ip, 5] * py + P[ip, 6] * pz + P[ip, 7]
    out[io, 2] = P[ip, 8] * px + P[ip, 9] * py + P[ip, 10] * pz + P[ip, 11]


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
def _closest_on_simplex(W, k):
    """Closest point to the origin on the hull of W[:k] (k <= 4), by trying every
    vertex, edge and face, into ``W[4]``; W[:k] is reduced to the supporting
    sub-simplex. Returns the new k, or 0 when the origin is inside the tetrahedron."""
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
    W[4, 0], W[4, 1], W[4, 2] = bx, by, bz
    n = 0
    for i in range(k):
        if mask & (1 << i):
            W[n, 0], W[n, 1], W[n, 2] = W[i, 0], W[i, 1], W[i, 2]
            n += 1
    return n


@njit(cache=True)
def separation_gap(
    ka, vt, a0, a1, PA, ia, para, ra, kb, b0, b1, PB, ib, parb, rb, ca, cb, target, gw, gd, di
):
    """A lower bound (m) on the distance between two placed convex parts (GJK).

    Part A: kind ``ka``, vertices ``vt[:, a0:a1]`` (P_VERTS), pose ``PA[ia]``,
    parameters ``para[ra]``; part B likewise. ``ca``, ``cb`` are world points
    (3-tuples) inside the parts (their centres), which seed the direction;
    ``gw`` (7, 3) is scratch (simplex, direction, support points). ``gd[di]`` is
    this pair's last direction (zero: none yet): with ``di >= 0`` the search
    starts there and leaves its own last direction there. Nearby states of an
    edge have nearly the same one, so GJK then needs a step or two (measured:
    1.3 iterations instead of 1.9); unrelated states (a batch of random states)
    do better from the centres (3.9 iterations instead of 2.9), so they pass
    ``di = -1``. Any direction gives a valid bound, so a stale one can cost
    steps, never a wrong proof.

    It stops as soon as the bound exceeds ``target`` (FREE_MARGIN: a separation
    proof), or when GJK converges or runs out of steps; the result is positive
    and above FREE_MARGIN only when the parts are provably that far apart,
    otherwise the best bound found (possibly negative).
    """
    v0 = v1 = v2 = 0.0
    if di >= 0:
        v0, v1, v2 = gd[di, 0], gd[di, 1], gd[di, 2]
    if v0 * v0 + v1 * v1 + v2 * v2 < 1e-24:
        v0, v1, v2 = ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]
        if v0 == 0 and v1 == 0 and v2 == 0:
            v0 = 1.0
    k = 0
    best = -np.inf
    for _ in range(GJK_ITERATIONS):
        nv = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        if nv < 1e-12:
            return best
        # w = support of A − B in direction −v
        _support(ka, vt, a0, a1, PA, ia, para, ra, -v0, -v1, -v2, gw, 5)
        _support(kb, vt, b0, b1, PB, ib, parb, rb, v0, v1, v2, gw, 6)
        w0, w1, w2 = gw[5, 0] - gw[6, 0], gw[5, 1] - gw[6, 1], gw[5, 2] - gw[6, 2]
        gap = (w0 * v0 + w1 * v1 + w2 * v2) / nv
        if gap > best:
            best = gap
        if best > target or nv - gap < 1e-9 * max(nv, 1.0):  # proof, or converged
            if di >= 0:
                gd[di, 0], gd[di, 1], gd[di, 2] = v0, v1, v2
            return best
        gw[k, 0], gw[k, 1], gw[k, 2] = w0, w1, w2
        k += 1
        k = _closest_on_simplex(gw, k)
        if k == 0:
            return -1.0  # overlapping hulls
        v0, v1, v2 = gw[4, 0], gw[4, 1], gw[4, 2]
    if di >= 0:
        gd[di, 0], gd[di, 1], gd[di, 2] = v0, v1, v2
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


# The gap helpers are compiled once each and take arrays (numba's inlining re-types
# every inlined copy: inlining them into every call site cost a third more compile
# time); the thin wrappers below unpack the bundles at the call sites.


@njit(cache=True)
def _outer_gap_obstacle_arrays(starts, so, oc, of, g, k):
    """Lower bound on the gap between shape g's outer spheres and obstacle k."""
    best = np.inf
    for q in range(starts[0, g], starts[0, g + 1]):
        d = _sd(oc[q, 0], oc[q, 1], oc[q, 2], of, k) - so[q, 3]
        if d < best:
            best = d
    return best


@njit(cache=True)
def _outer_gap_pair_arrays(starts, so, oc, gc, gf, a, b):
    """Lower bound on the gap between the outer spheres of shapes a and b."""
    best = np.inf
    rb = gf[b, GF_BR]
    for qa in range(starts[0, a], starts[0, a + 1]):
        if _dist(oc, qa, gc, b) - so[qa, 3] - rb >= best:
            continue
        for qb in range(starts[0, b], starts[0, b + 1]):
            d = _dist(oc, qa, oc, qb) - so[qa, 3] - so[qb, 3]
            if d < best:
                best = d
    return best


@njit(cache=True)
def _parts_gap_obstacle_arrays(
    pstart, pk, pv, pvt, ppar, pcp, pcw, of, opk, opose, opar, gw, gd, pose, g, k, target, warm
):
    """A lower bound on the gap between shape g's convex parts and obstacle k (GJK
    warm-started from the pair's last direction if ``warm``)."""
    M = of.shape[0]
    best = np.inf
    centre = (opose[k, 3], opose[k, 7], opose[k, 11])
    for r in range(pstart[g], pstart[g + 1]):
        coarse = _sd(pcw[r, 0], pcw[r, 1], pcw[r, 2], of, k) - pcp[r, 3]
        if coarse > target:
            if coarse < best:
                best = coarse
            continue
        gap = separation_gap(
            pk[r], pvt, pv[r, 0], pv[r, 1], pose, g, ppar, r, opk[k], 0, 0, opose, k, opar, k,
            (pcw[r, 0], pcw[r, 1], pcw[r, 2]), centre, target, gw, gd, r * M + k if warm else -1,
        )  # fmt: skip
        gap = max(gap, coarse)
        if gap < best:
            best = gap
        if best <= FREE_MARGIN:
            return best
    return best


@njit(cache=True)
def _parts_gap_pair_arrays(
    pstart, pk, pv, pvt, ppar, pcp, pcw, gw, gd, pose, M, a, b, target, warm
):
    """A lower bound on the gap between the convex parts of shapes a and b (GJK
    warm-started from the pair's last direction if ``warm``)."""
    R = pk.shape[0]
    base = R * M  # after the (part, obstacle) rows of gd
    best = np.inf
    for ra in range(pstart[a], pstart[a + 1]):
        for rb in range(pstart[b], pstart[b + 1]):
            coarse = _dist(pcw, ra, pcw, rb) - pcp[ra, 3] - pcp[rb, 3]
            if coarse > target:
                if coarse < best:
                    best = coarse
                continue
            gap = separation_gap(
                pk[ra], pvt, pv[ra, 0], pv[ra, 1], pose, a, ppar, ra,
                pk[rb], pv[rb, 0], pv[rb, 1], pose, b, ppar, rb,
                (pcw[ra, 0], pcw[ra, 1], pcw[ra, 2]), (pcw[rb, 0], pcw[rb, 1], pcw[rb, 2]),
                target, gw, gd, base + ra * R + rb if warm else -1,
            )  # fmt: skip
            gap = max(gap, coarse)
            if gap < best:
                best = gap
            if best <= FREE_MARGIN:
                return best
    return best


@njit(cache=True, inline="always")
def _outer_gap_obstacle(md, wk, g, k):
    return _outer_gap_obstacle_arrays(md.starts, md.so, wk.oc, md.of, g, k)


@njit(cache=True, inline="always")
def _outer_gap_pair(md, wk, a, b):
    return _outer_gap_pair_arrays(md.starts, md.so, wk.oc, wk.gc, md.gf, a, b)


@njit(cache=True, inline="always")
def _parts_gap_obstacle(md, wk, pose, g, k, target, warm):
    return _parts_gap_obstacle_arrays(
        md.pstart, md.pk, md.pv, md.pvt, md.ppar, md.pcp, wk.pcw, md.of, md.opk, md.opose,
        md.opar, wk.gw, wk.gd, pose, g, k, target, warm,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _parts_gap_pair(md, wk, pose, a, b, target, warm):
    return _parts_gap_pair_arrays(
        md.pstart, md.pk, md.pv, md.pvt, md.ppar, md.pcp, wk.pcw, wk.gw, wk.gd, pose,
        md.of.shape[0], a, b, target, warm,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _place_once(md, wk, pose, g):
    """World centres of shape g's outer and inner spheres and convex parts (once)."""
    if not wk.placed[g]:
        starts, oc, ic, pcw = md.starts, wk.oc, wk.ic, wk.pcw
        so, si, pcp = md.so, md.si, md.pcp
        for q in range(starts[0, g], starts[0, g + 1]):
            _place(pose, g, so, q, 0, oc, q)
        for q in range(starts[1, g], starts[1, g + 1]):
            _place(pose, g, si, q, 0, ic, q)
        for r in range(md.pstart[g], md.pstart[g + 1]):
            _place(pose, g, pcp, r, 0, pcw, r)
        wk.placed[g] = True


# -- point clouds and octomaps ------------------------------------------------------------
#
# A cloud is one obstacle row (kind O_CLOUD, its index in OF_PAR) whose elements --
# spheres of the padded radius, or the octomap's boxes of the padded half edge, axis-
# aligned in the cloud's frame -- sit in a dense grid (see collision/_cloud.py): per cell
# a CSR range of element centres and the distance to the nearest occupied cell. A ball
# is first bounded by one look-up (the cell's distance, or the distance to the centres'
# box, less the elements' bounding radius), and only near the elements are the elements
# of the cells it reaches visited. Cells along z are consecutive, so each (i, j) column
# of cells is one range of elements.


@njit(cache=True, inline="always")
def _local(of, k, x0, x1, x2):
    """A world point in obstacle k's frame (its inverse pose, OF_INV)."""
    return (
        of[k, 0] * x0 + of[k, 1] * x1 + of[k, 2] * x2 + of[k, 3],
        of[k, 4] * x0 + of[k, 5] * x1 + of[k, 6] * x2 + of[k, 7],
        of[k, 8] * x0 + of[k, 9] * x1 + of[k, 10] * x2 + of[k, 11],
    )


@njit(cache=True, inline="always")
def _cloud_bound(clf, cli, cld, c, x, y, z):
    """A lower bound (m, >= 0) on the distance from the local point to every element
    centre of cloud c: the distance to the centres' box; from the point's cell, the
    distance to the nearest occupied cell, and the distance from the cell's centre to
    the nearest element centre less the point's distance to that centre (``cld``
    holds both per cell, (2 · cells,)).

    The hottest helper of a cloud check (a third of an edge check's time on the
    planner's edges near the surfaces): inlined (no call, no reference counts), and a
    square root is taken only where its term can raise the bound."""
    ox = max(clf[c, CLF_LO] - x, x - clf[c, CLF_HI], 0.0)
    oy = max(clf[c, CLF_LO + 1] - y, y - clf[c, CLF_HI + 1], 0.0)
    oz = max(clf[c, CLF_LO + 2] - z, z - clf[c, CLF_HI + 2], 0.0)
    o2 = ox * ox + oy * oy + oz * oz
    best = np.sqrt(o2) if o2 > 0.0 else 0.0  # inside the centres' box: 0
    h, inv = clf[c, CLF_H], clf[c, CLF_INV]
    fx = (x - clf[c, CLF_O]) * inv
    fy = (y - clf[c, CLF_O + 1]) * inv
    fz = (z - clf[c, CLF_O + 2]) * inv
    nx, ny, nz = cli[c, CLI_NX], cli[c, CLI_NY], cli[c, CLI_NZ]
    if fx >= 0.0 and fx < nx and fy >= 0.0 and fy < ny and fz >= 0.0 and fz < nz:
        ix, iy, iz = int(fx), int(fy), int(fz)
        cell = cli[c, CLI_DOFF] + 2 * ((ix * ny + iy) * nz + iz)
        d = cld[cell]
        if d > best:
            best = d
        cd = cld[cell + 1]
        if cd > best:  # else cd - |x - centre| cannot exceed best
            ex = x - (clf[c, CLF_O] + (ix + 0.5) * h)
            ey = y - (clf[c, CLF_O + 1] + (iy + 0.5) * h)
            ez = z - (clf[c, CLF_O + 2] + (iz + 0.5) * h)
            d = cd - np.sqrt(ex * ex + ey * ey + ez * ez)
            if d > best:
                best = d
    return best


@njit(cache=True, inline="always")
def _cell_range(o, inv, n, x, r):
    """Cells [a, b] of an axis (n cells, origin o) that [x - r, x + r] meets; a > b: none."""
    f0 = (x - r - o) * inv
    f1 = (x + r - o) * inv
    if not (f1 >= 0.0 and f0 < n):  # NaN: none
        return 1, 0
    return int(max(f0, 0.0)), int(min(f1, n - 1.0))


@njit(cache=True, inline="always")
def _element_gap(dx, dy, dz, d2, s, half, box):
    """Gap between a ball of radius s and an element (sphere of radius half, or the
    axis-aligned box of half edge half) whose centre is (dx, dy, dz) away."""
    if box:
        qx, qy, qz = abs(dx) - half, abs(dy) - half, abs(dz) - half
        ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
        return np.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0) - s
    return np.sqrt(d2) - s - half


@njit(cache=True)
def _cloud_ball(clf, cli, cle, cls, c, x, y, z, s, reach, stop):
    """The smallest gap between the local ball (x, y, z; s) and the elements of cloud c
    whose centres lie within ``s + r_b + reach`` of it, or ``reach`` if smaller (the
    other elements are farther: a lower bound on the ball's gap to the cloud). Returns
    early once the gap is below ``stop``."""
    rb, half = clf[c, CLF_RB], clf[c, CLF_HALF]
    box = cli[c, CLI_KIND] == E_BOX
    R = s + rb + reach
    inv = clf[c, CLF_INV]
    nx, ny, nz = cli[c, CLI_NX], cli[c, CLI_NY], cli[c, CLI_NZ]
    i0, i1 = _cell_range(clf[c, CLF_O], inv, nx, x, R)
    j0, j1 = _cell_range(clf[c, CLF_O + 1], inv, ny, y, R)
    l0, l1 = _cell_range(clf[c, CLF_O + 2], inv, nz, z, R)
    best = reach
    if i0 > i1 or j0 > j1 or l0 > l1:
        return best
    coff = cli[c, CLI_COFF]
    R2 = R * R
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            base = coff + (i * ny + j) * nz
            for e in range(cls[base + l0], cls[base + l1 + 1]):
                dx, dy, dz = x - cle[e, 0], y - cle[e, 1], z - cle[e, 2]
                d2 = dx * dx + dy * dy + dz * dz
                if d2 > R2:
                    continue
                d = _element_gap(dx, dy, dz, d2, s, half, box)
                if d < best:
                    best = d
                    if best < stop:
                        return best
    return best


@njit(cache=True)
def _cloud_outer(starts, so, oc, of, clf, cli, cld, g, k, c):
    """A lower bound on the gap between shape g's outer spheres and cloud row k (its
    cloud c), one grid look-up per sphere (early out below FREE_MARGIN)."""
    rb = clf[c, CLF_RB]
    best = np.inf
    for q in range(starts[0, g], starts[0, g + 1]):
        x, y, z = _local(of, k, oc[q, 0], oc[q, 1], oc[q, 2])
        b = _cloud_bound(clf, cli, cld, c, x, y, z) - rb - so[q, 3]
        if b < best:
            best = b
            if best <= FREE_MARGIN:
                return best
    return best


@njit(cache=True)
def _cloud_inner_hit(starts, si, ic, of, clf, cli, cle, cls, cld, g, k, c):
    """Whether an element of cloud c reaches more than HIT_MARGIN into an inner sphere
    (or past a surface point) of shape g: a proven collision."""
    rb = clf[c, CLF_RB]
    for q in range(starts[1, g], starts[1, g + 1]):
        x, y, z = _local(of, k, ic[q, 0], ic[q, 1], ic[q, 2])
        s = si[q, 3]
        if _cloud_bound(clf, cli, cld, c, x, y, z) - rb - s >= -HIT_MARGIN:
            continue
        if _cloud_ball(clf, cli, cle, cls, c, x, y, z, s, 0.0, -HIT_MARGIN) < -HIT_MARGIN:
            return True
    return False


@njit(cache=True)
def _probe_hit(clf, cli, cle, cls, cld, c, x, y, z):
    """Whether the local point (on a robot shape's surface) lies more than HIT_MARGIN
    inside an element of cloud c."""
    rb = clf[c, CLF_RB]
    if _cloud_bound(clf, cli, cld, c, x, y, z) - rb >= -HIT_MARGIN:
        return False
    return _cloud_ball(clf, cli, cle, cls, c, x, y, z, 0.0, 0.0, -HIT_MARGIN) < -HIT_MARGIN


@njit(cache=True, inline="always")
def _xf(m, x, y, z):
    """The flat 3x4 transform ``m`` applied to a point."""
    return (
        m[0] * x + m[1] * y + m[2] * z + m[3],
        m[4] * x + m[5] * y + m[6] * z + m[7],
        m[8] * x + m[9] * y + m[10] * z + m[11],
    )


@njit(cache=True)
def _triangle_d2(px, py, pz, t, i):
    """Squared distance from a point to the triangle ``t[i]`` (three vertices, flat),
    by the closest point's Voronoi region (Ericson, Real-Time Collision Detection,
    5.1.5)."""
    ax, ay, az = t[i, 0], t[i, 1], t[i, 2]
    abx, aby, abz = t[i, 3] - ax, t[i, 4] - ay, t[i, 5] - az
    acx, acy, acz = t[i, 6] - ax, t[i, 7] - ay, t[i, 8] - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return apx * apx + apy * apy + apz * apz
    bpx, bpy, bpz = px - t[i, 3], py - t[i, 4], pz - t[i, 5]
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bpx * bpx + bpy * bpy + bpz * bpz
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        qx, qy, qz = apx - v * abx, apy - v * aby, apz - v * abz
        return qx * qx + qy * qy + qz * qz
    cpx, cpy, cpz = px - t[i, 6], py - t[i, 7], pz - t[i, 8]
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cpx * cpx + cpy * cpy + cpz * cpz
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        qx, qy, qz = apx - w * acx, apy - w * acy, apz - w * acz
        return qx * qx + qy * qy + qz * qz
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        qx = bpx - w * (t[i, 6] - t[i, 3])
        qy = bpy - w * (t[i, 7] - t[i, 4])
        qz = bpz - w * (t[i, 8] - t[i, 5])
        return qx * qx + qy * qy + qz * qz
    den = 1.0 / (va + vb + vc)
    v = vb * den
    w = vc * den
    qx = apx - abx * v - acx * w
    qy = apy - aby * v - acy * w
    qz = apz - abz * v - acz * w
    return qx * qx + qy * qy + qz * qz


@njit(cache=True)
def _cloud_surface(
    starts, so, oc, pose, ss, ssr, sm, smr, sp, spr, ssm, of, clf, cli, cle, cls, cld, pstart,
    pk, pv, pvt, ppar, pcw, clpose, clpar, gw, gd, g, k, c, reach, floor, hits, nhits,
):  # fmt: skip
    """Shape g against cloud row k through its surface cover: ``(status, gap)``.

    Outer spheres, then middle spheres, the grid proves free skip the spheres
    under them. The surface spheres left are bounded by the grid, then by the
    exact gaps of the elements within ``reach`` of them, and their surface points
    are tried for a hit (inside an element by more than HIT_MARGIN: HIT). Then,
    for the surface spheres an element comes closer to than FREE_MARGIN (marked
    in ``ssm``: surface rows, then middle rows), GJK between those elements and
    the sphere's convex part: an element it cannot separate makes the pair
    UNSURE and, with ``nhits[0] >= 0``, is listed in ``hits`` as (g, k, element)
    for FCL. ``gap`` is a lower bound on the pair's gap (exact up to ``reach``).

    With ``nhits[0] < 0`` only the gap is wanted (the edge skip's refinement, the
    clearance bound): no surface point is probed and no GJK runs -- a marked
    sphere's bound is its ball gap, which is at most FREE_MARGIN, so GJK could raise
    it by no more than that. Either way a sphere whose grid bound is at least the
    smallest bound found so far (``best``, always above FREE_MARGIN in the first
    pass) is not looked at, and a ball's elements are searched only within
    ``min(reach, best)``: neither can lower the minimum, so the gap is the same.
    A ball's search stops at its first element closer than its grid bound (the
    sphere's bound is then that bound) or, for a gap, than ``floor``: a gap wanted
    only if it beats ``floor`` (the refinement's bound so far; -inf: always) comes
    back as soon as it cannot, as some value <= floor, which the caller's
    ``max(floor, gap)`` ignores."""
    rb, half = clf[c, CLF_RB], clf[c, CLF_HALF]
    box = cli[c, CLI_KIND] == E_BOX
    inv = clf[c, CLF_INV]
    nx, ny, nz = cli[c, CLI_NX], cli[c, CLI_NY], cli[c, CLI_NZ]
    coff = cli[c, CLI_COFF]
    nss = ss.shape[0]
    # shape frame -> cloud frame: of[k] (world -> cloud) after pose[g] (shape -> world)
    m = clpose[1]  # scratch row
    for a in range(3):
        for b in range(4):
            v = of[k, 4 * a] * pose[g, b] + of[k, 4 * a + 1] * pose[g, 4 + b]
            v += of[k, 4 * a + 2] * pose[g, 8 + b]
            if b == 3:
                v += of[k, 4 * a + 3]
            m[4 * a + b] = v
    gap_only = nhits[0] < 0
    best = np.inf
    marked = False
    # best > FREE_MARGIN throughout this pass (it takes bounds > reach >= 2 FREE_MARGIN
    # and the gaps of unmarked spheres, > FREE_MARGIN), so a sphere skipped for
    # ``b >= best`` could neither hit nor be marked
    for q in range(starts[0, g], starts[0, g + 1]):
        x, y, z = _local(of, k, oc[q, 0], oc[q, 1], oc[q, 2])
        b = _cloud_bound(clf, cli, cld, c, x, y, z) - rb - so[q, 3]
        if b > reach or b >= best:  # (a gap wanted: below it, look closer)
            best = min(best, b)
            if best <= floor:
                return FREE, best
            continue
        for w in range(smr[q], smr[q + 1]):
            ssm[nss + w] = False
            x, y, z = _xf(m, sm[w, 0], sm[w, 1], sm[w, 2])
            b = _cloud_bound(clf, cli, cld, c, x, y, z) - rb - sm[w, 3]
            if b > reach or b >= best:
                best = min(best, b)
                if best <= floor:
                    return FREE, best
                continue
            for u in range(ssr[w], ssr[w + 1]):
                ssm[u] = False
                x, y, z = _xf(m, ss[u, 0], ss[u, 1], ss[u, 2])
                s = ss[u, 3]
                bu = _cloud_bound(clf, cli, cld, c, x, y, z) - rb - s
                if bu > reach or bu >= best:
                    best = min(best, bu)
                    if best <= floor:
                        return FREE, best
                    continue
                if ss[u, 8] > 0.5 and not gap_only:  # its surface point inside: a hit
                    lx, ly, lz = _xf(m, ss[u, 5], ss[u, 6], ss[u, 7])
                    if _probe_hit(clf, cli, cle, cls, cld, c, lx, ly, lz):
                        return HIT, -HIT_MARGIN
                # stop below max(bu, ...): the sphere's bound is then bu; a status
                # wants to know only whether an element is within FREE_MARGIN
                stop = max(bu, floor) if gap_only else max(bu, FREE_MARGIN)
                gu = _cloud_ball(clf, cli, cle, cls, c, x, y, z, s, min(reach, best), stop)
                if gu <= FREE_MARGIN and not gap_only:  # its gap from the second pass
                    ssm[u] = True
                    ssm[nss + w] = True
                    marked = True
                else:
                    best = min(best, max(bu, gu))
                    if best <= floor:
                        return FREE, best
    if not marked:
        return FREE, best
    # GJK on the elements closer than FREE_MARGIN to a marked sphere
    for a in range(3):  # an element's world pose: the cloud's rotation, its translation
        for b in range(3):
            clpose[0, 4 * a + b] = clf[c, CLF_ROT + 3 * a + b]
    clpose[0, 12], clpose[0, 13], clpose[0, 14], clpose[0, 15] = 0.0, 0.0, 0.0, 1.0
    clpar[0, 0] = half
    clpar[0, 1] = half if box else 0.0
    clpar[0, 2] = half if box else 0.0
    ekind = P_BOX if box else P_SPHERE
    mi = clpose[2]  # cloud frame -> shape frame: the inverse of m
    for a in range(3):
        for b in range(3):
            mi[4 * a + b] = m[4 * b + a]
        mi[4 * a + 3] = -(m[a] * m[3] + m[4 + a] * m[7] + m[8 + a] * m[11])
    st = FREE
    for q in range(starts[0, g], starts[0, g + 1]):
        for w in range(smr[q], smr[q + 1]):
            if not ssm[nss + w]:
                continue
            ssm[nss + w] = False
            for u in range(ssr[w], ssr[w + 1]):
                if not ssm[u]:
                    continue
                ssm[u] = False
                x, y, z = _xf(m, ss[u, 0], ss[u, 1], ss[u, 2])
                s = ss[u, 3]
                R = s + rb + FREE_MARGIN
                i0, i1 = _cell_range(clf[c, CLF_O], inv, nx, x, R)
                j0, j1 = _cell_range(clf[c, CLF_O + 1], inv, ny, y, R)
                l0, l1 = _cell_range(clf[c, CLF_O + 2], inv, nz, z, R)
                part = pstart[g] + int(ss[u, 4])
                R2 = R * R
                # the elements not visited are more than FREE_MARGIN away (their
                # centres beyond R): reach would overstate the gap of one between
                # FREE_MARGIN and reach, which only the first pass looked at
                gu = FREE_MARGIN
                for i in range(i0, i1 + 1):
                    for j in range(j0, j1 + 1):
                        base = coff + (i * ny + j) * nz
                        for e in range(cls[base + l0], cls[base + l1 + 1]):
                            ex, ey, ez = cle[e, 0], cle[e, 1], cle[e, 2]
                            dx, dy, dz = x - ex, y - ey, z - ez
                            d2 = dx * dx + dy * dy + dz * dz
                            if d2 > R2:
                                continue
                            ge = _element_gap(dx, dy, dz, d2, s, half, box)
                            if ge > FREE_MARGIN:
                                gu = min(gu, ge)
                                continue
                            if not box and spr[u + 1] > spr[u]:
                                # a sphere against the mesh's triangles near it: exact
                                # below half + 2 FREE_MARGIN, which is all that is used
                                # (gu <= FREE_MARGIN here: a larger gt changes nothing)
                                px, py, pz = _xf(mi, ex, ey, ez)
                                lim = half + 2.0 * FREE_MARGIN
                                dmin = lim * lim
                                for t in range(spr[u], spr[u + 1]):
                                    # a piece lies within sp[t, 12] of sp[t, 9:12]: skip
                                    # it if that ball is no nearer than the best so far
                                    cx, cy, cz = px - sp[t, 9], py - sp[t, 10], pz - sp[t, 11]
                                    rr = sp[t, 12] + lim
                                    if cx * cx + cy * cy + cz * cz >= rr * rr:
                                        continue
                                    d2t = _triangle_d2(px, py, pz, sp, t)
                                    if d2t < dmin:
                                        dmin = d2t
                                        lim = np.sqrt(dmin)
                                gt = np.sqrt(dmin) - half
                                if gt < -HIT_MARGIN:
                                    return HIT, -HIT_MARGIN
                                gu = min(gu, max(ge, gt))
                                if gt > FREE_MARGIN:
                                    continue
                                st = UNSURE
                                n = nhits[0]
                                if n < 0:
                                    return st, min(best, gu)
                                if n < CLHIT_CAP:
                                    hits[n, 0], hits[n, 1], hits[n, 2] = g, k, e
                                nhits[0] = n + 1
                                continue
                            wx = clf[c, CLF_ROT] * ex + clf[c, CLF_ROT + 1] * ey
                            wx += clf[c, CLF_ROT + 2] * ez + clf[c, CLF_T]
                            wy = clf[c, CLF_ROT + 3] * ex + clf[c, CLF_ROT + 4] * ey
                            wy += clf[c, CLF_ROT + 5] * ez + clf[c, CLF_T + 1]
                            wz = clf[c, CLF_ROT + 6] * ex + clf[c, CLF_ROT + 7] * ey
                            wz += clf[c, CLF_ROT + 8] * ez + clf[c, CLF_T + 2]
                            clpose[0, 3], clpose[0, 7], clpose[0, 11] = wx, wy, wz
                            gp = separation_gap(
                                pk[part], pvt, pv[part, 0], pv[part, 1], pose, g, ppar, part,
                                ekind, 0, 0, clpose, 0, clpar, 0,
                                (pcw[part, 0], pcw[part, 1], pcw[part, 2]), (wx, wy, wz),
                                FREE_MARGIN, gw, gd, -1,
                            )  # fmt: skip
                            gu = min(gu, max(ge, gp))
                            if gp > FREE_MARGIN:
                                continue
                            st = UNSURE
                            n = nhits[0]
                            if n < 0:
                                return st, min(best, gu)
                            if n < CLHIT_CAP:
                                hits[n, 0], hits[n, 1], hits[n, 2] = g, k, e
                            nhits[0] = n + 1
                best = min(best, gu)
    return st, best


@njit(cache=True, inline="always")
def _cloud_coarse(md, wk, g, k):
    """Level 0 of (shape g, cloud row k): its bounding sphere against the grid."""
    c = int(md.of[k, OF_PAR])
    x, y, z = _local(md.of, k, wk.gc[g, 0], wk.gc[g, 1], wk.gc[g, 2])
    b = _cloud_bound(md.clf, md.cli, md.cld, c, x, y, z)
    return b - md.clf[c, CLF_RB] - md.gf[g, GF_BR]


@njit(cache=True, inline="always")
def _cloud_outer_gap(md, wk, g, k):
    c = int(md.of[k, OF_PAR])
    return _cloud_outer(md.starts, md.so, wk.oc, md.of, md.clf, md.cli, md.cld, g, k, c)


@njit(cache=True, inline="always")
def _cloud_surface_gap(md, wk, pose, g, k, reach, record, floor):
    """:func:`_cloud_surface` for (g, k): ``(status, gap)``; ``record``: list the
    undecided elements (the list was reset by the caller's state); ``floor``: the
    gap is wanted only above it (see there; -inf with ``record``)."""
    c = int(md.of[k, OF_PAR])
    reach = max(min(reach, 3.0 * md.clf[c, CLF_H]), 2.0 * FREE_MARGIN)
    keep = wk.clhitn[0]
    if not record:
        wk.clhitn[0] = -1
    st, gap = _cloud_surface(
        md.starts, md.so, wk.oc, pose, md.ss, md.ssr, md.sm, md.smr, md.sp, md.spr, wk.ssm,
        md.of, md.clf, md.cli, md.cle, md.cls, md.cld, md.pstart, md.pk, md.pv, md.pvt,
        md.ppar, wk.pcw, wk.clpose, wk.clpar, wk.gw, wk.gd, g, k, c, reach, floor, wk.clhit,
        wk.clhitn,
    )  # fmt: skip
    if not record:
        wk.clhitn[0] = keep
    return st, gap


@njit(cache=True, inline="always")
def _cloud_hit(md, wk, g, k):
    c = int(md.of[k, OF_PAR])
    return _cloud_inner_hit(
        md.starts, md.si, wk.ic, md.of, md.clf, md.cli, md.cle, md.cls, md.cld, g, k, c
    )


# -- self-pair gap tables ----------------------------------------------------------------
#
# A self pair whose gap moves with at most two group coordinates (the wrist against
# the hand: the last two joints) has a table over a grid of those coordinates of a
# lower bound on its gap (see :mod:`._pairtable`). The gap changes by at most
# ``Σ r_i |Δq_i|`` (the pair's motion radii ``rp``, as the edge check's skip uses),
# and not at all with the other coordinates, so ``table(nearest grid point) - Σ r_i
# |q_i - g_i|`` is a lower bound at q.


@njit(cache=True, inline="always")
def _grid_index(x, lo, inv, n):
    """The nearest of n grid points ``lo + i·h`` to x (clamped; 0 for NaN)."""
    t = (x - lo) * inv + 0.5
    if not t >= 1.0:
        return 0
    if t >= n:
        return n - 1
    return int(t)


@njit(cache=True, inline="always")
def _table_gap(pt, ptf, pti, q, p):
    """A lower bound on self pair p's gap at group configuration q from its table
    (-inf: no table)."""
    off = pti[p, PTI_OFF]
    if off < 0:
        return -np.inf
    x = q[pti[p, PTI_C0]]
    lo, h = ptf[p, PTF_LO0], ptf[p, PTF_H0]
    i = _grid_index(x, lo, ptf[p, PTF_INV0], pti[p, PTI_N0])
    loss = ptf[p, PTF_R0] * abs(x - (lo + i * h))
    c1 = pti[p, PTI_C1]
    if c1 >= 0:
        n1 = pti[p, PTI_N1]
        y = q[c1]
        lo, h = ptf[p, PTF_LO1], ptf[p, PTF_H1]
        j = _grid_index(y, lo, ptf[p, PTF_INV1], n1)
        loss += ptf[p, PTF_R1] * abs(y - (lo + j * h))
        i = i * n1 + j
    return pt[off + i] - loss


@njit(cache=True)
def pair_tables(q0, F, I, B):
    """Fill the self-pair gap tables (the ``S_PT`` slot) for the grids in ``S_PTI``,
    ``S_PTF``: at every grid point (the other coordinates as in ``q0`` (d,)) the best
    of the pair's lower bounds -- bounding spheres, sphere covers, GJK on the convex
    parts run to convergence -- less 1e-9 m for rounding. Every one of them bounds
    the distance between the pair's meshes or primitives from below, as FCL sees
    them. Uses the kernels' scratch (call it before anything else runs)."""
    md = _model(F, I, B)
    wk = _work(F, I, B)
    q0 = _borrowed(q0)
    pt, ptf, pti, pairs, gf, gc = md.pt, md.ptf, md.pti, md.pairs, md.gf, wk.gc
    full, gidx, q, pose = wk.full, md.gidx, wk.q, wk.pose
    for p in range(pairs.shape[0]):
        off = pti[p, PTI_OFF]
        if off < 0:
            continue
        a, b = pairs[p, 0], pairs[p, 1]
        c0, c1, n0, n1 = pti[p, PTI_C0], pti[p, PTI_C1], pti[p, PTI_N0], pti[p, PTI_N1]
        for i in range(n0):
            for j in range(n1):
                for k in range(q.shape[0]):
                    q[k] = q0[k]
                q[c0] = ptf[p, PTF_LO0] + i * ptf[p, PTF_H0]
                if c1 >= 0:
                    q[c1] = ptf[p, PTF_LO1] + j * ptf[p, PTF_H1]
                for k in range(gidx.shape[0]):
                    full[gidx[k]] = q[k]
                forward_kinematics(full, md.ji, md.jf, wk.links, wk.tm)
                _pose_shapes(md, wk, pose)
                _place_once(md, wk, pose, a)
                _place_once(md, wk, pose, b)
                gap = _dist(gc, a, gc, b) - gf[a, GF_BR] - gf[b, GF_BR]
                gap = max(gap, _outer_gap_pair(md, wk, a, b))
                gap = max(gap, _parts_gap_pair(md, wk, pose, a, b, 1e9, True))
                pt[off + i * n1 + j] = gap - 1e-9
    wk.gd[:, :] = 0.0  # no warm start left behind: built or cached, the same runs follow


@njit(cache=True)
def _eval_state(q, md, wk, pose, wc_row, pc_row, wact, pact, limit):
    """Classify one group configuration ``q``: FREE, HIT or UNSURE (candidate pairs
    flagged in ``wc_row`` (G, M), ``pc_row`` (P,)); shape poses into ``pose`` (G, 16).

    With ``limit == 0`` (classification) that is all. With ``limit > 0`` (the edge
    check, whose per-step motions are in ``wk.dg``, ``wk.dp``), every pair's gap
    gets a lower bound on the way (level 0: bounding spheres, 1: sphere covers,
    2: convex parts), and for a FREE state the pair allowing the fewest steps is
    then refined, level by level, until it is fully refined -- so no pair is
    refined unless it limits the skip. Pairs not marked active (``wact``,
    ``pact``) are known to be free here and are not looked at.

    Returns ``(status, steps)``: steps either side of a FREE state that are
    provably free (0..limit).
    """
    gi, gf, of, skip, pairs, starts, si = md.gi, md.gf, md.of, md.skip, md.pairs, md.starts, md.si
    gc, ic, wgap, wlev, pgap, plev = wk.gc, wk.ic, wk.wgap, wk.wlev, wk.pgap, wk.plev
    G = gi.shape[0]
    M = of.shape[0]
    P = pairs.shape[0]
    gaps = limit > 0
    full, gidx = wk.full, md.gidx
    for k in range(gidx.shape[0]):
        full[gidx[k]] = q[k]
    forward_kinematics(full, md.ji, md.jf, wk.links, wk.tm)
    _pose_shapes(md, wk, pose)
    wk.clhitn[0] = 0  # this state's undecided cloud elements (see _cloud_surface)
    st = FREE
    for g in range(G):
        for k in range(M):
            wc_row[g, k] = False
        if gaps:
            for k in range(M):
                wgap[g, k] = np.inf
                wlev[g, k] = 2
        if st == HIT:
            continue
        br = gf[g, GF_BR]
        gx, gy, gz = gc[g, 0], gc[g, 1], gc[g, 2]
        for k in range(M):
            if skip[g, k] or not wact[g, k]:
                continue
            if of[k, OF_KIND] == O_CLOUD:  # a point cloud or octomap: its grid
                coarse = _cloud_coarse(md, wk, g, k)
                if gaps:
                    wgap[g, k] = coarse
                    wlev[g, k] = 0
                if coarse > FREE_MARGIN:
                    continue
                _place_once(md, wk, pose, g)
                gap = max(coarse, _cloud_outer_gap(md, wk, g, k))
                if gaps:
                    wgap[g, k] = gap
                    wlev[g, k] = 1
                if gap > FREE_MARGIN:
                    continue
                if gi[g, 1] and _cloud_hit(md, wk, g, k):  # inner spheres, probes: cheap
                    st = HIT
                    break
                cst, gp = _cloud_surface_gap(md, wk, pose, g, k, 2.0 * FREE_MARGIN, True, -np.inf)
                if cst == HIT:
                    st = HIT
                    break
                if gaps:  # a bound exact only to 2 FREE_MARGIN: the skip may refine it
                    wgap[g, k] = max(gap, gp)
                    wlev[g, k] = 1
                if cst == FREE:
                    continue
                wc_row[g, k] = True
                st = UNSURE
                continue
            if gaps:
                coarse = _sd(gx, gy, gz, of, k) - br
                wgap[g, k] = coarse
                wlev[g, k] = 0
                if coarse > FREE_MARGIN:
                    continue
            elif _far(gx, gy, gz, of, k, br + FREE_MARGIN):  # no gap wanted: no root
                continue
            else:
                coarse = _sd(gx, gy, gz, of, k) - br
            _place_once(md, wk, pose, g)
            if gi[g, 1] and of[k, OF_KIND] < O_AABB:
                for qq in range(starts[1, g], starts[1, g + 1]):
                    if _sd(ic[qq, 0], ic[qq, 1], ic[qq, 2], of, k) < si[qq, 3] - HIT_MARGIN:
                        st = HIT
                        break
                if st == HIT:
                    break
            gap = max(coarse, _outer_gap_obstacle(md, wk, g, k))
            if gaps:
                wgap[g, k] = gap
                wlev[g, k] = 1
            if gap > FREE_MARGIN:
                continue
            gp = _parts_gap_obstacle(md, wk, pose, g, k, FREE_MARGIN, gaps)
            if gaps:
                wgap[g, k] = max(gap, gp)
                wlev[g, k] = 2
            if gp > FREE_MARGIN:
                continue
            wc_row[g, k] = True
            st = UNSURE
    for p in range(P):
        pc_row[p] = False
        if gaps:
            pgap[p] = np.inf
            plev[p] = 2
        if st == HIT or not pact[p]:
            continue
        a, b = pairs[p, 0], pairs[p, 1]
        if not gaps:  # squared first: most pairs are far apart
            dx, dy, dz = gc[a, 0] - gc[b, 0], gc[a, 1] - gc[b, 1], gc[a, 2] - gc[b, 2]
            rs = gf[a, GF_BR] + gf[b, GF_BR] + FREE_MARGIN
            if dx * dx + dy * dy + dz * dz > rs * rs * (1.0 + 1e-9):
                continue
        coarse = _dist(gc, a, gc, b) - gf[a, GF_BR] - gf[b, GF_BR]
        tg = _table_gap(md.pt, md.ptf, md.pti, q, p)
        if gaps:
            pgap[p] = max(coarse, tg)
            plev[p] = 0 if tg <= coarse else 1  # a table bound: no sphere-cover refinement
        if coarse > FREE_MARGIN or tg > FREE_MARGIN:
            continue
        _place_once(md, wk, pose, a)
        _place_once(md, wk, pose, b)
        if gi[a, 2] and gi[b, 2]:
            for qa in range(starts[1, a], starts[1, a + 1]):
                for qb in range(starts[1, b], starts[1, b + 1]):
                    if _dist(ic, qa, ic, qb) < si[qa, 3] + si[qb, 3] - HIT_MARGIN:
                        st = HIT
                        break
                if st == HIT:
                    break
            if st == HIT:
                continue
        gap = max(coarse, _outer_gap_pair(md, wk, a, b))
        if gaps:
            pgap[p] = gap
            plev[p] = 1
        if gap > FREE_MARGIN:
            continue
        gp = _parts_gap_pair(md, wk, pose, a, b, FREE_MARGIN, gaps)
        if gaps:
            pgap[p] = max(gap, gp)
            plev[p] = 2
        if gp > FREE_MARGIN:
            continue
        pc_row[p] = True
        st = UNSURE
    if st != FREE or not gaps:
        return st, 0
    return FREE, _refine_skip(md, wk, pose, wact, pact, limit)


@njit(cache=True, inline="always")
def _refine_skip(md, wk, pose, wact, pact, limit):
    """The skip of a FREE state: refine the limiting pair until it is refined fully
    (or the budget ends); the steps each pair allows are computed once and updated
    where refined. Returns the steps either side that are provably free.

    Inlined into its one caller, :func:`_eval_state`: a compiled call that passes
    the two bundles copies some sixty array structs and, in the ahead-of-time
    module, makes two reference-count calls per array (measured: 12% of an edge
    check on the planner's edges; the compile time is unchanged)."""
    skip, pairs, dg, dp = md.skip, md.pairs, wk.dg, wk.dp
    wgap, wlev, pgap, plev, wst, pst = wk.wgap, wk.wlev, wk.pgap, wk.plev, wk.wst, wk.pst
    G = md.gi.shape[0]
    M = md.of.shape[0]
    P = pairs.shape[0]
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
    for it in range(REFINE_BUDGET + 1):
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
            return limit
        if it == REFINE_BUDGET:
            return best
        if bw == 1:
            g, k = bg, bk
            if wlev[g, k] >= REFINE_LEVEL:
                return best
            _place_once(md, wk, pose, g)
            if md.of[k, OF_KIND] == O_CLOUD:  # the grid, as far as the next step needs
                if wlev[g, k] == 0:
                    wgap[g, k] = max(wgap[g, k], _cloud_outer_gap(md, wk, g, k))
                    wlev[g, k] = 1
                else:
                    want = (second + 1) * dg[g] + 2.0 * FREE_MARGIN
                    _, gp = _cloud_surface_gap(md, wk, pose, g, k, want, False, wgap[g, k])
                    wgap[g, k] = max(wgap[g, k], gp)
                    wlev[g, k] = 2
            elif wlev[g, k] == 0:
                wgap[g, k] = max(wgap[g, k], _outer_gap_obstacle(md, wk, g, k))
                wlev[g, k] = 1
            else:
                want = (second + 1) * dg[g] + 2.0 * FREE_MARGIN
                wgap[g, k] = max(wgap[g, k], _parts_gap_obstacle(md, wk, pose, g, k, want, True))
                wlev[g, k] = 2
            wst[g, k] = _steps_within(wgap[g, k], dg[g], limit)
        else:
            p = bg
            if plev[p] >= REFINE_LEVEL_SELF:
                return best
            a, b = pairs[p, 0], pairs[p, 1]
            _place_once(md, wk, pose, a)
            _place_once(md, wk, pose, b)
            if plev[p] == 0:
                pgap[p] = max(pgap[p], _outer_gap_pair(md, wk, a, b))
                plev[p] = 1
            else:
                want = (second + 1) * dp[p] + 2.0 * FREE_MARGIN
                pgap[p] = max(pgap[p], _parts_gap_pair(md, wk, pose, a, b, want, True))
                plev[p] = 2
            pst[p] = _steps_within(pgap[p], dp[p], limit)
    return 0  # not reached: the loop returns at it == REFINE_BUDGET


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


# -- entry points: the calls from Python ---------------------------------------------------
# Each builds the Model and Work bundles from the flat buffers (views: no copies, no
# allocation) and runs the kernel body. Classification and single states pass a
# run-time zero as the skip limit, so that _eval_state is compiled once for all.


@njit(cache=True)
def classify(Q, stop_at_hit, F, I, B, status, wc, pc, poses, qts):
    """Classify the N group configurations ``Q`` (N, d) into the caller's buffers.

    ``status`` (>= N,) int8 gets FREE/HIT/UNSURE; for UNSURE states ``wc`` (>= N, G,
    M) and ``pc`` (>= N, P) flag the candidate (shape, obstacle) and self pairs for
    FCL and ``qts`` (>= N, G, 7) holds each shape's quaternion (w, x, y, z) and
    translation; ``poses`` (>= N, G, 16) gets every state's flat shape poses.

    Returns
    -------
    int
        The number of states classified (less than N only when ``stop_at_hit``
        stopped at a HIT, which is then the last classified state).
    """
    md = _model(F, I, B)
    wk = _work(F, I, B)
    Q, status, wc, pc = _borrowed(Q), _borrowed(status), _borrowed(wc), _borrowed(pc)
    poses, qts = _borrowed(poses), _borrowed(qts)
    n = Q.shape[0]
    no_skip = n - n  # a run-time 0 (see above)
    for s in range(n):
        st, _ = _eval_state(Q[s], md, wk, poses[s], wc[s], pc[s], md.wall, md.pall, no_skip)
        status[s] = st
        if st == UNSURE:
            _quat_trans(poses[s], qts[s])
        if st == HIT and stop_at_hit:
            return s + 1
    return n


@njit(cache=True)
def check_state(q, F, I, B):
    """One state, as :func:`classify` decides it, in one compiled call: a ``CHECK_*``
    code -- free, HIT, not finite or out of bounds, or UNSURE (candidate pairs and
    FCL placements in the ``S_WC0``, ``S_PC0``, ``S_QTS0`` slots)."""
    md = _model(F, I, B)
    lo, hi = md.lo, md.hi
    for i in range(q.shape[0]):
        v = q[i]
        if not (np.isfinite(v) and v >= lo[i] and v <= hi[i]):
            return CHECK_OUT
    wk = _work(F, I, B)
    q = _borrowed(q)
    no_skip = q.shape[0] - q.shape[0]
    st, _ = _eval_state(q, md, wk, wk.pose, wk.wc0, wk.pc0, md.wall, md.pall, no_skip)
    if st == HIT:
        return CHECK_HIT
    if st == UNSURE:
        _quat_trans(wk.pose, wk.qts0)
        return CHECK_UNSURE
    return CHECK_FREE


@njit(cache=True)
def check_edge(a, b, resolution, naive, resume, F, I, B, proven):
    """Check the n states k/n (k = 1..n) of the edge a → b, skipping proven-free ones.

    ``n = max(1, ceil(bound / resolution))`` with the global motion bound of
    :func:`edge_bound` (the model's ``radii``), as ``RobotChecker.motion_states``
    has it; it goes to ``counts[3]`` (the ``S_COUNTS`` slot). States are visited
    end first, then in bisection order; the start state a is evaluated for its
    clearance only (it is assumed valid). Returns a ``CHECK_*`` code: free, a HIT,
    out of bounds, or UNSURE -- a state's candidate pairs and FCL placements are in
    the ``S_WC0``, ``S_PC0``, ``S_QTS0`` slots, for FCL to decide. Most UNSURE
    states of an edge are collisions, so the check stops there; if FCL finds the
    state free, call again with ``resume = counts[2]`` to go on (``proven`` (>= n +
    1) keeps what is known between the calls). ``counts[0]`` counts the states
    evaluated. CHECK_GROW: ``proven`` is too short for n + 1 states: grow it and
    call again.

    Edge-level culling: once both ends are evaluated, a pair whose end gaps add
    up to more than n steps of its motion (``g0 + gn > n·δ``) is free at every
    state between -- ``gap(k) >= max(g0 - k·δ, gn - (n - k)·δ)`` -- and is
    marked inactive in ``wact``/``pact`` (which, like ``proven``, persist between
    resumed calls) for the rest of the edge.
    """
    md = _model(F, I, B)
    wk = _work(F, I, B)
    a, b, proven = _borrowed(a), _borrowed(b), _borrowed(proven)
    counts = wk.counts
    angle_mask, pair_with = md.angle, md.pair_with
    bound = edge_bound(a, b, md.radii, angle_mask, pair_with, naive)
    if not np.isfinite(bound) or bound / resolution > 1e9:
        return CHECK_OUT
    n = max(1, int(np.ceil(bound / resolution - 1e-9)))
    counts[3] = n
    if n + 1 > proven.shape[0]:
        return CHECK_GROW
    two_pi = 2.0 * np.pi
    dim = a.shape[0]
    lo, hi = md.lo, md.hi
    d = b - a
    for i in range(dim):
        if angle_mask[i]:
            d[i] = _angle_step(a[i], b[i], naive)
    wact, pact = wk.wact, wk.pact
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
        wact[:, :] = True
        pact[:] = True
    G = md.gi.shape[0]
    M = md.of.shape[0]
    P = md.pairs.shape[0]
    dg, dp, wgap, pgap, wend, pend = wk.dg, wk.dp, wk.wgap, wk.pgap, wk.wend, wk.pend
    _per_step(d, md.rg, pair_with, n, dg)
    _per_step(d, md.rp, pair_with, n, dp)
    q = wk.q
    end_free = False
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
        st, s_ = _eval_state(q, md, wk, wk.pose, wk.wc0, wk.pc0, wact, pact, n)
        counts[0] += 1
        proven[idx] = True
        if step == 0 and st == FREE:
            for g in range(G):
                for k in range(M):
                    wend[g, k] = wgap[g, k]
            for p in range(P):
                pend[p] = pgap[p]
            end_free = True
        elif step == 1 and st == FREE and end_free:
            for g in range(G):
                span = n * dg[g] + 4.0 * FREE_MARGIN
                for k in range(M):
                    if wgap[g, k] + wend[g, k] > span:
                        wact[g, k] = False
            for p in range(P):
                if pgap[p] + pend[p] > n * dp[p] + 4.0 * FREE_MARGIN:
                    pact[p] = False
        if idx != 0:  # the start is assumed valid: only its clearance is used
            if st == HIT:
                return CHECK_HIT
            if st == UNSURE:
                _quat_trans(wk.pose, wk.qts0)
                counts[2] = step + 1
                return CHECK_UNSURE
        for k in range(max(1, idx - s_), min(n, idx + s_) + 1):
            proven[k] = True
    return CHECK_FREE


@njit(cache=True)
def clearance_bound(Q, F, I, B, out, wb, pb):
    """Lower bounds on every state's clearance (m), into ``out`` (>= N,), with the
    bound per (shape, obstacle) pair in ``wb`` (>= N, G, M) and per self pair in
    ``pb`` (>= N, P).

    The smallest gap between any outer sphere and any obstacle (exact signed
    distances; AABB distances for meshes and cones, which are smaller) or
    between the outer spheres of a checked self-collision pair. The shapes lie
    inside their outer spheres, so the true clearance -- to obstacles and
    between checked links -- is at least this. It is negative or zero whenever
    something may touch.
    """
    md = _model(F, I, B)
    wk = _work(F, I, B)
    Q, out, wb, pb = _borrowed(Q), _borrowed(out), _borrowed(wb), _borrowed(pb)
    gf, of, skip, pairs, starts, so = md.gf, md.of, md.skip, md.pairs, md.starts, md.so
    gc, oc, pose = wk.gc, wk.oc, wk.pose
    G = md.gi.shape[0]
    M = of.shape[0]
    P = pairs.shape[0]
    full, gidx = wk.full, md.gidx
    for s in range(Q.shape[0]):
        for k in range(gidx.shape[0]):
            full[gidx[k]] = Q[s, k]
        forward_kinematics(full, md.ji, md.jf, wk.links, wk.tm)
        _pose_shapes(md, wk, pose)
        for g in range(G):
            _place_once(md, wk, pose, g)
        best = np.inf
        for g in range(G):
            for k in range(M):
                wb[s, g, k] = np.inf
                if skip[g, k]:
                    continue
                if of[k, OF_KIND] == O_CLOUD:
                    coarse = _cloud_coarse(md, wk, g, k)
                    if coarse > 0.25:
                        wb[s, g, k] = coarse
                    else:
                        _, gp = _cloud_surface_gap(md, wk, pose, g, k, 0.05, False, -np.inf)
                        wb[s, g, k] = max(coarse, gp)
                else:
                    coarse = _sd(gc[g, 0], gc[g, 1], gc[g, 2], of, k) - gf[g, GF_BR]
                    if coarse > 0.25:  # far: the coarse bound is good enough
                        wb[s, g, k] = coarse
                    else:
                        wb[s, g, k] = _outer_gap_obstacle(md, wk, g, k)
                if wb[s, g, k] < best:
                    best = wb[s, g, k]
        for p in range(P):
            a, b = pairs[p, 0], pairs[p, 1]
            coarse = _dist(gc, a, gc, b) - gf[a, GF_BR] - gf[b, GF_BR]
            if coarse > 0.25:
                pb[s, p] = coarse
            else:
                fine = np.inf
                for qa in range(starts[0, a], starts[0, a + 1]):
                    for qb in range(starts[0, b], starts[0, b + 1]):
                        dd = _dist(oc, qa, oc, qb) - so[qa, 3] - so[qb, 3]
                        if dd < fine:
                            fine = dd
                pb[s, p] = fine
            if pb[s, p] < best:
                best = pb[s, p]
        out[s] = best
