"""PTP time law (Go, JTran, Pulse, Home, Pass): joints synchronised on the lead axis at Speed/Accel %, Power Low
caps, the multi-argument Speed/Accel forms. Expected numbers are worked out by hand from robots/*.toml."""
import math

import numpy as np
import pytest

from spel.errors import SpelError

from helpers import run_source

# CX4 (robots/cx4.toml): J1 vmax 450 deg/s, amax 2818.38 deg/s^2
CX4_V1, CX4_A1 = 450.0, 2818.38


def _motion_samples(ctl, line):
    t, lines, q, pose = ctl.trace.arrays()
    idx = np.nonzero(lines == line)[0]
    return t[idx[0] - 1:idx[-1] + 1], q[idx[0] - 1:idx[-1] + 1], pose[idx[0] - 1:idx[-1] + 1]


def test_single_joint_trapezoid_duration_and_peak_speed_by_hand():
    # JTran 1, 90 at Speed 50, Accel 50, 50: v = 225 deg/s, a = 1409.19 deg/s^2
    # t_acc = 225 / 1409.19 = 0.159666 s; T = 90 / 225 + t_acc = 0.559666 s -> 560 samples at 1 ms
    src = "Function main\n Motor On\n Power High\n Speed 50\n Accel 50, 50\n JTran 1, 90\nFend\n"
    _, ctl, _ = run_source(src)
    t, q, _ = _motion_samples(ctl, 6)
    assert len(t) - 1 == 560
    v = np.diff(q[:, 0]) / 0.001
    assert v.max() == pytest.approx(225.0, rel=1e-9)
    assert q[-1, 0] == pytest.approx(90.0, abs=1e-12)
    assert np.allclose(q[:, 1:], 0.0)


def test_go_synchronises_all_joints_and_the_lead_joint_runs_at_speed_percent():
    # J1 travels 120 deg, J2 20 deg: J1 leads (120/450 > 20/450); at Speed 40 its peak is 180 deg/s
    src = ("Function main\n Motor On\n Power High\n Speed 40\n Accel 60, 30\n"
           " Go JA(120, 20, 10, 5, 30, -40)\nFend\n")
    _, ctl, _ = run_source(src)
    t, q, _ = _motion_samples(ctl, 6)
    delta = np.array([120, 20, 10, 5, 30, -40.0])
    frac = (q - q[0]) / delta  # every joint at the same fraction of its travel at every sample
    assert np.allclose(frac, frac[:, :1], atol=1e-12)
    v1 = np.diff(q[:, 0]) / 0.001
    assert v1.max() == pytest.approx(0.40 * CX4_V1, rel=1e-9)
    # acceleration 60 % and deceleration 30 %: the ramp down lasts twice the ramp up
    up = np.argmax(v1 >= 0.40 * CX4_V1 - 1e-9)
    down = len(v1) - 1 - np.nonzero(v1 >= 0.40 * CX4_V1 - 1e-9)[0][-1]
    assert down / up == pytest.approx(2.0, abs=0.02)
    assert up * 0.001 == pytest.approx(180.0 / (0.60 * CX4_A1), abs=0.0011)


def test_power_low_caps_speed_at_5_percent():
    src = "Function main\n Motor On\n Power Low\n Speed 80\n JTran 1, 30\nFend\n"
    _, ctl, _ = run_source(src)
    _, q, _ = _motion_samples(ctl, 5)
    assert (np.diff(q[:, 0]) / 0.001).max() == pytest.approx(0.05 * CX4_V1, rel=1e-9)


def test_speed_and_accel_functions_read_back_the_multi_argument_forms():
    src = ("Function main\n Speed 100, 50, 30\n Accel 100, 90, 80, 70, 60, 50\n SpeedS 2000, 1000, 900\n"
           " Print Speed(1), \" \", Speed(2), \" \", Speed(3)\nFend\n")
    out, ctl, _ = run_source(src)
    assert out.split() == ["100", "50", "30"]
    p = ctl.params
    assert (p.accel_depart, p.decel_depart, p.accel_approach, p.decel_approach) == (80, 70, 60, 50)
    assert (p.speeds_depart, p.speeds_approach) == (1000, 900)


def test_pulse_and_home_are_joint_moves():
    # CX4 pulses per degree: 29127.1111 (J1-J5), 18204.4444 (J6): 2621440 pulses = 90 deg on J4
    src = ("Function main\n Motor On\n Pulse 0, 0, 0, 2621440, 0, -1638400\n Print Agl(4), \" \", Agl(6)\n"
           " HomeSet 0, 0, 0, 0, 0, 0\n Home\n Print Agl(4)\nFend\n")
    out, ctl, _ = run_source(src)
    a4, a6, h4 = (float(x) for x in out.split())
    assert a4 == pytest.approx(90.0, abs=1e-3) and a6 == pytest.approx(-90.0, abs=1e-3)
    assert h4 == pytest.approx(0.0, abs=1e-9)


def test_home_without_homeset_is_2228():
    with pytest.raises(SpelError) as err:
        run_source("Function main\n Motor On\n Home\nFend\n")
    assert err.value.number == 2228 and err.value.span.line == 3


def test_speed_out_of_range_is_2264():
    with pytest.raises(SpelError) as err:
        run_source("Function main\n Speed 0\nFend\n")
    assert err.value.number == 2264


def test_pass_does_not_stop_at_the_intermediate_points_and_stops_at_the_last():
    src = ("Function main\n Motor On\n Power High\n Speed 30\n Accel 30, 30\n"
           " Pass JA(40, 0, 0, 0, 0, 0), JA(40, 30, 0, 0, 0, 0), JA(0, 30, 0, 0, 0, 0)\nFend\n")
    _, ctl, _ = run_source(src)
    t, q, _ = _motion_samples(ctl, 6)
    speed = np.linalg.norm(np.diff(q, axis=0), axis=1) / 0.001
    assert speed[5:-5].min() > 1.0  # never stands still on the way
    assert np.allclose(q[-1], [0, 30, 0, 0, 0, 0], atol=1e-9)
    near = np.linalg.norm(q - [40, 0, 0, 0, 0, 0], axis=1).min()
    assert 0.01 < near < 20.0  # passes near the first point, not through it


def test_go_cp_blends_with_the_next_go():
    base = "Function main\n Motor On\n Power High\n Speed 30\n Accel 30, 30\n"
    stop = base + " Go JA(40, 0, 0, 0, 0, 0)\n Go JA(40, 30, 0, 0, 0, 0)\nFend\n"
    blend = base + " Go JA(40, 0, 0, 0, 0, 0) CP\n Go JA(40, 30, 0, 0, 0, 0)\nFend\n"
    _, c1, _ = run_source(stop)
    _, c2, _ = run_source(blend)
    t1 = c1.trace.arrays()[0][-1]
    t2 = c2.trace.arrays()[0][-1]
    assert t2 < t1  # handing over at the start of deceleration saves time
    q = c2.trace.arrays()[2]
    moving = np.linalg.norm(np.diff(q, axis=0), axis=1)
    first, last = np.nonzero(moving > 0)[0][[0, -1]]
    assert (moving[first:last + 1] > 0).all()  # no stop at the junction
    assert np.allclose(q[-1], [40, 30, 0, 0, 0, 0], atol=1e-9)


def test_pass_runs_the_next_statement_before_the_last_point_and_stops_before_another_motion():
    src = ("Function main\n Motor On\n Power High\n Speed 30\n Accel 30, 30\n"
           " Pass JA(40, 0, 0, 0, 0, 0), JA(40, 30, 0, 0, 0, 0)\n Print Agl(2)\n Go JA(0, 30, 0, 0, 0, 0)\nFend\n")
    out, ctl, _ = run_source(src)
    assert 0 < float(out) < 30 - 1e-6  # printed while still decelerating towards the last point
    t, lines, q, _ = ctl.trace.arrays()
    go = np.nonzero(lines == 8)[0]
    assert np.allclose(q[go[0] - 1], [40, 30, 0, 0, 0, 0], atol=1e-9)  # the Go starts from the last point


def test_pass_on_off_items_switch_as_the_robot_passes_the_point_before_them():
    """``Pass P1, On 3, P2, Off 3, P3``: each item takes effect where the segment to the point before it begins
    to decelerate. By hand: only J1 moves, 30 deg a segment at Speed 30 / Accel 30 (135 deg/s, 845.51 deg/s^2):
    0.1597 s and 10.78 deg of acceleration, so each segment decelerates from 10.78 deg before its point, while the
    next segment starts: On at J1 = 19.22, Off at 49.22 (the first segment done), the next statement at 79.22."""
    src = ("Function main\n Motor On\n Power High\n Speed 30\n Accel 30, 30\n Xqt 2, watch\n"
           " Pass JA(30, 0, 0, 0, 0, 0), On 3, JA(60, 0, 0, 0, 0, 0), Off 3, JA(90, 0, 0, 0, 0, 0)\n"
           " Print Oport(3), \" \", Agl(1)\n Wait 0.5\nFend\n"
           "Function watch\n Wait Oport(3) = On\n Print Agl(1)\n Wait Oport(3) = Off\n Print Agl(1)\nFend\n")
    out, ctl, _ = run_source(src)
    on, off, after = out.splitlines()
    xa = 0.5 * (CX4_A1 * 0.3) * (CX4_V1 * 0.3 / (CX4_A1 * 0.3)) ** 2
    step = CX4_V1 * 0.3 * 0.001  # one sample at the cruise speed
    assert float(on) == pytest.approx(30 - xa, abs=step)
    assert float(off) == pytest.approx(60 - xa, abs=step)
    assert after.split()[0] == "0" and float(after.split()[1]) == pytest.approx(90 - xa, abs=step)
    assert np.allclose(ctl.q, [90, 0, 0, 0, 0, 0], atol=1e-9) and ctl.outputs.get(3, 0) == 0


def test_pass_io_item_needs_a_point_before_it_and_a_valid_bit():
    for src, number in ((" Pass On 1, JA(10, 0, 0, 0, 0, 0)\n", 2264),
                        (" Pass JA(10, 0, 0, 0, 0, 0), On 70000, JA(20, 0, 0, 0, 0, 0)\n", 2263)):
        with pytest.raises(SpelError) as err:
            run_source("Function main\n Motor On\n" + src + "Fend\n")
        assert err.value.number == number and err.value.span.line == 3


def test_weight_above_the_robots_payload_is_refused():
    # CX4-A601S: 5 kg maximum load (reference robot data)
    out, ctl, _ = run_source("Function main\n Weight 4.5, 50\n Inertia 0.05\nFend\n")
    assert ctl.weight == (4.5, 50) and ctl.inertia == (0.05, 0.0)
    with pytest.raises(SpelError) as err:
        run_source("Function main\n Weight 6\nFend\n")
    assert err.value.number == 2264 and err.value.span.line == 2


def test_a_motions_length_is_of_its_own_robot():
    """The same joints and Tool on two 6-axis robots in one process: each Go's length is the chord between its
    own robot's TCP positions (the positions are remembered per robot), here computed from each robot's FK."""
    import numpy as np

    from spel.kinematics.robot import load_robot
    from spel.motion import MotionRequest, Speeds
    from spel.motion.ptp import plan_joint_move

    q0, q1 = np.array([0.0, 10.0, 20.0, 0.0, 30.0, 0.0]), np.array([20.0, -10.0, 40.0, 10.0, 50.0, 20.0])
    lengths = {}
    for rid in ("ur5", "cx4", "ur5"):
        r = load_robot(rid)
        want = float(np.linalg.norm(r.fk_pinocchio(q1)[:3, 3] - r.fk_pinocchio(q0)[:3, 3]))
        got = plan_joint_move(MotionRequest("go", r, q0.copy(), [], np.eye(4), Speeds(), 0.001), q1).length
        assert abs(got - want) < 1e-9
        lengths.setdefault(rid, got)
    assert abs(lengths["ur5"] - lengths["cx4"]) > 1.0  # (the two robots really differ here)
