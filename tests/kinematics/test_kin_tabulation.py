"""The batched linkage solve reproduces the point-by-point tables it replaced.

``data/hardpoint_tables_pointwise.npz`` holds every tabulated channel of the shipped hardpoint
cars as the earlier solver produced them (one Newton solve per 2 mm travel step, marched out
from static). The batched continuation must give the same tables: 1e-9 m / 1e-9 rad (and
1e-9 on the dimensionless ratios and slopes).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fourdof.kinematics.builders import clear_corner_cache
from fourdof.kinematics.hardpoints import HardpointCorner
from fourdof.vehicle.loader import load_vehicle

DATA = Path(__file__).resolve().parent / "data" / "hardpoint_tables_pointwise.npz"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CARS = ("formula_ford_a", "formula_ford_b", "cart_indy", "imsa_gts", "winston_cup")


@pytest.fixture(scope="module")
def reference():
    with np.load(DATA) as z:
        return {k: z[k] for k in z.files}


def _value(corner: HardpointCorner, field: str):
    if field.startswith("exact."):
        return corner.exact[field[len("exact."):]]
    if field.startswith("alignment."):
        return corner.alignment[field[len("alignment."):]]
    return getattr(corner.curves, field)


@pytest.mark.parametrize("car", CARS)
def test_batched_tables_equal_the_point_by_point_tables(car, reference):
    clear_corner_cache()  # solve the linkages now, not from an earlier test's cache
    v = load_vehicle(EXAMPLES / car / "vehicle.toml")
    checked = 0
    for axle in (v.front, v.rear):
        for side in ("left", "right"):
            corner = getattr(axle.kinematics, side, None)
            if not isinstance(corner, HardpointCorner):
                continue
            prefix = f"{car}.{axle.name}.{side}."
            fields = [k[len(prefix):] for k in reference if k.startswith(prefix)]
            assert "camber_rad" in fields and "exact.spring_ir" in fields
            for f in fields:
                want = reference[prefix + f]
                got = np.asarray(_value(corner, f), float)
                assert got.shape == want.shape, f
                fin = np.isfinite(want)
                np.testing.assert_array_equal(np.isfinite(got), fin, err_msg=f)
                np.testing.assert_allclose(got[fin], want[fin], rtol=0, atol=1e-9, err_msg=f)
                checked += 1
    assert checked > 0
