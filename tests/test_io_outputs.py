"""Output paths (fourdof.io and the CLI): an unwritable target is refused before the
computation with one sentence naming the path and exit code 2, leaving nothing behind; a
written file gets the umask's mode (or keeps the replaced file's), symlinks are written
through, and several outputs are written as one set.

The tests run as root in CI, and root ignores directory permissions, so "no permission" is
tested with a real chmod only when not root; as root the same refusal is driven by the
operating system's error (a temporary file that cannot be created), and the read-only
file-system case (EROFS) takes that same path.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

import pytest

import fourdof.io as fio
from fourdof.cli import main
from fourdof.errors import InputError

REPO = Path(__file__).resolve().parents[1]
CAR = str(REPO / "examples" / "minimal" / "vehicle.toml")
TIR = str(REPO / "examples" / "tires" / "gt_slick.tir")


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if p.name.startswith("."))


# -- fourdof.io -----------------------------------------------------------------------------
def test_refuses_a_directory_target(tmp_path):
    with pytest.raises(InputError, match="is a directory") as ei:
        fio.check_output_path(tmp_path)
    assert str(tmp_path) in str(ei.value)
    with pytest.raises(InputError, match="cannot write"):
        fio.write_atomic(tmp_path, "x")
    assert _leftovers(tmp_path) == []


def test_refuses_a_path_below_a_file(tmp_path):
    f = tmp_path / "afile"
    f.write_text("keep")
    for target in (f / "out.json", f / "sub" / "out.json"):
        with pytest.raises(InputError, match="is a file, not a directory") as ei:
            fio.check_output_path(target)
        assert str(target) in str(ei.value) and "\n" not in str(ei.value)
        with pytest.raises(InputError):
            fio.write_atomic(target, "x")
    assert f.read_text() == "keep" and _leftovers(tmp_path) == []


def test_permission_denied_is_one_sentence(tmp_path, monkeypatch):
    def denied(*a, **k):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(fio.tempfile, "mkstemp", denied)
    with pytest.raises(InputError, match="Permission denied") as ei:
        fio.check_output_path(tmp_path / "out.csv")
    assert str(tmp_path / "out.csv") in str(ei.value)
    with pytest.raises(InputError, match="Permission denied"):
        fio.write_atomic(tmp_path / "out.csv", "x")


def test_read_only_file_system_is_one_sentence(tmp_path, monkeypatch):
    def erofs(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(fio.tempfile, "mkstemp", erofs)
    with pytest.raises(InputError, match="Read-only file system"):
        fio.check_output_path(tmp_path / "out.csv")


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores directory permissions; the "
                    "refusal is covered by test_permission_denied_is_one_sentence")
def test_directory_without_write_permission(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(InputError, match="cannot write"):
            fio.check_output_path(ro / "out.csv")
        with pytest.raises(InputError, match="no permission"):
            fio.check_output_path(ro / "new" / "out.csv")
    finally:
        ro.chmod(0o700)


def test_new_file_mode_follows_the_umask_and_an_existing_file_keeps_its_mode(tmp_path):
    old = os.umask(0o027)
    try:
        p = fio.write_atomic(tmp_path / "a.json", "{}")
        assert stat.S_IMODE(p.stat().st_mode) == 0o640
    finally:
        os.umask(old)
    q = tmp_path / "b.csv"
    q.write_text("old")
    q.chmod(0o604)
    fio.write_atomic(q, "new")
    assert q.read_text() == "new" and stat.S_IMODE(q.stat().st_mode) == 0o604


def test_symlink_is_written_through(tmp_path):
    real = tmp_path / "data" / "result.json"
    real.parent.mkdir()
    real.write_text("old")
    link = tmp_path / "latest.json"
    link.symlink_to(real)
    assert fio.check_output_path(link) == real.resolve()
    fio.write_atomic(link, "new")
    assert link.is_symlink() and real.read_text() == "new"
    dangling = tmp_path / "next.json"
    dangling.symlink_to(tmp_path / "data" / "next_target.json")
    fio.write_atomic(dangling, "x")
    assert dangling.is_symlink() and (tmp_path / "data" / "next_target.json").read_text() == "x"


def test_missing_folders_are_created(tmp_path):
    target = tmp_path / "a" / "b" / "c.csv"
    fio.check_output_path(target)
    assert not (tmp_path / "a").exists()  # the check creates nothing
    fio.write_atomic(target, "x")
    assert target.read_text() == "x"


def test_an_interrupted_set_leaves_the_previous_set_and_no_temporaries(tmp_path):
    a, b = tmp_path / "r.json", tmp_path / "r.csv"
    a.write_text("old json")
    b.write_text("old csv")

    real_fdopen = os.fdopen
    opened = []

    def fdopen(fd, *args, **kw):  # the second file is interrupted while it is written
        fh = real_fdopen(fd, *args, **kw)
        opened.append(fh)
        if len(opened) == 2:
            def interrupted(data):
                raise KeyboardInterrupt
            fh.write = interrupted
        return fh

    import unittest.mock as mock

    with mock.patch.object(fio.os, "fdopen", fdopen), pytest.raises(KeyboardInterrupt):
        fio.write_outputs({a: "new json", b: "new csv"})
    assert a.read_text() == "old json" and b.read_text() == "old csv"
    assert _leftovers(tmp_path) == []
    fio.write_outputs({a: "new json", b: "new csv"})
    assert a.read_text() == "new json" and b.read_text() == "new csv"


# -- the commands ----------------------------------------------------------------------------
def _cli_refuses(capsys, argv, shown):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert shown in err and len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("make_argv", [
    lambda out: ["solve", CAR, "--ay", "0.5", "--radius", "60", "--json", out],
    lambda out: ["sweep", CAR, "--radius", "60", "--csv", out],
    lambda out: ["sweep", CAR, "--radius", "60", "--plot", out],
    lambda out: ["report", CAR, "-o", out],
    lambda out: ["tire", TIR, "--plot", out],
], ids=["solve-json", "sweep-csv", "sweep-plot", "report-o", "tire-plot"])
def test_commands_refuse_unwritable_outputs_before_computing(tmp_path, capsys, make_argv):
    f = tmp_path / "afile"
    f.write_text("x")
    for out in (str(f / "out.dat"), str(tmp_path)):
        err = _cli_refuses(capsys, make_argv(out), out)
        assert "wrote" not in err
    assert _leftovers(tmp_path) == []


def test_output_is_checked_before_the_vehicle_is_even_read(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    err = _cli_refuses(capsys, ["solve", str(tmp_path / "no_such_car.toml"), "--ay", "0.5",
                                "--radius", "60", "--json", str(f / "o.json")], "o.json")
    assert "no_such_car" not in err


def test_sweep_writes_its_outputs_as_a_set(tmp_path, capsys):
    js, cs = tmp_path / "s.json", tmp_path / "s.csv"
    assert main(["sweep", CAR, "--radius", "60", "--json", str(js), "--csv", str(cs)]) == 0
    out = capsys.readouterr().out
    assert js.stat().st_size > 0 and cs.read_text().count("\n") > 2
    assert f"wrote JSON {js}" in out and f"wrote CSV {cs}" in out
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("argv", [
    ["sweep", CAR, "--radius", "60"],
    ["kinematics", CAR, "--axle", "front"],
], ids=["sweep", "kinematics"])
def test_interrupted_command_leaves_the_previous_set(tmp_path, capsys, monkeypatch, argv):
    outs = {"--json": tmp_path / "r.json", "--csv": tmp_path / "r.csv",
            "--plot": tmp_path / "r.png"}
    for p in outs.values():
        p.write_text("previous run")
    flags = [x for k, p in outs.items() for x in (k, str(p))]

    def interrupted(fig, path):  # Ctrl-C while the plot, the last output, is rendered
        raise KeyboardInterrupt

    monkeypatch.setattr(fio, "figure_bytes", interrupted)
    assert main([*argv, *flags]) == 130
    assert all(p.read_text() == "previous run" for p in outs.values())
    assert _leftovers(tmp_path) == []
    monkeypatch.undo()
    assert main([*argv, *flags]) == 0
    capsys.readouterr()
    assert all(p.read_bytes() != b"previous run" for p in outs.values())
    assert outs["--plot"].read_bytes()[:4] == b"\x89PNG"


def test_output_folder_check(tmp_path):
    from fourdof.io import check_output_dir

    assert check_output_dir(tmp_path) == tmp_path  # an existing folder
    assert check_output_dir(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # nothing created by the check
    f = tmp_path / "a_file"
    f.write_text("x")
    with pytest.raises(InputError, match="is a file, expected a folder"):
        check_output_dir(f)
    with pytest.raises(InputError, match="is a file, not a directory"):
        check_output_dir(f / "below")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]  # no probe left behind


def test_explore_output_folder_is_checked_before_work(tmp_path, capsys):
    from fourdof.cli import main

    f = tmp_path / "a_file"
    f.write_text("x")
    assert main(["explore", "missing.toml", "missing_plan.toml", "-o", str(f / "results")]) == 2
    err = capsys.readouterr().err
    assert "-o/--output" in err and "is a file, not a directory" in err
