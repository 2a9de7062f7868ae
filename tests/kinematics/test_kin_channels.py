"""The solver's packed kinematics (``evaluate_channels``) equal the block's full ``evaluate``."""

from pathlib import Path

import numpy as np
import pytest

from fourdof.kinematics.base import channels_from_state
from fourdof.vehicle.loader import load_vehicle

REPO = Path(__file__).resolve().parents[2]
CARS = sorted((REPO / "examples").glob("*/vehicle.toml"))


@pytest.mark.parametrize("car", CARS, ids=[p.parent.name for p in CARS])
@pytest.mark.parametrize("frozen", [False, True])
def test_packed_channels_match_the_full_state(car, frozen):
    v = load_vehicle(car)
    rng = np.random.default_rng(7)
    for axle in v.axles:
        kin = axle.kinematics.frozen_motion_ratio() if frozen else axle.kinematics
        lo, hi = kin.travel_range_m
        lo, hi = max(lo, -0.03), min(hi, 0.03)
        tl = rng.uniform(lo, hi, (3, 5))
        tr = rng.uniform(lo, hi, (3, 5))
        fast = kin.evaluate_channels(tl, tr)
        ref = channels_from_state(kin.evaluate(tl, tr))
        np.testing.assert_allclose(fast.values, ref.values, rtol=0, atol=1e-12)
        np.testing.assert_allclose(fast.roll_centre_height_m, ref.roll_centre_height_m,
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(fast.roll_centre_lateral_m, ref.roll_centre_lateral_m,
                                   rtol=1e-9, atol=1e-9)
        for name in ("spring_jacobian", "bar_jacobian", "jacking_matrix"):
            f, r = getattr(fast, name), getattr(ref, name)
            if f is None:  # diagonal: the reference matrix must be too, with the channel values
                ch = {"spring_jacobian": 5, "bar_jacobian": 7, "jacking_matrix": 3}[name]
                np.testing.assert_allclose(r[..., 0, 1], 0.0, atol=0)
                np.testing.assert_allclose(r[..., 1, 0], 0.0, atol=0)
                np.testing.assert_allclose(r[..., 0, 0], fast.values[..., 0, ch], atol=1e-12)
                np.testing.assert_allclose(r[..., 1, 1], fast.values[..., 1, ch], atol=1e-12)
            else:
                np.testing.assert_allclose(f, r, atol=1e-12)


@pytest.mark.parametrize("car", CARS, ids=[p.parent.name for p in CARS])
def test_packed_elastic_forces_match_the_springs_block(car):
    from fourdof import springs
    from fourdof.solver import SolveOptions, get_assembly

    v = load_vehicle(car)
    asm = get_assembly(v, SolveOptions())
    rng = np.random.default_rng(3)
    for i, axle in enumerate(v.axles):
        travel = rng.uniform(-0.02, 0.02, (4, 2))
        st = asm.kin[i].evaluate(travel[:, 0], travel[:, 1])
        ch = asm.kin[i].evaluate_channels(travel[:, 0], travel[:, 1])
        ref = springs.elastic_forces(axle, st, travel, asm.preload[i], asm.Q0_gen[i])
        parts = springs.elastic_parts(axle, ch, travel, asm.preload[i], asm.Q0_gen[i])
        total = springs.elastic_total(axle, ch, travel, asm.preload[i], asm.Q0_gen[i])
        for name in ("spring", "bar", "bump_stop"):
            np.testing.assert_allclose(getattr(parts, name), getattr(ref, name), atol=1e-9)
        np.testing.assert_allclose(total, ref.total, atol=1e-9)
