"""An independent check of the planned joints: Pinocchio's forward kinematics of a few samples against the TCP
poses the inverse kinematics solved them for (``spel run --verify``).

The planners solve whole paths with the closed-form solvers or the compiled kernels and never call Pinocchio per
sample; this check recomputes sparse samples through Pinocchio, the reference, so a wrong solution (a robot model
the closed form does not fit, a kernel bug) cannot pass unseen. Units: mm and degrees; poses (4, 4) in base
coordinates, the TCP the flange times the Tool.
"""
from __future__ import annotations

import math

import numpy as np

from .frames import inv_pose

#: Largest accepted difference between a planned TCP pose and the FK of its joints (mm, and deg of rotation).
#: The solvers agree with Pinocchio to ~1e-9; numeric IK stops within ~1e-7 mm.
POSITION_TOL_MM = 1e-5
ROTATION_TOL_DEG = 1e-5


def sparse_indices(n: int, every: int) -> list[int]:
    """Samples checked out of ``n``: every ``every``-th and always the last (none of an empty path)."""
    if n <= 0:
        return []
    picked = list(range(every - 1, n, every)) if every > 0 else []
    if not picked or picked[-1] != n - 1:
        picked.append(n - 1)
    return picked


def tcp_poses(robot, q, tool, base=None) -> np.ndarray:
    """TCP poses (m, 4, 4) in base coordinates of joints q (m, n) through Pinocchio's FK, with the Tool ``tool``
    and the Base ``base`` (None: the identity)."""
    T = np.stack([robot.fk_pinocchio(qi) for qi in np.asarray(q, dtype=np.float64)]) @ np.asarray(tool, np.float64)
    return T if base is None else inv_pose(np.asarray(base, dtype=np.float64)) @ T


def worst_mismatch(robot, q, want, tool, base=None) -> tuple[float, float, int]:
    """(position mm, rotation deg, row) of the worst difference between ``want`` (m, 4, 4), the TCP poses in base
    coordinates the joints ``q`` (m, n) were solved for, and :func:`tcp_poses` of ``q``. A NaN anywhere counts
    as infinitely wrong."""
    W = np.asarray(want, dtype=np.float64).reshape(-1, 4, 4)
    if len(W) == 0:
        return 0.0, 0.0, -1
    return _worst(tcp_poses(robot, q, tool, base), W)


def _worst(T, W) -> tuple[float, float, int]:
    """``worst_mismatch`` of the poses T against W (both (m, 4, 4)). The rotation difference is the angle of
    W^T T, atan2(|its axis vector| / 2, (trace - 1) / 2): exact from 0 to 180 deg."""
    dp = np.linalg.norm(T[:, :3, 3] - W[:, :3, 3], axis=1)
    E = np.swapaxes(W[:, :3, :3], 1, 2) @ T[:, :3, :3]
    axis = np.stack([E[:, 2, 1] - E[:, 1, 2], E[:, 0, 2] - E[:, 2, 0], E[:, 1, 0] - E[:, 0, 1]], axis=1)
    da = np.degrees(np.arctan2(0.5 * np.linalg.norm(axis, axis=1), 0.5 * (np.trace(E, axis1=1, axis2=2) - 1.0)))
    bad = np.isnan(dp) | np.isnan(da)
    dp, da = np.where(bad, np.inf, dp), np.where(bad, np.inf, da)
    i = int(np.argmax(np.maximum(dp / POSITION_TOL_MM, da / ROTATION_TOL_DEG)))
    return float(dp[i]), float(da[i]), i


def mismatch(robot, q, want, tool, base=None) -> tuple[float, float, int] | None:
    """None when every row of ``q`` lands on its pose in ``want`` within the tolerances, else the worst row's
    :func:`worst_mismatch`. First a cheap test on the entries that implies the tolerances (each position
    component within POSITION_TOL / sqrt 3; each rotation entry within ROTATION_TOL (rad) / 2.2, since
    |R1 - R2|_F = 2 sqrt 2 sin(angle / 2) <= 3 max |entry|); only when it fails, the exact measures."""
    W = np.asarray(want, dtype=np.float64).reshape(-1, 4, 4)
    if len(W) == 0:
        return None
    T = tcp_poses(robot, q, tool, base)
    D = np.abs(T[:, :3, :] - W[:, :3, :])  # NaN fails the comparisons
    if (D[:, :, 3] <= POSITION_TOL_MM / math.sqrt(3.0)).all() and (D[:, :, :3] <= _ROT_ENTRY_TOL).all():
        return None
    worst = _worst(T, W)
    return None if within_tolerance(worst[0], worst[1]) else worst


def within_tolerance(position_mm: float, rotation_deg: float) -> bool:
    return position_mm <= POSITION_TOL_MM and rotation_deg <= ROTATION_TOL_DEG


#: A rotation-matrix entry difference that implies at most ROTATION_TOL_DEG (see :func:`mismatch`).
_ROT_ENTRY_TOL = math.radians(ROTATION_TOL_DEG) / 2.2
