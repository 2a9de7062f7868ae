"""The diagnosis of one solved point: why it cannot be held, as structured causes.

A leaf of the solver: it reads a point's details (loads, slip angles, inclinations, tyre
forces) and asks the assembly's tyres for their forces, and it imports nothing of the solver
but what it is handed. ``fourdof.solver.result`` gives the texts of its causes as a result's
``limit_causes``; the limit search (``fourdof.analyses.limits``) builds on it.

Kinds: a lifted wheel (its load <= 0), an axle past its tyres' peak (a converged point whose
axle cornering stiffness is >= 0), a travel limit, and for a point that did not converge the
axle whose demand is nearest its capacity. Units: SI (N, m/s^2, rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..conventions import AXLES, CORNERS
from . import branch

FRONT_SATURATION = "front axle saturation"
REAR_SATURATION = "rear axle saturation"
WHEEL_LIFT = "inside-wheel lift"
TRAVEL_LIMIT = "travel limit"
NO_CONVERGENCE = "solver failure"
NON_PHYSICAL = "non-physical solution"
CAP = "cap"
NO_STEADY_STATE = "no steady state"
SPEED_CAP = "speed cap"
FRONT_LOCK = "front lock"
REAR_LOCK = "rear lock"
WHEEL_SPIN = "driven-wheel spin"
POWER_LIMIT = "power limit"
BRAKE_TORQUE_LIMIT = "brake torque limit"
#: every kind a cause can have
KINDS = (FRONT_SATURATION, REAR_SATURATION, WHEEL_LIFT, TRAVEL_LIMIT, NO_CONVERGENCE, CAP,
         NO_STEADY_STATE, SPEED_CAP, NON_PHYSICAL, FRONT_LOCK, REAR_LOCK, WHEEL_SPIN,
         POWER_LIMIT, BRAKE_TORQUE_LIMIT)
SATURATION = {"front": FRONT_SATURATION, "rear": REAR_SATURATION}
LOCK = {"front": FRONT_LOCK, "rear": REAR_LOCK}
#: which failing-point cause is named first when a point has several
PRECEDENCE = {WHEEL_LIFT: 0, POWER_LIMIT: 1, BRAKE_TORQUE_LIMIT: 2, FRONT_LOCK: 3,
              REAR_LOCK: 4, WHEEL_SPIN: 5, FRONT_SATURATION: 6, REAR_SATURATION: 7,
              TRAVEL_LIMIT: 8, NON_PHYSICAL: 9, NO_CONVERGENCE: 10}

#: utilisation above which the axle with the most stiffness lost is named as saturated
SATURATION_UTILISATION = 0.97


def finite_or_none(x: float | None) -> float | None:
    """``x`` as a float, or None where it is None or not finite (for JSON)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class LimitCause:
    """Why a point cannot be held (the kinds and fields: ``fourdof.analyses.limits``' docstring).

    kind : one of :data:`KINDS`; text : the sentence printed for it; corner : FL/FR/RL/RR
    (lift); axle : front/rear (saturation); margin : dimensionless, 1 - load/capacity for a
    saturated axle (<= 0.03 when it limits); load_N : the lifted wheel's load or the force
    the axle must carry [N]; capacity_N : the axle's peak force [N];
    stiffness_N_per_rad : the axle's cornering stiffness [N/rad] (vehicle frame, positive
    while it still gains force with slip); stiffness_ratio : that stiffness over the first
    search point's; quantity, value, bound : for a non-physical solution, the quantity
    (``roll_front``, ``pitch``, ``wheel_travel_FL``, ``roll_direction`` ...), its value and
    the bound it broke (SI: rad or m; ``fourdof.solver.branch``).
    """

    kind: str
    text: str
    corner: str | None = None
    axle: str | None = None
    margin: float | None = None
    load_N: float | None = None
    capacity_N: float | None = None
    stiffness_N_per_rad: float | None = None
    stiffness_ratio: float | None = None
    quantity: str | None = None
    value: float | None = None
    bound: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"limit cause kind '{self.kind}' is not one of {', '.join(KINDS)}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields (non-finite numbers as None)."""
        return {"kind": self.kind, "text": self.text, "corner": self.corner, "axle": self.axle,
                "margin": finite_or_none(self.margin), "load_N": finite_or_none(self.load_N),
                "capacity_N": finite_or_none(self.capacity_N),
                "stiffness_N_per_rad": finite_or_none(self.stiffness_N_per_rad),
                "stiffness_ratio": finite_or_none(self.stiffness_ratio), "quantity": self.quantity,
                "value": finite_or_none(self.value), "bound": finite_or_none(self.bound)}


# -- diagnosis of one point --------------------------------------------------------------------
def axle_capacity(asm, alpha, gamma, fz, sign: float) -> np.ndarray:
    """Most lateral force [N] each axle can give at these loads and cambers (front, rear).

    The axle's wheels keep their slip-angle differences (Ackermann, toe, bump steer) and
    a common slip change is scanned over +-25 deg: an axle's two tyres cannot both sit at
    their own peaks. ``sign`` +1 for a left turn, -1 for a right turn.
    """
    shifts = np.deg2rad(np.linspace(-25.0, 25.0, 251))[:, None]
    A = np.asarray(alpha, float)[None, :] + shifts
    G = np.broadcast_to(gamma, A.shape)
    F = np.broadcast_to(np.maximum(fz, 0.0), A.shape)
    fy, _ = asm.tire_forces(A, np.array(G), np.array(F))
    ax = np.stack([fy[:, 0] + fy[:, 1], fy[:, 2] + fy[:, 3]], -1) * sign
    return ax.max(0)


def axle_slopes(asm, d, h: float = 1e-5) -> np.ndarray:
    """d(Fy)/d(alpha) per axle [N/rad], vehicle frame, at the point's details ``d`` (one-sided
    difference of step ``h`` [rad]): (..., 2), front and rear, for details of shape (..., 4)
    (one point, or a stack of them with a stacked assembly)."""
    fz = np.maximum(d["Fz"], 0.0)
    fy1 = asm.lateral_forces(d["alpha"] + h, d["gamma"], fz, d.get("kappa"))
    slope = (fy1 - d["fy"]) / h * np.cos(d["steer"])
    if slope.ndim == 1:  # one point: the two sums on plain floats (the same additions)
        s = slope.tolist()
        return np.array([s[0] + s[1], s[2] + s[3]])
    return np.stack([slope[..., 0] + slope[..., 1], slope[..., 2] + slope[..., 3]], -1)


CLEAR_SLOPE_MARGIN_N_PER_RAD = 1.0
"""How far below zero both axles' cornering stiffness must be for a converged point to be
passed without its own :func:`diagnose` (which flags a stiffness >= 0): an evaluation of many
points may differ from one of a single point in the last bits (~1e-4 N/rad at the difference
step), so 1 N/rad leaves no doubt about the sign."""


def clearly_held(asm, d, X=None, ay=None) -> np.ndarray:
    """(...) True where :func:`diagnose` finds nothing of a converged point, shown for many
    points at once from their details ``d`` (shape (..., 4), with ``travel``; a stacked
    assembly for a stack), their states ``X`` (..., STATE.size) and lateral accelerations
    ``ay`` [m/s^2] (broadcasting to the points): every wheel carries load, each axle's
    cornering stiffness (:func:`axle_slopes`) is below ``-CLEAR_SLOPE_MARGIN_N_PER_RAD`` and
    the state is on the physical branch (``fourdof.solver.branch.within``). These are all the
    checks ``diagnose`` makes of a converged point; every other point must be diagnosed on its
    own (all of them where ``X``, ``ay`` or the travel are not given)."""
    loaded = np.all(d["Fz"] > 0.0, axis=-1)
    lon = d.get("longitudinal")
    if lon is not None:  # a wheel, the drive or a brake that cannot give its share
        loaded = loaded & ~(np.any(lon["saturated"], axis=-1) | lon["power_limited"]
                            | np.any(lon["brake_limited"], axis=-1))
    if X is None or ay is None or d.get("travel") is None:
        return np.zeros(np.shape(loaded), bool)
    if not loaded.any():
        return loaded
    loaded &= branch.within(asm, ay, X, d["travel"])
    if not loaded.any():
        return loaded
    return loaded & np.all(axle_slopes(asm, d) < -CLEAR_SLOPE_MARGIN_N_PER_RAD, axis=-1)


def diagnose(asm, ay_m_s2: float, result, converged: bool | None = None) -> list[LimitCause]:
    """Why the point ``result`` at lateral acceleration ``ay_m_s2`` cannot be held (empty if it can).

    ``converged`` : whether the iteration itself converged (default: the result's
    convergence record). A converged point is checked for an axle past its tyres' peak
    and for lifted wheels; a point that did not converge for lifted wheels, a travel
    limit and then for the axle whose demand is nearest its capacity.
    """
    d = result.details
    if converged is None:
        converged = bool(result.convergence.converged)
    causes: list[LimitCause] = []
    travel = getattr(result.convergence, "travel_limit", None)
    if travel and not converged:
        causes.append(LimitCause(TRAVEL_LIMIT, f"travel limit reached: {travel}"))
    Fz = d["Fz"]
    causes.extend(longitudinal_causes(d.get("longitudinal")))
    for i, name in enumerate(CORNERS):
        if Fz[i] <= 0.0:
            causes.append(LimitCause(WHEEL_LIFT, f"inside-wheel lift at {name} (load {Fz[i]:.0f} N)",
                                     corner=name, load_N=float(Fz[i])))
    if converged:
        # a root of the equations off the physical branch is not the car's steady state
        X = getattr(result, "state", None)
        if X is not None and d.get("travel") is not None:
            for v in branch.violations(asm, ay_m_s2, X, d["travel"]):
                causes.append(LimitCause(NON_PHYSICAL, f"non-physical solution: {v.text}",
                                         corner=v.corner, quantity=v.quantity, value=v.value,
                                         bound=v.bound))
        # a solution on the far side of an axle's peak is not a holdable steady state
        slopes = axle_slopes(asm, d)
        for ax, name in enumerate(AXLES):
            s = float(slopes[ax])
            if s >= 0.0:
                causes.append(LimitCause(
                    SATURATION[name], f"{name} axle saturated: past the peak of its tyres "
                    f"(axle cornering stiffness {s:.0f} N/rad)", axle=name,
                    stiffness_N_per_rad=-s))
        return causes
    if causes:
        return causes
    sign = 1.0 if ay_m_s2 > 0 else -1.0
    cap = axle_capacity(asm, d["alpha"], d["gamma"], Fz, sign)
    # what each axle must carry: the yaw balance about the CG splits m a by the CG position
    share_front = (asm.x_cg - asm.x[2]) / asm.L
    demand = np.abs(asm.m * ay_m_s2) * np.array([share_front, 1.0 - share_front])
    ratio = demand / np.maximum(cap, 1e-9)
    worst = int(np.argmax(ratio))
    if ratio.max() > SATURATION_UTILISATION:
        # both axles are near their capacity: the one whose tyres have lost most of their
        # cornering stiffness (tangent, at the last iterate) is the one that limits
        h = 1e-5
        fy1 = asm.lateral_forces(d["alpha"] + h, d["gamma"], np.maximum(Fz, 0.0), d.get("kappa"))
        slope = (fy1 - d["fy"]) / h
        axle_slope = np.array([slope[0] + slope[1], slope[2] + slope[3]])
        k0 = np.zeros(4)
        for tire, idx, _s in asm.tire_groups:
            k0[idx] = tire.cornering_stiffness(asm.Fz_static[idx], np.zeros(idx.size))
        axle_k0 = np.array([k0[0] + k0[1], k0[2] + k0[3]])
        remaining = axle_slope / np.where(axle_k0 == 0, -1.0, axle_k0)
        worst = int(np.argmin(remaining))
        name = AXLES[worst]
        gives = (f"its tyres give at most {cap[worst]:.0f} N" if cap[worst] > 0 else
                 "its tyres give no force toward the turn")
        causes.append(LimitCause(
            SATURATION[name], f"{name} axle saturated: needs {demand[worst]:.0f} N, {gives} at "
            "these loads and slip-angle split", axle=name,
            margin=1.0 - float(ratio[worst]), load_N=float(demand[worst]),
            capacity_N=float(cap[worst])))
    return causes


def longitudinal_causes(lon) -> list[LimitCause]:
    """What the longitudinal plane of one point cannot give (``lon``: the assembly's
    ``longitudinal`` details, or None): the drive's largest tractive force, an axle's brake
    torque limit, a wheel whose tyre cannot give its share of the brake force (front or rear
    lock) or of the drive (driven-wheel spin)."""
    if lon is None:
        return []
    out: list[LimitCause] = []
    demand = float(lon["demand_N"])
    if bool(lon["power_limited"]):
        out.append(LimitCause(POWER_LIMIT, f"power limit: the drive must give {demand:.0f} N, "
                              "more than the engine's largest tractive force at this speed",
                              load_N=demand))
    for ax, name in enumerate(AXLES):
        if bool(np.asarray(lon["brake_limited"])[ax]):
            out.append(LimitCause(BRAKE_TORQUE_LIMIT, f"brake torque limit of the {name} axle "
                                  "reached", axle=name, load_N=demand))
    sat = np.asarray(lon["saturated"], bool)
    target = np.asarray(lon["target_N"], float)
    for ax, name in enumerate(AXLES):
        hit = [CORNERS[i] for i in (2 * ax, 2 * ax + 1) if sat[i]]
        if not hit:
            continue
        need = float(target[2 * ax] + target[2 * ax + 1])
        if bool(lon["braking"]):
            out.append(LimitCause(LOCK[name], f"{name} lock: {' and '.join(hit)} cannot give "
                                  f"the {name} brakes' share ({-need:.0f} N at the axle)",
                                  axle=name, corner=hit[0], load_N=-need))
        else:
            out.append(LimitCause(WHEEL_SPIN, f"driven-wheel spin: {' and '.join(hit)} cannot "
                                  f"give its share of the drive ({need:.0f} N at the {name} "
                                  "axle)", axle=name, corner=hit[0], load_N=need))
    return out


def primary(causes: list[LimitCause]) -> LimitCause | None:
    """The cause named first: a lifted wheel, then a saturated axle, a travel limit, the rest."""
    if not causes:
        return None
    return min(causes, key=lambda c: PRECEDENCE.get(c.kind, len(PRECEDENCE)))


class PointFailedError(Exception):
    """A search point that could not be held: its structured causes, a message, the result."""

    def __init__(self, causes: list[LimitCause], detail: str, result=None) -> None:
        super().__init__(detail)
        self.causes = sorted(causes, key=lambda c: PRECEDENCE.get(c.kind, len(PRECEDENCE)))
        self.detail = detail
        self.result = result

    @property
    def cause(self) -> LimitCause:
        """The cause named first (:func:`primary`)."""
        return self.causes[0]
