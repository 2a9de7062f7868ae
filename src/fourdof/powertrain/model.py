"""The powertrain: tractive force at the driven wheels and the differential's torque split.

Tractive force (steady speed V [m/s], driven tyres of loaded radius r [m]):

* power-limited (a peak power P [W] at the wheels after the driveline efficiency η, as if the
  gearbox held the engine at peak power): ``F = P η / V``;
* torque-limited (an engine torque curve T_e(ω_e) [N m] with gear ratios G_k, a final drive
  G_fd and η): in gear k the engine turns at ``ω_e = V G_k G_fd / r`` and the wheels get
  ``F_k = T_e(ω_e) G_k G_fd η / r``; the best gear is the one with the largest F_k among those
  whose ω_e lies on the curve. Below the lowest gear's lowest engine speed the clutch slips and
  the force is that of the lowest point of the curve in first gear (flag ``clutch``); above the
  top gear's highest engine speed there is no drive (flag ``rev_limit``). The curve is the C1
  cubic Hermite of ``fourdof.aero.interp`` through the given points.

Differential of one driven axle (drive torque T ≥ 0 into the differential [N m], each wheel's
grip limit g = μ Fz r [N m], the wheel-speed difference Δω = ω_left − ω_right [rad/s]):

* open: each wheel carries T/2, so the lower-grip wheel limits the axle to 2 g_low (it spins);
* locked: the wheels turn together and the split is set by the tyres; this block takes the
  split in proportion to the grip limits (tyres whose slip stiffness is proportional to their
  load), so the axle delivers up to g_left + g_right;
* limited slip (clutch type, Milliken & Milliken, *Race Car Vehicle Dynamics*, 1995, ch. 20):
  the clutch transfers up to ``T_lock = preload + λ (T_left + T_right)`` (λ the locking ratio)
  from the faster wheel to the slower. While the wheels turn at different speeds the clutch
  slips and the slower wheel carries ``(T + T_lock)/2``; at equal speeds it acts as the locked
  split within ``|ΔT| ≤ T_lock``; when one wheel spins at its grip g_low the other carries up to
  ``(g_low (1 + λ) + preload)/(1 − λ)``: without preload the torque bias ratio is
  ``(1 + λ)/(1 − λ)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..aero.interp import Hermite1D

DIFFERENTIALS = ("open", "locked", "limited_slip")


@dataclass(frozen=True)
class Differential:
    """kind : open, locked or limited_slip; preload_N_m : the clutch's preload [N m];
    locking_ratio : λ, the share of the axle torque the clutch can transfer [-] (< 1)."""

    kind: str = "open"
    preload_N_m: float = 0.0
    locking_ratio: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in DIFFERENTIALS:
            raise ValueError(f"differential '{self.kind}', expected one of "
                             + ", ".join(DIFFERENTIALS))


@dataclass(frozen=True, eq=False)
class Powertrain:
    """A car's drive.

    driven_axles : ("rear",), ("front",) or both
    differential : the driven axle's differential (each driven axle has one of this kind)
    efficiency : driveline efficiency η [-]
    peak_power_W : the engine's peak power [W], or None with a torque curve
    engine_speed_rad_s, engine_torque_N_m : the torque curve's points (empty without one)
    gear_ratios : engine turns per gearbox output turn, first gear first
    final_drive_ratio : gearbox output turns per wheel turn
    """

    driven_axles: tuple[str, ...]
    differential: Differential = field(default_factory=Differential)
    efficiency: float = 1.0
    peak_power_W: float | None = None
    engine_speed_rad_s: tuple[float, ...] = ()
    engine_torque_N_m: tuple[float, ...] = ()
    gear_ratios: tuple[float, ...] = ()
    final_drive_ratio: float = 1.0

    def __post_init__(self) -> None:
        if (self.peak_power_W is None) == (not self.engine_speed_rad_s):
            raise ValueError("give a peak power or a torque curve, one of the two")
        curve = (Hermite1D(self.engine_speed_rad_s, self.engine_torque_N_m)
                 if self.engine_speed_rad_s else None)
        object.__setattr__(self, "_curve", curve)

    @property
    def limited_by(self) -> str:
        return "power" if self.peak_power_W is not None else "torque_curve"

    def engine_torque(self, engine_speed_rad_s):
        """(T_e [N m], dT_e/dω [N m s/rad]) on the curve (clamped to its ends)."""
        t, dt, _ = self._curve(engine_speed_rad_s)
        return t, dt

    @property
    def peak_engine_power_W(self) -> float:
        """The peak power [W] (of the curve: the largest T_e ω_e on a fine sampling)."""
        if self.peak_power_W is not None:
            return float(self.peak_power_W)
        w = np.linspace(self.engine_speed_rad_s[0], self.engine_speed_rad_s[-1], 2001)
        return float(np.max(self.engine_torque(w)[0] * w))


@dataclass(frozen=True)
class Tractive:
    """force_N : the largest tractive force [N]; gear : the gear used (1-based, 0 for the
    power-limited model or no gear); flag : "", "clutch" or "rev_limit" per speed."""

    force_N: np.ndarray
    gear: np.ndarray
    flag: np.ndarray


def max_tractive_force_N(pt: Powertrain, speed_m_s, tyre_radius_m: float) -> Tractive:
    """The largest tractive force at the driven wheels at speed [m/s] (the module docstring).
    Speeds must be positive."""
    v = np.asarray(speed_m_s, float)
    if np.any(~(v > 0)):
        raise ValueError("the tractive force needs a positive speed")
    if pt.peak_power_W is not None:
        return Tractive(pt.peak_power_W * pt.efficiency / v, np.zeros(v.shape, int),
                        np.full(v.shape, "", dtype=object))
    w_lo, w_hi = pt.engine_speed_rad_s[0], pt.engine_speed_rad_s[-1]
    g = np.asarray(pt.gear_ratios, float) * pt.final_drive_ratio  # (k,)
    w = v[..., None] * g / tyre_radius_m  # (..., k)
    on = (w >= w_lo) & (w <= w_hi)
    f_k = np.where(on, pt.engine_torque(np.clip(w, w_lo, w_hi))[0] * g * pt.efficiency
                   / tyre_radius_m, -np.inf)
    best = np.argmax(f_k, -1)
    force = np.take_along_axis(f_k, best[..., None], -1)[..., 0]
    slow = w[..., 0] < w_lo
    clutch_force = float(pt.engine_torque(w_lo)[0]) * g[0] * pt.efficiency / tyre_radius_m
    force = np.where(slow, clutch_force, np.where(np.isfinite(force), force, 0.0))
    gear = np.where(on.any(-1), best + 1, np.where(slow, 1, 0))
    flag = np.where(slow, "clutch", np.where(on.any(-1), "", "rev_limit")).astype(object)
    return Tractive(force, gear, flag)


def acceleration_limit_m_s2(pt: Powertrain, mass_kg: float, speed_m_s, tyre_radius_m: float,
                            drag_N):
    """The drive-limited longitudinal acceleration on the level, ``(F_max − D)/m`` [m/s²]
    (tyre grip not included)."""
    return (max_tractive_force_N(pt, speed_m_s, tyre_radius_m).force_N - drag_N) / mass_kg


@dataclass(frozen=True)
class DiffSplit:
    """left_N_m, right_N_m : each wheel's drive torque [N m]; delivered_N_m : their sum;
    spinning : "", "left", "right" or "both" (the wheels at their grip limit)."""

    left_N_m: float
    right_N_m: float
    delivered_N_m: float
    spinning: str


def drive_shares(pt: Powertrain, load_N, yaw_rate_rad_s, demand_N, loaded_radius_m):
    """Each wheel's share of the drive force (FL FR RL RR) [-], (..., 4), summing to 1.

    Two driven axles take half each (a fixed 50/50 centre split); within a driven axle the
    differential (the module docstring) splits its force ``F_a``: open, equal halves; locked,
    in proportion to the wheels' loads ``load_N`` [N] (their grip); limited slip, the clutch
    moves ``ΔF = preload / r + λ F_a`` (bounded by ``F_a``) to the slower wheel, the inside
    one of a turn (``yaw_rate_rad_s`` > 0: the left), and within ``ΔF`` of the locked split
    on a straight. ``demand_N`` [N] (...) is the drive force, ``loaded_radius_m`` (front,
    rear) [m] the driven tyres' radius. (A wheel that then spins is the limit: the clutch's
    transfer once a wheel spins is not followed.)
    """
    fz = np.maximum(np.asarray(load_N, float), 0.0)
    shares = np.zeros(fz.shape)
    axles = [i for i, a in enumerate(("front", "rear")) if a in pt.driven_axles]
    per_axle = 1.0 / len(axles)
    diff = pt.differential
    for i in axles:
        left, right = fz[..., 2 * i], fz[..., 2 * i + 1]
        total = np.where(left + right > 0.0, left + right, 1.0)
        locked = np.where(left + right > 0.0, left / total, 0.5)  # the left's share
        if diff.kind == "open":
            share_left = np.full(np.shape(locked), 0.5)
        elif diff.kind == "locked":
            share_left = locked
        else:
            f_axle = per_axle * np.abs(np.asarray(demand_N, float))
            f_safe = np.where(f_axle > 0.0, f_axle, 1.0)
            d = np.minimum(diff.preload_N_m / loaded_radius_m[i] / f_safe
                           + diff.locking_ratio, 1.0)  # ΔF / F_a
            turning = np.sign(np.broadcast_to(np.asarray(yaw_rate_rad_s, float), np.shape(d)))
            share_left = np.where(turning != 0.0, 0.5 + 0.5 * turning * d,
                                  np.clip(locked, 0.5 - 0.5 * d, 0.5 + 0.5 * d))
        shares[..., 2 * i] = per_axle * share_left
        shares[..., 2 * i + 1] = per_axle * (1.0 - share_left)
    return shares


def differential_split(diff: Differential, torque_N_m: float,
                       grip_limit_N_m: tuple[float, float] = (np.inf, np.inf),
                       wheel_speed_difference_rad_s: float = 0.0) -> DiffSplit:
    """The drive torque of each wheel of one axle (the module docstring)."""
    T = float(torque_N_m)
    if T < 0:
        raise ValueError("the drive torque into the differential must not be negative")
    gl, gr = (float(x) for x in grip_limit_N_m)
    lam, p = diff.locking_ratio, diff.preload_N_m
    if diff.kind == "open":
        lam, p = 0.0, 0.0
    if diff.kind == "locked" or lam >= 1.0:
        t_lock = np.inf
    else:
        t_lock = p + lam * T
    if diff.kind == "open":
        left = right = T / 2
    elif diff.kind == "limited_slip" and wheel_speed_difference_rad_s != 0.0:
        # the clutch slips: T_lock from the faster wheel to the slower (bounded by T itself
        # only through the grip below; preload may brake the faster wheel)
        d = min(t_lock, np.inf)
        slow_left = wheel_speed_difference_rad_s < 0
        left, right = ((T + d) / 2, (T - d) / 2) if slow_left else ((T - d) / 2, (T + d) / 2)
    else:
        share = 0.5 if np.isinf(gl) and np.isinf(gr) else (
            1.0 if np.isinf(gl) else 0.0 if np.isinf(gr) else gl / (gl + gr))
        left, right = T * share, T * (1 - share)
        dt = np.clip(left - right, -t_lock, t_lock)
        left, right = (T + dt) / 2, (T - dt) / 2
    over_l, over_r = left > gl, right > gr
    if not (over_l or over_r):
        return DiffSplit(left, right, left + right, "")
    # a wheel spins at its grip: the lower-grip one of those over their limit
    spin_left = over_l and (not over_r or gl <= gr)
    g_s, g_o = (gl, gr) if spin_left else (gr, gl)
    if diff.kind == "open":
        cap = g_s
    elif np.isinf(t_lock):
        cap = np.inf
    else:
        cap = (g_s * (1 + lam) + p) / (1 - lam)
    other = min(g_o, T - g_s, cap)
    both = other >= g_o and T - g_s > g_o
    left, right = (g_s, other) if spin_left else (other, g_s)
    return DiffSplit(left, right, left + right,
                     "both" if both else ("left" if spin_left else "right"))
