"""The trapezoid time law alone, with numbers checked by hand."""
import numpy as np
import pytest

from spel.motion.profiles import Trapezoid, normalised_ptp


def test_trapezoid_hand_values():
    # v 4, a 2, d 1 over 32: accelerate 2 s (4 units), decelerate 4 s (8 units), cruise 20 units = 5 s: T = 11
    p = Trapezoid(32, 4, 2, 1)
    assert p.duration == pytest.approx(11.0)
    assert p.decel_start == pytest.approx(7.0)
    t = np.array([-1, 0, 1, 2, 4.5, 7, 9, 11, 12])
    assert np.allclose(p.pos(t), [0, 0, 1, 4, 14, 24, 30, 32, 32])
    assert np.allclose(p.vel(t), [0, 0, 2, 4, 4, 4, 2, 0, 0])


def test_triangle_when_the_distance_is_short():
    # a = d = 1 over 4: peak sqrt(4) = 2 at t = 2, T = 4
    p = Trapezoid(4, 10, 1, 1)
    assert p.peak == pytest.approx(2.0)
    assert p.duration == pytest.approx(4.0)
    assert p.pos(2.0) == pytest.approx(2.0)


def test_ptp_lead_axis_sets_the_normalised_limits():
    # joint 1 moves 90 with vmax 45 -> 0.5/s; joint 2 moves 10 with vmax 100 -> 10/s: joint 1 leads
    p = normalised_ptp([90, -10], [45, 100], [90, 1000], [90, 1000])
    assert p.v == pytest.approx(0.5)
    assert p.a == pytest.approx(1.0)
