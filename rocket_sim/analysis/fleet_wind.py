"""The wind the fleet's rockets met against their weather input, and a wind model learned from it.

Two kinds of real forecast-against-measured pairs (the paper's Section 4.2.2 data):

- **Descent tracks.** Under a canopy a rocket drifts with the air. Its horizontal motion is
  m dv/dt = -(1/2) rho C_D A |v_r| (v - w); at the terminal descent rate v_z the drag carries the weight,
  (1/2) rho C_D A v_z^2 = m g, and for horizontal relative speeds small against v_z this is
  dv/dt = (w - v) / tau with tau = v_z / g: the drift lags the wind by 2.5 s under a 25 m/s drogue,
  0.5 s under a 5 m/s main. So the wind is w = v + tau dv/dt, v and dv/dt from a quadratic
  Savitzky-Golay fit (9 s window) to the track's fresh fixes resampled every second, v_z from the barometric log
  (the track's own altitude where the log has ended), averaged in 200 m height bins. Samples from
  10 s after apogee (the opening) while the descent is steady: between 1 and 40 m/s (a ballistic fall
  measures no wind). The forecast is the flight's weather input at its site and launch time.
- **Persistence pairs.** An hourly reanalysis file's profile at hour h taken as the forecast of hour
  h + L: an honest persistence-forecast error, not a forecast model's error.

The tracks cover a few kilometres of height on a handful of flights, too few to fit a model; the
persistence pairs cover every height on every hour of the launch windows. So the model is fitted (EM,
rocket_sim.stochastic.wind_model) to the persistence pairs, and the lead L is the one under which
the tracks' differences are as likely as the model says: chi^2 per degree of freedom, with the full
predictive covariance on the heights each track covers, closest to 1.

A flight with no forecast at all (Juno III's weather is not published) has the wind itself for its
error. For it the same EM is fitted to every hourly profile against still air, each turned through
0, 90, 180 and 270 deg: without a forecast the wind's direction is unknown, so the model keeps the
fleet's speeds and shears and no mean direction (east and north get the same model). The descent
tracks, against still air, say how well that fits a site the reanalysis files are not from.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import timedelta
from pathlib import Path

import numpy as np
from scipy.signal import savgol_filter

from rocket_sim.analysis.fleet import FleetFlight
from rocket_sim.core.constants import G0
from rocket_sim.core.rocket import LaunchSite
from rocket_sim.io.era5 import era5_times, load_era5_profile
from rocket_sim.io.logs.gnss import load_gnss
from rocket_sim.io.profile import load_forecast
from rocket_sim.stochastic.wind_model import WindModel, fit

HEIGHTS = np.arange(0.0, 6001.0, 200.0)
"""m above the site: the model's grid and the tracks' bins (centred on these heights)."""
N_BASIS = 13
"""500 m apart: ERA5's pressure levels are 200-500 m apart below 6 km."""
EM_ITERATIONS = 10000
"""At most; 13 overlapping basis functions on these pairs take about 2,000 to converge."""
LEADS = (1.0, 2.0, 3.0, 4.0, 6.0)
"""h: the persistence leads tried."""
SMOOTHING = 9
"""s: the Savitzky-Golay window on the 1 s track."""
SETTLE = 10.0
"""s after apogee before the drift is read: the canopy opening."""
STEADY = (1.0, 40.0)
"""m/s: the descent rates read as drift under a canopy."""
MIN_BIN_SAMPLES = 3
BIN_SPAN = 0.8
"""A height bin is used where its samples span this fraction of it."""
MAX_GAP = 3.0
"""s: the longest gap between fresh fixes read through. A receiver that loses lock repeats its last fix
(Hedy's froze for 60 s after apogee, then jumped 1.1 km): repeated positions are dropped, and a second
whose smoothing window spans a longer gap is not used."""


@dataclass
class TrackPair:
    """One flight's measured wind and its forecast on the height bins the track covers (m above the site)."""
    flight: str
    heights: np.ndarray
    measured: np.ndarray
    """(K, 2): east, north, m/s."""
    forecast: np.ndarray
    descent_rate: np.ndarray
    """(K,) m/s, the mean in each bin."""


def _height(track, log, launch, pad_altitude):
    """t -> height above the pad: the barometric log while it lasts, then the track's altitude."""
    def height(t):
        out = np.full(t.shape, np.nan)
        if log is not None:
            inside = t <= log.baro_time[-1]
            out[inside] = np.interp(t[inside], log.baro_time, log.altitude)
        if track.altitude is not None:
            gap = np.isnan(out)
            out[gap] = np.interp(t[gap], track.time, track.altitude) - pad_altitude
        return out
    return height


def measured_wind(flight: FleetFlight) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(heights (K,), wind (K, 2) east/north m/s, descent rate (K,)) binned on HEIGHTS, from the
    flight's track under its canopies; None without a track or a steady descent."""
    if flight.gnss is None:
        return None
    track = load_gnss(flight.gnss)
    log = flight.flight_log()
    launch = log.launch_time if log is not None else 0.0
    pad_altitude = track.origin(launch)[2]
    fix_time, east, north = track.fresh_enu(launch)
    t = np.arange(math.ceil(fix_time[0]), fix_time[-1], 1.0)
    if t.size <= SMOOTHING:
        return None
    h = _height(track, log, launch, pad_altitude)(t)
    if np.isnan(h).all():
        return None
    after = np.searchsorted(fix_time, t)
    covered = fix_time[np.minimum(after, fix_time.size - 1)] - fix_time[np.maximum(after - 1, 0)] <= MAX_GAP
    covered = np.convolve(covered, np.ones(SMOOTHING), mode="same") == SMOOTHING
    position = [np.interp(t, fix_time, c) for c in (east, north)]
    v = np.stack([savgol_filter(c, SMOOTHING, 2, deriv=1) for c in position], axis=1)
    a = np.stack([savgol_filter(c, SMOOTHING, 2, deriv=2) for c in position], axis=1)
    filled = np.where(np.isnan(h), 0.0, h)
    v_z = -savgol_filter(filled, SMOOTHING, 2, deriv=1)
    wind = v + (v_z / G0)[:, None] * a
    use = (t > t[np.nanargmax(h)] + SETTLE) & (v_z > STEADY[0]) & (v_z < STEADY[1]) & np.isfinite(h) & covered
    step = HEIGHTS[1] - HEIGHTS[0]
    bins = np.round(h / step).astype(int)
    kept = []
    for b in range(HEIGHTS.size):
        inside = use & (bins == b)
        # A bin's mean stands for its centre only where the samples span it.
        if inside.sum() >= MIN_BIN_SAMPLES and np.ptp(h[inside]) >= BIN_SPAN * step:
            kept.append((HEIGHTS[b], wind[inside].mean(axis=0), v_z[inside].mean()))
    if not kept:
        return None
    heights, winds, rates = zip(*kept)
    return np.array(heights), np.array(winds), np.array(rates)


def track_pairs(flights: Sequence[FleetFlight], still_air: bool = False) -> list[TrackPair]:
    """The measured wind of every flight with a track and a weather file, against that weather; with
    ``still_air``, of every flight with a track, against no wind."""
    pairs = []
    for flight in flights:
        site, weather = flight.site_and_weather()
        measured = measured_wind(flight) if weather is not None or still_air else None
        if measured is None:
            continue
        heights, wind, rates = measured
        forecast = np.zeros_like(wind)
        if not still_air:
            profile = load_forecast(weather, site)
            assert profile is not None  # weather is a file here
            z = heights + site.altitude
            forecast = np.stack([np.interp(z, profile.altitude, c) for c in (profile.wind_east, profile.wind_north)], axis=1)
        pairs.append(TrackPair(flight.name, heights, wind, forecast, rates))
    return pairs


def hourly_profiles(flights: Sequence[FleetFlight]) -> list[tuple[str, float, dict]]:
    """(path, site altitude m, {time: Profile}) of every distinct ERA5 file the flights use, read at the
    first such flight's site."""
    files: dict[str, LaunchSite] = {}
    for flight in flights:
        site, weather = flight.site_and_weather()
        if weather is not None and str(weather).endswith(".nc"):
            files.setdefault(str(Path(weather).resolve()), site)
    return [(path, site.altitude, {t: load_era5_profile(path, site.latitude, site.longitude, t) for t in era5_times(path)})
            for path, site in files.items()]


def persistence_differences(hourly: Sequence[tuple[str, float, dict]], lead_h: float) -> dict[str, np.ndarray]:
    """east/north -> (N, M) differences on HEIGHTS: the profile at h + lead minus the profile at h, for
    every hour h of ``hourly`` (hourly_profiles) that has one ``lead_h`` later."""
    rows = []
    for _, site_altitude, profiles in hourly:
        z = HEIGHTS + site_altitude
        for t, now in profiles.items():
            later = profiles.get(t + timedelta(hours=lead_h))
            if later is not None:
                rows.append([np.interp(z, later.altitude, getattr(later, c)) - np.interp(z, now.altitude, getattr(now, c))
                             for c in ("wind_east", "wind_north")])
    if len(rows) < 2:
        raise ValueError(f"fewer than two hours {lead_h:g} h apart in the fleet's weather files")
    data = np.array(rows)
    return {"east": data[:, 0], "north": data[:, 1]}


def still_air_differences(hourly: Sequence[tuple[str, float, dict]]) -> dict[str, np.ndarray]:
    """east/north -> (4 N, M) on HEIGHTS: every profile of ``hourly`` against still air, turned through
    0, 90, 180 and 270 deg (a turn of 90 deg takes (east, north) to (-north, east))."""
    rows = []
    for _, site_altitude, profiles in hourly:
        z = HEIGHTS + site_altitude
        rows += [[np.interp(z, p.altitude, p.wind_east), np.interp(z, p.altitude, p.wind_north)] for p in profiles.values()]
    if len(rows) < 2:
        raise ValueError("fewer than two hourly profiles in the fleet's weather files")
    east, north = np.array(rows).transpose(1, 0, 2)
    return {"east": np.concatenate([east, -north, -east, north]), "north": np.concatenate([north, east, -north, -east])}


def drift_chi_square(model: WindModel, pairs: Sequence[TrackPair]) -> tuple[float, int]:
    """(sum of z^2, degrees of freedom) of the drift each track's differences make: s = sum_k d_k dz / v_k
    (the wind error integrated over the time spent in each bin, metres of drift), against its variance
    a^T C a under the model (predictive covariance with the noise) on the track's heights. This is the
    part of the wind error a landing sees; a profile's small-scale roughness it does not."""
    total, dof = 0.0, 0
    step = model.heights[1] - model.heights[0]
    for pair in pairs:
        rows = np.searchsorted(model.heights, pair.heights)
        weights = step / pair.descent_rate
        for k, name in enumerate(("east", "north")):
            mean = (model.phi @ model.components[name].mu)[rows]
            cov = model.covariance(name, noise=True)[np.ix_(rows, rows)]
            drift = float(weights @ (pair.measured[:, k] - pair.forecast[:, k] - mean))
            total += drift**2 / float(weights @ cov @ weights)
            dof += 1
    return total, dof


def learn_wind_model(flights: Sequence[FleetFlight], leads: Sequence[float] = LEADS,
                     pairs: Sequence[TrackPair] | None = None,
                     hourly: Sequence[tuple[str, float, dict]] | None = None) -> tuple[WindModel, list[dict]]:
    """The persistence model whose lead makes the tracks' chi^2 per degree of freedom closest to 1, and
    a row per lead tried (lead, pairs, chi^2/dof). ``pairs`` and ``hourly``, when given, are the
    flights' track_pairs and hourly_profiles, already read."""
    pairs = track_pairs(flights) if pairs is None else pairs
    if not pairs:
        raise ValueError("no flight has a descent track and a weather file to measure the wind with")
    trials, hourly = [], hourly_profiles(flights) if hourly is None else hourly
    for lead in leads:
        differences = persistence_differences(hourly, lead)
        model = fit(differences, HEIGHTS, n_basis=N_BASIS, lead_time_h=lead, max_iter=EM_ITERATIONS)
        total, dof = drift_chi_square(model, pairs)
        trials.append((model, {"lead_h": lead, "persistence_pairs": int(differences["east"].shape[0]),
                               "chi2_per_dof": total / dof, "track_components": dof}))
    model, best = min(trials, key=lambda trial: abs(math.log(trial[1]["chi2_per_dof"])))
    model.description = (f"ERA5 persistence error at a lead of {best['lead_h']:g} h, {best['persistence_pairs']} "
                         f"pairs from the hours of {', '.join(Path(path).name for path, _, _ in hourly)}; the lead "
                         f"chosen so that the descent tracks of {', '.join(p.flight for p in pairs)} against their "
                         f"ERA5 input give chi^2/dof {best['chi2_per_dof']:.2f} (rocket_sim.analysis.fleet_wind)")
    return model, [row for _, row in trials]


def learn_no_forecast_model(flights: Sequence[FleetFlight], pairs: Sequence[TrackPair] | None = None,
                            hourly: Sequence[tuple[str, float, dict]] | None = None) -> tuple[WindModel, dict]:
    """The wind model of a flight without a forecast (still_air_differences, EM), and the fleet's
    tracks against still air scored under it (chi^2 per degree of freedom of their drift)."""
    pairs = track_pairs(flights, still_air=True) if pairs is None else pairs
    hourly = hourly_profiles(flights) if hourly is None else hourly
    differences = still_air_differences(hourly)
    model = fit(differences, HEIGHTS, n_basis=N_BASIS, max_iter=EM_ITERATIONS)
    model.against_forecast = False
    tracks = [p.flight for p in pairs]
    row: dict = {"profiles": int(differences["east"].shape[0]) // 4, "tracks": tracks}
    score = ""
    if pairs:
        total, dof = drift_chi_square(model, pairs)
        row.update(chi2_per_dof=total / dof, track_components=dof)
        score = f"; the descent tracks of {', '.join(tracks)} against still air give chi^2/dof {total / dof:.2f}"
    model.description = (f"the wind itself, for a flight with no forecast: {row['profiles']} ERA5 hourly profiles of "
                         f"{', '.join(Path(path).name for path, _, _ in hourly)} against still air, each turned "
                         f"through 0, 90, 180 and 270 deg (no mean direction){score} (rocket_sim.analysis.fleet_wind)")
    return model, row
