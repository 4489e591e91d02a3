"""Path geometry, parametrised by a fraction s in [0, 1] of the path length (mm).

``LinePath`` and ``CirclePath`` give positions (N, 3) for fractions (N,); the time law decides s(t).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MotionError

#: Points closer than this (mm) count as the same point on a circle.
MIN_CHORD = 1e-6
#: |sin| of the angle at the middle point below this: the three points are collinear.
MAX_COLINEAR_SIN = 1e-9


@dataclass(frozen=True)
class LinePath:
    p0: np.ndarray
    p1: np.ndarray

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.p1 - self.p0))

    def at(self, s):
        s = np.asarray(s, dtype=np.float64)[:, None]
        return self.p0 + s * (self.p1 - self.p0)


@dataclass(frozen=True)
class CirclePath:
    """A circular arc from ``p0`` through ``p_mid`` to ``p_end``: centre, radius, unit normal, swept angle."""

    center: np.ndarray
    radius: float
    e1: np.ndarray  # unit vector centre -> p0
    e2: np.ndarray  # unit vector in the plane, 90 deg ahead of e1 in the direction of travel
    angle: float  # swept angle (rad), in (0, 2 pi)

    @staticmethod
    def through(p0, p_mid, p_end) -> "CirclePath":
        p0, p1, p2 = (np.asarray(p, dtype=np.float64) for p in (p0, p_mid, p_end))
        a, b = p1 - p0, p2 - p0
        if min(np.linalg.norm(a), np.linalg.norm(b), np.linalg.norm(p2 - p1)) < MIN_CHORD:
            raise MotionError(4013, "Arc points coincide: the circle is not defined")
        n = np.cross(a, b)
        nn = np.linalg.norm(n)
        if nn / (np.linalg.norm(a) * np.linalg.norm(b)) < MAX_COLINEAR_SIN:
            raise MotionError(4013, "Arc points are collinear: the circle is not defined")
        # circumcentre of the triangle p0 p1 p2 (n = a x b, not yet normalised)
        center = p0 + ((a @ a) * np.cross(b, n) + (b @ b) * np.cross(n, a)) / (2.0 * nn * nn)
        n = n / nn
        r = float(np.linalg.norm(p0 - center))
        e1 = (p0 - center) / r
        e2 = np.cross(n, e1)
        ang_end = _angle(p2 - center, e1, e2)
        return CirclePath(center, r, e1, e2, ang_end)

    @property
    def length(self) -> float:
        return self.radius * self.angle

    def at(self, s):
        th = np.asarray(s, dtype=np.float64)[:, None] * self.angle
        return self.center + self.radius * (np.cos(th) * self.e1 + np.sin(th) * self.e2)

    def fraction_of(self, p) -> float:
        return _angle(np.asarray(p) - self.center, self.e1, self.e2) / self.angle


def _angle(v, e1, e2) -> float:
    """Angle of v from e1 towards e2, in [0, 2 pi)."""
    a = float(np.arctan2(v @ e2, v @ e1))
    return a if a >= 0 else a + 2 * np.pi
