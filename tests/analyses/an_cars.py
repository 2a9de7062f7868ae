"""Cars for the analysis tests: the minimal example and a load-sensitive variant of it."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
MINIMAL = REPO / "examples" / "minimal" / "vehicle.toml"
EXAMPLES = sorted((REPO / "examples").glob("*/vehicle.toml"))

#: overrides that turn the minimal car's linear tyres into saturating load-sensitive ones
LOAD_SENSITIVE = {
    "front.tire.type": "load_sensitive", "front.tire.nominal_load_N": 1300.0,
    "front.tire.friction_coefficient": 1.5, "front.tire.friction_load_sensitivity": -0.15,
    "rear.tire.type": "load_sensitive", "rear.tire.nominal_load_N": 1600.0,
    "rear.tire.friction_coefficient": 1.5, "rear.tire.friction_load_sensitivity": -0.15,
}


@lru_cache(maxsize=8)
def minimal(**kw):
    from fourdof.vehicle.loader import load_vehicle

    return load_vehicle(MINIMAL, overrides=dict(kw) or None)


@lru_cache(maxsize=8)
def load_sensitive(bar: float | None = None):
    from fourdof.vehicle.loader import load_vehicle

    ov = dict(LOAD_SENSITIVE)
    if bar is not None:
        ov["front.bar.bench_rate_N_per_m"] = bar
    return load_vehicle(MINIMAL, overrides=ov)
