"""FK against Pinocchio, IK round trips on every branch, frame math against hand-computed values."""
import numpy as np
import pytest

from spel.kinematics.frames import (inv_pose, pose_from_xyzuvw, rot_from_uvw, slerp, uvw_from_rot,
                                    xyzuvw_from_pose)
from spel.kinematics.ik import Config, j6flag_of
from spel.kinematics.robot import load_robot
from helpers import run_source


def test_uvw_convention_is_rz_ry_rx():
    # U = 90 about Z maps X to Y
    R = rot_from_uvw(90, 0, 0)
    assert np.allclose(R @ [1, 0, 0], [0, 1, 0])
    # V = 90 about Y maps Z to X
    assert np.allclose(rot_from_uvw(0, 90, 0) @ [0, 0, 1], [1, 0, 0])
    # W = 90 about X maps Y to Z
    assert np.allclose(rot_from_uvw(0, 0, 90) @ [0, 1, 0], [0, 0, 1])


def test_6axis_zero_pose_orientation_is_epson_u0_v_minus90_w_minus90():
    # Language Reference Where example: U 0, V -90, W -90 = [[0,1,0],[0,0,1],[1,0,0]]
    R = rot_from_uvw(0, -90, -90)
    assert np.allclose(R, [[0, 1, 0], [0, 0, 1], [1, 0, 0]])
    assert np.allclose(uvw_from_rot(R), [0, -90, -90])


def test_uvw_round_trip():
    rng = np.random.default_rng(94322)
    for _ in range(200):
        u, w = rng.uniform(-179, 179, 2)
        v = rng.uniform(-89, 89)
        assert np.allclose(uvw_from_rot(rot_from_uvw(u, v, w)), [u, v, w], atol=1e-9)


def test_closed_form_inverse():
    T = pose_from_xyzuvw(10, -20, 30, 40, 50, 60)
    assert np.allclose(inv_pose(T) @ T, np.eye(4), atol=1e-12)
    assert np.allclose(inv_pose(T), np.linalg.inv(T), atol=1e-12)


def test_slerp_midpoint_of_a_90_degree_turn_is_45():
    R = slerp(np.eye(3), rot_from_uvw(90, 0, 0), np.array([0.5]))
    assert np.allclose(uvw_from_rot(R[0]), [45, 0, 0])


@pytest.mark.parametrize("rid,expected", [
    ("cx4", [0, 412.5, 610, 0, -90, -90]),   # Epson's CX4 table: flange at (0, 412.5, 610) mm, U0 V-90 W-90
    ("gx8", [450, 0, 0, 0, 0, 0]),           # 200 + 250 mm arms along +X, Z 0 at the top of the stroke
])
def test_zero_joint_pose(rid, expected):
    r = load_robot(rid)
    assert np.allclose(xyzuvw_from_pose(r.fk(np.zeros(r.n))), expected, atol=1e-9)


@pytest.mark.parametrize("rid", ["cx4", "gx8", "ur5"])
def test_numpy_fk_equals_pinocchio(rid):
    r = load_robot(rid)
    rng = np.random.default_rng(7)
    Q = rng.uniform(r.range[:, 0], r.range[:, 1], size=(20, r.n))
    batch = r.fk(Q)
    for q, T in zip(Q, batch):
        assert np.allclose(T, r.fk_pinocchio(q), atol=1e-9)


def test_cx4_closed_form_ik_recovers_every_branch():
    r = load_robot("cx4")
    rng = np.random.default_rng(11)
    seen = set()
    for _ in range(400):
        q = rng.uniform(r.range[:, 0] * 0.95, r.range[:, 1] * 0.95)
        cfg = r.solver.config_of(q)
        seen.add((cfg.hand, cfg.elbow, cfg.wrist))
        qs, ok = r.solver.solve(r.fk(q)[None], r.home, cfg)
        assert ok[0]
        assert np.allclose(qs[0], q, atol=1e-6), (q, qs[0], cfg)
    assert len(seen) == 8  # all hand x elbow x wrist branches were exercised


def test_cx4_ik_picks_the_branch_the_flags_ask_for():
    r = load_robot("cx4")
    T = r.fk(np.array([10.0, -20, 40, 30, 50, 60]))
    for hand in "RL":
        for elbow in "AB":
            for wrist in ("NF", "F"):
                q, ok = r.solver.solve(T[None], r.home, Config(hand, elbow, wrist))
                if ok[0] and not r.out_of_range(q[0]).any():
                    got = r.solver.config_of(q[0])
                    assert (got.hand, got.elbow, got.wrist) == (hand, elbow, wrist)
                    assert np.allclose(r.fk(q[0]), T, atol=1e-9)


def test_j6_flag_ranges():
    # J6Flag v: J6 in (-180(v+1), -180v] or (180v, 180(v+1)]
    assert list(j6flag_of(np.array([0, 180, 181, -180, -179, 360, 361, -539, -540]))) == [0, 0, 1, 1, 0, 1, 2, 2, 3]


def test_gx8_ik_hand_flags():
    r = load_robot("gx8")
    T = r.fk(np.array([30.0, 60.0, -50.0, 10.0]))
    qL, _ = r.solver.solve(T[None], r.home, Config(hand="L"))
    qR, _ = r.solver.solve(T[None], r.home, Config(hand="R"))
    assert np.allclose(qL[0], [30, 60, -50, 10], atol=1e-9)
    assert qR[0][1] == pytest.approx(-60.0)
    assert np.allclose(r.fk(qR[0]), T, atol=1e-9)


def test_ur5_numeric_ik_converges_from_a_nearby_seed():
    r = load_robot("ur5")
    q = np.array([10.0, -80, 70, -60, -80, 20])
    qs, ok = r.solver.solve(r.fk(q)[None], q + 3.0)
    assert ok[0]
    assert np.allclose(r.fk(qs[0]), r.fk(q), atol=1e-6)


def _ur5_targets(n: int, seed: int = 1):
    """(start, target joints) pairs on the UR5: targets within 30 deg of the start in every joint, away from
    the singular and limit values where another solution may be as near (|J5| and |J3| not within 10 deg of
    0 or 180, J3 not within 10 deg of its limit)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q0 = rng.uniform(-150.0, 150.0, 6)
        qt = q0 + rng.uniform(-30.0, 30.0, 6)
        regular = [abs(v) % 180.0 for v in (q0[4], qt[4], q0[2], qt[2])]
        if min(regular) > 10.0 and max(regular) < 170.0:
            out.append((q0, qt))
    return out


def test_ur5_targets_are_solved_near_the_start():
    """Damped least squares from the start alone left about one UR5 target in ten unsolved (stalled at a
    limit) and put some past a wrist singularity on the flipped wrist, or a turn away. Now: every target of the
    sample is solved, to its pose, within 45 deg of the start in every joint (NumericSolver.NEAR), and the same
    joints come out of the same call twice."""
    r = load_robot("ur5")
    pairs = _ur5_targets(40)
    for q0, qt in pairs:
        q, ok = r.solver.solve(r.fk(qt)[None], q0, None, path=False)
        assert ok[0], (q0, qt)
        assert np.abs(r.fk(q[0]) - r.fk(qt)).max() < 1e-6
        assert np.abs(q[0] - q0).max() <= r.solver.NEAR, (q0, qt, q[0])
    q0, qt = pairs[0]
    again = [r.solver.solve(r.fk(qt)[None], q0, None, path=False)[0] for _ in range(2)]
    assert np.array_equal(*again)


def test_ur5_target_past_the_wrist_singularity_keeps_the_wrist():
    """From J5 = 166.1 to a target at J5 = 188.4 (J5 = 180 is singular on the UR5): the start alone converges
    to the flipped wrist (J4 + 180, J5 171.6, J6 - 180: 152 deg away); the target's own joints, 29 deg away,
    are the ones chosen."""
    r = load_robot("ur5")
    q0 = np.array([-129.5, 108.1, -52.5, 65.2, 166.1, 68.6])
    qt = np.array([-105.1, 78.9, -46.3, 41.0, 188.4, 96.2])
    q, ok = r.solver.solve(r.fk(qt)[None], q0, None, path=False)
    assert ok[0] and np.abs(q[0] - qt).max() < 1e-6


def test_a_go_on_the_ur5_takes_the_nearest_solution_on_its_nearest_turns():
    """From 10 deg on every joint, Here -Z(50) has no solution near the start (1,500 random starts found five
    solutions, all 164-180 deg away in some joint: the wrist must flip). It used to end at J2 = -335.5, J4 -188.8,
    J5 350, J6 -170 (turns away); now at the solution nearest to the start (Euclidean, each joint on its
    nearest turn), found by that search: (10, 24.48, 14.32, 171.20, -10, +-180 from 10)."""
    src = ("Function main\n  Motor On\n  Go JA(10, 10, 10, 10, 10, 10)\n  Go Here -Z(50)\n"
           "  Print Agl(1), \" \", Agl(2), \" \", Agl(3), \" \", Agl(4), \" \", Agl(5), \" \", Agl(6)\nFend\n")
    out, _, _ = run_source(src, robot="ur5")
    q = np.array([float(v) for v in out.split()])
    assert np.abs(q[:5] - [10.0, 24.48, 14.32, 171.20, -10.0]).max() < 0.01, q
    assert abs(abs(q[5] - 10.0) - 180.0) < 0.01, q


def test_ur5_target_from_a_start_past_a_turn_lands_on_the_target():
    """From J1 = 325.68 (near a turn) to a target 61 deg lower: without the nearest-turn step the solution came
    out with J1 360 away and the wrist flipped; with it, the target's own joints."""
    r = load_robot("ur5")
    q0 = np.array([325.68, 100.55, -27.84, 142.1, 27.62, 79.76])
    qt = np.array([264.92, 34.91, -91.6, 162.86, -49.85, -16.25])
    q, ok = r.solver.solve(r.fk(qt)[None], q0, None, path=False)
    assert ok[0] and np.abs(q[0] - qt).max() < 1e-6


def test_ur5_targets_beyond_reach_are_refused_without_a_search_and_solutions_are_remembered(monkeypatch):
    """A target farther from the base than the arm's links reach (the sum of their lengths) has no solution:
    refused without an iteration. A solved target asked again from the same joints is not solved again."""
    r = load_robot("ur5")
    S = r.solver
    q0 = np.array([10.0, -80.0, 70.0, -60.0, -80.0, 20.0])
    far = r.fk(q0)
    far[:3, 3] *= (S._reach_m * 1000.0 + 1.0) / np.linalg.norm(far[:3, 3])  # 1 mm beyond the bound
    calls = []
    original = type(S)._iterate
    monkeypatch.setattr(type(S), "_iterate", lambda self, *a, **k: calls.append(1) or original(self, *a, **k))
    q, ok = S.solve(far[None], q0, None, path=False)
    assert not ok[0] and calls == []
    qt = q0 + [25.0, -5.0, 10.0, 5.0, 15.0, -20.0]
    first = S.solve(r.fk(qt)[None], q0 + 0.5, None, path=False)[0]
    n = len(calls)
    again = S.solve(r.fk(qt)[None], q0 + 0.5, None, path=False)[0]
    assert n > 0 and len(calls) == n and np.array_equal(first, again) and np.abs(first[0] - qt).max() < 1e-6


def test_cx4_ik_is_exact_at_the_wrist_singularity():
    # J5 = 0 exactly: only J4 + J6 is determined; the solution must still reproduce the pose (a 100 mm tool
    # magnifies any error in J4 + J6)
    r = load_robot("cx4")
    tool = pose_from_xyzuvw(0, 0, 100, 0, 0, 0)
    rng = np.random.default_rng(3)
    for _ in range(100):
        q = rng.uniform(r.range[:, 0] * 0.9, r.range[:, 1] * 0.9)
        q[4] = 0.0
        T = r.fk(q)
        for path in (False, True):
            qs, ok = r.solver.solve(T[None], q + rng.normal(0, 1, 6), r.solver.config_of(q), path=path)
            assert ok[0]
            assert np.abs(r.fk(qs[0]) @ tool - T @ tool).max() < 1e-6


def test_cx4_target_at_full_stretch_is_reachable():
    """A straight arm (J3 where the wrist centre is farthest from J2's axis, found here by scanning FK, not by
    the IK's own constants) comes back through FK a few 1e-12 past the reach limit; it must still solve, with
    and without the compiled kernels (the model's axes meet to ~1e-10 mm: ik.REACH_EPS)."""
    from spel import native

    r = load_robot("cx4")
    v_flange = r.solver.v_flange

    def reach(q3):  # distance of the wrist centre from J2's axis (X through (0, 60, 320) mm: robots/cx4.urdf)
        T = r.fk(np.array([0.0, 0.0, q3, 0.0, 0.0, 0.0]))
        w = T[:3, 3] - T[:3, :3] @ v_flange
        return np.hypot(w[1] - 60.0, w[2] - 320.0)

    lo, hi = 0.0, 180.0  # golden-section search for the farthest J3
    for _ in range(200):
        a, b = lo + (hi - lo) * 0.382, lo + (hi - lo) * 0.618
        lo, hi = (a, hi) if reach(a) < reach(b) else (lo, b)
    q = np.array([20.0, -30.0, (lo + hi) / 2, 40.0, 50.0, 60.0])
    for on in (True, False):
        with native.use_kernels(on):
            sol, ok = r.solver.solve(r.fk(q)[None], q)
        assert ok[0] and np.abs(sol[0] - q).max() < 1e-6
