"""Compiled kernels (the C extension behind spel.native) against the numpy / Pinocchio paths they stand for: every
public entry point gives the same values within 1e-9 (deg, mm) with kernels on and off, on seeded random inputs
and on the special cases (singular, unreachable, tilted, half turns); some kernel values are worked out by hand;
a wrong call straight into the C module raises instead of touching memory; ``spel --version`` names the status."""
from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from spel import native

if not native.available():
    import shutil

    # in CI, where a C compiler is on PATH, the install must have built the kernels: a failed build (or one
    # older than csrc/) is an error there, not a skip that would hide it
    if os.environ.get("CI") and (shutil.which("cc") or shutil.which("gcc")):
        raise RuntimeError(f"CI with a C compiler, but {native.status()}")
    pytest.skip(f"compiled kernels not built: {native.status()}", allow_module_level=True)

from spel.console import Console  # noqa: E402
from spel.kinematics import kernels as kk  # noqa: E402
from spel.kinematics.frames import pose_from_xyzuvw, xyzuvw_from_pose  # noqa: E402
from spel.kinematics.ik import CHUNK, Config, zero_config_axes  # noqa: E402
from spel.kinematics.robot import load_robot  # noqa: E402
from spel.motion import kernels as mk  # noqa: E402
from spel.errors import MotionError, SpelError  # noqa: E402
from spel.motion.base import MotionRequest, Speeds, check_joint_path, profile_samples  # noqa: E402
from spel.motion.ptp import plan_joint_move  # noqa: E402
from spel.motion.profiles import Trapezoid, normalised_ptp  # noqa: E402

TOL = 1e-9
NAN = math.nan


def both(fn):
    """(fn() with kernels on, fn() with kernels off)."""
    with native.use_kernels(True):
        on = fn()
    with native.use_kernels(False):
        off = fn()
    return on, off


def close(a, b, tol=TOL):
    """Same shape, NaN in the same places, the rest within tol."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    assert a.shape == b.shape
    assert np.array_equal(np.isnan(a), np.isnan(b))
    assert np.abs(np.where(np.isnan(a), 0.0, a - b)).max(initial=0.0) <= tol


def _same_solve(r, T, q_ref, cfg, path):
    """solve() with kernels on and off: the same joints (NaN alike) and ok flags; (q, ok) of the kernels."""
    (q1, ok1), (q0, ok0) = both(lambda: r.solver.solve(T, q_ref, cfg, path=path))
    close(q1, q0)
    assert np.array_equal(ok1, ok0)
    return q1, ok1


def test_wrappers_run_when_on_and_step_aside_when_off():
    """Pins that the "on" side of every comparison below runs the C module and "off" the numpy path: each wrapper
    returns a result with kernels on and None with them off."""
    r, g, Q = load_robot("cx4"), load_robot("gx8"), np.random.default_rng(0).uniform(-30, 30, (3, 6))
    T, c, (lo, hi) = r.fk(Q), r.solver._kernel_consts, r.solver._range_cols
    calls = [lambda: kk.chain_fk(Q, r._fk_kernel_args), lambda: kk.xyzuvw_of(T, 1e-9),
             lambda: kk.spherical_wrist_path(T, Q[0], c, True, True, True, 63),
             lambda: kk.spherical_wrist_target(T, Q[0], c, True, True, True, 1, None, lo, hi, 63),
             lambda: kk.scara(g.fk(np.zeros((2, 4))), np.zeros(4), g.solver._kernel_consts, 1, 1, 11, lo[:4], hi[:4]),
             lambda: kk.numeric_ik(T, Q[0], r._fk_kernel_args, lo, hi, 1e-10, 1e-6, 200),
             lambda: mk.trapezoid_samples(Trapezoid(1.0, 1.0, 1.0, 1.0), 0.1),
             lambda: mk.ptp_plan(Q[0], Q[1], (np.ones(6),) * 3, 0.1, lo, hi),
             lambda: mk.joint_path_clear(Q, Q[0], lo, hi, np.full(6, 99.0), True)]
    assert all(on is not None and off is None for on, off in map(both, calls))


@pytest.mark.parametrize("rid", ["cx4", "gx8", "ur5"])
def test_fk(rid):
    """RobotModel.fk: chain_fk equals Pinocchio on single joint vectors and the numpy batch on a stack crossing
    the CHUNK block boundary (joints up to 20 % beyond the range) and on a stack of stacks (shape kept)."""
    r = load_robot(rid)
    Q = np.random.default_rng(1).uniform(r.range[:, 0] * 1.2, r.range[:, 1] * 1.2, size=(CHUNK + 100, r.n))
    close(*both(lambda: r.fk(Q)))
    for q in Q[:40]:
        close(*both(lambda: r.fk(q)))
    on, off = both(lambda: r.fk(Q[:24].reshape(2, 3, 4, r.n)))
    assert on.shape == (2, 3, 4, 4, 4)
    close(on, off)


def test_pose_columns():
    """xyzuvw_from_pose of a stack (xyzuvw_of) vs uvw_from_rot, also at gimbal lock (V = +-90: U 0, W carries the
    turn) and where a column is -0.0 (reported 0.0)."""
    rng = np.random.default_rng(9)
    xyzuvw = rng.uniform(-180, 180, (500, 6))
    xyzuvw[:50, 4] = rng.choice([-90.0, 90.0], 50)
    xyzuvw[50:60, 3:] = [0.0, -0.0, 0.0]
    T = pose_from_xyzuvw(*xyzuvw.T)
    on, off = both(lambda: xyzuvw_from_pose(T))
    close(on, off)
    assert (on[:50, 3] == 0).all() and not np.signbit(on[50:60, 3:]).any()


def test_v_near_90_is_exact():
    """V within 1e-4 deg or less of +-90 (the CX4's home has V -90): R = Ry(v) built by hand, V read back within
    1e-10 deg, compiled and numpy alike. (An asin of -r20 lost up to ~1e-6 deg there: its slope is infinite.)"""
    vs = np.array([-90 + 1e-6, -90 + 1e-4, 90 - 1e-5, 90 - 3e-7, -89.9])
    T = np.zeros((len(vs), 4, 4))
    c, s = np.cos(np.radians(vs)), np.sin(np.radians(vs))
    T[:, 0, 0], T[:, 0, 2], T[:, 1, 1], T[:, 2, 0], T[:, 2, 2], T[:, 3, 3] = c, s, 1.0, -s, c, 1.0
    for got in both(lambda: xyzuvw_from_pose(T)):
        assert np.abs(got[:, 4] - vs).max() < 1e-10
        assert np.abs(got[:, [3, 5]]).max() < 1e-9  # U = W = 0


def test_fk_hand_values():
    """Independent values: the cx4 at zero joints is Epson's (0, 412.5, 610) mm, U 0 V -90 W -90, i.e.
    R = Ry(-90) Rx(-90) = [[0, 1, 0], [0, 0, 1], [1, 0, 0]]; the gx8 (200 + 250 mm arms on +X) with J1 = 90
    (about +Z) and J3 = -100 mm has its arm on +Y, Z -100, R = Rz(90)."""
    cases = [("cx4", np.zeros(6), [[0, 1, 0], [0, 0, 1], [1, 0, 0]], [0, 412.5, 610]),
             ("gx8", [90.0, 0, -100, 0], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], [0, 450, -100])]
    for rid, q, R, p in cases:
        with native.use_kernels(True):
            T = kk.chain_fk(np.array([q], dtype=np.float64), load_robot(rid)._fk_kernel_args)[0]
        assert np.abs(T[:3, :3] - R).max() < TOL and np.abs(T[:3, 3] - p).max() < TOL and (T[3] == [0, 0, 0, 1]).all()


def test_turn_hand_values():
    """Single cx4 targets (the kernel's nearest_turn_one / turn_with_flag_one, and _solve_one): each revolute joint
    on angle + k 360 nearest its reference inside the range (else the next turn in range; no turn fits J2's 222
    deg range: the one nearest ref); with J4Flag / J6Flag the first of k = 0, 1, -1... of the wrapped angle with
    that flag inside the range, else the first with the flag (out of range), else NaN (J6Flag is never -1)."""
    r = load_robot("cx4")
    base = [10.0, -30.0, 50.0, 100.0, 40.0, 30.0]
    cases = [({}, {5: 700}, {}, {5: 390}), ({}, {5: -200}, {}, {5: -330}),  # ref out of range; one turn back
             ({}, {3: 300}, {}, {3: 100}), ({}, {3: -150}, {}, {3: -260}),
             ({1: 100}, {1: -300}, {}, {1: -260}), ({1: 100}, {}, {}, {1: 100}),  # J2: no turn in range
             ({0: 170}, {0: -170}, {}, {0: 170}),  # -190 is out of J1's range: the next turn
             ({3: -170}, {}, {"j4f": 0}, {3: -170}), ({3: -170}, {}, {"j4f": 1}, {3: 190}),
             ({3: 10}, {}, {"j4f": 1}, {3: 370}),  # no J4Flag 1 turn inside +-270: the first, out of range
             ({5: 30}, {}, {"j6f": 1}, {5: -330}), ({5: 30}, {}, {"j6f": 2}, {5: 390}),
             ({5: 110}, {}, {"j6f": 1}, {5: -250}), ({5: 30}, {5: 400}, {"j6f": -1}, {5: NAN})]
    for target, ref, flags, want in cases:
        q, q_ref, expect = (np.array([d.get(j, v) for j, v in enumerate(base)]) for d in (target, ref, want))
        c = r.solver.config_of(q)
        cfg = Config(c.hand, c.elbow, c.wrist, flags.get("j4f"), flags.get("j6f"))
        for got, ok in both(lambda: r.solver.solve(r.fk(q), q_ref, cfg)):
            close(got[0], expect, 1e-8)  # (the model's J6 axis is 5e-12 off -Y: FK -> IK round trips to ~1e-9)
            assert ok[0] == (not np.isnan(expect).any())


@pytest.mark.parametrize("path", [False, True])
def test_exact_half_turns(path):
    """A J6 exactly 180 deg from its reference stays as solved, not 360 away: off a path round() halves to even
    (k = 0, not +-1: 240 / -240 would also be in range), on a path np.unwrap's rule (a -180 remainder of a
    positive step counts as +180). Each way against its own solution (the two may differ in the last bit)."""
    r = load_robot("cx4")
    for j6 in (120.0, -120.0):
        q = np.array([10.0, -30.0, 50.0, 20.0, 40.0, j6])
        T = r.fk(q)[None]

        def run():
            x = r.solver.solve(T, q, None, path=path)[0][0, 5]
            ref = q.copy()
            ref[5] = x - 180.0 if j6 > 0 else x + 180.0
            assert abs(x - ref[5]) == 180.0  # (exact: the step is representable)
            return r.solver.solve(T, ref, None, path=path)[0][0, 5], x
        for got, x in both(run):
            assert got == x


def _targets(r, rng, n):
    """Tool 0 poses of random cx4 joints: 0-2 at the wrist singularity (J5 = 0), 3 unreachable, 4 with the wrist
    centre on J1's axis (shoulder singularity), 5 and 6 0.01 mm inside and outside the full stretch (J3 at the
    arm's base angle, the wrist centre moved along the shoulder-wrist line)."""
    sv = r.solver
    Q = rng.uniform(r.range[:, 0], r.range[:, 1], size=(n, 6))
    Q[:3, 4] = 0.0
    Q[5:7, 2] = np.degrees(sv._arm_consts[3]) * sv.s3
    with native.use_kernels(False):
        T = r.fk(Q)
    T[3, 0, 3] += 5000.0
    W = T[:, :3, 3] - T[:, :3, :3] @ sv.v_flange
    T[4, :2, 3] -= W[4, :2]
    for k, eps in ((5, -0.01), (6, 0.01)):
        a = np.radians(Q[k, 0]) * sv.s1
        S = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]) @ zero_config_axes(r)[0][1]
        T[k, :3, 3] += eps * (W[k] - S) / np.linalg.norm(W[k] - S)
    return T


CONFIGS = [None] + [Config(h, e, w, j4, j6) for h in "RL" for e in "AB" for w in ("NF", "F")
                    for j4 in (None, 0, 1) for j6 in (None, -1, 0, 1)]


def test_target_ik():
    """SphericalWristSolver.solve of one pose (the kernel vs _solve_one) under every hand, elbow, wrist, J4Flag
    (-, 0, 1) and J6Flag (-, -1, 0, 1): same joints and ok flags, NaN in the same places."""
    r = load_robot("cx4")
    rng = np.random.default_rng(2)
    T = _targets(r, rng, 30)
    refs = rng.uniform(r.range[:, 0], r.range[:, 1], size=(len(T), 6))
    nans = sum(not _same_solve(r, Tk, q_ref, cfg, False)[1][0] for Tk, q_ref in zip(T, refs) for cfg in CONFIGS)
    assert 0 < nans < len(T) * len(CONFIGS) / 2  # both kinds of result were compared


def test_batch_targets():
    """solve(path=False) of 500 cx4 poses at once (the kernel vs _solve_block + turn_with_flag / nearest_turn)
    under a sample of branches and flags: the same joints and ok flags; each row is the one-target result."""
    r = load_robot("cx4")
    rng = np.random.default_rng(3)
    T = _targets(r, rng, 500)
    q_ref = rng.uniform(r.range[:, 0], r.range[:, 1])
    nans = 0
    for cfg in CONFIGS[::5]:
        q, ok = _same_solve(r, T, q_ref, cfg, False)
        nans += (~ok).sum()
        with native.use_kernels(True):
            close(np.concatenate([r.solver.solve(T[k], q_ref, cfg)[0] for k in range(0, 500, 50)]), q[::50], 0.0)
    assert 0 < nans < len(CONFIGS[::5]) * 500 / 2


def _path(rng, n):
    """Joints (n + 1, 6) of a smooth cx4 path, J5 away from 0: J4 sweeps past +180 and J6 past -180 and -360."""
    s = np.linspace(0.0, 1.0, n + 1)[:, None]
    q0 = np.array([-30.0, -40.0, 30.0, 150.0, 30.0, -170.0]) + rng.uniform(-5, 5, 6)
    q1 = np.array([40.0, -20.0, 60.0, 260.0, 60.0, -400.0]) + rng.uniform(-5, 5, 6)
    return q0 + s * (q1 - q0) + 3.0 * np.sin(7.0 * s) * rng.uniform(-1, 1, 6)


@pytest.mark.parametrize("n", [1, 400, CHUNK + 50])
def test_path_ik(n):
    """solve(path=True), the kernel vs _solve_block + unwrap_path: on a path whose J4/J6 wrap (the solution
    recovers the >180 joints, so the unwrap did its work), on other branches, and with an unreachable sample in
    the middle (NaN from there on, in the same places); then unrelated samples (steps of any size)."""
    r = load_robot("cx4")
    rng = np.random.default_rng(n)
    Q = _path(rng, n)
    with native.use_kernels(False):
        T = r.fk(Q[1:])
    q, ok = _same_solve(r, T, Q[0], None, True)
    assert ok.all() and (n == 1 or np.abs(q - Q[1:]).max() < 1e-6)  # (one sample: a 230 deg J6 step)
    for cfg in (Config(hand="L"), Config(elbow="B"), Config(wrist="F")):
        _same_solve(r, T, Q[0], cfg, True)
    if n > 1:
        T[n // 2, 0, 3] += 5000.0
        ok = _same_solve(r, T, Q[0], None, True)[1]
        assert ok[: n // 2].all() and not ok[n // 2:].any()
    T = _targets(r, rng, 300)[::-1]  # unrelated samples: steps of any size (many near 180), the special ones last
    ok = _same_solve(r, T, Q[0], None, True)[1]
    assert ok[:290].all() and not ok[-4:].any()


def test_scara_targets():
    """gx8 ScaraSolver.solve of targets, by hand: X, Y = (200 cos 30 + 250 cos 90, 200 sin 30 + 250 sin 90), U
    110, Z -100 is (30, 60, -100, 20) hand L and, mirrored about the line to the point (phi = atan2(Y, X)),
    (2 phi - 30, -60, -100, 110 - (2 phi - 30) + 60) hand R; J4 on the turn nearest its ref (-300: -340); a J1
    of 200 (atan2 gives -160) found past 180 inside J1's -62..242; out of reach or tilted 5 deg: NaN."""
    r = load_robot("gx8")
    q = np.array([30.0, 60.0, -100.0, 20.0])
    T = r.fk(q)
    q1r = 2.0 * math.degrees(math.atan2(350.0, 200.0 * math.cos(math.radians(30.0)))) - 30.0
    T_far, T_tilt = T.copy(), T @ pose_from_xyzuvw(0, 0, 0, 0, 5.0, 0)
    T_far[0, 3] = 1000.0
    cases = [(T, q, "L", q), (T, q, "R", [q1r, -60.0, -100.0, 170.0 - q1r]),
             (T, [30, 60, 0, -300], "L", [30, 60, -100, -340]),
             (r.fk([200.0, 20.0, -10.0, 0.0]), [150, 20, 0, 0], "L", [200, 20, -10, 0]),
             (T_far, q, "L", [NAN] * 4), (T_tilt, q, "L", [NAN] * 4), (T_tilt, q, "R", [NAN] * 4)]
    for Tk, q_ref, hand, want in cases:
        for got, ok in both(lambda: r.solver.solve(Tk, np.asarray(q_ref, dtype=np.float64), Config(hand=hand))):
            close(got[0], want, 1e-9)
            assert ok[0] == (not np.isnan(want).any())


def test_scara_path():
    """gx8 solve(path=True), the kernel vs numpy + unwrap_path: J1 crosses 180 (to 230) and J4 crosses 180 (to
    300) and both are recovered; hand R too; an unreachable sample and (another run) a tilted one make that sample
    NaN and every revolute joint after it (J3, prismatic, comes back), in the same places."""
    r = load_robot("gx8")
    s = np.linspace(0.0, 1.0, 401)[:, None]
    Q = np.array([150.0, 40.0, -50.0, 100.0]) + s * np.array([80.0, 20.0, -50.0, 200.0])
    with native.use_kernels(False):
        T = r.fk(Q[1:])
    q, ok = _same_solve(r, T, Q[0], None, True)
    assert ok.all() and np.abs(q - Q[1:]).max() < 1e-9 and q[-1, 0] > 229 and q[-1, 3] > 299
    _same_solve(r, T, Q[0], Config(hand="R"), True)
    T_far, T_tilt = T.copy(), T.copy()
    T_far[200, 0, 3] += 2000.0
    T_tilt[200] = T[200] @ pose_from_xyzuvw(0, 0, 0, 0, 0, 0.1)
    for T2 in (T_far, T_tilt):
        q, ok = _same_solve(r, T2, Q[0], None, True)
        assert ok[:200].all() and not ok[200:].any() and np.flatnonzero(np.isnan(q[:, 2])).tolist() == [200]


def test_numeric_path_ik():
    """ur5 NumericSolver.solve(path=True): the C damped least squares vs Pinocchio's on a smooth path (J6 turning
    200 deg) within 1e-9 deg, recovering the joints; an unreachable sample makes it and all after it NaN in both.
    path=False (targets, each on its own) stays on Pinocchio: bit-identical results with kernels on and off."""
    r = load_robot("ur5")
    rng = np.random.default_rng(7)
    s = np.linspace(0.0, 1.0, 301)[:, None]
    Q = (np.array([10.0, -60.0, 80.0, -100.0, -90.0, 30.0]) + s * np.array([60.0, 20.0, -30.0, 50.0, 40.0, 200.0])
         + 2.0 * np.sin(5.0 * s) * rng.uniform(-1, 1, 6))
    with native.use_kernels(False):
        T = r.fk(Q[1:])
    q, ok = _same_solve(r, T, Q[0], None, True)
    assert ok.all() and np.abs(q - Q[1:]).max() < 1e-6
    T[200, 0, 3] += 5000.0
    ok = _same_solve(r, T, Q[0], None, True)[1]
    assert ok[:200].all() and not ok[200:].any()
    (q1, ok1), (q0, ok0) = both(lambda: r.solver.solve(T[::25], Q[0], None, path=False))
    assert np.array_equal(q1, q0, equal_nan=True) and np.array_equal(ok1, ok0)
    assert ok1.tolist() == [True] * 8 + [False] + [True] * 3  # (targets are each on their own: only 200 fails)


def test_profile_samples():
    """profile_samples on trapezoids, triangles (distance too short for v), normalised PTP profiles and zero
    distance, at several dt; plus the hand values of the triangle L = v = a = d = 1 (peak 1 at t = 1, T = 2)."""
    rng = np.random.default_rng(4)
    profs = [Trapezoid(0.0, 1.0, 1.0, 1.0), Trapezoid(1.0, 1.0, 1.0, 1.0),
             normalised_ptp(np.zeros(6), *[np.ones(6)] * 3),
             normalised_ptp(rng.uniform(-90, 90, 6), *rng.uniform(100, 900, (3, 6)))]
    profs += [Trapezoid(10 ** rng.uniform(-4, 3), *rng.uniform(10, 500, 3)) for _ in range(40)]
    assert any(p.t_cruise == 0 < p.distance for p in profs) and any(p.t_cruise > 0 for p in profs)
    for prof in profs:
        for dt in (0.001, 0.0037, 0.01):
            (t1, x1), (t0, x0) = both(lambda: profile_samples(prof, dt))
            close(t1, t0)
            close(x1, x0)
    for dt, t, x in ((0.5, [0.5, 1, 1.5, 2], [0.125, 0.5, 0.875, 1]), (0.75, [0.75, 1.5, 2], [0.28125, 0.875, 1])):
        for got_t, got_x in both(lambda: profile_samples(Trapezoid(1.0, 1.0, 1.0, 1.0), dt)):
            close(got_t, t, 1e-12)
            close(got_x, x, 1e-12)
    assert all(len(a) == 0 for pair in both(lambda: profile_samples(profs[0], 0.001)) for a in pair)


def _plan(req, q1):
    """plan_joint_move's trajectory, or the error it raised."""
    try:
        return plan_joint_move(req, q1)
    except MotionError as exc:
        return exc


@pytest.mark.parametrize("rid", ["cx4", "gx8"])
def test_ptp_paths(rid):
    """plan_joint_move (ptp_plan: time law, interpolation and range check compiled) vs the numpy sequence on
    random moves inside the range, a target outside it (4001 raised before any sample), a start outside it (the
    path cut at its first sample outside), no move at all (also from outside to outside: refused), targets at
    the edges of the range's tolerance and just past it, and joint moves around the 1e-12 at which a joint
    counts as moving: the same samples, fractions and errors, the samples, fractions, duration and deceleration
    start to the bit (the same float operations in the same order)."""
    r = load_robot(rid)
    rng = np.random.default_rng(7)
    lo, hi = r.range[:, 0], r.range[:, 1]
    moves = [(rng.uniform(lo, hi), rng.uniform(lo, hi)) for _ in range(20)]
    inside = rng.uniform(lo, hi)
    outside = inside.copy()
    outside[1] = hi[1] + 5.0
    edge_lo, edge_hi, beyond = inside.copy(), inside.copy(), inside.copy()
    edge_lo[0], edge_hi[2], beyond[2] = lo[0] - 1e-7, hi[2] + 1e-7, hi[2] + 2e-7  # the range's tolerance is 1e-7
    tiny, small = inside.copy(), inside.copy()
    tiny[3] += 5e-13  # below the 1e-12 at which a joint counts as moving: no motion
    small[3] += 2e-12
    moves += [(inside, outside), (outside, inside), (inside, inside.copy()), (outside, outside.copy()),
              (inside, edge_lo), (inside, edge_hi), (inside, beyond), (inside, tiny), (inside, small)]
    results = []
    for q0, q1 in moves:
        req = MotionRequest("go", r, q0, [], np.eye(4), Speeds(speed=50, accel=40, decel=30), 0.001)
        on, off = both(lambda: _plan(req, q1))
        results.append(off)
        if isinstance(off, MotionError):
            assert isinstance(on, MotionError) and (on.number, str(on)) == (off.number, str(off))
            continue
        assert (on.error is None) == (off.error is None) and on.ticks == off.ticks
        assert (on.duration, on.decel_start) == (off.duration, off.decel_start)
        assert np.array_equal(on.q, off.q) and np.array_equal(on.progress, off.progress)  # the same operations
        close(on.length, off.length)  # (the chord comes from FK: compiled and numpy FK agree to ~1e-12)
    # the edge cases, worked out by hand: outside -> outside and beyond the tolerance are refused; the edges of
    # the tolerance are inside; 5e-13 is no move (no sample), 2e-12 a move
    *_, out_out, at_lo, at_hi, past, no_move, move = results
    assert isinstance(out_out, MotionError) and out_out.number == 4001
    assert isinstance(past, MotionError) and past.number == 4001
    assert at_lo.error is None and at_hi.error is None and at_lo.ticks > 0 and at_hi.ticks > 0
    assert no_move.ticks == 0 and no_move.duration == 0.0 and move.ticks > 0
    cut = plan_joint_move(MotionRequest("go", r, outside, [], np.eye(4), Speeds(), 0.001), inside)
    assert cut.error.number == 4001 and cut.ticks == 0  # its first sample is still outside
    assert isinstance(_plan(MotionRequest("go", r, inside, [], np.eye(4), Speeds(), 0.001), outside), MotionError)


@pytest.mark.parametrize("rid", ["cx4", "gx8"])
def test_check_joint_path(rid):
    """check_joint_path (joint_path_clear, then the numpy diagnosis) vs the numpy checks: the same (index,
    error number, message) on clean, NaN, out-of-range (also just inside the 1e-7 tolerance), too fast, flipping
    and wrist-singular paths, PTP and CP; the error numbers are the documented ones."""
    r = load_robot(rid)
    rng = np.random.default_rng(5)
    dt, lo, hi = 0.001, r.range[:, 0], r.range[:, 1]
    step = r.vmax * dt
    q_start = (lo + hi) / 2 + 1.0
    clean = q_start + np.cumsum(rng.uniform(-0.5, 0.5, (300, r.n)) * step, axis=0)

    def case(rows=None, j=0, f=None, start=None):
        q, q0 = clean.copy(), q_start.copy()
        if f is not None:
            q[rows, j] = f(q[rows, j])
        if start is not None:
            q0[j] = start
        return q, q0
    edge = case(slice(None), 0, lambda v: hi[0] + 0.5e-7, start=hi[0] + 0.5e-7)  # inside the 1e-7 tolerance
    ramp = case(slice(None), 0, lambda v: np.linspace(hi[0] - 0.1, hi[0] + 0.1, 301)[1:], start=hi[0] - 0.1)
    cases = [(case(), None, None), ((clean[:0], q_start), None, None), (edge, None, None), (ramp, 4001, 4001),
             (case(150, 1, lambda v: np.nan), 4010, 4010), (case(-1, 0, lambda v: lo[0] - 2e-7), 4001, 4011),
             (case(-1, 1, lambda v: v - 5.0), None, 4012), (case(slice(None), 1, lambda v: v + 5.0), None, 4012),
             (case(slice(200, None), 0, lambda v: v + 2.0 * step[0]), None, 4012),
             (case(-1, 0, lambda v: clean[-2, 0] + step[0]), None, None),  # exactly at the speed limit
             (case(slice(100, None), 0, lambda v: v + 40.0), None, 4011)]
    if rid == "cx4":  # J4 too fast with J5 near 0: the wrist singularity (4011, not 4012)
        wrist = case(slice(50, None), 3, lambda v: v + 2.0 * step[3])
        wrist[0][:, 4] = 1.0
        cases.append((wrist, None, 4011))
    for (q, q0), want_ptp, want_cp in cases:
        for cp, want in ((False, want_ptp), (True, want_cp)):
            on, off = both(lambda: check_joint_path(r, q0, q, dt, cp))
            key = [(k, e and (e.number, e.message)) for k, e in (on, off)]
            assert key[0] == key[1]
            assert (on[1] and on[1].number) == want
            if want is None:
                assert on[0] == len(q)


PROGRAMS = {
    "cx4": ["Motor On; Power High; Speed 50; Accel 50, 50; SpeedS 200; AccelS 2000, 2000; SpeedR 100; AccelR 900, 900",
            "TLSet 1, XY(0, 0, 100, 0, 0, 0); Tool 1; ECPSet 1, XY(300, 150, 250, 0, 0, 0)",
            "Go XY(300, 0, 350, 0, 0, 180)", "Move XY(300, 200, 300, 30, 0, 180)",
            "Arc3 XY(350, 100, 330, 15, 0, 180), XY(300, 0, 350, 0, 0, 180)",
            "ECP 1; Move XY(300, 40, 350, 20, 5, 180) ECP; ECP 0",
            "Arc XY(350, 100, 330, 15, 0, 180), XY(300, 200, 300, 30, 0, 180)",
            "Move XY(300, 200, 300, 40, 10, 170) ROT",
            "Base XY(10, 20, 0, 5, 0, 0); Move XY(250, 50, 300, 0, 0, 180); Go XY(250, -100, 400, 10, 20, 170)"],
    "gx8": ["Motor On; Power High; Speed 50; Accel 50, 50; SpeedS 500; AccelS 5000, 5000",
            "Go XY(300, 100, -50, 0)", "Move XY(300, -100, -80, 45)", "Go XY(250, 150, -20, -30)"],
    "ur5": ["Motor On; Power High; Speed 30; SpeedS 200; AccelS 2000, 2000",
            "Move Here +X(30) +Y(20)", "Go Here -Z(20)", "Move Here -X(30)"],
}


@pytest.mark.parametrize("rid", sorted(PROGRAMS))
def test_whole_motions(rid):
    """Planned motions through the Console (ptp_samples, cp_poses with Tool, ECP and Base, the IK paths, the
    checks): the whole trace (time, line, joints, poses) and the motion records agree; every motion moves."""
    def run():
        c = Console(robot=rid, record=True)
        sizes = []
        for stmt in PROGRAMS[rid]:
            c.execute(stmt)
            sizes.append(len(c.ctl.trace))
        return c.ctl.trace.arrays(), c.ctl.motions, sizes
    (a1, m1, s1), (a0, m0, s0) = both(run)
    assert s1 == s0 and [(m.command, m.ticks) for m in m1] == [(m.command, m.ticks) for m in m0]
    close([(m.length, m.duration) for m in m1], [(m.length, m.duration) for m in m0])  # from FK of the start
    first_move = 2 if rid == "cx4" else 1
    assert all(b > a for a, b in zip(s1[first_move - 1:], s1[first_move:]))
    for x1, x0 in zip(a1, a0):
        close(x1, x0)


def test_version_names_kernel_status():
    """``spel --version`` says whether the compiled kernels run: on by default, off with SPEL_NATIVE=0."""
    env = {k: v for k, v in os.environ.items() if k != "SPEL_NATIVE"}
    for extra, want in (({}, "compiled kernels: on"), ({"SPEL_NATIVE": "0"}, "compiled kernels: off (SPEL_NATIVE=0)")):
        out = subprocess.run([sys.executable, "-m", "spel", "--version"], env={**env, **extra}, capture_output=True,
                             text=True, timeout=60, check=True).stdout
        assert out.startswith("spel ") and want in out


def test_bad_buffers_raise():
    """The C module checks every buffer (size, dtype, contiguity, writability) before it touches one: a wrong
    call raises ValueError (TypeError for a wrong argument count) and leaves the output as it was."""
    r = load_robot("cx4")
    with native.use_kernels(True):
        k = native.kernels()
    (n, *chain), c, (lo, hi) = r._fk_kernel_args, r.solver._kernel_consts, r.solver._range_cols
    q, s, F = np.zeros((5, 6)), np.linspace(0.0, 1.0, 5), np.zeros((3, 4, 4))
    ro = np.full((5, 4, 4), 7.0)
    ro.flags.writeable = False

    def o(*shape, dtype=np.float64):
        return np.full(shape, 7.0, dtype)
    tp = (0.01, 1.0, 1.0, 1.0, 0.5, 0.0, 2.0, 2.0)  # dt and a trapezoid's numbers
    cases = [(k.chain_fk, (q, n, *chain), o(4, 4, 4)), (k.chain_fk, (q, n, *chain), o(5, 4, 4, dtype=np.float32)),
             (k.chain_fk, (q, n, *chain), o(5, 4, 8)[..., ::2]), (k.chain_fk, (q, n, *chain), ro),
             (k.chain_fk, (q, 7, *chain), o(5, 4, 4)), (k.ptp_path, (*tp, q[0], np.zeros(5), lo, hi, o(5)), o(5, 6)),
             (k.ptp_path, (*tp, q[0], q[1], lo, hi, o(5)), o(5, 5)), (k.ptp_path, (*tp, q[0], q[1], lo[:5], hi, o(5)),
                                                                   o(5, 6)),
             (k.ptp_path, (*tp, q[0], q[1], lo, hi, o(5, dtype=np.int64)), o(5, 6)),  # int64 fractions
             (k.ptp_profile, (q[0], q[1], lo, hi), lo[:5]), (k.ptp_profile, (q[0], q[1], lo, hi), np.arange(6)),
             (k.ptp_profile, (q[0], np.ones(6), -np.abs(lo), hi), hi),  # a negative speed limit
             (k.trapezoid, (0.01, 1.0, 1.0, 1.0, 0.5, 0.0, 2.0, 2.0, o(100)), o(99)),
             (k.xyzuvw, (F, 1e-9), o(4, 6)), (k.sw_path, (F, q[0], c[:-1], 1, 1, 1, 63), o(3, 6)),
             (k.sw_target, (F, q[0], c, 1, 1, 1, 0, 0, 0, 0, lo[:5], hi, 63), o(3, 6)),
             (k.scara, (F, np.zeros(4), np.zeros(10), 1, 1, 11, lo[:4], hi[:4]), o(3, 6)),
             (k.numeric_ik, (F, q[0], n, *chain, lo, hi, 1e-10, 1e-6, 200), o(3, 5)),
             (k.cp_poses, (np.zeros((3, 3)), s[:3], 0.0, *[np.eye(3)] * 3, *[np.eye(4), 0] * 2, np.eye(4), np.eye(4), 0,
                           o(2, 4, 4)), o(3, 4, 4)), (k.path_clear, (q, q[0], lo[:5], hi, np.ones(6)), True)]
    for fn, args, out in cases:
        arrays = [a for a in (*args, out) if isinstance(a, np.ndarray)]
        before = [a.copy() for a in arrays]
        with pytest.raises(ValueError):
            fn(*args, out)
        assert all(np.array_equal(a, b) for a, b in zip(arrays, before))
    with pytest.raises(TypeError):
        k.ptp_path(s, q[0])


DIFFERENTIAL_PROGRAMS = int(os.environ.get("SPEL_FUZZ_EXAMPLES", "150"))


def _motion_programs(n: int) -> list[str]:
    """``n`` programs of 4-16 of test_fuzz_gen's motion statements (Go, Move, Jump3, Arc3 on reachable and
    unreachable points, Speed/Accel/SpeedS with bad values, Tool, TLSet, Local, Motor, Power), in its main
    function, with an error handler that reports and goes on; derandomised, so the same ones each run."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from test_fuzz_gen import MAIN_HEAD, PRELUDE, motion

    out: list[str] = []
    body = st.lists(motion, min_size=4, max_size=16)

    @settings(max_examples=n, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(body)
    def collect(lines):
        out.append(PRELUDE + MAIN_HEAD + "  OnErr GoTo eh\n" + "".join(f"  {x}\n" for x in lines)
                   + "  Exit Function\neh:\n  Print \"err \", Err, \" \", Erl\n  EResume Next\nFend\n")

    collect()
    return out


def test_differential_generated_programs_run_the_same_with_and_without_the_kernels(tmp_path, monkeypatch):
    """Differential fuzzing: generated motion programs (``_motion_programs``) run with the kernels on and off:
    the same output (errors included: each is printed with its line by the handler), the same trace ticks and
    lines, and joints and pose columns within 1e-8."""
    from test_fuzz_gen import _build, _run

    monkeypatch.chdir(tmp_path)  # (a program may write files)
    moved = errors = 0
    for text in _motion_programs(DIFFERENTIAL_PROGRAMS):
        with native.use_kernels(True):
            out1, arrays1, err1 = _run(_build(text))
        with native.use_kernels(False):
            out0, arrays0, err0 = _run(_build(text))
        assert (out1, err1) == (out0, err0), text
        (t1, line1, q1, pose1), (t0, line0, q0, pose0) = arrays1, arrays0
        assert np.array_equal(t1, t0) and np.array_equal(line1, line0), text
        # 1e-8, not 1e-9: Here is rounded to 1e-9 mm/deg, so a 1e-13 difference that straddles a rounding step
        # becomes up to 5e-10 in a point made from Here (Go Here +X(10)), and a few 1e-9 after the motions on it
        close(q1, q0, 1e-8)
        # X, Y, Z and V as they are; U and W times cos V: next to V = +-90 they are ill-conditioned alone, by
        # 1 / cos V (at V = -89.9999998 a 1e-13 in the pose turned U and W by 0.05 deg in opposite senses)
        close(pose1[:, [0, 1, 2, 4]], pose0[:, [0, 1, 2, 4]], 1e-8)
        cos_v = np.cos(np.radians(pose0[:, 4]))[:, None]
        close((pose1[:, [3, 5]] - pose0[:, [3, 5]]) * cos_v, np.zeros((len(cos_v), 2)), 1e-8)
        moved += len(t1) > 1
        errors += "err " in out1
    # (motions and refusals were compared, not only empty traces)
    assert moved >= DIFFERENTIAL_PROGRAMS // 5 and errors >= DIFFERENTIAL_PROGRAMS // 4, (moved, errors)
