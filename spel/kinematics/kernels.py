"""Wrappers of the compiled kinematics kernels (:mod:`spel.native`, csrc/_spel_kernels.c): they allocate the
outputs and call one loop over samples. Each returns None when the kernels are off; the caller then runs its
numpy code, which the kernel follows formula by formula (``RobotModel.fk_batch``,
``SphericalWristSolver._solve_block`` + ``unwrap_path`` on a path, ``SphericalWristSolver._solve_one`` for one
target, ``frames.xyzuvw_from_pose``); tests/test_native.py holds them equal within 1e-9.

Units as in :mod:`spel.kinematics.ik`: poses in mm, joints in degrees (SPEL units), the chain in SI units.
"""
from __future__ import annotations

import numpy as np

from .. import native

#: Layout of the constant vector of the spherical-wrist kernels (built by :func:`spherical_wrist_constants`):
#: v_flange (3), O2 (2), a (2), b (2), base angle, K, a.a, b.b, s1, s2, s3, principal s1, s23 (2), sigma6,
#: B (9, row-major), R0^T B (9, row-major), shoulder eps, wrist eps, reach eps.
SW_LAYOUT = ("v0", "v1", "v2", "o0", "o1", "a0", "a1", "b0", "b1", "base", "K", "aa", "bb", "s1", "s2", "s3",
             "ps1", "t2", "t3", "sigma6") + tuple(f"B{i}{j}" for i in range(3) for j in range(3)) + \
            tuple(f"C{i}{j}" for i in range(3) for j in range(3)) + ("shoulder_eps", "wrist_eps", "reach_eps")


def bitmask(flags) -> int:
    """Bit j set where flags[j] is true."""
    return sum(1 << j for j, f in enumerate(np.asarray(flags, dtype=bool).tolist()) if f)


def spherical_wrist_path(F, q_ref, consts, hand_r: bool, elbow_a: bool, wrist_nf: bool, unwrap_mask: int):
    """Joints (N, 6) in degrees of flange poses F (N, 4, 4) on one hand/elbow/wrist branch of a spherical-wrist
    arm whose J1 turns about +-Z and J2, J3 about +-X, made continuous along the path from ``q_ref`` (deg) on
    the columns in ``unwrap_mask``; unreachable samples have NaN J1-J3. None when the kernels are off."""
    k = native.kernels()
    if k is None:
        return None
    F = np.ascontiguousarray(F, dtype=np.float64)
    out = np.empty((len(F), 6))
    k.sw_path(F, np.ascontiguousarray(q_ref, dtype=np.float64), consts, hand_r, elbow_a, wrist_nf, unwrap_mask, out)
    return out


def spherical_wrist_target(T, q_ref, consts, hand_r: bool, elbow_a: bool, wrist_nf: bool, j4f, j6f, lo, hi,
                           revolute_mask: int):
    """(q, ok): joints (N, 6) in degrees of flange poses T (N, 4, 4), each a target on its own (not a path), on
    one branch: each revolute joint on the turn nearest ``q_ref`` inside [lo, hi], J4 / J6 on the turn their flag
    asks when ``j4f`` / ``j6f`` is not None; ok (N,): the rows with a solution (no NaN). None when the kernels
    are off."""
    k = native.kernels()
    if k is None:
        return None
    T = np.ascontiguousarray(T, dtype=np.float64)
    out = np.empty((len(T), 6))
    bad = k.sw_target(T, np.ascontiguousarray(q_ref, dtype=np.float64), consts, hand_r, elbow_a, wrist_nf, j4f or 0,
                      j4f is not None, j6f or 0, j6f is not None, lo, hi, revolute_mask, out)
    if bad:
        return out, ~np.isnan(out).any(axis=1)
    ok = np.empty(len(out), bool)
    ok.fill(True)  # (np.ones costs a microsecond more: one target per Go)
    return out, ok


def scara(T, q_ref, consts, hand_l: bool, path: bool, revolute_mask: int, lo, hi):
    """Joints (N, 4) of SCARA quill poses T (N, 4, 4) on one hand (``ScaraSolver.solve``): NaN out of reach
    or tilted; on a path the revolute joints made continuous from ``q_ref``, else each on the turn nearest it
    inside [lo, hi]. ``consts``: J1's axis x, y, a1, a2, z0 (mm), u0 (deg), the 4 joint signs, the reach
    tolerance, the tilt tolerance (sin). None when the kernels are off."""
    k = native.kernels()
    if k is None:
        return None
    T = np.ascontiguousarray(T, dtype=np.float64)
    out = np.empty((len(T), 4))
    k.scara(T, np.ascontiguousarray(q_ref, dtype=np.float64), consts, hand_l, path, revolute_mask, lo, hi, out)
    return out


def chain_fk(q, chain_args):
    """Tool 0 poses (N, 4, 4) in mm for joints q (N, n) in SPEL units of the chain ``chain_args`` (built by
    ``RobotModel._fk_kernel_args``). None when the kernels are off."""
    k = native.kernels()
    if k is None:
        return None
    q = np.ascontiguousarray(q, dtype=np.float64)
    out = np.empty((len(q), 4, 4))
    k.chain_fk(q, *chain_args, out)
    return out


def numeric_ik(T, q_ref, chain_args, lo, hi, tol: float, damping: float, iterations: int):
    """Joints (N, n) in SPEL units of Tool 0 poses T (N, 4, 4) by damped least squares on the chain
    ``chain_args`` (as :func:`chain_fk`), each sample started from the one before it (the first from
    ``q_ref``), within the joint range [lo, hi]; a sample that does not converge within ``iterations`` steps and
    every one after it are NaN. None when the kernels are off."""
    k = native.kernels()
    if k is None:
        return None
    T = np.ascontiguousarray(T, dtype=np.float64)
    out = np.empty((len(T), len(q_ref)))
    n, *rest = chain_args
    k.numeric_ik(T, np.ascontiguousarray(q_ref, dtype=np.float64), n, *rest, np.ascontiguousarray(lo, dtype=np.float64),
                 np.ascontiguousarray(hi, dtype=np.float64), float(tol), float(damping), int(iterations), out)
    return out


def xyzuvw_of(T, gimbal_eps: float):
    """(N, 6) X, Y, Z (mm), U, V, W (deg) of poses T (N, 4, 4). None when the kernels are off."""
    k = native.kernels()
    if k is None:
        return None
    T = np.ascontiguousarray(T, dtype=np.float64)
    out = np.empty((len(T), 6))
    k.xyzuvw(T, float(gimbal_eps), out)
    return out


def spherical_wrist_constants(solver, shoulder_eps: float, wrist_eps: float, reach_eps: float) -> np.ndarray:
    """The constant vector (layout ``SW_LAYOUT``) of a ``SphericalWristSolver`` with principal arm axes."""
    A, Bc, K, base, _ = solver._arm_consts
    aa, bb = solver._arm_norms
    ps1, (t2, t3) = solver._principal_arm
    vals = [*solver.v_flange, *solver.O2, *solver.a, *solver.b, base, K, aa, bb, solver.s1, solver.s2, solver.s3,
            ps1, t2, t3, solver.sigma6, *solver.B.ravel(), *solver._R0tB.ravel(), shoulder_eps, wrist_eps,
            reach_eps]
    out = np.array(vals, dtype=np.float64)
    assert len(out) == len(SW_LAYOUT)
    return out
