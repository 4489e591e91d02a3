"""CVMove: the controlled point (TCP, or the ECP seen from the part) on a cubic spline through the Curve's points.

The spline is fitted per coordinate over the chord length (natural ends for an open curve, periodic for a
closed one, which returns to its first point); it is then re-parametrised by arc length so the CP time law
(SpeedS/AccelS trapezoid over the length) holds along it. Orientation: slerp between consecutive points,
spread over each span; with 2 or 3 axes the first point's orientation is kept. The robot must stand at the
curve's first point (docs/semantics.md, "CVMove").
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import MotionError
from ..kinematics.frames import inv_pose, rotation_angle_deg, slerp
from .base import MotionRequest, Trajectory
from .cartesian import plan_cp_path

#: Samples per spline span used to measure the arc length.
SAMPLES_PER_SPAN = 256
#: How far (mm) the robot may stand from the curve's first point.
START_TOL = 0.01


class CubicSpline:
    """Interpolating cubic spline through values (m+1, d) at increasing knots (m+1,): natural (second
    derivative 0 at both ends) or periodic (values, slopes and curvatures equal at both ends)."""

    def __init__(self, u, y, periodic: bool = False):
        u = np.asarray(u, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        m = len(u) - 1
        h = np.diff(u)
        slope = np.diff(y, axis=0) / h[:, None]
        M = np.zeros_like(y)
        if periodic:  # unknowns M_0..M_(m-1); M_m = M_0
            A = np.zeros((m, m))
            rhs = np.zeros((m, y.shape[1]))
            for i in range(m):
                hp, hn = h[i - 1], h[i]  # h[-1] wraps to the last interval
                A[i, (i - 1) % m] += hp
                A[i, i] += 2.0 * (hp + hn)
                A[i, (i + 1) % m] += hn
                rhs[i] = 6.0 * (slope[i] - slope[i - 1])
            M[:m] = np.linalg.solve(A, rhs)
            M[m] = M[0]
        elif m >= 2:  # natural: M_0 = M_m = 0
            A = np.zeros((m - 1, m - 1))
            for i in range(1, m):
                A[i - 1, i - 1] = 2.0 * (h[i - 1] + h[i])
                if i > 1:
                    A[i - 1, i - 2] = h[i - 1]
                if i < m - 1:
                    A[i - 1, i] = h[i]
            M[1:m] = np.linalg.solve(A, 6.0 * (slope[1:] - slope[:-1]))
        self.u, self.y, self.h, self.M = u, y, h, M

    def __call__(self, x):
        x = np.clip(np.asarray(x, dtype=np.float64), self.u[0], self.u[-1])
        i = np.clip(np.searchsorted(self.u, x, side="right") - 1, 0, len(self.h) - 1)
        h = self.h[i][:, None]
        a = (self.u[i + 1] - x)[:, None]
        b = (x - self.u[i])[:, None]
        M0, M1, y0, y1 = self.M[i], self.M[i + 1], self.y[i], self.y[i + 1]
        return (M0 * a ** 3 + M1 * b ** 3) / (6.0 * h) + (y0 / h - M0 * h / 6.0) * a + (y1 / h - M1 * h / 6.0) * b


class SplinePath:
    """A cubic spline through positions (K, 3), parametrised by the fraction s of its arc length."""

    def __init__(self, pts, closed: bool):
        pts = np.asarray(pts, dtype=np.float64)
        if closed:
            pts = np.vstack([pts, pts[:1]])
        chord = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if (chord < 1e-9).any():
            raise MotionError(4013, "Curve: two consecutive points coincide")
        u = np.r_[0.0, np.cumsum(chord)]
        self.knots = u
        self.spline = CubicSpline(u, pts, periodic=closed)
        uu = np.linspace(0.0, u[-1], SAMPLES_PER_SPAN * (len(u) - 1) + 1)
        p = self.spline(uu)
        arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
        self._uu, self._arc = uu, arc

    @property
    def length(self) -> float:
        return float(self._arc[-1])

    def u_of(self, s):
        return np.interp(np.asarray(s, dtype=np.float64) * self.length, self._arc, self._uu)

    def at(self, s):
        return self.spline(self.u_of(s))


def plan_curve(req: MotionRequest) -> Trajectory:
    frames = [t.pose for t in req.targets]
    T0 = req.tcp_from_joints(req.q0)
    if np.linalg.norm(T0[:3, 3] - frames[0][:3, 3]) > START_TOL:
        raise MotionError(4016, "CVMove: the robot is not at the curve's first point (move there first)")
    ctrl = [inv_pose(F) @ req.ecp for F in frames] if req.ecp is not None else frames
    path = SplinePath([F[:3, 3] for F in ctrl], req.closed)
    Rs = [F[:3, :3] for F in ctrl] + ([ctrl[0][:3, :3]] if req.closed else [])
    knots = path.knots
    if req.closed:  # the motion ends where it started
        req = replace(req, targets=list(req.targets) + [req.targets[0]])
    if req.naxes < 4:
        R0 = Rs[0]
        return plan_cp_path(req, path, lambda s: np.broadcast_to(R0, (len(s), 3, 3)).copy(), 0.0)

    def orient(s):
        u = path.u_of(s)
        out = np.empty((len(u), 3, 3))
        seg = np.clip(np.searchsorted(knots, u, side="right") - 1, 0, len(knots) - 2)
        for j in np.unique(seg):
            m = seg == j
            f = (u[m] - knots[j]) / (knots[j + 1] - knots[j])
            out[m] = slerp(Rs[j], Rs[j + 1], f)
        return out

    angle = sum(rotation_angle_deg(Rs[j], Rs[j + 1]) for j in range(len(Rs) - 1))
    return plan_cp_path(req, path, orient, angle)
