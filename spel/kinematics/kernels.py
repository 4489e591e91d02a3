"""Compiled kinematics kernels (see :mod:`spel.jit`): one loop over samples instead of one numpy call per
operation. Each kernel is the same formulas, in the same order, as the numpy code it stands for
(``SphericalWristSolver._solve_block`` on a path and ``unwrap_path``); tests/test_jit.py holds them equal.

Units as in :mod:`spel.kinematics.ik`: poses in mm, angles computed in radians, joints returned in degrees.
"""
from __future__ import annotations

import math

import numpy as np

from ..jit import kernel

#: np.degrees / np.radians multiply by these (Python's math.degrees divides, which can differ in the last bit)
RAD2DEG = 180.0 / math.pi
DEG2RAD = math.pi / 180.0

#: Layout of the constant vector of :func:`spherical_wrist_path` (built by ``SphericalWristSolver``):
#: v_flange (3), O2 (2), a (2), b (2), base angle, K, a.a, b.b, s1, s2, s3, principal s1, s23 (2), sigma6,
#: B (9, row-major), R0^T B (9, row-major), shoulder eps, wrist eps.
SW_LAYOUT = ("v0", "v1", "v2", "o0", "o1", "a0", "a1", "b0", "b1", "base", "K", "aa", "bb", "s1", "s2", "s3",
             "ps1", "t2", "t3", "sigma6") + tuple(f"B{i}{j}" for i in range(3) for j in range(3)) + \
            tuple(f"C{i}{j}" for i in range(3) for j in range(3)) + ("shoulder_eps", "wrist_eps")


@kernel
def sw_sample(F, k, c, hand_r, elbow_a, wrist_nf, q1_ref, q4_ref, q, row):
    """Joints (deg) of flange pose ``F[k]`` on one hand/elbow/wrist branch of a spherical-wrist arm whose J1
    turns about +-Z and J2, J3 about +-X, written to ``q[row]`` without turns (the formulas of
    ``SphericalWristSolver._arm`` and the principal-axis ``_wrist``; ``q1_ref``, ``q4_ref`` in rad for the
    shoulder and wrist singularities). Unreachable: NaN J1-J3, and J4-J6 solved with J1-J3 = 0."""
    v0, v1, v2, o0, o1, a0, a1, b0, b1 = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]
    base, K, aa, bb, s1, s2, s3, ps1, t2, t3, sigma6 = c[9], c[10], c[11], c[12], c[13], c[14], c[15], c[16], \
        c[17], c[18], c[19]
    shoulder_eps, wrist_eps = c[38], c[39]
    r00, r01, r02, px = F[k, 0, 0], F[k, 0, 1], F[k, 0, 2], F[k, 0, 3]
    r10, r11, r12, py = F[k, 1, 0], F[k, 1, 1], F[k, 1, 2], F[k, 1, 3]
    r20, r21, r22, pz = F[k, 2, 0], F[k, 2, 1], F[k, 2, 2], F[k, 2, 3]
    wx = px - (r00 * v0 + r01 * v1 + r02 * v2)
    wy = py - (r10 * v0 + r11 * v1 + r12 * v2)
    wz = pz - (r20 * v0 + r21 * v1 + r22 * v2)
    # arm (J1-J3)
    rr = math.hypot(wx, wy)
    if hand_r:
        q1 = math.atan2(-wx, wy)
        rho = rr
    else:
        q1 = math.atan2(wx, -wy)
        rho = -rr
    if rr < shoulder_eps:
        q1 = q1_ref
    d0 = rho - o0
    d1 = wz - o1
    cosarg = (((d0 * d0 + d1 * d1) - aa) - bb) / 2.0 / K
    reach = abs(cosarg) <= 1.0 + 1e-12
    ac = math.acos(min(max(cosarg, -1.0), 1.0))
    ang_d = math.atan2(d1, d0)
    th3 = base + ac
    c3, sn3 = math.cos(th3), math.sin(th3)
    th2 = ang_d - math.atan2(a1 + b0 * sn3 + b1 * c3, a0 + b0 * c3 - b1 * sn3)
    c2, sn2 = math.cos(th2), math.sin(th2)
    cross = d0 * (a0 * sn2 + a1 * c2) - d1 * (a0 * c2 - a1 * sn2)
    above0 = (cross if d0 >= 0 else -cross) >= 0
    if above0 != elbow_a:  # the other elbow solution
        th3 = base - ac
        c3, sn3 = math.cos(th3), math.sin(th3)
        th2 = ang_d - math.atan2(a1 + b0 * sn3 + b1 * c3, a0 + b0 * c3 - b1 * sn3)
    if reach:
        g1, g2, g3 = q1 * s1, th2 * s2, th3 * s3
        q[row, 0], q[row, 1], q[row, 2] = g1 * RAD2DEG, g2 * RAD2DEG, g3 * RAD2DEG
        if g1 != g1:
            g1 = 0.0
        if g2 != g2:
            g2 = 0.0
        if g3 != g3:
            g3 = 0.0
    else:
        q[row, 0], q[row, 1], q[row, 2] = math.nan, math.nan, math.nan
        g1, g2, g3 = 0.0, 0.0, 0.0
    # wrist (J4-J6): M = Rw^T R on rows, Mp = B^T M (R0^T B) = Ry(q4) Rx(q5) Ry(sigma q6)
    e1 = ps1 * g1
    e23 = t2 * g2 + t3 * g3
    cc, ss = math.cos(e1), math.sin(e1)
    x00, x01, x02 = cc * r00 + ss * r10, cc * r01 + ss * r11, cc * r02 + ss * r12
    x10, x11, x12 = cc * r10 - ss * r00, cc * r11 - ss * r01, cc * r12 - ss * r02
    cc, ss = math.cos(e23), math.sin(e23)
    m10, m11, m12 = cc * x10 + ss * r20, cc * x11 + ss * r21, cc * x12 + ss * r22
    m20, m21, m22 = cc * r20 - ss * x10, cc * r21 - ss * x11, cc * r22 - ss * x12
    C0, C1, C2, C3, C4, C5, C6, C7, C8 = c[29], c[30], c[31], c[32], c[33], c[34], c[35], c[36], c[37]
    B0, B1, B2, B3, B4, B5, B6, B7, B8 = c[20], c[21], c[22], c[23], c[24], c[25], c[26], c[27], c[28]
    mc00, mc01, mc02 = x00 * C0 + x01 * C3 + x02 * C6, x00 * C1 + x01 * C4 + x02 * C7, x00 * C2 + x01 * C5 + x02 * C8
    mc10, mc11, mc12 = m10 * C0 + m11 * C3 + m12 * C6, m10 * C1 + m11 * C4 + m12 * C7, m10 * C2 + m11 * C5 + m12 * C8
    mc20, mc21, mc22 = m20 * C0 + m21 * C3 + m22 * C6, m20 * C1 + m21 * C4 + m22 * C7, m20 * C2 + m21 * C5 + m22 * C8
    p00 = B0 * mc00 + B3 * mc10 + B6 * mc20
    p01 = B0 * mc01 + B3 * mc11 + B6 * mc21
    p02 = B0 * mc02 + B3 * mc12 + B6 * mc22
    p10 = B1 * mc00 + B4 * mc10 + B7 * mc20
    p11 = B1 * mc01 + B4 * mc11 + B7 * mc21
    p12 = B1 * mc02 + B4 * mc12 + B7 * mc22
    p21 = B2 * mc01 + B5 * mc11 + B8 * mc21
    cb = min(max(p11, -1.0), 1.0)
    sb = math.hypot(p01, p21)  # |sin J5| from the entries it scales
    if wrist_nf:
        b = math.atan2(sb, cb)
        a = math.atan2(p01, p21)
        c6 = math.atan2(p10, -p12)
    else:
        b = math.atan2(-sb, cb)
        a = math.atan2(-p01, -p21)
        c6 = math.atan2(-p10, p12)
    if sb < wrist_eps:  # only J4 + J6 is known: J4 stays where it was
        a = q4_ref
        c6 = math.atan2(p02, p00) - q4_ref
    q[row, 3], q[row, 4], q[row, 5] = a * RAD2DEG, b * RAD2DEG, (sigma6 * c6) * RAD2DEG


@kernel
def spherical_wrist_path(F, q_ref, c, hand_r, elbow_a, wrist_nf, unwrap):
    """Joints (N, 6) in degrees of flange poses F (N, 4, 4) on one branch (:func:`sw_sample`), made continuous
    along the path from ``q_ref`` (deg) on the columns where ``unwrap`` (6,) is true, as ``unwrap_path``
    (np.unwrap with period 360 on the columns that wrap)."""
    n = F.shape[0]
    q = np.empty((n, 6))
    q1_ref = (q_ref[0] * DEG2RAD) * c[13]
    q4_ref = q_ref[3] * DEG2RAD
    for k in range(n):
        sw_sample(F, k, c, hand_r, elbow_a, wrist_nf, q1_ref, q4_ref, q, k)
    for j in range(6):
        if not unwrap[j]:
            continue
        prev = q_ref[j]
        corr = 0.0
        for k in range(n):
            v = q[k, j]
            dd = v - prev
            prev = v
            if not abs(dd) < 180.0:  # (NaN too: it and everything after it stay NaN, as in np.unwrap)
                ddmod = (dd + 180.0) % 360.0 - 180.0
                if ddmod == -180.0 and dd > 0:
                    ddmod = 180.0
                corr += ddmod - dd
            if corr != 0.0:
                q[k, j] = v + corr
    return q


@kernel
def nearest_turn_one(angle, ref, lo, hi):
    """``ik.nearest_turn`` for one value (deg): ``angle + k 360`` nearest to ``ref`` inside [lo, hi]."""
    if angle != angle:
        return angle
    k = np.rint((ref - angle) / 360.0)
    best = angle + 360.0 * k
    for shift in (0.0, 360.0, -360.0, 720.0, -720.0):
        cand = angle + 360.0 * (k + shift / 360.0)
        if (best < lo - 1e-9 or best > hi + 1e-9) and lo - 1e-9 <= cand <= hi + 1e-9:
            best = cand
    return best


@kernel
def turn_with_flag_one(angle, flag, which, lo, hi):
    """``ik.turn_with_flag`` for one value (deg): the first turn of the wrapped angle (k = 0, 1, -1, ... 4, -4)
    whose J4Flag (``which`` 4) or J6Flag (6) is ``flag`` inside [lo, hi], else the first with that flag, else
    NaN."""
    if angle != angle:
        return angle
    base = (angle + 180.0) % 360.0 - 180.0
    first_has = math.nan
    for kk in (0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0, 4.0, -4.0):
        cand = base + 360.0 * kk
        if which == 4:
            f = 1 if abs(cand) > 180.0 else 0
        else:
            f = int(np.ceil(cand / 180.0) - 1) if cand > 0 else int(np.floor(-cand / 180.0))
        if f != flag:
            continue
        if lo - 1e-9 <= cand <= hi + 1e-9:
            return cand
        if first_has != first_has:
            first_has = cand
    return first_has


@kernel
def spherical_wrist_target(T, q_ref, c, hand_r, elbow_a, wrist_nf, j4f, has_j4f, j6f, has_j6f, lo, hi,
                           revolute):
    """Joints (6,) in degrees of one flange pose T (1, 4, 4) on one branch (:func:`sw_sample`), each revolute
    joint on the turn nearest ``q_ref`` inside [lo, hi], J4/J6 on the turn their flag asks when given: as
    ``SphericalWristSolver._solve_one``."""
    q = np.empty((1, 6))
    sw_sample(T, 0, c, hand_r, elbow_a, wrist_nf, (q_ref[0] * DEG2RAD) * c[13], q_ref[3] * DEG2RAD, q, 0)
    out = q[0]
    for j in range(6):
        if j == 3 and has_j4f:
            out[j] = turn_with_flag_one(out[j], j4f, 4, lo[j], hi[j])
        elif j == 5 and has_j6f:
            out[j] = turn_with_flag_one(out[j], j6f, 6, lo[j], hi[j])
        elif revolute[j]:
            out[j] = nearest_turn_one(out[j], q_ref[j], lo[j], hi[j])
    return out


@kernel
def chain_fk(q, scale, Mr, ident, Mt, axes, prismatic, principal, tipR, tipt, mm_per_m):
    """Tool 0 poses (N, 4, 4) in mm of a serial chain for joints q (N, n) in SPEL units, as
    ``RobotModel.fk_batch``: ``scale`` (n,) SPEL -> SI units; per joint the placement rotation ``Mr``
    (n, 3, 3) (skipped where ``ident`` (n,) says it is the identity) and translation ``Mt`` (n, 3) in m in its
    parent, the unit axis ``axes`` (n, 3), and ``principal`` (n,): the index k of an axis that is exactly +-e_k
    (turned as two columns of R) or -1 (Rodrigues); then the tip frame."""
    ns, n = q.shape
    T = np.zeros((ns, 4, 4))
    R = np.empty((3, 3))
    W = np.empty((3, 3))
    for k in range(ns):
        for r in range(3):
            for cidx in range(3):
                R[r, cidx] = 1.0 if r == cidx else 0.0
        p0 = p1 = p2 = 0.0
        for i in range(n):
            t0, t1, t2 = Mt[i, 0], Mt[i, 1], Mt[i, 2]
            p0 += R[0, 0] * t0 + R[0, 1] * t1 + R[0, 2] * t2
            p1 += R[1, 0] * t0 + R[1, 1] * t1 + R[1, 2] * t2
            p2 += R[2, 0] * t0 + R[2, 1] * t1 + R[2, 2] * t2
            if not ident[i]:
                for r in range(3):
                    x0, x1, x2 = R[r, 0], R[r, 1], R[r, 2]
                    for cidx in range(3):
                        W[r, cidx] = x0 * Mr[i, 0, cidx] + x1 * Mr[i, 1, cidx] + x2 * Mr[i, 2, cidx]
                R[:, :] = W
            qi = q[k, i] * scale[i]
            a0, a1, a2 = axes[i, 0], axes[i, 1], axes[i, 2]
            if prismatic[i]:
                p0 += (R[0, 0] * a0 + R[0, 1] * a1 + R[0, 2] * a2) * qi
                p1 += (R[1, 0] * a0 + R[1, 1] * a1 + R[1, 2] * a2) * qi
                p2 += (R[2, 0] * a0 + R[2, 1] * a1 + R[2, 2] * a2) * qi
                continue
            c, sn = math.cos(qi), math.sin(qi)
            pk = principal[i]
            if pk >= 0:  # about +-e_k: columns a, b of R turn
                sn = sn * (a0 + a1 + a2)
                ia, ib = (pk + 1) % 3, (pk + 2) % 3
                for r in range(3):
                    ca, cb = R[r, ia], R[r, ib]
                    R[r, ia] = c * ca + sn * cb
                    R[r, ib] = c * cb - sn * ca
            else:  # R @ (c I + sn [a]x + (1 - c) a a^T)
                v = 1.0 - c
                G00, G01, G02 = c + v * a0 * a0, v * a0 * a1 - sn * a2, v * a0 * a2 + sn * a1
                G10, G11, G12 = v * a1 * a0 + sn * a2, c + v * a1 * a1, v * a1 * a2 - sn * a0
                G20, G21, G22 = v * a2 * a0 - sn * a1, v * a2 * a1 + sn * a0, c + v * a2 * a2
                for r in range(3):
                    x0, x1, x2 = R[r, 0], R[r, 1], R[r, 2]
                    R[r, 0] = x0 * G00 + x1 * G10 + x2 * G20
                    R[r, 1] = x0 * G01 + x1 * G11 + x2 * G21
                    R[r, 2] = x0 * G02 + x1 * G12 + x2 * G22
        t0, t1, t2 = tipt[0], tipt[1], tipt[2]
        p0 += R[0, 0] * t0 + R[0, 1] * t1 + R[0, 2] * t2
        p1 += R[1, 0] * t0 + R[1, 1] * t1 + R[1, 2] * t2
        p2 += R[2, 0] * t0 + R[2, 1] * t1 + R[2, 2] * t2
        for r in range(3):
            x0, x1, x2 = R[r, 0], R[r, 1], R[r, 2]
            for cidx in range(3):
                T[k, r, cidx] = x0 * tipR[0, cidx] + x1 * tipR[1, cidx] + x2 * tipR[2, cidx]
        T[k, 0, 3], T[k, 1, 3], T[k, 2, 3] = p0 * mm_per_m, p1 * mm_per_m, p2 * mm_per_m
        T[k, 3, 3] = 1.0
    return T


def spherical_wrist_constants(solver, shoulder_eps: float, wrist_eps: float) -> np.ndarray:
    """The constant vector (layout ``SW_LAYOUT``) of a ``SphericalWristSolver`` with principal arm axes."""
    A, Bc, K, base, _ = solver._arm_consts
    aa, bb = solver._arm_norms
    ps1, (t2, t3) = solver._principal_arm
    vals = [*solver.v_flange, *solver.O2, *solver.a, *solver.b, base, K, aa, bb, solver.s1, solver.s2, solver.s3,
            ps1, t2, t3, solver.sigma6, *solver.B.ravel(), *solver._R0tB.ravel(), shoulder_eps, wrist_eps]
    out = np.array(vals, dtype=np.float64)
    assert len(out) == len(SW_LAYOUT)
    return out


@kernel
def xyzuvw_of(T, gimbal_eps):
    """(N, 6) X, Y, Z (mm), U, V, W (deg) of poses T (N, 4, 4), as ``frames.xyzuvw_from_pose``: V in
    [-90, 90]; at gimbal lock (|cos V| < ``gimbal_eps``) U = 0 and W carries the rotation; -0.0 becomes 0.0."""
    n = T.shape[0]
    out = np.empty((n, 6))
    for k in range(n):
        out[k, 0], out[k, 1], out[k, 2] = T[k, 0, 3], T[k, 1, 3], T[k, 2, 3]
        v = math.asin(min(max(-T[k, 2, 0], -1.0), 1.0))
        if math.hypot(T[k, 0, 0], T[k, 1, 0]) < gimbal_eps:
            u = 0.0
            w = math.atan2(-T[k, 1, 2], T[k, 1, 1])
        else:
            u = math.atan2(T[k, 1, 0], T[k, 0, 0])
            w = math.atan2(T[k, 2, 1], T[k, 2, 2])
        out[k, 3], out[k, 4], out[k, 5] = u * RAD2DEG + 0.0, v * RAD2DEG + 0.0, w * RAD2DEG + 0.0
    return out
