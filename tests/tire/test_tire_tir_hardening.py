""".tir files that are degenerate, incomplete, duplicated or not files at all: each is refused
at load time with one sentence naming the file, the key (and its line), what was found and
what was expected; `fourdof tire` exits 2 without a traceback."""

from __future__ import annotations

import math
import os
import re
import threading

import numpy as np
import pytest
from tire_paths import EXAMPLE_TIRES

from fourdof.cli import main
from fourdof.errors import InputError
from fourdof.tire import MagicFormula, read_tir
from fourdof.tire.tir import MAX_TIR_BYTES, REQUIRED_KEYS, parse_tir_text

GOOD = EXAMPLE_TIRES / "gt_slick.tir"


def _text() -> str:
    return GOOD.read_text(encoding="utf-8")


def _set(text: str, key: str, value: str) -> str:
    new, n = re.subn(rf"^{key}\s*=.*$", f"{key} = {value}", text, flags=re.M)
    assert n == 1, key
    return new


def _drop(text: str, key: str) -> str:
    new, n = re.subn(rf"^{key}\s*=.*\n", "", text, flags=re.M)
    assert n == 1, key
    return new


def _line(text: str, key: str, nth: int = 1) -> int:
    hits = [n for n, ln in enumerate(text.splitlines(), 1) if ln.split("=")[0].strip() == key]
    return hits[nth - 1]


def _refused(tmp_path, text: str, *, key: str, line: int | None = None, name="bad.tir"):
    """Write ``text``, load it, check the one-sentence refusal; return the message."""
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as ei:
        MagicFormula.from_tir(p)
    e = ei.value
    msg = str(e)
    assert str(p) in msg and f"'{key}'" in msg and "\n" not in msg, msg
    assert e.key == key and e.exit_code == 2
    if line is not None:
        assert e.line == line, msg
    # the CLI gives the same sentence on one line, exit code 2
    return msg


@pytest.mark.parametrize("key,value,expect", [
    ("LMUY", "0", "positive"),            # Br = QBZ9 LKY / LMUY
    ("LMUY", "-1", "positive"),
    ("LMUX", "0", "positive"),
    ("LFZO", "0", "positive"),
    ("PKY2", "0", "positive"),            # Kya divides Fz by PKY2
    ("LONGVL", "1e200", "1000 m/s"),      # vx**2 overflowed
    ("LONGVL", "0", "positive"),
    ("PKX3", "1e154", "magnitude"),       # exp(PKX3 dfz)
    ("NOMPRES", "1e-300", "1 kPa"),       # dpi = (p - NOMPRES) / NOMPRES
    ("INFLPRES", "-1", "1 kPa"),          # p = -1 Pa was used
    ("INFLPRES", "0", "1 kPa"),
    ("FNOMIN", "0", "positive"),
    ("UNLOADED_RADIUS", "-0.3", "positive"),
    ("PCY1", "0", "positive"),
    ("QCZ1", "-1", "positive"),
    ("PDY1", "0", "non-zero"),
    ("FZMAX", "-5", "positive"),
])
def test_degenerate_coefficient_refused_by_name(tmp_path, key, value, expect):
    text = _set(_text(), key, value)
    msg = _refused(tmp_path, text, key=key, line=_line(text, key))
    assert f"found {float(value):.6g}" in msg and expect in msg, msg


def test_range_minimum_above_maximum_refused(tmp_path):
    text = _set(_text(), "ALPMIN", "0.5")
    text = _set(text, "ALPMAX", "0.2")
    msg = _refused(tmp_path, text, key="ALPMIN", line=_line(text, "ALPMIN"))
    assert "ALPMIN <= ALPMAX" in msg


def test_overflowing_exponent_within_bounds_refused_by_the_finite_check(tmp_path):
    """PKX3 = 900 is a bounded number, but exp(PKX3 dfz) overflows above FNOMIN: the
    load-time grid over the file's ranges finds the non-finite Fx."""
    text = _set(_text(), "PKX3", "900")
    p = tmp_path / "exp.tir"
    p.write_text(text, encoding="utf-8")
    read_tir(p)  # the numbers themselves pass
    with pytest.raises(InputError, match=r"non-finite Fx at Fz = .*LONGITUDINAL") as ei:
        MagicFormula.from_tir(p)
    assert str(p) in str(ei.value)


def test_with_pressure_refuses_a_pressure_giving_non_finite_forces(tmp_path):
    text = _set(_text(), "PPX2", "9000")  # (1 + PPX1 dpi + PPX2 dpi^2): huge but finite...
    p = tmp_path / "press.tir"
    p.write_text(text, encoding="utf-8")
    tire = MagicFormula.from_tir(p)
    assert np.isfinite(tire.longitudinal_force(0.0, 0.0, 4000.0, longitudinal_slip=0.05))
    with pytest.raises(InputError, match="non-finite"):
        tire.with_pressure(1e200)  # ...until dpi^2 overflows


@pytest.mark.parametrize("key", [k for keys in REQUIRED_KEYS.values() for k in keys])
def test_every_required_key_is_required(tmp_path, key):
    text = _drop(_text(), key)
    msg = _refused(tmp_path, text, key=key)
    assert "is missing" in msg and "docs/tire.md" in msg


def test_file_with_only_fittyp_and_fnomin_is_refused(tmp_path):
    text = "[MODEL]\nFITTYP = 61\n[VERTICAL]\nFNOMIN = 4000\n[LATERAL_COEFFICIENTS]\n"
    msg = _refused(tmp_path, text, key="UNLOADED_RADIUS")
    assert "expected it in [DIMENSION]" in msg


def test_pressure_terms_need_nompres(tmp_path):
    text = _drop(_text(), "NOMPRES")
    msg = _refused(tmp_path, text, key="NOMPRES")
    assert "pressure coefficient" in msg


def test_duplicate_key_in_one_section(tmp_path):
    text = _text()
    n = _line(text, "PDY1")
    lines = text.splitlines(keepends=True)
    lines.insert(n, "PDY1 = 9.0\n")  # right after the first
    text = "".join(lines)
    msg = _refused(tmp_path, text, key="PDY1", line=n + 1)
    assert f"first at line {n}" in msg and "twice" in msg


def test_duplicate_key_in_two_sections(tmp_path):
    text = _text().replace("[ALIGNING_COEFFICIENTS]", "[ALIGNING_COEFFICIENTS]\nPDY1 = 2.0", 1)
    msg = _refused(tmp_path, text, key="PDY1", line=_line(text, "PDY1", 2))
    assert "[LATERAL_COEFFICIENTS]" in msg and "twice" in msg


def test_duplicate_section(tmp_path):
    text = _text() + "\n[VERTICAL]\nQ_FZ9 = 1\n"
    n = len(text.splitlines()) - 1
    msg = _refused(tmp_path, text, key="[VERTICAL]", line=n)
    assert "appears twice" in msg


def test_utf8_bom_is_accepted(tmp_path):
    p = tmp_path / "bom.tir"
    p.write_bytes(b"\xef\xbb\xbf" + GOOD.read_bytes())
    assert read_tir(p).params == read_tir(GOOD).params
    assert parse_tir_text("\ufeff" + _text(), "s.tir").params == read_tir(GOOD).params


def _returns_within(fn, seconds: float):
    out: dict = {}

    def run():
        try:
            fn()
        except Exception as exc:  # handed to the test thread
            out["exc"] = exc

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), "the reader blocked"
    return out.get("exc")


def test_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe.tir"
    os.mkfifo(fifo)
    exc = _returns_within(lambda: read_tir(fifo), 10.0)
    assert isinstance(exc, InputError) and "found a named pipe (FIFO)" in str(exc)
    assert "expected a regular file" in str(exc) and str(fifo) in str(exc)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_device_is_refused_without_reading():
    exc = _returns_within(lambda: read_tir("/dev/zero"), 10.0)
    assert isinstance(exc, InputError) and "found a device" in str(exc)


def test_directory_and_oversized_file_are_refused(tmp_path):
    with pytest.raises(InputError, match="found a directory"):
        read_tir(tmp_path)
    big = tmp_path / "big.tir"
    with open(big, "wb") as fh:
        fh.truncate(MAX_TIR_BYTES + 1)  # sparse: nothing is written
    with pytest.raises(InputError, match=f"at most {MAX_TIR_BYTES} bytes"):
        read_tir(big)


@pytest.mark.parametrize("edit", [
    lambda t: _set(t, "LMUY", "0"),
    lambda t: _set(t, "PKY2", "0"),
    lambda t: _set(t, "LONGVL", "1e200"),
    lambda t: _set(t, "PKX3", "1e154"),
    lambda t: _set(t, "NOMPRES", "1e-300"),
    lambda t: _set(t, "INFLPRES", "-1"),
    lambda t: "[MODEL]\nFITTYP = 61\n[VERTICAL]\nFNOMIN = 4000\n[LATERAL_COEFFICIENTS]\n",
])
def test_cli_refuses_with_one_line_and_exit_2(tmp_path, capsys, edit):
    p = tmp_path / "cli.tir"
    p.write_text(edit(_text()), encoding="utf-8")
    assert main(["tire", str(p), "--load", "1200", "--slip", "4"]) == 2
    err = capsys.readouterr().err.strip()
    assert str(p) in err and len(err.splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("args,what", [
    (["--pressure", "-1"], "--pressure"), (["--pressure", "1e300"], "--pressure"),
    (["--load", "-5"], "--load"), (["--slip", "90"], "--slip"), (["--kappa", "nan"], "--kappa"),
])
def test_cli_refuses_bad_point_arguments(capsys, args, what):
    assert main(["tire", str(GOOD), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert what in err and len(err.splitlines()) == 1


def _cli_cornering_stiffness(capsys, *args) -> float:
    assert main(["tire", str(EXAMPLE_TIRES / "ff_front_treaded.tir"), "--load", "1200",
                 "--slip", "4", *args]) == 0
    out = capsys.readouterr().out
    return float(re.search(r"dFy/dalpha\(0\) = (\S+) N/deg", out).group(1))


def test_cli_cornering_stiffness_uses_the_pressure(capsys):
    """The dFy/dalpha(0) line at --pressure p is the slope of Fy at that pressure: a central
    difference of the tyre's own Fy at +-0.001 deg (independent of the analytic slope)."""
    tire = MagicFormula.from_tir(EXAMPLE_TIRES / "ff_front_treaded.tir")
    h = math.radians(1e-3)
    for p in (75000.0, 300000.0):
        cli = _cli_cornering_stiffness(capsys, "--pressure", f"{p:g}")
        fd = (float(tire.lateral_force(h, 0.0, 1200.0, pressure=p))
              - float(tire.lateral_force(-h, 0.0, 1200.0, pressure=p))) / (2 * h)
        assert cli == pytest.approx(fd * math.pi / 180, abs=0.01), p
    # and the two pressures differ (the file has pressure terms)
    lo = _cli_cornering_stiffness(capsys, "--pressure", "75000")
    hi = _cli_cornering_stiffness(capsys, "--pressure", "300000")
    assert abs(lo - hi) > 50.0


def test_long_or_binary_lines_give_a_short_message(tmp_path):
    for junk in ("X" * 5000, "\x00\x01" * 300, "K" * 200 + " = 1", "[" + "S" * 3000):
        p = tmp_path / "junk.tir"
        p.write_text(_text().replace("[MODEL]", junk + "\n[MODEL]", 1), encoding="utf-8")
        with pytest.raises(InputError) as ei:
            read_tir(p)
        msg = str(ei.value)
        assert len(msg) < len(str(p)) + 200 and msg.isprintable(), msg
