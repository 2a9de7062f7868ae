"""Regenerate tests/data/golden_headline.json (the README's headline table as data).

Run from the repository root: ``.venv/bin/python tests/golden/make_golden_headline.py``.
Only after a deliberate change of a headline number: the golden test exists so that a
refactor cannot move one silently.
"""

from __future__ import annotations

import json
from pathlib import Path

import fourdof
from fourdof.analyses.sweep import sweep

REPO = Path(__file__).resolve().parents[2]
CARS = ("formula_ford_a", "formula_ford_b", "cart_indy", "imsa_gts", "winston_cup")
G = 9.80665
PARAMETRIC = {"front.kinematics.steer": "parametric"}


def headline(car: str, overrides: dict | None = None) -> dict:
    v = fourdof.load_vehicle(REPO / "examples" / car / "vehicle.toml", overrides=overrides)
    sw = sweep(v, radius_m=50.0)
    g = sw.gradients
    it = []
    for frozen in (True, False):
        r = fourdof.solve(v, ay=0.8 * G, radius=50.0, method="fixed-point",
                          freeze_motion_ratio=frozen)
        it.append(r.convergence.iterations)
    newton = fourdof.solve(v, ay=0.8 * G, radius=50.0)
    return {"limit_g": sw.limit["lateral_acceleration_g"], "limit_cause": sw.limit["cause"],
            "understeer_deg_per_g": g["understeer_deg_per_g"],
            "roll_front_deg_per_g": g["roll_front_deg_per_g"],
            "roll_rear_deg_per_g": g["roll_rear_deg_per_g"],
            "front_lt_share": g["lateral_load_transfer_front_share"],
            "fixed_point_iterations_frozen": it[0], "fixed_point_iterations_active": it[1],
            "newton_iterations": newton.convergence.iterations}


def main() -> None:
    data = {
        "note": ("The README headline table (examples/*/vehicle.toml at R 50 m: the limit and "
                 "its cause from fourdof.analyses.sweep, the linear-range gradients and front "
                 "LT share of that sweep, fixed-point iterations at 0.8 g with the motion ratio "
                 "frozen and active, Newton iterations at 0.8 g), written by "
                 "tests/golden/make_golden_headline.py."),
        "tolerance": {"limit_g": 1e-3, "understeer_deg_per_g": 5e-4,
                      "roll_front_deg_per_g": 5e-4, "roll_rear_deg_per_g": 5e-4,
                      "front_lt_share": 5e-4},
        "cars": {car: headline(car) for car in CARS},
        "parametric_note": (
            "The same figures with the front wheels steered by the parametric Ackermann form "
            "(front.kinematics.steer = \"parametric\"), as every car was solved before the "
            "solver steered double-wishbone fronts through the rack: these must not move. "
            "The 'cars' figures of the hardpoint cars moved when the front wheels began to "
            "steer through the linkage (Ackermann and steer camber from the tie rods). "
            "front_lt_share is the linear-range slope ratio of the axles' load-transfer "
            "moments (it was the mean of the per-point shares, which the steer's diagonal "
            "jacking at zero a_y distorts; the change moved winston_cup 0.638 -> 0.640 and "
            "no other car at 5e-4)."),
        "cars_parametric_steer": {car: headline(car, PARAMETRIC) for car in CARS},
    }
    out = REPO / "tests" / "data" / "golden_headline.json"
    out.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
