"""The compiled Fy0 kernel (fourdof.tire.mf_kernel): one compiled version per kernel, and the
scalar path, the array path and the solver's corner call give the same numbers bit for bit
(the equations themselves are checked against MFeval and the book in test_tire_mf.py and
test_tire_book.py)."""

from __future__ import annotations

import numpy as np
import pytest
from tire_paths import EXAMPLE_NAMES, EXAMPLE_TIRES, data

from fourdof.tire import MagicFormula, mf_kernel

FILES = [data("MagicFormula61_Parameters.tir"), data("MagicFormula62_Parameters.tir"),
         data("MagicFormula52_Parameters.tir"), data("Generic_Pac02Tire.tir")] + [
    EXAMPLE_TIRES / n for n in EXAMPLE_NAMES]


def _points(tire, n=40, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-0.3, 0.3, n)
    g = rng.uniform(-0.1, 0.1, n)
    fz = rng.uniform(-0.2, 2.5, n) * tire.nominal_load_N  # some negative: taken as 0
    return a, g, fz


def test_each_kernel_has_one_compiled_version():
    for k in (mf_kernel.fy0_point, mf_kernel.fy0_terms, mf_kernel.fy0_corners):
        assert len(k.signatures) == 1


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_scalar_array_and_corner_calls_agree_exactly(path):
    tire = MagicFormula.from_tir(path)
    a, g, fz = _points(tire)
    p = None if tire.is_mf52 else 0.9 * tire.inflation_pressure_Pa
    arr = tire.lateral_force(a, g, fz, pressure=p)
    sc = np.array([tire.lateral_force(float(x), float(y), float(z), pressure=p)
                   for x, y, z in zip(a, g, fz, strict=True)])
    assert np.array_equal(arr, sc)
    # the corner call: (B, 4), corners 1 and 3 mounted mirrored
    A, G, Z = (x.reshape(-1, 4) for x in (a, g, fz))
    idx = np.arange(4)
    sign = np.array([1.0, -1.0, 1.0, -1.0])
    out = np.full(A.shape, np.nan)
    tire.lateral_force_corners([p] * 4)(idx, sign, A, G, Z, out)
    ref = sign * tire.lateral_force(sign * A, sign * G, Z, pressure=p)
    assert np.array_equal(out, ref)
    # per setup (a stack): 2 setups of 5 rows, each its own pressures at the four corners
    if not tire.is_mf52:
        ps = tire.inflation_pressure_Pa * np.array([[0.9, 1.0, 1.1, 0.95], [1.05, 0.85, 1.0, 1.2]])
        out = np.full(A.shape, np.nan)
        tire.lateral_force_corners(ps)(idx, sign, A, G, Z, out)
        for b in range(A.shape[0]):
            want = [sign[j] * tire.lateral_force(float(sign[j] * A[b, j]), float(sign[j] * G[b, j]),
                                                 float(Z[b, j]), pressure=float(ps[b // 5, j]))
                    for j in range(4)]
            assert np.array_equal(out[b], want)


def test_read_only_inputs_are_taken():
    tire = MagicFormula.from_tir(EXAMPLE_TIRES / "gt_slick.tir")
    a, g, fz = _points(tire, 8)
    ref = tire.lateral_force(a, g, fz)
    for x in (a, g, fz):
        x.flags.writeable = False
    assert np.array_equal(tire.lateral_force(a, g, fz), ref)


def test_no_corner_call_where_inputs_are_clipped_or_starred():
    path = EXAMPLE_TIRES / "gt_slick.tir"
    assert MagicFormula.from_tir(path, limits="clip").lateral_force_corners([None]) is None
    assert MagicFormula.from_tir(path, alpha_star=True).lateral_force_corners([None]) is None


def test_corner_call_reuses_only_rows_that_repeat_their_first():
    """A corner whose inputs in a row equal the first row's takes its force: the numbers are
    the scalar path's, row by row, with some corners repeated and some not."""
    tire = MagicFormula.from_tir(EXAMPLE_TIRES / "gt_slick.tir")
    a, g, fz = (x.reshape(-1, 4)[:3].copy() for x in _points(tire, 12, seed=3))
    for x in (a, g, fz):
        x[1, :2] = x[0, :2]  # row 1 repeats row 0 at corners 0, 1
    fz[2] = fz[0]  # row 2: same loads, other angles
    out = np.empty(a.shape)
    tire.lateral_force_corners([None] * 4)(np.arange(4), np.ones(4), a, g, fz, out)
    want = [[tire.lateral_force(float(a[b, k]), float(g[b, k]), float(fz[b, k]))
             for k in range(4)] for b in range(3)]
    np.testing.assert_array_equal(out, want)



@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_a_nan_load_gives_nan_on_the_scalar_path_as_on_the_array_path(path):
    # a NaN load is never a silent zero force; a negative load is no load on both paths
    tire = MagicFormula.from_tir(path)
    one = np.ones(1)
    assert np.isnan(tire.lateral_force(0.05, 0.0, float("nan")))
    assert np.isnan(tire.lateral_force(0.05 * one, 0.0 * one, np.nan * one)[0])
    assert float(tire.lateral_force(0.05, 0.0, -10.0)) == float(
        tire.lateral_force(0.05 * one, 0.0 * one, -10.0 * one)[0]) == 0.0
