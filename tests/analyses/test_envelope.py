"""The g-g envelope (``fourdof.analyses.envelope``): the issue's consistency checks.

* the direction θ = 0 (a_x = 0) is the lateral limit search's limit (``find_limit``), to that
  search's tolerance, in a left and a right turn;
* a left/right symmetric car's envelope is symmetric in a_y;
* the envelope's points lie on the boundary: 1 % inside holds, 1 % outside does not;
* every point has a cause of a known kind, pure braking's is a lock (front or rear).

One car (Formula Ford A, Magic Formula tyres with Fx, brakes and drive) at 30 m/s. Its brake
torque limits are raised (``STRONG_BRAKES``) so that pure braking ends in a wheel lock rather
than at the torque limit. The four axis directions and the two drive diagonals (45, 135 deg)
are searched to ``TOL_G`` (coarser than the lateral search's 2.5e-4 g, for the runtime; the
boundary checks at 1 % are wider than it); the braking diagonals are left out, for the
runtime too: a combined braking point past the limit costs tens of seconds today.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

import fourdof
from fourdof.analyses import envelope as env_mod
from fourdof.analyses.audit_chassis import asymmetries
from fourdof.analyses.limits import PointFailedError, find_limit, solve_held
from fourdof.conventions import G0
from fourdof.errors import InputError
from fourdof.solver.diagnosis import (
    CAP,
    FRONT_LOCK,
    KINDS,
    NO_STEADY_STATE,
    POWER_LIMIT,
    REAR_LOCK,
    SPEED_CAP,
    WHEEL_SPIN,
    LimitCause,
)
from fourdof.sweep_ranges import TOLERANCE_G

REPO = Path(__file__).resolve().parents[2]
CAR = REPO / "examples" / "formula_ford_a" / "vehicle.toml"
STRONG_BRAKES = {"brakes.front_torque_limit_N_m": 4000, "brakes.rear_torque_limit_N_m": 3000}
V = 30.0
TOL_G = 0.002


def _car():
    return fourdof.load_vehicle(CAR, overrides=STRONG_BRAKES)


@pytest.fixture(scope="module")
def car():
    return _car()


@pytest.fixture(scope="module")
def env4(car):
    """The four axis directions: 0 (left turn), 90 (drive), 180 (right turn), -90 (braking)."""
    return env_mod.gg_envelope(car, V, 4, tolerance_g=TOL_G)


@pytest.fixture(scope="module")
def diagonals(car, env4):
    """The directions 45 and 135 (drive while cornering left and right), each searched from
    0.1 m/s^2 with the envelope's first point as the cause's reference."""
    _, reference = env_mod.direction_limit(car, V, 0.0, tolerance_g=TOL_G)
    return {t: env_mod.direction_limit(car, V, t, tolerance_g=TOL_G, reference=reference)[0]
            for t in (45.0, 135.0)}


# -- the directions (no solve) -----------------------------------------------------------------
def test_the_directions_and_their_components_are_exact_on_the_axes():
    assert env_mod.directions_deg(8) == [-135.0, -90.0, -45.0, 0.0, 45.0, 90.0, 135.0, 180.0]
    assert env_mod.unit_direction(0.0) == (1.0, 0.0)
    assert env_mod.unit_direction(90.0) == (0.0, 1.0)
    assert env_mod.unit_direction(-90.0) == (0.0, -1.0)
    assert env_mod.unit_direction(180.0) == (-1.0, 0.0)
    assert env_mod.components(10.0, 0.0, V) == (10.0, 0.0)
    assert env_mod.components(10.0, -90.0, V) == (0.0, -10.0)
    ay, ax = env_mod.components(10.0, 30.0, V)
    assert ay == pytest.approx(10.0 * math.sqrt(3) / 2) and ax == pytest.approx(5.0)
    # an a_y whose radius V^2/a_y is beyond the solver's range is the straight
    ay, ax = env_mod.components(0.1, 89.999, 100.0)
    assert ay == 0.0 and ax == pytest.approx(0.1)


def test_bad_arguments_are_refused_in_one_sentence(car):
    with pytest.raises(InputError, match="directions"):
        env_mod.gg_envelope(car, V, 3)
    with pytest.raises(InputError, match="even"):
        env_mod.gg_envelope(car, V, 9, mirror=True)
    with pytest.raises(InputError, match="speed"):
        env_mod.gg_envelope(car, 0.5, 8)
    with pytest.raises(InputError, match="multiple of 4"):
        env_mod.ggv_envelope(car, [20.0, 30.0], 10)
    # mirroring needs a symmetric car: more load on the left wheels
    lopsided = fourdof.load_vehicle(CAR, overrides={"mass.driver.y_m": 0.2})
    assert asymmetries(lopsided)
    with pytest.raises(InputError, match="not left/right symmetric"):
        env_mod.gg_envelope(lopsided, V, 8, mirror=True)


def test_a_mirrored_limit_swaps_the_sides():
    c = LimitCause(FRONT_LOCK, "front lock: FL and FR cannot give ...", corner="FL", axle="front")
    d = env_mod.DirectionLimit(theta_deg=30.0, rho_m_s2=10.0, ay_m_s2=8.66, ax_m_s2=5.0, cause=c,
                         failing_point_causes=[c], bracket_m_s2=(10.0, 10.01), iterations=3,
                         max_scaled_residual=1e-12, solves=9)
    m = d.mirrored()
    assert (m.theta_deg, m.ay_m_s2, m.ax_m_s2, m.rho_m_s2) == (150.0, -8.66, 5.0, 10.0)
    assert m.cause.corner == "FR" and m.cause.axle == "front"
    assert m.cause.text == "front lock: FR and FL cannot give ..."
    assert m.mirrored_from_deg == 30.0 and m.solves == 0
    assert d.mirrored().mirrored().cause == c


# -- the consistency checks of the issue ---------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["left", "right"])
def test_the_lateral_direction_is_the_lateral_limit(car, sign):
    theta = 0.0 if sign > 0 else 180.0
    d, _ = env_mod.direction_limit(car, V, theta)  # the lateral search's tolerance
    lim = find_limit(car, speed_m_s=sign * V)
    assert d.ax_m_s2 == 0.0
    assert d.ay_m_s2 == pytest.approx(lim.limit["lateral_acceleration_m_s2"],
                                      abs=TOLERANCE_G * G0)
    assert d.cause.kind == lim.cause.kind


@pytest.mark.slow
def test_the_envelope_at_ax_0_is_the_lateral_limit(car, env4):
    for theta, sign in ((0.0, 1.0), (180.0, -1.0)):
        lim = find_limit(car, speed_m_s=sign * V)
        d = env4.at(theta)
        assert d.ax_m_s2 == 0.0
        assert d.ay_m_s2 == pytest.approx(lim.limit["lateral_acceleration_m_s2"],
                                          abs=TOL_G * G0)


@pytest.mark.slow
def test_a_symmetric_cars_envelope_is_symmetric_in_ay(car, env4, diagonals):
    assert not asymmetries(car)
    pairs = [(env4.at(0.0), env4.at(180.0)), (diagonals[45.0], diagonals[135.0])]
    for d, m in pairs:
        assert m.ay_m_s2 == pytest.approx(-d.ay_m_s2, abs=TOL_G * G0)
        assert m.ax_m_s2 == pytest.approx(d.ax_m_s2, abs=TOL_G * G0)
        assert m.cause.kind == d.cause.kind
    assert diagonals[45.0].ax_m_s2 > 0 and diagonals[45.0].ay_m_s2 > 0


@pytest.mark.slow
@pytest.mark.parametrize("theta", [-90.0, 45.0, 90.0])
def test_the_envelope_points_lie_on_the_boundary(car, env4, diagonals, theta):
    d = diagonals[theta] if theta in diagonals else env4.at(theta)
    assert 0.01 * d.rho_m_s2 > TOL_G * G0  # the 1 % is outside the search's own tolerance
    ay, ax = env_mod.components(0.99 * d.rho_m_s2, theta, V)
    inside = solve_held(car, ay, d.point, speed_m_s=V, ax_m_s2=ax)
    assert inside.converged
    ay, ax = env_mod.components(1.01 * d.rho_m_s2, theta, V)
    with pytest.raises(PointFailedError):
        solve_held(car, ay, d.point, speed_m_s=V, ax_m_s2=ax)


@pytest.mark.slow
def test_every_point_has_a_known_cause_and_braking_locks(env4, diagonals):
    for d in [*env4.limits, *diagonals.values()]:
        assert d.cause.kind in KINDS
        assert d.cause.kind not in (CAP, NO_STEADY_STATE, SPEED_CAP)  # a limit was found
        assert d.failing_point_causes  # the failing neighbour's own diagnosis
        lo, hi = d.bracket_m_s2
        assert lo == d.rho_m_s2 and 0 < hi - lo <= TOL_G * G0
        assert d.iterations >= 1 and d.point.converged
    brake = env4.at(-90.0)
    assert brake.ay_m_s2 == 0.0 and brake.ax_m_s2 < 0
    assert brake.cause.kind in (FRONT_LOCK, REAR_LOCK)
    assert env4.at(90.0).cause.kind in (POWER_LIMIT, WHEEL_SPIN)
    # braking harder than the drive: a Formula Ford brakes at over 1 g, drives at under 0.6 g
    assert -brake.ax_g > 1.0 > 0.6 > env4.at(90.0).ax_g > 0


@pytest.mark.slow
def test_the_envelope_outputs(env4):
    out = json.loads(json.dumps(env4.to_dict()))
    assert [d["theta_deg"] for d in out["directions"]] == [-90.0, 0.0, 90.0, 180.0]
    assert out["directions"][0]["cause"] == env4.at(-90.0).cause.to_dict()
    df = env4.to_pandas()
    assert list(df["theta_deg"]) == env_mod.directions_deg(4)
    assert (df["rho_mps2"] ** 2).tolist() == pytest.approx(
        (df["ax_mps2"] ** 2 + df["ay_mps2"] ** 2).tolist())
    text = env4.table()
    assert "θ [deg]" in text and env4.at(-90.0).cause.kind in text
    import matplotlib.pyplot as plt

    fig = env4.plot()
    try:
        line = fig.axes[0].lines[0]
        assert len(line.get_xdata()) == 5  # the closed polygon
    finally:
        plt.close(fig)


@pytest.mark.slow
def test_mirror_solves_the_left_half_and_mirrors_the_right(car, env4):
    m = env_mod.gg_envelope(car, V, 4, tolerance_g=TOL_G, mirror=True)
    right = m.at(180.0)
    assert right.mirrored_from_deg == 0.0 and right.solves == 0 and right.point is None
    assert right.ay_m_s2 == -m.at(0.0).ay_m_s2 and right.ax_m_s2 == 0.0
    assert right.ay_m_s2 == pytest.approx(env4.at(180.0).ay_m_s2, abs=TOL_G * G0)
    for theta in (0.0, 90.0, -90.0):  # solved as without --mirror
        assert m.at(theta).rho_m_s2 == env4.at(theta).rho_m_s2
    assert m.solves < env4.solves


@pytest.mark.slow
def test_above_the_top_speed_drive_is_flagged_and_braking_starts_past_the_drag():
    # Formula Ford A's engine is at its rev limit at 60 m/s (top gear 7000 rpm at about 55
    # m/s): its drive gives nothing, so no a_x > 0 is held, and braking gently (less than the
    # drag decelerates) would need drive too
    car = fourdof.load_vehicle(CAR)
    ggv = env_mod.ggv_envelope(car, [60.0], 4, tolerance_g=0.02)
    env = ggv.envelopes[0]
    up, down = env.at(90.0), env.at(-90.0)
    assert not up.held and up.cause.kind == POWER_LIMIT and up.point is None
    assert math.isnan(up.rho_m_s2) and math.isnan(up.ax_m_s2)
    with pytest.raises(PointFailedError) as exc:
        solve_held(car, 0.0, None, speed_m_s=60.0, ax_m_s2=-0.1)
    assert exc.value.cause.kind == POWER_LIMIT
    assert down.held and down.ax_m_s2 < -1.0 * G0 and down.point.converged
    assert down.cause.kind in KINDS and down.cause.kind != POWER_LIMIT
    (row,) = ggv.table_rows()
    assert math.isnan(row["ax_max_mps2"]) and row["ax_max_cause"] == POWER_LIMIT
    assert row["ax_min_mps2"] == down.ax_m_s2 and row["ay_max_mps2"] == env.at(0.0).ay_m_s2
    out = json.loads(json.dumps(ggv.to_dict(), allow_nan=False))  # no NaN in the JSON
    assert out["table"][0]["ax_max_mps2"] is None
    assert out["envelopes"][0]["directions"][2]["held"] is False
    assert "no point held" in env.table()
