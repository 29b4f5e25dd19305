"""The factors that make each fleet flight meet its log, and their spread across the fleet.

Per flight, with its description and weather as published:

- ``c_a``: the scale on the axial force coefficient (power on and off) that puts the simulated apogee
  on the log's (Brent's method on the flown apogee).
- ``c_d``: per canopy, the scale on its C_D that gives the logged descent rate in the band the
  comparison reads (rocket_sim.analysis.fleet). At terminal speed in the same air, rate^2 is inversely
  proportional to the drag area, canopy xi C_D A plus the airframe's b: xi = ((v_sim / v_log)^2
  (C_D A + b) - b) / C_D A, exact without flying again.
- ``tower_azimuth``, ``tower_elevation``: the offsets (rad) of the launch direction that put the
  simulated apogee where the GNSS track saw it: the published rail direction and the rail-exit
  weathercocking the wind near the ground drives, in one pair of angles. With a track, c_a and the
  two angles are one least-squares problem (the angle moves the apogee's height, the drag its reach).

Across the fleet each factor's log (scales) or value (offsets) has a mean (the bias of the published
inputs) and a standard deviation (the flight-to-flight spread): rocket_sim.stochastic.uncertainty.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.optimize import brentq, least_squares

from rocket_sim.aero.descent import hanging_drag_area
from rocket_sim.analysis.fleet import FleetFlight, _canopy_bands, _history, _logged_rate, descent_rate
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.logs.gnss import load_gnss
from rocket_sim.io.profile import load_atmosphere

C_A_RANGE = (0.3, 3.0)
MAX_FIX_GAP = 3.0
"""s: the track must have fresh fixes this close on both sides of the logged apogee to place it."""
MAX_ELEVATION = math.radians(90.0)
START_TILT = 0.01
"""rad: the first guess's tilt below the vertical."""
STEPS = (1e-2, 1e-2, 2e-3)
"""Finite-difference steps of ln c_a and the two angles (rad)."""
"""rad: the first guess's tilt below the vertical."""


def _track_apogee(track, launch, t_apogee):
    """(east, north) m of the track at the log's apogee time, or None where its fixes are stale there."""
    t, east, north = track.fresh_enu(launch)
    k = int(np.searchsorted(t, t_apogee))
    if k == 0 or k == t.size or t[k] - t_apogee > MAX_FIX_GAP or t_apogee - t[k - 1] > MAX_FIX_GAP:
        return None
    return float(np.interp(t_apogee, t, east)), float(np.interp(t_apogee, t, north))


def _apogee_point(result):
    """(east, north, up) m of the apogee event (located by the integrator, so smooth in the inputs,
    where the highest recorded sample would jump from one sample to the next)."""
    return tuple(float(v) for v in result.bodies["rocket"].event("apogee").position)


def _logged(flight):
    log = flight.flight_log()
    if log is None:
        raise ValueError(f"fleet flight {flight.name} has no log to calibrate on")
    return log


def calibrate_flight(flight: FleetFlight) -> dict:
    """The factors of one flight: {"flight", "c_a", "c_d": {canopy: xi}, "tower_azimuth",
    "tower_elevation"} (a factor the flight's records cannot give is left out)."""
    config = flight.config()
    atmosphere = load_atmosphere(config.weather, config.site)
    log = _logged(flight)
    t_apogee, apogee = log.apogee()
    row: dict = {"flight": flight.name, "apogee_logged_m": apogee}

    def flown(values):
        return fly(config, atmosphere, values=values)

    nominal = flown({})
    row["apogee_simulated_m"] = _apogee_point(nominal)[2]
    track = None if flight.gnss is None else load_gnss(flight.gnss)
    row["c_d"] = _canopy_factors(config, nominal, log, t_apogee, track)
    seen = None if track is None else _track_apogee(track, log.launch_time, t_apogee)
    if seen is None:
        row["c_a"] = brentq(lambda k: _apogee_point(flown({"c_a": k}))[2] - apogee, *C_A_RANGE, xtol=1e-5)
    else:
        row.update(_drag_and_direction(flown, (*seen, apogee), config.tower.elevation))
    return row


def _canopy_factors(config, nominal, log, t_apogee, track):
    t, _, _, up = _history(nominal)
    chutes = {c.name: c for c in config.rocket.recovery.parachutes}
    factors = {}
    for name, top, bottom in _canopy_bands(nominal):
        simulated = descent_rate(t, up, top, bottom, float(t[np.argmax(up)]))
        logged = _logged_rate(log, t_apogee, track, log.launch_time, top, bottom)
        if not (math.isfinite(simulated) and math.isfinite(logged)):
            continue
        chute = chutes[name]
        canopy = chute.c_d * chute.area
        body = hanging_drag_area(config.rocket.geometry.a_rb) if chute.body_cda is None else chute.body_cda
        factors[name] = ((simulated / logged) ** 2 * (canopy + body) - body) / canopy
    return factors


def _drag_and_direction(flown: Callable[[dict], object], seen: tuple[float, float, float], elevation: float) -> dict:
    """c_a and the tower azimuth and elevation offsets (rad) that put the simulated apogee at ``seen``
    (east, north, height m): one least-squares problem, since the launch angle moves the apogee's
    height too and the drag its distance."""
    def residual(x):
        east, north, up = _apogee_point(flown({"c_a": math.exp(x[0]), "tower_azimuth": x[1], "tower_elevation": x[2]}))
        return [east - seen[0], north - seen[1], up - seen[2]]

    low, high = np.log(C_A_RANGE)
    # Start turned towards the track's apogee and tilted off a vertical rail, where the azimuth would
    # not yet move anything.
    east, north, _ = _apogee_point(flown({}))
    turn = math.remainder(math.atan2(seen[0], seen[1]) - math.atan2(east, north), 2 * math.pi)
    start = [0.0, turn, min(0.0, MAX_ELEVATION - elevation - START_TILT)]
    def jacobian(x):
        # Forward differences of absolute steps: scipy's relative ones vanish at x = 0, and a step
        # of 1e-8 measures the integrator's tolerance, not the flight.
        f0 = np.array(residual(x))
        return np.column_stack([(np.array(residual(x + h * e)) - f0) / h for h, e in zip(STEPS, np.eye(3))])

    fit = least_squares(residual, start, jac=jacobian, bounds=([low, -2 * math.pi, -elevation + 0.05],
                                                               [high, 2 * math.pi, MAX_ELEVATION - elevation]),
                        x_scale=[0.1, 1.0, 0.05], xtol=1e-8)
    return {"c_a": float(math.exp(fit.x[0])), "tower_azimuth": float(fit.x[1]), "tower_elevation": float(fit.x[2]),
            "apogee_track_east_m": seen[0], "apogee_track_north_m": seen[1],
            "apogee_fit_residual_m": float(np.linalg.norm(fit.fun))}


def calibrate_fleet(flights: Sequence[FleetFlight], progress: Callable[[str], None] | None = None) -> list[dict]:
    """calibrate_flight of every flight with a rocket description and a log."""
    rows = []
    for flight in flights:
        if flight.rocket is None or flight.log is None:
            continue
        if progress:
            progress(flight.name)
        rows.append(calibrate_flight(flight))
    return rows



