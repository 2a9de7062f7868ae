"""Yaw moment diagram: trim line against the constant-speed sweep, flagged failures, derivatives."""

from __future__ import annotations

import numpy as np
import pytest
from an_cars import load_sensitive, minimal

from fourdof.analyses import sweep
from fourdof.analyses import ymd as ymd_module
from fourdof.analyses.ymd import ymd
from fourdof.errors import InputError

#: agreement of the refined trim line with the sweep, in degrees (the sweep is interpolated
#: linearly between its 0.5 m/s^2 steps, which is most of this)
TRIM_TOL_DEG = 0.01


def test_trim_line_agrees_with_the_sweep_at_the_same_speed():
    v = load_sensitive()
    V = 30.0
    diag = ymd(v, V, slip_range_deg=(-5, 5), steer_range_deg=(-4, 4), n=21, n_steer=17)
    sw = sweep(v, speed_m_s=V)
    tr = diag.trim
    st = tr["stable"].astype(bool)
    a = tr["lateral_acceleration_g"]
    lim = sw.limit["lateral_acceleration_g"]
    sel = st & (a > 0.05) & (a < 0.8 * lim)
    assert sel.sum() >= 3
    steer = np.interp(a[sel], sw.ay_g, [p.body["steer_deg"] for p in sw.points])
    slip = np.interp(a[sel], sw.ay_g, [p.body["body_slip_deg"] for p in sw.points])
    assert np.max(np.abs(tr["steer_deg"][sel] - steer)) < TRIM_TOL_DEG
    assert np.max(np.abs(tr["body_slip_deg"][sel] - slip)) < TRIM_TOL_DEG
    assert np.all(np.abs(tr["yaw_moment_coefficient"]) < 1e-8)
    # no trimmed state of the grid lies beyond the sweep's limit (the grid's steer range ends
    # before the steer the limit needs, so the trim line stops below it)
    assert 0.8 * lim < diag.limit["trim_max_ay_g"] <= lim + 0.01
    # derivatives at trim: restoring and front-steer control
    assert diag.derivatives
    low = diag.derivatives[0]
    assert low["stability_per_deg"] > 0 and low["control_per_deg"] > 0
    assert abs(low["C_N"]) < 1e-6


def test_failed_points_are_flagged_not_dropped():
    diag = ymd(minimal(), 40.0, slip_range_deg=(-8, 8), steer_range_deg=(-10, 10), n=9)
    assert diag.n_failed > 0  # linear tyres: wheels lift at large slip
    bad = ~diag.converged
    assert np.all(np.isnan(diag.C_N[bad])) and np.all(np.isnan(diag.ay_g[bad]))
    assert np.all(np.isfinite(diag.C_N[~bad]))
    df = diag.to_pandas()
    assert len(df) == 81 and (~df["converged"]).sum() == diag.n_failed
    assert df.loc[~df["converged"], "yaw_moment_coefficient"].isna().all()
    d = diag.to_dict()
    assert d["failed_points"] == diag.n_failed
    assert any(x is None for row in d["yaw_moment_coefficient"] for x in row)



def test_points_balanced_with_a_lifted_wheel_are_not_restarted(monkeypatch):
    """Past the limit (linear tyres on the minimal car at 40 m/s) Newton converges onto a state
    with a wheel load at or below zero: such a point is flagged (wheel lift) without a restart
    from the force-balance start or a neighbour, and restarting it anyway rescues no point."""
    kw = dict(slip_range_deg=(-8, 8), steer_range_deg=(-10, 10), n=13)
    calls = []
    real_start = ymd_module.force_balance_start

    def counting_start(vehicle, V, delta, beta, options=None):
        calls.append(np.size(delta))
        return real_start(vehicle, V, delta, beta, options)

    monkeypatch.setattr(ymd_module, "force_balance_start", counting_start)
    diag = ymd(minimal(), 40.0, **kw)
    assert diag.n_failed > 0
    assert set(diag.cause_counts()) == {ymd_module.CAUSE_WHEEL_LIFT}
    assert sum(calls) == 0  # every failed point balanced with a lifted wheel: none restarted
    # the same diagram with every failed point restarted (force-balance start, neighbours)
    monkeypatch.setattr(ymd_module, "_lifted", lambda r: np.zeros(np.shape(r.converged), bool))
    forced = ymd(minimal(), 40.0, **kw)
    assert sum(calls) > 0
    assert np.array_equal(forced.converged, diag.converged)
    ok = diag.converged
    assert np.allclose(forced.C_N[ok], diag.C_N[ok], rtol=0, atol=1e-9)

def test_normalisation_and_symmetry():
    v = minimal()
    diag = ymd(v, 30.0, slip_range_deg=(-2, 2), steer_range_deg=(-2, 2), n=5)
    i0, j0 = 2, 2  # beta = 0, delta = 0: straight running
    assert diag.ay_g[i0, j0] == pytest.approx(0.0, abs=1e-6)
    assert diag.C_N == pytest.approx(diag.yaw_moment_N_m / (v.weight_N * v.wheelbase_m))
    # a symmetric car: C_N(-beta, -delta) = -C_N(beta, delta)
    assert diag.C_N[::-1, ::-1] == pytest.approx(-diag.C_N, abs=1e-9)


@pytest.mark.parametrize("kw", [{"slip_range_deg": "3:1"}, {"steer_range_deg": "x"},
                                {"n": 2}, {"slip_range_deg": (-60, 60)}])
def test_bad_grids(kw):
    with pytest.raises(InputError):
        ymd(minimal(), 30.0, **kw)


def test_plot_returns_a_figure():
    import matplotlib.pyplot as plt

    diag = ymd(minimal(), 30.0, n=5)
    fig = diag.plot()
    try:
        assert fig.axes
    finally:
        plt.close(fig)
