"""The Command Window: loose SPEL+ statements run at once against one persistent controller.

Points, tools, ECPs, variables and the robot's position persist between calls, as in RC+'s Command Window. Used
by ``spel shell``, by the debugger after the program has ended and by the Remote Ethernet server's ``$Execute``.

Besides every statement a program may contain, the window knows the commands RC+ users type there to look at
the robot: ``Where [local]`` (the current position, ``X:  300.000 Y: ...  /R /0``) and ``PList [first[, last]]``
(``P1 = XY(...) /R /0``, one line per defined point). Its clock follows the controller's, so a controller
shared with a program (or a remote client) never records samples back in time.
"""
from __future__ import annotations

import io
import threading

from .controller import Controller
from .errors import Span, SpelRuntimeError
from .interp import values as V
from .interp.interpreter import Frame, Interpreter
from .interp.program import Program
from .kinematics.frames import inv_pose, xyzuvw_from_pose
from .kinematics.robot import load_robot
from .syntax import ast as A
from .syntax.parser import parse_statements

COMMAND_FUNCTION = "<command>"


class Console:
    """``execute(text) -> printed output``; raises :class:`spel.errors.SpelError` on a SPEL+ error."""

    def __init__(self, robot: str = "cx4", program: Program | None = None, controller: Controller | None = None,
                 dt: float = 0.001, record: bool = True):
        self.ctl = controller or Controller(load_robot(robot), dt=dt, record=record)
        self.program = program or Program.build([])
        self.out = io.StringIO()
        self.interp = Interpreter(self.program, self.ctl, out=self.out)
        self.task = self.interp.sched.main_task(COMMAND_FUNCTION)
        self.function = A.Function(COMMAND_FUNCTION, [], None, [], Span(COMMAND_FUNCTION, 1))
        self.frame = Frame(self.function, {}, self.task)
        self.task.frames.append(self.frame)
        self.lock = threading.Lock()
        self.window_commands = {"where": self._where, "plist": self._plist}

    def execute(self, text: str) -> str:
        with self.lock:
            stmts = parse_statements(text.rstrip("\n") + "\n", COMMAND_FUNCTION)
            start = len(self.out.getvalue())
            sched = self.interp.sched
            if self.ctl.tick > sched.tick:
                sched.tick = self.ctl.tick
            for s in stmts:
                if isinstance(s, A.Decl):
                    for v in s.vars:
                        self.frame.locals[v.name.lower()] = self.interp._new_var(s.type, v, self.frame)
            try:
                for group in self._groups(stmts):
                    if isinstance(group, A.Command):
                        self.frame.stmt = group
                        try:
                            self.window_commands[group.key](group)
                        except SpelRuntimeError as e:
                            e.span = e.span or group.span
                            raise
                    else:
                        self.interp.run_block(group, self.frame)
            finally:
                self.ctl.advance(sched.tick, self.frame.line)
            return self.out.getvalue()[start:]

    def _groups(self, stmts):
        """Runs of ordinary statements (lists) and the window's own commands (single Command nodes)."""
        run: list = []
        for s in stmts:
            if isinstance(s, A.Command) and s.key in self.window_commands and s.key not in self.interp.commands:
                if run:
                    yield run
                    run = []
                yield s
            else:
                run.append(s)
        if run:
            yield run

    # ---- the window's own commands --------------------------------------------------------------------
    def _args(self, stmt, most):
        if len(stmt.args) > most or any(a is None for a in stmt.args):
            raise SpelRuntimeError(2264, f"{stmt.name} takes at most {most} argument{'s' if most > 1 else ''}")
        return [int(V.number(self.interp.eval(a, self.frame))) for a in stmt.args]

    def _six(self) -> bool:
        return self.ctl.robot.kind != "scara"

    def _where(self, stmt):
        """``Where [local]``: the current position of the Tool, in robot coordinates or in local n."""
        (local,) = self._args(stmt, 1) or [0]
        here = self.ctl.here()
        coords = here.coords
        if local:
            if local not in self.ctl.locals:
                raise SpelRuntimeError(2222, f"Local {local} is not defined")
            coords = tuple(float(c) for c in xyzuvw_from_pose(inv_pose(self.ctl.locals[local]) @ here.pose))
        names = "XYZUVW" if self._six() else "XYZU"
        text = " ".join(f"{n}: {c + 0.0:8.3f}" for n, c in zip(names, coords))
        flags = here.config.flags_text()
        self.interp.write(f"{text} {flags + ' ' if flags else ''}/{local}\n")

    def _plist(self, stmt):
        """``PList [first[, last]]``: the defined points, ``P1 = XY(...) /R /0``, in number order."""
        args = self._args(stmt, 2)
        lo, hi = (args + [args[0]])[:2] if args else (0, 999)
        for n in sorted(self.ctl.points):
            if lo <= n <= hi:
                p = self.ctl.points[n]
                if p.joints is not None:
                    body = "JA(" + ", ".join(f"{q + 0.0:.3f}" for q in p.joints) + ")"
                else:
                    body = p.format_xy(self._six())
                self.interp.write(f"P{n} = {body}\n")
