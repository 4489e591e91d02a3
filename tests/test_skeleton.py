"""The paper's ECP program end to end, and the geometric invariants of Move, Move ECP and Arc ECP."""
import numpy as np
import pytest

from spel.kinematics.frames import inv_pose, pose_from_xyzuvw, xyzuvw_from_pose
from spel.kinematics.robot import load_robot
from spel.points import read_pts

from helpers import (PROGRAMS, assert_continuous, assert_on_circle, assert_on_line, ecp_in_part, run_source)

PAPER = (PROGRAMS / "paper_ecp.prg").read_text()
PAPER_PTS = (PROGRAMS / "paper_ecp.pts").read_text()
E = pose_from_xyzuvw(200, 200, 200, 0, 0, 0)  # ECPSet 1, XY(200, 200, 200, 0, 0, 0)
TOOL = pose_from_xyzuvw(0, 0, 100, 0, 0, 0)  # TLSet 1, XY(0, 0, 100, 0, 0, 0)


@pytest.fixture(scope="module")
def paper():
    out, ctl, interp = run_source(PAPER, points=PAPER_PTS)
    return out, ctl


def _segment(ctl, line):
    t, lines, q, pose = ctl.trace.arrays()
    idx = np.nonzero(lines == line)[0]
    # include the sample before the segment: the motion's start state
    return t[idx[0] - 1:idx[-1] + 1], q[idx[0] - 1:idx[-1] + 1], pose[idx[0] - 1:idx[-1] + 1]


def _contact(point_no):
    """The taught contact: the ECP in the part frame at a taught point, from the point file alone."""
    p = read_pts(PROGRAMS / "paper_ecp.pts")[point_no]
    return (inv_pose(pose_from_xyzuvw(*p.coords)) @ E)[:3, 3]


def test_prints_in_order(paper):
    out, _ = paper
    assert out.splitlines() == ["contact at P1", "edge done", "arc done"]


def test_taught_contacts_are_where_the_program_says():
    # programs/paper_ecp.prg: contacts (-40, 0, 0), (40, 0, 0), (0, 40, 0) in the part frame
    assert np.allclose(_contact(1), [-40, 0, 0], atol=1e-3)
    assert np.allclose(_contact(2), [40, 0, 0], atol=1e-3)
    assert np.allclose(_contact(3), [0, 40, 0], atol=1e-3)


def test_move_ecp_keeps_the_ecp_on_the_line_in_the_part_frame_at_speeds(paper):
    _, ctl = paper
    t, q, _ = _segment(ctl, 23)  # Move P2 ECP
    e = ecp_in_part(ctl.robot, q, TOOL, E)[:, :3, 3]
    assert_on_line(e, _contact(1), _contact(2), tol=0.01)
    speed = np.linalg.norm(np.diff(e, axis=0), axis=1) / np.diff(t)
    assert speed.max() == pytest.approx(50.0, rel=1e-3)  # SpeedS 50
    # and the TCP itself does not move on a straight line (the orientation changes)
    tcp = (ctl.robot.fk(q) @ TOOL)[:, :3, 3]
    a, b = tcp[0], tcp[-1]
    d = (b - a) / np.linalg.norm(b - a)
    off = np.linalg.norm((tcp - a) - np.outer((tcp - a) @ d, d), axis=1)
    assert off.max() > 1.0


def test_arc_ecp_keeps_the_ecp_on_the_circle_through_the_contacts(paper):
    _, ctl = paper
    t, q, _ = _segment(ctl, 25)  # Arc P3, P1 ECP
    e = ecp_in_part(ctl.robot, q, TOOL, E)[:, :3, 3]
    assert_on_circle(e, _contact(2), _contact(3), _contact(1), tol=0.01)
    # it goes through the middle contact and ends at the first
    assert np.linalg.norm(e - _contact(3), axis=1).min() < 0.05
    assert np.allclose(e[-1], _contact(1), atol=1e-3)
    speed = np.linalg.norm(np.diff(e, axis=0), axis=1) / np.diff(t)
    assert speed.max() == pytest.approx(50.0, rel=1e-3)


def test_pose_columns_agree_with_fk_of_joint_columns(paper):
    _, ctl = paper
    t, lines, q, pose = ctl.trace.arrays()
    moving = lines > 0  # the start state is reported in Tool 0, every later sample in Tool 1
    fk = xyzuvw_from_pose(ctl.robot.fk(q[moving]) @ TOOL)
    assert np.allclose(fk[:, :3], pose[moving, :3], atol=1e-6)
    assert np.allclose(xyzuvw_from_pose(ctl.robot.fk(q[:1]))[0], pose[0], atol=1e-6)


def test_joints_are_continuous_and_samples_at_fixed_dt(paper):
    _, ctl = paper
    t, _, q, _ = ctl.trace.arrays()
    assert np.allclose(np.diff(t), 0.001)
    assert_continuous(q, 0.001, ctl.robot.vmax)


def test_plain_move_keeps_the_tcp_on_a_straight_line():
    src = """
Function main
    Motor On
    Power High
    SpeedS 200
    AccelS 1000, 1000
    Go XY(300, 100, 400, 0, 0, 180)
    Move XY(100, 350, 250, 30, 20, 170)
Fend
"""
    _, ctl, _ = run_source(src)
    t, q, _ = _segment(ctl, 8)  # the Move (line 8: the source starts with an empty line)
    tcp = ctl.robot.fk(q)[:, :3, 3]
    assert_on_line(tcp, [300, 100, 400], [100, 350, 250], tol=0.01)
    speed = np.linalg.norm(np.diff(tcp, axis=0), axis=1) / 0.001
    assert speed.max() == pytest.approx(200.0, rel=1e-3)


@pytest.mark.parametrize("body,number,line", [
    ("Go XY(2000, 0, 0, 0, 0, 180)", 4010, 4),           # 2 m away: out of reach
    ("Go JA(0, 0, 0, 0, 170, 0)", 4001, 4),              # J5 range is +-135
    ("Move XY(1000, 0, 300, 0, 0, 180)", 4010, 4),       # the target is out of reach: refused before moving
])
def test_refusals_have_a_number_and_a_line(body, number, line):
    from spel.errors import SpelError

    src = f"Function main\n    Motor On\n    Go XY(300, 0, 300, 0, 0, 180)\n    {body}\nFend\n"
    with pytest.raises(SpelError) as err:
        run_source(src)
    assert err.value.number == number
    assert err.value.span.line == line


def test_cp_joint_overspeed_stops_with_4012_and_keeps_the_samples():
    from spel.errors import SpelError

    # 2 mm at 2000 mm/s take about 0.02 s; turning U by 170 deg in that time needs J6 far above 852 deg/s
    src = """Function main
    Motor On
    Power High
    SpeedS 2000
    AccelS 25000, 25000
    Go XY(300, 0, 300, 0, 0, 180)
    Move XY(302, 0, 300, 170, 0, 180)
Fend
"""
    import io
    from spel.controller import Controller
    from spel.interp.interpreter import Interpreter
    from spel.interp.program import Program
    from spel.kinematics.robot import load_robot
    from spel.syntax.parser import parse_text

    ctl = Controller(load_robot("cx4"))
    interp = Interpreter(Program.build([parse_text(src, "t.prg")]), ctl, out=io.StringIO())
    with pytest.raises(SpelError) as err:
        interp.run()
    assert err.value.number == 4012 and err.value.span.line == 7
    t, lines, q, _ = ctl.trace.arrays()
    assert (lines == 6).sum() > 0  # the Go is in the trace, up to the stop
