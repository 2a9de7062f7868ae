"""Fx and Mz (MF 6.1/6.2) against a scalar transcription of MFeval's Solver, in both of its
slip modes: the default (alpha, gamma as given) and the alpha*/gamma* mode
(alpha* = tan(alpha), gamma* = sin(gamma), Pacejka 2012 eqs. 4.E3-4.E4).

The transcription follows MFeval's calculateBasic, calculateFx0, calculateFx, calculateFy0,
calculateFy, calculateMz0 and calculateMz (steady state, Vx = LONGVL > 0, no turn slip, no
limit checks), written here independently of ``fourdof.tire.magic_formula``. Where MFeval
departs from the book it is followed, as MFeval documents: Bt (QBZ4, QBZ5), Dt (QDZ3, QDZ4)
and the Fx arm s (SSZ3, SSZ4) are the paper's A58, A60 and A56 in the inclination gamma
itself, not gamma*; Fx0's PDX3 term uses gamma; alpha' comes from Vsy = tan(alpha) Vx; the
trail is multiplied by LFZO; Gyk of Fy' takes gamma*. These are the points where the
alpha*/gamma* aligning moment differed before (1.6e-2 relative on the MF 6.1 file).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from tire_paths import EXAMPLE_TIRES, data

from fourdof.tire import MagicFormula
from fourdof.tire.tir import MF_DEFAULTS

EPS = 1e-6


def _sgn(x: float) -> float:
    return 1.0 if x >= 0.0 else -1.0


def mfeval_fx_mz(P: dict, Fz: float, kappa: float, alpha: float, gamma: float,
                 press: float, star: bool) -> tuple[float, float]:
    def g(k):
        return float(P.get(k, MF_DEFAULTS.get(k)))

    # calculateBasic
    Vcx = g("LONGVL")
    Vsy = math.tan(alpha) * abs(Vcx)
    Vc = math.hypot(Vcx, Vsy)
    alpha_p = math.acos(max(-1.0, min(1.0, Vcx / (Vc + EPS))))
    a_s, g_s = (math.tan(alpha), math.sin(gamma)) if star else (alpha, gamma)
    Fz0 = g("FNOMIN")
    Fz0p = g("LFZO") * Fz0
    dfz = (Fz - Fz0p) / Fz0p
    dpi = (press - g("NOMPRES")) / g("NOMPRES")
    LMUY, LMUX = g("LMUY"), g("LMUX")  # LMUV = 0: the starred and primed factors equal these

    def fy0(gs):
        Kya = (g("PKY1") * Fz0p * (1 + g("PPY1") * dpi) * (1 - g("PKY3") * abs(gs))
               * math.sin(g("PKY4") * math.atan((Fz / Fz0p) / ((g("PKY2") + g("PKY5") * gs**2)
                                                              * (1 + g("PPY2") * dpi))))
               * g("LKY"))
        SVyg = Fz * (g("PVY3") + g("PVY4") * dfz) * gs * g("LKYC") * LMUY
        Kyg0 = Fz * (g("PKY6") + g("PKY7") * dfz) * (1 + g("PPY5") * dpi) * g("LKYC")
        SHy = (g("PHY1") + g("PHY2") * dfz) * g("LHY") + (Kyg0 * gs - SVyg) / (Kya + EPS * _sgn(Kya))
        SVy = Fz * (g("PVY1") + g("PVY2") * dfz) * g("LVY") * LMUY + SVyg
        ay = a_s + SHy
        Cy = g("PCY1") * g("LCY")
        muy = ((g("PDY1") + g("PDY2") * dfz) * (1 + g("PPY3") * dpi + g("PPY4") * dpi**2)
               * (1 - g("PDY3") * gs**2) * LMUY)
        Dy = muy * Fz
        Ey = min(1.0, (g("PEY1") + g("PEY2") * dfz)
                 * (1 + g("PEY5") * gs**2 - (g("PEY3") + g("PEY4") * gs) * _sgn(ay)) * g("LEY"))
        By = Kya / (Cy * Dy + EPS * _sgn(Dy))
        F = Dy * math.sin(Cy * math.atan(By * ay - Ey * (By * ay - math.atan(By * ay)))) + SVy
        return F, muy, Kya, SHy, SVy, By, Cy

    def gyk(muy):  # calculateFy with alpha*, gamma* (MFeval passes starVar for Fy' too)
        DVyk = (muy * Fz * (g("RVY1") + g("RVY2") * dfz + g("RVY3") * g_s)
                * math.cos(math.atan(g("RVY4") * a_s)))
        SVyk = DVyk * math.sin(g("RVY5") * math.atan(g("RVY6") * kappa)) * g("LVYKA")
        SHyk = g("RHY1") + g("RHY2") * dfz
        Eyk = min(1.0, g("REY1") + g("REY2") * dfz)
        Byk = ((g("RBY1") + g("RBY4") * g_s**2) * math.cos(math.atan(g("RBY2") * (a_s - g("RBY3"))))
               * g("LYKA"))
        ks = kappa + SHyk
        G0 = math.cos(g("RCY1") * math.atan(Byk * SHyk - Eyk * (Byk * SHyk - math.atan(Byk * SHyk))))
        G = math.cos(g("RCY1") * math.atan(Byk * ks - Eyk * (Byk * ks - math.atan(Byk * ks)))) / G0
        return G, SVyk

    # calculateFx0 (PDX3 with gamma) and calculateFx (Bxa with gamma*, alpha*)
    Cx = g("PCX1") * g("LCX")
    mux = ((g("PDX1") + g("PDX2") * dfz) * (1 + g("PPX3") * dpi + g("PPX4") * dpi**2)
           * (1 - g("PDX3") * gamma**2) * LMUX)
    Dx = mux * Fz
    Kxk = (Fz * (g("PKX1") + g("PKX2") * dfz) * math.exp(g("PKX3") * dfz)
           * (1 + g("PPX1") * dpi + g("PPX2") * dpi**2) * g("LKX"))
    Bx = Kxk / (Cx * Dx + EPS * _sgn(Dx))
    SHx = (g("PHX1") + g("PHX2") * dfz) * g("LHX")
    SVx = Fz * (g("PVX1") + g("PVX2") * dfz) * g("LVX") * LMUX
    kx = kappa + SHx
    Ex = min(1.0, (g("PEX1") + g("PEX2") * dfz + g("PEX3") * dfz**2)
             * (1 - g("PEX4") * _sgn(kx)) * g("LEX"))
    Fx0 = Dx * math.sin(Cx * math.atan(Bx * kx - Ex * (Bx * kx - math.atan(Bx * kx)))) + SVx
    Exa = min(1.0, g("REX1") + g("REX2") * dfz)
    SHxa = g("RHX1")
    Bxa = (g("RBX1") + g("RBX3") * g_s**2) * math.cos(math.atan(g("RBX2") * kappa)) * g("LXAL")
    al = a_s + SHxa
    Gxa0 = math.cos(g("RCX1") * math.atan(Bxa * SHxa - Exa * (Bxa * SHxa - math.atan(Bxa * SHxa))))
    Gxa = math.cos(g("RCX1") * math.atan(Bxa * al - Exa * (Bxa * al - math.atan(Bxa * al)))) / Gxa0
    Fx = Gxa * Fx0

    # calculateFy
    Fy0, muy, Kya, SHy, SVy, By, Cy = fy0(g_s)
    G, SVyk = gyk(muy)
    Fy = G * Fy0 + SVyk

    # calculateMz0 (the parts calculateMz uses) and calculateMz
    R0 = g("UNLOADED_RADIUS")
    Kya_p = Kya + EPS * _sgn(Kya)
    alphar = a_s + SHy + SVy / Kya_p
    SHt = g("QHZ1") + g("QHZ2") * dfz + (g("QHZ3") + g("QHZ4") * dfz) * g_s
    alphat = a_s + SHt
    Dt = ((g("QDZ1") + g("QDZ2") * dfz) * (1 - g("PPZ1") * dpi)
          * (1 + g("QDZ3") * gamma + g("QDZ4") * gamma**2) * Fz * (R0 / Fz0p) * g("LTR"))
    Bt = ((g("QBZ1") + g("QBZ2") * dfz + g("QBZ3") * dfz**2)
          * (1 + g("QBZ4") * gamma + g("QBZ5") * abs(gamma)) * g("LKY") / LMUY)
    Ct = g("QCZ1")
    Et = min(1.0, (g("QEZ1") + g("QEZ2") * dfz + g("QEZ3") * dfz**2)
             * (1 + (g("QEZ4") + g("QEZ5") * g_s) * (2 / math.pi) * math.atan(Bt * Ct * alphat)))
    Dr = (Fz * R0 * ((g("QDZ6") + g("QDZ7") * dfz) * g("LRES")
                     + ((g("QDZ8") + g("QDZ9") * dfz) * (1 + g("PPZ2") * dpi)
                        + (g("QDZ10") + g("QDZ11") * dfz) * abs(g_s)) * g_s * g("LKZC"))
          * LMUY * math.cos(a_s))
    Br = g("QBZ9") * g("LKY") / LMUY + g("QBZ10") * By * Cy
    r2 = (Kxk / Kya_p) ** 2 * kappa**2
    ar_eq = math.atan(math.sqrt(math.tan(alphar) ** 2 + r2)) * _sgn(alphar)
    at_eq = math.atan(math.sqrt(math.tan(alphat) ** 2 + r2)) * _sgn(alphat)
    s = R0 * (g("SSZ1") + g("SSZ2") * (Fy / Fz0) + (g("SSZ3") + g("SSZ4") * dfz) * gamma) * g("LS")
    Mzr = Dr * math.cos(math.atan(Br * ar_eq))
    Fy0_0, muy_0, *_ = fy0(0.0)
    G_0, _ = gyk(muy_0)
    t = (Dt * math.cos(Ct * math.atan(Bt * at_eq - Et * (Bt * at_eq - math.atan(Bt * at_eq))))
         * math.cos(alpha_p) * g("LFZO"))
    return Fx, -t * (G_0 * Fy0_0) + Mzr + s * Fx


FILES = [data("MagicFormula61_Parameters.tir"), data("MagicFormula62_Parameters.tir"),
         data("tvd3_appendix3.tir"), EXAMPLE_TIRES / "gt_slick.tir"]


@pytest.mark.parametrize("star", [False, True], ids=["alpha", "alpha_star"])
@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_fx_and_mz_agree_with_mfeval_in_both_slip_modes(path, star):
    tire = MagicFormula.from_tir(path, alpha_star=star)
    P = tire.params
    fz0 = tire.nominal_load_N
    worst_fx = worst_mz = 0.0
    for f in (0.4, 1.0, 1.7):
        for a_deg in (-12.0, -4.0, -0.5, 0.7, 3.0, 9.0):
            for g_deg in (-4.0, 0.0, 2.5):
                for kappa in (0.0, 0.04, -0.08):
                    for pf in (0.85, 1.0, 1.2):
                        a, g, fz = math.radians(a_deg), math.radians(g_deg), f * fz0
                        p = pf * P["NOMPRES"]
                        fx_ref, mz_ref = mfeval_fx_mz(P, fz, kappa, a, g, p, star)
                        fx = float(tire.longitudinal_force(a, g, fz, longitudinal_slip=kappa,
                                                           pressure=p))
                        mz = float(tire.aligning_moment(a, g, fz, longitudinal_slip=kappa,
                                                        pressure=p))
                        worst_fx = max(worst_fx, abs(fx - fx_ref) / max(abs(fx_ref), 1e-3 * fz0))
                        worst_mz = max(worst_mz, abs(mz - mz_ref)
                                       / max(abs(mz_ref), 1e-4 * fz0 * tire.unloaded_radius_m))
    assert worst_fx < 1e-9 and worst_mz < 1e-9, (worst_fx, worst_mz)


def test_alpha_star_mode_changes_mz_where_the_raw_inclination_enters():
    """The two modes are not the same formula: with a non-zero camber the alpha*/gamma* Mz
    differs from the alpha/gamma Mz at tan(alpha), sin(gamma) (Bt, Dt and s see gamma, and
    alpha' sees alpha), so a plain substitution would not reproduce MFeval."""
    path = data("MagicFormula61_Parameters.tir")
    t0 = MagicFormula.from_tir(path)
    t1 = MagicFormula.from_tir(path, alpha_star=True)
    a, g, fz = 0.12, 0.06, 5000.0
    sub = float(t0.aligning_moment(math.tan(a), math.sin(g), fz, longitudinal_slip=0.03))
    star = float(t1.aligning_moment(a, g, fz, longitudinal_slip=0.03))
    assert abs(star - sub) > 1e-4 * abs(sub)
    # while Fy is the plain substitution (MFeval's Fy uses only the starred values)
    assert t1.lateral_force(a, g, fz, longitudinal_slip=0.03) == pytest.approx(
        t0.lateral_force(math.tan(a), math.sin(g), fz, longitudinal_slip=0.03), rel=1e-12)
    assert np.isfinite(star)
