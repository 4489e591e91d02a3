"""Wrappers of the compiled motion kernels (:mod:`spel.native`, csrc/_spel_kernels.c): they allocate the
outputs and call one loop over samples. Each returns None when the kernels are off; the caller then runs its
numpy code, which the kernel follows formula by formula (``Trapezoid.pos`` on ``sample_times``; the PTP path
of ``plan_joint_move``: time law, interpolation and range check in one call; the slerp / ECP / Tool / Base
products of a CP path; the common case of ``check_joint_path``); tests/test_native.py holds them equal within
1e-9. Units: mm, s, joints in SPEL units.
"""
from __future__ import annotations

import contextvars
import math

import numpy as np

from .. import native
from ..errors import MotionError

_I4 = np.eye(4)


#: The ticks left before the simulated time limit while a motion is planned (None: no limit), set by the
#: controller. A time law of more samples than that, and more than HUGE_MOTION, is refused with error 2990
#: before anything is allocated: it could not end in time, and sampling it (a 300 mm Move at SpeedS 0.1 is 3
#: million samples, about a gigabyte of poses) would cost the memory first. A shorter one is sampled as before
#: (the clock then stops it at the limit, after any refusal along its path).
SAMPLE_BUDGET: contextvars.ContextVar = contextvars.ContextVar("spel_sample_budget", default=None)
HUGE_MOTION = 1_000_000


def sample_count(duration: float, dt: float) -> int:
    """Samples k dt (k = 1..n) of a motion lasting ``duration``: n = ceil(duration / dt), 0 for no duration;
    more than ``SAMPLE_BUDGET`` and HUGE_MOTION is error 2990."""
    if not duration > 0:
        return 0
    n = duration / dt - 1e-9
    budget = SAMPLE_BUDGET.get()
    if budget is not None and n > budget and n > HUGE_MOTION:
        raise MotionError(2990, f"simulated time limit reached: this motion takes {duration:.6g} s, more than the "
                                f"{budget * dt:.6g} s left (--max-time)")
    return int(math.ceil(n))


def trapezoid_samples(prof, dt: float):
    """(t, x): the sample instants k dt (k = 1..n, the last clamped to the duration) of a motion on the
    trapezoid ``prof`` and the distance covered at each. None when the kernels are off."""
    k = native.kernels()
    if k is None:
        return None
    duration = prof.duration
    n = sample_count(duration, dt)
    t, x = np.empty(n), np.empty(n)
    k.trapezoid(float(dt), float(duration), float(prof.distance), float(prof.peak), float(prof.t_acc),
                float(prof.t_cruise), float(prof.a), float(prof.d), t, x)
    return t, x


def ptp_plan(q0, q1, limits, dt: float, lo, hi):
    """A whole PTP path in two compiled calls: (s, q, duration, decel_start, clear). The time law is
    ``normalised_ptp(q1 - q0, *limits)`` (its duration and deceleration start, s); s (N,) its distance at the
    sample instants (``trapezoid_samples``), the last set to 1; q (N, n) = q0 + s (q1 - q0), the last exactly q1;
    ``clear``: every sample inside [lo, hi] (``joint_path_clear`` of a PTP path). ``limits``: each joint's
    (speed, acceleration, deceleration) limit, and lo, hi: contiguous float64 (n,). None when the kernels are
    off."""
    k = native.kernels()
    if k is None:
        return None
    q0, q1 = np.ascontiguousarray(q0, dtype=np.float64), np.ascontiguousarray(q1, dtype=np.float64)
    prof = k.ptp_profile(q0, q1, *limits)  # (duration, distance, peak, t_acc, t_cruise, a, d, decel_start)
    n = sample_count(prof[0], dt)
    s, q = np.empty(n), np.empty((n, len(q0)))
    clear = k.ptp_path(dt, *prof[:7], q0, q1, lo, hi, s, q)
    return s, q, prof[0], prof[7], clear


def cp_poses(P, s, slerp, ecp, end, inv_tool, base):
    """(tcp, flange): TCP poses (N, 4, 4) in base coordinates and Tool 0 poses in robot coordinates of a CP
    path whose controlled point is at P (N, 3) turning by ``slerp`` (a ``frames.Slerp``) at fractions s (N,).
    With an ECP (4, 4) the controlled frame is K_H_T and the TCP is O_H_K = ECP (K_H_T)^-1 (the closed-form
    inverse); the last TCP is ``end`` when given; flange = Base (TCP Tool^-1). None when the kernels are off."""
    k = native.kernels()
    if k is None:
        return None
    c = np.ascontiguousarray
    s = c(s, dtype=np.float64)
    n = len(s)
    tcp, fl = np.empty((n, 4, 4)), np.empty((n, 4, 4))
    k.cp_poses(c(P, dtype=np.float64), s, float(slerp.angle), c(slerp.R0, dtype=np.float64),
               c(slerp.R0K, dtype=np.float64), c(slerp.R0K2, dtype=np.float64),
               _I4 if ecp is None else c(ecp, dtype=np.float64), ecp is not None,
               _I4 if end is None else c(end, dtype=np.float64), end is not None, c(inv_tool, dtype=np.float64),
               _I4 if base is None else c(base, dtype=np.float64), base is not None, tcp, fl)
    return tcp, fl


def joint_path_clear(q, q_start, lo, hi, limit, cp: bool):
    """True when every sample of a joint path q (N, n) is inside [lo, hi] (NaN is not) and, on a CP path, no
    joint moves more than ``limit`` (n,) from the sample before it (the first from ``q_start``). None when the
    kernels are off."""
    k = native.kernels()
    if k is None:
        return None
    return k.path_clear(np.ascontiguousarray(q, dtype=np.float64), np.ascontiguousarray(q_start, dtype=np.float64),
                        lo, hi, limit, bool(cp))
