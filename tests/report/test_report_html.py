"""The HTML report: self-contained, escaped, with every section and every point's evidence."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from fourdof.analyses.sweep import SweepSpec
from fourdof.errors import InputError
from fourdof.report import build_report
from fourdof.vehicle.loader import load_vehicle

MINIMAL = Path(__file__).resolve().parents[2] / "examples" / "minimal" / "vehicle.toml"


class _Collect(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict]] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))


@pytest.fixture(scope="module")
def report():
    v = load_vehicle(MINIMAL, overrides={"name": "<b>min & 'car'</b>"})
    return build_report(v, ay_g=1.2, spec=SweepSpec("constant_radius", 60.0))


def test_sections_and_self_contained(report):
    html = report.html
    for id_ in ("summary", "car", "force-path", "sweep", "convergence", "limits"):
        assert f'<section id="{id_}">' in html
    p = _Collect()
    p.feed(html)
    tags = [t for t, _ in p.tags]
    assert "script" not in tags and "link" not in tags and "iframe" not in tags
    imgs = [a for t, a in p.tags if t == "img"]
    assert imgs and all(a["src"].startswith("data:image/png;base64,") for a in imgs)
    assert not re.search(r"(src|href)=\"(https?:)?//", html)
    assert "url(" not in html


def test_everything_is_escaped(report):
    html = report.html
    assert "<b>min" not in html
    assert "&lt;b&gt;min &amp; &#x27;car&#x27;&lt;/b&gt;" in html


def test_force_path_and_convergence_tables(report):
    html = report.html
    pt = report.point
    assert pt.operating_point["lateral_acceleration_g"] == pytest.approx(1.2)
    assert "What each tyre saw and made" in html and "Where the load transfer came from" in html
    # one convergence row per sweep point plus the chosen point
    conv = html.split('<section id="convergence">')[1].split("</section>")[0]
    assert conv.count("<tr") == 1 + len(report.sweep.points) + 1
    assert "NO" not in re.findall(r"<td[^>]*>(NO|yes)</td>", conv)
    for lim in pt.limits:
        assert lim.split(":")[0].replace("'", "&#x27;") in html


def test_ay_beyond_the_limit_is_lowered_and_said():
    v = load_vehicle(MINIMAL)
    rep = build_report(v, ay_g=4.0, cap_g=3.0)
    assert "beyond this car" in rep.note and "beyond this car" in rep.html
    assert rep.point.operating_point["lateral_acceleration_g"] < rep.sweep.limit[
        "lateral_acceleration_g"]


def test_bad_ay():
    with pytest.raises(InputError):
        build_report(load_vehicle(MINIMAL), ay_g=-1.0)


def test_write_is_atomic(report, tmp_path):
    out = tmp_path / "r.html"
    report.write(out)
    assert out.read_text(encoding="utf-8") == report.html
    assert [p.name for p in tmp_path.iterdir()] == ["r.html"]
