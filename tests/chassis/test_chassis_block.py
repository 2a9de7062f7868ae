"""The chassis block (torsion spring between the half-bodies) against hand calculations."""

import math

import numpy as np
import pytest

from fourdof import chassis


def test_torsion_moments_by_hand():
    f, r = chassis.torsion_moments(0.010, 0.012, 100000.0)
    assert f == pytest.approx(200.0) and r == pytest.approx(-200.0)
    f, r = chassis.torsion_moments(0.010, 0.012, math.inf)
    assert f == 0.0 and r == 0.0


def test_torsion_moments_over_a_stack_of_stiffnesses():
    k = np.array([[1e5], [math.inf]])
    f, r = chassis.torsion_moments(np.array([[0.01, 0.02]]), np.array([[0.012, 0.02]]), k)
    assert f == pytest.approx(np.array([[200.0, 0.0], [0.0, 0.0]]))
    assert r == pytest.approx(-f)


def test_roll_residuals_rigid_and_flexible():
    assert chassis.roll_residuals(3.0, 4.0, 0.01, 0.012, False, 1e4) == (3.0, 4.0)
    a, b = chassis.roll_residuals(3.0, 4.0, 0.01, 0.012, True, 1e4)
    assert a == pytest.approx(7.0) and b == pytest.approx(20.0)


def _lltd(share, k, kc, mf=0.5):
    # two half-bodies: (kf + kc) pf - kc pr = mf, -kc pf + (kr + kc) pr = 1 - mf (Cramer)
    kf, kr = share * k, (1 - share) * k
    det = (kf + kc) * (kr + kc) - kc * kc
    pf = (mf * (kr + kc) + kc * (1 - mf)) / det
    pr = ((kf + kc) * (1 - mf) + kc * mf) / det
    return kf * pf / (kf * pf + kr * pr)


@pytest.mark.parametrize("ratio, want", [(1.0, 0.80), (3.0, 0.92), (10.0, 0.98)])
def test_delivered_fraction_by_hand(ratio, want):
    k = 50000.0
    e = 1e-5
    hand = (_lltd(0.5 + e, k, ratio * k) - _lltd(0.5 - e, k, ratio * k)) / (2 * e)
    got = chassis.delivered_fraction(k, ratio * k)
    assert got == pytest.approx(hand, rel=1e-6)
    assert got == pytest.approx(want, abs=0.006)
    assert chassis.delivered_fraction(k, math.inf) == 1.0
