"""Leave-one-out scores against their definitions on a known Gaussian."""
import numpy as np
import pytest

from rocket_sim.analysis.loo import _landing_scores, summary


def test_a_fix_on_the_two_sigma_ellipse_scores_d2_four_and_its_share_of_points_inside():
    rng = np.random.default_rng(11)
    cov = np.array([[400.0**2, 0.0], [0.0, 100.0**2]])
    points = rng.multivariate_normal([1000.0, -500.0], cov, size=20000)
    fix = np.array([1000.0 + 2 * 400.0, -500.0])
    s = _landing_scores(points, fix, nominal=np.array([1000.0, -500.0]))
    assert s["landing_d2"] == pytest.approx(4.0, rel=0.03)
    # The share of a 2-D Gaussian within d^2 = 4 is 1 - exp(-2) = 0.865.
    assert s["landing_pit"] == pytest.approx(1 - np.exp(-2.0), abs=0.01)
    assert s["inside_2sigma"] == (s["landing_d2"] <= 4.0) and not s["inside_1sigma"]
    assert s["miss_nominal_m"] == pytest.approx(800.0)
    assert s["ellipse_2sigma_area_km2"] == pytest.approx(4 * np.pi * 400 * 100 / 1e6, rel=0.03)


def test_the_summary_counts_what_the_rows_say():
    rows = [{"apogee_inside_90": True, "apogee_pit": 0.5, "apogee_half_width_percent": 6.0},
            {"apogee_inside_90": False, "apogee_pit": 0.99, "apogee_half_width_percent": 10.0, "landing_d2": 5.0,
             "inside_1sigma": False, "inside_2sigma": False, "landing_pit": 0.9, "miss_nominal_m": 300.0,
             "miss_mean_m": 200.0}]
    s = summary(rows)
    assert s["apogee_inside_90"] == 1 and s["apogee_mean_half_width_percent"] == 8.0
    assert s["landings"] == 1 and s["inside_2sigma"] == 0 and s["median_miss_nominal_m"] == 300.0
