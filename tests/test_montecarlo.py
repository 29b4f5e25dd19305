"""The Monte Carlo runner: reproducibility, a run against its flights alone, statistics, outputs."""
import json
import math
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pymap3d
import pytest

from rocket_sim.flight.program import STATUS_NAMES
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.io.flights import CsvSink
from rocket_sim.io.wind_pairs import default_wind_model_path, load_wind_model
from rocket_sim.stochastic import montecarlo as mc
from rocket_sim.stochastic.sampling import DEFAULT_SIGMAS, SigmaError, draw_flight, parse_sigmas
from rocket_sim.stochastic.statistics import ellipse, ellipse_content, wilson_interval

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def spec():
    config = mc.with_tolerance(load_rocket(default_rocket_path()), 1e-4)
    return mc.MonteCarloSpec(config, 24, 11, parse_sigmas([]), None, load_wind_model(default_wind_model_path()))


def read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def test_sigmas_default_to_table_7_and_bad_ones_are_refused():
    assert (DEFAULT_SIGMAS["c_a"], DEFAULT_SIGMAS["c_n"], DEFAULT_SIGMAS["x_cp"], DEFAULT_SIGMAS["c_d"],
            DEFAULT_SIGMAS["eta"]) == (0.2, 0.1, 0.05, 0.1, 0.0087)
    assert parse_sigmas(["c_a=0.4"])["c_a"] == 0.4
    for bad, message in (("c_q=1", "unknown stochastic parameter 'c_q'"), ("c_a=-1", "must be finite and not negative"),
                         ("c_a=nan", "must be finite"), ("c_a", "expected name=value")):
        with pytest.raises(SigmaError, match=message):
            parse_sigmas([bad])


def test_noise_coefficients_have_the_stated_distribution():
    sigmas = parse_sigmas([])
    draws = [draw_flight(5, i, sigmas) for i in range(4000)]
    c_a = np.array([d.values["c_a"] for d in draws])
    eta = np.array([d.values["eta"] for d in draws])
    assert c_a.mean() == pytest.approx(1.0, abs=0.02) and c_a.std() == pytest.approx(0.2, rel=0.05)
    assert eta.mean() == pytest.approx(0.0, abs=0.001) and eta.std() == pytest.approx(0.0087, rel=0.05)
    assert draw_flight(5, 17, sigmas).values == draws[17].values  # a flight's inputs depend on (seed, index) only


@pytest.mark.parametrize("rocket, indices", [
    (None, (0, 5, 11)),
    # Built from components: X_cp(alpha, Mach) iterated, C_A without alpha scaled by cos(alpha).
    ("ndrt_2020.yaml", (0, 3)),
])
def test_a_run_and_its_flights_flown_alone_give_the_same_numbers(spec, tmp_path, rocket, indices):
    # One kernel flies a Monte Carlo chunk (threads, no record) and a flight alone (with its history):
    # the same inputs must give the same numbers, to the last bit.
    config = load_rocket(ROOT / "launch_configs" / "rockets" / rocket) if rocket else spec.config
    tight = replace(spec, n=max(indices) + 1, config=mc.with_tolerance(config, 1e-6))
    rows = read(mc.run(tight, CsvSink(tmp_path), workers=2).sink.path)
    for index in indices:
        alone = mc.rerun(tight, index).summary()
        row = rows[rows["index"] == index][0]
        for name in ("landing_east_m", "landing_north_m", "apogee_m", "flight_time_s", "tower_clear_speed_mps"):
            assert row[name] == pytest.approx(alone[name], rel=1e-9, abs=1e-9), name


def test_a_rerun_keeps_the_deployment_decision_of_its_run(spec):
    # With a failure probability strictly between 0 and 1 the decision is one of the flight's drawn
    # inputs: flying the flight alone must not draw it again.
    recovery = replace(spec.config.rocket.recovery, failure_probability=0.5)
    half = replace(spec, n=12, config=replace(spec.config, rocket=replace(spec.config.rocket, recovery=recovery)))
    out = mc.run_chunk(half, range(12))
    assert 0 < out["failed"].sum() < 12
    for index in range(12):
        alone = mc.rerun(half, index).summary()
        assert alone["parachute_failed"] == bool(out["failed"][index])
        assert [alone["landing_east_m"], alone["landing_north_m"]] == pytest.approx(
            [out["landing_east_m"][index], out["landing_north_m"][index]], abs=1e-9)  # the same kernel


def test_same_seed_same_results_whatever_the_split(spec, tmp_path):
    a = read(mc.run(spec, CsvSink(tmp_path / "a"), chunk_size=24, workers=1).sink.path)
    b = read(mc.run(spec, CsvSink(tmp_path / "b"), chunk_size=5, workers=2).sink.path)
    np.testing.assert_array_equal(a["xi_c_a"], b["xi_c_a"])
    np.testing.assert_array_equal(a["xi_eta"], b["xi_eta"])
    # Each flight is its own integration: the same numbers in a chunk of any length, on any thread.
    for name in ("landing_east_m", "landing_north_m", "apogee_m", "flight_time_s"):
        np.testing.assert_array_equal(a[name], b[name])
    other = read(mc.run(replace(spec, seed=12), CsvSink(tmp_path / "c"), chunk_size=24, workers=1).sink.path)
    assert not np.allclose(a["landing_east_m"], other["landing_east_m"])


def test_chunks_cover_every_flight_once():
    for n, size in ((1000, 4000), (10001, 4000), (7, 3), (1, 4000), (24, 5)):
        chunks = mc._chunks(n, size)
        assert [i for c in chunks for i in c] == list(range(n))
        assert max(len(c) for c in chunks) <= size


def test_dask_local_cluster_gives_the_same_results(spec, tmp_path):
    distributed = pytest.importorskip("distributed")
    small = replace(spec, n=8)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        on_dask = read(mc.run(small, CsvSink(tmp_path / "d"), chunk_size=4, scheduler=cluster.scheduler_address).sink.path)
    local = read(mc.run(small, CsvSink(tmp_path / "l"), chunk_size=8, workers=1).sink.path)
    # The same kernel on the same inputs, in another process: the same bits.
    for column in ("landing_east_m", "landing_north_m", "apogee_m"):
        np.testing.assert_array_equal(on_dask[column], local[column])


def test_two_stage_runs_give_both_bodies_their_landings(tmp_path):
    # Every body that lands has its statistics; each flight's two bodies are the ones it flies alone.
    config = mc.with_tolerance(load_rocket(ROOT / "launch_configs" / "rockets" / "two_stage_example.yaml"), 1e-5)
    spec = mc.MonteCarloSpec(config, 6, 2, parse_sigmas([]), None, None)
    result = mc.run(spec, CsvSink(tmp_path), workers=2)
    summary, rows = result.summary, read(result.sink.path)
    assert summary["n"] == 6 and summary["n_failed"] == 0 and summary["scenario"] == "two_stage"
    assert summary["booster"]["n_landed"] == 6
    assert summary["booster"]["apogee_mean_m"] < summary["apogee_mean_m"]  # the upper stage climbs on
    for index in (0, 5):
        alone = mc.rerun(spec, index)
        row = rows[rows["index"] == index][0]
        for body, prefix in (("upper", ""), ("booster", "booster_")):
            s = alone.summary(body)
            assert row[prefix + "landing_east_m"] == pytest.approx(s["landing_east_m"], abs=1e-6)
            assert row[prefix + "landing_north_m"] == pytest.approx(s["landing_north_m"], abs=1e-6)
    from rocket_sim.cli.montecarlo import landing_layers
    layers = landing_layers(summary, result.sink)
    assert [layer["name"] for layer in layers] == ["upper stage", "booster"]
    assert all(len(layer["points"]) == 6 and layer["cov"] is not None for layer in layers)


def test_every_failed_flight_is_counted_with_its_reason(spec, tmp_path):
    # A step budget no flight can keep: each is stopped, counted, and said why.
    budget = replace(spec.config, integration=replace(spec.config.integration, max_steps=100))
    result = mc.run(replace(spec, config=budget, n=5), CsvSink(tmp_path), workers=2)
    assert result.summary["n_failed"] == 5 and result.summary["failure_reasons"] == {"step_budget": 5}
    assert np.all(read(result.sink.path)["steps"] == 100)


def test_an_unstable_rocket_fails_with_a_reason_instead_of_running_on():
    # C_N of the wrong sign is a source of energy, not a rocket: in a crosswind it tumbles and spins
    # up without bound, or (with pitch damping holding it at an angle of attack) the normal force
    # pushes it ever faster. Either way the flight must stop with its reason.
    from rocket_sim.core.atmosphere import Atmosphere
    from rocket_sim.flight.blocks import FlightError
    from rocket_sim.flight.scenarios import fly
    from rocket_sim.io.profile import default_forecast_path, load_forecast
    config = load_rocket(default_rocket_path())
    aero = config.rocket.aero
    unstable = replace(config, rocket=replace(config.rocket, aero=replace(aero, c_n=aero.c_n.scaled(-1.0))))
    with pytest.raises(FlightError, match="underflow|max_steps|climbed past max_altitude"):
        fly(unstable, Atmosphere(config.site.altitude, load_forecast(default_forecast_path(), config.site)))


def test_failed_flights_are_counted_not_dropped(spec, tmp_path):
    short = replace(spec.config, integration=replace(spec.config.integration, max_time=5.0))
    result = mc.run(replace(spec, config=short, n=6), CsvSink(tmp_path), workers=1)
    assert result.summary["n"] == 6 and result.summary["n_failed"] == 6
    assert result.summary["failure_reasons"] == {"time_limit": 6}
    assert np.all(read(result.sink.path)["status"] == STATUS_NAMES.index("time_limit"))


def test_ellipses_and_probabilities_against_gaussian_truth():
    cov = np.array([[900.0, 300.0], [300.0, 400.0]])
    major, minor, azimuth = ellipse(cov, 1.0)
    values = np.linalg.eigvalsh(cov)
    assert (major, minor) == pytest.approx((math.sqrt(values[1]), math.sqrt(values[0])))
    assert ellipse(np.diag([1.0, 4.0]), 2.0) == pytest.approx((4.0, 2.0, 0.0))  # major axis north
    assert (ellipse_content(1), ellipse_content(2)) == pytest.approx((0.3935, 0.8647), abs=1e-4)
    p, lo, hi = wilson_interval(50, 100)
    assert (p, lo, hi) == pytest.approx((0.5, 0.4038, 0.5962), abs=1e-4)


def test_statistics_of_a_run_hold_their_gaussian_content(spec, tmp_path):
    from rocket_sim.stochastic.statistics import LandingAccumulator, mahalanobis_squared
    rng = np.random.default_rng(0)
    cov = np.array([[900.0, 300.0], [300.0, 400.0]])
    pts = rng.multivariate_normal([50.0, -20.0], cov, 20000)
    acc = LandingAccumulator(polygon=[(0, -100), (200, -100), (200, 100), (0, 100)], keep_out=(50.0, -20.0, 30.0))
    for chunk in np.array_split(pts, 7):
        acc.add({"status": np.zeros(len(chunk)), "failed": np.zeros(len(chunk)), "landing_east_m": chunk[:, 0],
                 "landing_north_m": chunk[:, 1], "apogee_m": np.ones(len(chunk))})
    mean, est = acc.mean_cov()
    np.testing.assert_allclose(mean, [50, -20], atol=0.5)
    np.testing.assert_allclose(est, cov, rtol=0.03)
    d2 = mahalanobis_squared(pts, mean, est)
    assert np.mean(d2 <= 1) == pytest.approx(0.3935, abs=0.01) and np.mean(d2 <= 4) == pytest.approx(0.8647, abs=0.01)
    s = acc.summary()
    inside = np.mean((pts[:, 0] > 0) & (pts[:, 0] < 200) & (np.abs(pts[:, 1]) < 100))
    assert s["p_inside_polygon"]["p"] == pytest.approx(inside)
    assert s["p_inside_polygon"]["ci95"][0] < inside < s["p_inside_polygon"]["ci95"][1]
    assert s["p_outside_keep_out"]["p"] == pytest.approx(np.mean(np.hypot(pts[:, 0] - 50, pts[:, 1] + 20) > 30))


def test_failed_flights_bound_area_probabilities_instead_of_vanishing():
    from rocket_sim.stochastic.statistics import LandingAccumulator
    # 60 landed inside a keep-out circle, 20 outside, 20 failed (no landing).
    east = np.r_[np.zeros(60), np.full(20, 100.0), np.full(20, np.nan)]
    acc = LandingAccumulator(keep_out=(0.0, 0.0, 50.0))
    acc.add({"status": np.r_[np.zeros(80), np.ones(20)], "failed": np.zeros(100), "landing_east_m": east,
             "landing_north_m": np.zeros(100), "apogee_m": np.ones(100)})
    p = acc.summary()["p_outside_keep_out"]
    assert p["p"] == pytest.approx(20 / 80)  # over the landed flights
    over = p["over_all_flights"]
    # Over all flights the share outside lies between none and all of the failed ones outside.
    assert (over["lower"], over["upper"], over["n"], over["outcome_unknown"]) == pytest.approx((0.2, 0.4, 100, 20))
    assert over["ci95"][0] < 0.2 and over["ci95"][1] > 0.4


@pytest.mark.parametrize("points, note, axes", [
    ([[5.0, 7.0]] * 10, "at one point", (0.0, 0.0)),
    ([[k, 2.0 * k] for k in range(10)], "on one line", (None, 0.0)),
    ([[5.0, 7.0]], "one landing", (0.0, 0.0)),
])
def test_degenerate_landings_give_statistics_and_a_note(points, note, axes):
    from rocket_sim.stochastic.statistics import LandingAccumulator, mahalanobis_squared
    pts = np.array(points, dtype=float)
    acc = LandingAccumulator()
    acc.add({"status": np.zeros(len(pts)), "failed": np.zeros(len(pts)), "landing_east_m": pts[:, 0],
             "landing_north_m": pts[:, 1], "apogee_m": np.full(len(pts), 1000.0)})
    s = acc.summary()
    assert any(note in n for n in s["notes"])
    assert [s["landing_mean_east_m"], s["landing_mean_north_m"]] == pytest.approx(pts.mean(axis=0))
    assert s["apogee_mean_m"] == 1000.0 and s["apogee_std_m"] == 0.0
    major, minor, _ = s["ellipse_1sigma"]
    assert minor == pytest.approx(axes[1], abs=1e-9) and (axes[0] is None or major == pytest.approx(0.0, abs=1e-9))
    # Points on the degenerate set are inside every ellipse, points off it outside all of them.
    d2 = mahalanobis_squared(np.vstack([pts, pts[-1] + [3.0, -1.0]]), [s["landing_mean_east_m"],
                                                                      s["landing_mean_north_m"]], s["landing_cov"])
    assert np.all(np.isfinite(d2[:-1])) and d2[-1] == np.inf


def test_rerun_refuses_other_inputs_than_the_run_recorded(tmp_path):
    out = run_cli("montecarlo", "-n", "4", "--seed", "9", "--out", str(tmp_path / "o"), "--json", cwd=ROOT)
    assert out.returncode == 0, out.stderr
    recorded = json.loads((tmp_path / "o" / "summary.json").read_text())["inputs"]
    assert recorded["seed"] == 9 and recorded["n"] == 4 and len(recorded["config_sha256"]) == 64
    assert recorded["wind_model"] and recorded["rtol"] == mc.MC_TOLERANCE and recorded["rocket_sim"]
    # The demonstration rocket has no forecast: the wind is the fleet's wind itself, said on stderr (stdout stays JSON).
    assert recorded["forecast"] is None and recorded["wind_model"].endswith("no_forecast.json")
    assert "no forecast" in out.stderr and "no particular direction" in out.stderr
    assert recorded["uncertainty"].endswith("fleet.json") and recorded["means"] == {}  # the bias is not applied
    again = run_cli("montecarlo", "-n", "4", "--seed", "9", "--out", str(tmp_path / "o"), "--rerun", "2", cwd=ROOT)
    assert again.returncode == 0, again.stderr
    other = run_cli("montecarlo", "-n", "4", "--seed", "9", "--out", str(tmp_path / "o"), "--rerun", "2",
                    "--no-wind-model", cwd=ROOT)
    assert other.returncode == 2 and "other inputs than the run's" in other.stderr and "wind_model" in other.stderr
    paper = run_cli("montecarlo", "-n", "4", "--seed", "9", "--out", str(tmp_path / "o"), "--rerun", "2",
                    "--uncertainty", "paper", cwd=ROOT)
    assert paper.returncode == 2 and "sigmas" in paper.stderr


def test_a_wind_model_for_the_other_case_is_warned_of(tmp_path):
    """A forecast's error model where there is no forecast draws the wind too narrowly; the wind itself
    added to a forecast draws it twice over: each said in a warning, and the run still made."""
    data = ROOT / "rocket_sim" / "data"
    narrow = run_cli("montecarlo", "-n", "2", "--out", str(tmp_path / "a"), "--wind-model",
                     str(data / "wind" / "default_model.json"), cwd=ROOT)
    assert narrow.returncode == 0 and "there is no forecast: the wind is drawn too narrowly" in narrow.stderr
    twice = run_cli("montecarlo", "-n", "2", "--out", str(tmp_path / "b"), "--forecast",
                    str(data / "weather" / "default_forecast.csv"), "--wind-model",
                    str(data / "wind" / "no_forecast.json"), cwd=ROOT)
    assert twice.returncode == 0 and "drawn twice over" in twice.stderr
    shipped = run_cli("montecarlo", "-n", "2", "--out", str(tmp_path / "c"), "--forecast",
                      str(data / "weather" / "default_forecast.csv"), cwd=ROOT)
    assert shipped.returncode == 0 and "shipped wind uncertainty model" in shipped.stderr


def run_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "rocket_sim.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=600)


def test_montecarlo_command_outputs_and_rerun(tmp_path):
    out = run_cli("montecarlo", "-n", "16", "--seed", "4", "--out", str(tmp_path / "o"), "--json",
                  "--polygon=-500,-500;500,-500;500,500;-500,500", "--keep-out", "0,0,50", cwd=ROOT)
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    for key in ("n", "n_failed", "landing_mean_east_m", "landing_mean_north_m", "landing_cov", "ellipse_1sigma",
                "ellipse_2sigma", "apogee_mean_m", "apogee_std_m", "p_inside_polygon", "p_outside_keep_out"):
        assert key in s, key
    assert s["n"] == 16 and len(s["landing_cov"]) == 2 and len(s["ellipse_2sigma"]) == 3
    o = tmp_path / "o"
    for name in ("landing.png", "apogee.png", "mean_path.png", "summary.json"):
        assert (o / name).exists(), name
    # GeoJSON read back with json, its 2-sigma ellipse turned back into ENU with pymap3d.
    geo = json.loads((o / "landing.geojson").read_text())
    ring = np.array(geo["features"][1]["geometry"]["coordinates"][0])
    config = load_rocket(default_rocket_path())
    e, n, _ = pymap3d.geodetic2enu(ring[:, 1], ring[:, 0], 0.0, config.site.latitude, config.site.longitude,
                                   config.site.altitude)
    radii = np.hypot(e - s["landing_mean_east_m"], n - s["landing_mean_north_m"])
    assert radii.max() == pytest.approx(s["ellipse_2sigma"][0], rel=0.01)
    assert radii.min() == pytest.approx(s["ellipse_2sigma"][1], rel=0.01)
    kml = ET.parse(o / "landing.kml").getroot()
    assert len(kml.findall(".//{http://www.opengis.net/kml/2.2}Placemark")) == 4
    rows = read(o / "flights.csv")
    again = run_cli("montecarlo", "-n", "16", "--seed", "4", "--out", str(o), "--rerun", "9", cwd=ROOT)
    assert again.returncode == 0, again.stderr
    row = rows[rows["index"] == 9][0]
    alone = [float(v) for v in again.stdout.split("landing [")[1].split("]")[0].split(",")]
    assert alone == pytest.approx([row["landing_east_m"], row["landing_north_m"]], abs=6e-4)  # printed to the millimetre


def test_sweep_gives_one_run_per_value(tmp_path):
    out = run_cli("montecarlo", "-n", "8", "--sweep", "c_a=0.2,0.8", "--out", str(tmp_path), "--json", cwd=ROOT)
    assert out.returncode == 0, out.stderr
    runs = json.loads(out.stdout)["sweep"]["runs"]
    assert [r["value"] for r in runs] == [0.2, 0.8]
    assert runs[1]["apogee_std_m"] > runs[0]["apogee_std_m"]  # same normals, scaled: more spread
    assert (tmp_path / "sweep_c_a.png").exists()


def test_montecarlo_bad_sigma_is_a_one_line_error(tmp_path):
    out = run_cli("montecarlo", "-n", "4", "--sigma", "c_x=0.1", "--out", str(tmp_path), cwd=ROOT)
    assert out.returncode == 2 and "unknown stochastic parameter 'c_x'" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_montecarlo_forecast_above_the_site_is_held_to_the_ground_with_one_warning(tmp_path):
    # The first real sounding starts at 165 m MSL; the demo rocket's pad is at sea level.
    sounding = ROOT / "rocket_sim" / "data" / "soundings" / "00021400.LZK"
    out = run_cli("montecarlo", "-n", "4", "--forecast", str(sounding), "--out", str(tmp_path / "o"), cwd=ROOT)
    assert out.returncode == 0, out.stderr
    warnings = [line for line in out.stderr.splitlines() if "rocket-sim: warning:" in line]
    assert len(warnings) == 1 and "00021400.LZK: altitude: the profile starts at 165.0 m MSL" in warnings[0]
    assert len(read(tmp_path / "o" / "flights.csv")["index"]) == 4


def test_a_flight_past_the_altitude_limit_fails_in_both_engines(spec, tmp_path):
    from rocket_sim.flight.blocks import FlightError
    low = replace(spec.config, integration=replace(spec.config.integration, max_altitude=1000.0))
    with pytest.raises(FlightError, match="climbed past max_altitude = 1000 m"):
        mc.rerun(replace(spec, config=low), 0)
    summary = mc.run(replace(spec, config=low, n=5), CsvSink(tmp_path), workers=1).summary
    assert summary["n"] == 5 and summary["n_failed"] == 5


def test_scale_coefficients_stay_positive_with_the_truncated_normal_of_closed_form():
    from scipy.stats import truncnorm
    sigmas = parse_sigmas(["c_n=0.4", "c_a=0.2"])
    truncated = np.array([draw_flight(7, i, sigmas).values["c_n"] for i in range(20000)])
    gaussian = np.array([draw_flight(7, i, sigmas, draws="gaussian").values["c_n"] for i in range(20000)])
    assert truncated.min() > 0 and (gaussian <= 0).mean() == pytest.approx(0.0062, abs=0.002)  # Phi(-2.5)
    law = truncnorm(-1 / 0.4, np.inf, loc=1.0, scale=0.4)
    assert truncated.mean() == pytest.approx(law.mean(), abs=0.01) and truncated.std() == pytest.approx(law.std(), rel=0.02)
    assert np.quantile(truncated, 0.01) == pytest.approx(law.ppf(0.01), abs=0.02)
    # The same uniforms: above xi = 0.5 (z > -1.25) the quantile map moves a draw by at most
    # sigma Phi(-1/sigma) (1 - Phi(-1.25)) / phi(-1.25) = 0.0121.
    both = gaussian > 0.5
    assert np.max(np.abs(truncated[both] - gaussian[both])) < 0.0122
    c_a = [(draw_flight(7, i, sigmas).values["c_a"], draw_flight(7, i, sigmas, draws="gaussian").values["c_a"])
           for i in range(200)]
    # sigma 0.2: Phi(-5) = 2.9e-7 of probability moved; a draw moves by 1e-5 at most in these 200.
    assert max(abs(a - b) for a, b in c_a) < 1e-4


def test_a_mixture_of_outcomes_gets_statistics_per_outcome(tmp_path):
    from rocket_sim.stochastic.statistics import LandingAccumulator
    rng = np.random.default_rng(3)
    nominal = rng.normal([500.0, 300.0], 30.0, (300, 2))
    ballistic = rng.normal([60.0, 40.0], 10.0, (100, 2))
    points = np.vstack([nominal, ballistic])
    acc = LandingAccumulator()
    acc.add({"status": np.zeros(400), "failed": np.r_[np.zeros(300), np.ones(100)], "landing_east_m": points[:, 0],
             "landing_north_m": points[:, 1], "apogee_m": np.full(400, 3000.0)})
    s = acc.summary()
    by = s["by_outcome"]
    assert by["nominal"]["n"] == 300 and by["parachute_failed"]["n"] == 100
    assert [by["nominal"]["landing_mean_east_m"], by["nominal"]["landing_mean_north_m"]] == pytest.approx(
        nominal.mean(axis=0))
    assert by["parachute_failed"]["ellipse_1sigma"][0] == pytest.approx(10.0, rel=0.2)
    # The pooled ellipse is stretched between the clusters; each outcome's is its own cluster's.
    assert s["ellipse_1sigma"][0] > 5 * by["nominal"]["ellipse_1sigma"][0]
    # Maps and plots get a layer per outcome, with that outcome's ellipses.
    from rocket_sim.cli.montecarlo import landing_layers
    from rocket_sim.core.rocket import LaunchSite
    from rocket_sim.io.geo import write_geojson
    from rocket_sim.stochastic.sinks import MemorySink
    flights = MemorySink()
    flights.begin(("status", "failed", "landing_east_m", "landing_north_m"))
    flights.write({"status": np.zeros(400), "failed": np.r_[np.zeros(300), np.ones(100)],
                   "landing_east_m": points[:, 0], "landing_north_m": points[:, 1]})
    layers = landing_layers(s, flights)
    assert [(layer["name"], len(layer["points"])) for layer in layers] == [("nominal", 300), ("parachute failed", 100)]
    geo = json.loads(write_geojson(tmp_path / "l.geojson", layers, LaunchSite(45.0, 7.0, 300.0)).read_text())
    names = [f["properties"]["name"] for f in geo["features"]]
    assert "parachute failed: 2 sigma landing ellipse" in names and "nominal: 1 sigma landing ellipse" in names


@pytest.mark.parametrize("weather", ["still air", "embedded forecast"])
def test_the_nominal_flight_at_the_monte_carlo_tolerance_is_the_converged_one(weather):
    from rocket_sim.core.atmosphere import Atmosphere
    from rocket_sim.flight.scenarios import fly
    from rocket_sim.io.profile import default_forecast_path, load_forecast
    config = load_rocket(default_rocket_path())
    forecast = load_forecast(default_forecast_path(), config.site) if weather != "still air" else None
    atmosphere = Atmosphere(config.site.altitude, forecast)
    converged = fly(mc.with_tolerance(config, 1e-10), atmosphere).summary()
    at_mc = fly(mc.with_tolerance(config, mc.MC_TOLERANCE), atmosphere).summary()
    assert at_mc["apogee_m"] == pytest.approx(converged["apogee_m"], abs=1.0)
    assert math.dist((at_mc["landing_east_m"], at_mc["landing_north_m"]),
                     (converged["landing_east_m"], converged["landing_north_m"])) < 0.5


def test_a_run_directory_in_use_is_refused_and_left_as_it_was(tmp_path):
    from rocket_sim.io.files import run_directory
    out = tmp_path / "o"
    with run_directory(out):
        (out / "summary.json").write_text("{}")
        refused = run_cli("montecarlo", "-n", "4", "--out", str(out), cwd=ROOT)
    assert refused.returncode == 2 and f"{out}: in use by another run" in refused.stderr
    assert [p.name for p in out.iterdir()] == ["summary.json"] and (out / "summary.json").read_text() == "{}"


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_run_keeps_its_completed_flights(tmp_path, signum):
    """The README's promise: Ctrl-C (or a SIGTERM) finishes the flights under way and keeps the
    completed ones as a cancelled run; no traceback, no partial file left."""
    out = tmp_path / "o"
    proc = subprocess.Popen([sys.executable, "-m", "rocket_sim.cli", "montecarlo", "-n", "200000", "--out", str(out)],
                            stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=ROOT)
    # The progress bar's first update with a rate says flights are being flown.
    for line in proc.stderr:
        if "flight/s" in line:
            break
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 128 + signum, err
    assert "Traceback" not in err and "interrupted: the" in err
    summary = json.loads((out / "summary.json").read_text())
    rows = (out / "flights.csv").read_text().splitlines()
    assert summary["cancelled"] and 0 < summary["n"] < 200000 and len(rows) == summary["n"] + 1
    assert not list(out.glob("*.part")) and not list(out.glob(".*.part"))


def test_rerun_refuses_a_run_whose_records_were_changed_or_lost(tmp_path):
    out = tmp_path / "o"
    assert run_cli("montecarlo", "-n", "4", "--seed", "9", "--out", str(out), "--json", cwd=ROOT).returncode == 0
    flights = out / "flights.csv"
    rows = flights.read_text().splitlines()
    flights.write_text("\n".join(rows[:-1]) + "\n")  # a row removed by hand
    edited = run_cli("montecarlo", "-n", "4", "--seed", "9", "--out", str(out), "--rerun", "1", cwd=ROOT)
    assert edited.returncode == 2 and "flights.csv: was changed after the run" in edited.stderr
    (out / "summary.json").unlink()
    lost = run_cli("montecarlo", "-n", "4", "--seed", "9", "--out", str(out), "--rerun", "1", cwd=ROOT)
    assert lost.returncode == 2 and "flights.csv: has no summary.json beside it" in lost.stderr


def test_inside_polygon_agrees_with_an_independent_test_and_the_area():
    """A concave polygon (a square with a notch, area 10000 - 3500 m²): the even-odd test gives
    matplotlib's answer point for point, and the fraction of uniform points inside is its area's."""
    from matplotlib.path import Path as Reference

    from rocket_sim.stochastic.statistics import inside_polygon
    polygon = np.array([[0, 0], [100, 0], [100, 100], [50, 30], [0, 100]], float)
    points = np.random.default_rng(2).uniform(-20.0, 120.0, (40000, 2))
    inside = inside_polygon(points, polygon)
    np.testing.assert_array_equal(inside, Reference(polygon).contains_points(points))
    assert inside.mean() == pytest.approx(6500.0 / 140.0**2, abs=0.01)
