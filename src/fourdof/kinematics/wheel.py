"""Wheel-plane angles to the road: the kinematics block's camber and inclination outputs.

Camber to the road is the body camber the kinematics gives at the corner's
travel less the body roll at the corner's side; the tyre's inclination
(ISO-W) is the camber with the sign of its side (``fourdof.conventions.SIDE_SIGN``:
+1 left, -1 right). The travel itself is the roll block's
(``fourdof.roll.wheel_travel_rows``).

``wheel_angles`` is the one copy of the two equations, a compiled kernel (numba, cached)
on the rows layout of the solver's chain: per-row arrays (R, 4) for the corners FL FR RL
RR and (R, 2) for the axles' rolls.
"""

from __future__ import annotations

from numba import njit, types

_A2 = types.Array(types.float64, 2, "A")
_C2 = types.float64[:, ::1]


@njit(types.void(_A2, _A2, types.boolean, _C2, _C2), cache=True, nogil=True)
def wheel_angles(body_camber_rad, roll_rad, with_roll, camber, inclination):  # pragma: no cover
    """Each corner's camber to the road [rad], ``camber = body camber - side * roll`` (the
    roll of the corner's axle [rad], (R, 2); taken as 0 without ``with_roll``), and its
    tyre's inclination (ISO-W) [rad], ``inclination = -side * camber``; written to
    ``camber`` and ``inclination`` (R, 4)."""
    for r in range(body_camber_rad.shape[0]):
        for k in range(4):
            side = 1.0 if k % 2 == 0 else -1.0
            ph = roll_rad[r, k // 2] if with_roll else 0.0
            c = body_camber_rad[r, k] - side * ph
            camber[r, k] = c
            inclination[r, k] = (-side) * c
