"""The simple tyres' longitudinal path, against closed forms written here from the equations
of ``docs/tire.md`` (not from the implementation): the linear tyre's Fx = C_kappa kappa, and
the load-sensitive tyre's pure longitudinal curve, slip stiffness, peak and friction
ellipse at combined slip. The vehicle-file keys of both are checked at the end."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fourdof.cli import main
from fourdof.config import Section
from fourdof.errors import InputError
from fourdof.registry import TIRE_TYPES
from fourdof.tire import LinearTire, LoadSensitiveTire
from fourdof.tire.base import TireModel

D = math.pi / 180.0
FZ0 = 4000.0
C0 = 1500.0 / D       # cornering stiffness at FZ0 [N/rad]
MU = 1.6
LOADS = np.array([1000.0, 2500.0, 4000.0, 6500.0, 9000.0])


def _ls(**kw):
    return LoadSensitiveTire(FZ0, C0, MU, **kw)


def _fx(t, a, fz, k, g=0.0):
    return np.asarray(t.longitudinal_force(a, g, fz, longitudinal_slip=k), float)


def _fy(t, a, fz, k, g=0.0):
    return np.asarray(t.lateral_force(a, g, fz, longitudinal_slip=k), float)


# -- LinearTire ------------------------------------------------------------------------------
def test_linear_fx_is_the_slip_stiffness_times_the_slip_and_uncoupled():
    t = LinearTire(1400.0 / D, 60.0 / D, nominal_load_N=3000.0, longitudinal_stiffness_N=75000.0)
    assert t.gives_longitudinal_force and t.mirrored().gives_longitudinal_force
    k = np.linspace(-0.3, 0.3, 13)
    for a in (0.0, 4 * D):
        for fz in (500.0, 3000.0, 8000.0):
            np.testing.assert_allclose(_fx(t, a, fz, k), 75000.0 * k, rtol=1e-15, atol=0.0)
            # no coupling: Fy is the same number at every slip ratio
            fy = _fy(t, a, fz, k, g=1 * D)
            np.testing.assert_array_equal(fy, np.full(k.shape, -1400.0 / D * a - 60.0))
    # default: 20 x the nominal load; zero slip, zero force; mirrored: Fx unchanged
    d = LinearTire(1400.0 / D, nominal_load_N=3000.0)
    assert float(_fx(d, 0.0, 3000.0, 0.01)) == pytest.approx(20.0 * 3000.0 * 0.01, rel=1e-15)
    assert float(_fx(d, 0.1, 3000.0, 0.0)) == 0.0
    assert float(_fx(d.mirrored(), 0.1, 3000.0, -0.02)) == float(_fx(d, -0.1, 3000.0, -0.02))
    f = d.forces(np.zeros((3, 1)), 0.0, np.ones(4), longitudinal_slip=0.05)
    assert f.fx.shape == f.fy.shape == (3, 4)


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf")])
def test_linear_refuses_a_bad_slip_stiffness(bad):
    with pytest.raises(ValueError, match="longitudinal stiffness"):
        LinearTire(1000.0, longitudinal_stiffness_N=bad)


# -- LoadSensitiveTire: pure longitudinal slip -----------------------------------------------
def test_slip_stiffness_at_zero_is_c_kappa_scaled_with_load():
    """dFx/dkappa at kappa = 0, alpha = 0 equals C_kappa0 Fz/Fz0 at every load (load
    sensitivity of friction does not touch it), default C_kappa0 = 20 Fz0."""
    h = 1e-7
    for kw, ck0 in (({}, 20.0 * FZ0), ({"longitudinal_stiffness_N": 1.3e5,
                                        "friction_load_sensitivity": -0.2}, 1.3e5)):
        t = _ls(**kw)
        slope = (_fx(t, 0.0, LOADS, h) - _fx(t, 0.0, LOADS, -h)) / (2 * h)
        np.testing.assert_allclose(slope, ck0 * LOADS / FZ0, rtol=1e-7)
        np.testing.assert_allclose(t.longitudinal_stiffness(LOADS), ck0 * LOADS / FZ0,
                                   rtol=1e-15)


@pytest.mark.parametrize("cs", [1.15, 1.3, 1.65, 1.9])
@pytest.mark.parametrize("ratio", [1.0, 0.85, 1.2])
def test_load_insensitive_friction_peaks_at_mu_fz_at_one_slip_ratio(cs, ratio):
    """friction_load_sensitivity = 0: Fx0 = mu_x Fz sin(Cs atan(Bx kappa)) with
    Bx = C_kappa0/(Cs mu_x Fz0) the same at every load, so every load peaks at
    kappa* = tan(pi/(2 Cs))/Bx with |Fx| = mu_x Fz exactly, and nowhere above it."""
    ck0 = 25.0 * FZ0
    t = _ls(friction_load_sensitivity=0.0, shape_factor=cs, longitudinal_stiffness_N=ck0,
            longitudinal_friction_ratio=ratio)
    mux = ratio * MU
    k_star = math.tan(math.pi / (2 * cs)) * cs * mux * FZ0 / ck0
    for sign in (1.0, -1.0):
        np.testing.assert_allclose(_fx(t, 0.0, LOADS, sign * k_star), sign * mux * LOADS,
                                   rtol=1e-12)
    k = np.linspace(-1.5, 1.5, 30001)[:, None]
    fx = _fx(t, 0.0, LOADS, k)
    assert np.all(np.abs(fx) <= mux * LOADS * (1 + 1e-15))
    np.testing.assert_allclose(k[np.argmax(fx, axis=0), 0], k_star, atol=1e-4)
    np.testing.assert_allclose(t.peak_longitudinal_force(LOADS), mux * LOADS, rtol=1e-15)
    # the lateral peak is the lateral friction's, whatever the longitudinal ratio
    np.testing.assert_allclose(t.peak_lateral_force(LOADS), MU * LOADS, rtol=1e-15)


def test_pure_longitudinal_curve_with_load_sensitive_friction():
    """Fx0 = mu_x(Fz) Fz sin(Cs atan(Bx kappa)), mu(Fz) = mu0 + mu1 (Fz - Fz0)/Fz0,
    Bx = C_kappa0 Fz/Fz0 / (Cs mu_x Fz), written out here."""
    mu1, cs, ck0, rx = -0.15, 1.45, 30.0 * FZ0, 0.9
    t = _ls(friction_load_sensitivity=mu1, shape_factor=cs, longitudinal_stiffness_N=ck0,
            longitudinal_friction_ratio=rx)
    k = np.linspace(-0.4, 0.4, 81)[:, None]
    mux = rx * (MU + mu1 * (LOADS - FZ0) / FZ0)
    bx = ck0 * LOADS / FZ0 / (cs * mux * LOADS)
    np.testing.assert_allclose(_fx(t, 0.0, LOADS, k), mux * LOADS * np.sin(cs * np.arctan(bx * k)),
                               rtol=1e-12, atol=1e-9)


def test_fx_is_odd_in_kappa_and_zero_at_zero_slip_and_load():
    t = _ls(camber_stiffness_N_per_rad=50.0 / D)
    k = np.linspace(0.0, 0.5, 51)
    for a in (0.0, 3 * D, -7 * D):
        for g in (0.0, 2 * D):
            np.testing.assert_array_equal(_fx(t, a, 3000.0, -k, g), -_fx(t, a, 3000.0, k, g))
            np.testing.assert_array_equal(_fy(t, a, 3000.0, -k, g), _fy(t, a, 3000.0, k, g))
            assert float(_fx(t, a, 3000.0, 0.0, g)) == 0.0
    np.testing.assert_array_equal(_fx(t, 0.05, np.array([0.0, -200.0]), 0.1), 0.0)
    np.testing.assert_array_equal(_fy(t, 0.05, np.array([0.0, -200.0]), 0.1), 0.0)


# -- LoadSensitiveTire: combined slip --------------------------------------------------------
def _normalised_slips(a, g, fz, k, *, mu1, cs, ck0, rx, cg0, fzc):
    """u_y = B (alpha + S_gamma), u_x = Bx kappa from the documented pure-slip terms."""
    u0 = FZ0 / fzc
    c = C0 * math.sin(2 * math.atan(fz / fzc)) / math.sin(2 * math.atan(u0))
    mu = MU + mu1 * (fz - FZ0) / FZ0
    s_gamma = cg0 * fz / FZ0 * g / c
    uy = c / (cs * mu * fz) * (a + s_gamma)
    ux = ck0 * fz / FZ0 / (cs * rx * mu * fz) * k
    return ux, uy, mu


def test_combined_slip_on_the_resultant_curve_and_inside_the_friction_ellipse():
    """Fx = mu_x Fz sin(Cs atan u) u_x/u, Fy = -mu Fz sin(Cs atan u) u_y/u with
    u = hypot(u_x, u_y): so (Fx/mu_x)^2 + (Fy/mu)^2 = (Fz sin(Cs atan u))^2 <= Fz^2, reached
    on the ring u = tan(pi/(2 Cs))."""
    p = dict(mu1=-0.12, cs=1.4, ck0=22.0 * FZ0, rx=1.1, cg0=40.0 / D, fzc=9000.0)
    t = _ls(friction_load_sensitivity=p["mu1"], shape_factor=p["cs"],
            longitudinal_stiffness_N=p["ck0"], longitudinal_friction_ratio=p["rx"],
            camber_stiffness_N_per_rad=p["cg0"], stiffness_peak_load_N=p["fzc"])
    a = np.radians(np.linspace(-25.0, 25.0, 51))[:, None]
    k = np.linspace(-0.6, 0.6, 61)[None, :]
    for fz in (1500.0, 4000.0, 8000.0):
        for g in (0.0, -2 * D):
            f = t.forces(a, g, fz, longitudinal_slip=k)
            ux, uy, mu = _normalised_slips(a, g, fz, k, **p)
            u = np.hypot(ux, uy)
            u = np.where(u > 0, u, 1.0)  # (alpha + S_gamma, kappa) = 0: u_x = u_y = 0, F = 0
            ring = fz * np.sin(p["cs"] * np.arctan(u))
            np.testing.assert_allclose(f.fx, p["rx"] * mu * ring * ux / u, rtol=1e-11,
                                       atol=1e-9)
            np.testing.assert_allclose(f.fy, -mu * ring * uy / u, rtol=1e-11, atol=1e-9)
            ellipse = np.hypot(f.fx / (p["rx"] * mu), f.fy / mu)
            assert np.all(ellipse <= fz * (1 + 1e-14))
    # on the ring u* = tan(pi/(2 Cs)) the force is on the ellipse, in every direction
    fz, u_star = 4000.0, math.tan(math.pi / (2 * p["cs"]))
    ux1, uy1, mu = _normalised_slips(1.0, 0.0, fz, 1.0, **p)
    th = np.linspace(0.0, 2 * math.pi, 37)
    kk, aa = u_star * np.cos(th) / ux1, u_star * np.sin(th) / uy1
    f = t.forces(aa, 0.0, fz, longitudinal_slip=kk)
    np.testing.assert_allclose(np.hypot(f.fx / (p["rx"] * mu), f.fy / mu), fz, rtol=1e-12)


def test_combined_slip_slope_under_lateral_slip():
    """dFx/dkappa at kappa = 0 and a slip angle: mu_x Fz Bx sin(Cs atan u_y)/u_y, i.e. the
    slip stiffness C_kappa(Fz) times sin(Cs atan u_y)/(Cs u_y) < 1: lateral slip softens
    the longitudinal response."""
    t = _ls()
    p = dict(mu1=-0.1, cs=1.3, ck0=20.0 * FZ0, rx=1.0, cg0=0.0, fzc=2.0 * FZ0)
    h = 1e-7
    for fz in (2000.0, 4000.0, 7000.0):
        for a in (2 * D, 6 * D, -10 * D):
            _, uy, _ = _normalised_slips(a, 0.0, fz, 0.0, **p)
            expect = 20.0 * fz * math.sin(1.3 * math.atan(abs(uy))) / (1.3 * abs(uy))
            slope = (_fx(t, a, fz, h) - _fx(t, a, fz, -h)) / (2 * h)
            assert float(slope) == pytest.approx(expect, rel=1e-6)
            assert expect < 20.0 * fz


def test_lateral_force_falls_strictly_with_slip_ratio_and_is_unchanged_at_zero():
    t = _ls(camber_stiffness_N_per_rad=50.0 / D)
    k = np.linspace(0.0, 1.0, 201)
    for a in (1 * D, 4 * D, 12 * D):
        fy = np.abs(_fy(t, a, 4000.0, k, g=1 * D))
        assert np.all(np.diff(fy) < 0)
    # kappa = 0 as a number, an array of zeros, inside a mixed array, through forces():
    # every time the pure-slip number itself
    a = np.radians(np.linspace(-15.0, 15.0, 61))
    pure = t.lateral_force(a, 1 * D, 3500.0)
    mixed = np.where(np.arange(61) % 2 == 0, 0.0, 0.1)
    np.testing.assert_array_equal(t.lateral_force(a, 1 * D, 3500.0, longitudinal_slip=0.0), pure)
    np.testing.assert_array_equal(t.forces(a, 1 * D, 3500.0,
                                           longitudinal_slip=np.zeros(61)).fy, pure)
    np.testing.assert_array_equal(t.forces(a, 1 * D, 3500.0,
                                           longitudinal_slip=mixed).fy[::2], pure[::2])
    # continuous at kappa -> 0 (where the combined expression takes over)
    np.testing.assert_allclose(t.lateral_force(a, 1 * D, 3500.0, longitudinal_slip=1e-12), pure,
                               rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("kw, says", [
    ({"longitudinal_stiffness_N": 0.0}, "longitudinal stiffness"),
    ({"longitudinal_stiffness_N": float("nan")}, "longitudinal stiffness"),
    ({"longitudinal_friction_ratio": -1.0}, "longitudinal friction ratio"),
    ({"longitudinal_friction_ratio": float("inf")}, "longitudinal friction ratio"),
])
def test_load_sensitive_refuses_bad_longitudinal_parameters(kw, says):
    with pytest.raises(ValueError, match=says):
        _ls(**kw)


def test_models_declare_the_longitudinal_force():
    assert LoadSensitiveTire.gives_longitudinal_force and LinearTire.gives_longitudinal_force
    assert not TireModel.gives_longitudinal_force
    d = _ls(longitudinal_stiffness_N=9e4, longitudinal_friction_ratio=0.95).describe()
    assert d["longitudinal_stiffness_N"] == 9e4 and d["longitudinal_friction_ratio"] == 0.95


# -- the vehicle file's keys -------------------------------------------------------------------
def _build(data, side="left"):
    return TIRE_TYPES.get(data["type"])(Section(data, file="car.toml", path="front.tire"),
                                        side=side)


LS = {"type": "load_sensitive", "nominal_load_N": 4000, "cornering_stiffness_N_per_deg": 1500,
      "friction_coefficient": 1.6}


def test_builders_read_the_longitudinal_keys():
    t = _build({**LS, "longitudinal_stiffness_N": 90000, "longitudinal_friction_ratio": 0.9,
                "friction_load_sensitivity": 0.0})
    assert t.C_kappa0 == 90000 and t.mu_x_ratio == 0.9
    assert float(t.peak_longitudinal_force(4000.0)) == pytest.approx(0.9 * 1.6 * 4000.0)
    d = _build(LS)
    assert d.C_kappa0 == 20.0 * 4000 and d.mu_x_ratio == 1.0
    lin = _build({"type": "linear", "cornering_stiffness_N_per_deg": 500,
                  "longitudinal_stiffness_N": "60 kN"})
    assert lin.C_kappa == 60000.0
    assert _build({"type": "linear", "cornering_stiffness_N_per_deg": 500,
                   "nominal_load_N": 3000}).C_kappa == 60000.0


@pytest.mark.parametrize("data, key", [
    ({**LS, "longitudinal_stiffness_N": -5}, "longitudinal_stiffness_N"),
    ({**LS, "longitudinal_friction_ratio": 0}, "longitudinal_friction_ratio"),
    ({"type": "linear", "cornering_stiffness_N_per_deg": 500, "longitudinal_stiffness_N": 0},
     "longitudinal_stiffness_N"),
    ({**LS, "longitudinal_stifness_N": 1e5}, "longitudinal_stifness_N"),
    ({"type": "linear", "cornering_stiffness_N_per_deg": 500, "longitudinal_friction_ratio": 1},
     "longitudinal_friction_ratio"),
])
def test_builders_refuse_bad_or_unknown_longitudinal_keys(data, key):
    with pytest.raises(InputError) as ei:
        _build(data)
    msg = str(ei.value)
    assert f"front.tire.{key}" in msg and "\n" not in msg


@pytest.mark.parametrize("setting, key, says", [
    ("front.tire.longitudinal_stiffness_N=1e9", "front.tire.longitudinal_stiffness_N",
     "from 100 to 1e+07 N"),
    ("rear.tire.longitudinal_stiffness_N=50", "rear.tire.longitudinal_stiffness_N",
     "from 100 to 1e+07 N"),
])
def test_vehicle_file_bounds_of_the_longitudinal_stiffness(capsys, setting, key, says):
    from tire_paths import REPO

    rc = main(["check", str(REPO / "examples" / "minimal" / "vehicle.toml"), "--set", setting])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert f"key '{key}'" in err and says in err, err
