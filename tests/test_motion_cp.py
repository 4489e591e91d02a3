"""CP motion: Move straight at SpeedS, Arc on its horizontal circle, Arc3 on its 3-D circle, ROT at SpeedR, CP
blending, Till, parallel processing, refusals. Expected values come from geometry, not from the planner."""
import numpy as np
import pytest

from spel.errors import SpelError

from helpers import assert_on_circle, assert_on_line, circle_through, run_source

HEAD = "Function main\n Motor On\n Power High\n SpeedS 200\n AccelS 2000, 1000\n"


def _samples(ctl, line):
    t, lines, q, pose = ctl.trace.arrays()
    idx = np.nonzero(lines == line)[0]
    return t[idx[0] - 1:idx[-1] + 1], q[idx[0] - 1:idx[-1] + 1], pose[idx[0] - 1:idx[-1] + 1]


def test_move_is_straight_within_0_01_mm_and_peaks_at_speeds():
    src = HEAD + " Go XY(350, -100, 450, 0, 0, 180)\n Move XY(250, 200, 300, 20, 10, 170)\nFend\n"
    _, ctl, _ = run_source(src)
    t, q, pose = _samples(ctl, 7)
    p = ctl.robot.fk(q)[:, :3, 3]
    assert_on_line(p, [350, -100, 450], [250, 200, 300], tol=0.01)
    v = np.linalg.norm(np.diff(p, axis=0), axis=1) / 0.001
    assert v.max() == pytest.approx(200.0, rel=1e-3)
    # accel 2000 and decel 1000 mm/s^2: 0.1 s up, 0.2 s down
    assert np.argmax(v > 199.9) * 0.001 == pytest.approx(0.1, abs=0.002)
    assert (len(v) - np.nonzero(v > 199.9)[0][-1]) * 0.001 == pytest.approx(0.2, abs=0.002)


def test_arc_on_a_scara_runs_on_the_horizontal_circle_with_z_and_u_interpolated():
    src = (HEAD + " Go XY(400, 0, -20, 0)\n Arc XY(300, 100, -40, 0), XY(200, 0, -60, 90)\nFend\n")
    _, ctl, _ = run_source(src, robot="gx8")
    t, q, pose = _samples(ctl, 7)
    xy = pose[:, :2]
    # circle through (400,0), (300,100), (200,0): centre (300, 0), radius 100
    assert np.abs(np.linalg.norm(xy - [300, 0], axis=1) - 100).max() < 1e-6
    assert pose[-1, 2] == pytest.approx(-60) and pose[-1, 3] == pytest.approx(90)
    # Z is linear in the arc length: at the middle of the arc (x = 300) Z is -40
    k = np.argmin(np.abs(xy[:, 0] - 300))
    assert pose[k, 2] == pytest.approx(-40, abs=0.2)


def test_arc3_runs_on_the_3d_circle_at_speeds():
    src = (HEAD + " Go XY(300, 0, 400, 0, 0, 180)\n"
           " Arc3 XY(350, 50, 450, 0, 0, 180), XY(300, 100, 500, 0, 0, 180)\nFend\n")
    _, ctl, _ = run_source(src)
    _, q, _ = _samples(ctl, 7)
    p = ctl.robot.fk(q)[:, :3, 3]
    assert_on_circle(p, [300, 0, 400], [350, 50, 450], [300, 100, 500], tol=0.01)
    v = np.linalg.norm(np.diff(p, axis=0), axis=1) / 0.001
    assert v.max() == pytest.approx(200.0, rel=2e-3)


@pytest.mark.parametrize("cmd", ["Arc", "Arc3"])
def test_collinear_arc_points_are_4013_not_nan(cmd):
    src = HEAD + f" Go XY(300, 0, 400, 0, 0, 180)\n {cmd} XY(300, 50, 400, 0, 0, 180), XY(300, 100, 400, 0, 0, 180)\nFend\n"
    with pytest.raises(SpelError) as err:
        run_source(src)
    assert err.value.number == 4013 and err.value.span.line == 7


def test_orientation_only_move_needs_rot_and_rot_runs_at_speedr():
    body = " Go XY(300, 0, 400, 0, 0, 180)\n Move XY(300, 0, 400, 40, 0, 180){}\nFend\n"
    with pytest.raises(SpelError) as err:
        run_source(HEAD + body.format(""))
    assert err.value.number == 4035 and err.value.span.line == 7
    _, ctl, _ = run_source(HEAD + " SpeedR 60\n AccelR 600, 600\n" + body.format(" ROT").replace(
        " Go", " Go", 1))
    _, q, pose = _samples(ctl, 9)
    R = ctl.robot.fk(q)[:, :3, :3]
    ang = [np.degrees(np.arccos(np.clip((np.trace(R[k].T @ R[k + 1]) - 1) / 2, -1, 1))) for k in range(len(R) - 1)]
    assert max(ang) / 0.001 == pytest.approx(60.0, rel=2e-3)
    assert np.abs(ctl.robot.fk(q)[:, :3, 3] - [300, 0, 400]).max() < 1e-6


def test_cp_pair_keeps_moving_at_the_junction():
    src = HEAD + (" Go XY(300, 0, 400, 0, 0, 180)\n Move XY(300, 150, 400, 0, 0, 180) CP\n"
                  " Move XY(150, 150, 400, 0, 0, 180)\nFend\n")
    _, ctl, _ = run_source(src)
    t, lines, q, _ = ctl.trace.arrays()
    idx = np.nonzero((lines == 7) | (lines == 8))[0]
    p = ctl.robot.fk(q[idx[0] - 1:idx[-1] + 1])[:, :3, 3]
    v = np.linalg.norm(np.diff(p, axis=0), axis=1) / 0.001
    assert v[60:-60].min() > 20.0  # the TCP never stops between the two lines
    assert np.allclose(p[-1], [150, 150, 400], atol=1e-6)
    # the corner is cut, but within the blend: no sample beyond the first line's end
    assert p[:, 1].max() <= 150 + 1e-6


def test_cp_followed_by_ptp_stops_fully_first():
    src = HEAD + (" Go XY(300, 0, 400, 0, 0, 180)\n Move XY(300, 150, 400, 0, 0, 180) CP\n"
                  " Go XY(150, 150, 400, 0, 0, 180)\nFend\n")
    _, ctl, _ = run_source(src)
    t, lines, q, _ = ctl.trace.arrays()
    move = np.nonzero(lines == 7)[0]
    p = ctl.robot.fk(q[move])[:, :3, 3]
    assert np.allclose(p[-1], [300, 150, 400], atol=1e-6)  # the Move ran to its end before the Go


def test_till_decelerates_to_a_stop_on_the_line_when_the_condition_turns_true():
    # task 2 sets memory bit 1 at t = 0.4 s; the Move (SpeedS 200, decel 1000) then stops within 0.2 s
    src = ("Function main\n Motor On\n Power High\n SpeedS 200\n AccelS 2000, 1000\n"
           " Go XY(300, -200, 400, 0, 0, 180)\n Xqt 2, setter\n"
           " Move XY(300, 200, 400, 0, 0, 180) Till MemSw(1) = On\n Print TillOn\nFend\n"
           "Function setter\n Wait 0.4\n MemOn 1\nFend\n")
    out, ctl, _ = run_source(src)
    assert out.strip() == "True"
    t, lines, q, _ = ctl.trace.arrays()
    idx = np.nonzero(lines == 8)[0]
    p = ctl.robot.fk(q[idx])[:, :3, 3]
    assert_on_line(p, [300, -200, 400], [300, 200, 400], tol=0.01)
    t0 = t[idx[0] - 1]
    at = np.searchsorted(t, t0 + 0.4 - 1e-9)
    # before the trigger the plan is untouched; after it the speed falls at 1000 mm/s^2 to 0
    v = np.linalg.norm(np.diff(ctl.robot.fk(q[idx[0] - 1:idx[-1] + 1])[:, :3, 3], axis=0), axis=1) / 0.001
    assert v.max() == pytest.approx(200, rel=1e-3)
    assert (t[idx[-1]] - (t0 + 0.4)) == pytest.approx(0.2, abs=0.003)
    stop_y = p[-1, 1]
    # distance: up to 0.4 s: 10 (accel 0.1 s) + 200 * 0.3 = 70 mm; then 200^2 / 2000 = 20 mm
    assert stop_y == pytest.approx(-200 + 70 + 20, abs=0.5)
    assert at > 0


def test_parallel_block_fires_at_d_percent_of_the_path():
    src = ("Function main\n Motor On\n Power High\n SpeedS 100\n AccelS 1000, 1000\n"
           " Go XY(300, -100, 400, 0, 0, 180)\n"
           " Move XY(300, 100, 400, 0, 0, 180) !D25; Print CY(CurPos); D75; Print CY(CurPos)!\n"
           " Print CY(Here)\nFend\n")
    out, ctl, _ = run_source(src)
    a, b, c = (float(x) for x in out.split())
    # 25 % and 75 % of the 200 mm line: y = -50 and 50, within one sample (0.1 mm at 100 mm/s)
    assert a == pytest.approx(-50.0, abs=0.11) and a >= -50.0 - 1e-9
    assert b == pytest.approx(50.0, abs=0.11) and b >= 50.0 - 1e-9
    assert c == pytest.approx(100.0, abs=1e-6)


def test_parallel_d_out_of_range_is_2270():
    src = HEAD + " Go XY(300, 0, 400, 0, 0, 180)\n Move XY(300, 10, 400, 0, 0, 180) !D120; On 1!\nFend\n"
    with pytest.raises(SpelError) as err:
        run_source(src)
    assert err.value.number == 2270 and err.value.span.line == 7


def test_crossing_the_wrist_singularity_on_a_line_is_4011_and_the_trace_stops_before_it():
    # the zero pose of the CX4 (flange at (0, 412.5, 610), U 0 V -90 W -90) has J5 = 0; a line along X through
    # it with that orientation crosses the wrist singularity: the wrist would flip, which Epson refuses
    src = ("Function main\n Motor On\n Power High\n SpeedS 100\n AccelS 1000\n"
           " Go XY(-50, 412.5, 610, 0, -90, -90)\n Move XY(50, 412.5, 610, 0, -90, -90)\nFend\n")
    with pytest.raises(SpelError) as err:
        run_source(src)
    assert err.value.number == 4011 and err.value.span.line == 7
    from spel.controller import Controller
    from spel.kinematics.robot import load_robot
    import io
    from spel.interp.interpreter import Interpreter
    from spel.interp.program import Program
    from spel.syntax.parser import parse_text

    ctl = Controller(load_robot("cx4"))
    interp = Interpreter(Program.build([parse_text(src, "t.prg")]), ctl, out=io.StringIO())
    with pytest.raises(SpelError):
        interp.run()
    t, lines, q, pose = ctl.trace.arrays()
    move = lines == 7
    # every sample up to the stop, none beyond x = 0 (the singular pose itself, x = 0, is reachable: J4 keeps
    # its value there; the flip comes on the next sample)
    assert move.sum() > 100 and pose[move, 0].max() < 1e-9
    assert np.abs(np.diff(q[move], axis=0)).max() < 852 * 0.001 + 1e-9


def test_a_wait_in_the_parallel_block_delays_the_block_not_the_motion():
    base = ("Function main\n Motor On\n Power High\n SpeedS 100\n AccelS 1000, 1000\n"
            " Go XY(300, -100, 400, 0, 0, 180)\n Move XY(300, 100, 400, 0, 0, 180){}\n Print Tmr(0)\nFend\n")
    out_plain, c1, _ = run_source(base.format(""))
    out_par, c2, _ = run_source(base.format(" !D0; Wait 0.5; On 2!"))
    assert c1.trace.arrays()[2].tobytes() == c2.trace.arrays()[2].tobytes()  # the same motion
    assert c2.outputs.get(2) == 1
    # 200 mm at 100 mm/s with 0.1 s ramps: 2.1 s; the block (0.5 s) ends well before: no delay
    assert float(out_par) == pytest.approx(float(out_plain))


def test_till_statement_sets_the_condition_a_bare_till_uses():
    src = ("Function main\n Motor On\n Power High\n SpeedS 100\n AccelS 1000\n"
           " Go XY(300, -100, 400, 0, 0, 180)\n Till MemSw(4) = On\n MemOn 4\n"
           " Move XY(300, 100, 400, 0, 0, 180) Till\n Print TillOn, \" \", CY(Here)\nFend\n")
    out, ctl, _ = run_source(src)
    flag, y = out.split()
    assert flag == "True" and float(y) == pytest.approx(-100.0, abs=1e-9)  # true at the start: no motion


def test_find_latches_the_position_without_stopping():
    src = ("Function main\n Motor On\n Power High\n SpeedS 100\n AccelS 1000\n"
           " Go XY(300, -100, 400, 0, 0, 180)\n Xqt 2, setter\n"
           " Move XY(300, 100, 400, 0, 0, 180) Find MemSw(2) = On\n"
           " Print PosFound, \" \", CY(FindPos), \" \", CY(Here)\nFend\n"
           "Function setter\n Wait 1.1\n MemOn 2\nFend\n")
    out, _, _ = run_source(src)
    found, y_found, y_end = out.split()
    # at 1.1 s: 5 mm of acceleration then 1.0 s at 100 mm/s: y = -100 + 105 = 5
    assert found == "True" and float(y_found) == pytest.approx(5.0, abs=1e-6)
    assert float(y_end) == pytest.approx(100.0, abs=1e-6)


def test_bare_till_defaults_to_sw0_on():
    import io

    from spel.controller import Controller
    from spel.interp.interpreter import Interpreter
    from spel.interp.program import Program
    from spel.kinematics.robot import load_robot
    from spel.syntax.parser import parse_text

    src = ("Function main\n Motor On\n Power High\n SpeedS 100\n AccelS 1000\n"
           " Go XY(300, -100, 400, 0, 0, 180)\n Move XY(300, 100, 400, 0, 0, 180) Till\n Print TillOn\nFend\n")
    for sw0, expected in ((0, "False"), (1, "True")):
        ctl = Controller(load_robot("cx4"))
        ctl.inputs[0] = sw0
        out = io.StringIO()
        Interpreter(Program.build([parse_text(src, "t.prg")]), ctl, out=out).run()
        assert out.getvalue().strip() == expected


def test_till_before_a_refusal_on_the_path_avoids_it():
    # the line crosses the wrist singularity at x = 0 (4011); Till stops the motion well before it
    src = ("Function main\n Motor On\n Power High\n SpeedS 100\n AccelS 1000\n"
           " Go XY(-50, 412.5, 610, 0, -90, -90)\n Xqt 2, setter\n"
           " Move XY(50, 412.5, 610, 0, -90, -90) Till MemSw(1) = On\n Print TillOn, \" \", CX(Here)\nFend\n"
           "Function setter\n Wait 0.2\n MemOn 1\nFend\n")
    out, _, _ = run_source(src)
    flag, x = out.split()
    # 0.1 s ramp (5 mm) + 0.1 s at 100 mm/s (10 mm) + stop 100^2 / 2000 (5 mm): x = -50 + 20
    assert flag == "True" and float(x) == pytest.approx(-30.0, abs=0.11)
