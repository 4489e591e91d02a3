"""``spel run --verify``: Pinocchio's FK of sparse planned samples against the poses they were solved for.
Expected values are worked out by hand (a known offset gives a known mismatch)."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from helpers import PROGRAMS, run_source
from spel.errors import SpelError
from spel.kinematics import check
from spel.kinematics.frames import make_pose, pose_from_xyzuvw
from spel.kinematics.robot import load_robot


def test_sparse_indices_every_nth_and_the_last():
    assert check.sparse_indices(0, 5) == []
    assert check.sparse_indices(5, 2) == [1, 3, 4]  # the 2nd, the 4th, and the last (5th)
    assert check.sparse_indices(4, 2) == [1, 3]  # the last is already a 2nd
    assert check.sparse_indices(3, 50) == [2]  # fewer samples than N: the last only
    assert check.sparse_indices(3, 1) == [0, 1, 2]


def test_worst_mismatch_of_known_offsets():
    """A wanted pose 1 mm beside the FK, or turned 0.5 deg about its Z, is 1 mm or 0.5 deg away; the joints' own
    FK (with a Tool and a Base) is 0 away; NaN joints are infinitely far."""
    r = load_robot("cx4")
    q = np.array([[10.0, -20.0, 40.0, 30.0, 50.0, 60.0], [0.0, 10.0, 20.0, 0.0, 45.0, 0.0]])
    tool, base = pose_from_xyzuvw(0, 0, 100, 0, 0, 0), pose_from_xyzuvw(50, -20, 0, 30, 0, 0)
    exact = np.stack([np.linalg.inv(base) @ r.fk_pinocchio(qi) @ tool for qi in q])
    dp, da, _ = check.worst_mismatch(r, q, exact, tool, base)
    assert dp < 1e-9 and da < 1e-9
    shifted = exact.copy()
    shifted[1, :3, 3] += shifted[1, :3, :3] @ [1.0, 0.0, 0.0]
    dp, da, i = check.worst_mismatch(r, q, shifted, tool, base)
    assert (dp, i) == (pytest.approx(1.0, abs=1e-9), 1) and da < 1e-9
    turned = exact.copy()
    turned[0] = exact[0] @ make_pose(pose_from_xyzuvw(0, 0, 0, 0.5, 0, 0)[:3, :3], np.zeros(3))
    dp, da, i = check.worst_mismatch(r, q, turned, tool, base)
    assert (da, i) == (pytest.approx(0.5, abs=1e-9), 0) and dp < 1e-9
    dp, da, _ = check.worst_mismatch(r, np.full((1, 6), np.nan), exact[:1], tool, base)
    assert dp == da == np.inf and not check.within_tolerance(dp, da)


PROGRAMS_BY_ROBOT = {
    "cx4": """Function main
    Motor On; Power High; Speed 50; Accel 50, 50; SpeedS 300; AccelS 3000, 3000
    TLSet 1, XY(0, 0, 80, 0, 0, 0); Tool 1
    Base XY(10, -20, 5, 15, 0, 0)
    Go XY(300, 0, 350, 0, 0, 180)
    Move XY(300, 150, 300, 30, 10, 170)
    Arc3 XY(350, 100, 330, 15, 0, 180), XY(300, 0, 350, 0, 0, 180)
    ECPSet 1, XY(350, 100, 250, 0, 0, 0); ECP 1
    Move XY(310, 30, 350, 10, 0, 180) ECP
    Jump3 XY(310, 30, 380, 10, 0, 180), XY(280, -40, 380, 0, 0, 180), XY(280, -40, 340, 0, 0, 180)
Fend
""",
    "gx8": """Function main
    Motor On; Power High; Speed 50; Accel 50, 50; SpeedS 500; AccelS 5000, 5000
    Go XY(300, 100, -50, 0)
    Move XY(300, -100, -80, 45)
    Jump XY(400, 0, -100, -30) LimZ -20
    Arc XY(350, 80, -100, 0), XY(300, 100, -100, 20)
Fend
""",
    "ur5": """Function main
    Motor On; Power High; Speed 50; Accel 50, 50; SpeedS 200; AccelS 2000, 2000
    Go XY(400, 100, 400, 0, 180, 0)
    Move XY(400, 250, 400, 0, 180, 0)
    Move XY(350, 150, 450, 20, 170, 0)
Fend
""",
}


@pytest.mark.parametrize("rid", sorted(PROGRAMS_BY_ROBOT))
def test_every_sample_of_real_motions_passes_the_check(rid):
    """With N = 1 every planned sample of CP paths (Tool, Base, ECP, arcs, Jump3; SCARA Jump and Arc; the UR5's
    numeric IK) and every PTP end goes through Pinocchio: all within the tolerance."""
    src = PROGRAMS_BY_ROBOT[rid].replace("; ", "\n    ")
    _, ctl, _ = run_source(src, robot=rid, verify=1)
    assert len(ctl.motions) >= 3 and ctl.verify_every == 1


def _run_with_wrong_ik(monkeypatch, src, shift_path: bool):
    """Run ``src`` on the cx4 with J1 of the IK's solutions (path samples or targets) moved by 0.01 deg."""
    r = load_robot("cx4")
    solver = r.solver
    original = solver.solve

    def wrong(T, q_ref, config=None, path=False):
        q, ok = original(T, q_ref, config, path)
        if path == shift_path:
            q = q.copy()
            q[:, 0] += 0.01
        return q, ok

    monkeypatch.setattr(solver, "solve", wrong)  # (load_robot returns this same, cached, model)
    return run_source(src, verify=50)


def test_a_wrong_path_solution_is_error_2993_at_its_line(monkeypatch):
    src = ("Function main\n  Motor On\n  Go XY(300, 0, 350, 0, 0, 180)\n  Move XY(300, 100, 350, 0, 0, 180)\n"
           "Fend\n")
    with pytest.raises(SpelError) as e:
        _run_with_wrong_ik(monkeypatch, src, shift_path=True)
    # J1 0.01 deg off at ~316 mm from its axis: the TCP ~0.055 mm away
    assert e.value.number == 2993 and e.value.span.line == 4
    assert "kinematics check failed" in str(e.value)


def test_a_wrong_target_solution_is_error_2993(monkeypatch):
    src = "Function main\n  Motor On\n  Go XY(300, 0, 350, 0, 0, 180)\nFend\n"
    with pytest.raises(SpelError) as e:
        _run_with_wrong_ik(monkeypatch, src, shift_path=False)
    assert e.value.number == 2993 and e.value.span.line == 3


def test_without_verify_nothing_is_checked(monkeypatch):
    r = load_robot("cx4")
    monkeypatch.setattr(type(r), "fk_pinocchio", lambda self, q: pytest.fail("Pinocchio FK called"))
    run_source("Function main\n  Motor On\n  Go XY(300, 0, 350, 0, 0, 180)\n  Move XY(300, 100, 350, 0, 0, 180)\n"
               "Fend\n")


def test_cli_verify_options():
    """``--verify`` (every 50th sample) before or after the program, ``--verify-every N``; N 0 is refused."""
    from spel.cli import build_parser
    from spel.frontends.run import verify_every

    parse = build_parser().parse_args
    assert verify_every(parse(["run", "--verify", "p.prg"])) == 50
    assert verify_every(parse(["run", "p.prg", "--verify-every", "7"])) == 7
    assert verify_every(parse(["run", "p.prg"])) == 0
    ok = subprocess.run([sys.executable, "-m", "spel", "run", "--verify-every", "1", str(PROGRAMS / "paper_ecp.prg")],
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    bad = subprocess.run([sys.executable, "-m", "spel", "run", str(PROGRAMS / "paper_ecp.prg"), "--verify-every",
                          "0"], capture_output=True, text=True)
    assert bad.returncode == 2 and "at least 1" in bad.stderr


def test_a_scara_target_tilted_beyond_the_checks_tolerance_is_unreachable():
    """A SCARA's tool cannot tilt: V = 0.001 deg was let through (|cos| - 1 is only 1.5e-10) and dropped by the
    IK unseen, so --verify found the pose 0.001 deg off (2993). Now such a target is unreachable (4010), and a
    tilt below the tolerance (1e-6 deg: sin 1.7e-8) is still taken, with and without the kernels."""
    from spel import native

    for on in (True, False):
        with native.use_kernels(on):
            with pytest.raises(SpelError) as e:
                run_source("Function main\n  Motor On\n  Go XY(300, 0, -50, 0, 0.001, 0)\nFend\n", robot="gx8",
                           verify=1)
            assert e.value.number == 4010
            _, ctl, _ = run_source("Function main\n  Motor On\n  Go XY(300, 0, -50, 0, 0.000001, 0)\nFend\n",
                                   robot="gx8", verify=1)
            assert len(ctl.motions) == 1
