"""Saving an edited setup: beside the base only, never over it unasked, and it loads back the same."""

from __future__ import annotations

import tomllib

import pytest
from wb_paths import copy_car

from fourdof.cli import main
from fourdof.errors import InputError
from fourdof.solver import solve
from fourdof.vehicle.loader import load_vehicle
from fourdof.workbench.save import save_setup, target_path

EDITS = {"front.bar.bench_rate_N_per_m": 21000, "rear.spring.rate_N_per_m": "340 lbf/in",
         "front.static_camber_deg.right": -2.25, "mass.driver.mass_kg": 72.5,
         "rear.bar.bench_rate_N_per_m": 8000, "rear.bar.installation_ratio": 0.5}


@pytest.mark.parametrize("name", ["../evil.toml", "/tmp/evil.toml", "sub/evil.toml", "..toml",
                                  ".hidden.toml", "evil.txt", "evil", "", "a\\..\\b.toml",
                                  "evil.toml\x00.txt"])
def test_names_that_leave_the_folder_are_refused(tmp_path, name):
    car = copy_car(tmp_path)
    with pytest.raises(InputError, match="save"):
        target_path(car, name)


def test_target_is_in_the_base_folder(tmp_path):
    car = copy_car(tmp_path)
    assert target_path(car, "ff_soft.toml") == car.parent.resolve() / "ff_soft.toml"


def test_saved_file_loads_back_to_the_same_car_and_results(tmp_path):
    car = copy_car(tmp_path)
    saved = save_setup(car, "ff_edited.toml", EDITS)
    assert saved.parent == car.parent.resolve()
    direct = load_vehicle(car, overrides=EDITS)
    again = load_vehicle(saved)
    assert again.source_data == direct.source_data
    a = solve(direct, ay=9.80665, radius=50.0)
    b = solve(again, ay=9.80665, radius=50.0)
    assert a.converged and b.converged
    assert b.body["steer_deg"] == pytest.approx(a.body["steer_deg"], abs=1e-12)
    for c in ("FL", "FR", "RL", "RR"):
        assert b.corners[c]["normal_load_N"] == pytest.approx(a.corners[c]["normal_load_N"],
                                                              abs=1e-9)
    text = saved.read_text(encoding="utf-8")
    # comments of what was not edited survive; the header names the edits
    assert "# adjustable blade bar, mid setting (E)" in text
    assert text.startswith("# Saved by 'fourdof serve' from vehicle.toml with: ")
    assert "front.bar.bench_rate_N_per_m = 21000" in text.splitlines()[0]
    assert tomllib.loads(text)["front"]["static_camber_deg"] == {"left": -1.5, "right": -2.25}
    assert tomllib.loads(text)["rear"]["bar"] == {"bench_rate_N_per_m": 8000,
                                                  "installation_ratio": 0.5}  # a new table
    assert again.rear.bar is not None
    assert main(["check", str(saved)]) == 0


def test_base_is_not_overwritten_unless_confirmed(tmp_path):
    car = copy_car(tmp_path)
    before = car.read_bytes()
    with pytest.raises(InputError, match="base file: confirm"):
        save_setup(car, "vehicle.toml", EDITS)
    assert car.read_bytes() == before
    other = save_setup(car, "other.toml", {})
    with pytest.raises(InputError, match="existing file"):
        save_setup(car, "other.toml", EDITS)
    assert load_vehicle(other).source_data == load_vehicle(car).source_data
    save_setup(car, "vehicle.toml", EDITS, overwrite=True)
    assert load_vehicle(car).source_data == load_vehicle(other, overrides=EDITS).source_data


def test_bad_value_writes_nothing(tmp_path):
    car = copy_car(tmp_path)
    files = sorted(p.name for p in car.parent.iterdir())
    with pytest.raises(InputError, match=r"front\.bar\.bench_rate_N_per_m"):
        save_setup(car, "bad.toml", {"front.bar.bench_rate_N_per_m": -3})
    assert sorted(p.name for p in car.parent.iterdir()) == files
