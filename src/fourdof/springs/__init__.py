"""Springs & bars block: elastic wheel forces from wheel travel through the installation ratios.

Owns: the wheel rate of each corner (spring rate x IR^2, varying with
travel), the anti-roll bar's roll-only wheel force converted from its bench
rate through its installation ratio, bump stops, and the static spring
preloads that hold the car at its design ride position.

Takes: the spring/bar/stop data of an axle and the kinematic state (spring
and bar travels and their 2x2 installation Jacobians) from the kinematics
block.

Forces are *generalised* wheel forces by virtual work: a spring of force
F_s whose compression x depends on the wheel travels s gives the wheels
``Q_j = sum_i F_s,i * dx_i/ds_j``. For an independent corner that is
``F_s * IR``; for a solid axle the spring base couples the two sides.

Formulas (stated once; tested against hand calculations):

* spring wheel rate ``k_w = k_s * IR^2``; two springs give roll stiffness
  ``K = k_w * t^2 / 2`` [N m/rad];
* anti-roll bar of bench rate ``k_b`` (force per displacement at one arm end,
  the other held) acts on the arm-end travel difference: arm force
  ``F_L = k_b * (x_L - x_R)``, ``F_R = -F_L``; with arm/wheel ratio ``r`` on
  track ``t`` it gives ``K_bar = k_b * r^2 * t^2`` [N m/rad] and nothing in heave;
* bump stop of rate ``k`` at wheel-travel gap ``g``: ``k * softplus(s - g)``,
  smoothed over 0.5 mm so that Newton's Jacobian stays continuous.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics.base import AxleState

BUMP_STOP_SMOOTHING_M = 5e-4


@dataclass(frozen=True)
class ElasticForces:
    """Generalised wheel forces of one axle, change from static [N], shape (..., 2) (left, right).

    Positive pushes the wheel down and the body up.
    """

    spring: np.ndarray
    bar: np.ndarray
    bump_stop: np.ndarray

    @property
    def total(self) -> np.ndarray:
        return self.spring + self.bar + self.bump_stop


def _elastic_terms(axle, ch, travel, preload_N, static_generalised_N):
    """(spring, bar or None, bump stop or None) wheel force changes [N] (..., 2).

    ``ch`` is the axle's packed kinematic state (``AxleChannels``): spring and bar
    travels and installation ratios, with 2x2 Jacobians where the sides are coupled.
    """
    v = ch.values
    fs = preload_N + _spring_rates(axle) * v[..., 4]
    J = ch.spring_jacobian
    q = (fs * v[..., 5] if J is None
         else fs[..., 0, None] * J[..., 0, :] + fs[..., 1, None] * J[..., 1, :])
    spring = q - static_generalised_N
    bar = None
    if axle.bar is not None and axle.bar.bench_rate_N_per_m > 0.0:
        fb = axle.bar.bench_rate_N_per_m * (v[..., 0, 6] - v[..., 1, 6])
        Jb = ch.bar_jacobian
        bar = (fb[..., None] * v[..., 7] * _LR if Jb is None
               else fb[..., None] * (Jb[..., 0, :] - Jb[..., 1, :]))
    bump = None
    stops = _stop_constants(axle)
    if stops is not None:
        k_bs, gap, f0 = stops
        bump = k_bs * _softplus(np.asarray(travel, float) - gap, BUMP_STOP_SMOOTHING_M) - f0
    return spring, bar, bump


def elastic_parts(axle, ch, travel, preload_N, static_generalised_N) -> ElasticForces:
    """Spring, bar and bump-stop wheel force changes [N] (..., 2) from packed kinematics."""
    spring, bar, bump = _elastic_terms(axle, ch, travel, preload_N, static_generalised_N)
    zero = np.zeros_like(spring)
    return ElasticForces(spring=spring, bar=zero if bar is None else bar,
                         bump_stop=zero if bump is None else bump)


def elastic_total(axle, ch, travel, preload_N, static_generalised_N) -> np.ndarray:
    """Total elastic wheel force change [N] (..., 2): the solver's hot loop (no zero parts)."""
    q, bar, bump = _elastic_terms(axle, ch, travel, preload_N, static_generalised_N)
    if bar is not None:
        q = q + bar
    if bump is not None:
        q = q + bump
    return q


_LR = np.array([1.0, -1.0])
_RATE_CACHE: dict[int, tuple] = {}


def _spring_rates(axle) -> np.ndarray:
    hit = _RATE_CACHE.get(id(axle))
    if hit is not None and hit[0] is axle:
        return hit[1]
    k = np.array([axle.springs[0].rate_N_per_m, axle.springs[1].rate_N_per_m])
    if len(_RATE_CACHE) > 256:
        _RATE_CACHE.clear()
    _RATE_CACHE[id(axle)] = (axle, k)
    return k


def spring_preloads(axle, static_sprung_loads_N) -> np.ndarray:
    """Spring forces at static [N] (left, right) that carry the static sprung corner loads.

    Solves ``J(0)^T F = N`` with the static installation Jacobian.
    """
    st = axle.kinematics.evaluate(0.0, 0.0)
    J = np.asarray(st.spring_jacobian, float).reshape(2, 2)
    return np.linalg.solve(J.T, np.asarray(static_sprung_loads_N, float))


_STOP_CACHE: dict[int, tuple] = {}


def _stop_constants(axle):
    """(rates, gaps, force at static) of the axle's bump stops, or None without stops."""
    hit = _STOP_CACHE.get(id(axle))
    if hit is not None and hit[0] is axle:
        return hit[1]
    consts = _stop_constants_uncached(axle)
    if len(_STOP_CACHE) > 256:
        _STOP_CACHE.clear()
    _STOP_CACHE[id(axle)] = (axle, consts)
    return consts


def _stop_constants_uncached(axle):
    if not any(st is not None and st.rate_N_per_m > 0 for st in axle.bump_stops):
        return None
    k = np.array([st.rate_N_per_m if st is not None else 0.0 for st in axle.bump_stops])
    g = np.array([st.gap_m if st is not None else 0.0 for st in axle.bump_stops])
    # remove the (tiny) smoothed force at static so that static stays static
    return k, g, k * _softplus(-g, BUMP_STOP_SMOOTHING_M)


def _softplus(x, eps):
    return eps * np.logaddexp(0.0, x / eps)


def elastic_forces(axle, state: AxleState, travel, preload_N, static_generalised_N=None
                   ) -> ElasticForces:
    """Elastic wheel forces (change from static) at wheel travel ``travel`` (..., 2) [m].

    ``static_generalised_N`` (from ``axle_static_generalised``) may be passed to skip
    re-evaluating the static kinematics in a hot loop.
    """
    from ..kinematics.base import channels_from_state

    static = (axle_static_generalised(axle, preload_N) if static_generalised_N is None
              else static_generalised_N)
    return elastic_parts(axle, channels_from_state(state), travel, preload_N, static)


def roll_stiffness(axle, ch) -> dict:
    """Suspension roll stiffness [N m/rad] (spring, bar, total) at one kinematic state.

    ``ch`` is the axle's packed state (``AxleChannels``) at one point: the installation
    Jacobians (diagonal when independent) and the contact-patch lever arms y.
    K = y^T J^T k J y for the springs and y^T Jb^T k_b [[1, -1], [-1, 1]] Jb y for the bar.
    """
    v = np.asarray(ch.values, float).reshape(2, -1)
    J = (np.diag(v[:, 5]) if ch.spring_jacobian is None
         else np.asarray(ch.spring_jacobian, float).reshape(2, 2))
    Jb = (np.diag(v[:, 7]) if ch.bar_jacobian is None
          else np.asarray(ch.bar_jacobian, float).reshape(2, 2))
    k = np.diag(_spring_rates(axle))
    kb = axle.bar.bench_rate_N_per_m if axle.bar is not None else 0.0
    y = v[:, 2]
    ks = float(y @ (J.T @ k @ J) @ y)
    kbar = float(y @ (Jb.T @ (kb * np.array([[1.0, -1.0], [-1.0, 1.0]])) @ Jb) @ y)
    return {"spring": ks, "bar": kbar, "total": ks + kbar}


def axle_static_generalised(axle, preload_N) -> np.ndarray:
    """Generalised spring wheel forces at static travel [N] (left, right)."""
    st = axle.kinematics.evaluate(0.0, 0.0)
    J = np.asarray(st.spring_jacobian, float).reshape(2, 2)
    return np.asarray(preload_N, float) @ J


def static_rates(axle) -> dict:
    """Static rates of an axle (rigid tyres): wheel rates and roll stiffnesses.

    Returns a dict (SI): ``wheel_rate_N_per_m`` (left, right) = k_s IR^2,
    ``bar_wheel_rate_N_per_m`` (roll-only, per wheel), ``spring_roll_stiffness_N_m_per_rad``,
    ``bar_roll_stiffness_N_m_per_rad``, ``roll_stiffness_N_m_per_rad``,
    ``heave_rate_N_per_m`` (both wheels together).
    """
    from ..kinematics.base import channels_from_state

    st = axle.kinematics.evaluate(0.0, 0.0)
    J = np.asarray(st.spring_jacobian, float).reshape(2, 2)
    k = np.diag([axle.springs[0].rate_N_per_m, axle.springs[1].rate_N_per_m])
    Ks = J.T @ k @ J
    kb = axle.bar.bench_rate_N_per_m if axle.bar is not None else 0.0
    roll = roll_stiffness(axle, channels_from_state(st))
    spring_roll, bar_roll = roll["spring"], roll["bar"]
    ones = np.ones(2)
    ir = np.array([float(st.left.spring_ir), float(st.right.spring_ir)])
    irb = np.array([float(st.left.bar_ir), float(st.right.bar_ir)])
    return {
        "wheel_rate_N_per_m": (k.diagonal() * ir**2).tolist(),
        "spring_installation_ratio": ir.tolist(),
        "bar_installation_ratio": irb.tolist(),
        "bar_wheel_rate_N_per_m": (kb * irb**2).tolist(),
        "spring_roll_stiffness_N_m_per_rad": spring_roll,
        "bar_roll_stiffness_N_m_per_rad": bar_roll,
        "roll_stiffness_N_m_per_rad": spring_roll + bar_roll,
        "heave_rate_N_per_m": float(ones @ Ks @ ones),
    }


def series(k1: float, k2: float) -> float:
    """Two rates in series [same unit]; inf is rigid."""
    if np.isinf(k1):
        return k2
    if np.isinf(k2):
        return k1
    return k1 * k2 / (k1 + k2)
