"""Both solver methods, convergence evidence, and the iteration behaviour of a rising-rate linkage."""

import math

import numpy as np
import pytest
from carfactory import SensitiveFixtureTire, make_car, with_rising_rate

from fourdof.errors import ConvergenceError, LimitExceededError
from fourdof.solver import solve, solve_batch

BASE = dict(barf=25e3, barr=5e3, bar_irf=0.6, bar_irr=0.5, tire_f=SensitiveFixtureTire(),
            tire_r=SensitiveFixtureTire(mu0=1.7), camber_gain_f=-0.6, camber_gain_r=-0.4,
            ktyre=250e3, kch=1.5e5)


def test_newton_and_fixed_point_agree():
    car = make_car(**BASE)
    a = solve(car, ay=11.0, radius=70.0)
    b = solve(car, ay=11.0, radius=70.0, method="fixed-point", relaxation=0.9)
    assert a.converged and b.converged
    np.testing.assert_allclose(a.state, b.state, rtol=1e-6, atol=1e-7)
    assert b.convergence.method == "fixed-point"
    assert b.convergence.iterations > a.convergence.iterations


def test_rising_rate_needs_more_fixed_point_iterations_than_frozen():
    car = with_rising_rate(make_car(**BASE), rise_per_m=6.0)  # +24 % IR at 40 mm bump
    active = solve(car, ay=12.0, radius=70.0, method="fixed-point")
    frozen = solve(car, ay=12.0, radius=70.0, method="fixed-point", freeze_motion_ratio=True)
    assert active.converged and frozen.converged
    assert active.convergence.iterations > frozen.convergence.iterations
    # the linkage is live: the outside installation ratio differs from the inside one
    assert active.corners["FR"]["installation_ratio"] > active.corners["FL"]["installation_ratio"]
    assert frozen.corners["FR"]["installation_ratio"] == pytest.approx(
        frozen.corners["FL"]["installation_ratio"])


def test_convergence_record_is_complete():
    res = solve(make_car(**BASE), ay=9.0, speed=30.0)
    rec = res.to_dict()["convergence"]
    for key in ("method", "iterations", "tolerance", "residuals", "history"):
        assert key in rec
    for fam in ("lateral_force_N", "yaw_moment_N_m", "vertical_force_N",
                "roll_moment_front_N_m", "roll_moment_rear_N_m", "wheel_load_FL_N"):
        assert fam in rec["residuals"]
    assert rec["history"][-1]["max_scaled_residual"] < rec["tolerance"]
    assert len(rec["history"]) == rec["iterations"] + 1


def test_beyond_the_limit_says_which_axle():
    car = make_car(**BASE)
    with pytest.raises(LimitExceededError) as exc:
        solve(car, ay=25.0, radius=70.0)
    res = exc.value.result
    assert res is not None and not res.converged
    assert any("axle saturated" in c or "lift" in c for c in res.limit_causes)
    flagged = solve(car, ay=25.0, radius=70.0, raise_on_failure=False)
    assert not flagged.converged and flagged.limit_causes


def test_iteration_cap_is_an_error_not_a_number():
    car = with_rising_rate(make_car(**BASE), rise_per_m=6.0)
    with pytest.raises(ConvergenceError):
        solve(car, ay=12.0, radius=70.0, method="fixed-point", max_iterations=2)


def test_batch_matches_single_solves():
    car = make_car(**BASE)
    pts = [solve(car, ay=ay, speed=30.0) for ay in (3.0, 8.0, 12.0)]
    steer = np.array([math.radians(p.body["steer_deg"]) for p in pts])
    slip = np.array([math.radians(p.body["body_slip_deg"]) for p in pts])
    ymd = solve_batch(car, 30.0, steer, slip)
    assert ymd.converged.all()
    np.testing.assert_allclose(ymd.lateral_acceleration_m_s2, [3.0, 8.0, 12.0], rtol=1e-6)
    np.testing.assert_allclose(ymd.yaw_moment_N_m, 0.0, atol=1e-3)
    cs = solve_batch(car, 30.0, steer)
    np.testing.assert_allclose(cs.lateral_acceleration_m_s2, [3.0, 8.0, 12.0], rtol=1e-6)
    np.testing.assert_allclose(cs.body_slip_rad, slip, atol=1e-8)


def test_stiffer_front_bar_more_front_elastic_transfer_and_understeer():
    soft = make_car(**{**BASE, "barf": 5e3})
    stiff = make_car(**{**BASE, "barf": 60e3})
    a = solve(soft, ay=12.0, radius=70.0)
    b = solve(stiff, ay=12.0, radius=70.0)
    assert (b.axles["front"]["load_transfer_N"]["elastic"]
            > a.axles["front"]["load_transfer_N"]["elastic"])
    assert b.body["steer_deg"] > a.body["steer_deg"]  # more steer on the same radius


def test_flexible_chassis_mutes_bar_change():
    def share(kch, barf):
        car = make_car(**{**BASE, "barf": barf, "kch": kch})
        return solve(car, ay=10.0, radius=70.0).balance["lateral_load_transfer_front_share"]

    stiff = share(math.inf, 60e3) - share(math.inf, 5e3)
    flex = share(300.0 * 180 / math.pi, 60e3) - share(300.0 * 180 / math.pi, 5e3)
    assert stiff > 0 and 0 < flex < 0.8 * stiff


def test_raising_front_roll_centre_moves_geometric_transfer():
    lo = solve(make_car(**{**BASE}, rcf=0.02), ay=10.0, radius=70.0)
    hi = solve(make_car(**{**BASE}, rcf=0.08), ay=10.0, radius=70.0)
    g_lo = lo.axles["front"]["load_transfer_N"]["geometric"]
    g_hi = hi.axles["front"]["load_transfer_N"]["geometric"]
    assert g_hi > g_lo
    assert hi.body["roll_front_deg"] < lo.body["roll_front_deg"]


def test_lateral_roll_centre_offset_gives_net_jacking():
    centred = solve(make_car(**BASE), ay=10.0, radius=70.0)
    shifted = solve(make_car(**BASE, rcf_lat=0.05), ay=10.0, radius=70.0)
    jack = lambda r: r.corners["FL"]["jacking_force_N"] + r.corners["FR"]["jacking_force_N"]  # noqa: E731
    assert abs(jack(shifted) - jack(centred)) > 1.0
    assert shifted.body["heave_front_m"] != pytest.approx(centred.body["heave_front_m"], abs=1e-7)


def test_fixed_point_with_large_downforce_stays_on_the_holdable_branch():
    # downforce several times the weight's share: the loop must let the body heave before
    # the loads follow, or the tyres see unloaded corners and the steer runs away
    car = make_car(**{**BASE, "clA": 4.0, "front_share": 0.42})
    a = solve(car, ay=20.0, speed=60.0)
    b = solve(car, ay=20.0, speed=60.0, method="fixed-point")
    np.testing.assert_allclose(a.state, b.state, rtol=1e-6, atol=1e-7)
    assert a.balance["sum_normal_load_N"] > 2.0 * car.weight_N


def test_each_corner_sees_its_own_tyre_pressure():
    from dataclasses import replace

    class PressureTire(SensitiveFixtureTire):
        fast_scalar = True

        def lateral_force(self, slip_angle, inclination, normal_load, *, longitudinal_slip=0.0,
                          pressure=None):
            f = super().lateral_force(slip_angle, inclination, normal_load)
            return f * (1.0 if pressure is None else np.asarray(pressure, float) / 2e5)

    t = PressureTire()
    car = make_car(**{**BASE, "tire_f": t})
    front = replace(car.front, pressure_Pa=(2e5, 3e5))
    res = solve(replace(car, front=front), ay=8.0, radius=70.0)
    for c, p in (("FL", 2e5), ("FR", 3e5)):
        cc = res.corners[c]
        a, g = math.radians(cc["slip_angle_deg"]), math.radians(cc["inclination_deg"])
        own = t.lateral_force(a, g, cc["normal_load_N"], pressure=p)
        if c == "FR":  # mirrored on the right
            own = -t.lateral_force(-a, -g, cc["normal_load_N"], pressure=p)
        assert cc["lateral_force_N"] == pytest.approx(float(own), rel=1e-9)


def test_combined_slip_drive_at_the_driven_axle():
    from pathlib import Path

    from fourdof.vehicle.loader import load_vehicle

    car = Path(__file__).resolve().parents[2] / "examples" / "formula_ford_a" / "vehicle.toml"
    v = load_vehicle(car)
    free = solve(v, ay=11.0, radius=60.0)
    comb = solve(v, ay=11.0, radius=60.0, drive="combined")
    assert comb.converged
    drive = comb.balance["drive_force_N"]
    assert drive > 0
    # the driven (rear) wheels carry the drive force, split equally; the front rolls free
    assert comb.corners["RL"]["longitudinal_force_N"] == pytest.approx(drive / 2, rel=0.02)
    assert comb.corners["RR"]["longitudinal_force_N"] == pytest.approx(drive / 2, rel=0.02)
    assert comb.corners["FL"]["longitudinal_force_N"] == 0.0
    assert comb.corners["RL"]["longitudinal_slip"] > 0 and comb.corners["RR"]["longitudinal_slip"] > 0
    # the x balance holds to a small fraction of the drive force
    assert abs(comb.balance["longitudinal_force_residual_N"]) < 0.01 * drive
    # drive uses some of the rear tyres' grip: less steer on the same radius (toward oversteer)
    assert comb.body["steer_deg"] < free.body["steer_deg"]
    # the invariants still hold
    b = comb.balance
    assert b["sum_lateral_force_N"] == pytest.approx(b["required_lateral_force_N"], abs=1e-6 * v.weight_N)
    assert abs(b["sum_yaw_moment_N_m"]) < 1e-6 * v.weight_N
    # a car whose driven tyres have no longitudinal force cannot take the option
    from fourdof.errors import InputError

    with pytest.raises(InputError):
        solve(make_car(**BASE), ay=5.0, radius=60.0, drive="combined")
