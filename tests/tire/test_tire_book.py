"""MF 6.1 pure lateral force against the equations as printed (Pacejka, Tire and Vehicle
Dynamics, 3rd ed., 2012, eqs. 4.E19-4.E30 with the pressure terms of section 4.3.2), written
here line by line and independently of ``fourdof.tire``; turn slip off (zeta = 1), alpha* =
alpha, gamma* = gamma (MF-Tyre's default), the small-number guard epsilon = 1e-6 as mfeval.
"""

import math

import pytest
from tire_paths import EXAMPLE_TIRES, data

from fourdof.tire import MagicFormula

EPS = 1e-6


def book_fy0(P, alpha, gamma, fz, p=None):
    def g(k, d=0.0):
        return float(P.get(k, d))

    def lam(k):
        return g(k, 1.0)

    fz0p = g("FNOMIN") * lam("LFZO")  # 4.E1
    dfz = (fz - fz0p) / fz0p  # 4.E2a
    p = g("INFLPRES") if p is None else p
    dpi = (p - g("NOMPRES")) / g("NOMPRES")  # 4.E2b
    lmuy = lam("LMUY")
    Kya = (g("PKY1") * fz0p * (1 + g("PPY1") * dpi) * (1 - g("PKY3") * abs(gamma))
           * math.sin(g("PKY4") * math.atan(fz / fz0p / ((g("PKY2") + g("PKY5") * gamma**2)
                                                            * (1 + g("PPY2") * dpi))))
           * lam("LKY"))  # 4.E25
    SVyg = fz * (g("PVY3") + g("PVY4") * dfz) * gamma * lam("LKYC") * lmuy  # 4.E28
    Kyg0 = fz * (g("PKY6") + g("PKY7") * dfz) * (1 + g("PPY5") * dpi) * lam("LKYC")  # 4.E30
    SHy = (g("PHY1") + g("PHY2") * dfz) * lam("LHY") + (Kyg0 * gamma - SVyg) / (
        Kya + EPS * math.copysign(1.0, Kya))  # 4.E27
    SVy = fz * (g("PVY1") + g("PVY2") * dfz) * lam("LVY") * lmuy + SVyg  # 4.E29
    ay = alpha + SHy  # 4.E20
    muy = ((g("PDY1") + g("PDY2") * dfz) * (1 + g("PPY3") * dpi + g("PPY4") * dpi**2)
           * (1 - g("PDY3") * gamma**2) * lmuy)  # 4.E23
    Dy = muy * fz  # 4.E22
    Cy = g("PCY1") * lam("LCY")  # 4.E21
    Ey = min(1.0, (g("PEY1") + g("PEY2") * dfz)
             * (1 + g("PEY5") * gamma**2 - (g("PEY3") + g("PEY4") * gamma)
                * (1.0 if ay >= 0 else -1.0)) * lam("LEY"))  # 4.E24
    By = Kya / (Cy * Dy + EPS * math.copysign(1.0, Cy * Dy))  # 4.E26
    return Dy * math.sin(Cy * math.atan(By * ay - Ey * (By * ay - math.atan(By * ay)))) + SVy


@pytest.mark.parametrize("path", [
    "MagicFormula61_Parameters.tir", "tvd3_appendix3.tir", "MagicFormula62_Parameters.tir",
    EXAMPLE_TIRES / "gt_slick.tir", EXAMPLE_TIRES / "ff_front_treaded.tir"])
def test_mf61_pure_lateral_force_equals_the_printed_equations(path):
    p = path if not isinstance(path, str) else data(path)
    tire = MagicFormula.from_tir(p)
    P = {k.upper(): v for k, v in tire.params.items()}
    fnom = float(P["FNOMIN"])
    worst = 0.0
    for f in (0.25, 0.6, 1.0, 1.5, 2.0):
        fz = f * fnom
        for a_deg in (-15, -6, -1, 0, 0.5, 3, 8, 15):
            for g_deg in (-5, 0, 2.5, 5):
                a, g = math.radians(a_deg), math.radians(g_deg)
                ref = book_fy0(P, a, g, fz)
                got = float(tire.lateral_force(a, g, fz))
                worst = max(worst, abs(got - ref) / max(abs(ref), 1e-3 * fnom))
    assert worst < 1e-9
