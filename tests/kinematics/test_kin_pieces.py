"""The compiled piecewise-polynomial kernels (fourdof.kinematics.pieces) against scipy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from fourdof.kinematics import pieces
from fourdof.kinematics.base import roll_centre_from_lines
from fourdof.kinematics.steer import GridSpline

RNG = np.random.default_rng(7)
S = np.linspace(-0.04, 0.05, 10)
R = np.linspace(-0.03, 0.03, 7)


def _travel_spline(m: int = 3) -> CubicSpline:
    return CubicSpline(S, RNG.normal(size=(S.size, m)))


def test_travel_layout_is_the_spline_inside_and_beyond_its_ends():
    cs = _travel_spline()
    lay = pieces.travel_layout(np.moveaxis(cs.c, 0, 1))
    s = np.concatenate([RNG.uniform(S[0], S[-1], 50), S, [S[0] - 0.01, S[-1] + 0.02]])
    out = np.empty((s.size, 1, 3))
    assert pieces.evaluate_pieces(lay, S, pieces.NO_RACK, s.reshape(-1, 1), np.zeros(1), np.inf,
                                  out) == -1
    np.testing.assert_allclose(out[:, 0], cs(s), rtol=0, atol=1e-13)
    # with a tolerance, the first point beyond the nodes is reported
    assert pieces.evaluate_pieces(lay, S, pieces.NO_RACK, s.reshape(-1, 1), np.zeros(1), 1e-9,
                                  out) == 50 + S.size


def test_grid_is_the_tensor_product_spline():
    vals = RNG.normal(size=(S.size, R.size, 2))
    g = GridSpline(S, R, vals)
    s, r = RNG.uniform(S[0], S[-1], 20), RNG.uniform(R[0], R[-1], 20)
    got = g(s, r)
    for a in range(s.size):  # spline in rack at each travel node, then in travel
        at_r = CubicSpline(R, vals, axis=1)(r[a])  # (n_s, 2)
        np.testing.assert_allclose(got[a], CubicSpline(S, at_r)(s[a]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(g(S[:, None], R[None, :]), vals, rtol=0, atol=1e-12)


def test_laid_in_channel_is_the_travel_curve_at_every_rack_and_the_rest_unchanged():
    vals = RNG.normal(size=(S.size, R.size, 3))
    g = GridSpline(S, R, vals)
    quartic = np.moveaxis(_travel_spline().antiderivative().c, 0, 1)  # (cells, 5, 3)
    s, r = RNG.uniform(S[0], S[-1], 30), RNG.uniform(R[0], R[-1], 30)
    before = g(s, r)
    g.lay_in(quartic, [1])
    after = g(s, r)
    assert g.c.shape[3] == 5
    np.testing.assert_array_equal(after[:, [0, 2]], before[:, [0, 2]])
    travel = np.empty((s.size, 1, 3))
    pieces.evaluate_pieces(pieces.travel_layout(quartic), S, pieces.NO_RACK, s.reshape(-1, 1),
                           np.zeros(1), np.inf, travel)
    np.testing.assert_array_equal(after[:, 1], travel[:, 0, 1])


def test_invert_pieces_reaches_rounding_on_a_monotone_cubic():
    f = CubicSpline(R, np.sin(8.0 * R) + 2.0 * R)
    fwd = np.stack([f.c.T, np.pad(f.derivative().c.T, ((0, 0), (1, 0)))], -1)  # value, slope
    y = f(R)
    inv = CubicSpline(y, R)
    d = RNG.uniform(y[0], y[-1], 40)
    out = np.empty(d.size)
    args = (pieces.travel_layout(inv.c.T[:, :, None]), y,
            pieces.travel_layout(fwd), R)
    assert pieces.invert_pieces(*args, d, y[0], y[-1], 3, out) == -1
    np.testing.assert_allclose(f(out), d, rtol=0, atol=1e-15)
    assert pieces.invert_pieces(*args, np.array([0.0, y[-1] + 1.0]), y[0], y[-1], 3, out) == 1


def test_roll_centre_from_lines_intersection_and_parallel_lines():
    yl, yr = np.array([0.75, 0.75]), np.array([-0.75, -0.75])
    tl, tr = np.array([0.1, 0.2]), np.array([-0.1, 0.2])
    z, y, par = roll_centre_from_lines(yl, tl, yr, tr)
    assert par.dtype == bool and list(par) == [False, True]
    assert z[0] == pytest.approx(0.1 * (0.0 - 0.75)) and y[0] == pytest.approx(0.0, abs=1e-15)
    assert z[1] == pytest.approx(0.5 * (0.2 * -0.75 + 0.2 * 0.75)) and y[1] == 0.0
    z0, _y0, par0 = roll_centre_from_lines(0.75, 0.1, -0.75, -0.1)  # scalars: 0-d arrays
    assert np.shape(z0) == () and not bool(par0)


@pytest.mark.parametrize("kernel", ["evaluate_pieces", "axle_pieces", "finish_axle",
                                    "invert_pieces", "roll_centres", "steered_axle_pieces",
                                    "solid_axle"])
def test_each_kernel_is_one_compiled_signature(kernel):
    """Scalars and batches of any leading shape go through the same machine code."""
    assert len(getattr(pieces, kernel).signatures) == 1


def test_a_group_copies_only_points_equal_to_its_first():
    """``axle_pieces`` with a group: a corner whose travel (and the rack) equal those of the
    first point of its group takes that point's channels, every other is evaluated; the
    numbers are those without the group, bit for bit."""
    vals = RNG.normal(size=(S.size, R.size, 8))
    g = GridSpline(S, R, vals)
    c = np.ascontiguousarray(np.concatenate([g.c, g.c[..., ::-1]]))
    base = RNG.uniform(S[0], S[-1], (2, 2))  # two groups' first points
    s = np.repeat(base, 4, axis=0)
    s[[1, 5], 0] += 1e-7  # the left corner perturbed
    s[[2, 6], 1] -= 1e-7  # the right corner perturbed
    r = np.repeat(RNG.uniform(R[0], R[-1], 2), 4)
    r[3] += 1e-7  # the rack perturbed: both corners
    shift = RNG.normal(size=(2, 2))
    outs = []
    for group in (0, 4):
        v, h, y = np.empty((8, 2, 8)), np.empty(8), np.empty(8)
        assert pieces.axle_pieces(c, g.s, g.r, s, r, 1e-9, shift, v, h, y, group) == -1
        outs.append((v, h, y))
    for a, b in zip(outs[0], outs[1], strict=True):
        np.testing.assert_array_equal(a, b)
