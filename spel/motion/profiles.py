"""Time laws: an asymmetric trapezoid (or triangle) velocity profile over a distance.

``Trapezoid(distance, v, a, d)`` moves ``distance`` (any unit) with peak speed ``v``, acceleration ``a`` and
deceleration ``d`` (units per s, per s^2). When the distance is too short to reach ``v`` the profile is a
triangle with the highest reachable peak. ``pos/vel/acc(t)`` are vectorised and clamp outside [0, T].
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class Trapezoid:
    """(The derived times and peak are computed once per profile: ``cached_property`` on a frozen dataclass.)"""

    distance: float
    v: float
    a: float
    d: float

    def __post_init__(self):
        if self.distance < 0 or self.v <= 0 or self.a <= 0 or self.d <= 0:
            raise ValueError(f"Expected distance >= 0 and positive v, a, d, got {self}")

    @cached_property
    def peak(self) -> float:
        """Highest speed reached: v, or the triangle's peak sqrt(2 L a d / (a + d))."""
        tri = math.sqrt(2.0 * self.distance * self.a * self.d / (self.a + self.d))
        return min(self.v, tri)

    @cached_property
    def t_acc(self) -> float:
        return self.peak / self.a

    @cached_property
    def t_dec(self) -> float:
        return self.peak / self.d

    @cached_property
    def t_cruise(self) -> float:
        vp = self.peak
        if vp <= 0:
            return 0.0
        cruise = self.distance - vp * vp / (2 * self.a) - vp * vp / (2 * self.d)
        return max(cruise, 0.0) / vp

    @cached_property
    def duration(self) -> float:
        if self.distance == 0:
            return 0.0
        return self.t_acc + self.t_cruise + self.t_dec

    @cached_property
    def decel_start(self) -> float:
        """Time at which deceleration begins (where a CP motion hands over to the next one)."""
        return self.t_acc + self.t_cruise

    def pos(self, t):
        t = np.minimum(np.maximum(np.asarray(t, dtype=np.float64), 0.0), self.duration)  # = np.clip
        vp, ta, tc = self.peak, self.t_acc, self.t_cruise
        t2 = ta + tc
        s_acc = 0.5 * self.a * t * t
        s_cru = 0.5 * vp * ta + vp * (t - ta)
        td = t - t2
        s_dec = 0.5 * vp * ta + vp * tc + vp * td - 0.5 * self.d * td * td
        out = np.where(t < ta, s_acc, np.where(t < t2, s_cru, s_dec))
        return np.minimum(out, self.distance)

    def vel(self, t):
        t = np.asarray(t, dtype=np.float64)
        vp, ta, t2, T = self.peak, self.t_acc, self.t_acc + self.t_cruise, self.duration
        v = np.where(t < ta, self.a * t, np.where(t < t2, vp, vp - self.d * (t - t2)))
        return np.where((t < 0) | (t > T), 0.0, np.maximum(v, 0.0))

    def acc(self, t):
        t = np.asarray(t, dtype=np.float64)
        ta, t2, T = self.t_acc, self.t_acc + self.t_cruise, self.duration
        a = np.where(t < ta, self.a, np.where(t < t2, 0.0, -self.d))
        return np.where((t < 0) | (t > T), 0.0, a)


def normalised_ptp(delta, vmax, amax, dmax) -> Trapezoid:
    """One profile s(t) in [0, 1] for a PTP move of joint displacements ``delta`` (all joints together).

    Each joint j may not exceed ``vmax[j]``, ``amax[j]``, ``dmax[j]``; with q(t) = q0 + delta * s(t) the most
    restrictive joint (the lead axis) sets each limit of s: v_s = min(vmax/|delta|), a_s, d_s likewise.
    """
    vs = as_ = ds = math.inf
    for d, v, a, de in zip(np.asarray(delta, dtype=np.float64).tolist(), np.asarray(vmax).tolist(),
                           np.asarray(amax).tolist(), np.asarray(dmax).tolist()):
        d = abs(d)
        if d > 1e-12:  # moving (Python floats: a handful of joints, where numpy's per-call cost would dominate)
            vs, as_, ds = min(vs, v / d), min(as_, a / d), min(ds, de / d)
    if vs == math.inf:
        return Trapezoid(0.0, 1.0, 1.0, 1.0)
    return Trapezoid(1.0, vs, as_, ds)
