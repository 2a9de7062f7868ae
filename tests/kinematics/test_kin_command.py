"""The ``fourdof kinematics`` report functions on axles built directly."""

from __future__ import annotations

import json

import numpy as np
from kinhelpers import parallel_hp

from fourdof.commands.kinematics import format_report, kinematics_report, report_figure, report_frame
from fourdof.io import dumps_json
from fourdof.kinematics.base import IndependentAxle
from fourdof.kinematics.hardpoints import HardpointCorner
from fourdof.kinematics.solid_axle import SolidAxle


def test_report_hardpoint_axle(tmp_path):
    hp = parallel_hp()
    ax = IndependentAxle(HardpointCorner(hp), HardpointCorner(hp.mirrored()))
    rep = kinematics_report(ax, 1.4)
    assert "kingpin_inclination_deg" in rep["corners"]["left"]["static_alignment"]
    assert abs(rep["static_roll_centre_height_m"]) < 1e-9
    json.loads(dumps_json(rep))
    text = format_report(rep)
    assert "roll centre vs body roll" in text and "KPI" in text
    df = report_frame(rep)
    assert set(df["corner"]) == {"left", "right"} and "spring_ir" in df
    fig = report_figure(rep)
    fig.savefig(tmp_path / "k.png")


def test_report_solid_axle():
    ax = SolidAxle(track_m=1.54, spring_base_m=1.0, panhard_body_end_height_m=0.3,
                   panhard_axle_end_height_m=0.22)
    rep = kinematics_report(ax, 1.54, axle="rear")
    assert np.isclose(rep["static_roll_centre_height_m"], 0.26)
    assert "static_alignment" not in rep["corners"]["left"]
