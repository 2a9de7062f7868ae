"""The report opens in a real browser (headless Chromium): it renders, the images are there,
and the console is clean. Skipped when /usr/bin/chromium is absent."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
MINIMAL = Path(__file__).resolve().parents[2] / "examples" / "minimal" / "vehicle.toml"

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not CHROMIUM.exists(), reason="needs /usr/bin/chromium")]


def _chromium(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr",
           "--v=0", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=90, check=False)


def test_report_renders_in_chromium(tmp_path):
    from fourdof.report import build_report
    from fourdof.vehicle.loader import load_vehicle

    rep = build_report(load_vehicle(MINIMAL), ay_g=1.0, cap_g=3.0)
    page = tmp_path / "report.html"
    rep.write(page)
    n_img = rep.html.count("<img ")
    shot = tmp_path / "shot.png"
    r = _chromium(tmp_path, "--window-size=1280,2400", f"--screenshot={shot}", page.as_uri())
    assert shot.exists(), r.stderr[-2000:]
    import matplotlib.image as mpimg

    im = mpimg.imread(shot)
    assert im.shape[0] >= 2000 and im.shape[1] >= 1200
    assert float(np.std(im[..., :3])) > 0.05  # not blank
    # some dark text pixels and some mid-tone (plot/table) pixels
    grey = im[..., :3].mean(-1)
    assert (grey < 0.3).mean() > 0.002 and (grey > 0.95).mean() > 0.3
    console = [ln for ln in r.stderr.splitlines() if "CONSOLE" in ln]
    assert not console, console
    r = _chromium(tmp_path, "--dump-dom", page.as_uri())
    dom = r.stdout
    assert "<section id=\"force-path\">" in dom
    imgs = re.findall(r"<img [^>]*src=\"data:image/png;base64,[A-Za-z0-9+/=]{1000,}\"", dom)
    assert len(imgs) == n_img >= 1
    assert not [ln for ln in r.stderr.splitlines() if "CONSOLE" in ln]


def test_report_with_a_comparison_renders_in_chromium(tmp_path):
    from fourdof.report import build_report
    from fourdof.vehicle.loader import load_vehicle

    base = load_vehicle(MINIMAL)
    changed = load_vehicle(MINIMAL, overrides={"front.bar.bench_rate_N_per_m": 30000.0})
    rep = build_report(base, ay_g=1.0, cap_g=3.0, changed=changed,
                       changes={"front.bar.bench_rate_N_per_m": 30000.0})
    page = tmp_path / "report.html"
    rep.write(page)
    r = _chromium(tmp_path, "--dump-dom", page.as_uri())
    dom = r.stdout
    assert "<section id=\"comparison\">" in dom
    sec = dom.split("<section id=\"comparison\">")[1].split("</section>")[0]
    assert "Verdict:" in sec and "front elastic load transfer [N]" in sec
    imgs = re.findall(r"<img [^>]*src=\"data:image/png;base64,[A-Za-z0-9+/=]{1000,}\"", sec)
    assert len(imgs) == 1
    assert not [ln for ln in r.stderr.splitlines() if "CONSOLE" in ln]
