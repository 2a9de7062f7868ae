"""Random mutations of the shipped vehicle files, through ``fourdof check``.

Each mutation deletes a key or a table, sets a value to something wrong (a
wrong type, huge, negative, zero, tiny, NaN, infinite, a unit string that is
odd or of the wrong kind) or adds an unknown key. Whatever it is, ``fourdof
check`` either refuses it with one line naming the file and exit code 2 (no
traceback), or loads a car whose summary holds no NaN and no infinity.

The mutated file is written beside links to the examples' ``tires`` and
``hardpoints`` folders, so its relative paths still resolve. The tyre and
hardpoint files themselves are mutated by their own suites.
"""

from __future__ import annotations

import contextlib
import copy
import io
import math
import re
import tomllib
from pathlib import Path

import pytest
from fuzzhelpers import (
    CAR_FILE_RANGES,
    FAST,
    LARGE,
    all_floats,
    car_file_data,
    dump_toml,
    get_parent,
    leaf_paths,
    table_paths,
)
from hypothesis import event, given, settings
from hypothesis import strategies as st

from fourdof.cli import main
from fourdof.vehicle.loader import load_vehicle
from fourdof.vehicle.summary import vehicle_summary

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((REPO / "examples").glob("*/vehicle.toml"))
SOURCES = {p.parent.name: tomllib.loads(p.read_text(encoding="utf-8")) for p in EXAMPLES}



@pytest.fixture(scope="module")
def car_files(tmp_path_factory) -> dict[str, Path]:
    """Where each example's mutation is written: ``NAME/vehicle.toml`` beside links to the
    example's other files and to the shared ``tires`` and ``hardpoints`` folders."""
    work = tmp_path_factory.mktemp("fuzz-vehicle")
    for name in ("tires", "hardpoints"):
        (work / name).symlink_to(REPO / "examples" / name, target_is_directory=True)
    out = {}
    for path in EXAMPLES:
        d = work / path.parent.name
        d.mkdir()
        for other in path.parent.iterdir():
            if other.name != "vehicle.toml":
                (d / other.name).symlink_to(other)
        out[path.parent.name] = d / "vehicle.toml"
    return out


NASTY_NUMBERS = [0, -1, -1e-300, 1e-300, 1e300, -1e300, 10**19, -(10**19), 10**400,
                 math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-9, 5e5, -7.5]
NASTY_STRINGS = ["", " ", "abc", "1 km^400/km^399", "1e300 km", "5 lbf/in", "12 furlongs",
                 "3 m/s", "-2 deg", "45 %", "inf", "rigid", "nan", "1e999", "0x10", "1,5",
                 "1 m^-99", "from_tire", "linear", "double_wishbone", "../nowhere.tir",
                 "/dev/zero", "1" + "0" * 400, "\u00e9\u00e8", "1 N*m/deg", "\n", "1 mm mm"]


def wrong_values():
    return st.one_of(
        st.sampled_from(NASTY_NUMBERS),
        st.sampled_from(NASTY_STRINGS),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(min_value=-(10**25), max_value=10**25),
        st.booleans(),
        st.just([]), st.just([1, 2, 3]), st.just({}), st.just({"left": 1.0}),
        st.just({"left": math.nan, "right": 1.0}), st.just({"x": 1}),
        st.text(max_size=12),
    )


@st.composite
def mutations(draw):
    """(example name, mutated dict, description) for one random mutation."""
    name = draw(st.sampled_from(sorted(SOURCES)))
    data = copy.deepcopy(SOURCES[name])
    n = draw(st.integers(1, 3))
    done = []
    for _ in range(n):
        kind = draw(st.sampled_from(["delete", "set", "set", "set", "unknown", "drop_table",
                                     "scale"]))
        leaves = leaf_paths(data)
        if kind in ("delete", "set", "scale") and leaves:
            path = draw(st.sampled_from(leaves))
            parent = get_parent(data, path)
            if kind == "delete":
                del parent[path[-1]]
            elif kind == "scale":
                v = parent[path[-1]]
                if isinstance(v, int | float) and not isinstance(v, bool):
                    parent[path[-1]] = v * draw(st.sampled_from([-1, 0, 1e-6, 1e6, 1e200]))
            else:
                parent[path[-1]] = draw(wrong_values())
            done.append(f"{kind} {'.'.join(path)}")
        elif kind == "unknown":
            tp = draw(st.sampled_from(table_paths(data)))
            tab = data
            for p in tp:
                tab = tab[p]
            key = draw(st.sampled_from(["extra_key", "trak_m", "rate_N_per_m", "left", "bad\nkey",
                                        "type", "preload_N"]))
            tab[key] = draw(wrong_values())
            done.append(f"add {'.'.join((*tp, key))}")
        else:
            tps = [t for t in table_paths(data) if t]
            if tps:
                tp = draw(st.sampled_from(tps))
                del get_parent(data, tp)[tp[-1]]
                done.append(f"drop [{'.'.join(tp)}]")
    return name, data, "; ".join(done)


def _run_check(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(["check", *args])
    return rc, out.getvalue(), err.getvalue()


#: the hardpoint kinematics describes a corner with no bar linkage by a NaN bar ratio at static
#: alignment (the bar ratio then comes from the vehicle file, and the summary's own bar ratios
#: are finite and checked); ``--json`` writes it as null. The kinematics block's, not the loader's.
_KINEMATICS_NOT_APPLICABLE = ".static_alignment.bar_ir"
_NON_FINITE = re.compile(r"(?i)(?<![a-z])[+-]?(nan|inf)(?![a-z])")


def check_mutation(cars: dict[str, Path], case) -> None:
    name, data, what = case
    car = cars[name]
    try:
        text = dump_toml(data)
    except TypeError:
        return
    car.write_text(text, encoding="utf-8")
    rc, out, err = _run_check(str(car))
    event("refused" if rc else "accepted")
    if rc != 0:
        assert rc == 2, f"{what}: exit {rc}: {err}"
        assert "Traceback" not in err, f"{what}: {err}"
        lines = err.strip("\n").split("\n")
        assert len(lines) == 1, f"{what}: not one line: {err}"
        # the vehicle file, or the file of its own that it refers to (a hardpoint file, say)
        assert str(car.parent.parent) in err, f"{what}: the message names no file: {err}"
        return
    assert not _NON_FINITE.search(out), f"{what}: accepted, and the summary shows: {out}"
    summary = vehicle_summary(load_vehicle(car))
    bad = [(k, v) for k, v in all_floats(summary)
           if not math.isfinite(v) and not k.endswith(_KINEMATICS_NOT_APPLICABLE)]
    assert not bad, f"{what}: accepted, with non-finite values {bad[:5]}"


@settings(parent=FAST, max_examples=150)
@given(mutations())
def test_mutated_vehicle_files_are_refused_cleanly_or_load_finite(car_files, case):
    check_mutation(car_files, case)


@pytest.mark.fuzz
@LARGE
@given(mutations())
def test_fuzz_mutated_vehicle_files(car_files, case):
    check_mutation(car_files, case)


@pytest.mark.parametrize("name", sorted(SOURCES))
def test_the_writer_round_trips_every_example(car_files, name):
    """The fuzz suite's TOML writer gives back the same car (or it would test nothing)."""
    car_file = car_files[name]
    car_file.write_text(dump_toml(SOURCES[name]), encoding="utf-8")
    assert tomllib.loads(car_file.read_text(encoding="utf-8")) == SOURCES[name]
    rc, out, err = _run_check(str(car_file))
    assert rc == 0, err
    assert not _NON_FINITE.search(out)


# -- --set: the same values through the command line --------------------------------------------
SET_TEXTS = ["1e300", "-1e300", "nan", "inf", "-inf", "0", "-1", "1e-300", "10000000000000000000",
             "1" + "0" * 5000, '"1 km^400/km^399"', "1 km^400/km^399", "5 lbf/in", "12 furlongs",
             "true", "[1, 2]", "{left = 1}", "{left = nan, right = 1}", '""', "abc", "1e999",
             "'3 m/s'", "{}", "0x1F", "1_000", "+1.5e3", "-0.0"]


@st.composite
def set_options(draw):
    """(example name, [--set KEY=VALUE, ...]) with keys of the file (or near them)."""
    name = draw(st.sampled_from(sorted(SOURCES)))
    keys = [".".join(p) for p in leaf_paths(SOURCES[name])]
    items = []
    for _ in range(draw(st.integers(1, 2))):
        key = draw(st.one_of(st.sampled_from(keys),
                             st.sampled_from(keys).map(lambda k: k.rsplit(".", 1)[0] + ".left"),
                             st.sampled_from(["front.spring.left.rate_N_per_m",
                                              "mass.driver.mass_kg", "aero.front_share",
                                              "front.bar.arm_length_m",
                                              "rear.static_camber_deg.right"])))
        value = draw(st.one_of(st.sampled_from(SET_TEXTS),
                               st.floats().map(repr),
                               st.integers(-(10**30), 10**30).map(str)))
        items += ["--set", f"{key}={value}"]
    return name, items


def check_set(case) -> None:
    name, items = case
    path = REPO / "examples" / name / "vehicle.toml"
    rc, out, err = _run_check(str(path), *items)
    what = " ".join(items)
    if rc != 0:
        assert rc == 2 and "Traceback" not in err, f"{what}: exit {rc}: {err}"
        assert len(err.strip("\n").split("\n")) == 1, f"{what}: not one line: {err}"
        return
    assert not _NON_FINITE.search(out.split("\n", 2)[-1]), f"{what}: accepted, and shows {out}"


@settings(parent=FAST, max_examples=80)
@given(set_options())
def test_set_options_are_refused_cleanly_or_load_finite(case):
    check_set(case)


@pytest.mark.fuzz
@LARGE
@given(set_options())
def test_fuzz_set_options(case):
    check_set(case)


# -- plausible cars are accepted -------------------------------------------------------------------
@st.composite
def plausible_car_files(draw):
    p = {k: draw(st.floats(lo, hi)) for k, (lo, hi) in CAR_FILE_RANGES.items()}
    return car_file_data(p)


@settings(parent=FAST, max_examples=40)
@given(plausible_car_files())
def test_plausible_cars_are_inside_the_bounds(car_files, data):
    """A random plausible car written as a file loads, and its summary is finite."""
    car = car_files["minimal"]
    car.write_text(dump_toml(data), encoding="utf-8")
    rc, out, err = _run_check(str(car))
    assert rc == 0, err
    assert not _NON_FINITE.search(out)
    bad = [(k, v) for k, v in all_floats(vehicle_summary(load_vehicle(car)))
           if not math.isfinite(v)]
    assert not bad
