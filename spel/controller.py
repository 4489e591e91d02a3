"""The virtual controller: one robot's state (joints, motor, power, speeds, tools, locals, ECPs), its points
and I/O, and the trace. The interpreter calls it; it calls the motion planners and the kinematics.

Frames (docs/semantics.md, "Frames"): a point in local n is a Tool pose ``Local[n] @ P``; the TCP is
``flange @ Tool[t]``; ECP poses are in robot coordinates. Time is in ticks of ``dt`` seconds, owned by the
interpreter's scheduler; the controller only records samples up to the tick it is told.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .errors import MotionError, SpelError, SpelRuntimeError
from .kinematics.frames import pose_from_xyzuvw, xyzuvw_from_pose, inv_pose
from .kinematics.ik import Config
from .motion import ECP_COMMANDS, PLANNERS, MotionRequest, Speeds, Target
from .points import Point
from .trace import TraceRecorder

#: Power Low caps (Language Reference: "Speed is limited to 5", "SpeedS is limited to 50"); the Accel and
#: AccelS caps equal the defaults, which Epson does not publish (ASSUMPTION, docs/semantics.md).
LOW_POWER_CAPS = Speeds()
FRAME_NUMBERS = range(0, 16)


@dataclass
class MotionParams:
    """Programmed values (what Speed, Accel, SpeedS... set), before the Power Low caps."""

    speed: float = 5.0
    speed_depart: float = 5.0
    speed_approach: float = 5.0
    accel: float = 10.0
    decel: float = 10.0
    speeds: float = 50.0
    accels: float = 200.0
    decels: float = 200.0
    speedr: float = 50.0
    accelr: float = 200.0
    decelr: float = 200.0


@dataclass
class MotionRecord:
    """What one motion did, for reports: line, command, start/end tick, path length, duration."""

    line: int
    command: str
    start_tick: int
    ticks: int
    length: float
    duration: float


class Controller:
    def __init__(self, robot, dt: float = 0.001, record: bool = True):
        self.robot = robot
        self.dt = dt
        self.q = robot.home.astype(np.float64).copy()
        self.motor = False
        self.power_high = False
        self.params = MotionParams()
        self.tools: dict[int, np.ndarray] = {0: np.eye(4)}
        self.tool = 0
        self.ecps: dict[int, np.ndarray] = {}
        self.ecp = 0
        self.locals: dict[int, np.ndarray] = {0: np.eye(4)}
        self.points: dict[int, Point] = {}
        self.labels: dict[str, int] = {}
        self.inputs: dict[int, int] = {}
        self.outputs: dict[int, int] = {}
        self.memio: dict[int, int] = {}
        self.trace = TraceRecorder(robot.n, dt) if record else None
        self.motions: list[MotionRecord] = []
        self.tick = 0  # last tick the robot state is recorded for
        self._record_start()

    # -- state --------------------------------------------------------------------------------------------
    @property
    def tool_pose(self) -> np.ndarray:
        return self.tools[self.tool]

    def tcp_pose(self, q=None) -> np.ndarray:
        return self.robot.fk(self.q if q is None else q) @ self.tool_pose

    def config(self) -> Config:
        return self.robot.solver.config_of(self.q)

    def here(self) -> Point:
        """The current (commanded) position as a point in local 0, with the current configuration flags."""
        return Point(tuple(float(c) for c in xyzuvw_from_pose(self.tcp_pose())), 0, self.config())

    def speeds(self) -> Speeds:
        p = self.params
        sp = Speeds(p.speed, p.accel, p.decel, p.speeds, p.accels, p.decels, p.speedr, p.accelr, p.decelr)
        if self.power_high:
            return sp
        c = LOW_POWER_CAPS
        return Speeds(min(sp.speed, c.speed), min(sp.accel, c.accel), min(sp.decel, c.decel),
                      min(sp.speeds, c.speeds), min(sp.accels, c.accels), min(sp.decels, c.decels),
                      min(sp.speedr, c.speedr), min(sp.accelr, c.accelr), min(sp.decelr, c.decelr))

    def reset_params(self):
        """Defaults restored by Motor On, Reset... (Language Reference, Speed/Accel pages)."""
        self.params = MotionParams()
        self.power_high = False

    # -- frames -------------------------------------------------------------------------------------------
    def _check_number(self, n, low, kind, err):
        n = int(n)
        if n < low or n > 15:
            raise SpelRuntimeError(err, f"{kind} number {n} out of range ({low}-15)")
        return n

    def tool_set(self, n, point: Point):
        n = self._check_number(n, 1, "Tool", 2229)
        self.tools[n] = pose_from_xyzuvw(*point.coords)

    def tool_select(self, n):
        n = self._check_number(n, 0, "Tool", 2229)
        if n not in self.tools:
            raise SpelRuntimeError(2230, f"Tool {n} is not defined")
        self.tool = n

    def tool_clear(self, n):
        n = self._check_number(n, 0, "Tool", 2229)
        if n == 0:
            raise SpelRuntimeError(2207)
        if n == self.tool:
            raise SpelRuntimeError(2206)
        self.tools.pop(n, None)

    def ecp_set(self, n, point: Point):
        n = self._check_number(n, 1, "ECP", 2231)
        self.ecps[n] = pose_from_xyzuvw(*point.coords)

    def ecp_select(self, n):
        n = self._check_number(n, 0, "ECP", 2231)
        if n != 0 and n not in self.ecps:
            raise SpelRuntimeError(2232, f"ECP {n} is not defined")
        self.ecp = n

    def ecp_clear(self, n):
        n = self._check_number(n, 0, "ECP", 2231)
        if n == 0:
            raise SpelRuntimeError(2208)
        if n == self.ecp:
            raise SpelRuntimeError(2209)
        self.ecps.pop(n, None)

    # -- points -------------------------------------------------------------------------------------------
    def point(self, n: int) -> Point:
        n = int(n)
        if n < 0 or n > 999:
            raise SpelRuntimeError(2264, f"point number {n} out of range (0-999)")
        p = self.points.get(n)
        if p is None:
            raise SpelRuntimeError(7007, f"P{n} is not defined")
        return p

    def set_point(self, n: int, p: Point):
        n = int(n)
        if n < 0 or n > 999:
            raise SpelRuntimeError(2264, f"point number {n} out of range (0-999)")
        old = self.points.get(n)
        self.points[n] = replace(p, label=old.label if old else None)

    def load_points(self, points: dict[int, Point]):
        for n, p in points.items():
            self.points[n] = p
            if p.label:
                self.labels[p.label.lower()] = n

    def pose_in_base(self, p: Point) -> np.ndarray:
        if p.local not in self.locals:
            raise SpelRuntimeError(2222, f"Local {p.local} is not defined")
        return self.locals[p.local] @ p.pose

    def target_of(self, p: Point) -> Target:
        if p.joints is not None:
            return Target(joints=np.asarray(p.joints, dtype=np.float64))
        return Target(pose=self.pose_in_base(p), config=p.config)

    # -- trace --------------------------------------------------------------------------------------------
    def _pose_columns(self, q):
        return xyzuvw_from_pose(self.robot.fk(q) @ self.tool_pose)

    def _record_start(self):
        if self.trace is not None:
            self.trace.append([0], 0, self.q[None], self._pose_columns(self.q[None]))

    def advance(self, to_tick: int, line: int):
        """Hold the robot still up to ``to_tick`` (recording the samples)."""
        if to_tick > self.tick:
            if self.trace is not None:
                self.trace.hold(to_tick, line, self.q, self._pose_columns(self.q[None])[0])
            self.tick = to_tick

    # -- motion -------------------------------------------------------------------------------------------
    def motion(self, command: str, targets: list[Point], *, line: int, now_tick: int, ecp: bool = False,
               rot: bool = False, cp: bool = False) -> int:
        """Run one motion from ``now_tick``; returns its length in ticks. Refusals raise MotionError after the
        valid samples are recorded."""
        if not self.motor:
            raise MotionError(2559, f"{command.capitalize()}: the motor is off (Motor On first)")
        planner = PLANNERS.get(command)
        if planner is None:
            raise MotionError(3006, f"motion command {command} is not emulated yet")
        ecp_pose = None
        if ecp:
            if command not in ECP_COMMANDS:
                raise MotionError(3000, f"{command} does not accept ECP")
            if self.ecp == 0:
                raise MotionError(2232, "ECP motion needs an ECP selected (ECP n)")
            ecp_pose = self.ecps[self.ecp]
        self.advance(now_tick, line)
        req = MotionRequest(command, self.robot, self.q.copy(), [self.target_of(p) for p in targets],
                            self.tool_pose, self.speeds(), self.dt, ecp=ecp_pose, rot=rot, cp=cp)
        traj = planner(req)
        n = traj.ticks
        if n:
            ticks = np.arange(now_tick + 1, now_tick + n + 1)
            if self.trace is not None:
                self.trace.append(ticks, line, traj.q, self._pose_columns(traj.q))
            self.q = traj.q[-1].copy()
            self.tick = now_tick + n
        self.motions.append(MotionRecord(line, command, now_tick, n, traj.length, traj.duration))
        if traj.error is not None:
            raise traj.error
        return n
