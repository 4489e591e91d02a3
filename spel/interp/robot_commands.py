"""Robot commands: motor and power, speeds and accelerations, tools, ECPs (and, as they come, locals, arches,
LimZ, CP...). They register into :data:`spel.interp.commands.COMMANDS`; the motion statements themselves are in
:mod:`spel.interp.motion_stmt`."""
from __future__ import annotations

from ..errors import SpelRuntimeError
from ..points import Point
from . import values as V
from .commands import _num, _onoff, _values, command


# ---- robot settings ------------------------------------------------------------------------------------------
@command("motor")
def _motor(interp, frame, stmt):
    (v,) = _values(interp, frame, stmt, 1, 1)
    on = _onoff(v, "Motor")
    if on and not interp.ctl.motor:
        interp.ctl.reset_params()
    interp.ctl.motor = on


@command("power")
def _power(interp, frame, stmt):
    (v,) = _values(interp, frame, stmt, 1, 1)
    interp.ctl.power_high = _onoff(v, "Power")


def _check_range(name, value, lo, hi):
    if not lo <= value <= hi:
        raise SpelRuntimeError(2264, f"{name} {value:g} out of range ({lo:g} to {hi:g})")
    return float(value)


@command("speed")
def _speed(interp, frame, stmt):
    vals = [_num(v) for v in _values(interp, frame, stmt, 1, 3)]
    p = interp.ctl.params
    p.speed = _check_range("Speed", vals[0], 1, 100)
    p.speed_depart = _check_range("Speed", vals[1], 1, 100) if len(vals) > 1 else p.speed
    p.speed_approach = _check_range("Speed", vals[2], 1, 100) if len(vals) > 2 else p.speed_depart


@command("accel")
def _accel(interp, frame, stmt):
    vals = [_num(v) for v in _values(interp, frame, stmt, 2, 6)]
    p = interp.ctl.params
    p.accel = _check_range("Accel", vals[0], 1, 100)
    p.decel = _check_range("Accel", vals[1], 1, 100)
    p.accel_jump = tuple(_check_range("Accel", v, 1, 100) for v in vals[2:])


@command("speeds")
def _speeds(interp, frame, stmt):
    vals = [_num(v) for v in _values(interp, frame, stmt, 1, 3)]
    p = interp.ctl.params
    p.speeds = _check_range("SpeedS", vals[0], 0.1, 2000)
    p.speeds_jump = tuple(_check_range("SpeedS", v, 0.1, 2000) for v in vals[1:])


@command("accels")
def _accels(interp, frame, stmt):
    vals = [_num(v) for v in _values(interp, frame, stmt, 1, 6)]
    p = interp.ctl.params
    p.accels = _check_range("AccelS", vals[0], 0.1, 25000)
    p.decels = _check_range("AccelS", vals[1], 0.1, 25000) if len(vals) > 1 else p.accels


@command("speedr")
def _speedr(interp, frame, stmt):
    (v,) = _values(interp, frame, stmt, 1, 1)
    interp.ctl.params.speedr = _check_range("SpeedR", _num(v), 0.1, 1000)


@command("accelr")
def _accelr(interp, frame, stmt):
    vals = [_num(v) for v in _values(interp, frame, stmt, 1, 2)]
    p = interp.ctl.params
    p.accelr = _check_range("AccelR", vals[0], 0.1, 5000)
    p.decelr = _check_range("AccelR", vals[1], 0.1, 5000) if len(vals) > 1 else p.accelr


# ---- frames ----------------------------------------------------------------------------------------------
def _point_arg(interp, v, what) -> Point:
    if isinstance(v, Point):
        return v
    raise SpelRuntimeError(2252, f"{what} needs a point, got {V.type_name(v)}")


@command("tlset")
def _tlset(interp, frame, stmt):
    n, p = _values(interp, frame, stmt, 2, 2)
    interp.ctl.tool_set(_num(n), _point_arg(interp, p, "TLSet"))


@command("tool")
def _tool(interp, frame, stmt):
    (n,) = _values(interp, frame, stmt, 1, 1)
    interp.ctl.tool_select(_num(n))


@command("tlclr")
def _tlclr(interp, frame, stmt):
    for n in _values(interp, frame, stmt, 1, 16):
        interp.ctl.tool_clear(_num(n))


@command("ecpset")
def _ecpset(interp, frame, stmt):
    n, p = _values(interp, frame, stmt, 2, 2)
    interp.ctl.ecp_set(_num(n), _point_arg(interp, p, "ECPSet"))


@command("ecp")
def _ecp(interp, frame, stmt):
    (n,) = _values(interp, frame, stmt, 1, 1)
    interp.ctl.ecp_select(_num(n))


@command("ecpclr")
def _ecpclr(interp, frame, stmt):
    for n in _values(interp, frame, stmt, 1, 16):
        interp.ctl.ecp_clear(_num(n))


