"""Designs of experiments: sizes, bounds, items, seeds."""

from __future__ import annotations

import numpy as np
import pytest

from fourdof.errors import InputError
from fourdof.explore.design import build_design, design_digest
from fourdof.explore.plan import parse_plan


def _plan(design: dict):
    return parse_plan({"design": design, "analysis": {"type": "points", "point": [
        {"ay_g": 0.5, "radius_m": 50}]}, "parameter": [
        {"key": "front.bar.bench_rate_N_per_m", "range": [1000, 3000]},
        {"key": "front.kinematics.type", "levels": ["linear", "table", "double_wishbone"]},
        {"key": "rear.spring.rate_N_per_m", "inventory": ["250 lbf/in", "300 lbf/in"]}]})


@pytest.mark.parametrize(("design", "n"), [
    ({"type": "full_factorial", "levels": 4}, 4 * 3 * 2),
    ({"type": "latin_hypercube", "samples": 12}, 12),
    ({"type": "sobol", "samples": 16}, 16),
    ({"type": "halton", "samples": 9}, 9),
    ({"type": "morris", "samples": 5, "morris_levels": 4}, 5 * (3 + 1)),
    ({"type": "sobol_sa", "samples": 8}, 8 * (3 + 2)),
])
def test_design_sizes_bounds_and_items(design, n):
    d = build_design(_plan(design))
    assert len(d) == n and list(d["setup_id"]) == list(range(n))
    x = d["front.bar.bench_rate_N_per_m"]
    assert x.between(1000, 3000).all() and x.nunique() > 1
    assert set(d["front.kinematics.type"]) <= {"linear", "table", "double_wishbone"}
    lbf_in = 4.4482216152605 / 0.0254
    assert set(np.round(d["rear.spring.rate_N_per_m"] / lbf_in, 9)) <= {250.0, 300.0}
    assert design_digest(d) == design_digest(build_design(_plan(design)))  # seeded


def test_latin_hypercube_balances_the_items_and_the_seed_matters():
    d = build_design(_plan({"type": "latin_hypercube", "samples": 12}))
    assert d["front.kinematics.type"].value_counts().to_dict() == {
        "linear": 4, "table": 4, "double_wishbone": 4}
    other = build_design(_plan({"type": "latin_hypercube", "samples": 12, "seed": 1}))
    assert design_digest(d) != design_digest(other)


def test_full_factorial_is_every_combination():
    d = build_design(_plan({"type": "full_factorial", "levels": 3}))
    cols = ["front.bar.bench_rate_N_per_m", "front.kinematics.type", "rear.spring.rate_N_per_m"]
    assert not d.duplicated(cols).any()
    assert sorted(set(d[cols[0]])) == [1000.0, 2000.0, 3000.0]


def test_sobol_needs_a_power_of_two():
    with pytest.raises(InputError, match="power of 2"):
        _plan({"type": "sobol", "samples": 10})
