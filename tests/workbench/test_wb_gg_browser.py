"""The workbench's g-g panel in a real browser (Playwright on the system Chromium).

A private copy of examples/formula_ford_b (load-sensitive tyres: an envelope of 8 directions
costs a few seconds). The g-g speed follows the page's test (on the default 50 m radius at
1.0 g: the reference point's speed, √(a_y R)); the brake balance, which the page does not
offer as a field, is added as a key and moved forward; *compute g-g* with 8 directions draws
both polygons with their points by cause, the verdict and the table, which show the numbers
``POST /api/gg`` answers for the same request; an edit afterwards marks the g-g as stale; the
g-g CSV downloads; with *all variants* a second variant is drawn and tabled beside the
first.

Skipped only when no Chromium executable is found.
"""

from __future__ import annotations

import math

import pytest
from test_wb_browser import ARGS, CHROMIUM
from wb_paths import copy_car

from fourdof.conventions import G0
from fourdof.workbench.server import BackgroundServer

BALANCE = "brakes.front_share"

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(CHROMIUM is None, reason="no browser executable found: the "
                                                          "workbench g-g test did not run")]


def _status(page, text: str, testid: str = "status", timeout: float = 60000) -> None:
    from playwright.sync_api import expect

    expect(page.locator(f'[data-testid="{testid}"]')).to_contain_text(text, timeout=timeout)


def test_gg_panel_draws_both_envelopes_with_verdict_and_table(tmp_path):
    from playwright.sync_api import expect, sync_playwright

    car = copy_car(tmp_path, "formula_ford_b")
    problems: list[str] = []
    srv = BackgroundServer(car)
    with srv as url, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            context = browser.new_context(viewport={"width": 1366, "height": 900},
                                          accept_downloads=True)
            page = context.new_page()
            page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
            page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
            page.goto(url)
            _status(page, "0 edited key(s)")
            # -- the speed of the test: on the 50 m radius at the reference 1.0 g, √(a_y R)
            speed = float(page.locator('[data-testid="gg-speed"]').input_value())
            assert speed == pytest.approx(math.sqrt(1.0 * G0 * 50.0), abs=0.006)
            # -- the brake balance forward (a key the page does not list: added)
            page.locator('[data-testid="add-key"]').fill(BALANCE)
            page.locator('[data-testid="add-button"]').click()
            field = page.locator(f'[data-testid="field-{BALANCE}"]')
            field.fill("0.7")
            field.press("Enter")
            _status(page, f"{BALANCE}=0.7")
            # -- compute the g-g with 8 directions
            page.locator('[data-testid="gg-directions"]').select_option("8")
            page.locator('[data-testid="gg-button"]').click()
            _status(page, "8 directions: computed in", "gg-status", 120000)
            page.wait_for_function("() => document.body.dataset.plotly === '1'", timeout=30000)
            expect(page.locator("#plot-gg .scatterlayer .trace").first).to_be_visible()
            # the same request answered by the server (its envelopes are cached by now)
            answer = page.evaluate(
                """async s => (await fetch('/api/gg', {method: 'POST', headers:
                {'Content-Type': 'application/json'}, body: JSON.stringify({fields:
                {'brakes.front_share': '0.7'}, speed_m_s: s, directions: 8,
                baseline: null})})).json()""", speed)
            assert answer["ok"] and answer["cached"], answer.get("message")
            assert page.locator('[data-testid="gg-verdict"]').text_content() == answer["verdict"]
            assert "braking -" in answer["verdict"]
            # two polygons and one marker trace per cause kind of each car
            kinds = len(set(answer["base"]["cause"])) + len(set(answer["edited"]["cause"]))
            assert page.locator("#plot-gg .scatterlayer .trace").count() == 2 + kinds
            legend = page.locator("#plot-gg .legend").text_content()
            assert "baseline" in legend and "variant A" in legend and "front lock" in legend
            m = answer["metrics"]
            for key in ("max_braking_g", "max_lateral_g", "max_drive_g", "gg_area_g2"):
                assert page.locator(f'[data-testid="gg-base-{key}"]').text_content() == (
                    f"{m[key]['base']:.3f}"), key
                assert page.locator(f'[data-testid="gg-edited-{key}"]').text_content() == (
                    f"{m[key]['changed']:.3f}"), key
            assert m["max_braking_g"]["change"] < 0
            assert page.locator('[data-testid="gg-change-max_braking_g"]').text_content() == (
                f"{m['max_braking_g']['change']:.3f}")
            # -- the CSV of the g-g: one row per direction, then the figures
            with page.expect_download() as dl:
                page.locator('[data-testid="gg-csv"]').click()
            rows = dl.value.path().read_text(encoding="utf-8").splitlines()
            assert rows[0].startswith("theta_deg,baseline_ay_g") and len(rows) >= 1 + 8 + 1
            table = [r.split(",") for r in rows[1:9]]
            assert [float(r[0]) for r in table] == [-135, -90, -45, 0, 45, 90, 135, 180]
            assert table[1][4] == table[1][8] == "front lock"  # pure braking, both cars
            # -- every variant: B, a copy of A (its envelope is A's, kept by the server)
            page.locator('[data-testid="add-variant"]').click()
            _status(page, "B: updated")
            page.locator('[data-testid="gg-all"]').check()
            _status(page, "has changed since", "gg-status")  # A's g-g only, B not in it
            page.locator('[data-testid="gg-button"]').click()
            _status(page, "variant A, variant B against the base file", "gg-status")
            for name in ("A", "B"):
                assert page.locator(f'[data-testid="gg-verdict-{name}"]').text_content() == (
                    f"{name}: {answer['verdict']}")
                assert page.locator(f'[data-testid="gg-edited-max_braking_g-{name}"]'
                                    ).text_content() == f"{m['max_braking_g']['changed']:.3f}"
            kinds += len(set(answer["edited"]["cause"]))
            assert page.locator("#plot-gg .scatterlayer .trace").count() == 3 + kinds
            # -- another edit: the g-g shown is marked as not this setup's
            field.fill("0.66")
            field.press("Enter")
            _status(page, f"{BALANCE}=0.66")
            _status(page, "has changed since", "gg-status")
        finally:
            browser.close()
    assert not problems, problems
