"""The tracing core driven from another thread: for front ends that are not a terminal (a server, an editor).

:class:`ThreadedTracer` runs the program in its own thread. Each stop is posted as a :class:`Stop` (and the end
of the program as an :class:`Ended`); the program then waits, inside the hook, for requests from the driving
thread. Requests run *in the program's thread*, because only that thread may move the simulated clock (a
``Go`` typed while stopped waits on the scheduler like the program would)::

    dbg = ThreadedTracer(interp)
    stop = dbg.start()                  # Stop(kind="line", line=..., function="main", reason="step")
    dbg.request("break", "test.prg", 12)
    stop = dbg.request("continue")      # the next Stop, or Ended
    dbg.request("eval", "x * 2, P1")    # [value, Point]

Requests: ``step``, ``next``, ``until LINE``, ``finish``, ``walk``, ``continue``, ``quit`` (these resume and
return the next event); ``break FILE LINE [COND]``, ``break_function NAME [COND]``, ``delete N``, ``eval TEXT``,
``execute TEXT``, ``stack`` (these return their result; errors are raised in the driving thread).
Waiting here is thread hand-off only: the simulated clock does not depend on it.
"""
from __future__ import annotations

import queue
from dataclasses import dataclass, field

from ..errors import SpelError
from ..interp.scheduler import start_thread
from .core import DebuggerQuit, Tracer, parse_expressions

RESUMING = ("step", "next", "until", "finish", "walk", "continue", "quit")
HANDOFF_TIMEOUT = 600.0  # s of wall time before a missing answer is taken for a dead program thread


@dataclass
class Stop:
    """The program stopped: ``kind`` line | return | exception, where (``file``, ``line``, ``function``, task
    number) and why (``reason`` break | step | next | until | walk; breakpoint numbers; returned value; error)."""

    kind: str
    task: int
    file: str
    line: int
    function: str
    reason: str = ""
    breakpoints: list = field(default_factory=list)
    value: object = None
    error: SpelError | None = None


@dataclass
class Ended:
    """The program ended: normally (``error`` None), with an error, or because the driver quit."""

    error: SpelError | None = None
    quit: bool = False


class ThreadedTracer(Tracer):
    def __init__(self, interp):
        super().__init__(interp)
        self._events: queue.Queue = queue.Queue()
        self._requests: queue.Queue = queue.Queue()
        self._context = None  # (task, stack) of the current stop
        self.ended = False

    # ---- driving thread ---------------------------------------------------------------------------------
    def start(self, function: str = "main"):
        """Run the program in a thread; returns its first event (a Stop before the first statement)."""
        self.attach()

        def body():
            try:
                self.interp.run(function)
                event = Ended()
            except DebuggerQuit:
                event = Ended(quit=True)
            except SpelError as e:
                event = Ended(error=e)
            self.ended = True
            self._events.put(event)

        start_thread(body, "spel-debuggee", daemon=True)
        return self.wait()

    def wait(self):
        return self._events.get(timeout=HANDOFF_TIMEOUT)

    def request(self, name: str, *args):
        """Ask the stopped program to do ``name``; resuming requests return the next event."""
        if self.ended:
            raise RuntimeError("the program has ended")
        reply: queue.Queue = queue.Queue()
        self._requests.put((name, args, reply))
        ok, value = reply.get(timeout=HANDOFF_TIMEOUT)
        if not ok:
            raise value
        return self.wait() if name in RESUMING else value

    # ---- program thread ---------------------------------------------------------------------------------
    def user_line(self, task, frame, stmt, reason, breakpoints):
        self._serve(Stop("line", task.number, stmt.span.file, stmt.span.line, frame.function.name, reason,
                         [bp.number for bp in breakpoints]), task, list(task.frames))

    def user_return(self, task, frame, caller, value):
        span = caller.span
        self._serve(Stop("return", task.number, span.file, span.line, caller.function.name, "finish", value=value),
                     task, task.frames[:task.frames.index(frame)])

    def user_exception(self, task, frame, stmt, error):
        self._serve(Stop("exception", task.number, stmt.span.file, stmt.span.line, frame.function.name,
                         error=error), task, list(task.frames))

    def _serve(self, stop: Stop, task, stack):
        self._context = (task, stack)
        self._events.put(stop)
        while True:
            name, args, reply = self._requests.get()
            try:
                reply.put((True, self._handle(name, args)))
            except (SpelError, ValueError, TypeError) as exc:
                reply.put((False, exc))
                continue
            if name in RESUMING:
                self._context = None
                return

    def _handle(self, name, args):
        task, stack = self._context
        frame = stack[-1]
        if name == "step":
            self.set_step(task)
        elif name == "next":
            self.set_next(task, frame)
        elif name == "until":
            self.set_until(task, frame, int(args[0]))
        elif name == "finish":
            if len(stack) < 2:
                raise ValueError("finish: the outermost function has no caller")
            self.set_return(task, frame)
        elif name == "walk":
            self.set_walk(task)
        elif name == "continue":
            self.set_continue()
        elif name == "quit":
            self.set_quit()
        elif name == "break":
            return self.set_breakpoint(args[0], int(args[1]), cond=args[2] if len(args) > 2 else None).number
        elif name == "break_function":
            return self.set_breakpoint(function=args[0], cond=args[1] if len(args) > 1 else None).number
        elif name == "delete":
            return self.delete_breakpoint(args[0]).number
        elif name == "eval":
            return [self.evaluate(e, frame) for e in parse_expressions(args[0])]
        elif name == "execute":
            self.run_statements(args[0], frame)
        elif name == "stack":
            return [(f.function.name, f.span.file, f.span.line) for f in stack]
        else:
            raise ValueError(f"unknown request {name!r}")
        return None


__all__ = ["ThreadedTracer", "Stop", "Ended"]
