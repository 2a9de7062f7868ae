"""The options a solve accepts, without the engine.

``fourdof.solver.options`` (``SolveOptions``, ``OperatingPoint``) checks its fields with the
functions here, and the command line checks its arguments with the same functions before it
imports the engine, so a bad ``--tolerance`` is refused at the same bound, with the same
sentence, in a fraction of the start time (the operating point's own ranges stay in
``fourdof.solver.options``; the CLI holds its points to the sweeps' narrower ones,
``fourdof.sweep_ranges``).
"""

from __future__ import annotations

from .errors import InputError

#: ``SolveOptions`` choices
METHODS = ("newton", "fixed-point")
LOADS = ("full", "rigid_split", "static")
KINEMATICS = ("full", "static")
DRIVES = ("reported", "combined")
AEROS = ("constant", "map")

MAX_TOLERANCE = 1e-3
"""Largest accepted tolerance on the scaled residuals: a looser one can pass a starting
estimate (off by up to some per cent of the weight) as converged."""

MAX_ITERATIONS_CAP = 100_000
"""Largest accepted iteration cap."""

def _quoted(choices: tuple[str, ...]) -> str:
    q = [f"'{c}'" for c in choices]
    return q[0] if len(q) == 1 else ", ".join(q[:-1]) + " or " + q[-1]


def check_solve_options(*, method: str = "newton", tolerance: float = 1e-9,
                        max_iterations: int | None = None, relaxation: float = 1.0,
                        loads: str = "full", kinematics: str = "full",
                        drive: str = "reported", aero: str = "constant") -> None:
    """Refuse solve options that cannot mean what they say: one ``InputError`` sentence whose
    ``key`` is the field (``SolveOptions`` raises it; the CLI names the flag)."""
    if method not in METHODS:
        raise InputError(f"method '{method}' is not known, expected {_quoted(METHODS)}",
                         key="method")
    if not (isinstance(relaxation, int | float) and 0.0 < relaxation <= 1.0):
        raise InputError(f"found relaxation {relaxation}, expected a value in (0, 1]",
                         key="relaxation")
    if loads not in LOADS:
        raise InputError(f"found loads '{loads}', expected {_quoted(LOADS)}", key="loads")
    if drive not in DRIVES:
        raise InputError(f"drive '{drive}' is not known, expected {_quoted(DRIVES)}",
                         key="drive")
    if aero not in AEROS:
        raise InputError(f"aero '{aero}' is not known, expected {_quoted(AEROS)}", key="aero")
    if kinematics not in KINEMATICS:
        raise InputError(f"found kinematics '{kinematics}', expected {_quoted(KINEMATICS)}",
                         key="kinematics")
    if kinematics == "static" and loads == "full":
        raise InputError("found kinematics 'static' with loads 'full', expected loads "
                         "'static' or 'rigid_split': with the roll model on, the springs act "
                         "through the kinematics, and frozen kinematics leave the body "
                         "without stiffness", key="kinematics")
    if not (isinstance(tolerance, int | float) and 0.0 < tolerance <= MAX_TOLERANCE):
        raise InputError(f"found tolerance {tolerance:g}, expected a value in "
                         f"(0, {MAX_TOLERANCE:g}] (the scaled residuals of a starting "
                         "estimate are already about 1e-2, so a looser tolerance would pass "
                         "them unsolved)", key="tolerance")
    mi = max_iterations
    if mi is not None and (isinstance(mi, bool) or not isinstance(mi, int)
                           or not 1 <= mi <= MAX_ITERATIONS_CAP):
        raise InputError(f"found max_iterations {mi!r}, expected a whole number from 1 to "
                         f"{MAX_ITERATIONS_CAP} (or none for the method's default)",
                         key="max_iterations")



def check_point_signs(ay: float | None, speed: float | None, radius: float | None) -> None:
    """Refuse two operating-point quantities that no steady turn has (``OperatingPoint``'s
    rule, one sentence, ``key`` "ay"): with the radius, a lateral acceleration ``ay`` that is
    zero or of the other sign (left turns positive); with the speed, a zero one (straight
    running has no radius). Units: m/s^2, m/s, m (the signs and zeros do not depend on them)."""
    if ay is None:
        return
    if radius is not None and speed is None and (ay == 0 or (ay > 0) != (radius > 0)):
        raise InputError(f"lateral acceleration {ay} m/s^2 and radius {radius} m must be "
                         "non-zero with the same sign (left turns positive)", key="ay")
    if speed is not None and radius is None and ay == 0:
        raise InputError("lateral acceleration must be non-zero when speed is given "
                         "(straight running has no radius)", key="ay")
