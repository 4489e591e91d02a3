"""Behaviour across the interpreter, the scheduler and the controller (found while integrating the parts)."""
import numpy as np
import pytest

from helpers import run_source
from spel.errors import SpelError


def test_an_unhandled_error_in_an_xqt_task_ends_main_at_once():
    src = """Function main
    Xqt 2, worker
    Wait Sw(3) = On
    Print "main went on"
Fend
Function worker
    Integer a
    Wait 0.5
    a = 1 / 0
Fend
"""
    with pytest.raises(SpelError) as err:
        run_source(src)
    assert err.value.number == 2242 and err.value.span.line == 9


def test_samples_held_during_a_wait_carry_the_wait_line():
    src = "Function main\n    Motor On\n    Wait 0.5\n    Go JA(10, 0, 0, 0, 0, 0)\n    Wait 0.25\nFend\n"
    _, ctl, interp = run_source(src, dt=0.01)
    t, line, q, _ = ctl.trace.arrays()
    assert (line == 3).sum() == 50  # Wait 0.5 at dt 0.01: ticks 1..50
    assert (line == 5).sum() == 25  # the trailing Wait 0.25: 25 samples after the Go
    assert line[-1] == 5 and np.isclose(t[-1], interp.sched.tick * 0.01)


def test_wait_on_an_io_function_alone_waits_for_it_to_come_on():
    # Wait MemSw(1) is a condition (like Wait MemSw(1) = On), not "Wait 0 seconds"
    src = """Function main
    Xqt 2, setter
    Wait MemSw(1)
    Print Tmr(0)
Fend
Function setter
    Wait 0.3
    MemOn 1
Fend
"""
    out, _, _ = run_source(src)
    assert float(out.strip()) == pytest.approx(0.3)


def test_here_has_no_forward_kinematics_noise():
    out, _, _ = run_source("Function main\n    Print CX(Here); \" \"; CY(Here)\nFend\n".replace('; " "; ', ', " ", '))
    assert out.strip() == "0 412.5"  # CX4 zero pose: flange at X 0, Y 412.5


def test_a_motion_modifier_nothing_emulates_is_3006_naming_it():
    src = "Function main\n    Motor On\n    Move XY(300, 0, 300, 0, 0, 180) FC1\nFend\n"
    with pytest.raises(SpelError) as err:
        run_source(src)
    assert err.value.number == 3006 and "FC1" in err.value.message and err.value.span.line == 3


@pytest.mark.parametrize("src,line", [
    # line 5 is the ElseIf whose condition fails (1 / 0), not the If on line 3
    ("Function main\n    Integer a\n    If a = 1 Then\n        Print 1\n    ElseIf 1 / a = 2 Then\n"
     "        Print 2\n    EndIf\nFend\n", 5),
    # line 5 is the Loop While line
    ("Function main\n    Integer a\n    Do\n        a = a + 1\n    Loop While 1 / (a - 1) > 0\nFend\n", 5),
])
def test_an_error_in_a_block_condition_is_reported_at_its_own_line(src, line):
    with pytest.raises(SpelError) as err:
        run_source(src)
    assert err.value.number == 2242 and err.value.span.line == line
