"""Path geometry, parametrised by a fraction s in [0, 1] of the path length (mm).

``LinePath`` and ``CirclePath`` give positions (N, 3) for fractions (N,); the time law decides s(t).
"""
from __future__ import annotations

import math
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
        """The arc from p0 through p_mid to p_end (3-vectors, mm): the circumcentre in Python floats (a handful
        of 3-vector operations, where numpy's per-call cost would dominate)."""
        P0, P1, P2 = (tuple(float(v) for v in p) for p in (p0, p_mid, p_end))
        a, b = _sub(P1, P0), _sub(P2, P0)
        na, nb = _norm(a), _norm(b)
        if min(na, nb, _norm(_sub(P2, P1))) < MIN_CHORD:
            raise MotionError(4013, "Arc points coincide: the circle is not defined")
        n = _cross(a, b)
        nn = _norm(n)
        if nn / (na * nb) < MAX_COLINEAR_SIN:
            raise MotionError(4013, "Arc points are collinear: the circle is not defined")
        # circumcentre of the triangle p0 p1 p2 (n = a x b, not yet normalised)
        aa, bb, den = _dot(a, a), _dot(b, b), 2.0 * nn * nn
        bn, na_ = _cross(b, n), _cross(n, a)
        center = tuple(P0[i] + (aa * bn[i] + bb * na_[i]) / den for i in range(3))
        n = tuple(v / nn for v in n)
        d0 = _sub(P0, center)
        r = _norm(d0)
        e1 = tuple(v / r for v in d0)
        e2 = _cross(n, e1)
        ang_end = _angle(_sub(P2, center), e1, e2)
        return CirclePath(np.array(center), r, np.array(e1), np.array(e2), ang_end)

    @property
    def length(self) -> float:
        return self.radius * self.angle

    def at(self, s):
        th = np.asarray(s, dtype=np.float64)[:, None] * self.angle
        return self.center + self.radius * (np.cos(th) * self.e1 + np.sin(th) * self.e2)


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _norm(a) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def _angle(v, e1, e2) -> float:
    """Angle of v from e1 towards e2, in [0, 2 pi)."""
    a = math.atan2(float(_dot(v, e2)), float(_dot(v, e1)))
    return a if a >= 0 else a + 2 * math.pi
