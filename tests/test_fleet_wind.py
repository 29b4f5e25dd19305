"""The wind measured from a descent track against a drift flown in closed form; persistence pairs and
the drift chi-square against their definitions."""
from datetime import UTC, datetime, timedelta

import numpy as np
import pymap3d
import pytest

from rocket_sim.analysis.fleet import FleetFlight
from rocket_sim.analysis.fleet_wind import (
    HEIGHTS,
    TrackPair,
    drift_chi_square,
    measured_wind,
    persistence_differences,
)
from rocket_sim.core.atmosphere import Profile
from rocket_sim.core.constants import G0
from rocket_sim.core.rocket import LaunchSite
from rocket_sim.stochastic.wind_model import fit

PAD = (39.39, -8.29, 100.0)
DESCENT = 20.0


def wind(z):
    """A strong shear (5 m/s per km east), so that the canopy's lag shows: 0.2 m/s at 20 m/s descent."""
    return np.stack([2.0 + z / 200.0, -1.0 + z / 1000.0], axis=-1)


def drift_track(path, frozen=None):
    """A canopy falling at 20 m/s from 3,000 m, its drift lagging the wind by tau = v_z / g
    (dv/dt = (w - v) / tau), fixes at 5 Hz; ``frozen`` (t0, t1): the receiver repeats its last fix."""
    tau, dt = DESCENT / G0, 1e-3
    t = np.arange(0.0, 3000.0 / DESCENT - 1.0, dt)
    z = 3000.0 - DESCENT * t
    v, p, positions = wind(3000.0), np.zeros(2), []
    for k in range(t.size):
        positions.append(p.copy())
        v = v + dt * (wind(z[k]) - v) / tau
        p = p + dt * v
    every = int(round(0.2 / dt))
    t, z, positions = t[::every], z[::every], np.array(positions)[::every]
    lat, lon, alt = pymap3d.enu2geodetic(positions[:, 0], positions[:, 1], z, *PAD)
    if frozen is not None:
        inside = np.flatnonzero((t >= frozen[0]) & (t <= frozen[1]))
        lat[inside], lon[inside] = lat[inside[0]], lon[inside[0]]
    rows = ["ts,latitude,longitude,altitude", f"-2,{PAD[0]},{PAD[1]},{PAD[2]}", f"-1,{PAD[0]},{PAD[1]},{PAD[2]}"]
    rows += [f"{a:.3f},{b:.9f},{c:.9f},{d:.3f}" for a, b, c, d in zip(t + 0.5, lat, lon, alt)]
    path.write_text("\n".join(rows) + "\n")
    return FleetFlight("drift", None, None, path, (LaunchSite(*PAD), None))


def test_the_wind_is_read_from_the_drift_with_the_canopy_s_lag_taken_out(tmp_path):
    heights, measured, rates = measured_wind(drift_track(tmp_path / "track.csv"))
    assert heights.min() <= 400.0 and heights.max() >= 2600.0
    np.testing.assert_allclose(rates, DESCENT, atol=0.01)
    # A bin's mean of a linear wind is the wind at the bin's centre; the uncorrected drift is 0.2 m/s off.
    np.testing.assert_allclose(measured, wind(heights), atol=0.03)


def test_a_receiver_that_repeats_its_last_fix_measures_nothing_there(tmp_path):
    """Seconds 40-70 (2,200-1,600 m) frozen: those heights are left out, not read as a standstill."""
    heights, measured, _ = measured_wind(drift_track(tmp_path / "track.csv", frozen=(40.0, 70.0)))
    assert not np.any((heights > 1700.0) & (heights < 2100.0))
    assert heights.max() >= 2600.0
    np.testing.assert_allclose(measured, wind(heights), atol=0.03)


def test_persistence_pairs_are_the_profile_an_hour_later_minus_the_profile_now():
    z = np.array([100.0, 3000.0, 7000.0])
    start = datetime(2022, 10, 13, 10, tzinfo=UTC)
    profiles = {start + timedelta(hours=k): Profile(z, np.full(3, 1.0 + k), np.full(3, -2.0 * k)) for k in range(3)}
    profiles[start + timedelta(hours=5)] = Profile(z, np.full(3, 9.0), np.zeros(3))
    d = persistence_differences([("file.nc", 100.0, profiles)], 1.0)
    np.testing.assert_allclose(d["east"], np.ones((2, HEIGHTS.size)))
    np.testing.assert_allclose(d["north"], np.full((2, HEIGHTS.size), -2.0))


def test_tracks_drawn_from_the_model_give_a_drift_chi_square_of_one_per_degree_of_freedom():
    rng = np.random.default_rng(7)
    heights = HEIGHTS[:16]
    sample = {name: np.cumsum(rng.normal(0, 0.5, (300, heights.size)), axis=1) for name in ("east", "north")}
    model = fit(sample, heights, n_basis=6)
    draws = model.sample(rng, n=400, noise=True)
    covered = heights[2:12]
    pairs = [TrackPair("draw", covered, np.stack([draws["east"][k, 2:12], draws["north"][k, 2:12]], axis=1),
                       np.zeros((covered.size, 2)), np.linspace(5.0, 25.0, covered.size)) for k in range(400)]
    total, dof = drift_chi_square(model, pairs)
    assert dof == 800
    # chi^2 with 800 degrees of freedom: 1 +- 0.05 per degree (1 sigma); 0.15 is three.
    assert total / dof == pytest.approx(1.0, abs=0.15)
