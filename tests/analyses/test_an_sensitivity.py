"""Sensitivity: ranges, base values, 1-D and 2-D grids."""

from __future__ import annotations

import numpy as np
import pytest
from an_cars import minimal

from fourdof.analyses.sensitivity import base_value, parse_range, sensitivity
from fourdof.errors import InputError


def test_parse_range():
    v, f = parse_range("0.5x:2x", 4)
    assert f and v == pytest.approx([0.5, 1.0, 1.5, 2.0])
    v, f = parse_range("5000:20000", 3)
    assert not f and v == pytest.approx([5000, 12500, 20000])
    for bad in ("0.5x:20000", "1:1", "a:b", "5000", "-1x:2x"):
        with pytest.raises(InputError):
            parse_range(bad, 3)
    with pytest.raises(InputError):
        parse_range("1:2", 1)


def test_base_value_from_the_file_and_units():
    v = minimal()
    assert base_value(v, "front.bar.bench_rate_N_per_m") == 20000
    v2 = minimal(**{"front.spring.rate_N_per_m": "60 N/mm"})
    assert base_value(v2, "front.spring.rate_N_per_m") == pytest.approx(60000)
    with pytest.raises(InputError, match="absolute range"):
        base_value(v, "rear.bar.bench_rate_N_per_m")


def test_one_dimensional_front_bar():
    res = sensitivity(minimal(), "front.bar.bench_rate_N_per_m", "0.5x:2x", 3, workers=1)
    assert res.values[0] == pytest.approx([10000, 25000, 40000])
    assert np.all(np.diff(res.front_share) > 0)  # stiffer front bar -> more front share
    df = res.to_pandas()
    assert len(df) == 3 and "understeer_deg_per_g" in df and "limit_g" in df
    assert res.to_dict()["rows"][0]["front.bar.bench_rate_N_per_m"] == 10000


def test_two_dimensional_grid_in_processes():
    res = sensitivity(minimal(), "front.bar.bench_rate_N_per_m", "5000:20000", 2,
                      param2="rear.spring.rate_N_per_m", range2="0.9x:1.1x", steps2=2, workers=2,
                      cap_g=1.0)
    assert res.shape == (2, 2)
    assert np.all(np.isfinite(res.understeer_deg_per_g))
    ser = sensitivity(minimal(), "front.bar.bench_rate_N_per_m", "5000:20000", 2,
                      param2="rear.spring.rate_N_per_m", range2="0.9x:1.1x", steps2=2, workers=1,
                      cap_g=1.0)
    assert res.understeer_deg_per_g == pytest.approx(ser.understeer_deg_per_g)
    import matplotlib.pyplot as plt

    fig = res.plot()
    plt.close(fig)


def test_bad_parameters():
    v = minimal()
    with pytest.raises(InputError):
        sensitivity(v, "front", "1:2", 2)
    with pytest.raises(InputError, match="cannot be built"):
        sensitivity(v, "front.bar.bench_rate_N_per_m", "-1000:-500", 2, workers=1)
    with pytest.raises(InputError):
        sensitivity(v, "front.bar.bench_rate_N_per_m", "1x:2x", 2, param2="front.bar.bench_rate_N_per_m",
                    range2="1x:2x")


def test_a_value_without_a_sweep_prints_n_a_not_nan(monkeypatch):
    import json
    import re

    from fourdof.analyses import sensitivity as mod
    from fourdof.io import dumps_json

    real = mod._run_one

    def one_fails(source_data, source_file, overrides, *a, **k):
        if overrides.get("front.bar.bench_rate_N_per_m") == 40000:
            return {"no_sweep": "the first point could not be solved"}
        return real(source_data, source_file, overrides, *a, **k)

    monkeypatch.setattr(mod, "_run_one", one_fails)
    res = sensitivity(minimal(), "front.bar.bench_rate_N_per_m", "0.5x:2x", 3, workers=1)
    text = res.table()
    assert not re.search(r"\bnan\b", text, re.IGNORECASE)
    last = text.splitlines()[-1]
    assert "n/a" in last and "no sweep: the first point could not be solved" in last
    rows = json.loads(dumps_json(res.to_dict()), parse_constant=lambda c: 1 / 0)["rows"]
    assert rows[-1]["limit_g"] is None and rows[0]["limit_g"] > 0
