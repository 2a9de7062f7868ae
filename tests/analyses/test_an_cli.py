"""Every analysis command on every shipped example exits 0 and writes what it says; bad
arguments give one line on stderr and exit 2."""

from __future__ import annotations

import json

import pytest
from an_cars import EXAMPLES, MINIMAL

from fourdof.cli import main


def _run(capsys, argv):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("car", EXAMPLES, ids=lambda p: p.parent.name)
def test_every_command_on_every_example(car, tmp_path, capsys):
    t = tmp_path
    rc, out, err = _run(capsys, ["sweep", car, "--radius", 60, "--json", t / "s.json", "--csv",
                                 t / "s.csv", "--plot", t / "s.png"])
    assert rc == 0, err
    d = json.loads((t / "s.json").read_text())
    assert d["points"] and d["limit"]["cause"] and "understeer_deg_per_g" in d["gradients"]
    assert (t / "s.csv").stat().st_size > 0 and (t / "s.png").read_bytes()[:4] == b"\x89PNG"
    assert "limit:" in out
    rc, out, err = _run(capsys, ["compare", car, "--set", "front.bar.bench_rate_N_per_m=30000",
                                 "--json", t / "c.json", "--csv", t / "c.csv"])
    assert rc == 0, err
    assert json.loads((t / "c.json").read_text())["direction"] in (
        "toward understeer", "toward oversteer", "no measurable change")
    rc, out, err = _run(capsys, ["sensitivity", car, "--param", "front.bar.bench_rate_N_per_m",
                                 "--range", "5000:30000", "--steps", 2, "--cap", 1.0,
                                 "--csv", t / "p.csv", "--plot", t / "p.png"])
    assert rc == 0, err
    assert (t / "p.csv").read_text().count("\n") == 3
    rc, out, err = _run(capsys, ["ymd", car, "--speed", 35, "--n", 7, "--json", t / "y.json",
                                 "--plot", t / "y.png"])
    assert rc == 0, err
    y = json.loads((t / "y.json").read_text())
    assert len(y["yaw_moment_coefficient"]) == 7
    rc, out, err = _run(capsys, ["report", car, "-o", t / "r.html", "--ay", 0.8])
    assert rc == 0, err
    html = (t / "r.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and "data:image/png;base64," in html


def test_json_to_stdout(capsys):
    rc, out, _ = _run(capsys, ["sweep", MINIMAL, "--speed", 30, "--cap", 0.5, "--json"])
    assert rc == 0
    assert json.loads(out)["test"] == "constant_speed"


def test_set_override_reaches_the_analysis(capsys):
    _, out1, _ = _run(capsys, ["sweep", MINIMAL, "--cap", 0.5, "--json"])
    _, out2, _ = _run(capsys, ["sweep", MINIMAL, "--cap", 0.5, "--json", "--set",
                               "front.bar.bench_rate_N_per_m=40000"])
    s1 = json.loads(out1)["gradients"]["lateral_load_transfer_front_share"]
    s2 = json.loads(out2)["gradients"]["lateral_load_transfer_front_share"]
    assert s2 > s1


@pytest.mark.parametrize("argv", [
    ["sweep", MINIMAL, "--step", "0.8"],
    ["sweep", MINIMAL, "--radius", "50", "--speed", "30"],
    ["sweep", MINIMAL, "--radius", "nan"],
    ["sweep", "no_such_file.toml"],
    ["sweep", MINIMAL, "--set", "front.bar.nonsense_key=3"],
    ["compare", MINIMAL],
    ["sensitivity", MINIMAL, "--param", "front.bar.bench_rate", "--range", "0.5x:2x"],
    ["sensitivity", MINIMAL, "--param", "front.bar.bench_rate_N_per_m", "--range", "1x:3"],
    ["sensitivity", MINIMAL, "--param", "front.bar.bench_rate_N_per_m", "--range", "1:3",
     "--steps", "1"],
    ["sensitivity", MINIMAL, "--param", "rear.bar.bench_rate_N_per_m", "--range", "0.5x:2x"],
    ["ymd", MINIMAL, "--speed", "30", "--slip-range", "4:-4"],
    ["ymd", MINIMAL, "--speed", "-3"],
    ["ymd", MINIMAL],
    ["report", MINIMAL],
    ["report", MINIMAL, "-o", "x.html", "--ay", "-1"],
])
def test_bad_arguments_one_line_exit_2(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse errors
        rc = exc.code
    _, err = capsys.readouterr()
    assert rc == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err


@pytest.mark.parametrize("argv", [
    ["solve", MINIMAL, "--ay", "0.5", "--radius", "50", "--max-iterations", "0"],
    ["solve", MINIMAL, "--ay", "0.5", "--radius", "50", "--tolerance", "1e10"],
    ["solve", MINIMAL, "--ay", "0.5", "--radius", "50", "--tolerance", "0"],
    ["sweep", MINIMAL, "--relaxation", "0"],
    ["sweep", MINIMAL, "--max-iterations", "-3"],
    ["ymd", MINIMAL, "--speed", "30", "--tolerance", "nan"],
    ["ladder", MINIMAL, "--tolerance", "1e10"],
    ["ladder", MINIMAL, "--radius", "nan"],
    ["ladder", MINIMAL, "--radius", "1e300"],
    ["audit", MINIMAL, "--radius", "nan"],
    ["audit", MINIMAL, "--radius", "0.001"],
])
def test_solver_arguments_that_cannot_mean_what_they_say_are_refused(argv, capsys):
    rc = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert rc == 2, err
    flag = argv[-2]  # the argument under test is the last one given
    assert flag in err and "expected" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("argv", [
    ["sweep", MINIMAL, "--speed", "1e300"],
    ["sweep", MINIMAL, "--radius", "1e300"],
    ["sweep", MINIMAL, "--radius", "-0.5"],
    ["sweep", MINIMAL, "--steer", "1e300"],
    ["sweep", MINIMAL, "--step", "1e-300"],
    ["sweep", MINIMAL, "--cap", "1e300"],
    ["compare", MINIMAL, "--set", "front.bar.bench_rate_N_per_m=30000", "--speed", "1e300"],
    ["report", MINIMAL, "-o", "never-written.html", "--radius", "1e-300"],
    ["solve", MINIMAL, "--ay", "1", "--speed", "1e300"],
    ["solve", MINIMAL, "--radius", "50", "--ay", "1e300"],
    ["solve", MINIMAL, "--speed", "30", "--radius", "1e-300"],
    ["ymd", MINIMAL, "--speed", "1e300"],
])
def test_held_values_step_and_cap_outside_their_range_are_refused(argv, capsys, tmp_path,
                                                                  monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "expected" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert argv[-2].lstrip("-") in err
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("command", [
    ["sweep", MINIMAL, "--cap", "0.5", "--json"], ["sweep", MINIMAL, "--cap", "0.5", "--csv"],
    ["sweep", MINIMAL, "--cap", "0.5", "--plot"], ["solve", MINIMAL, "--ay", "0.5", "--radius",
                                                   "50", "--json"],
    ["compare", MINIMAL, "--set", "front.bar.bench_rate_N_per_m=30000", "--cap", "0.5", "--json"],
    ["report", MINIMAL, "--cap", "0.5", "-o"], ["ymd", MINIMAL, "--speed", "30", "--n", "5",
                                                "--csv"],
    ["ladder", MINIMAL, "--ay-points", "0.3,0.8,1.2", "--json"], ["audit", MINIMAL, "--json"],
])
# (a folder that does not exist yet is created, as fourdof.io.check_output_path documents)
@pytest.mark.parametrize("bad", ["folder", "parent-is-a-file"])
def test_an_output_path_that_cannot_be_written_is_refused_before_the_work(command, bad, tmp_path,
                                                                          capsys, monkeypatch):
    import fourdof.vehicle.loader as loader

    (tmp_path / "afile").write_text("x")
    (tmp_path / "adir").mkdir()
    target = {"folder": tmp_path / "adir", "parent-is-a-file": tmp_path / "afile" / "out.json"}[bad]

    def never(*a, **k):  # the check comes before the car is even loaded
        raise AssertionError("the computation started")

    monkeypatch.setattr(loader, "load_vehicle", never)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    rc = main([str(a) for a in command] + [str(target)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert str(target) in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before
