"""Compiled motion kernels (see :mod:`spel.jit`): time-law sampling and CP pose generation in one loop over
samples. Each is the same formulas, in the same order, as the numpy code it stands for (``Trapezoid.pos`` on
``sample_times``, the PTP interpolation of ``plan_joint_move``, the slerp / ECP / Tool / Base products of a CP
path); tests/test_jit.py holds them equal. Units: mm, s, joints in SPEL+ units, rotations in radians.
"""
from __future__ import annotations

import numpy as np

from ..jit import kernel


@kernel
def trapezoid_samples(n, dt, duration, distance, peak, t_acc, t_cruise, a, d):
    """(t, x): the sample instants k dt (k = 1..n, the last clamped to ``duration``) and the distance covered
    at each, as ``Trapezoid.pos(sample_times(duration, dt))``."""
    t = np.empty(n)
    x = np.empty(n)
    vp, ta, tc = peak, t_acc, t_cruise
    t2 = ta + tc
    for k in range(n):
        tk = min((k + 1) * dt, duration)
        t[k] = tk
        tt = min(max(tk, 0.0), duration)
        if tt < ta:
            s = 0.5 * a * tt * tt
        elif tt < t2:
            s = 0.5 * vp * ta + vp * (tt - ta)
        else:
            td = tt - t2
            s = 0.5 * vp * ta + vp * tc + vp * td - 0.5 * d * td * td
        x[k] = min(s, distance)
    return t, x


@kernel
def ptp_samples(s, q0, q1):
    """Joint samples (N, n) q0 + s (q1 - q0) for fractions s (N,), the last sample exactly q1 (and s[-1] set
    to 1), as ``plan_joint_move``."""
    n = s.shape[0]
    m = q0.shape[0]
    q = np.empty((n, m))
    if n:
        s[n - 1] = 1.0
    for j in range(m):
        dj = q1[j] - q0[j]
        for k in range(n):
            q[k, j] = q0[j] + s[k] * dj
    if n:
        for j in range(m):
            q[n - 1, j] = q1[j]
    return q


@kernel
def cp_poses(P, s, angle, R0, R0K, R0K2, ecp, has_ecp, end, has_end, inv_tool, base, has_base):
    """(tcp, flange): TCP poses (N, 4, 4) in base coordinates and Tool 0 poses in robot coordinates of a CP
    path whose controlled point is at P (N, 3) with the rotation R0 + sin(th) R0K + (1 - cos th) R0K2,
    th = s angle (the slerp of ``frames.Slerp``).

    With an ECP the controlled frame is K_H_T and the TCP is O_H_K = ECP (K_H_T)^-1, the closed-form inverse;
    ``has_end``: the last TCP pose is exactly ``end``; the flange is Base (TCP Tool^-1) (``inv_tool`` given)."""
    n = P.shape[0]
    tcp = np.zeros((n, 4, 4))
    fl = np.zeros((n, 4, 4))
    F = np.zeros((4, 4))
    G = np.zeros((4, 4))
    F[3, 3] = 1.0
    for k in range(n):
        th = s[k] * angle
        sn = np.sin(th)
        cs = 1.0 - np.cos(th)
        for i in range(3):
            for j in range(3):
                F[i, j] = R0[i, j] + sn * R0K[i, j] + cs * R0K2[i, j]
            F[i, 3] = P[k, i]
        if has_end and k == n - 1:
            for i in range(4):
                for j in range(4):
                    tcp[k, i, j] = end[i, j]
        elif has_ecp:  # ECP @ [R^T, -R^T p]
            for i in range(3):
                for j in range(3):
                    G[i, j] = F[j, i]
                G[i, 3] = -(F[0, i] * F[0, 3] + F[1, i] * F[1, 3] + F[2, i] * F[2, 3])
                G[3, i] = 0.0
            G[3, 3] = 1.0
            for i in range(4):
                for j in range(4):
                    tcp[k, i, j] = ecp[i, 0] * G[0, j] + ecp[i, 1] * G[1, j] + ecp[i, 2] * G[2, j] \
                        + ecp[i, 3] * G[3, j]
        else:
            for i in range(4):
                for j in range(4):
                    tcp[k, i, j] = F[i, j]
        for i in range(4):  # TCP @ Tool^-1
            for j in range(4):
                G[i, j] = tcp[k, i, 0] * inv_tool[0, j] + tcp[k, i, 1] * inv_tool[1, j] \
                    + tcp[k, i, 2] * inv_tool[2, j] + tcp[k, i, 3] * inv_tool[3, j]
        if has_base:
            for i in range(4):
                for j in range(4):
                    fl[k, i, j] = base[i, 0] * G[0, j] + base[i, 1] * G[1, j] + base[i, 2] * G[2, j] \
                        + base[i, 3] * G[3, j]
        else:
            for i in range(4):
                for j in range(4):
                    fl[k, i, j] = G[i, j]
    return tcp, fl


@kernel
def joint_path_clear(q, q_start, lo, hi, limit, cp):
    """True when every sample of a joint path (N, n) is inside [lo, hi] (NaN is not) and, on a CP path
    (``cp``), no joint moves more than ``limit`` (n,) from the sample before it (the first from ``q_start``):
    the common case of ``check_joint_path`` in one loop."""
    n, m = q.shape
    for k in range(n):
        for j in range(m):
            v = q[k, j]
            if not (v >= lo[j] and v <= hi[j]):
                return False
            if cp:
                prev = q_start[j] if k == 0 else q[k - 1, j]
                if not abs(v - prev) <= limit[j]:
                    return False
    return True
