"""Every number in a vehicle file has a finite physical range, checked in one place.

The issue's reproducers (each ended in a traceback or a NaN before), the
table's agreement with ``docs/vehicle_file.md``, every shipped example inside
the table, and every number of the minimal car refused just outside its range.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from pathlib import Path

import pytest

from fourdof.cli import main
from fourdof.config import Section
from fourdof.errors import InputError
from fourdof.units import from_si, parse_unit
from fourdof.vehicle.bounds import VEHICLE_BOUNDS, key_unit, normalise_key
from fourdof.vehicle.loader import load_vehicle, load_vehicle_data

REPO = Path(__file__).resolve().parents[2]
MINIMAL = REPO / "examples" / "minimal" / "vehicle.toml"
FF_A = REPO / "examples" / "formula_ford_a" / "vehicle.toml"
EXAMPLES = sorted((REPO / "examples").glob("*/vehicle.toml"))


def _check(capsys, *args: str) -> tuple[int, str, str]:
    rc = main(["check", *map(str, args)])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def _refused(capsys, args, key: str) -> str:
    rc, out, err = _check(capsys, *args)
    assert rc == 2, (rc, out, err)
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert f"key '{key}'" in err, err
    return err


# -- the issue's reproducers ---------------------------------------------------------------------
@pytest.mark.parametrize("setting, key, says", [
    ('mass.total_kg="1 km^400/km^399"', "mass.total_kg", "^400"),
    ("mass.total_kg=10000000000000000000", "mass.total_kg", "from 20 to 10000 kg"),
    ("front.bar.installation_ratio=1e300", "front.bar.installation_ratio", "from 0.05 to 5"),
    ("front.bar.bench_rate_N_per_m=1e300", "front.bar.bench_rate_N_per_m", "to 1e+07 N/m"),
    ("mass.total_kg=nan", "mass.total_kg", "NaN"),
    ("mass.total_kg=inf", "mass.total_kg", "infinity"),
    ("front.track_m=-inf", "front.track_m", "infinity"),
    ('front.spring.rate_N_per_m="1e400 N/m"', "front.spring.rate_N_per_m", "infinity"),
    ('front.spring.rate_N_per_m="1e300 kN/mm"', "front.spring.rate_N_per_m",
     "from 1000 to 1e+07 N/m"),
    ("mass.total_kg=1" + "0" * 5000, "mass.total_kg", "infinity"),
])
def test_issue_reproducers_through_set(capsys, setting, key, says):
    err = _refused(capsys, [MINIMAL, "--set", setting], key)
    assert says in err, err


def test_huge_torsional_rate_on_a_tiny_arm_is_refused_not_divided_by_zero(capsys):
    err = _refused(capsys, [MINIMAL, "--set", "front.bar.torsional_rate_N_m_per_deg=1e300",
                            "--set", "front.bar.arm_length_m=1e-200"], "front.bar.arm_length_m")
    assert "expected a value from 0.02 to 2 m" in err
    err = _refused(capsys, [MINIMAL, "--set", "front.bar.torsional_rate_N_m_per_deg=1e300",
                            "--set", "front.bar.arm_length_m=0.2"],
                   "front.bar.torsional_rate_N_m_per_deg")
    assert "expected a value from 0 to 100000 N*m/deg" in err


@pytest.mark.parametrize("arm", ["1e300", "1e-200", "0.001"])
def test_bar_arm_length_out_of_range(capsys, arm):
    err = _refused(capsys, [MINIMAL, "--set", "front.bar.torsional_rate_N_m_per_deg=300",
                            "--set", f"front.bar.arm_length_m={arm}"], "front.bar.arm_length_m")
    assert "from 0.02 to 2 m" in err


def test_a_bar_rate_worked_out_from_its_dimensions_is_bounded_too(capsys):
    # G pi d^4 / (32 L) / arm^2 = 79.3e9 * pi * 0.2^4 / (32 * 0.05) / 0.02^2 = 6.2e11 N/m
    err = _refused(capsys, [MINIMAL, "--set", "front.bar.diameter_m=0.2", "--set",
                            "front.bar.active_length_m=0.05", "--set",
                            "front.bar.arm_length_m=0.02"], "front.bar.diameter_m")
    assert "6.228e+11 N/m" in err and "from 0 to 1e+07 N/m" in err


def test_an_integer_too_long_for_python_in_the_file(capsys, tmp_path):
    p = tmp_path / "car.toml"
    p.write_text(MINIMAL.read_text().replace("total_kg = 600", "total_kg = 1" + "0" * 5000))
    rc, _, err = _check(capsys, p)
    assert rc == 2 and "Traceback" not in err and str(p) in err and err.count("\n") == 1


def test_a_huge_integer_given_in_the_api_is_refused():
    with pytest.raises(InputError, match=r"mass\.total_kg.*too large"):
        load_vehicle(MINIMAL, overrides={"mass.total_kg": 10**400})


def test_per_side_values_are_bounded_too(capsys):
    err = _refused(capsys, [MINIMAL, "--set", "front.static_camber_deg={left = 0, right = 1e300}"],
                   "front.static_camber_deg.right")
    assert "at most 15 deg" in err
    err = _refused(capsys, [MINIMAL, "--set", "front.spring.left.rate_N_per_m=1e12"],
                   "front.spring.left.rate_N_per_m")
    assert "from 1000 to 1e+07 N/m" in err


def test_inline_hardpoints_get_the_bound_of_a_length():
    hp = tomllib.loads((REPO / "examples" / "hardpoints" / "ff_front_outboard.toml")
                       .read_text(encoding="utf-8"))
    for k in ("title", "source", "notes", "representative"):
        hp.pop(k, None)
    data = tomllib.loads(FF_A.read_text(encoding="utf-8"))
    data["front"]["kinematics"] = {"type": "double_wishbone", "travel_range_mm": [-50, 50], **hp}
    hp["left"]["lower_outer_mm"][1] = 1e9
    with pytest.raises(InputError, match=r"front.kinematics.left.lower_outer_mm'.*from -10000 "
                                         r"to 10000 mm \(a length or position on the car\)"):
        load_vehicle_data(data, source=str(FF_A), base_dir=FF_A.parent)


def test_infinity_stays_allowed_where_it_means_rigid(capsys):
    rc, out, err = _check(capsys, MINIMAL, "--set", "chassis.torsional_stiffness_N_m_per_deg=inf",
                          "--set", "front.tire_vertical_rate_N_per_m=inf")
    assert rc == 0, err
    assert "nan" not in out.lower()


# -- the table: well formed, documented, holding the examples --------------------------------------
def test_every_bound_is_finite_and_ordered():
    for key, b in VEHICLE_BOUNDS.by_key.items():
        assert math.isfinite(b.lo) and math.isfinite(b.hi) and b.lo < b.hi, key
    for dim, b in VEHICLE_BOUNDS.by_dimension.items():
        assert math.isfinite(b.lo) and math.isfinite(b.hi) and b.lo < b.hi, dim


def _doc_rows() -> dict[str, tuple[float, float, str]]:
    text = (REPO / "docs" / "vehicle_file.md").read_text(encoding="utf-8")
    part = text.split("## Ranges", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in part.splitlines():
        m = re.match(r"^\| `([^`]+)` \| (\S+) \| (\S+) \| ([^|]*) \|", line)
        if m:
            rows[m.group(1)] = (float(m.group(2)), float(m.group(3)), m.group(4).strip())
    return rows


def test_the_docs_list_every_bound_in_the_keys_own_unit():
    rows = _doc_rows()
    assert set(rows) == set(VEHICLE_BOUNDS.by_key)
    for key, (lo, hi, unit) in rows.items():
        b = VEHICLE_BOUNDS.by_key[key]
        u = key_unit(key)
        assert unit == ("-" if u == "1" else u), key
        # the page gives 6 significant figures
        assert lo == pytest.approx(from_si(b.lo, u), rel=1e-5, abs=1e-12), key
        assert hi == pytest.approx(from_si(b.hi, u), rel=1e-5, abs=1e-12), key


def test_the_docs_list_the_ranges_by_kind_of_quantity():
    text = (REPO / "docs" / "vehicle_file.md").read_text(encoding="utf-8")
    part = text.split("## Ranges", 1)[1].split("\n## ", 1)[0]
    units = {"a length (m)": "m", "an angle (rad)": "rad", "a pure number": "1",
             "a mass (kg)": "kg", "a force (N)": "N", "a rate (N/m)": "N/m"}
    rows = {}
    for line in part.splitlines():
        m = re.match(r"^\| (a [^|]+?|an [^|]+?) \| (\S+) \| (\S+) \|$", line)
        if m:
            rows[units[m.group(1)]] = (float(m.group(2)), float(m.group(3)))
    assert len(rows) == len(VEHICLE_BOUNDS.by_dimension)
    for unit, (lo, hi) in rows.items():
        b = VEHICLE_BOUNDS.by_dimension[parse_unit(unit)[1]]
        assert (lo, hi) == (pytest.approx(b.lo, rel=1e-5), pytest.approx(b.hi, rel=1e-5)), unit
    assert f"magnitude of {VEHICLE_BOUNDS.generic.hi:g} in SI" in part


def test_keys_are_normalised_for_side_and_axle():
    assert normalise_key("front.spring.left.rate_N_per_m") == "axle.spring.rate_N_per_m"
    assert normalise_key("rear.static_camber_deg.right") == "axle.static_camber_deg"
    assert normalise_key("mass.driver.x_m") == "mass.driver.x_m"


@pytest.fixture
def bound_sources(monkeypatch):
    """Record (key, where its bound came from) for every number checked while loading."""
    seen: list[tuple[str, str]] = []
    orig = Section._check_bounds

    def spy(self, name, raw, value, unit):
        if self.bounds is not None and math.isfinite(value):
            seen.append((self.key(name), self.bounds.lookup(self.key(name), unit)[1]))
        return orig(self, name, raw, value, unit)

    monkeypatch.setattr(Section, "_check_bounds", spy)
    return seen


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.parent.name)
def test_every_example_is_inside_the_table(path, bound_sources):
    load_vehicle(path)
    assert bound_sources, "no number was checked against the table"
    assert not [k for k, src in bound_sources if src == "generic"]
    # only positions given inline as hardpoints may fall back to a kind of quantity
    loose = [k for k, src in bound_sources if src == "dimension"]
    assert all(".kinematics." in k for k in loose), loose


def _numeric_leaves(data, prefix=""):
    for k, v in data.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            yield from _numeric_leaves(v, key + ".")
        elif isinstance(v, int | float) and not isinstance(v, bool):
            yield key, v


MINIMAL_KEYS = list(_numeric_leaves(tomllib.loads(MINIMAL.read_text(encoding="utf-8"))))


@pytest.mark.parametrize("key, value", MINIMAL_KEYS, ids=[k for k, _ in MINIMAL_KEYS])
def test_every_number_of_the_minimal_car_is_refused_above_its_range(capsys, key, value):
    u = key_unit(key)
    b, src = VEHICLE_BOUNDS.lookup(key, u)
    assert src == "key", f"{key} has no entry of its own in the bounds table"
    above = from_si(b.hi, u) * 1.5 + 1.0
    rc, _, err = _check(capsys, MINIMAL, "--set", f"{key}={above!r}")
    assert rc == 2 and f"key '{key}'" in err and "Traceback" not in err, err


# -- reading the file ----------------------------------------------------------------------------
def test_a_utf8_bom_is_accepted(capsys, tmp_path):
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + MINIMAL.read_bytes())
    rc, _, err = _check(capsys, p)
    assert rc == 0, err
    assert load_vehicle(p).mass.total_kg == load_vehicle(MINIMAL).mass.total_kg


def test_a_fifo_a_device_and_a_directory_are_refused_without_reading(capsys, tmp_path):
    fifo = tmp_path / "car.fifo"
    os.mkfifo(fifo)  # would block forever if it were opened
    for path, says in ((fifo, "special file"), (Path("/dev/zero"), "special file"),
                       (tmp_path, "directory")):
        rc, _, err = _check(capsys, path)
        assert rc == 2 and says in err and str(path) in err and err.count("\n") == 1, err


def test_a_huge_file_is_refused_before_it_is_parsed(capsys, tmp_path):
    p = tmp_path / "huge.toml"
    with p.open("wb") as fh:
        fh.truncate(20_000_000)  # sparse: no disk used
    rc, _, err = _check(capsys, p)
    assert rc == 2 and "larger than 10 MB" in err, err


def test_a_file_that_is_not_utf8_is_refused(capsys, tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes(MINIMAL.read_bytes().replace(b"minimal", b"min\xe9mal"))
    rc, _, err = _check(capsys, p)
    assert rc == 2 and "not UTF-8" in err, err


# -- messages stay on one line -------------------------------------------------------------------
def test_a_value_with_a_line_break_is_shown_escaped(capsys):
    rc, _, err = _check(capsys, MINIMAL, "--set", 'rear.tire.type="lin\\near"')
    assert rc == 2 and err.count("\n") == 1 and "'lin\\near'" in err, err


def test_a_key_with_a_line_break_is_shown_escaped(capsys, tmp_path):
    p = tmp_path / "car.toml"
    p.write_text(MINIMAL.read_text().replace("[geometry]", '[geometry]\n"wheel\\nbase_m" = 2'))
    rc, _, err = _check(capsys, p)
    assert rc == 2 and err.count("\n") == 1 and "geometry.wheel\\nbase_m" in err, err


def test_a_referenced_file_that_is_a_directory_fifo_or_device_is_refused(capsys, tmp_path):
    fifo = tmp_path / "tyre.fifo"
    os.mkfifo(fifo)
    for target, says in (("", "a directory"), (str(tmp_path), "a directory"),
                         (str(fifo), "special file"), ("/dev/zero", "special file")):
        err = _refused(capsys, [MINIMAL, "--set", "front.tire.type=tir", "--set",
                                f'front.tire.file="{target}"'], "front.tire.file")
        assert says in err and str(MINIMAL) in err, err


def test_a_per_side_key_with_a_line_break_is_shown_escaped(capsys, tmp_path):
    p = tmp_path / "car.toml"
    p.write_text(MINIMAL.read_text().replace("[front.tire]", '[front.tire]\n"bad\\nkey" = {left = 1}'))
    rc, _, err = _check(capsys, p)
    assert rc == 2 and err.count("\n") == 1 and "front.tire.bad\\nkey" in err, err
