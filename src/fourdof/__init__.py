"""fourdof: the steady-state four-degree-of-freedom handling model of a racing car.

Conventions (ISO 8855 axes, signs, units, installation ratio and bar bench
rate) are stated once in ``fourdof.conventions``.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__", "load_vehicle", "solve", "solve_setups"]


def __getattr__(name: str):
    # lazy, so `import fourdof` stays light and blocks can be built in any order
    if name == "load_vehicle":
        from .vehicle.loader import load_vehicle

        return load_vehicle
    if name == "solve":
        from .solver import solve

        return solve
    if name == "solve_setups":
        from .setups import solve_setups

        return solve_setups
    raise AttributeError(name)
