"""Arm configuration: the flags pick the IK branch on the CX4 and the GX8, Cartesian moves keep it, LJM, numeric
IK on the UR5. Each end pose is checked against Pinocchio's FK, not against the solver."""
import numpy as np
import pytest

from spel.kinematics.frames import pose_from_xyzuvw

from helpers import run_source

CX4 = "Function main\n Motor On\n Power High\n Speed 50\n Accel 50, 50\n"


HIGH = (300, 230, 800, 170, -15, 20)  # high over the shoulder: all four /R hand branches are reachable
LOW = (250, 150, 350, 30, 10, 170)


@pytest.mark.parametrize("target,flags", [
    (HIGH, "/R /A /NF"), (HIGH, "/R /B /NF"), (HIGH, "/R /A /F"), (HIGH, "/R /B /F"),
    (LOW, "/R /A /NF"), (LOW, "/R /A /F"), (LOW, "/L /A /NF"), (LOW, "/L /A /F"),
])
def test_cx4_flags_pick_the_branch(target, flags):
    src = CX4 + f" Go XY({', '.join(map(str, target))}) {flags}\n Print Here\nFend\n"
    out, ctl, _ = run_source(src)
    for f in flags.split():
        assert f in out
    T = ctl.robot.fk_pinocchio(ctl.q)
    assert np.allclose(T, pose_from_xyzuvw(*target), atol=1e-6)
    cfg = ctl.robot.solver.config_of(ctl.q)
    hand, elbow, wrist = (f[1:] for f in flags.split())
    assert (cfg.hand, cfg.elbow, cfg.wrist) == (hand, elbow, wrist)
    assert (ctl.q[4] >= 0) == (wrist == "NF")


@pytest.mark.parametrize("target,flags,number", [
    (LOW, "/R /B /NF", 4001),  # the elbow-below branch needs J3 = -154, outside -63..193
    (HIGH, "/L /A /NF", 4010),  # lefty cannot reach over the shoulder that far
])
def test_cx4_a_branch_that_cannot_be_used_is_refused_not_swapped(target, flags, number):
    from spel.errors import SpelError

    with pytest.raises(SpelError) as err:
        run_source(CX4 + f" Go XY({', '.join(map(str, target))}) {flags}\nFend\n")
    assert err.value.number == number and err.value.span.line == 6


def test_cx4_the_two_hands_are_different_joint_solutions_of_one_pose():
    src = CX4 + " Go XY(250, 150, 350, 30, 10, 170) /R\n P1 = JA(Agl(1), Agl(2), Agl(3), Agl(4), Agl(5), Agl(6))\n" \
                " Go XY(250, 150, 350, 30, 10, 170) /L\nFend\n"
    out, ctl, _ = run_source(src)
    qL = ctl.q
    qR = np.array(ctl.points[1].joints)
    assert abs(qL[0] - qR[0]) > 90  # J1 turns to the other side
    assert np.allclose(ctl.robot.fk_pinocchio(qL), ctl.robot.fk_pinocchio(qR), atol=1e-6)


@pytest.mark.parametrize("hand,sign", [("L", 1), ("R", -1)])
def test_gx8_hand_flag_sets_the_sign_of_j2(hand, sign):
    src = "Function main\n Motor On\n Go XY(300, 150, -50, 20) /" + hand + "\nFend\n"
    _, ctl, _ = run_source(src, robot="gx8")
    assert np.sign(ctl.q[1]) == sign
    assert np.allclose(ctl.robot.fk_pinocchio(ctl.q)[:3, 3], [300, 150, -50], atol=1e-6)


def test_a_cartesian_move_keeps_its_configuration():
    src = CX4 + " SpeedS 200\n AccelS 2000\n Go XY(250, 150, 350, 30, 10, 170) /L /A /F\n" \
                " Move XY(200, 250, 300, 0, 0, 180)\nFend\n"
    _, ctl, _ = run_source(src)
    t, lines, q, _ = ctl.trace.arrays()
    cfgs = {(c.hand, c.elbow, c.wrist) for c in (ctl.robot.solver.config_of(qk) for qk in q[lines == 9])}
    assert cfgs == {("L", "A", "F")}


def test_ljm_keeps_j4_near_its_current_value():
    # J4 at 170: the same pose is reachable with J4 = 170 - 180 (/F) or near 170 (/NF); LJM picks the nearer
    src = CX4 + (" Go JA(10, -20, 30, 170, 40, 20)\n P1 = Here\n Go JA(0, -20, 30, 160, 40, 20)\n"
                 " P2 = LJM(P1)\n Go P2\n Print Agl(4)\nFend\n")
    out, ctl, _ = run_source(src)
    assert float(out) == pytest.approx(170.0, abs=1e-6)


def test_ur5_numeric_ik_reaches_a_cartesian_target():
    src = ("Function main\n Motor On\n Power High\n Speed 30\n Accel 30, 30\n"
           " Go XY(300, 200, 400, 0, 90, 0)\nFend\n")
    _, ctl, _ = run_source(src, robot="ur5")
    assert np.allclose(ctl.robot.fk_pinocchio(ctl.q), pose_from_xyzuvw(300, 200, 400, 0, 90, 0), atol=1e-5)


def test_go_with_the_ljm_modifier_moves_j4_least():
    src = CX4 + (" Go JA(10, -20, 30, 170, 40, 20)\n P1 = Here /F\n Go JA(0, -20, 30, 160, 40, 20)\n"
                 " Go P1 LJM 1\n Print Agl(4), \" \", Agl(5)\nFend\n")
    out, ctl, _ = run_source(src)
    a4, a5 = (float(x) for x in out.split())
    assert a4 == pytest.approx(170.0, abs=1e-6) and a5 == pytest.approx(40.0, abs=1e-6)  # /F overridden
