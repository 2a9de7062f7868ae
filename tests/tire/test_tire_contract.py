"""The TireModel contract, run against every tyre model (and mirrored variants)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tire_paths import DATA_NAMES, EXAMPLE_NAMES, EXAMPLE_TIRES, data

from fourdof.tire import LinearTire, LoadSensitiveTire, MagicFormula, MirroredTire, TireModel

D = math.pi / 180.0


def _linear():
    return LinearTire(1400.0 / D, 60.0 / D, nominal_load_N=4000.0)


def _load_sensitive():
    return LoadSensitiveTire(4000.0, 1500.0 / D, 1.6, camber_stiffness_N_per_rad=50.0 / D)


def _mf_data(name):
    return lambda: MagicFormula.from_tir(data(name))


def _mf_example(name):
    return lambda: MagicFormula.from_tir(EXAMPLE_TIRES / name)


def _mirror(make):
    return lambda: make().mirrored()


# (id, factory, symmetric coefficient set?, saturates?)
MODELS = [("linear", _linear, True, False), ("load_sensitive", _load_sensitive, True, True)]
MODELS += [(f"mf:{n}", _mf_data(n), False, True) for n in DATA_NAMES]
MODELS += [(f"mf:{n}", _mf_example(n), True, True) for n in EXAMPLE_NAMES]
MODELS += [(f"mirrored:{i}", _mirror(f), s, sat) for i, f, s, sat in list(MODELS)
           if i in ("linear", "load_sensitive", "mf:MagicFormula61_Parameters.tir",
                    "mf:tvd3_appendix3.tir", "mf:gt_slick.tir")]


@pytest.fixture(params=MODELS, ids=[m[0] for m in MODELS])
def model(request):
    _mid, make, symmetric, saturates = request.param
    return make(), symmetric, saturates


def test_is_a_tire_model(model):
    tire, _, _ = model
    assert isinstance(tire, TireModel)
    assert tire.nominal_load_N > 0


def test_sign_convention_sliding_right_gives_positive_fy(model):
    """Contact patch sliding to the right: alpha < 0 in ISO-W -> Fy > 0 (leftward)."""
    tire, _, _ = model
    fz = tire.nominal_load_N
    for deg in (1.0, 3.0, 8.0):
        assert tire.lateral_force(-deg * D, 0.0, fz) > 0
        assert tire.lateral_force(deg * D, 0.0, fz) < 0
    assert tire.cornering_stiffness(fz) < 0


def test_zero_force_at_zero_slip_and_camber_for_symmetric_sets(model):
    tire, symmetric, _ = model
    if not symmetric:
        pytest.skip("asymmetric coefficient set (conicity / ply-steer terms)")
    fz = np.array([0.3, 1.0, 2.0]) * tire.nominal_load_N
    np.testing.assert_allclose(tire.lateral_force(0.0, 0.0, fz), 0.0, atol=1e-9)


def test_odd_symmetry_in_slip_for_symmetric_sets(model):
    tire, symmetric, _ = model
    if not symmetric:
        pytest.skip("asymmetric coefficient set")
    a = np.radians(np.linspace(0.0, 15.0, 31))
    for s in (0.5, 1.0, 1.8):
        fz = s * tire.nominal_load_N
        np.testing.assert_allclose(tire.lateral_force(-a, 0.0, fz),
                                   -tire.lateral_force(a, 0.0, fz), rtol=1e-12, atol=1e-9)


def test_broadcasting_shapes(model):
    tire, _, _ = model
    a = np.radians(np.linspace(-10, 10, 5)).reshape(5, 1, 1)
    g = np.radians(np.array([-2.0, 0.0, 2.0])).reshape(1, 3, 1)
    fz = tire.nominal_load_N * np.array([0.5, 1.0, 1.5, 2.0])
    assert np.shape(tire.lateral_force(a, g, fz)) == (5, 3, 4)
    assert np.shape(tire.lateral_force(a, 0.0, 1000.0)) == (5, 1, 1)
    assert np.shape(tire.lateral_force(0.01, 0.0, fz)) == (4,)
    assert np.shape(tire.cornering_stiffness(fz, g)) == (1, 3, 4)
    f = tire.forces(a, g, fz)
    assert f.fy.shape == f.fx.shape == f.mz.shape == (5, 3, 4)
    scalar = tire.lateral_force(0.02, 0.01, tire.nominal_load_N)
    assert np.ndim(scalar) == 0
    np.testing.assert_allclose(
        scalar, tire.lateral_force(np.array([0.02]), 0.01, tire.nominal_load_N)[0], rtol=1e-15)


def test_load_sensitivity_at_peak(model):
    tire, _, saturates = model
    if not saturates:
        pytest.skip("linear tyre: load-insensitive by design (ladder pass 1)")
    fz = tire.nominal_load_N * np.array([0.5, 1.0])
    p1 = tire.peak_lateral_force(fz)
    p2 = tire.peak_lateral_force(2 * fz)
    assert np.all(p2 < 2 * p1)
    assert np.all(p2 > p1)


def test_analytic_cornering_stiffness_equals_central_difference(model):
    tire, _, _ = model
    h = 1e-6
    for s in (0.5, 1.0, 1.5):
        fz = s * tire.nominal_load_N
        for g in (0.0, 0.03, -0.03):
            fd = (tire.lateral_force(h, g, fz) - tire.lateral_force(-h, g, fz)) / (2 * h)
            np.testing.assert_allclose(tire.cornering_stiffness(fz, g), fd, rtol=2e-6)


def test_mirrored_is_reflection(model):
    tire, _, _ = model
    m = tire.mirrored()
    a, g, fz = 0.05, 0.02, tire.nominal_load_N
    np.testing.assert_allclose(m.lateral_force(a, g, fz), -tire.lateral_force(-a, -g, fz))
    np.testing.assert_allclose(m.aligning_moment(a, g, fz), -tire.aligning_moment(-a, -g, fz))
    np.testing.assert_allclose(m.longitudinal_force(a, g, fz, longitudinal_slip=0.05),
                               tire.longitudinal_force(-a, -g, fz, longitudinal_slip=0.05))
    assert m.mirrored() is tire or isinstance(tire, MirroredTire)


def test_zero_load_gives_zero_force(model):
    tire, _, _ = model
    if isinstance(tire, LinearTire) or (isinstance(tire, MirroredTire)
                                        and isinstance(tire.base, LinearTire)):
        pytest.skip("linear tyre ignores load")
    np.testing.assert_allclose(tire.lateral_force(np.radians([-5.0, 3.0]), 0.02, 0.0), 0.0,
                               atol=1e-9)


def test_cornering_stiffness_follows_the_pressure_it_is_given(model):
    """Every model takes the pressure keyword; where Fy depends on pressure (and through a
    mirror too), the analytic stiffness equals a central difference at that pressure."""
    tire, _, _ = model
    h = 1e-6
    fz = tire.nominal_load_N
    p0 = getattr(tire, "inflation_pressure_Pa", None) or 2.0e5
    for p in (0.8 * p0, 1.2 * p0):
        fd = (tire.lateral_force(h, 0.0, fz, pressure=p)
              - tire.lateral_force(-h, 0.0, fz, pressure=p)) / (2 * h)
        np.testing.assert_allclose(tire.cornering_stiffness(fz, 0.0, pressure=p), fd, rtol=2e-6)


# -- the longitudinal plane: every model that gives Fx(kappa) -----------------------------------
# Loads (x nominal) the longitudinal contract is checked at. Generic_Pac02Tire.tir is held to
# 0.5-1 x FNOMIN: with its LFZO = 0.58 its slip stiffness Kx = Fz (PKX1 + PKX2 dfz) e^(PKX3 dfz)
# reverses sign at about 1.46 x FNOMIN (test_generic_pac02_slip_stiffness_reverses_in_the_file).
LONGITUDINAL_LOADS = {"mf:Generic_Pac02Tire.tir": (0.5, 1.0)}
DEFAULT_LOADS = (0.5, 1.0, 1.5)
# |Fx(kappa = 0, alpha = 0)| / Fz allowed: zero (to rounding) for the simple models and the
# symmetric example sets; the fitted reference files carry the longitudinal offsets
# SHx (PHX1, PHX2) and SVx (PVX1, PVX2), which give a few per cent of the load at kappa = 0
# (2.2 % at most over the loads above, MagicFormula52 at 1.5 FNOMIN): they are held to 5 %.
FX0_SYMMETRIC, FX0_ASYMMETRIC = 1e-12, 0.05


@pytest.fixture(params=MODELS, ids=[m[0] for m in MODELS])
def lmodel(request):
    mid, make, symmetric, saturates = request.param
    tire = make()
    base = mid.removeprefix("mirrored:")
    loads = tire.nominal_load_N * np.array(LONGITUDINAL_LOADS.get(base, DEFAULT_LOADS))
    return tire, symmetric, saturates, loads


def _fx(tire, a, fz, k):
    return np.asarray(tire.longitudinal_force(a, 0.0, fz, longitudinal_slip=k), float)


def test_every_model_gives_a_longitudinal_force(lmodel):
    tire, _, _, _ = lmodel
    assert tire.gives_longitudinal_force


def test_no_longitudinal_force_at_zero_slip(lmodel):
    tire, symmetric, _, loads = lmodel
    tol = FX0_SYMMETRIC if symmetric else FX0_ASYMMETRIC
    for fz in loads:
        assert abs(float(_fx(tire, 0.0, fz, 0.0))) <= tol * fz


def test_slip_stiffness_is_positive_at_zero_slip(lmodel):
    tire, _, _, loads = lmodel
    h = 1e-6
    for fz in loads:
        for a in (0.0, 3 * D):
            slope = (_fx(tire, a, fz, h) - _fx(tire, a, fz, -h)) / (2 * h)
            assert slope > 0, (fz, a, slope)


def test_longitudinal_force_follows_the_sign_of_the_slip(lmodel):
    """Driving (kappa > 0) pushes forward, braking back, with and without lateral slip; the
    smallest slip ratio is 1e-4 for the simple models and the symmetric sets, 0.01 for the
    fitted files (above their offset slip SHx, about 1e-3)."""
    tire, symmetric, _, loads = lmodel
    k = np.array([0.01, 0.02, 0.05, 0.1, 0.2, 0.3])
    if symmetric:
        k = np.concatenate([[1e-4, 1e-3], k])
    for fz in loads:
        for a in (0.0, 3 * D, -3 * D):
            assert np.all(_fx(tire, a, fz, k) > 0)
            assert np.all(_fx(tire, a, fz, -k) < 0)


def test_forces_agree_with_the_single_calls_at_combined_slip(lmodel):
    """``forces`` (which models override to share terms) gives the numbers of
    ``longitudinal_force`` and ``lateral_force`` at combined slip, and the mirrored tyre is
    the reflection there too (Fy, Mz flip with alpha and gamma, Fx does not)."""
    tire, _, _, loads = lmodel
    a = np.radians(np.array([-6.0, -1.0, 0.0, 2.0, 7.0]))[:, None]
    k = np.array([-0.15, -0.02, 0.0, 0.03, 0.2])[None, :]
    g = 0.02
    m = tire.mirrored()
    for fz in loads:
        f = tire.forces(a, g, fz, longitudinal_slip=k)
        np.testing.assert_allclose(f.fx, tire.longitudinal_force(a, g, fz, longitudinal_slip=k),
                                   rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(f.fy, tire.lateral_force(a, g, fz, longitudinal_slip=k),
                                   rtol=1e-12, atol=1e-9)
        fm = m.forces(a, g, fz, longitudinal_slip=k)
        fr = tire.forces(-a, -g, fz, longitudinal_slip=k)
        np.testing.assert_allclose(fm.fx, fr.fx, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(fm.fy, -fr.fy, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(fm.mz, -fr.mz, rtol=1e-12, atol=1e-9)


def _peak_slip(tire, fz, sign):
    k = sign * np.linspace(0.0, 0.6, 6001)
    return k[np.argmax(sign * _fx(tire, 0.0, fz, k))]


def test_combined_slip_takes_lateral_force_away(lmodel):
    """At a fixed slip angle |Fy| falls as |kappa| grows from 0 to the pure-slip peak of Fx:
    monotonically for the simple saturating model and the symmetric sets; for the fitted
    files, whose kappa-induced side force SVyk (RVY*) and shift SHyk (RHY*) can lift |Fy|
    slightly at a small slip ratio of one sign, only at the peak itself. A linear tyre has
    no friction limit to share: its Fy does not depend on kappa."""
    tire, symmetric, saturates, loads = lmodel
    for fz in loads:
        for a in (2 * D, 5 * D, -5 * D):
            fy0 = abs(float(tire.lateral_force(a, 0.0, fz)))
            for sign in (1.0, -1.0):
                if not saturates:
                    k = sign * np.linspace(0.0, 0.3, 31)
                    np.testing.assert_array_equal(tire.lateral_force(a, 0.0, fz,
                                                                     longitudinal_slip=k),
                                                  tire.lateral_force(a, 0.0, fz))
                    continue
                kp = _peak_slip(tire, fz, sign)
                k = np.linspace(0.0, kp, 41)
                fy = np.abs(tire.lateral_force(a, 0.0, fz, longitudinal_slip=k))
                assert fy[-1] < fy0
                if symmetric:
                    assert np.all(np.diff(fy) <= 1e-9 * fz), (fz, a, sign)


def test_combined_force_stays_within_the_pure_slip_peaks(lmodel):
    """Over slip angles within +-20 deg and slip ratios within +-0.5: for the symmetric sets and
    the simple saturating model each component stays within its own pure-slip peak (the
    combined-slip weights are at most 1), for the fitted files the resultant stays within
    the hypotenuse of the two peaks (their offsets lift one component a few per cent above
    its peak). The pure-slip peaks are maxima over grids ten times finer that hold the
    combined grid's points, so the bound is exact up to rounding. A linear tyre does not
    saturate: nothing to bound."""
    tire, symmetric, saturates, loads = lmodel
    if not saturates:
        pytest.skip("linear tyre: no saturation (Fx = C_kappa kappa, checked in closed form)")
    a = np.radians(np.linspace(-20.0, 20.0, 81))[:, None]
    k = np.linspace(-0.5, 0.5, 201)[None, :]
    for fz in loads:
        f = tire.forces(a, 0.0, fz, longitudinal_slip=k)
        px = np.max(np.abs(_fx(tire, 0.0, fz, np.linspace(-1.0, 1.0, 4001))))
        py = np.max(np.abs(tire.lateral_force(np.radians(np.linspace(-20.0, 20.0, 801)), 0.0,
                                              fz)))
        if symmetric:
            assert np.max(np.abs(f.fx)) <= px * (1 + 1e-12)
            assert np.max(np.abs(f.fy)) <= py * (1 + 1e-12)
        else:
            assert np.max(np.hypot(f.fx, f.fy)) <= math.hypot(px, py)


def _second_difference(f, h):
    return abs(float(f(h) - 2.0 * f(0.0) + f(-h)))


def test_longitudinal_force_is_smooth_for_newton(lmodel):
    """The drive's Newton steps take forward differences in kappa: Fx has no kink in kappa at
    kappa = 0 (with and without lateral slip) nor in alpha through alpha = 0 at a fixed
    kappa. A kink (a jump J in slope) gives second differences J h that halve with h; a
    smooth curve's (f'' h^2) quarter: the second difference at h/2 is held to 0.3 of that
    at h (h = 1e-4), above a floor of 1e-11 Fz for a curve straight to rounding."""
    tire, _, _, loads = lmodel
    h = 1e-4
    for fz in loads:
        curves = [lambda x, a=a, fz=fz: _fx(tire, a, fz, x) for a in (0.0, 3 * D)]
        curves += [lambda x, k=k, fz=fz: _fx(tire, x, fz, k) for k in (0.02, -0.05)]
        for f in curves:
            assert _second_difference(f, h / 2) <= 0.3 * _second_difference(f, h) + 1e-11 * fz


def test_generic_pac02_slip_stiffness_reverses_in_the_file():
    """Why the contract holds Generic_Pac02Tire.tir to 0.5-1 x FNOMIN: its slip stiffness
    Kx = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz) LKX (Pacejka 2012, eq. 4.E15), with
    dfz = (Fz - Fz0')/Fz0' and Fz0' = LFZO FNOMIN, is zero at dfz = -PKX1/PKX2: the file's
    own Fx(kappa) slope changes sign there."""
    tire = MagicFormula.from_tir(data("Generic_Pac02Tire.tir"))
    p = tire.params
    fz0p = p["LFZO"] * p["FNOMIN"]
    fz_zero = fz0p * (1.0 - p["PKX1"] / p["PKX2"])
    assert 1.3 * p["FNOMIN"] < fz_zero < p["FZMAX"]
    h = 1e-6
    for fz, sign in ((0.97 * fz_zero, 1.0), (1.03 * fz_zero, -1.0)):
        slope = (_fx(tire, 0.0, fz, h) - _fx(tire, 0.0, fz, -h)) / (2 * h)
        assert sign * slope > 0
