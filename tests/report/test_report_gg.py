"""The HTML report's g-g section: at the test speed, for one car or for base and changed."""

from pathlib import Path

from fourdof.cli import main

REPO = Path(__file__).resolve().parents[2]
FF_B = str(REPO / "examples" / "formula_ford_b" / "vehicle.toml")


def test_the_report_shows_both_cars_gg_at_the_test_speed_with_the_verdict(tmp_path, capsys):
    out = tmp_path / "r.html"
    assert main(["report", FF_B, "-o", str(out), "--speed", "30", "--compare-set",
                 "brakes.front_share=0.75", "--gg", "--gg-directions", "8"]) == 0
    html = out.read_text()
    assert 'id="gg"' in html and "g-g envelope at 30 m/s" in html
    assert "At 30 m/s the change shrinks the g-g area" in html  # the verdict
    assert "front lock" in html and "data:image/png;base64," in html
    assert "<script" not in html  # still self-contained and script-free


def test_a_bad_gg_argument_is_one_sentence(tmp_path, capsys):
    out = tmp_path / "r.html"
    assert main(["report", FF_B, "-o", str(out), "--gg", "-3"]) == 2
    assert "--gg" in capsys.readouterr().err and not out.exists()
    assert main(["report", FF_B, "-o", str(out), "--gg", "--gg-directions", "6"]) == 2
    assert "multiple of 4" in capsys.readouterr().err
