"""The aero block: downforce front and rear and drag against speed and ride heights.

``ConstantAero`` (the ``[aero]`` coefficients) and ``AeroMap`` (an ``[aero.map]`` table or CSV,
C1 bicubic in front and rear ride height) in ``fourdof.aero.models``; the interpolation in
``fourdof.aero.interp``. Pure physics: the solver uses the constant coefficients by default
and the map with aero = "map" (``--aero map``, single points; ``fourdof.solver.assembly``), at
the solved ride heights.
"""

from .interp import Hermite1D, Hermite2D, knot_slopes
from .models import AERO_MODELS, AeroForces, AeroMap, AeroMapRangeError, ConstantAero

__all__ = ["AERO_MODELS", "AeroForces", "AeroMap", "AeroMapRangeError", "ConstantAero",
           "Hermite1D", "Hermite2D", "knot_slopes"]
