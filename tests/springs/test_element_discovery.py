"""The linkage elements' rows are discovered: a newly registered element shows in the vehicle
summary (``check --json``), the ``check`` text and the HTML report without editing them.

A stand-in element (a per-corner "packer" with its own corner-record key, table row, report
row, per-corner line and per-axle line) is put into ``LINKAGE_ELEMENTS`` for the test only;
the summary, ``check`` and the report must carry each of them, in the element's place.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import ClassVar

import pytest

from fourdof.commands.check import _clean, format_summary
from fourdof.errors import InputError
from fourdof.io import dumps_json
from fourdof.report.html import car_section
from fourdof.springs import elements as el
from fourdof.vehicle.loader import load_vehicle, load_vehicle_data
from fourdof.vehicle.summary import vehicle_summary

CAR = Path(__file__).resolve().parents[2] / "examples" / "minimal" / "vehicle.toml"


class Packer(el.AxleElement):
    """A stand-in linkage element: nothing in the solve (``from_axle`` gives none)."""

    key = "packer_test"
    label = "packers"
    through_linkage = True
    summary_order = 25  # between the bar and the bump stops
    check_rows = (("packer thickness [mm]", "packer_thickness_m", 1e3, ".1f"),)
    report_rows = (("packer [mm]", "packer_thickness_m", 1e3, ".2f"),)

    #: the thicknesses [m] its tables gave the loader, per axle (for the test)
    read: ClassVar[dict] = {}

    @classmethod
    def from_section(cls, sec):
        raise NotImplementedError

    @classmethod
    def read_table(cls, axle_section, *, ir_required):
        """An optional ``[<axle>.packer_test]`` with ``thickness_m``; nothing for the axle."""
        sec = axle_section.section(cls.key, None)
        if sec is not None:
            cls.read[axle_section.path] = sec.number("thickness_m", min=0.0)
            sec.finish()
        return el.LinkageTable(axle={})

    @classmethod
    def from_axle(cls, axle, preload_N=None, static_generalised_N=None):
        return None

    def wheel_forces(self, travel_left_m, travel_right_m, channels=None):
        return 0.0, 0.0

    def heave_rate_N_per_m(self, static=None):
        return 0.0

    def roll_stiffness_N_m_per_rad(self, track_m, static=None):
        return 0.0

    def summary(self):
        return {}

    @classmethod
    def corner_record(cls, axle, side, rates, preload_N):
        return {"packer_thickness_m": 0.001 * (side + 1)}  # left 1 mm, right 2 mm

    @classmethod
    def axle_record(cls, axle, rates):
        return {"packers": {"count": 2}}

    @staticmethod
    def check_corner_lines(corner, record):
        return [f"  packer {corner}: {record['packer_thickness_m'] * 1000:.0f} mm"]

    @staticmethod
    def check_axle_lines(axle_name, record):
        return [f"  {axle_name} packers: {record['packers']['count']}"]


@pytest.fixture
def with_packer(monkeypatch):
    monkeypatch.setitem(el.LINKAGE_ELEMENTS, Packer.key, Packer)
    monkeypatch.setattr(Packer, "read", {})
    return Packer


def test_the_existing_order_is_springs_bar_stops():
    keys = [cls.key for cls in el.in_summary_order()]
    assert keys[:3] == ["spring", "bar", "bump_stop"]


def test_a_new_linkage_element_shows_in_the_summary_check_and_report(with_packer):
    v = load_vehicle(CAR)
    s = vehicle_summary(v)
    # the summary's corner records and axle records carry its entries
    assert [s["corners"][k]["packer_thickness_m"] for k in ("FL", "FR")] == [0.001, 0.002]
    assert s["axles"]["rear"]["packers"] == {"count": 2}
    corner_keys = list(s["corners"]["FL"])
    # in its place: after the bar's keys, before the tyre's (not ``corner_record_last``)
    assert (corner_keys.index("bar_wheel_rate_N_per_m") < corner_keys.index("packer_thickness_m")
            < corner_keys.index("tire_vertical_rate_N_per_m"))
    # the JSON of ``check --json``
    j = json.loads(dumps_json(_clean(s)))
    assert j["corners"]["RR"]["packer_thickness_m"] == 0.002
    # the check text: its table row between the bar's and the tyre's, its lines
    txt = format_summary(s).splitlines()
    rows = [i for i, line in enumerate(txt) if line.strip().startswith("packer thickness [mm]")]
    assert len(rows) == 1
    assert txt[rows[0]].split()[-4:] == ["1.0", "2.0", "1.0", "2.0"]
    assert "bar wheel rate" in txt[rows[0] - 1] and "tyre vertical rate" in txt[rows[0] + 1]
    for k, mm in (("FL", 1), ("FR", 2), ("RL", 1), ("RR", 2)):
        assert f"  packer {k}: {mm} mm" in txt
    assert "  front packers: 2" in txt and "  rear packers: 2" in txt
    # the HTML report's corner table
    html = car_section(v)
    cells = "".join(f'<td class="n">{x}</td>' for x in ("1.00", "2.00", "1.00", "2.00"))
    assert f"<tr><td>packer [mm]</td>{cells}</tr>" in html


def test_the_loader_reads_a_new_linkage_elements_table_through_it(with_packer):
    """The loader names no linkage element: it calls each registered one's ``read_table``
    (the springs, the bar, the stops and the stand-in alike), and the axle table accepts the
    new element's key; an unknown key inside it is refused with the file and key."""
    data = tomllib.loads(CAR.read_text())
    data["front"]["packer_test"] = {"thickness_m": 0.003}
    v = load_vehicle_data(data, source=str(CAR), base_dir=CAR.parent)
    assert with_packer.read == {"front": 0.003}
    assert v.front.springs == load_vehicle(CAR).front.springs
    data["rear"]["packer_test"] = {"thickness_m": 0.002, "thickness_mm": 2.0}
    with pytest.raises(InputError) as exc:
        load_vehicle_data(data, source=str(CAR), base_dir=CAR.parent)
    msg = str(exc.value)
    assert str(CAR) in msg and "rear.packer_test.thickness_mm" in msg and "unknown key" in msg
    # without the stand-in registered, its table is an unknown key of the axle
    el.LINKAGE_ELEMENTS.pop(Packer.key)
    with pytest.raises(InputError, match=r"front\.packer_test"):
        load_vehicle_data(data, source=str(CAR), base_dir=CAR.parent)


def test_without_it_nothing_of_it_is_printed():
    s = vehicle_summary(load_vehicle(CAR))
    assert "packer_thickness_m" not in s["corners"]["FL"]
    assert "packer" not in format_summary(s)
