"""Leave-one-out: each fleet flight predicted from what the others taught, against what it did.

For flight F: the parameter uncertainty from the other flights' calibration factors
(rocket_sim.stochastic.uncertainty.from_factors), the wind model with the lead the other flights'
tracks choose (rocket_sim.analysis.fleet_wind; for a flight without weather, the wind itself as the
other flights' weather files show it), then a Monte Carlo of F as published (its weather as
the forecast). Scored on what F recorded:

- apogee: the logged apogee against the simulated [p5, p95]; PIT = the fraction of simulated apogees
  below it (uniform over (0, 1) when calibrated); half-width (p95 - p5) / 2 over the median, %.
- landing, where F has a track: its last fix against the simulated positions at the same time since
  launch (the landings where the fix is on the ground; each simulated flight flown again with its
  history where the track ends in the air): squared Mahalanobis distance d^2 under their mean and
  covariance (inside the 1 sigma ellipse at d^2 <= 1, 39 % of a Gaussian; 2 sigma at 4, 86 %), PIT
  = the fraction of simulated positions nearer (in d^2) than the fix, the miss of the nominal
  prediction (the means' flight) and the 2 sigma ellipse's area.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from rocket_sim.analysis.calibration import calibrate_fleet
from rocket_sim.analysis.fleet import FleetFlight, _history
from rocket_sim.analysis.fleet_wind import hourly_profiles, learn_no_forecast_model, learn_wind_model, track_pairs
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.logs.gnss import load_gnss
from rocket_sim.io.profile import load_forecast
from rocket_sim.stochastic import montecarlo as mc
from rocket_sim.stochastic.statistics import mahalanobis_squared
from rocket_sim.stochastic.uncertainty import Uncertainty, from_factors
from rocket_sim.stochastic.wind_model import WindModel

N_FLIGHTS = 200
SEED = 2026


def _position_at(result, since_launch: float) -> np.ndarray:
    """East/north (m) of a flight ``since_launch`` s after lift-off (its landing if it came down before)."""
    t, east, north, _ = _history(result)
    t = t - result.bodies["rocket"].event("liftoff").t
    return np.array([np.interp(since_launch, t, east), np.interp(since_launch, t, north)])


def _positions_at(spec: mc.MonteCarloSpec, since_launch: float) -> np.ndarray:
    """(n, 2) east/north of every flight of ``spec`` at ``since_launch`` s after lift-off, each flown
    again with its history."""
    return np.array([_position_at(mc.rerun(spec, i), since_launch) for i in range(spec.n)])


def _landing_scores(points: np.ndarray, fix: np.ndarray, nominal: np.ndarray) -> dict:
    mean, cov = points.mean(axis=0), np.cov(points, rowvar=False)
    d2_fix = float(mahalanobis_squared(fix[None, :], mean, cov)[0])
    d2_sim = mahalanobis_squared(points, mean, cov)
    return {"landing_d2": d2_fix, "landing_pit": float(np.mean(d2_sim < d2_fix)), "inside_1sigma": d2_fix <= 1.0,
            "inside_2sigma": d2_fix <= 4.0, "miss_nominal_m": float(np.hypot(*(fix - nominal))),
            "miss_mean_m": float(np.hypot(*(fix - mean))),
            "ellipse_2sigma_area_km2": float(4.0 * math.pi * math.sqrt(max(np.linalg.det(cov), 0.0)) / 1e6),
            "fix_east_m": float(fix[0]), "fix_north_m": float(fix[1]), "points": points, "mean": mean, "cov": cov}


def predict(flight: FleetFlight, uncertainty: Uncertainty, wind_model: WindModel | None, n: int = N_FLIGHTS,
            seed: int = SEED) -> dict:
    """Flight ``flight`` predicted with ``uncertainty`` and ``wind_model``, scored on its records."""
    config = mc.with_tolerance(flight.config(), mc.MC_TOLERANCE)
    forecast = load_forecast(config.weather, config.site)
    spec = mc.MonteCarloSpec(config, n, seed, dict(uncertainty.sigmas), forecast, wind_model,
                             means=dict(uncertainty.means))
    outcome = mc.run_chunk(spec, range(n))
    log = flight.flight_log()
    if log is None:
        raise ValueError(f"fleet flight {flight.name} has no log to score the prediction on")
    _, logged = log.apogee()
    apogees = outcome["apogee_m"][np.isfinite(outcome["apogee_m"])]
    p5, p50, p95 = np.percentile(apogees, [5, 50, 95])
    row = {"flight": flight.name, "apogee_logged_m": logged, "apogee_p5_m": p5, "apogee_p95_m": p95,
           "apogee_pit": float(np.mean(apogees < logged)), "apogee_inside_90": bool(p5 <= logged <= p95),
           "apogee_half_width_percent": 100.0 * (p95 - p5) / 2.0 / p50, "forecast": config.weather is not None}
    if flight.gnss is None:
        return row
    height_at = lambda time: np.interp(time, log.baro_time, log.altitude)  # noqa: E731
    fix = load_gnss(flight.gnss).landing(log.launch_time, height_at)
    since_launch = fix["time_s"] - log.launch_time
    nominal = _position_at(fly(config, spec.forecast_atmosphere(), values=dict(uncertainty.means)), since_launch)
    if fix["on_ground"]:
        landed = outcome["status"] == 0
        points = np.column_stack([outcome["landing_east_m"][landed], outcome["landing_north_m"][landed]])
    else:
        points = _positions_at(spec, since_launch)
    row.update(fix_on_ground=fix["on_ground"], fix_height_m=fix["height_m"],
               **_landing_scores(points, np.array([fix["east_m"], fix["north_m"]]), nominal))
    return row


def leave_one_out(flights: Sequence[FleetFlight], n: int = N_FLIGHTS, seed: int = SEED, apply_bias: bool = False,
                  progress: Callable[[str], None] | None = None) -> list[dict]:
    """One predict() row per flight with a rocket description and a log, each learned from the others."""
    factors = calibrate_fleet(flights, progress)
    pairs, hourly = track_pairs(flights), hourly_profiles(flights)
    still_air = track_pairs(flights, still_air=True)
    rows = []
    for flight in flights:
        if flight.rocket is None or flight.log is None:
            continue
        if progress:
            progress(f"predicting {flight.name} from the others")
        others = [f for f in flights if f.name != flight.name]
        uncertainty = from_factors([r for r in factors if r["flight"] != flight.name], apply_bias=apply_bias)
        if flight.site_and_weather()[1] is None:
            wind_model, _ = learn_no_forecast_model(others, [p for p in still_air if p.flight != flight.name], hourly)
        else:
            wind_model, _ = learn_wind_model(others, pairs=[p for p in pairs if p.flight != flight.name], hourly=hourly)
        rows.append(predict(flight, uncertainty, wind_model, n, seed))
    return rows


def summary(rows: Sequence[dict]) -> dict:
    """The goals' figures over the rows: coverage, PITs, mean half-width, median misses."""
    landings = [r for r in rows if "landing_d2" in r]
    out = {"flights": len(rows), "apogee_inside_90": sum(r["apogee_inside_90"] for r in rows),
           "apogee_pits": [round(r["apogee_pit"], 3) for r in rows],
           "apogee_mean_half_width_percent": float(np.mean([r["apogee_half_width_percent"] for r in rows]))}
    if landings:
        out.update(landings=len(landings), inside_1sigma=sum(r["inside_1sigma"] for r in landings),
                   inside_2sigma=sum(r["inside_2sigma"] for r in landings),
                   landing_pits=[round(r["landing_pit"], 3) for r in landings],
                   median_miss_nominal_m=float(np.median([r["miss_nominal_m"] for r in landings])),
                   median_miss_mean_m=float(np.median([r["miss_mean_m"] for r in landings])))
    return out


def without_arrays(row: dict) -> dict:
    return {k: (v.tolist() if isinstance(v, np.ndarray) and k != "points" else v) for k, v in row.items()
            if k != "points"}


def format_loo(rows: Sequence[dict]) -> str:
    """The leave-one-out table and its summary line."""
    lines = [f"{'flight':<11} {'apogee log':>10} {'p5':>7} {'p95':>7} {'PIT':>5} {'in90':>5} {'±%':>5}  "
             f"{'fix':<10} {'d2':>6} {'PIT':>5} {'1σ':>3} {'2σ':>3} {'miss m':>7} {'2σ km2':>7}"]
    for r in rows:
        line = (f"{r['flight']:<11} {r['apogee_logged_m']:>10.0f} {r['apogee_p5_m']:>7.0f} {r['apogee_p95_m']:>7.0f} "
                f"{r['apogee_pit']:>5.2f} {'yes' if r['apogee_inside_90'] else 'NO':>5} "
                f"{r['apogee_half_width_percent']:>5.1f}")
        if "landing_d2" in r:
            fix = "ground" if r["fix_on_ground"] else f"{r['fix_height_m']:.0f} m up"
            line += (f"  {fix:<10} {r['landing_d2']:>6.2f} {r['landing_pit']:>5.2f} "
                     f"{'y' if r['inside_1sigma'] else 'n':>3} {'y' if r['inside_2sigma'] else 'n':>3} "
                     f"{r['miss_nominal_m']:>7.0f} {r['ellipse_2sigma_area_km2']:>7.2f}")
        lines.append(line)
    s = summary(rows)
    lines.append(f"apogee inside its 90 % interval: {s['apogee_inside_90']} of {s['flights']}; mean half-width "
                 f"{s['apogee_mean_half_width_percent']:.1f} %")
    if "landings" in s:
        lines.append(f"landings inside 1σ: {s['inside_1sigma']} of {s['landings']}, inside 2σ: {s['inside_2sigma']} of "
                     f"{s['landings']}; median miss of the nominal prediction {s['median_miss_nominal_m']:.0f} m")
    return "\n".join(lines)
