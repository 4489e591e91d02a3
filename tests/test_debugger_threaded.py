"""The tracing core driven from another thread (the way a server or an editor drives it)."""
import io

import numpy as np
import pytest

from spel.controller import Controller
from spel.debugger.threaded import Ended, Stop, ThreadedTracer
from spel.errors import SpelError
from spel.interp.interpreter import Interpreter
from spel.interp.program import Program
from spel.kinematics.robot import load_robot
from spel.syntax.parser import parse_text

SRC = """\
Function Twice(a As Integer) As Integer
    Twice = a * 2
Fend

Function main
    Integer s
    Motor On
    s = Twice(21)
    Go XY(300, 0, 400, 0, 90, 0)
    Print s
    s = s / 0
Fend
"""  # 2 Twice =, 6 Integer s, 7 Motor On, 8 s = Twice(21), 9 Go, 10 Print s, 11 s = s / 0


def tracer():
    interp = Interpreter(Program.build([parse_text(SRC, "test.prg")]), Controller(load_robot("cx4")),
                         out=io.StringIO())
    return ThreadedTracer(interp)


def test_a_session_driven_from_another_thread():
    dbg = tracer()
    assert dbg.start() == Stop("line", 1, "test.prg", 7, "main", "step")
    assert dbg.request("break_function", "Twice") == 1
    assert dbg.request("continue") == Stop("line", 1, "test.prg", 2, "Twice", "break", [1])
    assert dbg.request("stack") == [("main", "test.prg", 8), ("Twice", "test.prg", 2)]
    assert dbg.request("eval", "a, a + 1") == [21, 22]
    assert dbg.request("finish") == Stop("return", 1, "test.prg", 8, "main", "finish", value=42)
    assert dbg.request("walk") == Stop("line", 1, "test.prg", 10, "main", "walk")
    assert np.allclose(dbg.interp.ctl.here().coords[:3], (300, 0, 400), atol=1e-6)
    dbg.request("execute", "s = 5")
    stop = dbg.request("continue")
    assert (stop.kind, stop.line, stop.error.number) == ("exception", 11, 2242)
    assert dbg.interp.out.getvalue() == "5\n"
    end = dbg.request("continue")
    assert isinstance(end, Ended) and end.error.number == 2242
    with pytest.raises(RuntimeError, match="has ended"):
        dbg.request("step")


def test_errors_of_requests_reach_the_driver_and_the_stop_goes_on():
    dbg = tracer()
    dbg.start()
    with pytest.raises(SpelError, match="2252|3004"):
        dbg.request("eval", "nosuch")
    with pytest.raises(ValueError, match="has no statement"):
        dbg.request("break", "test.prg", 4)
    with pytest.raises(ValueError, match="outermost"):
        dbg.request("finish")
    assert dbg.request("next") == Stop("line", 1, "test.prg", 8, "main", "next")
    assert dbg.request("quit") == Ended(quit=True)
