"""Tool, Local (three forms), Base, relative motions (BGo/BMove/TGo/TMove), ECP on every command that takes it,
and the refusals for undefined frames. Expected positions are worked out by hand."""
import math

import numpy as np
import pytest

from spel.errors import SpelError
from spel.kinematics.frames import inv_pose, pose_from_xyzuvw

from helpers import assert_on_circle, assert_on_line, run_source

SCARA = "Function main\n Motor On\n Power High\n Speed 50\n Accel 50, 50\n SpeedS 200\n AccelS 2000\n"


def _end(ctl):
    return ctl.trace.arrays()[3][-1]


def test_bmove_offsets_in_the_local_frame():
    # reference: Local 1, XY(0,0,0,45) at XY(300,300,-20,0): BMove XY(0,50,0,0) /1 moves 50 mm along local Y,
    # i.e. (-50 sin 45, 50 cos 45) = (-35.355, 35.355) in base coordinates
    src = SCARA + " Local 1, XY(0, 0, 0, 45)\n Go XY(300, 300, -20, 0)\n BMove XY(0, 50, 0, 0) /1\nFend\n"
    _, ctl, _ = run_source(src, robot="gx8")
    x, y, z, u = _end(ctl)[:4]
    assert (x, y, z, u) == pytest.approx((300 - 50 / math.sqrt(2), 300 + 50 / math.sqrt(2), -20, 0), abs=1e-6)


def test_tmove_and_tgo_move_in_the_tool_frame():
    # SCARA Tool 0 Z is parallel to base Z: TMove XY(0,0,-30,0) from Z -20 ends at Z -50
    src = SCARA + " Go XY(300, 100, -20, 30)\n TMove XY(0, 0, -30, 0)\n Print CZ(Here)\n" \
                  " TGo XY(10, 0, 0, 0)\n Print CX(Here), \" \", CY(Here)\nFend\n"
    out, ctl, _ = run_source(src, robot="gx8")
    lines = out.split()
    assert float(lines[0]) == pytest.approx(-50)
    # TGo 10 mm along the tool's X, which is rotated by U = 30 deg
    assert float(lines[1]) == pytest.approx(300 + 10 * math.cos(math.radians(30)), abs=1e-6)
    assert float(lines[2]) == pytest.approx(100 + 10 * math.sin(math.radians(30)), abs=1e-6)


def test_relative_moves_keep_the_hand_flag():
    src = SCARA + " Go XY(300, 100, -20, 0) /L\n BMove XY(-30, 40, 0, 0)\n Print Here\nFend\n"
    out, ctl, _ = run_source(src, robot="gx8")
    assert "/L" in out and ctl.q[1] > 0  # lefty: J2 > 0 on the GX8


def test_point_in_a_local_frame():
    # Local 1 at (300, 0, -20) turned by U 90: local (10, 0) is base (300, 10)
    src = SCARA + " Local 1, XY(300, 0, -20, 90)\n Go XY(10, 0, 0, 0) /1\nFend\n"
    _, ctl, _ = run_source(src, robot="gx8")
    assert _end(ctl)[:4] == pytest.approx((300, 10, -20, 90), abs=1e-6)


def test_the_three_local_forms_agree():
    pts = (" P11 = XY(0, 0, 0, 0)\n P12 = XY(100, 0, 0, 0)\n"
           " P21 = XY(300, 0, -20, 90)\n P22 = XY(300, 100, -20, 90)\n P23 = XY(200, 0, -20, 90)\n")
    src = (SCARA + pts + " Local 1, XY(300, 0, -20, 90)\n Local 2, (P11:P21), (P12:P22)\n"
           " Local 3, P21, P22, P23\n Print Local(1)\n Print Local(2)\n Print Local(3)\nFend\n")
    out, _, _ = run_source(src, robot="gx8")
    a, b, c = out.strip().splitlines()
    assert a == b == c == "XY(300.000, 0.000, -20.000, 90.000, 0.000, 0.000) /0"


def test_at_local_converts_a_point_and_localclr_removes_the_local():
    src = SCARA + (" Local 1, XY(100, 100, 0, 0)\n P1 = XY(350, 0, -20, 0)\n Print P1 @1\n LocalClr 1\n"
                   " Go XY(0, 0, 0, 0) /1\nFend\n")
    with pytest.raises(SpelError) as err:
        run_source(src, robot="gx8")
    assert err.value.number == 2222 and err.value.span.line == 12
    out, _, _ = run_source(src.replace(" LocalClr 1\n Go XY(0, 0, 0, 0) /1\n", ""), robot="gx8")
    assert out.startswith("XY(250.000, -100.000, -20.000, 0.000")  # the reference's Where 1 example


def test_base_shifts_every_cartesian_coordinate():
    # Base XY(100, 0, 0, 0): base X 300 is robot X 400; Here reports base coordinates
    src = SCARA + " Base XY(100, 0, 0, 0)\n Go XY(300, 0, -20, 0)\n Print CX(Here)\nFend\n"
    out, ctl, _ = run_source(src, robot="gx8")
    assert float(out) == pytest.approx(300)
    assert ctl.robot.fk(ctl.q)[0, 3] == pytest.approx(400)


def test_tool_moves_the_tcp_not_the_flange_target():
    # Tool 1 is 100 mm along the flange Z: the flange stops 100 mm short of the target along the tool axis
    src = ("Function main\n Motor On\n TLSet 1, XY(0, 0, 100, 0, 0, 0)\n Tool 1\n"
           " Go XY(300, 0, 300, 0, 0, 180)\nFend\n")
    _, ctl, _ = run_source(src)
    T = ctl.robot.fk(ctl.q)
    # U 0 V 0 W 180: the tool Z points down, so the flange is 100 mm above the TCP
    assert T[:3, 3] == pytest.approx([300, 0, 400], abs=1e-6)


@pytest.mark.parametrize("body,number,line", [
    (" Tool 3\n", 2230, 3),
    (" Go XY(0, 0, 0, 0) /4\n", 2222, 3),
    (" ECP 5\n", 2232, 3),
    (" Go P77\n", 7007, 3),
    (" Local 16, XY(0, 0, 0, 0)\n", 2223, 3),
    (" TLClr 0\n", 2207, 3),
    (" Arch 9, 10, 10\n", 2271, 3),
])
def test_undefined_frames_and_points_are_refused_with_their_numbers(body, number, line):
    with pytest.raises(SpelError) as err:
        run_source("Function main\n Motor On\n" + body + "Fend\n", robot="gx8")
    assert err.value.number == number and err.value.span.line == line


# ---- ECP on every command that takes it (CX4, part 100 mm out from the flange) ----------------------------
ECP_HEAD = ("Function main\n Motor On\n Power High\n SpeedS 80\n AccelS 800\n"
            " TLSet 1, XY(0, 0, 100, 0, 0, 0)\n Tool 1\n ECPSet 1, XY(250, 250, 300, 0, 0, 0)\n ECP 1\n")
E = pose_from_xyzuvw(250, 250, 300, 0, 0, 0)
TOOL = pose_from_xyzuvw(0, 0, 100, 0, 0, 0)
P = [(250, 250, 300, 0, 0, 180), (270, 250, 300, 30, 0, 180), (250, 280, 310, 60, 0, 175),
     (230, 250, 300, 20, 10, 180)]


def _contact(c):
    return (inv_pose(pose_from_xyzuvw(*c)) @ E)[:3, 3]


def _ecp_path(ctl, line):
    t, lines, q, _ = ctl.trace.arrays()
    idx = np.nonzero(lines == line)[0]
    q = q[idx[0] - 1:idx[-1] + 1]
    return (inv_pose(ctl.robot.fk(q) @ TOOL) @ E)[:, :3, 3]


def _xy(c):
    return "XY(" + ", ".join(str(v) for v in c) + ")"


def test_move_ecp_runs_the_contact_on_a_line_in_the_part_frame():
    src = ECP_HEAD + f" Go {_xy(P[0])}\n Move {_xy(P[1])} ECP\nFend\n"
    _, ctl, _ = run_source(src)
    e = _ecp_path(ctl, 11)
    assert_on_line(e, _contact(P[0]), _contact(P[1]), tol=0.01)


@pytest.mark.parametrize("cmd", ["Arc", "Arc3"])
def test_arc_and_arc3_ecp_run_the_contact_on_the_circle_in_the_part_frame(cmd):
    src = ECP_HEAD + f" Go {_xy(P[0])}\n {cmd} {_xy(P[1])}, {_xy(P[2])} ECP\nFend\n"
    _, ctl, _ = run_source(src)
    e = _ecp_path(ctl, 11)
    assert_on_circle(e, _contact(P[0]), _contact(P[1]), _contact(P[2]), tol=0.01)


def test_cvmove_ecp_passes_the_contact_through_every_curve_point():
    src = ECP_HEAD.replace(" ECP 1\n", "") + (
        f" P1 = {_xy(P[0])}\n P2 = {_xy(P[1])}\n P3 = {_xy(P[2])}\n P4 = {_xy(P[3])}\n"
        " Curve \"edge\", O, &H10, 6, P1, P2, P3, P4\n Go P1\n CVMove \"edge\"\nFend\n")
    _, ctl, _ = run_source(src)
    e = _ecp_path(ctl, 15)
    for c in P:
        assert np.linalg.norm(e - _contact(c), axis=1).min() < 0.08  # within one sample at 80 mm/s
    assert np.allclose(e[-1], _contact(P[3]), atol=1e-6)


def test_ecp_on_go_is_refused():
    with pytest.raises(SpelError) as err:
        run_source(ECP_HEAD + f" Go {_xy(P[0])} ECP\nFend\n")
    assert err.value.number == 3000


def test_a_point_at_v_180_keeps_u_and_w_at_plus_180():
    """XY(100, 0, 0, 0, 180, 0) is Rz(0) Ry(180) Rx(0): as a Local's frame it reads back U = W = 180 (the
    same rotation as U = W = -180; the sign comes from the zeros of the pose, +0.0 through the frame product)."""
    src = "Function main\n P1 = XY(100, 0, 0, 0, 180, 0)\n Local 1, P1\n Print Local(1)\nFend\n"
    out, _, _ = run_source(src)
    assert out.strip().startswith("XY(100.000, 0.000, 0.000, 180.000, 0.000, 180.000)")
