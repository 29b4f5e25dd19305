"""A recorded flight replayed through the live landing prediction, scored against where it came down.

The telemetry is what a ground station receives: the log's barometric altitudes, its axial
accelerometer and its GNSS fixes, in time order, with the log's detected launch as the flight
computer's event, through the one Receiver the landing_predictor node uses (the pad from the fixes
before the launch, a repeated fix dropped). A prediction is made every 1/rate s of telemetry time
(rocket_sim.stochastic.live). The truth is the landing where the log knows it (a simulation's), else
the last GNSS fix; a track that ends in the air is scored at its last fix's height (the predictor's
floor), not against a guess of the landing beyond it.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from rocket_sim.core.rocket import LaunchSite
from rocket_sim.io.logs.flight_log import FlightLog
from rocket_sim.io.logs.gnss import IN_THE_AIR
from rocket_sim.stochastic.live import LivePredictor, Prediction
from rocket_sim.stochastic.receiver import Receiver
from rocket_sim.stochastic.tracking import DESCENT, Tracker

RATE_HZ = 1.0
Sample = tuple[float, str, Any]
"""(t s, kind, value): a telemetry sample (telemetry)."""


def telemetry(log: FlightLog) -> list[Sample]:
    """(t s on the log's clock, kind, value) in time order, as rocket_sim.stochastic.receiver takes
    them: "altitude" m above the pad, "axial" specific force m/s^2, "fix" (latitude, longitude,
    altitude m or NaN), "event" name (the log's detected launch)."""
    samples: list[Sample] = []
    if log.has_altitude:
        samples += [(float(t), "altitude", float(z)) for t, z in zip(log.baro_time, log.altitude) if np.isfinite(z)]
    if log.has_axial:
        samples += [(float(t), "axial", float(a)) for t, a in zip(log.accel_time, log.specific_force[:, 2])
                    if np.isfinite(a)]
    track = log.gnss
    if track is not None:
        up = track.altitude if track.altitude is not None else np.full(track.time.size, math.nan)
        samples += [(float(t), "fix", (float(lat), float(lon), float(alt)))
                    for t, lat, lon, alt in zip(track.time, track.latitude, track.longitude, up)]
    samples.append((float(log.launch_time), "event", "launch"))
    return sorted(samples, key=lambda s: s[0])


def truth(log: FlightLog) -> dict:
    """Where the flight came down (or was last seen): east, north m, time s since launch, the height m
    above the pad it is scored at (0 for a landing)."""
    launch = log.launch_time
    landed = next((e.t for e in log.events if e.name == "landed"), None)
    if log.landing is not None and landed is not None:
        return {"east_m": log.landing[0], "north_m": log.landing[1], "time_s": landed - launch, "height_m": 0.0}
    track = log.gnss
    if track is None:
        raise ValueError(f"{log.source}: neither a landing nor a GNSS track to score the prediction on")
    fix = track.landing(launch, lambda t: np.interp(t, log.baro_time, log.altitude) if log.has_altitude else math.nan)
    height = fix["height_m"] if math.isfinite(fix["height_m"]) and fix["height_m"] >= IN_THE_AIR else 0.0
    return {"east_m": fix["east_m"], "north_m": fix["north_m"], "time_s": fix["time_s"] - launch, "height_m": height}


def _row(prediction: Prediction, truth_point: np.ndarray, landing_time: float) -> dict:
    s = prediction.summary
    mean = np.array([s["landing_mean_east_m"], s["landing_mean_north_m"]])
    cov = np.array(s["landing_cov"])
    d = truth_point - mean
    d2 = float(d @ np.linalg.solve(cov, d)) if np.linalg.det(cov) > 0 else math.inf
    return {"time_s": prediction.time, "time_to_landing_s": landing_time - prediction.time, "phase": prediction.phase,
            "canopies": prediction.canopies, "mean_east_m": float(mean[0]), "mean_north_m": float(mean[1]),
            "semi_major_2sigma_m": s["ellipse_2sigma"][0], "semi_minor_2sigma_m": s["ellipse_2sigma"][1],
            "miss_m": float(np.hypot(*d)), "d2": d2, "inside_2sigma": d2 <= 4.0,
            "impact_point_miss_m": float(np.hypot(*(truth_point - prediction.impact_point))),
            "n": s.get("n_landed", 0), "cost_s": prediction.cost_s, "notes": list(prediction.notes)}


def replay(predictor: LivePredictor, samples: Sequence[Sample], truth_point: dict, site: LaunchSite,
           rate: float = RATE_HZ, warn: Callable[[str], None] | None = None,
           progress: Callable[[dict], None] | None = None) -> list[dict]:
    """Rows of the predictions along the flight: first the preflight one (time 0), then one every
    1/rate s of telemetry after the launch until the truth's time. ``site``: the pad where the track
    has no fix before the launch."""
    tracker = Tracker(burnout_time=predictor.burnout, warn=warn or (lambda text: None))
    receiver = Receiver(tracker, site, reorder_s=0.0)
    point, end = np.array([truth_point["east_m"], truth_point["north_m"]]), truth_point["time_s"]
    rows = [_row(predictor.preflight(), point, end)]
    rows[0]["phase"] = "preflight"
    next_at = None
    for t, kind, value in samples:
        if kind == "fix":
            receiver.fix(t, *value)
        else:
            getattr(receiver, kind)(t, value)
        if tracker.launch_time is None:
            continue
        since = t - tracker.launch_time
        next_at = math.floor(since * rate + 1e-9) / rate if next_at is None else next_at
        if since >= next_at and since < end:
            rows.append(_row(predictor.predict(tracker.for_prediction()), point, end))
            if progress is not None:
                progress(rows[-1])
            next_at += 1.0 / rate
    return rows


def goals(rows: Sequence[dict]) -> dict:
    """#27's figures over a replay: from the apogee on, every update inside 2 sigma; the miss at the
    apogee (the first descent update) against the preflight one; the largest miss under the last
    canopy; the miss 60 s and 30 s before the truth's time."""
    preflight = rows[0]
    descent = [r for r in rows[1:] if r["phase"] == DESCENT]
    under_last = [r for r in descent if r["canopies"] >= max((r["canopies"] for r in descent), default=0) > 0]

    def miss_before(seconds):
        near = [r for r in descent if r["time_to_landing_s"] >= seconds]
        return min(near, key=lambda r: r["time_to_landing_s"])["miss_m"] if near else math.nan
    return {"preflight_miss_m": preflight["miss_m"], "updates": len(rows) - 1, "descent_updates": len(descent),
            "miss_60s_before_m": miss_before(60.0), "miss_30s_before_m": miss_before(30.0),
            "inside_2sigma_from_apogee": sum(r["inside_2sigma"] for r in descent),
            "apogee_miss_m": descent[0]["miss_m"] if descent else math.nan,
            "max_miss_under_last_canopy_m": max((r["miss_m"] for r in under_last), default=math.nan),
            "max_cost_s": max((r["cost_s"] for r in rows[1:]), default=math.nan)}


def fleet_replay(flights: Sequence[Any], rate: float = RATE_HZ, names: Sequence[str] | None = None,
                 progress: Callable[[str], None] | None = None) -> list[dict]:
    """Each fleet flight with a GNSS track replayed, its uncertainty and wind model learned from the
    other flights alone (as rocket_sim.analysis.loo does): {flight, truth, rows, goals, warnings}."""
    from rocket_sim.analysis.calibration import calibrate_fleet
    from rocket_sim.analysis.fleet_wind import hourly_profiles, learn_no_forecast_model, learn_wind_model, track_pairs
    from rocket_sim.io.logs.gnss import attach_track, load_gnss
    from rocket_sim.io.profile import load_forecast
    from rocket_sim.stochastic.uncertainty import from_factors
    factors = calibrate_fleet(flights, progress)
    pairs, still_air, hourly = track_pairs(flights), track_pairs(flights, still_air=True), hourly_profiles(flights)
    out = []
    for flight in flights:
        if flight.gnss is None or flight.rocket is None or flight.log is None or (names and flight.name not in names):
            continue
        if progress:
            progress(f"replaying {flight.name}, learned from the others")
        others = [f for f in flights if f.name != flight.name]
        uncertainty = from_factors([r for r in factors if r["flight"] != flight.name])
        config = flight.config()
        if config.weather is None:
            wind, _ = learn_no_forecast_model(others, [p for p in still_air if p.flight != flight.name], hourly)
        else:
            wind, _ = learn_wind_model(others, pairs=[p for p in pairs if p.flight != flight.name], hourly=hourly)
        log = flight.flight_log()
        attach_track(log, load_gnss(flight.gnss))
        point = truth(log)
        predictor = LivePredictor(config, load_forecast(config.weather, config.site), wind, uncertainty.sigmas,
                                  uncertainty.means, floor=point["height_m"])
        warnings: list[str] = []
        rows = replay(predictor, telemetry(log), point, config.site, rate, warnings.append)
        out.append({"flight": flight.name, "truth": point, "rows": rows, "goals": goals(rows), "warnings": warnings})
    return out
