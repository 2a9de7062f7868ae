"""Golden headline numbers, the two methods agreeing, and bounded solves past the limit."""

import json
from pathlib import Path

import numpy as np
import pytest

import fourdof
from fourdof.analyses.sweep import sweep
from fourdof.errors import InputError
from fourdof.solver import OperatingPoint, SolveOptions

REPO = Path(__file__).resolve().parents[2]
GOLDEN = json.loads((REPO / "tests/data/golden_headline.json").read_text(encoding="utf-8"))
G = 9.80665


@pytest.mark.parametrize("car", sorted(GOLDEN["cars"]))
def test_headline_table_is_unchanged(car):
    _check_headline(fourdof.load_vehicle(REPO / "examples" / car / "vehicle.toml"),
                    GOLDEN["cars"][car])


@pytest.mark.parametrize("car", sorted(GOLDEN["cars_parametric_steer"]))
def test_parametric_steer_gives_the_headline_from_before_the_rack(car):
    """With the parametric Ackermann form the figures are those every car had before the
    front wheels steered through the linkage (stored beside the new ones, not moved)."""
    v = fourdof.load_vehicle(REPO / "examples" / car / "vehicle.toml",
                             overrides={"front.kinematics.steer": "parametric"})
    _check_headline(v, GOLDEN["cars_parametric_steer"][car])


def _check_headline(v, want):
    tol = GOLDEN["tolerance"]
    sw = sweep(v, radius_m=50.0)
    assert sw.limit["lateral_acceleration_g"] == pytest.approx(want["limit_g"], abs=tol["limit_g"])
    assert sw.limit["cause"] == want["limit_cause"]
    g = sw.gradients
    for key, got in (("understeer_deg_per_g", g["understeer_deg_per_g"]),
                     ("roll_front_deg_per_g", g["roll_front_deg_per_g"]),
                     ("roll_rear_deg_per_g", g["roll_rear_deg_per_g"]),
                     ("front_lt_share", g["lateral_load_transfer_front_share"])):
        assert got == pytest.approx(want[key], abs=tol[key]), key
    for frozen, key in ((True, "fixed_point_iterations_frozen"),
                        (False, "fixed_point_iterations_active")):
        r = fourdof.solve(v, ay=0.8 * G, radius=50.0, method="fixed-point",
                          freeze_motion_ratio=frozen)
        assert r.convergence.iterations == want[key], key
    assert fourdof.solve(v, ay=0.8 * G, radius=50.0).convergence.iterations == \
        want["newton_iterations"]


@pytest.mark.parametrize("car", sorted(GOLDEN["cars"]))
def test_newton_and_fixed_point_agree_to_their_tolerance(car):
    v = fourdof.load_vehicle(REPO / "examples" / car / "vehicle.toml")
    a = fourdof.solve(v, ay=0.8 * G, radius=50.0)
    b = fourdof.solve(v, ay=0.8 * G, radius=50.0, method="fixed-point")
    # both are below 1e-9 on the scaled residuals; the states then agree to that order
    # (loads scale with W/4, angles with 1 rad)
    w4 = v.weight_N / 4
    for x, y, s in zip(a.state, b.state, [1, 1, 1, 1, 1, 1, w4, w4, w4, w4], strict=True):
        assert abs(x - y) <= 1e-6 * s


@pytest.mark.parametrize("car, ay, radius", [
    ("tests/data/fixed_point_slow_car.toml", 2.7214 * G, 117.59),  # the reproducer
    ("tests/fuzz/repro/fixed_point_slow_lift.toml", -2.8004 * G, -41.275),  # the fuzz suite's
])
def test_fixed_point_past_the_limit_stops_flagged_and_bounded(car, ay, radius):
    v = fourdof.load_vehicle(REPO / car)
    r = fourdof.solve(v, ay=ay, radius=radius, method="fixed-point", raise_on_failure=False)
    assert not r.converged
    assert "fixed-point stalled" in r.convergence.message
    assert r.convergence.iterations < 2000  # stopped by the stall rule, not the iteration cap
    assert r.limit_causes  # the cause is named (a lifted wheel here)


@pytest.mark.parametrize("kw, words", [
    ({"max_iterations": 0}, "max_iterations"),
    ({"max_iterations": 2.5}, "max_iterations"),
    ({"tolerance": 1e10}, "tolerance"),
    ({"tolerance": 0.0}, "tolerance"),
    ({"tolerance": float("nan")}, "tolerance"),
    ({"kinematics": "static"}, "found kinematics 'static' with loads 'full', expected loads"),
])
def test_degenerate_solve_options_are_refused(kw, words):
    with pytest.raises(InputError, match=words):
        SolveOptions(**kw)


@pytest.mark.parametrize("kw, words", [
    ({"ay": 5.0, "speed": 1e300}, "speed"),
    ({"ay": 5.0, "speed": float("inf")}, "speed"),
    ({"ay": float("nan"), "radius": 50.0}, "ay"),
    ({"speed": 20.0, "radius": 1e-6}, "radius"),
    ({"ay": 1e6, "radius": 50.0}, "lateral acceleration"),
    ({"ay": "fast", "radius": 50.0}, "expected a number"),
])
def test_absurd_operating_points_are_refused(kw, words):
    with pytest.raises(InputError, match=words):
        OperatingPoint.from_any(**kw)


def test_corners_state_the_pressure_their_tyre_saw():
    wc = fourdof.load_vehicle(REPO / "examples/winston_cup/vehicle.toml")
    r = fourdof.solve(wc, ay=0.8 * G, radius=50.0)
    p = [r.corners[c]["pressure_Pa"] for c in ("FL", "FR", "RL", "RR")]
    assert p == pytest.approx([30 * 6894.757, 55 * 6894.757, 30 * 6894.757, 50 * 6894.757],
                              rel=1e-6)
    lin = fourdof.load_vehicle(REPO / "examples/minimal/vehicle.toml")
    r = fourdof.solve(lin, ay=5.0, radius=40.0)
    assert all(r.corners[c]["pressure_Pa"] is None for c in r.corners)
    assert np.isfinite(r.body["steer_deg"])


def test_methods_agree_on_random_plausible_linear_cars():
    """Newton and fixed point both converge or both fail, and agree when they converge."""
    from fourdof.vehicle.loader import with_overrides

    base = fourdof.load_vehicle(REPO / "tests/data/fixed_point_slow_car.toml")
    rng = np.random.default_rng(11)
    both = 0
    for _ in range(40):
        ov = {"mass.total_kg": rng.uniform(400, 1800),
              "mass.front_weight_fraction": rng.uniform(0.35, 0.6),
              "mass.cg_height_m": rng.uniform(0.2, 0.5),
              "front.spring.rate_N_per_m": 10 ** rng.uniform(4, 6),
              "rear.spring.rate_N_per_m": 10 ** rng.uniform(4, 6),
              "front.bar.bench_rate_N_per_m": 10 ** rng.uniform(3, 5.5),
              "rear.bar.bench_rate_N_per_m": 10 ** rng.uniform(3, 5.5),
              "front.kinematics.roll_centre_height_m": rng.uniform(-0.02, 0.15),
              "rear.kinematics.roll_centre_height_m": rng.uniform(-0.02, 0.15),
              "chassis.torsional_stiffness_N_m_per_deg": 10 ** rng.uniform(3, 6)}
        v = with_overrides(base, ov)
        radius = rng.uniform(30, 300) * rng.choice([-1.0, 1.0])
        ay = rng.uniform(0.1, 3.0) * G * np.sign(radius)
        a = fourdof.solve(v, ay=ay, radius=radius, raise_on_failure=False)
        b = fourdof.solve(v, ay=ay, radius=radius, method="fixed-point", raise_on_failure=False)
        assert a.converged == b.converged, (ov, ay, radius, a.convergence.message,
                                            b.convergence.message)
        if a.converged:
            both += 1
            s = np.r_[np.ones(6), np.full(4, v.weight_N / 4)]
            assert np.max(np.abs(a.state - b.state) / s) < 1e-6
        else:
            assert a.limit_causes or a.convergence.message
            assert b.limit_causes or b.convergence.message
    assert both >= 10  # the sample reaches both sides of the limit
