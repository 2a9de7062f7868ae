"""Property tests of the [mass] table: loads add up to m g and reproduce the CG they came from."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fourdof.conventions import G0
from fourdof.vehicle.loader import load_vehicle_data

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "minimal" / "vehicle.toml"
BASE = tomllib.loads(EXAMPLE.read_text())


def _moments(v):
    y = np.array([v.front.track_m / 2, -v.front.track_m / 2,
                  v.rear.track_m / 2, -v.rear.track_m / 2])
    x = np.array([0.0, 0.0, -v.wheelbase_m, -v.wheelbase_m])
    f = v.static_loads_N
    return f.sum(), (f * x).sum() / f.sum(), (f * y).sum() / f.sum()


@settings(max_examples=40, deadline=None)
@given(w=st.lists(st.floats(100, 250), min_size=4, max_size=4),
       driver=st.one_of(st.none(), st.tuples(st.floats(50, 100), st.floats(-2.6, 0.0),
                                             st.floats(-0.3, 0.3), st.floats(0.2, 0.5))))
def test_corner_weights_and_driver_balance(w, driver):
    data = {**BASE, "mass": {k: v for k, v in BASE["mass"].items()
                             if k not in ("total_kg", "front_weight_fraction")}}
    data["mass"]["corner_weights_kg"] = dict(zip(("FL", "FR", "RL", "RR"), w))
    if driver is not None:
        m, x, y, h = driver
        data["mass"]["driver"] = {"mass_kg": m, "x_m": x, "y_m": y, "height_m": h}
    v = load_vehicle_data(data, source=str(EXAMPLE), base_dir=EXAMPLE.parent)
    total = sum(w) + (driver[0] if driver else 0.0)
    W, x_cg, y_cg = _moments(v)
    assert v.mass.total_kg == pytest.approx(total)
    assert W == pytest.approx(total * G0)
    assert v.mass.cg_x_m == pytest.approx(x_cg, abs=1e-12)
    assert v.mass.cg_y_m == pytest.approx(y_cg, abs=1e-12)


@settings(max_examples=40, deadline=None)
@given(f=st.floats(0.3, 0.7), y=st.floats(-0.1, 0.1), m=st.floats(400, 1600))
def test_total_mass_form_reproduces_its_cg(f, y, m):
    data = {**BASE, "mass": {**BASE["mass"], "total_kg": m, "front_weight_fraction": f,
                             "cg_lateral_m": y}}
    v = load_vehicle_data(data, source=str(EXAMPLE), base_dir=EXAMPLE.parent)
    W, x_cg, y_cg = _moments(v)
    assert W == pytest.approx(m * G0)
    assert x_cg == pytest.approx(-(1 - f) * v.wheelbase_m)
    assert y_cg == pytest.approx(y, abs=1e-12)
