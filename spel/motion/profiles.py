"""Time laws: an asymmetric trapezoid (or triangle) velocity profile over a distance.

``Trapezoid(distance, v, a, d)`` moves ``distance`` (any unit) with peak speed ``v``, acceleration ``a`` and
deceleration ``d`` (units per s, per s^2). When the distance is too short to reach ``v`` the profile is a
triangle with the highest reachable peak. ``pos/vel(t)`` are vectorised and clamp outside [0, T].
"""
from __future__ import annotations

import math
import numpy as np


class Trapezoid:
    """The profile's derived times and peak (``peak``, ``t_acc``, ``t_dec``, ``t_cruise``, ``duration``,
    ``decel_start``) are computed once, in Python floats, when it is made (a plain slotted class: a PTP motion
    makes one, and a frozen dataclass's set-up cost several microseconds)."""

    __slots__ = ("distance", "v", "a", "d", "peak", "t_acc", "t_dec", "t_cruise", "duration", "decel_start")

    def __init__(self, distance: float, v: float, a: float, d: float):
        L, v, a, d = float(distance), float(v), float(a), float(d)
        if L < 0 or v <= 0 or a <= 0 or d <= 0:
            raise ValueError(f"Expected distance >= 0 and positive v, a, d, got {L}, {v}, {a}, {d}")
        self.distance, self.v, self.a, self.d = L, v, a, d
        # highest speed reached: v, or the triangle's peak sqrt(2 L a d / (a + d))
        vp = min(v, math.sqrt(2.0 * L * a * d / (a + d)))
        t_acc, t_dec = vp / a, vp / d
        t_cruise = max(L - vp * vp / (2 * a) - vp * vp / (2 * d), 0.0) / vp if vp > 0 else 0.0
        self.peak, self.t_acc, self.t_dec, self.t_cruise = vp, t_acc, t_dec, t_cruise
        self.duration = 0.0 if L == 0 else t_acc + t_cruise + t_dec
        self.decel_start = t_acc + t_cruise  # when deceleration begins (where a CP motion hands over)

    def __repr__(self) -> str:
        return f"Trapezoid(distance={self.distance!r}, v={self.v!r}, a={self.a!r}, d={self.d!r})"

    def __eq__(self, other):
        if not isinstance(other, Trapezoid):
            return NotImplemented
        return (self.distance, self.v, self.a, self.d) == (other.distance, other.v, other.a, other.d)

    def __hash__(self):
        return hash((self.distance, self.v, self.a, self.d))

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


def normalised_ptp(delta, vmax, amax, dmax) -> Trapezoid:
    """One profile s(t) in [0, 1] for a PTP move of joint displacements ``delta`` (all joints together).

    Each joint j may not exceed ``vmax[j]``, ``amax[j]``, ``dmax[j]``; with q(t) = q0 + delta * s(t) the most
    restrictive joint (the lead axis) sets each limit of s: v_s = min(vmax/|delta|), a_s, d_s likewise.
    """
    vs = as_ = ds = math.inf
    # Python floats and plain comparisons (= min): a handful of joints, where numpy's per-call cost would dominate
    for d, v, a, de in zip(_floats(delta), _floats(vmax), _floats(amax), _floats(dmax)):
        d = abs(d)
        if d > 1e-12:  # moving
            x = v / d
            if x < vs:
                vs = x
            x = a / d
            if x < as_:
                as_ = x
            x = de / d
            if x < ds:
                ds = x
    if vs == math.inf:
        return Trapezoid(0.0, 1.0, 1.0, 1.0)
    return Trapezoid(1.0, vs, as_, ds)


def _floats(x) -> list:
    if isinstance(x, np.ndarray):
        return x.astype(np.float64, copy=False).tolist()
    return x if isinstance(x, list) else [float(v) for v in x]
