"""Summaries: the Sobol' indices and ranking of a linear car match its closed form; effects,
interactions and the Pareto front match independent recomputations; the HTML page."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from fourdof.cli import main
from fourdof.explore import explore, summarise

HERE = Path(__file__).resolve().parent
CAR = HERE / "data" / "linear_lt.toml"
G0 = 9.80665
AY = 0.8 * G0

PLAN = """\
[design]
type = "{design}"
samples = {samples}
seed = 3

[analysis]
type = "points"
[[analysis.point]]
name = "mid"
ay_g = 0.8
radius_m = 50

[[parameter]]
key = "front.bar.bench_rate_N_per_m"
range = [0, 40000]

[[parameter]]
key = "rear.bar.bench_rate_N_per_m"
range = [0, 20000]

[[parameter]]
key = "front.tire.cornering_stiffness_N_per_deg"
range = [400, 600]
"""


def closed_form_share(kbf, kbr):
    """Front share of lateral load transfer of linear_lt.toml at 0.8 g (written from the car data).

    Roll centres on the ground, rigid chassis and tyres: each axle's load-transfer moment is
    its unsprung mass's m_u a h_u plus its roll stiffness times the body roll phi, where
    K phi = m_s a h_s + m_s g h_s sin(phi). Roll stiffness of an axle [N m/rad]: springs
    k IR^2 t^2 / 2, bar (bench rate, one end held) k_bar IR_bar^2 t^2.
    """
    kbf, kbr = np.asarray(kbf, float), np.asarray(kbr, float)
    Kf = 60000 * 0.8**2 * 1.50**2 / 2 + kbf * 0.5**2 * 1.50**2
    Kr = 70000 * 0.8**2 * 1.45**2 / 2 + kbr * 0.5**2 * 1.45**2
    K = Kf + Kr
    ms, hs = 600 - 30 - 34, 0.30
    phi = np.zeros_like(K)
    for _ in range(60):
        phi = (ms * AY * hs + ms * G0 * hs * np.sin(phi)) / K
    Muf, Mur = 30 * AY * 0.30, 34 * AY * 0.30
    return (Muf + Kf * phi) / (Muf + Mur + K * phi)


@pytest.fixture(scope="module")
def sobol_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("sobol")
    plan = d / "plan.toml"
    plan.write_text(PLAN.format(design="sobol_sa", samples=64))
    explore(CAR, plan, d / "results", workers=1)
    return d / "results"


def test_model_matches_the_closed_form_on_every_setup(sobol_run):
    s = summarise(sobol_run, by="lateral_load_transfer_front_share")
    t = s.setups.sort_values("setup_id")
    assert len(t) == 64 * (3 + 2) and t["converged"].all()
    cf = closed_form_share(t["front.bar.bench_rate_N_per_m"], t["rear.bar.bench_rate_N_per_m"])
    assert np.max(np.abs(t["lateral_load_transfer_front_share"] - cf)) < 1e-5


def test_sobol_indices_and_ranking_match_the_closed_form(sobol_run):
    from SALib.analyze import sobol

    s = summarise(sobol_run, by="lateral_load_transfer_front_share")
    t = s.setups.sort_values("setup_id")
    # the closed form's own indices, on the same sample, computed here with SALib
    y = closed_form_share(t["front.bar.bench_rate_N_per_m"], t["rear.bar.bench_rate_N_per_m"])
    problem = {"num_vars": 3, "names": ["f", "r", "c"],
               "bounds": [[0, 40000], [0, 20000], [400, 600]]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = sobol.analyze(problem, np.asarray(y), calc_second_order=False, seed=3)
    got = s.sensitivity[s.sensitivity["metric"] == "lateral_load_transfer_front_share"]
    got = got.set_index("parameter")
    keys = ["front.bar.bench_rate_N_per_m", "rear.bar.bench_rate_N_per_m",
            "front.tire.cornering_stiffness_N_per_deg"]
    for j, k in enumerate(keys):
        assert got.loc[k, "S1"] == pytest.approx(ref["S1"][j], abs=2e-3)
        assert got.loc[k, "ST"] == pytest.approx(ref["ST"][j], abs=2e-3)
        assert got.loc[k, "S1_conf"] > 0 or k.endswith("per_deg")
    # ranking: the front bar (wider range of roll stiffness) first, the tyre last with ~0
    order = list(got["ST"].sort_values(ascending=False).index)
    ref_order = [keys[j] for j in np.argsort(-ref["ST"])]
    assert order == ref_order
    assert order[-1] == "front.tire.cornering_stiffness_N_per_deg"
    assert abs(got.loc[order[-1], "ST"]) < 1e-6
    # analytically: with no interaction of note, S1 ~ ST for the bars
    for k in keys[:2]:
        assert got.loc[k, "ST"] - got.loc[k, "S1"] < 0.1


def test_morris_screens_the_inert_parameter(tmp_path):
    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN.format(design="morris", samples=12))
    explore(CAR, plan, tmp_path / "r", workers=1)
    s = summarise(tmp_path / "r", by="lateral_load_transfer_front_share")
    m = s.sensitivity[s.sensitivity["metric"] == "lateral_load_transfer_front_share"]
    m = m.set_index("parameter")
    assert m.loc["front.tire.cornering_stiffness_N_per_deg", "mu_star"] < 1e-9
    assert m.loc["front.bar.bench_rate_N_per_m", "mu_star"] > 0.01
    # mu is signed: a stiffer front bar raises the front share, a stiffer rear bar lowers it
    assert m.loc["front.bar.bench_rate_N_per_m", "mu"] > 0
    assert m.loc["rear.bar.bench_rate_N_per_m", "mu"] < 0


def test_effects_interactions_pareto_and_page(tmp_path, capsys):
    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN.format(design="full_factorial", samples=4).replace(
        "samples = 4\n", "levels = 4\n"))
    out = tmp_path / "r"
    explore(CAR, plan, out, workers=1)
    html = tmp_path / "page.html"
    assert main(["explore", "--summarise", str(out), "--by", "lateral_load_transfer_front_share",
                 "--pareto", "lateral_load_transfer_front_share:max,roll_front_deg:min",
                 "--html", str(html)]) == 0
    text = capsys.readouterr().out
    assert "best by lateral_load_transfer_front_share" in text
    assert main(["explore", "--summarise", str(out), "--top", "3", "--html", str(tmp_path / "b.html"),
                 "--json", str(tmp_path / "s.json"), "--csv", str(tmp_path / "best.csv")]) == 0
    import json

    import pandas as pd

    d = json.loads((tmp_path / "s.json").read_text())
    assert d["setups_done"] == 64 and d["failed"] == 0 and len(d["best"]) == 3
    assert d["by"] == "understeer_angle_deg"  # the points analysis' default ranking
    assert len(pd.read_csv(tmp_path / "best.csv")) == 3
    page = html.read_text()
    assert page.count("data:image/png;base64,") >= 3 and "<script" not in page
    s = summarise(out, by="lateral_load_transfer_front_share",
                  pareto="lateral_load_transfer_front_share:max,roll_front_deg:min")
    t = s.setups
    # best = the largest front share, which is the stiffest front bar with the softest rear
    assert s.best.iloc[0]["lateral_load_transfer_front_share"] == t[
        "lateral_load_transfer_front_share"].max()
    # main effect of the front bar = spread of its four level means, recomputed here
    means = t.groupby("front.bar.bench_rate_N_per_m")["lateral_load_transfer_front_share"].mean()
    es = s.effect_sizes.set_index(["parameter", "metric"])["effect"]
    assert es[("front.bar.bench_rate_N_per_m", "lateral_load_transfer_front_share")] == (
        pytest.approx(means.max() - means.min()))
    assert es[("front.tire.cornering_stiffness_N_per_deg",
               "lateral_load_transfer_front_share")] < 1e-9
    # the tyre does not interact with the bars; the two bars do (the share is a ratio)
    it = s.interactions.set_index(["parameter_a", "parameter_b", "metric"])["interaction_rms"]
    m = "lateral_load_transfer_front_share"
    assert it[("front.bar.bench_rate_N_per_m", "front.tire.cornering_stiffness_N_per_deg", m)] < 1e-9
    assert it[("front.bar.bench_rate_N_per_m", "rear.bar.bench_rate_N_per_m", m)] > 1e-5
    # Pareto front against a brute-force O(n^2) dominance check
    a = t["lateral_load_transfer_front_share"].to_numpy()
    b = -t["roll_front_deg"].to_numpy()
    front = set()
    for i in range(len(t)):
        dominated = np.any((a >= a[i]) & (b >= b[i]) & ((a > a[i]) | (b > b[i])))
        if not dominated:
            front.add((round(a[i], 12), round(b[i], 12)))
    got = {(round(x, 12), round(-y, 12)) for x, y in
           zip(s.pareto["lateral_load_transfer_front_share"], s.pareto["roll_front_deg"])}
    assert got == front and len(got) >= 2


def test_summarise_refuses_what_is_not_results(tmp_path, capsys):
    assert main(["explore", "--summarise", str(tmp_path)]) == 2
    assert "manifest" in capsys.readouterr().err

