"""Bad hardpoint files and missing installation ratios: one sentence naming the place, exit 2."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from kinhelpers import EXAMPLES

from fourdof.cli import main
from fourdof.config import Section
from fourdof.errors import InputError
from fourdof.kinematics.base import AxleContext
from fourdof.registry import KINEMATICS_TYPES
from fourdof.vehicle.loader import load_vehicle

CARS = Path(__file__).resolve().parents[2] / "examples"
FF_FRONT = EXAMPLES / "ff_front_outboard.toml"


def ctx(**kw) -> AxleContext:
    base = dict(axle="front", track_m=1.36, x_m=0.0, loaded_radius_m=(0.27, 0.27),
                static_camber_rad=(None, None), static_toe_in_rad=(None, None))
    base.update(kw)
    return AxleContext(**base)


def build(hp_file: Path, context: AxleContext | None = None, **kw):
    sec = Section({"type": "double_wishbone", "hardpoints": str(hp_file), **kw},
                  file=str(hp_file.parent / "car.toml"), path="front.kinematics")
    return KINEMATICS_TYPES.get("double_wishbone")(sec, context=context or ctx())


def edited(tmp_path: Path, old: str, new: str, src: Path = FF_FRONT) -> Path:
    text = src.read_text()
    assert old in text
    out = tmp_path / src.name
    out.write_text(text.replace(old, new))
    return out


def one_sentence(msg: str) -> None:
    assert "\n" not in msg and "Traceback" not in msg
    assert len(re.findall(r"\.\s+[A-Z]", msg)) == 0  # no second sentence


@pytest.mark.parametrize("value,what", [("nan", "finite"), ("inf", "finite"),
                                        ("1e30", "beyond 10 m"), ("-20000.0", "beyond 10 m")])
def test_bad_coordinate_names_the_file_section_and_point(tmp_path, value, what):
    f = edited(tmp_path, "lower_outer_mm = [0.0, 640.0, 110.0]",
               f"lower_outer_mm = [0.0, {value}, 110.0]")
    with pytest.raises(InputError) as e:
        build(f)
    msg = str(e.value)
    assert str(f) in msg and "left.lower_outer_mm" in msg and what in msg
    assert e.value.exit_code == 2
    one_sentence(msg)


def test_bad_coordinate_in_a_sub_table(tmp_path):
    f = edited(tmp_path, "pickup_mm = [0.0, 530.0, 118.0]", "pickup_mm = [0.0, nan, 118.0]")
    with pytest.raises(InputError, match=r"left\.spring\.pickup_mm.*finite"):
        build(f)


def test_linkage_that_cannot_assemble_is_bad_input(tmp_path):
    with pytest.raises(InputError) as e:
        build(FF_FRONT, travel_range_mm=[-50, 600])
    msg = str(e.value)
    assert e.value.exit_code == 2
    assert str(FF_FRONT) in msg and "front left: at wheel travel" in msg
    assert "cannot assemble" in msg or "singular" in msg
    one_sentence(msg)


def test_degenerate_wishbone_is_bad_input(tmp_path):
    # the lower outer joint on the line of the two inner points: the wishbone has no plane
    f = edited(tmp_path, "lower_outer_mm = [0.0, 640.0, 110.0]",
               "lower_outer_mm = [0.0, 230.0, 105.0]")
    with pytest.raises(InputError) as e:
        build(f)
    assert e.value.exit_code == 2 and "front left" in str(e.value) and str(f) in str(e.value)
    one_sentence(str(e.value))


def test_coincident_inner_points_fail_in_one_sentence(tmp_path):
    f = edited(tmp_path, "upper_rear_inner_mm = [-140.0, 310.0, 345.0]",
               "upper_rear_inner_mm = [140.0, 310.0, 345.0]")
    with pytest.raises(InputError) as e:
        build(f)
    assert e.value.exit_code == 2 and str(f) in str(e.value) and "upper wishbone" in str(e.value)
    one_sentence(str(e.value))


def test_missing_spring_ratio_is_refused(tmp_path):
    text = FF_FRONT.read_text()
    f = tmp_path / "no_spring.toml"
    f.write_text(text[:text.index("[left.spring]")])
    with pytest.raises(InputError, match="spring's installation ratio is given by neither"):
        build(f)
    ax = build(f, ctx(spring_installation_ratio=(0.7, 0.7)))
    assert float(ax.evaluate(0.0, 0.0).left.spring_ir) == pytest.approx(0.7, rel=1e-12)


def test_missing_bar_ratio_is_refused_where_the_axle_has_a_bar():
    with pytest.raises(InputError, match="bar's installation ratio is given by neither"):
        build(FF_FRONT, ctx(has_bar=True))
    ax = build(FF_FRONT, ctx(has_bar=True, bar_installation_ratio=0.55))
    assert float(ax.evaluate(0.0, 0.0).left.bar_ir) == pytest.approx(0.55, rel=1e-12)
    build(FF_FRONT, ctx(has_bar=False))  # no bar: nothing to give


def _car_copy(tmp_path: Path, car: str, old: str, new: str) -> Path:
    src = CARS / car / "vehicle.toml"
    text = src.read_text().replace('"../', f'"{(CARS / car).as_posix()}/../')
    assert old in text
    out = tmp_path / "vehicle.toml"
    out.write_text(text.replace(old, new))
    return out


def test_formula_ford_without_bar_ratio_is_refused_by_check(tmp_path, capsys):
    f = _car_copy(tmp_path, "formula_ford_a", "installation_ratio = 0.55", "")
    with pytest.raises(InputError, match=r"front bar's installation ratio"):
        load_vehicle(f)
    rc = main(["check", str(f)])
    err = capsys.readouterr().err
    assert rc == 2 and "front bar's installation ratio" in err and "Traceback" not in err


def test_cli_exit_code_for_a_linkage_failure(tmp_path, capsys):
    # a wishbone with no plane (lower outer joint on the line of the inner points): the
    # linkage cannot be solved, which is bad input like any other
    hp = edited(tmp_path, "lower_outer_mm = [0.0, 640.0, 110.0]",
                "lower_outer_mm = [0.0, 230.0, 105.0]")
    f = _car_copy(tmp_path, "formula_ford_a",
                  f'"{(CARS / "formula_ford_a").as_posix()}/../hardpoints/ff_front_outboard.toml"',
                  f'"{hp.as_posix()}"')
    rc = main(["check", str(f)])
    err = capsys.readouterr().err
    assert rc == 2 and "front left" in err and str(hp) in err
