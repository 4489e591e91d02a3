"""The one boundary between SPEL+ units and Pinocchio's SI units.

SPEL+ surface: mm for lengths and prismatic joints, degrees for angles and revolute joints.
Pinocchio and URDF: metres and radians. Nothing outside this module multiplies by 1000 or pi/180.
"""
from __future__ import annotations

import numpy as np

MM_PER_M = 1000.0


def joint_scale(prismatic) -> np.ndarray:
    """Per-joint factor SPEL unit -> SI unit (deg -> rad for revolute, mm -> m for prismatic)."""
    prismatic = np.asarray(prismatic, dtype=bool)
    return np.where(prismatic, 1.0 / MM_PER_M, np.pi / 180.0)


def joints_to_si(q_spel, prismatic) -> np.ndarray:
    return np.asarray(q_spel, dtype=np.float64) * joint_scale(prismatic)


def joints_from_si(q_si, prismatic) -> np.ndarray:
    return np.asarray(q_si, dtype=np.float64) / joint_scale(prismatic)


def pose_from_si(T_si) -> np.ndarray:
    """4x4 pose with translation in m -> translation in mm."""
    T = np.array(T_si, dtype=np.float64)
    T[..., :3, 3] *= MM_PER_M
    return T


def pose_to_si(T_mm) -> np.ndarray:
    T = np.array(T_mm, dtype=np.float64)
    T[..., :3, 3] /= MM_PER_M
    return T
