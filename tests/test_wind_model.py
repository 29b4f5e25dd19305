"""The wind uncertainty model against synthetic truth, and the sounding parsers on real soundings."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from rocket_sim.analysis.fleet import default_fleet_path, load_fleet
from rocket_sim.analysis.fleet_wind import learn_wind_model
from rocket_sim.io.profile import load_profile
from rocket_sim.io.wind_pairs import load_wind_model, save_wind_model
from rocket_sim.stochastic.wind_model import WindModel, basis_matrix, fit, fit_component, log_likelihood

DATA = Path(__file__).resolve().parent.parent / "rocket_sim" / "data"
HEIGHTS = np.linspace(0.0, 5000.0, 41)
CENTRES = np.linspace(0.0, 5000.0, 8)


def truth():
    sd = np.linspace(1.0, 3.0, 8)
    sigma = np.outer(sd, sd) * np.exp(-((CENTRES[:, None] - CENTRES[None, :]) ** 2) / (2 * 1500.0**2)) + 0.05 * np.eye(8)
    return np.linspace(0.3, -0.2, 8), sigma, 1 / 0.4**2


def synthetic(n, seed):
    mu, sigma, beta = truth()
    rng = np.random.default_rng(seed)
    phi = basis_matrix(HEIGHTS, CENTRES, CENTRES[1] - CENTRES[0])
    w = rng.multivariate_normal(mu, sigma, n)
    return w @ phi.T + rng.normal(0, beta**-0.5, (n, HEIGHTS.size)), phi


def test_em_recovers_sigma_and_beta_from_2000_profiles():
    d, phi = synthetic(2000, seed=7)
    mu, sigma, beta = truth()
    result = fit_component(d, phi)
    assert np.linalg.norm(result.sigma - sigma) / np.linalg.norm(sigma) < 0.10
    assert (1 / result.beta) == pytest.approx(1 / beta, rel=0.05)
    assert np.linalg.norm(result.mu - mu) < 0.1 * np.linalg.norm(mu) + 0.1
    # EM never decreases the likelihood (to rounding).
    history = np.array(result.log_likelihood)
    assert np.all(np.diff(history) >= -1e-7 * np.abs(history[1:]))
    assert result.log_likelihood[-1] == pytest.approx(log_likelihood(d, phi, result.mu, result.sigma, result.beta))


def test_generated_profiles_have_the_model_covariance():
    mu, sigma, beta = truth()
    from rocket_sim.stochastic.wind_model import ComponentFit
    model = WindModel(HEIGHTS, CENTRES, CENTRES[1] - CENTRES[0], {"east": ComponentFit(mu, sigma, beta)})
    samples = model.sample(np.random.default_rng(3), n=20000, noise=True)["east"]
    cov = np.cov(samples, rowvar=False)
    expected = model.covariance("east", noise=True)
    assert np.linalg.norm(cov - expected) / np.linalg.norm(expected) < 0.05
    np.testing.assert_allclose(samples.mean(axis=0), model.phi @ mu, atol=0.08)
    # Seeded: the same draws again.
    again = model.sample(np.random.default_rng(3), n=20000, noise=True)["east"]
    assert np.array_equal(samples, again)


def test_fit_records_grid_basis_lead_time_and_count(tmp_path):
    d, _ = synthetic(50, seed=1)
    model = fit({"east": d, "north": -d}, HEIGHTS, n_basis=8, lead_time_h=4.0)
    data = json.loads(save_wind_model(model, tmp_path / "m.json").read_text())
    assert data["lead_time_h"] == 4.0 and data["n_profiles"] == 50
    assert data["heights_m"] == HEIGHTS.tolist() and len(data["basis"]["centres_m"]) == 8
    loaded = load_wind_model(tmp_path / "m.json")
    np.testing.assert_allclose(loaded.components["north"].sigma, model.components["north"].sigma)


def test_shipped_default_model_is_what_the_fleet_makes():
    """``rocket-sim wind learn`` on the shipped fleet remakes the shipped model, compared in what the model determines: the wind
    profiles' mean and covariance and the noise. The weight covariance Sigma itself is not: the
    overlapping basis functions leave directions along which the likelihood is flat, where another
    CPU's rounding over 1,500 EM iterations moves Sigma by 4e-4 and the profile covariance by 4e-7."""
    shipped = load_wind_model(DATA / "wind" / "default_model.json")
    remade, _ = learn_wind_model(load_fleet(default_fleet_path()))
    assert remade.lead_time_h == shipped.lead_time_h and remade.description == shipped.description
    np.testing.assert_array_equal(shipped.heights, remade.heights)
    for name in ("east", "north"):
        a, b = shipped.components[name], remade.components[name]
        assert a.converged and b.converged
        # EM stopped at a relative likelihood change of 1e-8.
        cov = shipped.covariance(name)
        np.testing.assert_allclose(remade.covariance(name), cov, atol=1e-5 * np.abs(cov).max())
        np.testing.assert_allclose(shipped.phi @ b.mu, shipped.phi @ a.mu, atol=1e-5)
        assert b.beta == pytest.approx(a.beta, rel=1e-5)


def test_real_sharppy_soundings_parse_against_their_raw_rows():
    for name in ("00021400.LZK", "00021800.JAN", "00022400.LZK"):
        path = DATA / "soundings" / name
        raw = path.read_text().split("%RAW%")[1].split("%END%")[0].strip().splitlines()
        rows = [[float(v) for v in line.split(",")] for line in raw]
        valid = [r for r in rows if r[1] > -9999 and r[4] > -9999 and r[5] > -9999]
        profile = load_profile(path)
        first = valid[0]
        speed, direction = first[5] * 0.514444, math.radians(first[4])
        assert profile.altitude[0] == first[1]
        assert profile.wind_east[0] == pytest.approx(-speed * math.sin(direction))
        assert profile.wind_north[0] == pytest.approx(-speed * math.cos(direction))
        assert profile.pressure[0] == pytest.approx(first[0] * 100)
        assert profile.altitude[-1] > 25000 and np.all(np.diff(profile.altitude) > 0)


def test_wyoming_text_list_parses(tmp_path):
    text = """<PRE>
-----------------------------------------------------------------------------
   PRES   HGHT   TEMP   DWPT   RELH   MIXR   DRCT   SKNT   THTA   THTE   THTV
    hPa     m      C      C      %    g/kg    deg   knot     K      K      K
-----------------------------------------------------------------------------
 1000.0    111
  993.0    171   14.8    8.8     67   7.22    230      8  288.5  309.2  289.8
  925.0    781   11.0    3.0     58   5.10    250     20  290.8  305.8  291.7
  850.0   1500    5.6   -2.4     56   3.78    270     30  292.5  303.9  293.2
</PRE><H3>Station information and sounding indices</H3>
"""
    path = tmp_path / "uwyo.txt"
    path.write_text(text)
    profile = load_profile(path)
    assert profile.altitude.tolist() == [171.0, 781.0, 1500.0]
    assert profile.wind_east[2] == pytest.approx(30 * 0.514444)  # from the west: blows east
    assert profile.temperature[0] == pytest.approx(14.8 + 273.15)


def write_pairs(folder, n, seed):
    """n forecast/measured profile files whose east differences are the synthetic truth; [(f, m) names]."""
    d, _ = synthetic(n, seed=seed)
    names = []
    for i, diff in enumerate(d):
        forecast = np.stack([HEIGHTS, 3 + HEIGHTS / 1000, np.full(HEIGHTS.size, 2.0)], axis=1)
        measured = forecast.copy()
        measured[:, 1] += diff
        for name, table in (("f", forecast), ("m", measured)):
            np.savetxt(folder / f"{name}{i}.csv", table, delimiter=",", header="altitude,wind_east,wind_north",
                       comments="")
        names.append((f"f{i}.csv", f"m{i}.csv"))
    return names


def test_wind_fit_command_learns_from_profile_pairs(tmp_path):
    import subprocess
    import sys
    pairs = [f"{tmp_path / f},{tmp_path / m}" for f, m in write_pairs(tmp_path, 60, seed=2)]
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "wind", "fit", *pairs, "-o", str(tmp_path / "m.json"),
                          "--grid", "0:5000:125", "--basis", "8", "--lead-time", "2"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    model = load_wind_model(tmp_path / "m.json")
    assert model.lead_time_h == 2.0 and model.n_profiles == 60
    # The east differences are the synthetic truth; north has none beyond interpolation.
    _, sigma, beta = truth()
    east = model.covariance("east")
    expected = model.phi @ sigma @ model.phi.T
    assert np.linalg.norm(east - expected) / np.linalg.norm(expected) < 0.5  # 60 profiles: a rough estimate
    assert np.trace(model.covariance("north")) < 1e-3 * np.trace(east)
    bad = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "wind", "fit", pairs[0], "-o", str(tmp_path / "x.json")],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "at least two forecast/measured pairs" in bad.stderr
    for option, value, message in (("--grid", "0:5000", "expected START:STOP:STEP in metres, got '0:5000'"),
                                   ("--grid", "0:5000:-1", "expected STEP > 0 and STOP > START"),
                                   ("--basis", "1", "at least 2 basis functions, got 1")):
        bad = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "wind", "fit", *pairs[:2], "-o",
                              str(tmp_path / "x.json"), option, value], capture_output=True, text=True)
        assert bad.returncode == 2 and f"{option}: {message}" in bad.stderr and "Traceback" not in bad.stderr
        assert not (tmp_path / "x.json").exists()


def test_wind_fit_refuses_mixed_lead_times_unless_one_is_chosen(tmp_path):
    import subprocess
    import sys
    rows = ["forecast,measured,lead_time_h"] + [f"{f},{m},{1 if i < 5 else 4}"
                                                 for i, (f, m) in enumerate(write_pairs(tmp_path, 8, seed=3))]
    (tmp_path / "pairs.csv").write_text("\n".join(rows) + "\n")
    base = [sys.executable, "-m", "rocket_sim.cli", "wind", "fit", "--pair-list", str(tmp_path / "pairs.csv"),
            "--grid", "0:5000:250", "--basis", "4", "-o"]
    mixed = subprocess.run([*base, str(tmp_path / "a.json")], capture_output=True, text=True)
    assert mixed.returncode == 2 and "2 lead times (1, 4 h): choose one with --lead-time" in mixed.stderr
    assert not (tmp_path / "a.json").exists()
    one = subprocess.run([*base, str(tmp_path / "b.json"), "--lead-time", "1"], capture_output=True, text=True)
    assert one.returncode == 0, one.stderr
    assert "5 of 8 pairs used (lead time 1 h)" in one.stdout
    model = load_wind_model(tmp_path / "b.json")
    assert model.lead_time_h == 1.0 and model.n_profiles == 5


@pytest.mark.parametrize("n_profiles", [5, 200])
def test_em_is_called_converged_only_on_a_likelihood_that_never_fell(n_profiles):
    d, _ = synthetic(n_profiles, seed=11)
    centres = np.linspace(0.0, 5000.0, 12)
    fitted = fit_component(d, basis_matrix(HEIGHTS, centres, centres[1] - centres[0]))
    steps = np.diff(fitted.log_likelihood)
    if fitted.converged:
        assert np.all(steps >= -1e-12 * np.abs(fitted.log_likelihood[:-1]))
    else:  # not converged: the likelihood fell at the last step, or EM ran out of iterations
        assert steps[-1] < -1e-12 * abs(fitted.log_likelihood[-2]) or fitted.iterations == 2000
    if n_profiles == 200:
        assert fitted.converged  # plenty of profiles: EM climbs to its maximum


def test_shipped_no_forecast_model_is_the_fleets_wind_in_no_direction():
    """The model of a flight without a forecast: remade from the shipped fleet, it is the shipped file;
    its profiles have no mean (every hour turned four ways) and east and north are the same model; its
    spread is the hourly profiles' own: the per-height standard deviation of the turned profiles."""
    from rocket_sim.analysis.fleet_wind import HEIGHTS as GRID
    from rocket_sim.analysis.fleet_wind import hourly_profiles, learn_no_forecast_model, still_air_differences
    fleet = load_fleet(default_fleet_path())
    shipped = load_wind_model(DATA / "wind" / "no_forecast.json")
    remade, row = learn_no_forecast_model(fleet)
    assert not shipped.against_forecast and remade.description == shipped.description
    assert row["tracks"] == ["juno3", "halcyon", "hedy_2025"] and row["profiles"] >= 90
    data = still_air_differences(hourly_profiles(fleet))["east"]
    for name in ("east", "north"):
        np.testing.assert_allclose(remade.covariance(name), shipped.covariance(name),
                                   atol=1e-5 * np.abs(shipped.covariance(name)).max())
        np.testing.assert_allclose(remade.phi @ remade.components[name].mu, 0.0, atol=1e-9)
        spread = np.sqrt(np.diag(remade.covariance(name, noise=True)))
        np.testing.assert_allclose(spread, data.std(axis=0), rtol=0.1)
    np.testing.assert_allclose(remade.covariance("east"), remade.covariance("north"), rtol=1e-9, atol=1e-9)
    assert np.array_equal(shipped.heights, GRID)


def test_a_wind_model_says_what_it_is_against(tmp_path):
    model = load_wind_model(DATA / "wind" / "no_forecast.json")
    again = load_wind_model(save_wind_model(model, tmp_path / "m.json"))
    assert again.against_forecast is False and load_wind_model(DATA / "wind" / "default_model.json").against_forecast
    data = json.loads((tmp_path / "m.json").read_text())
    data["against"] = "climatology"
    (tmp_path / "bad.json").write_text(json.dumps(data))
    from rocket_sim.io.errors import InputError
    with pytest.raises(InputError, match="against.*'forecast' or 'still air'"):
        load_wind_model(tmp_path / "bad.json")


def test_wind_learn_no_forecast_writes_the_model_and_its_score(tmp_path):
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "wind", "learn", "--no-forecast", "-o",
                          str(tmp_path / "nf.json"), "--json"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["profiles"] >= 90 and report["track_components"] == 6 and report["chi2_per_dof"] > 0
    assert load_wind_model(tmp_path / "nf.json").against_forecast is False


def test_conditioning_is_the_gaussian_posterior_of_the_weights():
    """Against the information form computed independently, Sigma'^-1 = Sigma^-1 + Phi_o^T R^-1 Phi_o and
    mu' = Sigma' (Sigma^-1 mu + Phi_o^T R^-1 d); a profile measured finely and exactly is recovered;
    nothing measured leaves the model as it was."""
    from rocket_sim.stochastic.wind_model import ComponentFit
    mu, sigma, beta = truth()
    model = WindModel(HEIGHTS, CENTRES, CENTRES[1] - CENTRES[0], {"east": ComponentFit(mu, sigma, beta)})
    z = np.array([300.0, 900.0, 1500.0])
    d = np.array([2.0, -1.0, 0.5])
    var = np.array([0.3, 0.2, 0.5])
    post = model.conditioned(z, {"east": d}, var).components["east"]
    phi_o = basis_matrix(z, CENTRES, CENTRES[1] - CENTRES[0])
    r_inv = np.diag(1.0 / (var + 1.0 / beta))
    info = np.linalg.inv(sigma) + phi_o.T @ r_inv @ phi_o
    np.testing.assert_allclose(post.sigma, np.linalg.inv(info), rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(post.mu, np.linalg.solve(info, np.linalg.solve(sigma, mu) + phi_o.T @ r_inv @ d),
                               rtol=1e-8, atol=1e-10)
    # A whole profile drawn from the model, measured on every grid height with little noise, comes back.
    profile = model.sample(np.random.default_rng(5))["east"]
    fine = WindModel(HEIGHTS, CENTRES, CENTRES[1] - CENTRES[0], {"east": ComponentFit(mu, sigma, 1e6)})
    recovered = fine.conditioned(HEIGHTS, {"east": profile}, np.full(HEIGHTS.size, 1e-6))
    np.testing.assert_allclose(recovered.phi @ recovered.components["east"].mu, profile, atol=1e-2)
    same = model.conditioned(np.zeros(0), {"east": np.zeros(0)}, np.zeros(0)).components["east"]
    np.testing.assert_allclose(same.mu, mu)
    np.testing.assert_allclose(same.sigma, sigma)
