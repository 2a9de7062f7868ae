"""The longitudinal plane (a_x with a_y) against closed forms written here, independently of
the solver: the rigid car's longitudinal load transfer m a_x h / L, the anti-geometry's share
of it, pure braking to μ g with the ideal balance and to the front's lock with a forward
bias, a power-limited car's a_x = P η / (m v) − D / m, the invariants of combined points, and
the combined-slip forces against the tyre model called on its own.

Tolerances: the solver's own (1e-9 of the weight on the scaled residuals) for the invariants
and the load-transfer closed forms (the model keeps the CG heights fixed as the body pitches,
so m a_x h / L is exact in it); 0.5 % either side of a closed-form limit (the slip-ratio
steps flag a wheel whose target is missed by more than 1e-6 of its load).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from carfactory import make_car

import fourdof
from fourdof.analyses.limits import causes_of
from fourdof.brakes import Brakes
from fourdof.conventions import CORNERS, G0
from fourdof.errors import ConvergenceError, InputError
from fourdof.kinematics.base import AntiSpec
from fourdof.powertrain import Powertrain
from fourdof.tire.base import TireModel

REPO = Path(__file__).resolve().parents[2]


class FrictionCircleTire(TireModel):
    """A load-insensitive tyre with combined slip on a friction circle (written for the tests):
    normalised slips ``s_x = c_x κ / μ``, ``s_y = c_y tan α / μ`` (stiffnesses per unit load),
    ``F = μ Fz sin(C atan(s / C))`` along the slip direction, so ``|F| ≤ μ Fz`` exactly and the
    slopes at zero are ``c_x Fz`` and ``c_y Fz``."""

    name = "test-friction-circle"

    def __init__(self, mu=1.3, c_x=30.0, c_y=20.0, shape=1.5):
        self.mu, self.c_x, self.c_y, self.C = mu, c_x, c_y, shape

    def _split(self, slip_angle, normal_load, longitudinal_slip):
        fz = np.maximum(np.asarray(normal_load, float), 0.0)
        sx = self.c_x * np.asarray(longitudinal_slip, float) / self.mu
        sy = self.c_y * np.tan(np.asarray(slip_angle, float)) / self.mu
        s = np.hypot(sx, sy)
        f = self.mu * fz * np.sin(self.C * np.arctan(s / self.C))
        per_s = np.where(s > 1e-12, f / np.where(s > 1e-12, s, 1.0), self.mu * fz)
        return per_s * sx, -per_s * sy

    def lateral_force(self, slip_angle, inclination, normal_load, *, longitudinal_slip=0.0,
                      pressure=None):
        return self._split(slip_angle, normal_load, longitudinal_slip)[1] + 0.0 * np.asarray(
            inclination, float)

    def longitudinal_force(self, slip_angle, inclination, normal_load, *, longitudinal_slip=0.0,
                           pressure=None):
        return self._split(slip_angle, normal_load, longitudinal_slip)[0] + 0.0 * np.asarray(
            inclination, float)

    def cornering_stiffness(self, normal_load, inclination=0.0, *, pressure=None):
        return -self.c_y * np.asarray(normal_load, float) + 0.0 * np.asarray(inclination, float)


MU = 1.3
TYRE = FrictionCircleTire(mu=MU)
M, H, L, FRONT = 600.0, 0.35, 2.5, 0.45  # mass, CG height, wheelbase, front weight share


def car(*, brake_share=0.6, anti=None, power_W=None, eta=1.0, **kw):
    """The test car with friction-circle tyres, brakes and a rear drive."""
    v = make_car(mass=M, h=H, L=L, front_frac=FRONT, tire_f=TYRE, tire_r=TYRE, **kw)
    front, rear = v.front, replace(v.rear, driven=True)
    if anti is not None:  # (front braking %, rear braking %) on the linear corners (as the
        # builders set a file's percentages)
        front.kinematics.anti = AntiSpec(braking_percent=anti[0])
        rear.kinematics.anti = AntiSpec(braking_percent=anti[1])
    pt = Powertrain(driven_axles=("rear",), peak_power_W=power_W if power_W else math.inf,
                    efficiency=eta)
    return replace(v, front=front, rear=rear, brakes=Brakes(front_share=brake_share), drive=pt)


def held(v, ax, ay=0.0, speed=30.0):
    """The result at (ax, ay) [m/s^2], or None where the car cannot hold it."""
    try:
        return fourdof.solve(v, ay=ay, speed=speed, ax=ax)
    except ConvergenceError:
        return None


def front_load_change(res) -> float:
    return sum(res.corners[c]["load_change_N"] for c in ("FL", "FR"))


@pytest.mark.parametrize("kf, kr", [(60e3, 70e3), (20e3, 150e3)])
@pytest.mark.parametrize("ax", [-8.0, -3.0, 2.0])
def test_longitudinal_load_transfer_is_m_ax_h_over_L(kf, kr, ax):
    res = fourdof.solve(car(kf=kf, kr=kr), ay=0.0, speed=30.0, ax=ax)
    want = -M * ax * H / L  # the front gains under braking
    assert front_load_change(res) == pytest.approx(want, rel=1e-9, abs=1e-6)
    lt = res.axles["front"]["longitudinal_load_transfer_N"]
    assert lt["total"] == pytest.approx(want, rel=1e-9, abs=1e-6)
    assert lt["geometric"] == 0.0  # no anti-geometry
    # the unsprung part: (Σ m_u h_u) a_x / L, the rest through the springs
    mu_h = 40.0 * 0.28 + 45.0 * 0.30  # make_car's unsprung masses are per axle
    assert lt["unsprung"] == pytest.approx(-mu_h * ax / L, rel=1e-12)
    assert lt["elastic"] == pytest.approx(want + mu_h * ax / L, rel=1e-9, abs=1e-6)
    # the body pitches nose down under braking (pitch + is nose down)
    assert np.sign(res.body["pitch_deg"]) == -np.sign(ax)


@pytest.mark.parametrize("anti_dive, anti_lift", [(30.0, 0.0), (50.0, 20.0), (-10.0, 40.0)])
def test_anti_percentages_take_their_share_of_the_load_transfer_through_the_links(anti_dive,
                                                                                   anti_lift):
    phi, ax = 0.6, -6.0
    res = fourdof.solve(car(brake_share=phi, anti=(anti_dive, anti_lift)), ay=0.0, speed=30.0,
                        ax=ax)
    total = -M * ax * H / L
    lt_f = res.axles["front"]["longitudinal_load_transfer_N"]
    lt_r = res.axles["rear"]["longitudinal_load_transfer_N"]
    assert lt_f["total"] == pytest.approx(total, rel=1e-9)  # the anti moves no total
    # the front's line: tan = -(p/100) h / (phi L), carrying its brake force less what
    # decelerates its unsprung mass
    tan_f = -(anti_dive / 100.0) * H / (phi * L)
    tan_r = (anti_lift / 100.0) * H / ((1 - phi) * L)
    fx_f, fx_r = phi * M * ax, (1 - phi) * M * ax  # straight, no drag: the demand is m a_x
    assert lt_f["geometric"] == pytest.approx(tan_f * (fx_f - 40.0 * ax), rel=1e-9)
    assert lt_r["geometric"] == pytest.approx(tan_r * (fx_r - 45.0 * ax), rel=1e-9)
    for c in CORNERS:
        assert res.corners[c]["reaction_line_tan"] == pytest.approx(
            tan_f if c in ("FL", "FR") else tan_r, rel=1e-12)
    # 100 % anti-dive would carry the axle's share of m a_x h / L (here p % of it, less the
    # unsprung part's own)
    assert lt_f["geometric"] == pytest.approx((anti_dive / 100.0) * total
                                              * (1 - 40.0 / (phi * M)), rel=1e-9)


def test_pure_braking_with_the_ideal_balance_reaches_mu_g():
    b = FRONT  # CG to rear axle over L: the front's static share
    phi_ideal = b + MU * H / L  # Limpert ch. 7: b/L + D h/L at D = mu
    v = car(brake_share=phi_ideal)
    d = MU * G0
    assert held(v, -0.995 * d) is not None
    res = held(v, -1.005 * d)
    assert res is None
    with pytest.raises(ConvergenceError) as e:
        fourdof.solve(v, ay=0.0, speed=30.0, ax=-1.005 * d)
    kinds = {c.kind for c in causes_of(v, e.value.result)}
    assert kinds & {"front lock", "rear lock"}


@pytest.mark.parametrize("phi", [0.75, 0.85])
def test_a_forward_biased_balance_locks_the_front_first_at_the_closed_form(phi):
    b, a_ = FRONT, 1.0 - FRONT  # CG to the rear and to the front axle, over L
    d_front = MU * b / (phi - MU * H / L)  # [g]: front wheels at mu Fz
    d_rear = MU * a_ / (1 - phi + MU * H / L)
    assert d_front < d_rear
    v = car(brake_share=phi)
    assert held(v, -0.995 * d_front * G0) is not None
    with pytest.raises(ConvergenceError) as e:
        fourdof.solve(v, ay=0.0, speed=30.0, ax=-1.005 * d_front * G0)
    causes = causes_of(v, e.value.result)
    assert [c.kind for c in causes if "lock" in c.kind] == ["front lock"]


@pytest.mark.parametrize("speed", [20.0, 45.0])
def test_a_power_limited_car_accelerates_at_P_over_m_v_less_drag(speed):
    P, eta, cda = 60e3, 0.9, 0.8
    v = car(power_W=P, eta=eta)
    v = replace(v, aero=replace(v.aero, drag_area_m2=cda))
    drag = float(v.aero.drag_N(speed))
    a_max = (P * eta / speed - drag) / M
    assert a_max < MU * G0 * 0.5  # the rear tyres are not the limit here
    assert held(v, 0.995 * a_max, speed=speed) is not None
    with pytest.raises(ConvergenceError) as e:
        fourdof.solve(v, ay=0.0, speed=speed, ax=1.005 * a_max)
    assert "power limit" in {c.kind for c in causes_of(v, e.value.result)}


def _invariants(v, res):
    b = res.balance
    W = v.weight_N
    assert b["sum_normal_load_N"] == pytest.approx(b["weight_plus_downforce_N"], abs=1e-9 * W)
    assert b["sum_lateral_force_N"] == pytest.approx(b["required_lateral_force_N"], abs=1e-8 * W)
    assert abs(b["sum_yaw_moment_N_m"]) < 1e-8 * W * v.wheelbase_m
    assert b["sum_longitudinal_force_N"] == pytest.approx(b["required_longitudinal_force_N"],
                                                          abs=1e-6 * W)
    # the path acceleration in the vehicle frame (beta: the body slip)
    beta = math.radians(res.body["body_slip_deg"])
    a_n = res.operating_point["lateral_acceleration_m_s2"]
    a_t = res.operating_point["longitudinal_acceleration_m_s2"]
    assert b["required_lateral_force_N"] == pytest.approx(
        v.mass.total_kg * (a_n * math.cos(beta) + a_t * math.sin(beta)), rel=1e-12)


@pytest.mark.parametrize("ay, ax", [(8.0, -4.0), (8.0, 2.0), (-6.0, -5.0)])
def test_combined_points_keep_every_invariant_on_the_test_car(ay, ax):
    v = car()
    _invariants(v, fourdof.solve(v, ay=ay, speed=30.0, ax=ax))


@pytest.mark.parametrize("name, ay, ax", [("formula_ford_a", 9.0, -3.0), ("cart_indy", 20.0, -10.0),
                                          ("imsa_gts", 10.0, 2.0)])
def test_combined_forces_are_the_tyre_models_own_at_the_reported_slips(name, ay, ax):
    v = fourdof.load_vehicle(REPO / "examples" / name / "vehicle.toml")
    res = fourdof.solve(v, ay=ay, speed=40.0, ax=ax)
    _invariants(v, res)
    for i, c in enumerate(CORNERS):
        cr = res.corners[c]
        tire = v.axles[i // 2].tires[i % 2]  # the mounted tyre (mirrored on the right)
        args = (math.radians(cr["slip_angle_deg"]), math.radians(cr["inclination_deg"]),
                cr["normal_load_N"])
        kw = dict(longitudinal_slip=cr["longitudinal_slip"], pressure=cr["pressure_Pa"])
        assert cr["longitudinal_force_N"] == pytest.approx(
            float(tire.longitudinal_force(*args, **kw)) if cr["longitudinal_slip"] else 0.0,
            rel=1e-9, abs=1e-6)
        assert cr["lateral_force_N"] == pytest.approx(float(tire.lateral_force(*args, **kw)),
                                                      rel=1e-9, abs=1e-6)


def test_ax_zero_is_the_lateral_plane_bit_for_bit():
    v = fourdof.load_vehicle(REPO / "examples" / "formula_ford_a" / "vehicle.toml")
    a = fourdof.solve(v, ay=9.0, radius=60.0)
    b = fourdof.solve(v, ay=9.0, radius=60.0, ax=0.0)
    assert np.array_equal(a.state, b.state)
    assert a.convergence.iterations == b.convergence.iterations
    assert b.balance["longitudinal_force_demand_N"] is None


def test_a_car_without_brakes_is_refused_a_braking_point_in_one_sentence():
    v = replace(car(), brakes=None)
    with pytest.raises(InputError) as e:
        fourdof.solve(v, ay=0.0, speed=30.0, ax=-3.0)
    assert "[brakes]" in str(e.value) and "\n" not in str(e.value)


def test_the_cli_solves_a_braking_point_and_refuses_a_bad_ax(capsys):
    from fourdof.cli import main

    car_file = str(REPO / "examples" / "formula_ford_a" / "vehicle.toml")
    assert main(["solve", car_file, "--ay", "0", "--speed", "30", "--ax", "-0.8"]) == 0
    out = capsys.readouterr().out
    assert "a_x -0.800 g" in out and "longitudinal force [N]" in out and "on a straight" in out
    assert main(["solve", car_file, "--ay", "1", "--speed", "30", "--ax", "nan"]) == 2
    assert "--ax" in capsys.readouterr().err


def test_the_aero_map_feeds_the_solved_ride_heights_back_into_the_loads():
    v = fourdof.load_vehicle(REPO / "examples" / "cart_indy" / "vehicle.toml")
    const = fourdof.solve(v, ay=12.0, speed=30.0, ax=-5.0)
    res = fourdof.solve(v, ay=12.0, speed=30.0, ax=-5.0, aero="map")
    _invariants(v, res)
    # the downforce is the map's own at static ride height + the solved heave
    rh = [0.5 * sum(a.ride_height_m) for a in v.axles]
    hf, hr = res.body["heave_front_m"], res.body["heave_rear_m"]
    f = v.aero_map.forces_N(30.0, rh[0] + hf, rh[1] + hr)
    assert not np.any(f.clamped)  # inside the map at this speed
    assert res.axles["front"]["downforce_N"] == pytest.approx(float(f.front_N), rel=1e-12)
    assert res.axles["rear"]["downforce_N"] == pytest.approx(float(f.rear_N), rel=1e-12)
    assert res.balance["drag_N"] == pytest.approx(float(f.drag_N), rel=1e-12)
    # the car sits lower than static, where this map gives more front downforce than the
    # constant coefficients (which are the map's at static ride height)
    static = v.aero_map.forces_N(30.0, rh[0], rh[1])
    assert float(static.front_N) == pytest.approx(float(v.aero.downforce_N(30.0)[0]), rel=1e-9)
    assert hf < 0
    assert res.axles["front"]["downforce_N"] > const.axles["front"]["downforce_N"]
    assert res.options["aero"] == "map"


def test_the_aero_map_option_needs_a_map_in_one_sentence():
    v = fourdof.load_vehicle(REPO / "examples" / "formula_ford_a" / "vehicle.toml")
    with pytest.raises(InputError) as e:
        fourdof.solve(v, ay=9.0, speed=30.0, aero="map")
    assert "[aero.map]" in str(e.value) and "\n" not in str(e.value)


def test_the_held_batch_solves_combined_points_as_the_single_solves_do():
    from fourdof.analyses.held_batch import solve_held_batch
    from fourdof.analyses.limits import search_options

    v = fourdof.load_vehicle(REPO / "examples" / "formula_ford_a" / "vehicle.toml")
    o = search_options(None)
    ays, axs = [9.0, 6.0, 0.0, 3.0, 0.0], [-3.0, -6.0, -9.0, 2.0, 1.5]
    out = solve_held_batch(v, ays, options=o, speed_m_s=30.0, axs=axs)
    for ay, ax, r in zip(ays, axs, out, strict=True):
        one = fourdof.solve(v, ay=ay, speed=30.0, ax=ax, options=o)
        assert r is not None and r.converged
        # the same Newton on a stack of one: the same answer to well inside the tolerance
        assert np.max(np.abs(r.state - one.state) / np.maximum(np.abs(one.state), 1.0)) < 1e-9
        assert r.operating_point["longitudinal_acceleration_m_s2"] == ax
    # a point past the front's lock is not held by the batch either
    past = solve_held_batch(v, [0.0], options=o, speed_m_s=30.0, axs=[-30.0])
    assert past == [None]


def test_an_ax_solve_leaves_later_steady_cornering_solves_of_the_same_car_untouched():
    v = fourdof.load_vehicle(REPO / "examples" / "formula_ford_a" / "vehicle.toml")
    a = fourdof.solve(v, ay=9.0, radius=60.0)
    fourdof.solve(v, ay=9.0, speed=30.0, ax=-3.0)  # builds the longitudinal plane's constants
    b = fourdof.solve(v, ay=9.0, radius=60.0)
    assert np.array_equal(a.state, b.state)
    assert b.corners["RL"]["longitudinal_force_N"] == 0.0


def test_an_ax_zero_point_in_a_batch_with_braking_points_rolls_free_as_alone():
    from fourdof.analyses.held_batch import solve_held_batch
    from fourdof.analyses.limits import search_options

    v = fourdof.load_vehicle(REPO / "examples" / "formula_ford_a" / "vehicle.toml")
    o = search_options(None)
    out = solve_held_batch(v, [9.0, 9.0], options=o, speed_m_s=30.0, axs=[0.0, -3.0])
    alone = fourdof.solve(v, ay=9.0, speed=30.0, options=o)
    assert out[0].corners["RL"]["longitudinal_force_N"] == 0.0
    assert np.max(np.abs(out[0].state - alone.state)
                  / np.maximum(np.abs(alone.state), 1.0)) < 1e-9
