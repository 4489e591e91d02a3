"""Command statements (``Name arg, arg``): controller settings, frames, points, I/O, tasks.

``COMMANDS`` maps a lower-case command name to ``handler(interp, frame, stmt)``; ``stmt.args`` are the
argument expressions (``None`` for an empty argument). Unknown names fall through to user functions, then to
error 3006 ("not emulated").
"""
from __future__ import annotations

import math
from pathlib import Path

from ..errors import SpelRuntimeError
from ..points import Point, read_pts, write_pts
from ..syntax import ast as A
from . import values as V
from .scheduler import NEVER

COMMANDS: dict[str, object] = {}


def command(*names):
    def deco(f):
        for n in names:
            COMMANDS[n] = f
        return f

    return deco


def _values(interp, frame, stmt, lo, hi):
    args = stmt.args
    if not lo <= len(args) <= hi or any(a is None for a in args[:lo]):
        want = f"{lo}" if lo == hi else f"{lo} to {hi}"
        raise SpelRuntimeError(2264, f"{stmt.name} takes {want} arguments, got {len(args)}")
    return [None if a is None else interp.eval(a, frame) for a in args]


def _num(v, what="argument"):
    return V.number(v, what)


def _onoff(v, name) -> bool:
    if isinstance(v, bool):
        return v
    x = _num(v)
    if x not in (0, 1):
        raise SpelRuntimeError(2264, f"{name} takes On or Off")
    return x == 1


# ---- points ----------------------------------------------------------------------------------------------
@command("here")
def _here(interp, frame, stmt):
    """``Here P1``: teach the current position into a point."""
    if len(stmt.args) != 1 or stmt.args[0] is None:
        raise SpelRuntimeError(2264, "Here takes one point")
    interp.assign(stmt.args[0], interp.ctl.here(), frame)


@command("pdel")
def _pdel(interp, frame, stmt):
    vals = [int(_num(v)) for v in _values(interp, frame, stmt, 1, 2)]
    lo, hi = vals[0], vals[-1]
    for k in range(lo, hi + 1):
        interp.ctl.points.pop(k, None)


@command("clearpoints")
def _clearpoints(interp, frame, stmt):
    interp.ctl.points.clear()
    interp.ctl.labels.clear()


def _resolve_file(interp, name: str) -> Path:
    base = Path(getattr(interp, "base_dir", ".") or ".")
    from ..syntax.preprocess import find_file_nocase

    found = find_file_nocase(base, name)
    return found if found is not None else base / name


@command("loadpoints")
def _loadpoints(interp, frame, stmt):
    vals = _values(interp, frame, stmt, 1, 2)
    name = vals[0]
    if not isinstance(name, str):
        raise SpelRuntimeError(2252, "LoadPoints needs a file name")
    path = _resolve_file(interp, name)
    if not path.exists():
        raise SpelRuntimeError(7003, f"point file {name} not found")
    interp.ctl.points.clear()
    interp.ctl.labels.clear()
    interp.ctl.load_points(read_pts(path))


@command("savepoints")
def _savepoints(interp, frame, stmt):
    (name,) = _values(interp, frame, stmt, 1, 1)
    if not isinstance(name, str):
        raise SpelRuntimeError(2252, "SavePoints needs a file name")
    from ..trace import write_text_atomic

    write_text_atomic(_resolve_file(interp, name), write_pts(interp.ctl.points, interp.ctl.robot.n))


# ---- I/O -------------------------------------------------------------------------------------------------
def _bitno(v):
    k = int(_num(v))
    if k < 0 or k > 65535:
        raise SpelRuntimeError(2263, f"output number {k} out of range")
    return k


def _set_bit(interp, table, stmt, frame, value):
    vals = _values(interp, frame, stmt, 1, 4)
    bit = _bitno(vals[0])
    table[bit] = value
    if len(vals) > 1 and vals[1] is not None:  # On bit, time: a pulse
        t = _num(vals[1])
        if t < 0:
            raise SpelRuntimeError(2266)
        interp.sched.sleep(int(round(t / interp.dt)))
        table[bit] = 1 - value


@command("on")
def _on(interp, frame, stmt):
    _set_bit(interp, interp.ctl.outputs, stmt, frame, 1)


@command("off")
def _off(interp, frame, stmt):
    _set_bit(interp, interp.ctl.outputs, stmt, frame, 0)


@command("memon")
def _memon(interp, frame, stmt):
    _set_bit(interp, interp.ctl.memio, stmt, frame, 1)


@command("memoff")
def _memoff(interp, frame, stmt):
    _set_bit(interp, interp.ctl.memio, stmt, frame, 0)


def _set_port(table, port, value, width):
    for i in range(width):
        table[port * width + i] = (value >> i) & 1


@command("out")
def _out(interp, frame, stmt):
    port, value = _values(interp, frame, stmt, 2, 2)
    _set_port(interp.ctl.outputs, int(_num(port)), int(_num(value)), 8)


@command("outw")
def _outw(interp, frame, stmt):
    port, value = _values(interp, frame, stmt, 2, 2)
    _set_port(interp.ctl.outputs, int(_num(port)), int(_num(value)), 16)


@command("memout")
def _memout(interp, frame, stmt):
    port, value = _values(interp, frame, stmt, 2, 2)
    _set_port(interp.ctl.memio, int(_num(port)), int(_num(value)), 8)


@command("tmreset")
def _tmreset(interp, frame, stmt):
    vals = _values(interp, frame, stmt, 0, 1)
    if not hasattr(interp, "timers"):
        interp.timers = {}
    interp.timers[int(_num(vals[0])) if vals else 0] = interp.sched.tick


# ---- statements with their own AST node, implemented here -------------------------------------------------
def wait_statement(interp, frame, stmt: A.Wait):
    args = stmt.args
    if len(args) == 1 and _is_time(interp, args[0], frame):
        t = _num(interp.eval(args[0], frame))
        if not 0 <= t <= 2147483:
            raise SpelRuntimeError(2266, f"Wait {t:g}: time out of range (0-2147483 s)")
        interp.sched.sleep(int(round(t / interp.dt)))
        interp.task.timed_out = False
        return
    cond = args[0]
    timeout = NEVER
    if len(args) > 1:
        timeout = int(round(_num(interp.eval(args[1], frame)) / interp.dt))
    ok = interp.sched.wait_until(lambda: V.truth(interp.eval(cond, frame)), timeout)
    interp.task.timed_out = not ok
    if not ok and len(args) == 1:
        raise SpelRuntimeError(2280)


def _is_time(interp, expr, frame) -> bool:
    """``Wait 0.5`` waits a time; ``Wait Sw(1) = On`` (a comparison or a Boolean) waits for a condition."""
    if isinstance(expr, A.BinOp) and expr.op in ("=", "<>", "><", "<", ">", "<=", ">=", "and", "or", "xor"):
        return False
    if isinstance(expr, A.UnOp) and expr.op == "not":
        return False
    v = interp.eval(expr, frame)
    return not isinstance(v, bool)


def xqt_statement(interp, frame, stmt: A.Xqt):
    args = list(stmt.args)
    if args and isinstance(args[-1], A.Name) and args[-1].key in ("normal", "nopause", "noemgabort"):
        args = args[:-1]
    if not args or len(args) > 2:
        raise SpelRuntimeError(2264, "Xqt [task,] function[(args)]")
    number = int(_num(interp.eval(args[0], frame))) if len(args) == 2 else None
    target = args[-1]
    if isinstance(target, A.Name):
        name, fargs = target.name, []
    elif isinstance(target, A.Call):
        name, fargs = target.name, target.args
    else:
        raise SpelRuntimeError(2264, "Xqt needs a function name")
    fn = interp.program.functions.get(name.lower())
    if fn is None:
        raise SpelRuntimeError(3002, f"Function {name} is not defined")
    values = [interp.eval(a, frame) for a in fargs]

    def body(task):
        from .interpreter import TaskErrorState

        interp.errors[task.number] = TaskErrorState()
        interp.call_function(fn, values, None, stmt.span, values=True)

    interp.sched.spawn(number, fn.name, body)


def port_write(interp, port, text):
    if isinstance(port, tuple):
        port = port[1]
    files = getattr(interp, "files", {})
    f = files.get(int(_num(port)))
    if f is None:
        raise SpelRuntimeError(2264, f"port #{port} is not open")
    f.write(text)


def input_statement(interp, frame, stmt: A.Input):
    args = list(stmt.args)
    if args and isinstance(args[0], A.Port):
        raise SpelRuntimeError(3006, "Input # from files and ports is not emulated yet")
    for target in args:
        line = interp.inp.readline()
        if line == "":
            raise SpelRuntimeError(2264, "Input: no more input (end of file)")
        line = line.rstrip("\r\n")
        var = interp.reference(target, frame)
        if var is not None and var.type == "string":
            interp.assign(target, line, frame)
        else:
            from .builtins import FUNCTIONS

            interp.assign(target, FUNCTIONS["val"](interp, [A.Str(stmt.span, line)], frame, stmt), frame)
