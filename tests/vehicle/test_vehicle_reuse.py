"""Rebuilding one car many times (``loader.reusing_builds``): only what an override touches.

Inside the block every section built from an unchanged (or an equal) raw table is the one
built before, a changed one is built by the same code, and the cars equal the ones built
outside the block, notes and errors included.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fourdof.errors import InputError
from fourdof.registry import reused, reusing_values
from fourdof.solver.assembly import Assembly
from fourdof.solver.options import OperatingPoint
from fourdof.vehicle.loader import load_vehicle, reusing_builds, with_overrides
from fourdof.vehicle.overrides import apply_overrides
from fourdof.vehicle.reuse import _frozen

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
FF = EXAMPLES / "formula_ford_a" / "vehicle.toml"
MINIMAL = EXAMPLES / "minimal" / "vehicle.toml"


def test_apply_overrides_copies_only_the_path_it_edits():
    data = {"front": {"spring": {"rate_N_per_m": 1}, "bar": {"bench_rate_N_per_m": 2}},
            "rear": {"spring": {"rate_N_per_m": 3}}}
    out = apply_overrides(data, {"front.spring.rate_N_per_m": 5})
    assert out["front"]["spring"] == {"rate_N_per_m": 5}
    assert data["front"]["spring"] == {"rate_N_per_m": 1}  # the input is untouched
    assert out["rear"] is data["rear"]  # untouched tables are shared ...
    assert out["front"]["bar"] is data["front"]["bar"]
    assert out["front"] is not data["front"]  # ... the ones on the path are copies
    # two keys in one table: the table is copied once and both are set in the copy
    out2 = apply_overrides(data, {"front.spring.rate_N_per_m": 5, "front.spring.x_m": 1})
    assert out2["front"]["spring"] == {"rate_N_per_m": 5, "x_m": 1}
    assert data["front"]["spring"] == {"rate_N_per_m": 1}


def test_frozen_tells_apart_what_reads_differently():
    keys = [_frozen(v) for v in ({"a": 1}, {"a": 1.0}, {"a": True}, {"a": "1"}, {"a": [1]},
                                 {"a": 0.0}, {"a": -0.0}, {"b": 1})]
    assert len(set(keys)) == len(keys)
    assert _frozen({"a": [1.5, {"b": "x"}]}) == _frozen({"a": [1.5, {"b": "x"}]})


@pytest.mark.parametrize("path, ov", [
    (FF, {"front.spring.rate_N_per_m": 40e3, "front.tire_pressure_kPa": 140}),
    (FF, {"rear.spring.rate_N_per_m": 60e3, "mass.cg_height_m": 0.33}),
    (MINIMAL, {"front.bar.bench_rate_N_per_m": 9000, "aero.downforce_area_m2": 0.4}),
])
def test_cars_built_inside_the_block_equal_the_ones_built_outside(path, ov):
    base = load_vehicle(path)
    alone = with_overrides(base, ov)
    with reusing_builds():
        first = with_overrides(base, {k: v * 1.1 for k, v in ov.items()})
        inside = with_overrides(base, ov)
        again = with_overrides(base, dict(ov))  # equal tables: the same sections
    assert first != inside
    assert inside.front.kinematics is first.front.kinematics  # shared models
    assert inside.front is again.front and inside.rear is again.rear
    for a, b in ((alone.front, inside.front), (alone.rear, inside.rear)):
        assert (a.track_m, a.springs, a.bar, a.bump_stops, a.pressure_Pa) == \
               (b.track_m, b.springs, b.bar, b.bump_stops, b.pressure_Pa)
    assert alone.mass == inside.mass and alone.aero == inside.aero
    assert alone.notes == inside.notes
    assert alone.source_data == inside.source_data
    # the assemblies (shared constants inside the block) give the same residuals
    X = np.linspace(-0.01, 0.01, 10)
    X[6:] = alone.static_loads_N
    op = OperatingPoint.from_any(ay=5.0, radius=50.0)
    with reusing_builds():
        a_in = Assembly(inside)
    np.testing.assert_array_equal(Assembly(alone).evaluate(X, op), a_in.evaluate(X, op))
    np.testing.assert_array_equal(Assembly(alone).initial_state(op), a_in.initial_state(op))


def test_notes_are_replayed_for_every_car():
    base = load_vehicle(MINIMAL)
    with reusing_builds():
        cars = [with_overrides(base, {"rear.spring.rate_N_per_m": r}) for r in (6e4, 7e4)]
    assert cars[0].notes == cars[1].notes == with_overrides(
        base, {"rear.spring.rate_N_per_m": 6e4}).notes
    assert cars[0].notes  # the minimal car's file leaves things to note


def test_an_invalid_value_raises_as_outside_the_block_each_time():
    base = load_vehicle(FF)
    bad = {"front.spring.rate_N_per_m": -5.0}
    with pytest.raises(InputError) as outside:
        with_overrides(base, bad)
    with reusing_builds():
        with_overrides(base, {"front.spring.rate_N_per_m": 40e3})
        for _ in range(2):
            with pytest.raises(InputError) as inside:
                with_overrides(base, bad)
            assert str(inside.value) == str(outside.value)


def test_reused_keys_owners_by_identity_and_keeps_no_failure():
    calls = []

    def compute(v):
        calls.append(v)
        if v == "bad":
            raise ValueError(v)
        return v

    a, b = [1.0], [1.0]  # equal, not the same
    assert reused((a,), "k", lambda: compute("x")) == "x"  # no block: computed every time
    assert reused((a,), "k", lambda: compute("x")) == "x"
    assert len(calls) == 2
    with reusing_values():
        assert reused((a,), "k", lambda: compute("a")) == "a"
        assert reused((a,), "k", lambda: compute("other")) == "a"
        assert reused((b,), "k", lambda: compute("b")) == "b"
        assert reused((a,), "k2", lambda: compute("k2")) == "k2"
        for _ in range(2):
            with pytest.raises(ValueError):
                reused((a,), "bad", lambda: compute("bad"))
    assert calls == ["x", "x", "a", "b", "k2", "bad", "bad"]
    assert reused((a,), "k", lambda: compute("after")) == "after"  # the memo is gone


def test_a_number_accepted_again_keeps_its_sign_and_its_checks():
    import math

    from fourdof.config import Section

    with reusing_values():
        for raw in (0.0, -0.0, 2.5, 2.5):
            got = Section({"x_m": raw}, file="f.toml").number("x_m")
            assert got == raw and math.copysign(1.0, got) == math.copysign(1.0, raw)
        Section({"x_m": 2.5}, file="f.toml").number("x_m")  # accepted without limits ...
        with pytest.raises(InputError, match="at most"):  # ... is still checked against them
            Section({"x_m": 2.5}, file="f.toml").number("x_m", max=1.0)
        assert Section({"x_m": 2}, file="f.toml").number("x_m") == 2.0  # int and float apart
