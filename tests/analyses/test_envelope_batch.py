"""The batched g-g search (every direction together) against the lateral limit search, the
car's symmetry and single solves either side of each limit."""

from pathlib import Path

import pytest

import fourdof
from fourdof.analyses.envelope import components, gg_envelope_batched
from fourdof.analyses.limits import find_limit, solve_held
from fourdof.solver.diagnosis import PointFailedError
from fourdof.sweep_ranges import TOLERANCE_G

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def ff_b():
    v = fourdof.load_vehicle(REPO / "examples" / "formula_ford_b" / "vehicle.toml")
    return v, gg_envelope_batched(v, 30.0, 8)


def test_the_lateral_direction_is_the_lateral_limit_search(ff_b):
    v, env = ff_b
    lim = find_limit(v, speed_m_s=30.0).limit
    # both searches bracket the same limit to their tolerance
    assert env.at(0.0).rho_g == pytest.approx(lim["lateral_acceleration_g"], abs=2 * TOLERANCE_G)
    assert env.at(0.0).cause.kind == lim["cause"]
    assert env.at(0.0).ax_m_s2 == 0.0


def test_a_symmetric_cars_envelope_is_symmetric_in_ay(ff_b):
    _, env = ff_b
    for t in (0.0, 45.0, -45.0):
        mirror = 180.0 - t if t >= 0 else -180.0 - t
        assert env.at(t).rho_g == pytest.approx(env.at(mirror).rho_g, abs=2 * TOLERANCE_G)
        assert env.at(t).cause.kind == env.at(mirror).cause.kind


@pytest.mark.parametrize("theta", [-90.0, -45.0, 45.0])
def test_each_limit_is_on_the_boundary(ff_b, theta):
    v, env = ff_b
    d = env.at(theta)
    inside = components(0.99 * d.rho_m_s2, theta, 30.0)
    outside = components(1.01 * d.rho_m_s2, theta, 30.0)
    held = solve_held(v, inside[0], d.point, speed_m_s=30.0, ax_m_s2=inside[1])
    assert held.converged
    with pytest.raises(PointFailedError) as e:
        solve_held(v, outside[0], d.point, speed_m_s=30.0, ax_m_s2=outside[1])
    # the limit's cause is the failing neighbour's (a travel limit read from the held point's
    # events, as the lateral search reads it)
    assert d.cause.kind in {c.kind for c in e.value.causes} | {"travel limit"}


def test_the_ggv_searched_together_is_each_speeds_gg():
    from fourdof.analyses.envelope import gg_envelope, ggv_envelope

    v = fourdof.load_vehicle(REPO / "examples" / "formula_ford_b" / "vehicle.toml")
    ggv = ggv_envelope(v, [20.0, 35.0], 4)
    for env in ggv.envelopes:
        alone = gg_envelope(v, env.speed_m_s, 4)
        for a, b in zip(env.limits, alone.limits, strict=True):
            assert a.theta_deg == b.theta_deg
            # each point of a stack follows its own Newton: the same limits and causes
            assert a.rho_m_s2 == pytest.approx(b.rho_m_s2, rel=1e-9)
            assert a.cause.kind == b.cause.kind
    rows = ggv.table_rows()
    assert [r["v_mps"] for r in rows] == [20.0, 35.0]
    assert all(r["ax_min_mps2"] < 0 < r["ay_max_mps2"] for r in rows)
