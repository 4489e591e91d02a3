"""Quantities derived from trace samples: TCP speed, joint speeds, the ECP seen from the held part.

Units: mm, deg, s. Speeds are backward differences over one sample, ``|p_k - p_(k-1)| / dt``, which is what a
controller that logs each cycle can know; the first sample has speed 0. Where the Tool in force changes between
two samples the pose columns change frame, not place, so the TCP speed there is 0 (docs/semantics.md, "Traces").
"""
from __future__ import annotations

import numpy as np

from ..kinematics.frames import rot_from_uvw


def tcp_speed(xyz, tool, dt: float, prev=None) -> np.ndarray:
    """TCP speed (mm/s) per sample from positions ``xyz`` (N, 3) and Tool numbers ``tool`` (N,).

    ``prev`` is ``(xyz, tool)`` of the sample before the first one (for chunked data), or None.
    """
    xyz = np.asarray(xyz, dtype=np.float64)
    tool = np.asarray(tool)
    if len(xyz) == 0:
        return np.zeros(0)
    if prev is None:
        before_xyz, before_tool = xyz[:1], tool[:1]
    else:
        before_xyz, before_tool = np.asarray(prev[0], dtype=np.float64)[None], np.asarray([prev[1]])
    p0 = np.concatenate([before_xyz, xyz[:-1]])
    t0 = np.concatenate([before_tool, tool[:-1]])
    v = np.linalg.norm(xyz - p0, axis=1) / dt
    v[t0 != tool] = 0.0
    return v


def joint_speed(q, dt: float, prev=None) -> np.ndarray:
    """Joint speeds (N, n) in deg/s (mm/s for prismatic joints); ``prev`` is the joints before the first row."""
    q = np.asarray(q, dtype=np.float64)
    if len(q) == 0:
        return np.zeros_like(q)
    before = q[:1] if prev is None else np.asarray(prev, dtype=np.float64)[None]
    return np.abs(q - np.concatenate([before, q[:-1]])) / dt


def ecp_in_part(pose, ecp_xyz) -> np.ndarray:
    """The ECP's position in the Tool (part) frame, e = R^T (E - t), (N, 3) mm.

    ``pose`` (N, 6): x, y, z, u, v, w of the Tool (the held part) in robot coordinates; ``ecp_xyz`` (N, 3): the
    ECP in robot coordinates (the fixed tool's tip).
    """
    pose = np.asarray(pose, dtype=np.float64)
    R = rot_from_uvw(pose[:, 3], pose[:, 4], pose[:, 5])
    d = np.asarray(ecp_xyz, dtype=np.float64) - pose[:, :3]
    return np.einsum("nji,nj->ni", R, d)


def motion_starts(motion, line) -> list[tuple[int, int]]:
    """(sample index, line) where each motion begins: from the ``motion`` column, or where ``line`` changes
    when the trace has no ``motion`` column (pass None)."""
    key = np.asarray(motion if motion is not None else line)
    if len(key) == 0:
        return []
    change = np.flatnonzero(np.diff(key) != 0) + 1
    out = []
    for i in change:
        if motion is None or key[i] != 0:
            out.append((int(i), int(line[i]) if line is not None else 0))
    return out
