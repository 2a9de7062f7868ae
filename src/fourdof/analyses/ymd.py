"""Yaw moment diagram (Milliken moment method) at constant speed.

A grid of body slip beta and road-wheel steer delta is solved with
``fourdof.solver.solve_batch``: at every point steer and slip are held, the
yaw balance is released, and the lateral acceleration, body heave/roll and
the four wheel loads (so the load, roll and kinematics blocks) are solved.
The yaw moment that remains is normalised as

    C_N = ΣMz / (W L)      (W = m g the weight [N], L the wheelbase [m])

and plotted against the lateral acceleration ay = V r [g] (path-normal).
Start and continuation: the grid is first solved from the bicycle estimate (a
short pass: every point that converges from it does so in a few iterations).
That estimate takes the lateral acceleration of the tyre forces at zero yaw
rate; at low speed the yaw rate r = ay/V turns each wheel's slip angle by
x·ay/V^2, with x from the origin on the front axle (body slip is the slip
there), so x = -L at the rear: 4.6 deg per g on a Formula Ford at 16.7 m/s.
The estimate can then be far from the force balance and the Newton stalls in
the saturated tyres (the diagnosis of issue 19); and where the rear force
grows faster with ay than m ay (C_r L / V^2 > m) a point's force balance can
have more than one root. Sign changes of C_N between neighbours on different
roots (a fold) are not trim points. Points that fail restart from the
*force-balance start*: the lateral acceleration that closes ΣFy = m ay cos β
with the yaw-rate term included, at static loads (a bracketed regula falsi in
ay, vectorised), then the roll block's closed-form loads and attitude at that
ay. A point whose Newton converged onto a state with a wheel load at or below
zero is not restarted: it balances with a wheel lifted (past the limit), and a
restart only finds that again. Points that still fail are retried from a converged neighbour's state.
A point that fails all of these is kept as NaN with ``converged`` False (never
dropped or filled), with its physical cause in ``failure_causes`` (a wheel
load reaching zero: the car cannot hold that slip and steer; or no lateral
acceleration balancing the tyre forces).

* iso-steer lines: constant delta, beta varying; iso-slip lines: constant beta.
* trim line: ΣMz = 0. On every iso-steer line each sign change of C_N between
  two converged neighbours is refined by a secant iteration in beta (batched).
* stability derivative dC_N/dbeta [1/deg] (at constant delta and V, ay free,
  along the iso-steer line) and control derivative dC_N/ddelta [1/deg] (at
  constant beta and V) by central differences (0.05 deg) at trim points at a
  few lateral accelerations. ISO 8855 signs: dC_N/dbeta > 0 is a restoring
  (directionally stable) moment; dC_N/ddelta > 0 for front steer.
* limit balance: the diagram's maximum lateral acceleration (left turns) and
  C_N there: C_N < 0 is a moment out of the turn (limit understeer: the car
  cannot be yawed further at its maximum ay), C_N > 0 limit oversteer; and the
  maximum lateral acceleration reached on the trim line (the trim limit).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..conventions import CORNERS, G0
from ..errors import InputError
from ..solver.assembly import get_assembly
from ..solver.core import ArrayPoint
from ..solver.options import SolveOptions
from ..solver.state import STATE
from ..sweep_ranges import YMD_POINTS, check_count, parse_span
from .progress import Progress, make_progress

DEG = math.pi / 180.0
H_DERIV_DEG = 0.05
#: Newton iterations of the first pass from the bicycle estimate: on the example cars at 16.7
#: and 40 m/s every grid point that converges from that estimate needs at most 8
FIRST_PASS_ITERATIONS = 12
#: Newton iterations of a first chunk, then of each further chunk (a point whose scaled residual
#: does not at least halve over a chunk is stopped there: a stalled start)
FIRST_CHUNK = 4
CHUNK = 2
#: the force-balance start's bracket in ay [g]: ±2 g, doubled up to this many times
BRACKET_START_G = 2.0
BRACKET_DOUBLINGS = 5
#: the force-balance start's regula falsi: iterations and tolerance on |ΣFy - m ay cos β| / W
START_ITERATIONS = 40
START_TOLERANCE = 1e-6
#: the trim refinement's secant ends a crossing whose slip moved less than this [rad] (1e-7 deg)
TRIM_SLIP_STEP_RAD = 1e-7 * DEG
#: two neighbouring grid points whose solutions differ by more than this [g] when one is
#: continued from the other lie on different roots of the force balance (a fold)
FOLD_JUMP_G = 0.01
CAUSE_WHEEL_LIFT = ("a wheel load reaches zero (wheel lift): the car cannot hold this body slip "
                    "and steer at this speed")
CAUSE_NO_BALANCE = (f"no lateral acceleration within ±{BRACKET_START_G * 2 ** BRACKET_DOUBLINGS:g} g "
                    "balances the tyre forces")
CAUSE_STALLED = ("not converged from the bicycle estimate, the force-balance start or a converged "
                 "neighbour, with every wheel loaded (no physical cause found)")


@dataclass
class YMDResult:
    """The diagram: grids indexed [i_slip, j_steer] (NaN where a point failed)."""

    vehicle: str
    speed_m_s: float
    weight_N: float
    wheelbase_m: float
    slip_deg: np.ndarray
    steer_deg: np.ndarray
    ay_g: np.ndarray
    yaw_moment_N_m: np.ndarray
    C_N: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    max_scaled_residual: np.ndarray
    states: np.ndarray
    trim: dict[str, np.ndarray]
    derivatives: list[dict[str, float]]
    limit: dict[str, Any]
    settings: dict[str, Any] = field(default_factory=dict)
    wall_time_s: float = 0.0
    #: [i_slip, j_steer] -> the physical cause of a point that did not converge
    failure_causes: dict[tuple[int, int], str] = field(default_factory=dict)

    @property
    def n_failed(self) -> int:
        return int((~self.converged).sum())

    def failures(self) -> list[dict[str, Any]]:
        """The failed points: body slip and steer [deg] and the cause of each."""
        return [{"body_slip_deg": float(self.slip_deg[i]), "steer_deg": float(self.steer_deg[j]),
                 "cause": self.failure_causes.get((int(i), int(j)), CAUSE_STALLED)}
                for i, j in np.argwhere(~self.converged)]

    def cause_counts(self) -> dict[str, int]:
        """How many failed points each cause has."""
        out: dict[str, int] = {}
        for f in self.failures():
            out[f["cause"]] = out.get(f["cause"], 0) + 1
        return out

    def to_pandas(self):
        import pandas as pd

        B, D = np.meshgrid(self.slip_deg, self.steer_deg, indexing="ij")
        st = self.states
        cols = {
            "body_slip_deg": B.ravel(), "steer_deg": D.ravel(),
            "speed_m_s": np.full(B.size, self.speed_m_s),
            "lateral_acceleration_g": self.ay_g.ravel(),
            "lateral_acceleration_m_s2": self.ay_g.ravel() * G0,
            "yaw_moment_N_m": self.yaw_moment_N_m.ravel(),
            "yaw_moment_coefficient": self.C_N.ravel(),
            "converged": self.converged.ravel(),
            "iterations": self.iterations.ravel(),
            "max_scaled_residual": self.max_scaled_residual.ravel(),
            "roll_front_deg": st[..., STATE.roll_front].ravel() / DEG,
            "roll_rear_deg": st[..., STATE.roll_rear].ravel() / DEG,
        }
        loads = st[..., STATE.loads]
        for k, c in enumerate(CORNERS):
            cols[f"{c}_normal_load_N"] = loads[..., k].ravel()
        return pd.DataFrame(cols)

    def to_dict(self) -> dict[str, Any]:
        def lst(a):
            return [[None if not np.isfinite(x) else float(x) for x in row] for row in a]

        return {
            "vehicle": self.vehicle, "speed_m_s": self.speed_m_s,
            "normalisation": "C_N = sum Mz / (W L)", "weight_N": self.weight_N,
            "wheelbase_m": self.wheelbase_m,
            "body_slip_deg": self.slip_deg.tolist(), "steer_deg": self.steer_deg.tolist(),
            "lateral_acceleration_g": lst(self.ay_g), "yaw_moment_coefficient": lst(self.C_N),
            "yaw_moment_N_m": lst(self.yaw_moment_N_m),
            "converged": self.converged.tolist(), "iterations": self.iterations.tolist(),
            "failed_points": self.n_failed, "failures": self.failures(),
            "trim": {k: [float(x) for x in v] for k, v in self.trim.items()},
            "derivatives": [dict(d) for d in self.derivatives],
            "limit": dict(self.limit), "settings": dict(self.settings),
            "wall_time_s": self.wall_time_s,
        }

    def table(self) -> str:
        lim = self.limit
        n = self.converged.size
        lines = [f"{self.vehicle}: yaw moment diagram at {self.speed_m_s:g} m/s, "
                 f"{self.slip_deg.size} slip x {self.steer_deg.size} steer points "
                 f"({n - self.n_failed} converged, {self.n_failed} failed, flagged NaN), "
                 f"{self.wall_time_s:.2f} s",
                 "C_N = ΣMz / (W L); ay = V r [g]"]
        for cause, k in self.cause_counts().items():
            lines.append(f"  {k} failed: {cause}")
        folds = self.settings.get("fold_crossings", 0)
        if folds:
            lines.append(f"  {folds} sign changes of C_N lie across a fold (the neighbours on "
                         "different roots of the force balance): left out of the trim line")
        lines.append("")
        lines.append(f"maximum lateral acceleration {lim['max_ay_g']:.3f} g at slip "
                     f"{lim['max_ay_slip_deg']:.2f} deg, steer {lim['max_ay_steer_deg']:.2f} deg, "
                     f"C_N there {lim['C_N_at_max_ay']:+.4f} ({lim['balance']})")
        if lim.get("trim_max_ay_g") is not None:
            lines.append(f"trim limit (ΣMz = 0): {lim['trim_max_ay_g']:.3f} g at steer "
                         f"{lim['trim_max_ay_steer_deg']:.2f} deg, slip "
                         f"{lim['trim_max_ay_slip_deg']:.2f} deg")
        lines.append("")
        lines.append(f"  {'ay [g]':>8s}{'steer [deg]':>12s}{'slip [deg]':>12s}"
                     f"{'dC_N/dβ [1/deg]':>17s}{'dC_N/dδ [1/deg]':>17s}")
        for d in self.derivatives:
            lines.append(f"  {d['lateral_acceleration_g']:8.3f}{d['steer_deg']:12.3f}"
                         f"{d['body_slip_deg']:12.3f}{d['stability_per_deg']:17.5f}"
                         f"{d['control_per_deg']:17.5f}")
        lines.append("  (ISO 8855: dC_N/dβ > 0 restoring, i.e. directionally stable)")
        tr = self.trim
        if tr["steer_deg"].size:
            lines.append("")
            lines.append("trim line (stable branch marked *)")
            lines.append(f"  {'steer [deg]':>12s}{'slip [deg]':>12s}{'ay [g]':>9s}")
            for s, b, a, st in zip(tr["steer_deg"], tr["body_slip_deg"], tr["lateral_acceleration_g"],
                                   tr["stable"]):
                lines.append(f"  {s:12.3f}{b:12.3f}{a:9.3f} {'*' if st else ''}")
        return "\n".join(lines)

    def plot(self, *, max_lines: int = 21):
        """C_N vs ay with iso-steer, iso-slip and trim lines; returns the figure."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(9, 7))
        ni, nj = self.C_N.shape
        si = max(1, math.ceil(ni / max_lines))
        sj = max(1, math.ceil(nj / max_lines))
        for j in range(0, nj, sj):
            ax.plot(self.ay_g[:, j], self.C_N[:, j], "-", color="C0", lw=0.8)
            k = np.where(np.isfinite(self.C_N[:, j]))[0]
            if k.size:
                ax.annotate(f"δ {self.steer_deg[j]:g}", (self.ay_g[k[-1], j], self.C_N[k[-1], j]),
                            fontsize=6, color="C0")
        for i in range(0, ni, si):
            ax.plot(self.ay_g[i, :], self.C_N[i, :], "-", color="C3", lw=0.8)
            k = np.where(np.isfinite(self.C_N[i, :]))[0]
            if k.size:
                ax.annotate(f"β {self.slip_deg[i]:g}", (self.ay_g[i, k[-1]], self.C_N[i, k[-1]]),
                            fontsize=6, color="C3")
        tr = self.trim
        if tr["steer_deg"].size:
            st = tr["stable"].astype(bool)
            order = np.argsort(tr["steer_deg"][st])
            ax.plot(tr["lateral_acceleration_g"][st][order], np.zeros(order.size), "k-", lw=2.5,
                    label="trim ΣMz = 0 (stable)")
            if (~st).any():
                ax.plot(tr["lateral_acceleration_g"][~st], np.zeros((~st).sum()), "kx",
                        label="trim, unstable")
        lim = self.limit
        ax.plot([lim["max_ay_g"]], [lim["C_N_at_max_ay"]], "ko", mfc="none", ms=10,
                label=f"max ay {lim['max_ay_g']:.3f} g, C_N {lim['C_N_at_max_ay']:+.3f}")
        ax.plot([], [], color="C0", label="iso-steer (δ, deg)")
        ax.plot([], [], color="C3", label="iso-slip (β, deg)")
        ax.axhline(0, color="grey", lw=0.6)
        ax.axvline(0, color="grey", lw=0.6)
        ax.set_xlabel("lateral acceleration ay = V r [g]")
        ax.set_ylabel("yaw moment coefficient C_N = ΣMz / (W L)")
        ax.set_title(f"{self.vehicle}: yaw moment diagram at {self.speed_m_s:g} m/s "
                     f"({self.n_failed} of {self.C_N.size} points failed, not drawn)", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
        fig.tight_layout()
        return fig


def _cn(batch, W: float, L: float) -> np.ndarray:
    return np.where(batch.converged, batch.yaw_moment_N_m / (W * L), np.nan)


def _solve(vehicle, V, delta, beta, options, initial=None, initial_ay=None,
           max_iterations: int = 40):
    from ..solver.independent_points import solve_batch

    return solve_batch(vehicle, V, delta, beta, options=options, initial=initial,
                       initial_ay=initial_ay, max_iterations=max_iterations)


def force_balance_start(vehicle, V: float, delta, beta, options=None):
    """Start states for moment-method points whose yaw balance is released.

    For each point (steer ``delta`` and body slip ``beta`` [rad], speed ``V`` [m/s]) the
    lateral acceleration ay [m/s^2] that closes the lateral force balance
    ΣFy_vehicle(ay) = m ay cos β is found at static loads and zero attitude, with the yaw
    rate r = ay/V in every slip angle (a bracketed regula falsi, Illinois variant, in ay);
    then the roll block's closed-form loads, heave and roll at that ay are taken
    (``Assembly.initial_states``). Returns (states (..., STATE.size), ay (...), bracketed
    (...) bool: False where no ay within the bracket closes the balance).
    """
    asm = get_assembly(vehicle, options or SolveOptions())
    d = np.asarray(delta, float)
    shape = d.shape
    N = d.size
    X = np.zeros((N, STATE.size))
    X[:, STATE.steer] = d.ravel()
    X[:, STATE.body_slip] = np.broadcast_to(np.asarray(beta, float), shape).ravel()
    X[:, STATE.loads] = asm.Fz_static
    Vv = np.full(N, float(V))
    W = float(np.max(asm.W))

    def f(a):
        return asm.evaluate(X, ArrayPoint(a, Vv))[:, STATE.lateral_force]

    lo, hi = np.full(N, -BRACKET_START_G * G0), np.full(N, BRACKET_START_G * G0)
    flo, fhi = f(lo), f(hi)
    for _ in range(BRACKET_DOUBLINGS):
        open_ = ~((flo > 0) & (fhi < 0))
        if not open_.any():
            break
        lo, hi = np.where(open_, 2 * lo, lo), np.where(open_, 2 * hi, hi)
        flo, fhi = np.where(open_, f(lo), flo), np.where(open_, f(hi), fhi)
    bracketed = (flo > 0) & (fhi < 0)
    a = np.zeros(N)
    todo = bracketed.copy()
    side = np.zeros(N, int)  # which end the last step replaced (Illinois: halve the stale one)
    for _ in range(START_ITERATIONS):
        if not todo.any():
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            at = (lo * fhi - hi * flo) / (fhi - flo)
        at = np.where(np.isfinite(at), at, 0.5 * (lo + hi))
        fa = f(at)
        a = np.where(todo, at, a)
        pos = fa > 0
        up = todo & pos
        dn = todo & ~pos
        lo, flo = np.where(up, at, lo), np.where(up, fa, flo)
        hi, fhi = np.where(dn, at, hi), np.where(dn, fa, fhi)
        fhi = np.where(up & (side == 1), 0.5 * fhi, fhi)
        flo = np.where(dn & (side == -1), 0.5 * flo, flo)
        side = np.where(up, 1, np.where(dn, -1, side))
        todo &= ~(np.abs(fa) < START_TOLERANCE * W)
    a_safe = np.where(np.abs(a) < 1e-6, 1e-6, a)
    Xs = np.asarray(asm.initial_states(a_safe, Vv, Vv ** 2 / a_safe), float).reshape(N, STATE.size)
    Xs[:, STATE.steer], Xs[:, STATE.body_slip] = X[:, STATE.steer], X[:, STATE.body_slip]
    return Xs.reshape(shape + (STATE.size,)), a.reshape(shape), bracketed.reshape(shape)


_FIELDS = ("lateral_acceleration_m_s2", "yaw_moment_N_m", "max_scaled_residual", "states")


def _iterate(vehicle, V, delta, beta, options, initial=None, initial_ay=None,
             budget: int = 40):
    """Newton (``solve_batch``) on moment-method points in chunks: FIRST_CHUNK iterations, then
    CHUNK at a time for the points whose scaled residual at least halved over the last chunk;
    a point that stalls is stopped (not converged) instead of spending the whole ``budget``,
    and so is one that balances with a wheel lifted (:func:`_lifted`: converged as far as
    Newton goes, flagged not converged by ``solve_batch``).
    The iterates are those of one uninterrupted run (a chunk starts from the last one's state)."""
    d, b = (np.array(x, float) for x in np.broadcast_arrays(delta, beta))
    r = _solve(vehicle, V, d, b, options, initial, initial_ay,
               max_iterations=min(FIRST_CHUNK, budget))
    used = FIRST_CHUNK
    active = ~r.converged & ~_lifted(r)  # (a lifted wheel's balance is not improved on)
    last = r.max_scaled_residual.copy()
    while used < budget and active.any():
        init = SimpleNamespace(states=r.states[active],
                               lateral_acceleration_m_s2=r.lateral_acceleration_m_s2[active])
        r2 = _solve(vehicle, V, d[active], b[active], options, init,
                    max_iterations=min(CHUNK, budget - used))
        used += CHUNK
        for name in _FIELDS:
            getattr(r, name)[active] = getattr(r2, name)
        r.iterations[active] += r2.iterations
        r.converged[active] = r2.converged
        going = ~r2.converged & ~_lifted(r2) & (r2.max_scaled_residual < 0.5 * last[active])
        last[active] = r2.max_scaled_residual
        active[active] = going
    return r


def _lifted(r) -> np.ndarray:
    """The points of batch ``r`` whose Newton converged (scaled residual below the tolerance)
    onto a state with a wheel load at or below zero: the equations balance there with a wheel
    lifted, so the car cannot hold that slip and steer (the cause :data:`CAUSE_WHEEL_LIFT`).
    A restart is spent on them for nothing: on the example cars at 16.7 and 40 m/s none of
    these converges from the force-balance start (518 of them on the minimal car at 40 m/s)."""
    with np.errstate(invalid="ignore"):
        return ((r.max_scaled_residual < r.tolerance)
                & (np.min(r.states[..., STATE.loads], -1) <= 0.0))


def _solve_points(vehicle, V, delta, beta, options, initial=None):
    """Solve moment-method points (any shape): Newton from ``initial`` (a converged nearby
    batch result of the same shape: continuation) or else the bicycle estimate, then the points
    that failed from :func:`force_balance_start`, except those that balance with a wheel
    lifted (:func:`_lifted`: past the limit, a restart cannot help). Returns (the batch result,
    the bracket flags: False where no ay closes the lateral force balance)."""
    r = _iterate(vehicle, V, delta, beta, options, initial, budget=FIRST_PASS_ITERATIONS)
    bracketed = np.ones(r.converged.shape, bool)
    bad = ~r.converged & ~_lifted(r)
    if bad.any():
        d = np.broadcast_to(np.asarray(delta, float), bad.shape)[bad]
        b = np.broadcast_to(np.asarray(beta, float), bad.shape)[bad]
        X0, a0, br = force_balance_start(vehicle, V, d, b, options)
        bracketed[bad] = br
        if br.any():
            r2 = _iterate(vehicle, V, d[br], b[br], options, X0[br], a0[br])
            at = tuple(np.argwhere(bad)[br].T)
            for name in _FIELDS:  # a failed restart's last state, too: its loads tell the cause
                getattr(r, name)[at] = getattr(r2, name)
            r.iterations[at] += r2.iterations
            r.converged[at] = r2.converged
    return r, bracketed


def _merge(res, idx, r, keep_failed: bool = False) -> None:
    """Copy the converged points of batch ``r`` (solved at grid indices ``idx`` (k, 2)) into
    the grid result ``res`` (in place); every attempt's iterations are counted. With
    ``keep_failed`` the failed points' last states are copied too (their loads tell the cause)."""
    ok = r.converged
    cp = np.ones_like(ok) if keep_failed else ok
    for name in ("lateral_acceleration_m_s2", "yaw_moment_N_m", "max_scaled_residual", "states"):
        getattr(res, name)[idx[cp, 0], idx[cp, 1]] = getattr(r, name)[cp]
    res.iterations[idx[:, 0], idx[:, 1]] += r.iterations
    res.converged[idx[ok, 0], idx[ok, 1]] = True


def _failure_causes(res, bracketed) -> dict[tuple[int, int], str]:
    """The physical cause of every grid point that is still not converged."""
    out = {}
    loads = res.states[..., STATE.loads]
    for i, j in np.argwhere(~res.converged):
        if not bracketed[i, j]:
            out[(int(i), int(j))] = CAUSE_NO_BALANCE
        elif np.min(loads[i, j]) <= 0.0:
            out[(int(i), int(j))] = CAUSE_WHEEL_LIFT
        else:
            out[(int(i), int(j))] = CAUSE_STALLED
    return out


def _continue_from_neighbours(vehicle, V, D, B, res, options, max_passes: int = 6) -> None:
    """Retry failed grid points from a converged neighbour's state (in place on ``res`` arrays);
    not those that balance with a wheel lifted (:func:`_lifted`)."""
    conv = res.converged
    for _ in range(max_passes):
        bad = np.argwhere(~conv & ~_lifted(res))
        if bad.size == 0:
            return
        pts, src = [], []
        for i, j in bad:
            for di, dj in ((0, -1), (0, 1), (-1, 0), (1, 0)):
                a, b = i + di, j + dj
                if 0 <= a < conv.shape[0] and 0 <= b < conv.shape[1] and conv[a, b]:
                    pts.append((i, j))
                    src.append((a, b))
                    break
        if not pts:
            return
        pi = np.array(pts)
        si = np.array(src)
        init = SimpleNamespace(states=res.states[si[:, 0], si[:, 1]],
                               lateral_acceleration_m_s2=res.lateral_acceleration_m_s2[si[:, 0],
                                                                                       si[:, 1]])
        r = _iterate(vehicle, V, D[pi[:, 0], pi[:, 1]], B[pi[:, 0], pi[:, 1]], options, init)
        if not r.converged.any():
            return
        _merge(res, pi, r)


def _refine_trim(vehicle, V, delta, b0, b1, c0, c1, options, W, L, n_iter: int = 12,
                 initial=None):
    """Secant in beta on C_N(beta; delta) = 0 for many bracketed crossings at once (a step that
    would leave the bracket is replaced by bisection). Each step solves only the crossings
    still open (not yet |C_N| < 1e-12, not failed: a failed point ends its crossing, and not
    settled: a secant step below TRIM_SLIP_STEP_RAD ends it too, since continued from the
    last solution C_N is only as exact as the Newton tolerance, about 1e-11 on the example
    cars, and the steps after that chase that noise), from
    the crossing's last solution (the first step from ``initial``: the states and ay of a
    converged bracket end, when given). Returns (beta [rad], the final batch of every
    crossing: ``converged``, ``lateral_acceleration_m_s2``, ``yaw_moment_N_m``)."""
    m = b0.size
    bl, bh, cl, ch = b0.copy(), b1.copy(), c0.copy(), c1.copy()
    xa, fa = b0.copy(), c0.copy()
    xb, fb = b1.copy(), c1.copy()
    b = bl - cl * (bh - bl) / (ch - cl)
    b_eval = b.copy()
    out = SimpleNamespace(converged=np.zeros(m, bool), lateral_acceleration_m_s2=np.full(m, np.nan),
                          yaw_moment_N_m=np.full(m, np.nan), states=None)
    start = (None if initial is None else
             SimpleNamespace(states=np.array(initial.states, float),
                             lateral_acceleration_m_s2=np.array(initial.lateral_acceleration_m_s2,
                                                                float)))
    open_ = np.ones(m, bool)
    b_last = np.full(m, np.nan)  # each crossing's slip at its last solve
    for _ in range(n_iter):
        if not open_.any():
            break
        k = np.nonzero(open_)[0]
        init = (None if start is None else
                SimpleNamespace(states=start.states[k],
                                lateral_acceleration_m_s2=start.lateral_acceleration_m_s2[k]))
        r, _ = _solve_points(vehicle, V, delta[k], b[k], options, init)
        b_eval[k] = b[k]
        out.converged[k] = r.converged
        out.lateral_acceleration_m_s2[k] = r.lateral_acceleration_m_s2
        out.yaw_moment_N_m[k] = r.yaw_moment_N_m
        if start is not None:  # continuation: the next step starts here where this converged
            ok = r.converged
            start.states[k[ok]] = r.states[ok]
            start.lateral_acceleration_m_s2[k[ok]] = r.lateral_acceleration_m_s2[ok]
        c = np.full(m, np.nan)
        c[k] = _cn(r, W, L)
        ok = np.isfinite(c)
        with np.errstate(invalid="ignore"):
            settled = np.abs(b - b_last) < TRIM_SLIP_STEP_RAD  # (NaN before a first step)
        b_last = np.where(open_, b, b_last)
        open_ &= ok & (np.abs(np.nan_to_num(c, nan=0.0)) >= 1e-12) & ~settled
        left = ok & (np.sign(c) == np.sign(cl))
        right = ok & ~left
        bl, cl = np.where(left, b, bl), np.where(left, c, cl)
        bh, ch = np.where(right, b, bh), np.where(right, c, ch)
        xa, fa, xb, fb = (np.where(ok, xb, xa), np.where(ok, fb, fa), np.where(ok, b, xb),
                          np.where(ok, c, fb))
        with np.errstate(divide="ignore", invalid="ignore"):
            sec = xb - fb * (xb - xa) / (fb - fa)
        lo, hi = np.minimum(bl, bh), np.maximum(bl, bh)
        inside = np.isfinite(sec) & (sec > lo) & (sec < hi)
        nb = np.where(inside, sec, 0.5 * (bl + bh))
        b = np.where(open_, nb, b)
    return b_eval, out


def ymd(vehicle, speed_m_s: float, *, slip_range_deg: str | tuple[float, float] = (-6.0, 6.0),
        steer_range_deg: str | tuple[float, float] = (-10.0, 10.0), n: int = 41,
        n_steer: int | None = None, options=None, derivative_fractions=(0.25, 0.5, 0.75, 0.9),
        progress: bool | Progress | None = False) -> YMDResult:
    """The constant-speed yaw moment diagram (see the module docstring).

    ``speed_m_s`` [m/s]; ranges in degrees (``"-6:6"`` or a pair); ``n`` slip
    values and ``n_steer`` (default ``n``) steer values.
    """
    if not (isinstance(speed_m_s, int | float) and math.isfinite(speed_m_s) and speed_m_s > 0):
        raise InputError(f"speed {speed_m_s} m/s must be positive", key="speed")
    b_lo, b_hi = parse_span(slip_range_deg, "--slip-range")
    d_lo, d_hi = parse_span(steer_range_deg, "--steer-range")
    n_steer = n if n_steer is None else n_steer
    for name, k in (("--n", n), ("--n-steer", n_steer)):
        check_count(name, k, YMD_POINTS, "points")
    t0 = time.perf_counter()
    W = vehicle.weight_N
    L = vehicle.wheelbase_m
    V = float(speed_m_s)
    slip = np.linspace(b_lo, b_hi, n)
    steer = np.linspace(d_lo, d_hi, n_steer)
    B, D = np.meshgrid(slip * DEG, steer * DEG, indexing="ij")
    bar = make_progress(progress, 4, f"ymd {n}x{n_steer}")
    with bar:
        res, bracketed = _solve_points(vehicle, V, D, B, options)
        bar.update(1, "grid")
        _continue_from_neighbours(vehicle, V, D, B, res, options)
        causes = _failure_causes(res, bracketed)
        bar.update(1, "neighbours")
        C = _cn(res, W, L)
        ay = np.where(res.converged, res.lateral_acceleration_m_s2 / G0, np.nan)
        trim, n_fold = _trim_line(vehicle, V, slip, steer, C, options, W, L, res)
        bar.update(1, "trim")
        derivs = _derivatives(vehicle, V, trim, options, W, L, derivative_fractions, res, slip,
                              steer)
        bar.update(1, "derivatives")
    limit = _limit(slip, steer, ay, C, trim)
    return YMDResult(
        vehicle=vehicle.name, speed_m_s=V, weight_N=W, wheelbase_m=L, slip_deg=slip,
        steer_deg=steer, ay_g=ay, yaw_moment_N_m=np.where(res.converged, res.yaw_moment_N_m, np.nan),
        C_N=C, converged=res.converged.copy(), iterations=res.iterations.copy(),
        max_scaled_residual=res.max_scaled_residual.copy(),
        states=np.where(res.converged[..., None], res.states, np.nan), trim=trim,
        derivatives=derivs, limit=limit, failure_causes=causes,
        settings={"slip_range_deg": [b_lo, b_hi], "steer_range_deg": [d_lo, d_hi], "n_slip": n,
                  "n_steer": n_steer, "derivative_step_deg": H_DERIV_DEG,
                  "fold_crossings": n_fold,
                  "tolerance": res.tolerance},
        wall_time_s=time.perf_counter() - t0)


def _same_branch(vehicle, V, grid, i0, js, delta, b1, options) -> np.ndarray:
    """For crossings between grid slips i0 and i0 + 1 on steer columns js: True where the
    upper end, solved by continuation from the lower end's solution, is the grid's solution
    there (one root of the force balance on both ends); False where the two ends lie on
    different roots (a fold of the diagram: the sign change of C_N is a jump, not a trim)."""
    init = SimpleNamespace(states=grid.states[i0, js],
                           lateral_acceleration_m_s2=grid.lateral_acceleration_m_s2[i0, js])
    r = _iterate(vehicle, V, delta, b1, options, init, budget=FIRST_PASS_ITERATIONS)
    jump = np.abs(r.lateral_acceleration_m_s2 - grid.lateral_acceleration_m_s2[i0 + 1, js])
    return r.converged & (jump < FOLD_JUMP_G * G0)


def _trim_line(vehicle, V, slip, steer, C, options, W, L, grid=None):
    """The trim line: each sign change of C_N along an iso-steer line refined in beta. With
    the grid's solutions given, a sign change across a fold (the two ends on different roots
    of the force balance, :func:`_same_branch`) is not a trim and is left out. Returns (the
    trim arrays, the number of sign changes left out as folds)."""
    js, b0, b1, c0, c1, i0 = [], [], [], [], [], []
    for j in range(steer.size):
        c = C[:, j]
        for i in range(slip.size - 1):
            if np.isfinite(c[i]) and np.isfinite(c[i + 1]):
                if c[i] == 0.0:
                    i0.append(i)
                    js.append(j)
                    b0.append(slip[i])
                    b1.append(slip[i] + 1e-6)
                    c0.append(0.0)
                    c1.append(1e-12)
                elif c[i] * c[i + 1] < 0:
                    i0.append(i)
                    js.append(j)
                    b0.append(slip[i])
                    b1.append(slip[i + 1])
                    c0.append(c[i])
                    c1.append(c[i + 1])
    empty = {k: np.zeros(0) for k in ("steer_deg", "body_slip_deg", "lateral_acceleration_g",
                                       "yaw_moment_coefficient", "stable")}
    if not js:
        return empty, 0
    js, i0 = np.array(js), np.array(i0)
    delta = steer[js] * DEG
    b0, b1 = np.array(b0) * DEG, np.array(b1) * DEG
    c0, c1 = np.array(c0), np.array(c1)
    n_fold = 0
    if grid is not None:
        keep = (c0 == 0.0) | _same_branch(vehicle, V, grid, i0, js, delta, b1, options)
        n_fold = int((~keep).sum())
        js, i0, delta, b0, b1, c0, c1 = (x[keep] for x in (js, i0, delta, b0, b1, c0, c1))
        if not js.size:
            return empty, n_fold
    init = None
    if grid is not None:  # the grid's solution at each crossing's lower-slip end
        init = SimpleNamespace(states=grid.states[np.array(i0), js],
                               lateral_acceleration_m_s2=grid.lateral_acceleration_m_s2[
                                   np.array(i0), js])
    b, r = _refine_trim(vehicle, V, delta, b0, b1, c0, c1, options, W, L, initial=init)
    ok = r.converged
    cn = _cn(r, W, L)
    # slope sign of C_N along the iso-steer line at the crossing (from the bracketing points)
    stable = (c1 - c0) / (b1 - b0) > 0
    return {"steer_deg": steer[js][ok], "body_slip_deg": b[ok] / DEG,
            "lateral_acceleration_g": r.lateral_acceleration_m_s2[ok] / G0,
            "yaw_moment_coefficient": cn[ok], "stable": stable[ok].astype(float)}, n_fold


def _nearest(grid, slip, steer, b_deg, d_deg):
    """The grid's solution (states, ay) at the grid point nearest to each (slip, steer) [deg]:
    a continuation start for points between grid points (None without a grid)."""
    if grid is None:
        return None
    i = np.abs(np.asarray(b_deg)[:, None] - slip[None, :]).argmin(1)
    j = np.abs(np.asarray(d_deg)[:, None] - steer[None, :]).argmin(1)
    return SimpleNamespace(states=grid.states[i, j],
                           lateral_acceleration_m_s2=grid.lateral_acceleration_m_s2[i, j])


def _derivatives(vehicle, V, trim, options, W, L, fractions, grid=None, slip=None,
                 steer=None) -> list[dict[str, float]]:
    st = trim["stable"].astype(bool)
    ay = trim["lateral_acceleration_g"][st]
    pos = (ay > -1e-9) & (trim["steer_deg"][st] >= 0)
    if pos.sum() < 2:
        return []
    d = trim["steer_deg"][st][pos]
    b = trim["body_slip_deg"][st][pos]
    a = ay[pos]
    # the rising branch only: from straight running up to the steer of the trim limit
    order = np.argsort(d)
    a, d, b = a[order], d[order], b[order]
    top = int(np.argmax(a))
    a, d, b = a[: top + 1], d[: top + 1], b[: top + 1]
    keep = np.concatenate([[True], np.diff(a) > 0])
    a, d, b = a[keep], d[keep], b[keep]
    if a.size < 2:
        return []
    targets = [f * a.max() for f in fractions]
    dd = np.interp(targets, a, d)
    bb = np.interp(targets, a, b)
    # put each point on trim: regula falsi in beta at its steer
    w = 0.3
    bw = np.concatenate([bb - w, bb + w])
    rb, _ = _solve_points(vehicle, V, np.concatenate([dd, dd]) * DEG, bw * DEG, options,
                          _nearest(grid, slip, steer, bw, np.concatenate([dd, dd])))
    cb = _cn(rb, W, L).reshape(2, -1)
    okb = np.isfinite(cb).all(0) & (cb[0] * cb[1] < 0)
    if okb.any():
        bref, _ = _refine_trim(vehicle, V, dd[okb] * DEG, (bb[okb] - w) * DEG, (bb[okb] + w) * DEG,
                               cb[0, okb], cb[1, okb], options, W, L,
                               initial=_nearest(grid, slip, steer, bb[okb], dd[okb]))
        bb = bb.copy()
        bb[okb] = bref / DEG
    h = H_DERIV_DEG
    delta = np.concatenate([dd, dd, dd + h, dd - h]) * DEG
    beta = np.concatenate([bb + h, bb - h, bb, bb]) * DEG
    r, _ = _solve_points(vehicle, V, delta, beta, options,
                         _nearest(grid, slip, steer, beta / DEG, delta / DEG))
    c = _cn(r, W, L).reshape(4, -1)
    r0, _ = _solve_points(vehicle, V, dd * DEG, bb * DEG, options,
                          _nearest(grid, slip, steer, bb, dd))
    out = []
    for k in range(len(targets)):
        out.append({"lateral_acceleration_g": float(r0.lateral_acceleration_m_s2[k] / G0)
                    if r0.converged[k] else float("nan"),
                    "steer_deg": float(dd[k]), "body_slip_deg": float(bb[k]),
                    "C_N": float(_cn(r0, W, L)[k]),
                    "stability_per_deg": float((c[0, k] - c[1, k]) / (2 * h)),
                    "control_per_deg": float((c[2, k] - c[3, k]) / (2 * h))})
    return out


def _limit(slip, steer, ay, C, trim) -> dict[str, Any]:
    if not np.isfinite(ay).any():
        return {"max_ay_g": float("nan"), "C_N_at_max_ay": float("nan"), "balance": "no point solved",
                "max_ay_slip_deg": float("nan"), "max_ay_steer_deg": float("nan"),
                "trim_max_ay_g": None}
    k = np.nanargmax(ay)
    i, j = np.unravel_index(k, ay.shape)
    cn = float(C[i, j])
    bal = ("limit understeer (moment out of the turn at the maximum ay)" if cn < -1e-4 else
           "limit oversteer (moment into the turn at the maximum ay)" if cn > 1e-4 else
           "neutral at the limit")
    out: dict[str, Any] = {"max_ay_g": float(ay[i, j]), "C_N_at_max_ay": cn,
                           "max_ay_slip_deg": float(slip[i]), "max_ay_steer_deg": float(steer[j]),
                           "balance": bal, "trim_max_ay_g": None}
    edge = i in (0, slip.size - 1) or j in (0, steer.size - 1)
    if edge:
        out["note"] = "the maximum is on the edge of the grid: widen the ranges to be sure"
    if trim["steer_deg"].size:
        t = int(np.argmax(trim["lateral_acceleration_g"]))
        out.update({"trim_max_ay_g": float(trim["lateral_acceleration_g"][t]),
                    "trim_max_ay_steer_deg": float(trim["steer_deg"][t]),
                    "trim_max_ay_slip_deg": float(trim["body_slip_deg"][t])})
    return out
