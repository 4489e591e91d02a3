"""Motion statements (Go, Move, Arc, Arc3, Jump..., Pass): evaluate the targets and modifiers, hand them to the
controller, and wait on the scheduler for the motion's ticks."""
from __future__ import annotations

from ..errors import SpelRuntimeError
from ..syntax import ast as A


def exec_motion(interp, stmt: A.Motion, frame):
    m = stmt.mods
    targets = [interp.eval_point(t, frame) for t in stmt.targets]
    unsupported = [k for k in ("sync", "ljm", "limz", "till", "find", "sense") if getattr(m, k)]
    if m.parallel or m.arch is not None or unsupported:
        what = (unsupported or ["parallel processing" if m.parallel else "C (arch)"])[0]
        raise SpelRuntimeError(3006, f"{stmt.command.capitalize()} modifier {what} is not emulated yet")
    ticks = interp.ctl.motion(stmt.command, targets, line=stmt.span.line, now_tick=interp.sched.tick, ecp=m.ecp,
                              rot=m.rot, cp=m.cp)
    interp.sched.sleep(ticks)


def exec_pass(interp, stmt: A.Pass, frame):
    raise SpelRuntimeError(3006, "Pass is not emulated yet")
