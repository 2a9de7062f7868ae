"""The envelope's figures of merit against shapes whose answers are known by hand."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from fourdof.analyses.envelope_metrics import (
    envelope_metrics,
    gg_area_g2,
    lateral_at_braking_g,
)
from fourdof.conventions import G0


def shape(rho_g_of_theta, n=72):
    theta = np.array([-180.0 + 360.0 * k / n for k in range(n)])
    rho = np.array([rho_g_of_theta(t) for t in theta]) * G0
    t = np.radians(theta)
    return SimpleNamespace(theta_deg=theta, ax_m_s2=rho * np.sin(t), ay_m_s2=rho * np.cos(t))


def test_a_circle_of_one_g_has_the_inscribed_polygons_area():
    n = 72
    env = shape(lambda t: 1.0, n)
    # the regular n-gon inscribed in the unit circle: (n/2) sin(2 pi / n)
    assert gg_area_g2(env) == pytest.approx(0.5 * n * math.sin(2 * math.pi / n), rel=1e-12)


def test_the_axis_limits_of_an_ellipse():
    # ay 1.4 g, braking 1.2 g, drive 0.6 g: an ellipse per half
    def rho(t):
        b = 0.6 if t > 0 else 1.2
        c, s = math.cos(math.radians(t)), math.sin(math.radians(t))
        return 1.0 / math.hypot(c / 1.4, s / b)
    m = envelope_metrics(shape(rho), braking_g=0.6)
    assert m["max_lateral_g"] == pytest.approx(1.4, rel=1e-12)
    assert m["max_lateral_right_g"] == pytest.approx(1.4, rel=1e-12)
    assert m["max_braking_g"] == pytest.approx(1.2, rel=1e-12)
    assert m["max_drive_g"] == pytest.approx(0.6, rel=1e-12)
    # on the ellipse, braking at half its limit leaves ay = 1.4 sqrt(1 - 0.25); the
    # polygon's chord sits inside the arc by less than 1 % with 5 deg directions
    assert m["lateral_at_braking_g"] == pytest.approx(1.4 * math.sqrt(0.75), rel=0.01)
    assert m["lateral_at_braking_g"] < 1.4 * math.sqrt(0.75)
    assert math.isnan(lateral_at_braking_g(shape(rho), 1.3))  # it never brakes that hard
