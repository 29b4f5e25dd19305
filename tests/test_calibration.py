"""Calibration recovers the factors a flight was flown with from its records; the fleet's statistics
and the uncertainty file against their definitions."""
import json
import math
from pathlib import Path

import numpy as np
import pymap3d
import pytest

from rocket_sim.analysis.calibration import calibrate_flight
from rocket_sim.analysis.fleet import FleetFlight
from rocket_sim.flight.result import OUTPUT_COLUMNS
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.config import load_rocket
from rocket_sim.io.errors import InputError
from rocket_sim.io.profile import load_atmosphere
from rocket_sim.io.uncertainty import load_uncertainty, resolve_uncertainty, save_uncertainty
from rocket_sim.stochastic.sampling import draw_flight
from rocket_sim.stochastic.uncertainty import PAPER, from_factors

ROOT = Path(__file__).resolve().parent.parent

NDRT = ROOT / "rocket_sim" / "data" / "rockets" / "ndrt_2020.yaml"
FLOWN = {"c_a": 0.9, "c_d": 1.3, "tower_azimuth": 0.4, "tower_elevation": -0.05}


def records_of(tmp_path, values):
    """A log (altitude above the pad at 20 Hz) and a GNSS track (5 Hz) of NDRT flown with ``values``."""
    config = load_rocket(NDRT)
    history, _ = fly(config, load_atmosphere(config.weather, config.site), values=values).bodies["rocket"].history()
    col = OUTPUT_COLUMNS.index
    t, east, north, up = (history[:, col(c)] if c != "t" else history[:, 0] for c in ("t", "x", "y", "z"))
    grid = np.arange(0.0, t[-1], 0.05)
    rows = ["time,altitude"] + [f"{-1.0 + 0.05 * k:.2f},0.0" for k in range(20)]
    rows += [f"{s:.2f},{z:.3f}" for s, z in zip(grid, np.interp(grid, t, up))]
    (tmp_path / "log.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "columns.yaml").write_text("time: {column: time, unit: s}\naltitude: {column: altitude, unit: m}\n")
    site = config.site
    fixes = grid[::4]
    lat, lon, _ = pymap3d.enu2geodetic(np.interp(fixes, t, east), np.interp(fixes, t, north), 0.0,
                                       site.latitude, site.longitude, 0.0)
    track = ["ts,latitude,longitude"] + [f"{-3 + k},{site.latitude:.9f},{site.longitude:.9f}" for k in range(3)]
    track += [f"{s + 0.01:.2f},{a:.9f},{b:.9f}" for s, a, b in zip(fixes, lat, lon)]
    (tmp_path / "track.csv").write_text("\n".join(track) + "\n")
    return FleetFlight("recorded", NDRT, {"file": tmp_path / "log.csv", "columns": tmp_path / "columns.yaml"},
                       tmp_path / "track.csv")


def test_calibration_recovers_the_factors_a_flight_was_flown_with(tmp_path):
    row = calibrate_flight(records_of(tmp_path, FLOWN))
    assert row["c_a"] == pytest.approx(0.9, abs=0.01)
    # Each canopy's rate read in its band: the drogue's in thinning air, the main's low and short.
    assert row["c_d"]["drogue"] == pytest.approx(1.3, rel=0.03)
    assert row["tower_azimuth"] == pytest.approx(0.4, abs=0.03)
    assert row["tower_elevation"] == pytest.approx(-0.05, abs=0.005)
    assert row["apogee_fit_residual_m"] < 2.0


def test_a_flight_as_published_calibrates_to_no_change(tmp_path):
    row = calibrate_flight(records_of(tmp_path, {}))
    assert row["c_a"] == pytest.approx(1.0, abs=0.005)
    assert all(v == pytest.approx(1.0, rel=0.02) for v in row["c_d"].values())
    # NDRT's rail is vertical: untilted, any azimuth is the same rail. The records place the apogee to
    # within their sampling: the log's 20 Hz its time to 25 ms, the 5 Hz track's interpolation its place.
    assert abs(row["tower_elevation"]) < 0.003 and row["apogee_fit_residual_m"] < 2.0


def test_the_fleet_s_mean_is_the_geometric_mean_and_its_sigma_the_spread_of_the_logs():
    rows = [{"flight": "a", "c_a": 0.8, "c_d": {"drogue": 2.0, "main": 0.5}, "tower_azimuth": 0.1},
            {"flight": "b", "c_a": 1.25, "c_d": {}, "tower_azimuth": -0.3}, {"flight": "c", "c_a": 1.0}]
    u = from_factors(rows)
    assert u.mean("c_a") == pytest.approx(1.0) and u.sigmas["c_a"] == pytest.approx(np.std(np.log([0.8, 1.25, 1.0]),
                                                                                            ddof=1))
    assert "c_d" not in u.means and u.sigmas["c_d"] == PAPER.sigmas["c_d"]  # one flight: no spread
    # -0.1 from 0.1 and -0.3 is half a standard error (0.28 / sqrt 2) from zero: reported, not applied.
    assert "tower_azimuth" not in u.means and u.sigmas["tower_azimuth"] == pytest.approx(0.2 * 2**0.5)
    assert "fleet mean -0.1 (within two standard errors, not applied)" in u.sources["tower_azimuth"]
    rows = [{"flight": k, "c_a": v} for k, v in zip("abcd", (0.80, 0.82, 0.85, 0.83))]
    geometric = np.exp(np.mean(np.log([0.80, 0.82, 0.85, 0.83])))
    assert from_factors(rows).biases["c_a"] == pytest.approx(geometric) and "c_a" not in from_factors(rows).means
    assert from_factors(rows, apply_bias=True).means["c_a"] == pytest.approx(geometric)
    assert u.sources["c_n"] == "the paper's Table 7"
    # With C_A and both launch angles fitted, the apogee and its place carry what C_N and X_cp did.
    for row, azimuth, elevation in zip(rows, (0.1, -0.3), (0.01, -0.02)):
        row.update(tower_azimuth=azimuth, tower_elevation=elevation)
    carried = from_factors(rows)
    assert carried.sigmas["c_n"] == carried.sigmas["x_cp"] == carried.sigmas["eta"] == 0.0
    assert "carried by the fitted c_a" in carried.sources["x_cp"]


def test_draws_are_centred_on_the_means():
    sigmas = dict.fromkeys(PAPER.sigmas, 0.0)
    values = draw_flight(3, 7, sigmas, means={"c_a": 0.9, "tower_azimuth": 0.2}).values
    assert values["c_a"] == 0.9 and values["tower_azimuth"] == 0.2 and values["c_n"] == 1.0 and values["eta"] == 0.0
    spread = [draw_flight(3, i, dict(sigmas, c_a=0.1), means={"c_a": 0.9}).values["c_a"] for i in range(4000)]
    assert np.mean(spread) == pytest.approx(0.9, abs=0.005) and np.std(spread) == pytest.approx(0.09, rel=0.05)


def test_the_uncertainty_file_round_trips_and_the_shipped_one_is_the_fleet_s(tmp_path):
    u = from_factors([{"flight": "a", "c_a": 0.8}, {"flight": "b", "c_a": 0.81}], description="two", apply_bias=True)
    loaded = load_uncertainty(save_uncertainty(u, tmp_path / "u.json"))
    assert loaded.means["c_a"] == pytest.approx(np.sqrt(0.8 * 0.81)) and loaded.biases == pytest.approx(u.biases)
    assert all(loaded.mean(k) == pytest.approx(u.mean(k)) for k in PAPER.sigmas) and loaded.sigmas == pytest.approx(u.sigmas)
    assert resolve_uncertainty("paper")[0] is PAPER
    shipped, path = resolve_uncertainty(None)
    assert path.name == "fleet.json" and 0.0 < shipped.sigmas["c_a"] < 0.2 and len(shipped.flights) >= 4


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.update(format="x"), "format: not a rocket_sim uncertainty file"),
    (lambda d: d["parameters"].update(c_q={"sigma": 1}), "parameters.c_q: unknown parameter"),
    (lambda d: d["parameters"]["c_a"].update(sigma=-1), "parameters.c_a.sigma: must be a finite number, not negative"),
    (lambda d: d["parameters"]["c_a"].update(mean=0), "parameters.c_a.mean: must be a finite number"),
])
def test_a_bad_uncertainty_file_is_named_with_its_key(tmp_path, edit, message):
    data = PAPER.to_dict()
    edit(data)
    (tmp_path / "u.json").write_text(json.dumps(data))
    with pytest.raises(InputError, match=message.replace(".", r"\.")):
        load_uncertainty(tmp_path / "u.json")
    assert math.isfinite(PAPER.sigmas["c_a"])
