"""Compiled pure lateral force Fy0 of the Magic Formula (numba, cached).

The one copy of the pure-lateral-slip equations (Pacejka 2012, 4.E19-4.E30, MF 5.2 where
different; MFeval's guards, see ``fourdof.tire.magic_formula``): the scalar path, the array
path, the combined-slip force, the aligning moment and the cornering stiffness all take
Fy0 and its terms from here.

The coefficients go in as one float64 array laid out as ``COEFFS`` (``coefficients``,
prepared once per tyre); the inputs are alpha (or alpha*) [rad], gamma (or gamma*) [rad],
Fz >= 0 [N] and dpi = (p - NOMPRES) / NOMPRES [-] (0 for MF 5.2). The arithmetic is that
of the equations as written, operation by operation (no fast-math, no contraction), and
a zero denominator gives inf/nan as numpy does (``error_model="numpy"``).

The kernels are compiled once (``cache=True``: later processes load them from disk) for
exactly the signatures below, so a scalar and an array call run the same machine code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

EPS = 1e-6
"""MFeval's small number (Pacejka eq. 4.E6a) guarding denominators."""

#: the coefficient array's layout: IS52 is 1.0 for MF 5.2, Fz0p = LFZO FNOMIN [N]
COEFFS = ("IS52", "Fz0p", "LGAY", "LKY", "LKYC", "LMUY", "LHY", "LVY", "LCY", "LEY",
          "PKY1", "PKY2", "PKY3", "PKY4", "PKY5", "PKY6", "PKY7",
          "PPY1", "PPY2", "PPY3", "PPY4", "PPY5",
          "PVY1", "PVY2", "PVY3", "PVY4", "PHY1", "PHY2", "PHY3", "PCY1",
          "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5")
(IS52, FZ0P, LGAY, LKY, LKYC, LMUY, LHY, LVY, LCY, LEY,
 PKY1, PKY2, PKY3, PKY4, PKY5, PKY6, PKY7,
 PPY1, PPY2, PPY3, PPY4, PPY5,
 PVY1, PVY2, PVY3, PVY4, PHY1, PHY2, PHY3, PCY1,
 PDY1, PDY2, PDY3, PEY1, PEY2, PEY3, PEY4, PEY5) = range(len(COEFFS))

#: the terms ``fy0_terms`` writes, row by row (g: the inclination as it enters, LGAY-scaled
#: for MF 5.2)
TERMS = ("Fy0", "muy", "g", "Kya", "SHy", "SVy", "By", "Cy", "Dy", "Ey")

#: read-only C-contiguous 1-D float64 (a writable array converts to it; a broadcast view is it)
_R1 = types.Array(types.float64, 1, "C", readonly=True)
_R2 = types.Array(types.float64, 2, "C", readonly=True)
_I1 = types.Array(types.int64, 1, "C", readonly=True)
_F2 = types.float64[:, ::1]
_F8 = types.float64


def coefficients(c, is_mf52: bool) -> np.ndarray:
    """The kernel's coefficient array from an attribute bag ``c`` (``Fz0p`` set)."""
    vals = {"IS52": 1.0 if is_mf52 else 0.0}
    return np.array([vals[k] if k in vals else float(getattr(c, k)) for k in COEFFS])


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _sgn(x):  # pragma: no cover - compiled
    """sign(x) with sign(0) = +1 (MFeval); -1 for nan, as numpy.where(x >= 0, 1, -1)."""
    return 1.0 if x >= 0.0 else -1.0


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _min1(x):  # pragma: no cover - compiled
    """numpy.minimum(x, 1.0) (nan stays nan)."""
    return 1.0 if x > 1.0 else x


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _fy0(c, a, g, fz, dpi):  # pragma: no cover - compiled
    """Fy0 and its terms (``TERMS``) at one point."""
    Fz0p = c[FZ0P]
    dfz = (fz - Fz0p) / Fz0p
    if c[IS52] != 0.0:
        g = g * c[LGAY]
        Kya = (c[PKY1] * Fz0p * (1.0 - c[PKY3] * abs(g))
               * math.sin(2.0 * math.atan(fz / (c[PKY2] * Fz0p))) * c[LKY])
        SVyg = fz * (c[PVY3] + c[PVY4] * dfz) * g * c[LKYC] * c[LMUY]
        SHy = (c[PHY1] + c[PHY2] * dfz) * c[LHY] + c[PHY3] * g * c[LKYC]
    else:
        Kya = (c[PKY1] * Fz0p * (1.0 + c[PPY1] * dpi) * (1.0 - c[PKY3] * abs(g))
               * math.sin(c[PKY4] * math.atan((fz / Fz0p)
                                              / ((c[PKY2] + c[PKY5] * g * g)
                                                 * (1.0 + c[PPY2] * dpi))))
               * c[LKY])
        SVyg = fz * (c[PVY3] + c[PVY4] * dfz) * g * c[LKYC] * c[LMUY]
        Kyg0 = fz * (c[PKY6] + c[PKY7] * dfz) * (1.0 + c[PPY5] * dpi) * c[LKYC]
        SHy = ((c[PHY1] + c[PHY2] * dfz) * c[LHY]
               + (Kyg0 * g - SVyg) / (Kya + EPS * _sgn(Kya)))
    SVy = fz * (c[PVY1] + c[PVY2] * dfz) * c[LVY] * c[LMUY] + SVyg
    ay = a + SHy
    Cy = c[PCY1] * c[LCY]
    muy = ((c[PDY1] + c[PDY2] * dfz) * (1.0 + c[PPY3] * dpi + c[PPY4] * dpi * dpi)
           * (1.0 - c[PDY3] * g * g) * c[LMUY])
    Dy = muy * fz
    Ey = ((c[PEY1] + c[PEY2] * dfz)
          * (1.0 + c[PEY5] * g * g - (c[PEY3] + c[PEY4] * g) * _sgn(ay)) * c[LEY])
    Ey = _min1(Ey)
    By = Kya / (Cy * Dy + EPS * _sgn(Dy))
    Bay = By * ay
    Fy0 = Dy * math.sin(Cy * math.atan(Bay - Ey * (Bay - math.atan(Bay)))) + SVy
    return Fy0, muy, g, Kya, SHy, SVy, By, Cy, Dy, Ey


@njit(types.UniTuple(_F8, 3)(_R1, _F8, _F8, _F8, _F8), cache=True, nogil=True,
      error_model="numpy")
def fy0_point(c, a, g, fz, dpi):  # pragma: no cover - compiled
    """(Fy0 [N], muy [-], g [rad]) at one point: the scalar path's call."""
    t = _fy0(c, a, g, fz, dpi)
    return t[0], t[1], t[2]


@njit(types.void(_R1, _R1, _R1, _R1, _R1, _F2), cache=True, nogil=True,
      error_model="numpy")
def fy0_terms(c, a, g, fz, dpi, out):  # pragma: no cover - compiled
    """out[r, i] = term r of ``TERMS`` at point i, for the first out.shape[0] terms."""
    rows = out.shape[0]
    for i in range(a.shape[0]):
        t = _fy0(c, a[i], g[i], fz[i], dpi[i])
        for r in range(rows):
            out[r, i] = t[r]


@njit(types.void(_R1, _R2, _I1, _R1, _R2, _R2, _R2, _F2), cache=True, nogil=True,
      error_model="numpy")
def fy0_corners(c, dpi, idx, sign, alpha, gamma, fz, out):  # pragma: no cover - compiled
    """The corners ``idx`` of (B, 4) inputs that share one tyre: out[b, i] = s Fy0(s alpha,
    s gamma, max(Fz, 0), dpi) with i = idx[j], s = sign[j] (-1: mounted mirrored), for every
    row b; ``dpi`` (P, J) per setup and corner j, row b reading setup b // (B // P) (one
    setup: P = 1); the inputs as the scalar path prepares them (no clipping, no alpha*).

    A corner whose inputs in row b are those of the first row of its setup (a Jacobian's
    perturbation that does not reach it) takes that row's force: the same numbers."""
    g = alpha.shape[0] // dpi.shape[0]
    for b in range(alpha.shape[0]):
        p = b // g
        b0 = p * g
        for j in range(idx.shape[0]):
            i = idx[j]
            if (b != b0 and alpha[b, i] == alpha[b0, i] and gamma[b, i] == gamma[b0, i]
                    and fz[b, i] == fz[b0, i]):
                out[b, i] = out[b0, i]
                continue
            s = sign[j]
            f = fz[b, i]
            out[b, i] = s * _fy0(c, s * alpha[b, i], s * gamma[b, i], f if f > 0.0 else 0.0,
                                 dpi[p, j])[0]
