"""The roll / load-transfer block's equations against hand calculations written here."""

import math

import numpy as np
import pytest

from fourdof import roll
from fourdof.kinematics.base import AxleChannels


def _channels(tan_left, tan_right, G=None):
    v = np.zeros((2, 8))
    v[:, 3] = (tan_left, tan_right)
    return AxleChannels(values=v, spring_jacobian=None, bar_jacobian=None, jacking_matrix=G,
                        roll_centre_height_m=np.asarray(0.0), roll_centre_lateral_m=np.asarray(0.0))


def test_jacking_on_independent_force_lines():
    # each corner: J = tan * F_link, e.g. 0.1 * 2000 N = 200 N up; -0.1 * 1500 = -150 N
    j = roll.jacking_loads(_channels(0.1, -0.1), np.array([2000.0, 1500.0]))
    assert j == pytest.approx([200.0, -150.0])


def test_jacking_through_a_coupling_matrix():
    G = np.array([[0.2, 0.05], [-0.05, -0.2]])
    j = roll.jacking_loads(_channels(0.0, 0.0, G), np.array([1000.0, 3000.0]))
    # by hand: 0.2*1000 + 0.05*3000 = 350; -0.05*1000 - 0.2*3000 = -650
    assert j == pytest.approx([350.0, -650.0])


def test_link_force_takes_off_the_unsprung_inertia():
    f = roll.link_forces(np.array([1000.0, 2000.0, 1500.0, 2500.0]),
                         np.array([15.0, 15.0, 20.0, 20.0]), np.asarray(10.0))
    assert f == pytest.approx([850.0, 1850.0, 1300.0, 2300.0])


def test_heave_and_pitch_balance_the_downforce():
    susp = np.array([100.0, 200.0, 300.0, 400.0])
    x = np.array([0.0, 0.0, -2.5, -2.5])
    vert, pitch = roll.heave_pitch_residuals(susp, x, 2.5, 250.0, 750.0)
    assert vert == pytest.approx(0.0)  # 1000 N of suspension force change carries 1000 N
    # moments about the front axle: -2.5 * (300 + 400) + 2.5 * 750 = 125 N m
    assert pitch == pytest.approx(125.0)


def test_half_body_suspension_moment_and_roll_residual():
    y0 = np.array([0.7, -0.7])
    phi = 0.02
    Q = np.array([2000.0, 2000.0])
    dq = np.array([-300.0, 300.0])
    y_cp = np.array([0.69, -0.71])
    jack = np.array([-40.0, 60.0])
    m = roll.suspension_roll_moment(y0, np.asarray(phi), Q, dq, y_cp, jack)
    want = (0.7 * math.cos(phi) * 1700.0 - 0.7 * math.cos(phi) * 2300.0
            + 0.69 * -40.0 - 0.71 * 60.0)
    assert m == pytest.approx(want)
    r = roll.half_body_roll_residual(400.0, 10.0, 0.35, 0.05, phi, m, 0.0, 25.0, 9.81)
    assert r == pytest.approx(400 * 10 * 0.35 + 400 * 9.81 * 0.30 * math.sin(phi) + want + 25.0)


def test_wheel_loads_are_static_plus_the_three_parts():
    fz = roll.wheel_loads(np.array([2000.0, 2000.0]), np.array([-300.0, 300.0]),
                          np.array([-50.0, 70.0]), np.array([-20.0, 20.0]))
    assert fz == pytest.approx([1630.0, 2390.0])


def test_unsprung_transfer_by_hand():
    left, right = roll.unsprung_transfer(30.0, 0.28, 1.4, 12.0)
    assert right == pytest.approx(30 * 12 * 0.28 / 1.4) and left == pytest.approx(-right)


def test_rigid_split_and_static_load_models():
    fy = np.array([1000.0, 2000.0, 1500.0, 2500.0])
    fzs = np.full(4, 2000.0)
    aero = roll.aero_corner_loads(200.0, 300.0)
    assert aero == pytest.approx([100.0, 100.0, 150.0, 150.0])
    fz, change = roll.rigid_split_loads(fy, 0.3, np.array([1.5, 1.4]), fzs, aero)
    lt_f, lt_r = 3000 * 0.3 / 1.5, 4000 * 0.3 / 1.4
    assert fz == pytest.approx([2100 - lt_f, 2100 + lt_f, 2150 - lt_r, 2150 + lt_r])
    assert change == pytest.approx(fz - fzs)
    fz, change = roll.static_loads(fzs, aero, (4,))
    assert fz == pytest.approx([2100.0, 2100.0, 2150.0, 2150.0])


def test_load_transfer_split_sums_to_the_total():
    fzs = np.array([2000.0, 2000.0])
    jack, dq, uns = np.array([-50.0, 70.0]), np.array([-300.0, 300.0]), np.array([-20.0, 20.0])
    fz = fzs + jack + dq + uns
    s = roll.load_transfer_split(fz, fzs, jack, dq, uns)
    assert s["geometric"] == pytest.approx(60.0)
    assert s["elastic"] == pytest.approx(300.0)
    assert s["unsprung"] == pytest.approx(20.0)
    assert s["total"] == pytest.approx(380.0)


def test_rigid_chassis_estimate_with_rigid_tyres():
    # rigid tyres: phi = m_s a h1 / (K_f + K_r - m_s g h1), h1 = h_s - mass-weighted RC height
    m_half = np.array([200.0, 250.0])
    K = np.array([30000.0, 25000.0])
    rc = np.array([0.03, 0.06])
    a, g, hs = 9.0, 9.81, 0.32
    phi, lt = roll.rigid_chassis_estimate(
        accel=a, half_mass_kg=m_half, sprung_cg_height_m=hs, roll_stiffness_N_m_per_rad=K,
        roll_centre_height_m=rc, tyre_roll_stiffness_N_m_per_rad=np.array([np.inf, np.inf]),
        unsprung_axle_kg=np.array([26.0, 32.0]), unsprung_cg_height_m=(0.27, 0.28),
        track_m=np.array([1.4, 1.35]), g=g)
    ms = 450.0
    h1 = hs - (200 * 0.03 + 250 * 0.06) / ms
    want = ms * a * h1 / (55000.0 - ms * g * h1)
    assert phi == pytest.approx(want)
    # front: (geometric 200 a 0.03 + elastic K_f phi + unsprung 26 a 0.27) / t_f
    assert lt[0] == pytest.approx((200 * a * 0.03 + 30000 * want + 26 * a * 0.27) / 1.4)
