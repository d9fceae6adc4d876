"""Compiled IK kernel (numba): chain FK with its geometric Jacobian, and a
Levenberg–Marquardt solve from one seed.

A *chain* is the list of joints from the root to one link, as flat arrays
(built by :mod:`cspace_ompl.ik._chain`). Step ``k`` applies

.. math:: T \\leftarrow T \\; O_k \\; M_k(q)

exactly as :class:`cspace_ompl.robot.Kinematics` does, with ``M_k`` a rotation
about the axis (revolute/continuous, code 1), a translation along it
(prismatic, 2), an SE(2) motion in the plane normal to it (planar, 3) or an
SE(3) motion (floating, 4); code 0 is a fixed joint. Mimic joints read their
leader's coordinate, ``v = m · q_leader + o``, and add ``m`` times their column
to the leader's column of the Jacobian.

The Jacobian is the geometric one, in the root frame, of the point at the end
of the chain (after ``tool``): a rotation about the unit world axis ``a``
through ``p`` contributes the column ``[a × (p_end − p); a]``, a translation
along ``a`` contributes ``[a; 0]``. Its columns are *tangent* coordinates: one
per scalar joint, ``(x, y, yaw)`` for SE(2) and ``(t, ω)`` for SE(3), where
``ω`` is a rotation in the child frame, retracted as ``q ← q ⊗ exp(ω)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

FIXED, ROTATE, SLIDE, PLANAR, FLOATING = 0, 1, 2, 3, 4
#: Orientation modes: none, the full rotation, all but a rotation about one target axis.
ORI_NONE, ORI_FULL, ORI_AXIS = 0, 1, 2


@njit(cache=True, inline="always")
def _rot(axis, angle):
    x, y, z = axis[0], axis[1], axis[2]
    s, c = math.sin(angle), math.cos(angle)
    v = 1.0 - c
    r = np.empty((3, 3))
    r[0, 0] = c + x * x * v
    r[0, 1] = x * y * v - z * s
    r[0, 2] = x * z * v + y * s
    r[1, 0] = y * x * v + z * s
    r[1, 1] = c + y * y * v
    r[1, 2] = y * z * v - x * s
    r[2, 0] = z * x * v - y * s
    r[2, 1] = z * y * v + x * s
    r[2, 2] = c + z * z * v
    return r


@njit(cache=True, inline="always")
def _mm(a, b):
    """Small dense product ``a @ b`` without BLAS (faster below about 8×8)."""
    n, k = a.shape
    m = b.shape[1]
    out = np.zeros((n, m))
    for i in range(n):
        for p in range(k):
            v = a[i, p]
            if v != 0.0:
                for j in range(m):
                    out[i, j] += v * b[p, j]
    return out


@njit(cache=True, inline="always")
def _mv(a, x):
    """``a[:3, :3] @ x`` for a (≥3, ≥3) array and x (3,)."""
    out = np.empty(3)
    for i in range(3):
        out[i] = a[i, 0] * x[0] + a[i, 1] * x[1] + a[i, 2] * x[2]
    return out


@njit(cache=True)
def _spd_solve(a, b):
    """Solve ``a x = b`` for a symmetric positive definite ``a`` (Cholesky)."""
    n = len(b)
    lo = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = a[i, j]
            for k in range(j):
                s -= lo[i, k] * lo[j, k]
            if i == j:
                lo[i, i] = math.sqrt(max(s, 1e-300))
            else:
                lo[i, j] = s / lo[j, j]
    y = np.empty(n)
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= lo[i, k] * y[k]
        y[i] = s / lo[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= lo[k, i] * x[k]
        x[i] = s / lo[i, i]
    return x


@njit(cache=True, inline="always")
def _quat_matrix(qx, qy, qz, qw):
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    r = np.empty((3, 3))
    r[0, 0] = 1 - 2 * (y * y + z * z)
    r[0, 1] = 2 * (x * y - z * w)
    r[0, 2] = 2 * (x * z + y * w)
    r[1, 0] = 2 * (x * y + z * w)
    r[1, 1] = 1 - 2 * (x * x + z * z)
    r[1, 2] = 2 * (y * z - x * w)
    r[2, 0] = 2 * (x * z - y * w)
    r[2, 1] = 2 * (y * z + x * w)
    r[2, 2] = 1 - 2 * (x * x + y * y)
    return r


@njit(cache=True)
def rotation_log(r):
    """Rotation vector ``ω`` with ``exp([ω]×) = r``, (3, 3) → (3,), stable near 0 and π."""
    w = np.empty(3)
    w[0] = r[2, 1] - r[1, 2]
    w[1] = r[0, 2] - r[2, 0]
    w[2] = r[1, 0] - r[0, 1]
    s = 0.5 * math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    c = 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)
    theta = math.atan2(s, c)
    if theta < 1e-7:
        return 0.5 * w
    if math.pi - theta > 1e-4:
        return (theta / (2.0 * s)) * w
    # Near π the antisymmetric part vanishes: take the axis from the symmetric part.
    i = 0
    if r[1, 1] > r[i, i]:
        i = 1
    if r[2, 2] > r[i, i]:
        i = 2
    a = np.empty(3)
    for k in range(3):
        a[k] = 0.5 * (r[k, i] + r[i, k])
    a[i] = r[i, i] + 1.0
    a /= math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    if a[0] * w[0] + a[1] * w[1] + a[2] * w[2] < 0:
        a = -a
    return theta * a


@njit(cache=True)
def chain_fk_jac(q, jtype, origin, axis, qidx, mult, off, tcol, pframe, tool, ntan):
    """Pose (4, 4) of the chain's end (after ``tool``) and its Jacobian (6, ntan)."""
    t = np.eye(4)
    nk = len(jtype)
    kinds = np.empty(6 * nk + 1, dtype=np.int64)  # 0 translation, 1 rotation
    cols = np.empty(6 * nk + 1, dtype=np.int64)
    scale = np.empty(6 * nk + 1)
    dirs = np.empty((6 * nk + 1, 3))
    pts = np.empty((6 * nk + 1, 3))
    nm = 0
    for k in range(nk):
        t = _mm(t, origin[k])
        jt = jtype[k]
        if jt == FIXED:
            continue
        i0 = qidx[k]
        c0 = tcol[k]
        m = np.eye(4)
        if jt == ROTATE or jt == SLIDE:
            v = mult[k] * q[i0] + off[k]
            a = _mv(t, axis[k])
            if c0 >= 0:
                kinds[nm] = 1 if jt == ROTATE else 0
                cols[nm] = c0
                scale[nm] = mult[k]
                dirs[nm] = a
                pts[nm] = t[:3, 3]
                nm += 1
            if jt == ROTATE:
                m[:3, :3] = _rot(axis[k], v)
            else:
                m[:3, 3] = v * axis[k]
        elif jt == PLANAR:
            f = _mm(t[:3, :3], pframe[k])
            pf = pframe[k]
            loc = pf[:, 0] * q[i0] + pf[:, 1] * q[i0 + 1]
            zr = np.zeros(3)
            zr[2] = 1.0
            m[:3, :3] = _mm(_mm(pf, _rot(zr, q[i0 + 2])), pf.T.copy())
            m[:3, 3] = loc
            if c0 >= 0:
                for j in range(2):
                    kinds[nm] = 0
                    cols[nm] = c0 + j
                    scale[nm] = 1.0
                    dirs[nm] = f[:, j]
                    nm += 1
                kinds[nm] = 1
                cols[nm] = c0 + 2
                scale[nm] = 1.0
                dirs[nm] = f[:, 2]
                pts[nm] = t[:3, 3] + _mv(t, loc)
                nm += 1
        else:  # floating
            m[:3, :3] = _quat_matrix(q[i0 + 3], q[i0 + 4], q[i0 + 5], q[i0 + 6])
            m[0, 3], m[1, 3], m[2, 3] = q[i0], q[i0 + 1], q[i0 + 2]
            if c0 >= 0:
                rc = _mm(t[:3, :3], m[:3, :3])
                pc = t[:3, 3] + _mv(t, m[:3, 3].copy())
                for j in range(3):
                    kinds[nm] = 0
                    cols[nm] = c0 + j
                    scale[nm] = 1.0
                    dirs[nm] = t[:3, j]
                    nm += 1
                for j in range(3):
                    kinds[nm] = 1
                    cols[nm] = c0 + 3 + j
                    scale[nm] = 1.0
                    dirs[nm] = rc[:, j]
                    pts[nm] = pc
                    nm += 1
        t = _mm(t, m)
    t = _mm(t, tool)
    jac = np.zeros((6, ntan))
    pe = t[:3, 3]
    for n in range(nm):
        a = dirs[n]
        s = scale[n]
        c = cols[n]
        if kinds[n] == 0:
            for r in range(3):
                jac[r, c] += s * a[r]
        else:
            d = pe - pts[n]
            jac[0, c] += s * (a[1] * d[2] - a[2] * d[1])
            jac[1, c] += s * (a[2] * d[0] - a[0] * d[2])
            jac[2, c] += s * (a[0] * d[1] - a[1] * d[0])
            for r in range(3):
                jac[3 + r, c] += s * a[r]
    return t, jac


@njit(cache=True)
def _residual(tl, jl, tt, jt, pos_on, ori_mode, free_axis, w_ori):
    """Weighted error ``e`` (6,), its Jacobian (6, n), position error and angle error."""
    n = jl.shape[1]
    e = np.zeros(6)
    jr = np.zeros((6, n))
    ep = 0.0
    eo = 0.0
    if pos_on:
        for r in range(3):
            e[r] = tt[r, 3] - tl[r, 3]
            jr[r] = jl[r] - jt[r]
        ep = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    if ori_mode == ORI_FULL:
        w = rotation_log(_mm(tt[:3, :3], tl[:3, :3].T.copy()))
        eo = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
        for r in range(3):
            e[3 + r] = w_ori * w[r]
            jr[3 + r] = w_ori * (jl[3 + r] - jt[3 + r])
    elif ori_mode == ORI_AXIS:
        zl = tl[:3, free_axis]
        zt = tt[:3, free_axis]
        cr = np.cross(zl, zt)
        sn = math.sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2])
        cs = zl[0] * zt[0] + zl[1] * zt[1] + zl[2] * zt[2]
        eo = math.atan2(sn, cs)
        if sn > 1e-12:
            cr *= eo / sn
        proj = np.eye(3) - np.outer(zl, zl)
        jw = _mm(proj, jl[3:6] - jt[3:6])
        for r in range(3):
            e[3 + r] = w_ori * cr[r]
            jr[3 + r] = w_ori * jw[r]
    return e, jr, ep, eo


@njit(cache=True)
def _retract(q, d, cvec, cquat, cq, ct, lo, hi):
    """``q ⊕ d``: per component, add the tangent steps to its ``cvec`` vector
    coordinates, then (``cquat``) turn the quaternion after them on the right; clamp."""
    out = q.copy()
    for c in range(len(cvec)):
        n = cvec[c]
        for r in range(n):
            out[cq[c] + r] += d[ct[c] + r]
        if cquat[c]:  # the unit quaternion (x, y, z, w) after the vector coordinates
            i, j = cq[c] + n, ct[c] + n
            wx, wy, wz = d[j], d[j + 1], d[j + 2]
            th = math.sqrt(wx * wx + wy * wy + wz * wz)
            if th > 1e-15:
                s = math.sin(0.5 * th) / th
                bx, by, bz, bw = wx * s, wy * s, wz * s, math.cos(0.5 * th)
            else:
                bx, by, bz, bw = 0.5 * wx, 0.5 * wy, 0.5 * wz, 1.0
            ax, ay, az, aw = out[i], out[i + 1], out[i + 2], out[i + 3]
            x = aw * bx + ax * bw + ay * bz - az * by
            y = aw * by - ax * bz + ay * bw + az * bx
            z = aw * bz + ax * by - ay * bx + az * bw
            w = aw * bw - ax * bx - ay * by - az * bz
            nq = math.sqrt(x * x + y * y + z * z + w * w)
            out[i], out[i + 1], out[i + 2], out[i + 3] = x / nq, y / nq, z / nq, w / nq
    for i in range(len(out)):
        if out[i] < lo[i]:
            out[i] = lo[i]
        elif out[i] > hi[i]:
            out[i] = hi[i]
    return out


@njit(cache=True)
def lm_solve(
    q0,
    link_chain,
    frame_chain,
    tool,
    pose,
    ntan,
    cvec,
    cquat,
    cq,
    ct,
    lo,
    hi,
    pos_on,
    ori_mode,
    free_axis,
    w_ori,
    stop_p,
    stop_o,
    max_iter,
    max_step,
):
    """Levenberg–Marquardt from ``q0`` toward ``T_link(q) · tool = T_frame(q) · pose``.

    Each step solves the damped least-squares system

    .. math:: δ = J^T (J J^T + λ I)^{-1} e

    and is kept only if it lowers ``|e|²`` (then ``λ ← λ/3``; otherwise
    ``λ ← 10 λ``). Stops when the position error is at most ``stop_p`` (m) and
    the orientation error at most ``stop_o`` (rad), when ``λ`` exceeds 1e4
    (stalled), or after ``max_iter`` steps.

    Returns
    -------
    q : ndarray, the last accepted configuration (full layout)
    ep, eo : float, its position (m) and orientation (rad) errors
    iters : int
    """
    lj, lo_, la, lq, lm, lf, lc, lp = link_chain
    fj, fo, fa, fq, fm, ff, fc, fp = frame_chain
    q = _retract(q0, np.zeros(ntan), cvec, cquat, cq, ct, lo, hi)
    tl, jl = chain_fk_jac(q, lj, lo_, la, lq, lm, lf, lc, lp, tool, ntan)
    tt, jt = chain_fk_jac(q, fj, fo, fa, fq, fm, ff, fc, fp, pose, ntan)
    e, jr, ep, eo = _residual(tl, jl, tt, jt, pos_on, ori_mode, free_axis, w_ori)
    cost = e @ e
    lam = 1e-3
    it = 0
    while it < max_iter:
        if ep <= stop_p and eo <= stop_o:
            break
        it += 1
        a = _mm(jr, jr.T.copy())
        for r in range(6):
            a[r, r] += lam
        y = _spd_solve(a, e)
        d = np.zeros(ntan)
        for r in range(6):
            for c in range(ntan):
                d[c] += jr[r, c] * y[r]
        nd = math.sqrt(d @ d)
        if nd > max_step:
            d *= max_step / nd
        qn = _retract(q, d, cvec, cquat, cq, ct, lo, hi)
        tl, jl = chain_fk_jac(qn, lj, lo_, la, lq, lm, lf, lc, lp, tool, ntan)
        tt, jt = chain_fk_jac(qn, fj, fo, fa, fq, fm, ff, fc, fp, pose, ntan)
        en, jrn, epn, eon = _residual(tl, jl, tt, jt, pos_on, ori_mode, free_axis, w_ori)
        cn = en @ en
        if cn < cost:
            q, e, jr, ep, eo, cost = qn, en, jrn, epn, eon, cn
            lam = max(lam / 3.0, 1e-9)
        else:
            lam *= 10.0
            if lam > 1e4:
                break
    return q, ep, eo, it


@njit(cache=True)
def group_errors(qg, index, base, link_chain, frame_chain, tool, pose, ntan, pos_on, ori_mode,
                 free_axis):  # fmt: skip
    """Position (m) and orientation (rad) errors of a *group* configuration ``qg``.

    The full configuration is ``base`` with ``qg`` scattered into the columns
    ``index`` (as :meth:`JointGroup.full_from_group`), built here so that a goal
    region's ``distanceGoal`` costs one compiled call: no Python-level copy, no
    clamping, no LM step (the same errors as :func:`lm_solve` with
    ``max_iter = 0`` on a configuration inside its limits).
    """
    q = base.copy()
    for i in range(index.shape[0]):
        q[index[i]] = qg[i]
    lj, lo_, la, lq, lm, lf, lc, lp = link_chain
    fj, fo, fa, fq, fm, ff, fc, fp = frame_chain
    tl, jl = chain_fk_jac(q, lj, lo_, la, lq, lm, lf, lc, lp, tool, ntan)
    tt, jt = chain_fk_jac(q, fj, fo, fa, fq, fm, ff, fc, fp, pose, ntan)
    _, _, ep, eo = _residual(tl, jl, tt, jt, pos_on, ori_mode, free_axis, 1.0)
    return ep, eo


@njit(cache=True)
def path_rows(q, chain, tool, ntan, r_t, free, has_ori, axes, centre, has_pos, f, jout):
    """Rows ``f`` and Jacobian ``jout`` of a path constraint (planning/_constrained.py).

    Orientation (``has_ori``): ``log(R_tᵀ R)`` with Jacobian ``R_tᵀ J_ω`` (``free < 0``),
    or the two components of ``R_tᵀ R e_free`` off the free axis, with Jacobian
    ``−R_tᵀ [R e_free]_× J_ω`` on those rows. Position (``has_pos``): ``u · (p − c)``
    per row ``u`` of ``axes``, Jacobian ``uᵀ J_v``.
    """
    lj, lo, la, lq, lm, lf, lc, lp = chain
    t, jac = chain_fk_jac(q, lj, lo, la, lq, lm, lf, lc, lp, tool, ntan)
    rtt = r_t.T.copy()
    k = 0
    if has_ori:
        r = t[:3, :3].copy()
        jw = jac[3:6].copy()
        if free < 0:
            w = rotation_log(_mm(rtt, r))
            m = _mm(rtt, jw)
            for i in range(3):
                f[k + i] = w[i]
                jout[k + i] = m[i]
            k += 3
        else:
            a = r[:, free].copy()
            loc = _mv(rtt, a)
            skew = np.zeros((3, 3))
            skew[0, 1], skew[0, 2], skew[1, 2] = -a[2], a[1], -a[0]
            skew[1, 0], skew[2, 0], skew[2, 1] = a[2], -a[1], a[0]
            m = _mm(_mm(rtt, skew), jw)
            for i in range(3):
                if i != free:
                    f[k] = loc[i]
                    for c in range(ntan):
                        jout[k, c] = -m[i, c]
                    k += 1
    if has_pos:
        for i in range(axes.shape[0]):
            s = 0.0
            for r_ in range(3):
                s += axes[i, r_] * (t[r_, 3] - centre[r_])
            f[k] = s
            for c in range(ntan):
                v = 0.0
                for r_ in range(3):
                    v += axes[i, r_] * jac[r_, c]
                jout[k, c] = v
            k += 1
    return t


_WARM = False


def warm_up() -> None:
    """Compile (or load from numba's cache) the kernels with the types IK and
    constrained planning use, on a one-joint chain, so that a time-limited caller
    does not pay the first compilation inside its budget."""
    global _WARM
    if _WARM:
        return
    chain = (
        np.ones(1, dtype=np.int64),
        np.eye(4)[None].copy(),
        np.array([[0.0, 0.0, 1.0]]),
        np.zeros(1, dtype=np.int64),
        np.ones(1),
        np.zeros(1),
        np.zeros(1, dtype=np.int64),
        np.eye(3)[None].copy(),
    )
    empty = (
        np.zeros(0, dtype=np.int64),
        np.zeros((0, 4, 4)),
        np.zeros((0, 3)),
        np.zeros(0, dtype=np.int64),
        np.zeros(0),
        np.zeros(0),
        np.zeros(0, dtype=np.int64),
        np.zeros((0, 3, 3)),
    )
    one, zero = np.ones(1, dtype=np.int64), np.zeros(1, dtype=np.int64)
    lm_solve(np.zeros(1), chain, empty, np.eye(4), np.eye(4), 1, one, zero, zero, zero,
             np.full(1, -np.inf), np.full(1, np.inf), True, 1, 0, 0.3, 1e-6, 1e-6, 2,
             0.5)  # fmt: skip
    group_errors(np.zeros(1), np.zeros(1, dtype=np.int64), np.zeros(1), chain, empty, np.eye(4),
                 np.eye(4), 1, True, 1, 0)  # fmt: skip
    f, jac = np.empty(3), np.empty((3, 1))
    path_rows(np.zeros(1), chain, np.eye(4), 1, np.eye(3), -1, True, np.zeros((0, 3)),
              np.zeros(3), False, f, jac)  # fmt: skip
    rotation_log(np.eye(3))
    _WARM = True
