"""Compiled evaluation of the kinematics block's piecewise polynomials (numba, cached).

Every smooth curve of the block is one layout of coefficients, ``c`` of shape
(K, NI, NJ, P, Q, M): K polynomial sets (the two corners of an axle, or one), NI cells in
wheel travel ``s`` x NJ cells in rack travel ``r``, degree P - 1 in ``s`` and Q - 1 in ``r``
(highest degree first, local coordinates ``t = s - s_i``, ``u = r - r_j``), M channels. A
travel-only table is the layout with NJ = Q = 1; the steer grid's tensor-product bicubic has
P = Q = 4 (P = 5 where a corner's travel-only quartic channels are laid into it).

Each value is Horner in ``u`` for each power of ``t``, then Horner in ``t``, which is the
arithmetic of a piecewise polynomial evaluated channel by channel (a zero-padded leading
coefficient adds exact zeros), so the tables' values are those of their splines.

The kernels are compiled once (``cache=True``: later processes load them from disk) for
exactly the signatures below, so a scalar and a batch call run the same machine code;
callers pass C-contiguous float64 arrays (``flat``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: parallel force lines: |tan_left - tan_right| below this [-]
PARALLEL_TOL = 1e-9

_C6 = "float64[:, :, :, :, :, ::1]"
_F1, _F2, _F3 = "float64[::1]", "float64[:, ::1]", "float64[:, :, ::1]"


@njit(cache=True, nogil=True, inline="always")
def _cell(nodes, x):  # pragma: no cover - compiled
    """numpy.searchsorted(nodes[1:-1], x, side="right"): the cell of x, ends extrapolating."""
    lo, hi = 0, nodes.shape[0] - 2
    while lo < hi:
        mid = (lo + hi) >> 1
        if x < nodes[mid + 1]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(cache=True, nogil=True, inline="always")
def _piece(c, k, i, j, t, u, m):  # pragma: no cover - compiled
    """Channel m of set k in cell (i, j) at local coordinates (t, u)."""
    v = 0.0
    for p in range(c.shape[3]):
        w = c[k, i, j, p, 0, m]
        for q in range(1, c.shape[4]):
            w = w * u + c[k, i, j, p, q, m]
        v = w if p == 0 else v * t + w
    return v


@njit(cache=True, nogil=True, inline="always")
def _pieces(c, s_nodes, r_nodes, s, r, tol, out, group):  # pragma: no cover - compiled
    """``evaluate_pieces``; with ``group`` > 0 a set whose (travel, rack) at point a are those
    of the first point of its group (a // group * group) copies that point's channels."""
    n, K = s.shape[0], s.shape[1]
    P, Q, M = c.shape[3], c.shape[4], c.shape[5]
    s_lo, s_hi = s_nodes[0] - tol, s_nodes[s_nodes.shape[0] - 1] + tol
    r_lo, r_hi = r_nodes[0] - tol, r_nodes[r_nodes.shape[0] - 1] + tol
    one_r = r.shape[0] == 1
    for a in range(n):
        ra = r[0] if one_r else r[a]
        if ra < r_lo or ra > r_hi:
            return a
        b0 = a // group * group if group > 0 else a
        same_r = b0 != a and (one_r or r[b0] == ra)
        j = _cell(r_nodes, ra)
        u = ra - r_nodes[j]
        for k in range(K):
            sa = s[a, k]
            if sa < s_lo or sa > s_hi:
                return a
            v = out[a, k]
            if same_r and s[b0, k] == sa:  # a perturbation that does not reach this set
                for m in range(M):
                    v[m] = out[b0, k, m]
                continue
            i = _cell(s_nodes, sa)
            t = sa - s_nodes[i]
            cc = c[k, i, j]
            for p in range(P):
                if Q == 4:  # the steer grid's cubic in rack, unrolled
                    for m in range(M):
                        w = ((cc[p, 0, m] * u + cc[p, 1, m]) * u + cc[p, 2, m]) * u + cc[p, 3, m]
                        v[m] = w if p == 0 else v[m] * t + w
                else:
                    for m in range(M):
                        w = cc[p, 0, m]
                        for q in range(1, Q):
                            w = w * u + cc[p, q, m]
                        v[m] = w if p == 0 else v[m] * t + w
    return -1


@njit(f"int64({_C6}, {_F1}, {_F1}, {_F2}, {_F1}, float64, {_F3})", cache=True, nogil=True)
def evaluate_pieces(c, s_nodes, r_nodes, s, r, tol, out):  # pragma: no cover - compiled
    """out[a, k, :] = every channel of set k at (s[a, k], r[a]) (r of length 1: shared).

    Returns -1, or the first point a with a travel or rack beyond the nodes by more than
    ``tol`` (out is then incomplete); tol = inf evaluates anywhere (end pieces extrapolate).
    The arithmetic is ``_piece``'s, channel by channel (here with the channels innermost).
    """
    return _pieces(c, s_nodes, r_nodes, s, r, tol, out, 0)


@njit(cache=True, nogil=True, inline="always")
def _roll_centre(y_left, tan_left, y_right, tan_right, tol):  # pragma: no cover - compiled
    """(height, lateral position, parallel flag) of the force lines z = tan (y - y_cp).

    Where the lines are parallel (|tan_left - tan_right| < tol) the height is where the
    mean line crosses the centreline and the lateral position is 0."""
    den = tan_left - tan_right
    if abs(den) < tol:
        return 0.5 * (tan_left * (0.0 - y_left) + tan_right * (0.0 - y_right)), 0.0, 1.0
    y = (tan_left * y_left - tan_right * y_right) / den
    return tan_left * (y - y_left), y, 0.0


@njit(f"void({_F1}, {_F1}, {_F1}, {_F1}, float64, {_F1}, {_F1}, {_F1})", cache=True,
      nogil=True)
def roll_centres(yl, tl, yr, tr, tol, z, y, par):  # pragma: no cover - compiled
    """The force lines' intersections point by point (see ``_roll_centre``)."""
    for a in range(yl.shape[0]):
        z[a], y[a], par[a] = _roll_centre(yl[a], tl[a], yr[a], tr[a], tol)


@njit(f"void({_F2}, {_F3}, {_F1}, {_F1})", cache=True, nogil=True)
def finish_axle(shift, v, h, y):  # pragma: no cover - compiled
    """An independent axle's packed channels v (n, 2, 8), in place: ``shift`` (2, 2) added to
    each corner's camber and steer (the static shims); and the roll centre (h, y) from the
    contact patches and force lines (channels 2 and 3)."""
    for a in range(v.shape[0]):
        for k in range(2):
            v[a, k, 0] += shift[k, 0]
            v[a, k, 1] += shift[k, 1]
        h[a], y[a], _par = _roll_centre(v[a, 0, 2], v[a, 0, 3], v[a, 1, 2], v[a, 1, 3],
                                        PARALLEL_TOL)


@njit(f"int64({_C6}, {_F1}, {_F1}, {_F2}, {_F1}, float64, {_F2}, {_F3}, {_F1}, {_F1}, int64)",
      cache=True, nogil=True)
def axle_pieces(c, s_nodes, r_nodes, s, r, tol, shift, out, h, y, group):  # pragma: no cover
    """``evaluate_pieces`` for both corners of an axle (K = 2, M = 8), then ``finish_axle``,
    in one call. Returns as ``evaluate_pieces``. With ``group`` > 0 a corner whose travel and
    rack at point a are those of the first point of its group (a // group * group: the
    point a Jacobian's perturbations are taken about) copies that point's channels (the
    same numbers)."""
    bad = _pieces(c, s_nodes, r_nodes, s, r, tol, out, group)
    if bad >= 0:
        return bad
    finish_axle(shift, out, h, y)
    return -1


@njit(cache=True, nogil=True, inline="always")
def _invert(c_inv, x_inv, c_fwd, x_fwd, d, lo, hi, n_iter, out, group):  # pragma: no cover
    """``invert_pieces``; with ``group`` > 0 an angle equal to the first of its group's
    (a // group * group) takes that one's rack travel."""
    for a in range(d.shape[0]):
        da = d[a]
        if da < lo or da > hi:
            return a
        b0 = a // group * group if group > 0 else a
        if b0 != a and d[b0] == da:
            out[a] = out[b0]
            continue
        i = _cell(x_inv, da)
        x = _piece(c_inv, 0, i, 0, da - x_inv[i], 0.0, 0)
        for _ in range(n_iter):
            j = _cell(x_fwd, x)
            t = x - x_fwd[j]
            x = x - (_piece(c_fwd, 0, j, 0, t, 0.0, 0) - da) / _piece(c_fwd, 0, j, 0, t, 0.0, 1)
        out[a] = x
    return -1


@njit(f"int64({_C6}, {_F1}, {_C6}, {_F1}, {_F1}, float64, float64, int64, {_F1})",
      cache=True, nogil=True)
def invert_pieces(c_inv, x_inv, c_fwd, x_fwd, d, lo, hi, n_iter, out):  # pragma: no cover
    """out[a] = the x at which the 1-D piecewise cubic ``c_fwd`` (channel 0: value,
    channel 1: its slope) equals d[a]: start at the inverse spline ``c_inv``, then
    ``n_iter`` Newton steps. Returns -1, or the first a with d[a] outside [lo, hi]."""
    return _invert(c_inv, x_inv, c_fwd, x_fwd, d, lo, hi, n_iter, out, 0)


@njit(f"int64({_C6}, {_F1}, {_C6}, {_F1}, {_F1}, float64, float64, int64, {_C6}, {_F1}, "
      f"{_F1}, {_F2}, float64, {_F2}, {_F1}, {_F3}, {_F1}, {_F1}, int64)", cache=True,
      nogil=True)
def steered_axle_pieces(c_inv, x_inv, c_fwd, x_fwd, d, lo, hi, n_iter, c, s_nodes, r_nodes,
                        s, tol, shift, r, out, h, y, group):  # pragma: no cover - compiled
    """A steered axle at road-wheel angles d[a]: the rack travel r[a] of ``invert_pieces``
    (its first eight arguments), then ``axle_pieces`` at (s[a], r[a]) (the rest, ``group``
    as there, for both), in one call. Returns -1; -2 - a for the first angle d[a] outside
    [lo, hi]; or, as ``axle_pieces``, the first a with a travel or rack beyond the grid."""
    bad = _invert(c_inv, x_inv, c_fwd, x_fwd, d, lo, hi, n_iter, r, group)
    if bad >= 0:
        return -2 - bad
    return axle_pieces(c, s_nodes, r_nodes, s, r, tol, shift, out, h, y, group)


#: ``solid_axle``'s parameter vector: the names of its entries, in order
SOLID_PARAMS = ("t", "half", "c0_l", "c0_r", "steer0_l", "steer0_r", "kappa", "sb_l", "sb_r",
                "ir_l", "ir_r", "jl0", "jl1", "bar_ir", "sbb_l", "sbb_r", "jbl0", "jbl1",
                "watts", "watts_on_axle", "h_watts", "h_body", "h_axle", "y_a", "y_b",
                "lo", "hi")


@njit(f"int64({_F1}, {_F1}, {_F1}, float64, {_F3}, float64[:, :, :, ::1], {_F2})",
      cache=True, nogil=True)
def solid_axle(p, sl, sr, tol, v, mats, hz):  # pragma: no cover - compiled
    """A solid axle (:mod:`fourdof.kinematics.solid_axle`, whose docstring gives the
    equations) at wheel travels (sl[a], sr[a]) [m]: corner channels v (n, 2, 10), spring
    and bar Jacobians and jacking matrix mats (3, n, 2, 2), (roll-centre height, locating
    link slope) hz (n, 2). ``p`` holds ``SOLID_PARAMS``. Returns -1, or the first a with
    sl[a] (then n + a with sr[a]) outside [lo - tol, hi + tol] (nothing is written then)."""
    n = sl.shape[0]
    lo, hi = p[25] - tol, p[26] + tol
    for a in range(n):
        if not (sl[a] >= lo and sl[a] <= hi):
            return a
    for a in range(n):
        if not (sr[a] >= lo and sr[a] <= hi):
            return n + a
    t, half, kappa, bar_ir = p[0], p[1], p[6], p[13]
    for a in range(n):
        z = 0.5 * (sl[a] + sr[a])
        psi = (sl[a] - sr[a]) / t
        if p[18] != 0.0:  # Watt's link: the centre pivot, on the axle or the body
            h = p[20] + (z if p[19] != 0.0 else 0.0)
            h, tan = h + 0.0 * psi, 0.0 * h
        else:  # Panhard bar: its axle end moves with the axle
            y_a = p[23]
            z_b = p[21] + 0.0 * z
            z_ax = p[22] + z + y_a * psi
            tan = (z_b - z_ax) / (p[24] - y_a)
            h = z_ax + tan * (0.0 - y_a)
        for k in range(2):
            sgn = 1.0 if k == 0 else -1.0
            w = v[a, k]
            w[0] = p[2 + k] - sgn * psi  # camber: the wheels stay square to the axle
            w[1] = p[4 + k] + kappa * psi  # roll steer
            w[2] = sgn * half
            w[3] = -sgn * h / half
            w[4] = p[9 + k] * (z + p[7 + k] * psi)
            w[5] = p[9 + k] * p[11]
            w[6] = bar_ir * (z + p[14 + k] * psi)
            w[7] = bar_ir * p[16]
            w[8] = 0.0
            w[9] = h
        m = mats[0, a]
        m[0, 0], m[0, 1] = p[9] * p[11], p[9] * p[12]
        m[1, 0], m[1, 1] = p[10] * p[12], p[10] * p[11]
        m = mats[1, a]
        m[0, 0], m[0, 1] = bar_ir * p[16], bar_ir * p[17]
        m[1, 0], m[1, 1] = bar_ir * p[17], bar_ir * p[16]
        m = mats[2, a]
        m[0, 0] = m[0, 1] = -h / t + 0.5 * tan
        m[1, 0] = m[1, 1] = h / t + 0.5 * tan
        hz[a, 0], hz[a, 1] = h + 0.0, tan
    return -1


def group_of(shape: tuple[int, ...]) -> int:
    """The axle kernels' ``group`` for points of ``shape``: the last axis (the rows of one
    operating point's Jacobian batch, or of one setup in a stack), whose first point the
    others are compared with; 0 (none) for a single point."""
    return shape[-1] if shape else 0


def flat(a, shape: tuple[int, ...]) -> np.ndarray:
    """``a`` broadcast to ``shape`` as a new C-contiguous float64 array, raveled."""
    out = np.empty(shape)
    out[...] = a
    return out.reshape(-1)


def travel_layout(c: np.ndarray) -> np.ndarray:
    """A travel-only piecewise polynomial's coefficients (NI, P, M) as the layout (1, NI, 1, P, 1, M)."""
    return np.ascontiguousarray(np.asarray(c, float)[None, :, None, :, None, :])


#: rack nodes of a travel-only layout (one cell over every rack travel)
NO_RACK = np.array([-np.inf, np.inf])
