"""The .tir reader: the reference files parse; units, defaults, duplicates; bad files fail clearly."""

from __future__ import annotations

import math
import re

import pytest
from tire_paths import DATA_NAMES, EXAMPLE_TIRES, data

from fourdof.errors import InputError
from fourdof.tire import MagicFormula, read_tir
from fourdof.tire.tir import MF_DEFAULTS, parse_tir_text

EXPECTED_VERSION = {"MagicFormula61_Parameters.tir": "6.1", "MagicFormula62_Parameters.tir": "6.2",
                    "MagicFormula52_Parameters.tir": "5.2", "tvd3_appendix3.tir": "6.1",
                    "Generic_Pac02Tire.tir": "5.2"}

GOOD = EXAMPLE_TIRES / "gt_slick.tir"

# the coefficient keys a usable file must give (docs/tire.md), with plausible values
REQUIRED_COEFFS = ("[LATERAL_COEFFICIENTS]\nPCY1 = 1.3\nPDY1 = 1.2\nPKY1 = -20\nPKY2 = 1.5\n"
                   "[LONGITUDINAL_COEFFICIENTS]\nPCX1 = 1.6\nPDX1 = 1.3\nPKX1 = 25\n"
                   "[ALIGNING_COEFFICIENTS]\nQBZ1 = 10\nQCZ1 = 1.2\nQDZ1 = 0.1\n")


@pytest.mark.parametrize("name", DATA_NAMES)
def test_reference_files_parse(name):
    tf = read_tir(data(name))
    assert tf.mf_version == EXPECTED_VERSION[name]
    assert tf.params["FNOMIN"] > 0
    tire = MagicFormula.from_tir(tf)
    assert math.isfinite(float(tire.lateral_force(0.05, 0.0, tire.nominal_load_N)))


def test_mass_kept_per_section_parameter_exposed():
    tf = read_tir(data("MagicFormula61_Parameters.tir"))
    assert tf.sections["UNITS"]["MASS"] == "kg"
    assert tf.sections["INERTIA"]["MASS"] == pytest.approx(17.451)
    assert tf.params["MASS"] == pytest.approx(17.451)
    assert tf.lines[("INERTIA", "MASS")] == 39


def test_attributes_of_reference_file():
    t = MagicFormula.from_tir(data("MagicFormula61_Parameters.tir"))
    assert t.nominal_load_N == pytest.approx(6752.0, rel=1e-3)
    assert t.unloaded_radius_m == pytest.approx(0.3943, rel=1e-3)
    assert t.inflation_pressure_Pa == pytest.approx(260000.0, rel=1e-6)


def test_crlf_and_lf_give_the_same(tmp_path):
    text = GOOD.read_text()
    a = parse_tir_text(text.replace("\r\n", "\n"), "lf.tir")
    b = parse_tir_text(text.replace("\r\n", "\n").replace("\n", "\r\n"), "crlf.tir")
    assert a.params == b.params and a.lines == b.lines


def test_missing_optional_keys_take_mfeval_defaults():
    text = re.sub(r"^PKY4 .*$", "", GOOD.read_text(), flags=re.M)
    text = re.sub(r"^\[SCALING_COEFFICIENTS\][\s\S]*?(?=\$)", "", text, flags=re.M)
    tf = parse_tir_text(text, "x.tir")
    assert "PKY4" not in tf.params and "LMUY" not in tf.params
    t = MagicFormula.from_tir(tf)
    assert t.params["PKY4"] == MF_DEFAULTS["PKY4"] == 2.0
    assert t.params["LMUY"] == 1.0


def test_quoted_strings_and_comments():
    text = ("[MDI_HEADER]\nFILE_TYPE = 'tir'  $ description\n! comment line\n"
            "$ description line\n[MODEL]\nFITTYP = 61 ! trailing comment\n"
            "TYRESIDE = \"LEFT\"\nNOTE = 'a $ inside quotes'\n[VERTICAL]\nFNOMIN = 4000\n"
            "[DIMENSION]\nUNLOADED_RADIUS = 0.3\n" + REQUIRED_COEFFS)
    tf = parse_tir_text(text, "q.tir")
    assert tf.params["FILE_TYPE"] == "tir"
    assert tf.params["TYRESIDE"] == "LEFT"
    assert tf.params["NOTE"] == "a $ inside quotes"
    assert tf.params["FITTYP"] == 61


def _units_file(length, force, angle, pressure=None, mass="'kg'"):
    text = GOOD.read_text()
    units = (f"[UNITS]\nLENGTH = {length}\nFORCE = {force}\nANGLE = {angle}\nMASS = {mass}\n"
             f"TIME = 'second'\n" + (f"PRESSURE = {pressure}\n" if pressure else ""))
    return re.sub(r"\[UNITS\][\s\S]*?(?=\$)", units, text)


def test_non_si_units_are_converted():
    base = parse_tir_text(GOOD.read_text(), "si.tir").params
    tf = parse_tir_text(_units_file("'mm'", "'kN'", "'deg'", "'psi'"), "x.tir")
    p = tf.params
    assert p["UNLOADED_RADIUS"] == pytest.approx(base["UNLOADED_RADIUS"] * 1e-3)
    assert p["FNOMIN"] == pytest.approx(base["FNOMIN"] * 1e3)
    assert p["VERTICAL_STIFFNESS"] == pytest.approx(base["VERTICAL_STIFFNESS"] * 1e3 / 1e-3)
    assert p["ALPMAX"] == pytest.approx(base["ALPMAX"] * math.pi / 180)
    assert p["NOMPRES"] == pytest.approx(base["NOMPRES"] * 6894.757293168)
    assert p["PKY1"] == base["PKY1"]  # coefficients are dimensionless
    tf = parse_tir_text(_units_file("'inch'", "'lbf'", "'radians'"), "x.tir")
    assert tf.params["UNLOADED_RADIUS"] == pytest.approx(base["UNLOADED_RADIUS"] * 0.0254)
    assert tf.params["NOMPRES"] == pytest.approx(base["NOMPRES"] * 4.4482216152605 / 0.0254**2)
    for pu, f in (("'kPa'", 1e3), ("'bar'", 1e5)):
        tf = parse_tir_text(_units_file("'meter'", "'newton'", "'radian'", pu), "x.tir")
        assert tf.params["INFLPRES"] == pytest.approx(base["INFLPRES"] * f)


@pytest.mark.parametrize("fittyp,version", [(61, "6.1"), (62, "6.2"), (6, "5.2"), (21, "5.2")])
def test_fittyp_versions(fittyp, version):
    text = re.sub(r"^FITTYP .*$", f"FITTYP = {fittyp}", GOOD.read_text(), flags=re.M)
    assert parse_tir_text(text, "x.tir").mf_version == version


def test_pac2002_without_fittyp_is_mf52():
    text = re.sub(r"^FITTYP .*$", "PROPERTY_FILE_FORMAT = 'PAC2002'", GOOD.read_text(),
                  flags=re.M)
    assert parse_tir_text(text, "x.tir").mf_version == "5.2"


def _line_of(text, key):
    for n, line in enumerate(text.splitlines(), 1):
        if line.split("=")[0].strip() == key:
            return n
    raise AssertionError(key)


def _expect(path, *, line, key):
    with pytest.raises(InputError) as ei:
        read_tir(path)
    e = ei.value
    msg = str(e)
    assert str(path) in msg and f"line {line}" in msg and f"'{key}'" in msg, msg
    assert e.line == line and e.key == key
    assert "\n" not in msg


def test_missing_section(tmp_path):
    text = GOOD.read_text()
    text = re.sub(r"\[LATERAL_COEFFICIENTS\][\s\S]*?(?=\$-+aligning)", "", text)
    p = tmp_path / "nolat.tir"
    p.write_text(text)
    _expect(p, line=len(text.splitlines()), key="[LATERAL_COEFFICIENTS]")


def test_unknown_fittyp(tmp_path):
    text = re.sub(r"^FITTYP .*$", "FITTYP = 7", GOOD.read_text(), flags=re.M)
    p = tmp_path / "fit.tir"
    p.write_text(text)
    _expect(p, line=_line_of(text, "FITTYP"), key="FITTYP")


def test_missing_fittyp(tmp_path):
    text = re.sub(r"^FITTYP .*$", "", GOOD.read_text(), flags=re.M)
    p = tmp_path / "nofit.tir"
    p.write_text(text)
    with pytest.raises(InputError, match="FITTYP"):
        read_tir(p)


def test_non_numeric_value(tmp_path):
    text = re.sub(r"^PDY1 .*$", "PDY1 = 1.6x   $ friction", GOOD.read_text(), flags=re.M)
    p = tmp_path / "nan.tir"
    p.write_text(text)
    _expect(p, line=_line_of(text, "PDY1"), key="PDY1")


def test_truncated_mid_line(tmp_path):
    text = GOOD.read_text()
    cut = text.index("PKY1")
    text = text[:cut] + "PKY1                     = "
    p = tmp_path / "trunc.tir"
    p.write_text(text)
    _expect(p, line=len(text.splitlines()), key="PKY1")


def test_truncated_before_lateral_section(tmp_path):
    text = GOOD.read_text()
    text = text[: text.index("[LATERAL_COEFFICIENTS]") - 3]
    p = tmp_path / "trunc2.tir"
    p.write_text(text)
    _expect(p, line=len(text.splitlines()), key="[LATERAL_COEFFICIENTS]")


def test_unclosed_quote_and_unknown_unit(tmp_path):
    text = GOOD.read_text().replace("TYRESIDE                 = 'LEFT'", "TYRESIDE = 'LEFT")
    p = tmp_path / "q.tir"
    p.write_text(text)
    _expect(p, line=_line_of(text, "TYRESIDE"), key="TYRESIDE")
    text = _units_file("'furlong'", "'newton'", "'radians'")
    p.write_text(text)
    _expect(p, line=_line_of(text, "LENGTH"), key="LENGTH")


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_tir(tmp_path / "nope.tir")
