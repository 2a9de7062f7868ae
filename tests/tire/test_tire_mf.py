"""Magic Formula numbers: an independent transcription of MFeval's equations, hand checks,
range handling, the scalar fast path, finite outputs (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tire_paths import EXAMPLE_NAMES, EXAMPLE_TIRES, data

from fourdof.tire import MagicFormula, read_tir
from fourdof.tire.tir import MF_DEFAULTS

D = math.pi / 180.0
EPS = 1e-6


def _sgn(x):
    return 1.0 if x >= 0.0 else -1.0


def mfeval_fy(P, mf52, Fz, kappa, alpha, gamma, press=None, clip=False):
    """Scalar transcription of MFeval's steady-state Fy (useMode 111/211: no alpha*, no
    turn slip): parseInputs, calculateBasic, calculateFy0, calculateFy. Written from
    MFeval's equation listing, independently of fourdof.tire.magic_formula; MF 5.2 uses
    MFeval's common Kya (PKY4, PKY5, PPY defaults), not the literal MF 5.2 formula."""
    g = lambda k: P.get(k, MF_DEFAULTS.get(k))  # noqa: E731
    Fz = max(Fz, 0.0)
    p = g("INFLPRES") if press is None else press
    if clip:
        alpha = min(max(alpha, g("ALPMIN")), g("ALPMAX"))
        gamma = min(max(gamma, g("CAMMIN")), g("CAMMAX"))
        Fz = min(max(Fz, 0.0), g("FZMAX"))
        p = min(max(p, g("PRESMIN")), g("PRESMAX"))
        kappa = min(max(kappa, g("KPUMIN")), g("KPUMAX"))
    Fz0p = g("LFZO") * g("FNOMIN")
    dfz = (Fz - Fz0p) / Fz0p
    dpi = (p - g("NOMPRES")) / g("NOMPRES")
    LMUY = g("LMUY")
    Kya = (g("PKY1") * Fz0p * (1 + g("PPY1") * dpi) * (1 - g("PKY3") * abs(gamma))
           * math.sin(g("PKY4") * math.atan((Fz / Fz0p) / ((g("PKY2") + g("PKY5") * gamma**2)
                                                        * (1 + g("PPY2") * dpi)))) * g("LKY"))
    SVyg = Fz * (g("PVY3") + g("PVY4") * dfz) * gamma * g("LKYC") * LMUY
    if mf52:
        SHy = (g("PHY1") + g("PHY2") * dfz) * g("LHY") + g("PHY3") * gamma * g("LKYC")
    else:
        Kyg0 = Fz * (g("PKY6") + g("PKY7") * dfz) * (1 + g("PPY5") * dpi) * g("LKYC")
        SHy = ((g("PHY1") + g("PHY2") * dfz) * g("LHY")
               + (Kyg0 * gamma - SVyg) / (Kya + EPS * _sgn(Kya)))
    SVy = Fz * (g("PVY1") + g("PVY2") * dfz) * g("LVY") * LMUY + SVyg
    alphay = alpha + SHy
    Cy = g("PCY1") * g("LCY")
    muy = ((g("PDY1") + g("PDY2") * dfz) * (1 + g("PPY3") * dpi + g("PPY4") * dpi**2)
           * (1 - g("PDY3") * gamma**2) * LMUY)
    Dy = muy * Fz
    Ey = min((g("PEY1") + g("PEY2") * dfz)
             * (1 + g("PEY5") * gamma**2 - (g("PEY3") + g("PEY4") * gamma) * _sgn(alphay))
             * g("LEY"), 1.0)
    By = Kya / (Cy * Dy + EPS * _sgn(Dy))
    Fy0 = Dy * math.sin(Cy * math.atan(By * alphay - Ey * (By * alphay - math.atan(By * alphay))))
    Fy0 += SVy
    if Fz == 0:
        muy = 0.0
    DVyk = muy * Fz * (g("RVY1") + g("RVY2") * dfz + g("RVY3") * gamma) * math.cos(
        math.atan(g("RVY4") * alpha))
    SVyk = DVyk * math.sin(g("RVY5") * math.atan(g("RVY6") * kappa)) * g("LVYKA")
    SHyk = g("RHY1") + g("RHY2") * dfz
    Eyk = min(g("REY1") + g("REY2") * dfz, 1.0)
    Byk = ((g("RBY1") + g("RBY4") * gamma**2) * math.cos(math.atan(g("RBY2") * (alpha - g("RBY3"))))
           * g("LYKA"))
    ks = kappa + SHyk
    Gyk0 = math.cos(g("RCY1") * math.atan(Byk * SHyk - Eyk * (Byk * SHyk - math.atan(Byk * SHyk))))
    Gyk = math.cos(g("RCY1") * math.atan(Byk * ks - Eyk * (Byk * ks - math.atan(Byk * ks)))) / Gyk0
    return Gyk * Fy0 + SVyk


REF_FILES = ["MagicFormula61_Parameters.tir", "MagicFormula62_Parameters.tir",
             "MagicFormula52_Parameters.tir", "tvd3_appendix3.tir",
             "Generic_Pac02Tire.tir"]


@pytest.mark.parametrize("name", REF_FILES)
@pytest.mark.parametrize("clip", [False, True])
def test_fy_agrees_with_mfeval_equations(name, clip):
    tf = read_tir(data(name))
    tire = MagicFormula.from_tir(tf, limits="clip" if clip else "none")
    P = {k: v for k, v in tf.params.items() if isinstance(v, float)}
    fz0 = tire.nominal_load_N
    loads = fz0 * np.array([0.25, 0.5, 1.0, 1.5, 2.0])
    slips = np.radians(np.linspace(-15, 15, 13))
    cambers = np.radians([-5.0, -2.0, 0.0, 3.0, 5.0])
    for kappa in (0.0, 0.05, -0.1):
        A, G, F = np.meshgrid(slips, cambers, loads, indexing="ij")
        got = tire.lateral_force(A, G, F, longitudinal_slip=kappa)
        ref = np.vectorize(lambda a, g, f, k=kappa: mfeval_fy(P, tire.is_mf52, f, k, a, g,
                                                              clip=clip))(A, G, F)
        np.testing.assert_allclose(got, ref, rtol=1e-6, atol=1e-9 * fz0)


def test_fy_with_pressure_agrees_with_mfeval_equations():
    tf = read_tir(data("MagicFormula61_Parameters.tir"))
    tire = MagicFormula.from_tir(tf)
    P = {k: v for k, v in tf.params.items() if isinstance(v, float)}
    for press in (1.8e5, 2.6e5, 3.2e5):
        for a in np.radians([-8.0, 2.0, 12.0]):
            got = tire.lateral_force(a, 0.03, 5000.0, longitudinal_slip=0.02, pressure=press)
            np.testing.assert_allclose(got, mfeval_fy(P, False, 5000.0, 0.02, a, 0.03, press),
                                       rtol=1e-6)


def test_hand_calc_fy_at_zero_slip_mf61():
    """alpha = gamma = 0, Fz = FNOMIN, p = NOMPRES: dfz = dpi = 0, so SHy = PHY1*LHY,
    SVy = FNOMIN*PVY1*LVY*LMUY and Fy = Dy sin(Cy atan(By SHy - Ey(By SHy - atan(By SHy)))) + SVy
    with Dy = PDY1*LMUY*FNOMIN, Kya = PKY1*FNOMIN*sin(PKY4 atan(1/PKY2))*LKY."""
    tf = read_tir(data("MagicFormula61_Parameters.tir"))
    p = tf.params
    tire = MagicFormula.from_tir(tf)
    fz = p["FNOMIN"]
    assert p["LFZO"] == 1.0
    shy = p["PHY1"] * p["LHY"]
    svy = fz * p["PVY1"] * p["LVY"] * p["LMUY"]
    dy = p["PDY1"] * p["LMUY"] * fz
    cy = p["PCY1"] * p["LCY"]
    kya = p["PKY1"] * fz * math.sin(p["PKY4"] * math.atan(1.0 / p["PKY2"])) * p["LKY"]
    by = kya / (cy * dy + 1e-6)
    ey = p["PEY1"] * (1 - p["PEY3"] * (1 if shy >= 0 else -1)) * p["LEY"]
    x = by * shy
    expected = dy * math.sin(cy * math.atan(x - ey * (x - math.atan(x)))) + svy
    got = tire.lateral_force(0.0, 0.0, fz, pressure=p["NOMPRES"])
    assert got == pytest.approx(expected, rel=1e-12)
    assert abs(got) > 1.0  # the file's conicity/ply-steer terms show


@pytest.mark.parametrize("name", EXAMPLE_NAMES)
def test_hand_calc_kya_and_peak_examples(name):
    """Symmetric example sets at FNOMIN, gamma = 0, dpi = 0:
    dFy/dalpha = PKY1*FNOMIN*sin(PKY4*atan(1/PKY2)) (the eps guard changes it by < 1e-9)
    and the peak |Fy| = PDY1*FNOMIN (Cy > 1 so the sine reaches 1)."""
    tf = read_tir(EXAMPLE_TIRES / name)
    p = tf.params
    tire = MagicFormula.from_tir(tf)
    fz = p["FNOMIN"]
    kya = p["PKY1"] * fz * math.sin(p["PKY4"] * math.atan(1 / p["PKY2"]))
    assert float(tire.cornering_stiffness(fz)) == pytest.approx(kya, rel=1e-9)
    assert float(tire.peak_lateral_force(fz)) == pytest.approx(p["PDY1"] * fz, rel=1e-5)
    assert p["PDY2"] < 0 and p["PHY1"] == 0 and p["PVY1"] == 0


def test_mf52_uses_literal_kya_formula():
    tf = read_tir(data("MagicFormula52_Parameters.tir"))
    p = {**MF_DEFAULTS, **{k: v for k, v in tf.params.items() if isinstance(v, float)}}
    tire = MagicFormula.from_tir(tf)
    fz = 0.8 * p["FNOMIN"]
    fz0 = p["FNOMIN"] * p["LFZO"]
    kya = p["PKY1"] * fz0 * math.sin(2 * math.atan(fz / (p["PKY2"] * fz0))) * p["LKY"]
    # with PHY/PVY terms the slope at alpha = 0 is Kya times the shape-function slope at SHy;
    # strip them to compare with Kya alone
    q = {**p, "PHY1": 0.0, "PHY2": 0.0, "PVY1": 0.0, "PVY2": 0.0}
    sym = MagicFormula(q, "5.2")
    assert float(sym.cornering_stiffness(fz)) == pytest.approx(kya, rel=1e-9)
    assert tire.mf_version == "5.2"


def test_scalar_path_identical_to_array_path():
    tire = MagicFormula.from_tir(data("MagicFormula61_Parameters.tir"))
    rng = np.random.default_rng(1)
    for _ in range(5000):
        a, g, fz = rng.uniform(-0.3, 0.3), rng.uniform(-0.1, 0.1), rng.uniform(0, 13000)
        k = float(rng.choice([0.0, rng.uniform(-0.2, 0.2)]))
        s = tire.lateral_force(a, g, fz, longitudinal_slip=k)
        v = tire.lateral_force(np.array([a]), g, fz, longitudinal_slip=k)[0]
        assert s == v


def test_range_reporting_and_clipping():
    f = data("MagicFormula61_Parameters.tir")
    free = MagicFormula.from_tir(f)
    clip = MagicFormula.from_tir(f, limits="clip")
    lim = free.range_limits
    assert free.out_of_range(0.0, 0.0, free.nominal_load_N) == []
    msgs = free.out_of_range(lim["ALPMAX"] + 0.1, lim["CAMMIN"] - 0.05, lim["FZMAX"] * 1.2, 2.0)
    assert len(msgs) == 4
    assert any("ALPMIN/ALPMAX" in m for m in msgs) and any("FZMIN/FZMAX" in m for m in msgs)
    assert "points" in free.out_of_range(np.array([0.0, 2.0]), 0.0, 4000.0)[0]
    big = lim["CAMMAX"] + 0.1
    assert clip.lateral_force(0.05, big, 5000.0) == clip.lateral_force(0.05, lim["CAMMAX"], 5000.0)
    assert free.lateral_force(0.05, big, 5000.0) != clip.lateral_force(0.05, big, 5000.0)
    fzmax = lim["FZMAX"]
    assert clip.lateral_force(0.05, 0.0, 2 * fzmax) == clip.lateral_force(0.05, 0.0, fzmax)
    for t in (free, clip):  # negative load -> zero force (MFeval)
        assert t.lateral_force(0.05, 0.02, -500.0) == 0.0
        assert t.lateral_force(np.array([0.05]), 0.02, -500.0)[0] == 0.0


def test_alpha_star_option():
    f = data("tvd3_appendix3.tir")
    t0 = MagicFormula.from_tir(f)
    t1 = MagicFormula.from_tir(f, alpha_star=True)
    a, g = 0.2, 0.05
    assert t1.lateral_force(a, g, 4000.0) == pytest.approx(
        t0.lateral_force(math.tan(a), math.sin(g), 4000.0), rel=1e-12)


def test_mz_and_fx_signs_and_magnitudes():
    t = MagicFormula.from_tir(EXAMPLE_TIRES / "gt_slick.tir")
    fz = t.nominal_load_N
    assert t.aligning_moment(2 * D, 0.0, fz) > 0  # ISO: restoring moment for alpha > 0
    assert t.aligning_moment(-2 * D, 0.0, fz) < 0
    fx = t.longitudinal_force(0.0, 0.0, fz, longitudinal_slip=np.array([-0.1, 0.0, 0.1]))
    assert fx[0] < 0 and fx[1] == pytest.approx(0.0, abs=1e-9) and fx[2] > 0
    assert np.max(np.abs(fx)) <= 1.05 * t.params["PDX1"] * fz
    # combined slip reduces Fy
    assert abs(t.lateral_force(4 * D, 0.0, fz, longitudinal_slip=0.1)) < abs(
        t.lateral_force(4 * D, 0.0, fz))


def test_bad_constructor_arguments():
    with pytest.raises(ValueError):
        MagicFormula({}, "7.0")
    with pytest.raises(ValueError):
        MagicFormula({}, "6.1", limits="maybe")


_TIRES = {}


def _tire(name):
    if name not in _TIRES:
        path = EXAMPLE_TIRES / name if name in EXAMPLE_NAMES else data(name)
        _TIRES[name] = MagicFormula.from_tir(path)
    return _TIRES[name]


@settings(max_examples=150, deadline=None)
@given(name=st.sampled_from([*EXAMPLE_NAMES, "MagicFormula61_Parameters.tir",
                             "MagicFormula52_Parameters.tir"]),
       a=st.floats(-1.5, 1.5), g=st.floats(-0.1, 0.1), s=st.floats(0.0, 2.5),
       k=st.floats(-0.3, 0.3), pf=st.floats(0.6, 1.4))
def test_finite_outputs_for_in_range_inputs(name, a, g, s, k, pf):
    t = _tire(name)
    fz = s * t.nominal_load_N
    f = t.forces(a, g, fz, longitudinal_slip=k, pressure=pf * t.nominal_pressure_Pa)
    assert np.isfinite(f.fy) and np.isfinite(f.fx) and np.isfinite(f.mz)
    assert np.isfinite(t.cornering_stiffness(fz, g))
