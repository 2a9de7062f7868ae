"""The assembled solve against closed forms written here, independently of the solver.

Linear limit: linear kinematics (fixed roll centres), constant installation
ratios, rigid tyres, small angles. References: Milliken & Milliken, Race Car
Vehicle Dynamics (1995), ch. 18 (lateral load transfer decomposition) and
ch. 5 (understeer gradient); the two-half-body chassis model of Deakin et
al., SAE 2000-01-3554.
"""

import math

import numpy as np
import pytest
from carfactory import LinearFixtureTire, make_car

from fourdof.solver import solve

G = 9.80665


def closed_form(car_kw, ay, kch=math.inf):
    """Per-axle (geometric, elastic, unsprung) load transfer [N] and roll [rad]."""
    m = car_kw["mass"]
    f = car_kw["front_frac"]
    h = car_kw["h"]
    muf, mur = car_kw["muf"], car_kw["mur"]
    huf, hur = car_kw["huf"], car_kw["hur"]
    tf, tr = car_kw["tf"], car_kw["tr"]
    ms = m - muf - mur
    hs = (m * h - muf * huf - mur * hur) / ms
    msf = m * f - muf
    msr = ms - msf
    Kf = car_kw["kf"] * car_kw["irf"] ** 2 * tf**2 / 2 + car_kw["barf"] * car_kw["bar_irf"] ** 2 * tf**2
    Kr = car_kw["kr"] * car_kw["irr"] ** 2 * tr**2 / 2 + car_kw["barr"] * car_kw["bar_irr"] ** 2 * tr**2
    hf, hr = car_kw["rcf"], car_kw["rcr"]
    if math.isinf(kch):
        h1 = hs - (msf * hf + msr * hr) / ms
        phi = ms * ay * h1 / (Kf + Kr - ms * G * h1)
        phif = phir = phi
    else:
        A = np.array([[Kf + kch - msf * G * (hs - hf), -kch],
                      [-kch, Kr + kch - msr * G * (hs - hr)]])
        b = np.array([msf * ay * (hs - hf), msr * ay * (hs - hr)])
        phif, phir = np.linalg.solve(A, b)
    front = (msf * ay * hf / tf, Kf * phif / tf, muf * ay * huf / tf)
    rear = (msr * ay * hr / tr, Kr * phir / tr, mur * ay * hur / tr)
    return front, rear, phif, phir


BASE = dict(mass=600.0, front_frac=0.45, h=0.35, L=2.5, tf=1.5, tr=1.45, muf=40.0, mur=45.0,
            huf=0.28, hur=0.30, kf=60e3, kr=70e3, irf=0.9, irr=0.8, barf=25e3, barr=8e3,
            bar_irf=0.6, bar_irr=0.5, rcf=0.04, rcr=0.08)


@pytest.mark.parametrize("ay_g", [0.2, 0.8, 1.5])
@pytest.mark.parametrize("kch", [math.inf, 3000.0 * 180 / math.pi])
def test_load_transfer_decomposition_matches_closed_form(ay_g, kch):
    car = make_car(**BASE, kch=kch)
    ay = ay_g * G
    res = solve(car, ay=ay, radius=200.0)
    assert res.converged
    beta = math.radians(res.body["body_slip_deg"])
    ay_v = ay * math.cos(beta)  # vehicle-frame lateral acceleration
    front, rear, phif, phir = closed_form(BASE, ay_v, kch)
    for name, ref in (("front", front), ("rear", rear)):
        lt = res.axles[name]["load_transfer_N"]
        got = (lt["geometric"], lt["elastic"], lt["unsprung"])
        np.testing.assert_allclose(got, ref, rtol=2e-3, atol=1e-6)
        assert lt["total"] == pytest.approx(sum(got), abs=1e-8 * car.weight_N)
    assert math.radians(res.body["roll_front_deg"]) == pytest.approx(phif, rel=2e-3)
    assert math.radians(res.body["roll_rear_deg"]) == pytest.approx(phir, rel=2e-3)


def test_understeer_gradient_linear_tyres():
    cf, cr = 30000.0, 42000.0  # N/rad per tyre
    kw = dict(BASE)
    car = make_car(**kw, tire_f=LinearFixtureTire(cf), tire_r=LinearFixtureTire(cr))
    R = 400.0
    m = kw["mass"]
    mf, mr = m * kw["front_frac"], m * (1 - kw["front_frac"])
    K = mf / (2 * cf) - mr / (2 * cr)  # rad per (m/s^2)
    for ay in (0.5, 1.0, 2.0):
        res = solve(car, ay=ay, radius=R)
        delta = math.radians(res.body["steer_deg"])
        assert delta == pytest.approx(kw["L"] / R + K * ay, rel=2e-3)


def test_invariants_at_every_point():
    car = make_car(**BASE, clA=1.5, front_share=0.4, kch=2e5)
    for ay in (2.0, 8.0, 14.0):
        res = solve(car, ay=ay, speed=40.0)
        b = res.balance
        W = car.weight_N
        tol = 1e-8 * W
        assert b["sum_normal_load_N"] == pytest.approx(b["weight_plus_downforce_N"], abs=tol)
        assert b["sum_lateral_force_N"] == pytest.approx(b["required_lateral_force_N"], abs=tol)
        assert abs(b["sum_yaw_moment_N_m"]) < tol * car.wheelbase_m
        for name in ("front", "rear"):
            lt = res.axles[name]["load_transfer_N"]
            # the parts sum to the total to the solver's wheel-load tolerance
            assert lt["total"] == pytest.approx(lt["geometric"] + lt["elastic"] + lt["unsprung"],
                                                abs=tol)
        for fam, val in res.convergence.residuals.items():
            assert abs(val) < 1e-6 * W * car.wheelbase_m, fam


def test_mirror_right_turn():
    car = make_car(**BASE, camber_gain_f=-0.5, bump_steer_f=0.01)
    left = solve(car, ay=9.0, radius=80.0)
    right = solve(car, ay=-9.0, radius=-80.0)
    pairs = (("FL", "FR"), ("FR", "FL"), ("RL", "RR"), ("RR", "RL"))
    for a, b in pairs:
        ca, cb = left.corners[a], right.corners[b]
        assert ca["normal_load_N"] == pytest.approx(cb["normal_load_N"], rel=1e-9)
        assert ca["lateral_force_N"] == pytest.approx(-cb["lateral_force_N"], rel=1e-9)
        assert ca["slip_angle_deg"] == pytest.approx(-cb["slip_angle_deg"], rel=1e-9)
        assert ca["camber_deg"] == pytest.approx(cb["camber_deg"], rel=1e-9, abs=1e-12)
    assert left.body["roll_front_deg"] == pytest.approx(-right.body["roll_front_deg"], rel=1e-9)
    assert left.body["steer_deg"] == pytest.approx(-right.body["steer_deg"], rel=1e-9)


def test_sign_conventions_left_turn():
    res = solve(make_car(**BASE), ay=8.0, radius=60.0)
    c = res.corners
    assert c["FR"]["normal_load_N"] > c["FL"]["normal_load_N"]  # outside loads up
    assert c["RR"]["normal_load_N"] > c["RL"]["normal_load_N"]
    assert res.body["roll_front_deg"] > 0  # left side rises
    assert c["FL"]["wheel_travel_m"] < 0 < c["FR"]["wheel_travel_m"]  # inside droop, outside bump
    assert res.body["steer_deg"] > 0
    assert all(c[n]["lateral_force_N"] > 0 for n in ("FL", "FR", "RL", "RR"))


def test_tyre_vertical_compliance_in_series_with_the_suspension():
    """Roll centres at ground, rigid chassis, compliant tyres: suspension and tyre roll in series.

    Body roll φ (to the ground); each axle's unsprung mass rolls θ_i on its tyres. The
    suspension carries K_s,i (φ - θ_i); the tyres carry that plus the unsprung moment:
    K_t,i θ_i = K_s,i (φ - θ_i) + m_u,i a h_u,i; the body: Σ K_s,i (φ - θ_i) = m_s a h_s + m_s g h_s φ.
    """
    kw = dict(BASE, rcf=0.0, rcr=0.0)
    kt = 150e3  # N/m per tyre
    car = make_car(**kw, ktyre=kt)
    ay = 6.0
    res = solve(car, ay=ay, radius=300.0)
    ay_v = ay * math.cos(math.radians(res.body["body_slip_deg"]))
    g = 9.80665
    m = kw["mass"]
    muf, mur = kw["muf"], kw["mur"]
    ms = m - muf - mur
    hs = (m * kw["h"] - muf * kw["huf"] - mur * kw["hur"]) / ms
    t = np.array([kw["tf"], kw["tr"]])
    Ks = np.array([kw["kf"] * kw["irf"] ** 2 * t[0] ** 2 / 2 + kw["barf"] * kw["bar_irf"] ** 2 * t[0] ** 2,
                   kw["kr"] * kw["irr"] ** 2 * t[1] ** 2 / 2 + kw["barr"] * kw["bar_irr"] ** 2 * t[1] ** 2])
    Kt = kt * t**2 / 2
    Mu = np.array([muf * kw["huf"], mur * kw["hur"]]) * ay_v
    # θ_i = (K_s,i φ + M_u,i) / (K_t,i + K_s,i); substitute into the body equation (linear in φ)
    a_coef = np.sum(Ks * (1 - Ks / (Kt + Ks)))
    b_coef = np.sum(Ks * Mu / (Kt + Ks))
    phi = (ms * ay_v * hs + b_coef) / (a_coef - ms * g * hs)
    theta = (Ks * phi + Mu) / (Kt + Ks)
    assert math.radians(res.body["roll_front_deg"]) == pytest.approx(phi, rel=2e-3)
    for i, name in enumerate(("front", "rear")):
        lt = res.axles[name]["load_transfer_N"]
        assert lt["elastic"] == pytest.approx(Ks[i] * (phi - theta[i]) / t[i], rel=2e-3)
        assert lt["total"] == pytest.approx(Kt[i] * theta[i] / t[i], rel=2e-3)
    # the compliant car rolls more than the rigid-tyre one
    rigid = solve(make_car(**kw), ay=ay, radius=300.0)
    assert res.body["roll_front_deg"] > rigid.body["roll_front_deg"]


def test_ackermann_mirror_and_inside_wheel_steers_more():
    from dataclasses import replace

    from fourdof.vehicle.model import Steering

    car = replace(make_car(**BASE), steering=Steering(ackermann=0.8))
    left = solve(car, ay=6.0, radius=30.0)
    right = solve(car, ay=-6.0, radius=-30.0)
    assert left.corners["FL"]["steer_deg"] > left.corners["FR"]["steer_deg"]  # inside: FL
    assert abs(right.corners["FR"]["steer_deg"]) > abs(right.corners["FL"]["steer_deg"])
    assert left.corners["FL"]["steer_deg"] == pytest.approx(-right.corners["FR"]["steer_deg"],
                                                            rel=1e-9)
    assert left.corners["FL"]["normal_load_N"] == pytest.approx(
        right.corners["FR"]["normal_load_N"], rel=1e-9)


def test_deakin_delivered_fraction_two_half_body():
    from fourdof.chassis import delivered_fraction

    # Deakin et al. SAE 2000-01-3554 as checked in docs/class_data.md section 5 (50/50 moment split)
    for ratio, want in ((0.5, 0.667), (1, 0.80), (2, 0.889), (3, 0.923), (5, 0.952), (10, 0.976)):
        assert delivered_fraction(1.0, ratio, 0.5) == pytest.approx(want, abs=1e-3)
    assert delivered_fraction(1.0, math.inf, 0.3) == 1.0
