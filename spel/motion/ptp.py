"""PTP motion (Go and friends): joints interpolated on one normalised trapezoid, all starting and stopping
together; the lead axis reaches Speed % of its maximum speed (docs/semantics.md, "PTP time law")."""
from __future__ import annotations

import numpy as np

from ..errors import MotionError
from .base import MotionRequest, Trajectory, check_joint_path, finish, sample_times
from .profiles import normalised_ptp


def target_joints(req: MotionRequest, target) -> np.ndarray:
    """Joint values of a target: its own joints, or IK of its pose on its configuration (current flags fill in)."""
    if target.joints is not None:
        return np.asarray(target.joints, dtype=np.float64)
    q, ok = req.robot.solver.solve(req.flange_from_tcp(target.pose)[None], req.q0, target.config, path=False)
    if not ok[0]:
        raise MotionError(4010, "Target cannot be reached: no inverse kinematics solution")
    return q[0]


def plan_ptp(req: MotionRequest) -> Trajectory:
    q1 = target_joints(req, req.targets[-1])
    k, err = check_joint_path(req.robot, req.q0, q1[None], req.dt, cp=False)
    if err is not None:
        raise err
    r, sp = req.robot, req.speeds
    delta = q1 - req.q0
    prof = normalised_ptp(delta, r.vmax * sp.speed / 100.0, r.amax * sp.accel / 100.0, r.amax * sp.decel / 100.0)
    t = sample_times(prof.duration, req.dt)
    q = req.q0 + np.outer(prof.pos(t), delta)
    if len(q):
        q[-1] = q1
    return finish(q, req.q0, r, req.dt, cp=False, duration=prof.duration, decel_start=prof.decel_start)
