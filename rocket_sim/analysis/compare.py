"""Measured against simulated flights (the paper's Table 8 and Figure 17).

Both sides are FlightLogs: a flight computer's log, a bag, or a simulated flight's telemetry. They are
aligned at launch (the rise of the axial specific force), refined by cross-correlating the axial
specific force over the boost, or, when a side has no accelerometer, where both first climb through
the same altitude. Then Table 8's rows (tower clearance velocity, maximum velocity, apogee, time to
apogee, total flight time, landing positions and their difference), maximum acceleration, burnout,
altitude RMS error and, in the weathercocking window after tower clearance, the lateral acceleration's
amplitude, frequency and damping ratio (a fitted damped sinusoid) and its lag against the other side.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import median_filter
from scipy.optimize import curve_fit
from scipy.signal import correlate

from rocket_sim.flight.result import FlightResult
from rocket_sim.flight.telemetry import sample
from rocket_sim.io.logs.flight_log import G0, FlightLog

GRID_HZ = 1000.0
BOOST_WINDOW_S = 6.0


def log_from_result(result: FlightResult, rate_hz: float = 200.0) -> FlightLog:
    """The simulated flight's telemetry as a FlightLog (accelerometer, gyro, altitude, pressure)."""
    samples = list(sample(result, rate_hz))
    t = np.array([s.t for s in samples])
    landed = next((e for e in result.bodies[result.main].events if e.name == "landed"), None)
    log = FlightLog("simulation", accel_time=t, specific_force=np.array([s.specific_force_body for s in samples]),
                    gyro_time=t, angular_rate=np.array([s.omega_body for s in samples]), baro_time=t,
                    pressure=np.array([s.pressure for s in samples]), altitude=np.array([s.position[2] for s in samples]),
                    velocity_time=t, velocity=np.array([np.linalg.norm(s.velocity) for s in samples]),
                    landing=None if landed is None else (float(landed.position[0]), float(landed.position[1])),
                    ground_track=(t, np.array([s.position[0] for s in samples]), np.array([s.position[1] for s in samples])))
    log.events = sorted(result.bodies[result.main].events, key=lambda e: e.t)
    return log


MEDIAN_WINDOW_S = 0.05
"""Running median taken before a maximum: keeps the boost's peak, not single-sample spikes of a sensor."""


def _median_size(t):
    return max(1, int(round(MEDIAN_WINDOW_S / float(np.median(np.diff(t)))))) | 1


def max_acceleration(log: FlightLog, launch: float | None = None) -> float:
    """Maximum axial specific force (m/s^2) from launch to the end of the boost window, after a
    0.05 s running median: the one definition used by compare and validate."""
    t0 = log.launch_time if launch is None else launch
    boost = (log.accel_time >= t0) & (log.accel_time <= t0 + BOOST_WINDOW_S)
    if boost.sum() < 2:
        return math.nan
    return float(np.max(median_filter(log.specific_force[boost, 2], size=_median_size(log.accel_time[boost]))))


RATE_HALF_WINDOW_S = 0.25
"""s: the altitude rate is the slope of a quadratic fitted over this either side of each sample."""
RATE_MIN_SAMPLES = 5


def altitude_rate(t: np.ndarray, z: np.ndarray, half_window: float = RATE_HALF_WINDOW_S) -> np.ndarray:
    """dz/dt (m/s) at each sample of (t s, z m): the slope at t_i of a least-squares quadratic in
    t - t_i over the samples within ``half_window`` s (at least the RATE_MIN_SAMPLES nearest in order),
    so that uneven sampling is taken as it is, not as a grid of its median step."""
    n = t.size
    v = np.full(n, np.nan)
    if n < RATE_MIN_SAMPLES:
        return v
    lo = np.searchsorted(t, t - half_window, "left")
    hi = np.searchsorted(t, t + half_window, "right")
    for i in range(n):
        a, b = lo[i], hi[i]
        if b - a < RATE_MIN_SAMPLES:
            start = min(max(0, i - RATE_MIN_SAMPLES // 2), n - RATE_MIN_SAMPLES)
            a, b = min(a, start), max(b, start + RATE_MIN_SAMPLES)
        v[i] = np.polynomial.polynomial.polyfit(t[a:b] - t[i], z[a:b], 2)[1]
    return v


def speed_history(log: FlightLog, launch: float) -> tuple[np.ndarray, np.ndarray, str]:
    """(t s, speed m/s, source) of a log from launch to apogee: the unit's own velocity when it
    records one; else the axial specific force less g integrated from rest (the near-vertical boost
    and coast, as R-DAS and Raven units compute it); else the rate of climb of the altitude."""
    t_apogee = log.apogee()[0] if log.has_altitude else math.inf
    if log.velocity is not None:
        keep = (log.velocity_time >= launch) & (log.velocity_time <= t_apogee)
        return log.velocity_time[keep], np.abs(log.velocity[keep]), "recorded velocity"
    if log.has_axial:
        keep = (log.accel_time >= launch) & (log.accel_time <= t_apogee) & np.isfinite(log.specific_force[:, 2])
        t, a = log.accel_time[keep], log.specific_force[keep, 2] - G0
        v = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
        return t, v, "integrated accelerometer"
    keep = (log.baro_time >= launch - RATE_HALF_WINDOW_S) & (log.baro_time <= t_apogee + RATE_HALF_WINDOW_S)
    t, z = log.baro_time[keep], log.altitude[keep]
    inside = (t >= launch) & (t <= t_apogee)
    return (t[inside], altitude_rate(t, z)[inside],
            f"altitude rate (quadratic over ±{RATE_HALF_WINDOW_S:g} s, at least {RATE_MIN_SAMPLES} samples)")


CLEAR_MIN_SAMPLES = 3
"""Samples a speed history needs between launch and tower clearance to say the speed there."""


def tower_clear_speed(t: np.ndarray, v: np.ndarray, rail_length: float) -> float:
    """Speed (m/s) where the distance travelled since launch first reaches ``rail_length`` m; NaN when
    fewer than CLEAR_MIN_SAMPLES samples come before it (a log at 1 Hz does not see the rail)."""
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    k = np.flatnonzero(s >= rail_length)
    if not k.size or k[0] < CLEAR_MIN_SAMPLES:
        return math.nan
    i = k[0]
    return float(np.interp(rail_length, s[i - 1:i + 1], v[i - 1:i + 1]))


LANDED_M = 5.0


def _fix_miss(measured: FlightLog, simulated: FlightLog, t_sim, launch: float) -> dict:
    """The measured ground track's last point against the simulated one at the same time since launch
    (the simulated landing if it came down before): where a track ends in the air, the miss is taken
    where it ends, not against a landing it did not see."""
    t, east, north = measured.ground_track
    ts, es, ns = simulated.ground_track
    at = t[-1]
    e, n = float(np.interp(at, t_sim(ts), es)), float(np.interp(at, t_sim(ts), ns))
    de, dn = float(east[-1]) - e, float(north[-1]) - n
    height = (float(np.interp(at, measured.baro_time, measured.altitude))
              if measured.has_altitude and measured.baro_time[-1] >= at else math.nan)
    return {"fix_time_s": float(at - launch), "fix_height_m": height, "fix_east_north_m": [float(east[-1]), float(north[-1])],
            "simulated_at_fix_m": [e, n], "fix_miss_m": math.hypot(de, dn),
            "fix_miss_bearing_deg": math.degrees(math.atan2(de, dn)) % 360.0}


def landing_time(log: FlightLog) -> float:
    """Time (s) the body came down: the simulation's landed event; for a log, where the descent of
    the last 2 s before the altitude first comes within LANDED_M (or three times the pad's noise) of
    the pad's level, extended in a straight line, meets that level; NaN when the log ends in the air."""
    landed = next((e.t for e in log.events if e.name == "landed"), None)
    if landed is not None:
        return float(landed)
    t_apogee, _ = log.apogee()
    launch = log.launch_time
    pad = log.altitude[log.baro_time < launch]
    level = float(np.median(pad)) if pad.size else 0.0
    limit = max(LANDED_M, 3.0 * float(np.std(pad))) if pad.size > 2 else LANDED_M
    down = np.flatnonzero((log.baro_time > t_apogee) & (log.altitude - level <= limit))
    if not down.size:
        return math.nan
    k = down[0]
    last = (log.baro_time >= log.baro_time[k] - 2.0) & (log.baro_time <= log.baro_time[k])
    if last.sum() < 3:
        return float(log.baro_time[k])
    rate, z0 = np.polyfit(log.baro_time[last], log.altitude[last], 1)
    if rate >= 0:
        return float(log.baro_time[k])
    return float((level - z0) / rate)


def altitude_crossing(log: FlightLog, height: float) -> float:
    """Time (s) the altitude first reaches ``height`` m, interpolated between samples."""
    k = np.flatnonzero(log.altitude >= height)
    if not k.size:
        return math.nan
    i = k[0]
    if i == 0:
        return float(log.baro_time[0])
    return float(np.interp(height, log.altitude[i - 1:i + 1], log.baro_time[i - 1:i + 1]))


def _on_grid(t, values, grid):
    return np.interp(grid, t, values, left=np.nan, right=np.nan)


ALIGN_HEIGHT_M = 50.0


def align(reference: FlightLog, other: FlightLog, max_lag: float = 0.5) -> float:
    """Time shift (s) to add to ``other``'s times so that its boost lines up with ``reference``'s:
    launch detection, refined by cross-correlating the axial specific force; or, when either has no
    accelerometer, the times both climb through ALIGN_HEIGHT_M (a quarter of the lower apogee if
    that is less): the barometric launch time itself is late by the sensor's noise."""
    if not (reference.has_axial and other.has_axial):
        if not (reference.has_altitude and other.has_altitude):
            raise ValueError("a side has neither an accelerometer to align on nor an altitude")
        height = min(ALIGN_HEIGHT_M, 0.25 * min(reference.apogee()[1], other.apogee()[1]))
        shift = altitude_crossing(reference, height) - altitude_crossing(other, height)
        if not math.isfinite(shift):
            raise ValueError(f"cannot align on altitude: a side never climbs to {height:.1f} m")
        return shift
    t_ref, t_oth = reference.launch_time, other.launch_time
    grid = np.arange(-0.5, BOOST_WINDOW_S, 1.0 / GRID_HZ)
    a = _on_grid(reference.accel_time - t_ref, reference.specific_force[:, 2], grid)
    b = _on_grid(other.accel_time - t_oth, other.specific_force[:, 2], grid)
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a - np.nanmean(a[ok]), b - np.nanmean(b[ok])
    a[~ok], b[~ok] = 0.0, 0.0
    return (t_ref - t_oth) + _peak_lag(a, b, 1.0 / GRID_HZ, max_lag)


def burnout_time(log: FlightLog, launch: float | None = None) -> float:
    """Time after launch at which the axial specific force, past its peak, first falls below zero
    (searched before apogee, so that a parachute's opening shock is not taken for the boost)."""
    t0 = log.launch_time if launch is None else launch
    end = log.apogee()[0] if log.has_altitude else t0 + 60.0
    boost = (log.accel_time >= t0) & (log.accel_time <= end)
    t, a = log.accel_time[boost] - t0, median_filter(log.specific_force[boost, 2], size=9)
    peak = int(np.argmax(a))
    below = np.flatnonzero(a[peak:] < 0.0)
    return float(t[peak + below[0]]) if below.size else math.nan


def damped_sinusoid(t: np.ndarray, amplitude: float, zeta: float, omega: float, phase: float,
                    offset: float) -> np.ndarray:
    return amplitude * np.exp(-zeta * omega * t) * np.cos(omega * math.sqrt(max(1 - zeta**2, 1e-9)) * t + phase) + offset


@dataclass
class Oscillation:
    amplitude: float
    frequency_hz: float
    damping_ratio: float
    phase: float
    offset: float


def fit_oscillation(t: np.ndarray, y: np.ndarray) -> Oscillation:
    """Damped sinusoid fitted to (t, y): initial frequency from the spectrum, damping from the envelope."""
    t = np.asarray(t, float) - t[0]
    y = np.asarray(y, float)
    dt = np.median(np.diff(t))
    spectrum = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(y.size)))
    freqs = np.fft.rfftfreq(y.size, dt)
    f0 = freqs[1 + np.argmax(spectrum[1:])]
    amp0 = (y.max() - y.min()) / 2
    best = None
    for zeta0 in (0.05, 0.15, 0.3):
        for phase0 in (0.0, math.pi / 2, math.pi, -math.pi / 2):
            try:
                p, _ = curve_fit(damped_sinusoid, t, y, p0=(amp0, zeta0, 2 * math.pi * f0, phase0, y.mean()),
                                 bounds=([0, 0, 0.2 * 2 * math.pi * f0, -10, -np.inf], [np.inf, 0.99, 5 * 2 * math.pi * f0,
                                                                                         10, np.inf]), maxfev=5000)
            except (RuntimeError, ValueError):
                continue
            err = np.sum((damped_sinusoid(t, *p) - y) ** 2)
            if best is None or err < best[0]:
                best = (err, p)
    if best is None:
        return Oscillation(math.nan, math.nan, math.nan, math.nan, math.nan)
    amplitude, zeta, omega, phase, offset = best[1]
    return Oscillation(float(amplitude), float(omega * math.sqrt(1 - zeta**2) / (2 * math.pi)), float(zeta),
                       float(phase), float(offset))


def _peak_lag(a, b, dt, max_lag):
    """The shift (s) of b that best matches a, within +-max_lag: the cross-correlation's peak."""
    corr = correlate(a, b, mode="full")
    lags = (np.arange(corr.size) - (b.size - 1)) * dt
    window = np.abs(lags) <= max_lag
    return lags[window][np.argmax(corr[window])]


STILL_MPS2 = 1e-3
"""A lateral signal that moves less than this in its window is taken as no oscillation."""
FLOOR_FACTOR = 3.0


def oscillation_floor(t: np.ndarray, y: np.ndarray, launch: float) -> float:
    """m/s^2: the smallest oscillation amplitude a channel (raw samples t, y) can show: FLOOR_FACTOR
    times the larger of its resolution (the smallest step between the values it records) and its
    noise (the standard deviation of its last second on the pad, or of its sample-to-sample
    differences over root 2 when the log starts in flight)."""
    finite = np.isfinite(y)
    t, y = t[finite], y[finite]
    levels = np.unique(y)
    steps = np.diff(levels)
    resolution = float(steps.min()) if steps.size else 0.0
    pad = y[(t >= launch - 1.0) & (t < launch)]
    if pad.size >= 5:
        noise = float(np.std(pad))
    else:
        noise = float(np.median(np.abs(np.diff(y)))) / (math.sqrt(2) * 0.6745) if y.size > 2 else 0.0
    return FLOOR_FACTOR * max(resolution, noise, STILL_MPS2 / FLOOR_FACTOR)
MAX_LAG_S = 0.5


def _lag(t, a, b, max_lag=MAX_LAG_S):
    """Lag (s) of b behind a by cross-correlation on a common uniform grid."""
    return float(-_peak_lag(a - a.mean(), b - b.mean(), np.median(np.diff(t)), max_lag))


def _launch(log, other, shift_to_log):
    """A side's launch time; a side without an accelerometer takes the other's, shifted."""
    return log.launch_time if log.has_axial or not other.has_axial else shift_to_log(other.launch_time)


def _flight_figures(log, launch, tmap, rail_length):
    """Table 8's rows of one side, times relative to ``launch`` on the measured time base (those of
    the altitude left out where the side has none)."""
    t, v, source = speed_history(log, launch)
    figures = {"max_velocity": float(np.nanmax(v)) if np.isfinite(v).any() else math.nan,
               "tower_clear_velocity": tower_clear_speed(t, v, rail_length) if rail_length else math.nan}
    if log.has_altitude:
        t_apogee, figures["apogee"] = log.apogee()
        figures.update(apogee_highest_sample=log.raw_apogee()[1], time_to_apogee=tmap(t_apogee) - tmap(launch),
                       flight_time=landing_time(log) - launch)
    if log.has_axial:
        figures["max_acceleration"] = max_acceleration(log, launch)
        figures["burnout"] = burnout_time(log, launch)
    clear = next((e for e in log.events if e.name == "tower_clear"), None)
    if clear is not None:
        figures["tower_clear_velocity"] = float(np.linalg.norm(clear.velocity))
    return figures, source


def rail_length_of(log: FlightLog) -> float | None:
    """Distance (m) the simulated body travelled to tower clearance, from its event."""
    clear = next((e for e in log.events if e.name == "tower_clear"), None)
    return float(np.linalg.norm(clear.position)) if clear is not None else None


def compare(measured: FlightLog, simulated: FlightLog, window: tuple[float, float] | None = None, lateral_axis: int = 0,
            rail_length: float | None = None) -> dict:
    """Figures of measured against simulated (both FlightLogs). ``window`` = (start, length) s after
    launch for the weathercocking analysis; by default from the simulation's tower clearance, 2 s.
    ``rail_length`` (m) for the measured tower clearance velocity, by default the simulated rocket's."""
    shift = align(measured, simulated)
    t_sim = lambda t: t + shift  # noqa: E731  simulation time -> measured time
    launch = _launch(measured, simulated, t_sim)
    launch_sim = _launch(simulated, measured, lambda t: t - shift)
    rail_length = rail_length or rail_length_of(simulated) or rail_length_of(measured)
    figures = {"time_shift_s": shift, "launch_s": launch,
               "alignment": "axial specific force" if measured.has_axial and simulated.has_axial else "altitude"}
    units = {"apogee": "m", "apogee_highest_sample": "m", "time_to_apogee": "s", "max_velocity": "mps",
             "tower_clear_velocity": "mps", "flight_time": "s", "max_acceleration": "mps2", "burnout": "s"}
    for label, log, tmap, t0 in (("measured", measured, lambda t: t, launch), ("simulated", simulated, t_sim, launch_sim)):
        side, source = _flight_figures(log, t0, tmap, rail_length)
        figures.update({f"{name}_{label}_{units[name]}": v for name, v in side.items() if math.isfinite(v)})
        figures[f"velocity_source_{label}"] = source
    for label, log in (("measured", measured), ("simulated", simulated)):
        if log.landing is not None:
            figures[f"landing_{label}_m"] = [float(v) for v in log.landing]
    if measured.landing is not None and simulated.landing is not None:
        figures["landing_difference_m"] = float(math.dist(measured.landing, simulated.landing))
    if measured.ground_track is not None and simulated.ground_track is not None:
        figures.update(_fix_miss(measured, simulated, t_sim, launch))
    if measured.has_altitude and simulated.has_altitude:
        grid = np.arange(0.0, min(measured.baro_time[-1] - launch, t_sim(simulated.baro_time[-1]) - launch), 0.05)
        z_m = np.interp(grid + launch, measured.baro_time, measured.altitude)
        z_s = np.interp(grid + launch - shift, simulated.baro_time, simulated.altitude)
        figures["altitude_rms_error_m"] = float(np.sqrt(np.mean((z_m - z_s) ** 2)))
    if not (measured.has_axial and simulated.has_axial):
        figures["lateral_note"] = "a side has no accelerometer: no acceleration or weathercocking figures"
        return figures
    # Gain of the measured axial specific force against the simulated one over the boost.
    boost = np.arange(0.0, BOOST_WINDOW_S, 1.0 / GRID_HZ)
    a_m = np.interp(boost + launch, measured.accel_time, measured.specific_force[:, 2])
    a_s = np.interp(boost + launch - shift, simulated.accel_time, simulated.specific_force[:, 2])
    figures["axial_gain"] = float(np.dot(a_m, a_s) / np.dot(a_s, a_s))
    if window is None:
        clear = next((e.t for e in simulated.events if e.name == "tower_clear"), None)
        window = (t_sim(clear) - launch if clear is not None else 0.3, 2.0)
    start, length = window
    t = np.arange(start, start + length, 1.0 / GRID_HZ)
    lat_m = np.interp(t + launch, measured.accel_time, measured.specific_force[:, lateral_axis])
    lat_s = np.interp(t + launch - shift, simulated.accel_time, simulated.specific_force[:, lateral_axis])
    figures["weathercock_window_s"] = [float(start), float(length)]
    if np.all(np.isfinite(lat_m)) and np.all(np.isfinite(lat_s)):
        notes, still = [], []
        for label, y, log, t0 in (("measured", lat_m, measured, launch), ("simulated", lat_s, simulated, launch_sim)):
            floor = oscillation_floor(log.accel_time, log.specific_force[:, lateral_axis], t0)
            osc = fit_oscillation(t, y) if np.ptp(y) >= STILL_MPS2 else None
            if osc is None or not osc.amplitude > floor:
                # A signal within its own noise and resolution has no frequency or damping to report.
                still.append(label)
                notes.append(f"no {label} lateral oscillation (amplitude below {floor:.3g} m/s², {FLOOR_FACTOR:g} times "
                             "the channel's noise or resolution)")
                continue
            figures[f"lateral_amplitude_{label}_mps2"] = osc.amplitude
            figures[f"lateral_frequency_{label}_hz"] = osc.frequency_hz
            figures[f"lateral_damping_ratio_{label}"] = osc.damping_ratio
        lag = None if still else _lag(t, lat_s, lat_m, MAX_LAG_S)
        if lag is not None and abs(lag) < MAX_LAG_S - 1.0 / GRID_HZ:
            figures["lateral_lag_s"] = lag
        elif not still:
            notes.append(f"lateral lag not found within ±{MAX_LAG_S:g} s (the correlation peaks at the limit)")
        if notes:
            figures["lateral_note"] = "; ".join(notes)
    else:
        figures["lateral_note"] = "a lateral accelerometer axis is missing: no weathercocking figures"
    return figures


__all__ = ["G0", "compare", "fit_oscillation", "log_from_result", "max_acceleration"]
