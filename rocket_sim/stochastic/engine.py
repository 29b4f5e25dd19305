"""Many flights at once: the flight program of rocket_sim.flight.program run for every flight of a
chunk in parallel threads (numba prange), each flight with its own noise, wind and adaptive steps, so
none waits for another. The kernel is the one a single flight runs; only the record is left out.
"""
from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numba
import numpy as np
from numba import njit, prange

from rocket_sim.core import quaternion as quat
from rocket_sim.core.rocket import FlightConfig, enu_direction
from rocket_sim.core.rocket_model import (
    FREE,
    MODE,
    RAIL,
    STATE_SIZE,
    XI_ORDER,
    apply_draw,
    kinematics,
    rebase,
    state,
)
from rocket_sim.flight import program as prog
from rocket_sim.flight.blocks import Flight, initial_state
from rocket_sim.flight.phases import Program
from rocket_sim.stochastic.sampling import FlightDraw

BODY_FIELDS = ("status", "landing_east_m", "landing_north_m", "flight_time_s", "apogee_m", "apogee_east_m",
               "apogee_north_m", "time_to_apogee_s", "tower_clear_speed_mps", "steps")
"""One row per flight and body. status: rocket_sim.flight.program's S_* (0 landed; the others say why
the flight failed)."""
LOG_ROWS = 64


@njit(cache=True)
def _outcome(out, status, t, y, log_e, log_t, log_y, n_log, cfg, floats, headers, steps):
    out[0] = status
    out[9] = steps
    for k in range(min(n_log, log_e.size)):
        if log_e[k] == prog.APOGEE:
            out[4], out[5], out[6], out[7] = log_y[k, 2], log_y[k, 0], log_y[k, 1], log_t[k]
        elif log_e[k] == prog.TOWER_CLEAR:
            v, _ = kinematics(log_t[k], log_y[k], cfg, floats, headers)
            out[8] = np.sqrt(np.sum(v * v))
    if status == prog.S_LANDED:
        out[1], out[2], out[3] = y[0], y[1], t


@njit(cache=True)
def _fly_body(pi, pf, first, t0, y0, cfgs, floats, headers, thermo, wind, failed, xi_cd, rtol, atol, max_step, t_max,
              max_altitude, max_steps, out):
    no_t, no_y, no_p = np.zeros(0), np.zeros((0, STATE_SIZE)), np.zeros(0, dtype=np.int64)
    log_e, log_p = np.zeros(LOG_ROWS, dtype=np.int64), np.zeros(LOG_ROWS, dtype=np.int64)
    log_t, log_y = np.zeros(LOG_ROWS), np.zeros((LOG_ROWS, STATE_SIZE))
    status, t, y, _, n_log, steps, _ = prog.run_program(pi, pf, first, t0, y0, cfgs, floats, headers, thermo, wind,
                                                        failed, xi_cd, rtol, atol, max_step, t_max, max_altitude,
                                                        max_steps, no_t, no_y, no_p, log_e, log_p, log_t, log_y)
    cfg = cfgs[pi[first, prog.P_CFG]].copy()
    cfg[MODE] = RAIL if pi[first, prog.P_MODE] == RAIL else FREE
    _outcome(out, status, t, y, log_e, log_t, log_y, n_log, cfg, floats, headers, steps)
    return status, t, y


@njit(cache=True, parallel=True, nogil=True)
def fly_many(pi, pf, firsts, cfgs, floats, headers, thermo, wind_z, winds, xi, eta, xi_cd, rails, failed, rtol, atol,
             max_step, t_max, max_altitude, max_steps, start, out):
    """Fly N flights of one program: firsts (1,) for one body, (3,) for a two-stage flight (complete
    rocket, upper stage, booster); cfgs (C, CFG_SIZE) nominal; per flight: winds (N, W, 3) on wind_z
    (W,) m MSL, xi (N, 7) factors in XI_ORDER, eta (N,) cant offsets, xi_cd (N,), rails (N, 3) tower
    directions, failed (N, 2) deployment failures (body 1 and 2). ``start`` (K, 14): K = 0 for flights
    from the pad, else K = N air starts' time, position, quaternion, velocity and angular velocity (ENU),
    each flight's momenta from its own mass and inertia. Outcomes go to out (N, bodies,
    len(BODY_FIELDS)), NaN where a flight did not get there."""
    n = winds.shape[0]
    for i in prange(n):
        mine = cfgs.copy()
        for c in range(mine.shape[0]):
            apply_draw(mine[c], xi[i], eta[i], rails[i])
        wind = np.empty((wind_z.size, 4))
        wind[:, 0] = wind_z
        wind[:, 1:] = winds[i]
        if start.shape[0] == 0:
            t0, zero = 0.0, np.zeros(3)
            y0 = state(0.0, zero, quat.from_vertical(rails[i, 0], rails[i, 1], rails[i, 2]), zero, zero, mine[0],
                       floats, headers)
        else:
            free = mine[0].copy()
            free[MODE] = FREE
            row = start[i]
            t0 = row[0]
            y0 = state(t0, row[1:4].copy(), row[4:8].copy(), row[8:11].copy(), row[11:14].copy(), free, floats, headers)
        status, t, y = _fly_body(pi, pf, firsts[0], t0, y0, mine, floats, headers, thermo, wind, failed[i, 0],
                                 xi_cd[i], rtol, atol, max_step, t_max, max_altitude, max_steps, out[i, 0])
        if firsts.size == 1 or status != prog.S_HANDOFF:
            continue
        for body in range(2):
            y_stage = rebase(t, y, mine[0], mine[1 + body], floats, headers)
            # The upper stage's row keeps the complete rocket's tower clearance.
            _fly_body(pi, pf, firsts[1 + body], t, y_stage, mine, floats, headers, thermo, wind, failed[i, body],
                      xi_cd[i], rtol, atol, max_step, t_max, max_altitude, max_steps, out[i, body])


SLICE_S = 0.2
"""Wall time a slice of flights is sized to: between slices progress is reported and a stop obeyed."""


def run_flights(config: FlightConfig, program: Program, firsts: Sequence[str], flight: Flight,
                draws: Sequence[FlightDraw], wind_z: np.ndarray, winds: np.ndarray,
                should_stop: Callable[[], bool] | None = None,
                progress: Callable[[int], None] | None = None,
                starts: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(outcomes (N, bodies, len(BODY_FIELDS)), done (N,) bool) of ``draws`` (FlightDraw) flown with the
    packed nominal ``flight`` (rocket_sim.flight.blocks.Flight) in winds (N, W, 3) on wind_z. The
    flights go to the engine in slices of about SLICE_S of work (it holds no GIL meanwhile); after
    each, ``progress(flights done)`` is called and, when ``should_stop()`` is True, the rest is left.
    ``starts`` (N, 14): each flight's own air start (fly_many's rows), for a description with
    launch.initial; without it every flight starts where launch.initial says."""
    start_state = np.zeros((0, 14))
    if starts is not None:
        if config.initial is None:
            raise ValueError("air starts for a flight from the pad: the description needs launch.initial")
        start_state = np.ascontiguousarray(starts, dtype=float).reshape(len(draws), 14)
    elif config.initial is not None:
        t0, y0 = initial_state(flight, config.initial)
        free = flight.cfgs[0].copy()
        free[MODE] = FREE
        v, w = kinematics(t0, y0, free, flight.floats, flight.headers)
        start_state = np.repeat(np.r_[t0, y0[0:7], v, w].reshape(1, 14), len(draws), axis=0)
    pi, pf = program.arrays()
    n = len(draws)
    two_stage = len(firsts) == 3
    first = np.array([program.index(k) for k in firsts], dtype=np.int64)
    values = [d.values for d in draws]
    xi = np.array([[v[name] for name in XI_ORDER] for v in values]).reshape(n, len(XI_ORDER))
    eta = np.array([v["eta"] for v in values])
    xi_cd = np.array([v["c_d"] for v in values])
    tower = config.tower
    elevation = tower.elevation + np.array([v["tower_elevation"] for v in values])
    azimuth = tower.azimuth + np.array([v["tower_azimuth"] for v in values])
    rails = enu_direction(elevation, azimuth).reshape(n, 3)
    failed = np.array([d.stage_failed if two_stage else (d.failed, False) for d in draws], dtype=np.bool_).reshape(n, 2)
    out = np.full((n, 2 if two_stage else 1, len(BODY_FIELDS)), np.nan)
    winds = np.ascontiguousarray(winds, dtype=float)
    wind_z = np.asarray(wind_z, float)
    integ = config.integration
    done = np.zeros(n, dtype=bool)
    # Flights take from a few hundred to thousands of steps: threads take them a few at a time, so
    # none idles while another finishes a long one.
    numba.set_parallel_chunksize(2)
    start, size = 0, 8 * numba.get_num_threads()
    while start < n:
        if should_stop is not None and should_stop():
            break
        end = min(n, start + size)
        t0 = time.perf_counter()
        fly_many(pi, pf, first, flight.cfgs, flight.floats, flight.headers, flight.air.thermo, wind_z, winds[start:end],
                 xi[start:end], eta[start:end], xi_cd[start:end], rails[start:end], failed[start:end], integ.rtol,
                 integ.atol, integ.max_step, integ.max_time, integ.max_altitude, integ.max_steps,
                 start_state[start:end], out[start:end])
        done[start:end] = True
        elapsed = time.perf_counter() - t0
        if progress is not None:
            progress(end)
        start = end
        size = max(1, min(4 * size, int(size * SLICE_S / max(elapsed, 1e-6))))
    numba.set_parallel_chunksize(0)
    return out, done
