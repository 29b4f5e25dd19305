"""Measured against simulated flights (the paper's Table 8 and Figure 17).

Both sides are FlightLogs: a flight computer's log, a bag, or a simulated flight's telemetry. They are
aligned at launch (the rise of the axial specific force), refined by cross-correlating the axial
specific force over the boost; then apogee, time to apogee, maximum acceleration, burnout, altitude
RMS error and, in the weathercocking window after tower clearance, the lateral acceleration's amplitude,
frequency and damping ratio (a fitted damped sinusoid) and its lag against the other side.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import median_filter
from scipy.optimize import curve_fit
from scipy.signal import correlate

from rocket_sim.flight.telemetry import sample
from rocket_sim.io.logs.flight_log import G0, FlightLog

GRID_HZ = 1000.0
BOOST_WINDOW_S = 6.0


def log_from_result(result, rate_hz=200.0):
    """The simulated flight's telemetry as a FlightLog (accelerometer, gyro, altitude, pressure)."""
    samples = list(sample(result, rate_hz))
    t = np.array([s.t for s in samples])
    log = FlightLog("simulation", accel_time=t, specific_force=np.array([s.specific_force_body for s in samples]),
                    gyro_time=t, angular_rate=np.array([s.omega_body for s in samples]), baro_time=t,
                    pressure=np.array([s.pressure for s in samples]), altitude=np.array([s.position[2] for s in samples]))
    log.events = sorted(result.bodies[result.main].events, key=lambda e: e.t)
    return log


def _on_grid(t, values, grid):
    return np.interp(grid, t, values, left=np.nan, right=np.nan)


def align(reference, other, max_lag=0.5):
    """Time shift (s) to add to ``other``'s times so that its boost lines up with ``reference``'s:
    launch detection, refined by cross-correlating the axial specific force."""
    t_ref, t_oth = reference.launch_time, other.launch_time
    grid = np.arange(-0.5, BOOST_WINDOW_S, 1.0 / GRID_HZ)
    a = _on_grid(reference.accel_time - t_ref, reference.specific_force[:, 2], grid)
    b = _on_grid(other.accel_time - t_oth, other.specific_force[:, 2], grid)
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a - np.nanmean(a[ok]), b - np.nanmean(b[ok])
    a[~ok], b[~ok] = 0.0, 0.0
    return (t_ref - t_oth) + _peak_lag(a, b, 1.0 / GRID_HZ, max_lag)


def burnout_time(log):
    """Time after launch at which the axial specific force, past its peak, first falls below zero
    (searched before apogee, so that a parachute's opening shock is not taken for the boost)."""
    t0 = log.launch_time
    end = log.apogee()[0] if log.altitude is not None else t0 + 60.0
    boost = (log.accel_time >= t0) & (log.accel_time <= end)
    t, a = log.accel_time[boost] - t0, median_filter(log.specific_force[boost, 2], size=9)
    peak = int(np.argmax(a))
    below = np.flatnonzero(a[peak:] < 0.0)
    return float(t[peak + below[0]]) if below.size else math.nan


def damped_sinusoid(t, amplitude, zeta, omega, phase, offset):
    return amplitude * np.exp(-zeta * omega * t) * np.cos(omega * math.sqrt(max(1 - zeta**2, 1e-9)) * t + phase) + offset


@dataclass
class Oscillation:
    amplitude: float
    frequency_hz: float
    damping_ratio: float
    phase: float
    offset: float


def fit_oscillation(t, y):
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
MAX_LAG_S = 0.5


def _lag(t, a, b, max_lag=MAX_LAG_S):
    """Lag (s) of b behind a by cross-correlation on a common uniform grid."""
    return float(-_peak_lag(a - a.mean(), b - b.mean(), np.median(np.diff(t)), max_lag))


def compare(measured, simulated, window=None, lateral_axis=0):
    """Figures of measured against simulated (both FlightLogs). ``window`` = (start, length) s after
    launch for the weathercocking analysis; by default from the simulation's tower clearance, 2 s."""
    shift = align(measured, simulated)
    launch = measured.launch_time
    t_sim = lambda t: t + shift  # noqa: E731  simulation time -> measured time
    figures = {"time_shift_s": shift}
    for label, log, tmap in (("measured", measured, lambda t: t), ("simulated", simulated, t_sim)):
        t_apogee, apogee = log.apogee()
        figures[f"apogee_{label}_m"] = apogee
        figures[f"time_to_apogee_{label}_s"] = tmap(t_apogee) - launch
        boost = (log.accel_time >= log.launch_time) & (log.accel_time <= log.launch_time + BOOST_WINDOW_S)
        figures[f"max_acceleration_{label}_mps2"] = float(np.max(median_filter(log.specific_force[boost, 2], size=9)))
        figures[f"burnout_{label}_s"] = burnout_time(log)
    grid = np.arange(0.0, min(measured.baro_time[-1] - launch, t_sim(simulated.baro_time[-1]) - launch), 0.05)
    z_m = np.interp(grid + launch, measured.baro_time, measured.altitude)
    z_s = np.interp(grid + launch - shift, simulated.baro_time, simulated.altitude)
    figures["altitude_rms_error_m"] = float(np.sqrt(np.mean((z_m - z_s) ** 2)))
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
        for label, y in (("measured", lat_m), ("simulated", lat_s)):
            if np.ptp(y) < STILL_MPS2:
                # A flat signal has no frequency or damping: a fit to it would only return its start.
                still.append(label)
                notes.append(f"no {label} lateral oscillation (peak to peak below {STILL_MPS2:g} m/s²)")
                continue
            osc = fit_oscillation(t, y)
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


__all__ = ["G0", "compare", "fit_oscillation", "log_from_result"]
