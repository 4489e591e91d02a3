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
def spherical_wrist_path(F, q_ref, c, hand_r, elbow_a, wrist_nf, unwrap):
    """Joints (N, 6) in degrees of flange poses F (N, 4, 4) on one hand/elbow/wrist branch of a spherical-wrist
    arm whose J1 turns about +-Z and J2, J3 about +-X, then made continuous along the path from ``q_ref`` (deg)
    on the columns where ``unwrap`` (6,) is true. Unreachable samples have NaN J1-J3 (J4-J6 then solved with
    J1-J3 = 0, as the numpy path does)."""
    n = F.shape[0]
    q = np.empty((n, 6))
    v0, v1, v2, o0, o1, a0, a1, b0, b1 = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]
    base, K, aa, bb, s1, s2, s3, ps1, t2, t3, sigma6 = c[9], c[10], c[11], c[12], c[13], c[14], c[15], c[16], \
        c[17], c[18], c[19]
    B = c[20:29]
    C = c[29:38]
    shoulder_eps, wrist_eps = c[38], c[39]
    q1_ref = (q_ref[0] * DEG2RAD) * s1
    q4_ref = q_ref[3] * DEG2RAD
    nan = math.nan
    for k in range(n):
        r00, r01, r02, px = F[k, 0, 0], F[k, 0, 1], F[k, 0, 2], F[k, 0, 3]
        r10, r11, r12, py = F[k, 1, 0], F[k, 1, 1], F[k, 1, 2], F[k, 1, 3]
        r20, r21, r22, pz = F[k, 2, 0], F[k, 2, 1], F[k, 2, 2], F[k, 2, 3]
        wx = px - (r00 * v0 + r01 * v1 + r02 * v2)
        wy = py - (r10 * v0 + r11 * v1 + r12 * v2)
        wz = pz - (r20 * v0 + r21 * v1 + r22 * v2)
        # arm (J1-J3), as SphericalWristSolver._arm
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
        if above0 != elbow_a:
            th3 = base - ac
            c3, sn3 = math.cos(th3), math.sin(th3)
            th2 = ang_d - math.atan2(a1 + b0 * sn3 + b1 * c3, a0 + b0 * c3 - b1 * sn3)
        if reach:
            g1, g2, g3 = q1 * s1, th2 * s2, th3 * s3
            q[k, 0], q[k, 1], q[k, 2] = g1 * RAD2DEG, g2 * RAD2DEG, g3 * RAD2DEG
            if g1 != g1:
                g1 = 0.0
            if g2 != g2:
                g2 = 0.0
            if g3 != g3:
                g3 = 0.0
        else:
            q[k, 0], q[k, 1], q[k, 2] = nan, nan, nan
            g1, g2, g3 = 0.0, 0.0, 0.0
        # wrist (J4-J6), as the principal-axis branch of SphericalWristSolver._wrist
        e1 = ps1 * g1
        e23 = t2 * g2 + t3 * g3
        cc, ss = math.cos(e1), math.sin(e1)
        x00, x01, x02 = cc * r00 + ss * r10, cc * r01 + ss * r11, cc * r02 + ss * r12
        x10, x11, x12 = cc * r10 - ss * r00, cc * r11 - ss * r01, cc * r12 - ss * r02
        cc, ss = math.cos(e23), math.sin(e23)
        m10, m11, m12 = cc * x10 + ss * r20, cc * x11 + ss * r21, cc * x12 + ss * r22
        m20, m21, m22 = cc * r20 - ss * x10, cc * r21 - ss * x11, cc * r22 - ss * x12
        # MC = M @ (R0^T B), Mp = B^T MC
        mc00 = x00 * C[0] + x01 * C[3] + x02 * C[6]
        mc01 = x00 * C[1] + x01 * C[4] + x02 * C[7]
        mc02 = x00 * C[2] + x01 * C[5] + x02 * C[8]
        mc10 = m10 * C[0] + m11 * C[3] + m12 * C[6]
        mc11 = m10 * C[1] + m11 * C[4] + m12 * C[7]
        mc12 = m10 * C[2] + m11 * C[5] + m12 * C[8]
        mc20 = m20 * C[0] + m21 * C[3] + m22 * C[6]
        mc21 = m20 * C[1] + m21 * C[4] + m22 * C[7]
        mc22 = m20 * C[2] + m21 * C[5] + m22 * C[8]
        p00 = B[0] * mc00 + B[3] * mc10 + B[6] * mc20
        p01 = B[0] * mc01 + B[3] * mc11 + B[6] * mc21
        p02 = B[0] * mc02 + B[3] * mc12 + B[6] * mc22
        p10 = B[1] * mc00 + B[4] * mc10 + B[7] * mc20
        p11 = B[1] * mc01 + B[4] * mc11 + B[7] * mc21
        p12 = B[1] * mc02 + B[4] * mc12 + B[7] * mc22
        p21 = B[2] * mc01 + B[5] * mc11 + B[8] * mc21
        cb = min(max(p11, -1.0), 1.0)
        sb = math.hypot(p01, p21)
        if wrist_nf:
            b = math.atan2(sb, cb)
            a = math.atan2(p01, p21)
            c6 = math.atan2(p10, -p12)
        else:
            b = math.atan2(-sb, cb)
            a = math.atan2(-p01, -p21)
            c6 = math.atan2(-p10, p12)
        if sb < wrist_eps:
            a = q4_ref
            c6 = math.atan2(p02, p00) - q4_ref
        q[k, 3], q[k, 4], q[k, 5] = a * RAD2DEG, b * RAD2DEG, (sigma6 * c6) * RAD2DEG
    # continuity along the path, as unwrap_path (np.unwrap with period 360 on the columns that wrap)
    for j in range(6):
        if not unwrap[j]:
            continue
        prev = q_ref[j]
        corr = 0.0
        for k in range(n):
            v = q[k, j]
            dd = v - prev
            prev = v
            if not abs(dd) < 180.0:
                ddmod = (dd + 180.0) % 360.0 - 180.0
                if ddmod == -180.0 and dd > 0:
                    ddmod = 180.0
                corr += ddmod - dd
            if corr != 0.0:
                q[k, j] = v + corr
    return q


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
