"""Tyre models: one interface (``TireModel``), several models.

All inputs are numpy-broadcast, SI and radians; forces are in the tyre's own
ISO-W (TYDEX W) frame. A right-side wheel uses ``tire.mirrored()``.
"""

from __future__ import annotations

from . import builders as _builders  # noqa: F401  (registers the builders)
from .base import MirroredTire, TireForces, TireModel
from .linear import LinearTire
from .load_sensitive import LoadSensitiveTire
from .magic_formula import MagicFormula
from .tir import TirFile, read_tir

__all__ = ["LinearTire", "LoadSensitiveTire", "MagicFormula", "MirroredTire", "TirFile",
           "TireForces", "TireModel", "read_tir"]
