"""PTP motion (Go, BGo, TGo, Pulse, JTran, PTran, Home and the spans of Jump/Jump3/Pass): joints interpolated
on one normalised trapezoid, all starting and stopping together; the lead axis reaches Speed % of its maximum
speed (docs/semantics.md, "PTP time law")."""
from __future__ import annotations

import math

import numpy as np

from ..errors import MotionError
from .base import MotionRequest, Trajectory, check_joint_path, finish, joint_stopper, profile_samples
from .kernels import ptp_samples
from .profiles import normalised_ptp


def target_joints(req: MotionRequest, target) -> np.ndarray:
    """Joint values of a target: its own joints, or IK of its pose on its configuration (current flags fill in)."""
    if target.joints is not None:
        return np.asarray(target.joints, dtype=np.float64)
    q, ok = req.robot.solver.solve(req.flange_from_tcp(target.pose)[None], req.q0,
                                   None if req.keep_config else target.config, path=False)
    if not ok[0]:
        raise MotionError(4010, "Target cannot be reached: no inverse kinematics solution")
    return q[0]


def plan_joint_move(req: MotionRequest, q1: np.ndarray) -> Trajectory:
    """The PTP time law from ``req.q0`` to joints ``q1`` (checked against the joint range first)."""
    k, err = check_joint_path(req.robot, req.q0, q1[None], req.dt, cp=False)
    if err is not None:
        raise err
    r, sp = req.robot, req.speeds
    delta = q1 - req.q0
    vmax, amax = r.vmax.tolist(), r.amax.tolist()
    prof = normalised_ptp(delta, [v * sp.speed / 100.0 for v in vmax], [a * sp.accel / 100.0 for a in amax],
                          [a * sp.decel / 100.0 for a in amax])
    t, s = profile_samples(prof, req.dt)
    q = _interpolate(s, req.q0, q1, delta)
    p0 = req.tcp_from_joints(req.q0)[:3, 3]
    p1 = req.tcp_from_joints(q1)[:3, 3]
    dx, dy, dz = (p1 - p0).tolist()
    chord = math.sqrt(dx * dx + dy * dy + dz * dz)
    return finish(q, req.q0, r, req.dt, cp=False, duration=prof.duration, decel_start=prof.decel_start,
                  progress=s.copy(), travel=s * chord, stop=joint_stopper(q, req.q0.copy(), r, sp, req.dt),
                  length=chord)


def _interpolate(s, q0, q1, delta):
    """Joint samples q0 + s delta (N, n), the last exactly q1 (q0 + (q1 - q0) may differ from q1 in the last
    bit); s[-1] is set to 1. One compiled loop when the kernels are on (spel.native)."""
    q = ptp_samples(s, q0, q1)
    if q is not None:
        return q
    if len(s):
        s[-1] = 1.0
    q = q0 + np.outer(s, delta)
    if len(q):
        q[-1] = q1
    return q


def plan_ptp(req: MotionRequest) -> Trajectory:
    return plan_joint_move(req, target_joints(req, req.targets[-1]))
