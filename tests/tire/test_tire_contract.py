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
