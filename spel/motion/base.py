"""What a motion planner gets and gives back, and the checks every joint path goes through.

Units: joints in SPEL+ units (deg, mm), poses 4x4 in mm in robot (base) coordinates, times in s.
A planner never touches controller state: it gets a :class:`MotionRequest` and returns a :class:`Trajectory`
sampled at ``k * dt`` from the motion's start (k = 1..N, N = ceil(T / dt); the last sample is the end state).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import MotionError
from ..kinematics.frames import inv_pose
from ..kinematics.ik import Config

#: A joint moving more than this (deg or mm) between two samples is a branch flip at a singularity.
FLIP_JUMP = 30.0


@dataclass(frozen=True)
class Speeds:
    """Motion parameters in force (already capped by Power Low): PTP in % of max, CP in mm/s and deg/s."""

    speed: float = 5.0  # % of each joint's max speed (PTP)
    accel: float = 10.0  # % of each joint's max acceleration
    decel: float = 10.0
    speeds: float = 50.0  # mm/s (CP)
    accels: float = 200.0  # mm/s^2
    decels: float = 200.0
    speedr: float = 50.0  # deg/s (CP with ROT)
    accelr: float = 200.0  # deg/s^2
    decelr: float = 200.0


@dataclass(frozen=True)
class Target:
    """A motion target: a Tool pose in robot coordinates (mm) with its configuration, or joint values."""

    pose: np.ndarray | None = None
    joints: np.ndarray | None = None
    config: Config = field(default_factory=Config)


@dataclass
class MotionRequest:
    command: str
    robot: object  # RobotModel
    q0: np.ndarray
    targets: list[Target]
    tool: np.ndarray  # flange -> TCP
    speeds: Speeds
    dt: float
    ecp: np.ndarray | None = None  # ECP pose in robot coordinates, for ECP motion
    rot: bool = False
    cp: bool = False

    def flange_from_tcp(self, T):
        return np.asarray(T) @ inv_pose(self.tool)

    def tcp_from_joints(self, q):
        return self.robot.fk(q) @ self.tool


@dataclass
class Trajectory:
    """Joint samples of one motion. On a refusal mid-path ``q`` holds the valid samples and ``error`` is set."""

    q: np.ndarray  # (N, n)
    duration: float  # s, of the time law (the samples end at ceil(duration / dt) * dt)
    kind: str  # "ptp" | "cp"
    decel_start: float = 0.0  # s: when deceleration begins (CP On hands over here)
    length: float = 0.0  # mm of the controlled point's path (CP), or 0
    error: MotionError | None = None
    path: np.ndarray | None = None  # (N, 3) positions of the controlled point (TCP or ECP-in-part)

    @property
    def ticks(self) -> int:
        return len(self.q)


def sample_times(duration: float, dt: float) -> np.ndarray:
    """Sample instants k * dt (k = 1..N) of a motion lasting ``duration``, the last one clamped to ``duration``."""
    n = int(math.ceil(duration / dt - 1e-9)) if duration > 0 else 0
    return np.minimum(np.arange(1, n + 1) * dt, duration)


def check_joint_path(robot, q_start, q, dt, cp: bool):
    """First refusal along a joint path (samples (N, n) after ``q_start``): (index, MotionError) or (N, None).

    Order of checks per sample: no IK solution (4010), outside the joint range (4001); on CP paths also a
    branch flip (4011) and a joint faster than its maximum (4012). PTP paths are speed-limited by construction.
    """
    n = len(q)
    if n == 0:
        return 0, None
    bad_nan = np.isnan(q).any(axis=1)
    bad_rng = robot.out_of_range(np.nan_to_num(q, nan=0.0)).any(axis=1) & ~bad_nan
    prev = np.vstack([q_start[None, :], q[:-1]])
    step = np.abs(q - prev)
    bad_flip = np.zeros(n, bool)
    bad_speed = np.zeros(n, bool)
    if cp:
        with np.errstate(invalid="ignore"):
            bad_flip = (step > FLIP_JUMP).any(axis=1)
            bad_speed = (step > robot.vmax * dt * (1 + 1e-6) + 1e-9).any(axis=1)
    bad = bad_nan | bad_rng | bad_flip | bad_speed
    if not bad.any():
        return n, None
    k = int(np.argmax(bad))
    if bad_nan[k]:
        return k, MotionError(4010, "Target cannot be reached: no inverse kinematics solution on the path"
                              if cp else "Target cannot be reached: no inverse kinematics solution")
    if bad_rng[k]:
        j = int(np.argmax(robot.out_of_range(q[k])))
        lo, hi = robot.range[j]
        return k, MotionError(4001, f"J{j + 1} would be {q[k, j]:.3f}, outside its range {lo:g} to {hi:g}")
    j = int(np.argmax(step[k]))
    if bad_flip[k]:
        return k, MotionError(4011, f"CP path crosses a singularity: J{j + 1} would jump {step[k, j]:.1f}")
    return k, MotionError(4012, f"J{j + 1} would need {step[k, j] / dt:.0f} per s, above its maximum "
                                f"{robot.vmax[j]:g} (lower SpeedS or avoid the singularity)")


def finish(traj_q, q_start, robot, dt, cp, **kw) -> Trajectory:
    """Check a joint path and cut it at the first refusal."""
    k, err = check_joint_path(robot, q_start, traj_q, dt, cp)
    return Trajectory(q=traj_q[:k], error=err, kind="cp" if cp else "ptp", **kw)
