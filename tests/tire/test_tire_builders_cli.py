"""Registry builders for [front.tire] tables and the ``fourdof tire`` command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from tire_paths import EXAMPLE_TIRES

from fourdof.cli import main
from fourdof.config import Section
from fourdof.errors import InputError
from fourdof.registry import TIRE_TYPES
from fourdof.tire import LinearTire, LoadSensitiveTire, MagicFormula

D = math.pi / 180.0


def _build(data, tmp_path=None, side="left"):
    file = (tmp_path / "car.toml") if tmp_path else "car.toml"
    return TIRE_TYPES.get(data["type"])(Section(data, file=file, path="front.tire"), side=side)


def test_linear_builder():
    t = _build({"type": "linear", "cornering_stiffness_N_per_deg": 1500,
                "camber_stiffness_N_per_deg": "60 N/deg", "vertical_rate_N_per_m": 250000})
    assert isinstance(t, LinearTire)
    assert float(t.cornering_stiffness(4000)) == pytest.approx(-1500 / D)
    assert float(t.lateral_force(0.0, 1 * D, 4000)) == pytest.approx(-60.0)
    assert t.vertical_stiffness_N_per_m == 250000
    t2 = _build({"type": "linear", "cornering_stiffness_N_per_rad": 80000}, side="right")
    assert t2.C_alpha == 80000  # builders never mirror


@pytest.mark.parametrize("data,key", [
    ({"type": "linear"}, "cornering_stiffness_N_per_deg"),
    ({"type": "linear", "cornering_stiffness_N_per_deg": 1, "cornering_stiffness_N_per_rad": 1},
     "cornering_stiffness_N_per_rad"),
    ({"type": "linear", "cornering_stiffness_N_per_deg": -5}, "cornering_stiffness_N_per_deg"),
    ({"type": "linear", "cornering_stiffness_N_per_deg": 1500, "camber_stifness_N_per_deg": 2},
     "camber_stifness_N_per_deg"),
    ({"type": "load_sensitive", "nominal_load_N": 4000, "cornering_stiffness_N_per_deg": 1500},
     "friction_coefficient"),
    ({"type": "tir", "file": "missing.tir"}, "file"),
])
def test_builder_errors_name_the_key(data, key):
    with pytest.raises(InputError) as ei:
        _build(data)
    assert f"front.tire.{key}" in str(ei.value)


def test_load_sensitive_builder():
    t = _build({"type": "load_sensitive", "nominal_load_N": 4000,
                "cornering_stiffness_N_per_deg": 1500, "friction_coefficient": 1.7,
                "friction_load_sensitivity": -0.15, "camber_stiffness_N_per_deg": 40,
                "shape_factor": 1.4, "stiffness_peak_load_N": 9000})
    assert isinstance(t, LoadSensitiveTire)
    assert float(t.cornering_stiffness(4000)) == pytest.approx(-1500 / D)
    assert float(t.peak_lateral_force(4000)) == pytest.approx(1.7 * 4000)
    assert float(t.peak_lateral_force(8000)) == pytest.approx((1.7 - 0.15) * 8000)


def test_tir_builder_relative_path_and_options(tmp_path):
    (tmp_path / "tyres").mkdir()
    (tmp_path / "tyres" / "gt.tir").write_bytes((EXAMPLE_TIRES / "gt_slick.tir").read_bytes())
    t = _build({"type": "tir", "file": "tyres/gt.tir", "limits": "clip",
                "pressure_Pa": "1.9 bar"}, tmp_path)
    assert isinstance(t, MagicFormula) and t.limits == "clip"
    assert t.inflation_pressure_Pa == pytest.approx(1.9e5)
    ref = MagicFormula.from_tir(EXAMPLE_TIRES / "gt_slick.tir")
    assert float(t.lateral_force(0.05, 0, 3500)) == pytest.approx(
        float(ref.lateral_force(0.05, 0, 3500, pressure=1.9e5)))
    with pytest.raises(InputError, match="limits"):
        _build({"type": "tir", "file": "tyres/gt.tir", "limits": "clamp"}, tmp_path)


def test_cli_point_json(capsys):
    f = str(EXAMPLE_TIRES / "gt_slick.tir")
    assert main(["tire", f, "--load", "4000", "--slip", "4", "--camber", "-2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    t = MagicFormula.from_tir(f)
    assert out["Fy_N"] == pytest.approx(float(t.lateral_force(4 * D, -2 * D, 4000.0)))
    assert out["Fy_N"] < 0 and "Mz_Nm" in out and "Fx_N" in out
    assert main(["tire", f, "--slip", "30"]) == 0
    assert "warning" in capsys.readouterr().out


def test_cli_plot(tmp_path):
    png = tmp_path / "fy.png"
    assert main(["tire", str(EXAMPLE_TIRES / "ff_front_treaded.tir"), "--plot", str(png)]) == 0
    assert png.stat().st_size > 1000


def test_cli_bad_input_one_line(tmp_path, capsys):
    assert main(["tire", str(tmp_path / "none.tir")]) != 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not found" in err
    bad = tmp_path / "bad.tir"
    bad.write_text("[MODEL]\nFITTYP = 99\n[VERTICAL]\nFNOMIN = 4000\n[LATERAL_COEFFICIENTS]\n")
    assert main(["tire", str(bad)]) != 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "line 2" in err and "FITTYP" in err


def test_peak_helper_on_base_class_numeric():
    t = MagicFormula.from_tir(EXAMPLE_TIRES / "indy_front_slick.tir")
    fz = np.array([2000.0, 4200.0])
    peak = t.peak_lateral_force(fz)
    a = np.radians(np.linspace(-25, 25, 20001))
    brute = np.max(np.abs(t.lateral_force(a[:, None], 0.0, fz)), axis=0)
    np.testing.assert_allclose(peak, brute, rtol=1e-6)
