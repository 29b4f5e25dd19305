"""A flight as a program of phases (the paper's blocks, Figures 2-8), run by compiled code.

A phase is a stretch of flight under one model (on the tower, free flight in six degrees of freedom,
under a parachute in three) with the events armed in it and the phase each leads to. The program is
built in Python from the description (rocket_sim.flight.phases); ``run_program`` (numba) interprets
it: one flight, phase after phase, with the one RKF45 of rocket_sim.core.rkf45. The single-flight engine calls it for one
body with its history recorded; the Monte Carlo engine calls it for many flights in parallel threads.

Entering a phase opens its parachute (the rocket's mass at that time under the parachute's C_D A),
sets its deadline, and passes at once through a deployment altitude already below the rocket or a
time already past, as the paper's decision blocks do.
"""
import math
from collections import namedtuple

import numpy as np
from numba import njit, types
from numba.extending import overload

from rocket_sim.core import rkf45
from rocket_sim.core.rkf45 import BUDGET, T_END, UNDERFLOW, integrate, work_arrays
from rocket_sim.core.rocket_model import (
    A_MASS,
    A_RAIL_FORCE,
    CFG_SIZE,
    CHUTE,
    CHUTE_CDA,
    CHUTE_CDA0,
    CHUTE_LAG,
    CHUTE_MASS,
    CHUTE_SLOTS,
    CHUTE_T0,
    DEVICE_CDA,
    IGNITION,
    MODE,
    RAIL,
    RAIL_X,
    RAIL_Y,
    RAIL_Z,
    STATE_SIZE,
    T_THRUST,
    chute_cda,
    derivative,
    kinematics,
    mass_properties,
)
from rocket_sim.core.tables import HEADER

LIFTOFF, TOWER_CLEAR, TIME, APOGEE, GROUND, ALTITUDE, CEILING, DESCENT, N_EVENTS = range(9)
DEPLOY = N_EVENTS
"""Kinds of logged events; DEPLOY is logged on entering a phase that opens a parachute. DESCENT: the
body falls faster than a rate."""
DIRECTION = np.array([1, 1, 1, -1, -1, -1, 1, 1], dtype=np.int64)
TERMINAL = np.array([False, True, True, True, True, True, True, True])
SLOTS_CARRIED = np.array(CHUTE_SLOTS, dtype=np.int64)
NOT_ARMED, LANDED, FAILED, HANDOFF = -100, -1, -2, -3
"""Where an event leads besides a phase: not armed; the body is down; the flight has failed (left the
models: the atmosphere ends); the body hands over to its stages."""
(S_LANDED, S_CEILING, S_TIME_LIMIT, S_STEP_BUDGET, S_UNDERFLOW, S_HANDOFF) = range(6)
STATUS_NAMES = ("landed", "altitude_limit", "time_limit", "step_budget", "step_size_underflow", "handoff")
"""How a program ends."""
P_MODE, P_CFG, P_FAILED_NEXT, P_NEXT = 0, 1, 2, 3
PI_SIZE = P_NEXT + N_EVENTS
(F_ABS_TIME, F_WAIT, F_ALTITUDE, F_DEPLOY_CDA, F_TOWER_LENGTH, F_INFLATION, F_DESCENT, F_DEVICE_CDA, F_BODY_CDA,
 PF_SIZE) = range(10)
E_DEADLINE, E_ALTITUDE, E_TOWER_LENGTH, E_MAX_ALTITUDE, E_DESCENT, ED_SIZE = range(6)


FlightModel = namedtuple("FlightModel", ["cfg", "floats", "headers", "thermo", "wind", "aux", "event_data", "dy"])
"""What the integrator integrates in a phase: the configuration in its mode (cfg), its tables, the air,
scratch for the derivative's outputs, the armed events' parameters (E_* slots), and scratch for a
derivative the events take themselves (on the tower)."""


def _is_flight(model):
    return isinstance(model, types.BaseNamedTuple) and model.instance_class is FlightModel


@overload(rkf45.rhs)
def _flight_rhs(model, t, y, dy):
    if _is_flight(model):
        def impl(model, t, y, dy):
            derivative(t, y, model.cfg, model.floats, model.headers, model.thermo, model.wind, dy, model.aux)
        return impl


@overload(rkf45.events)
def _flight_events(model, t, y, g):
    if _is_flight(model):
        def impl(model, t, y, g):
            flight_events(model, t, y, g)
        return impl


@overload(rkf45.project)
def _flight_project(model, y):
    if _is_flight(model):
        def impl(model, y):
            unit_quaternion(y)
        return impl


@overload(rkf45.breakpoint)
def _flight_breakpoint(model, t):
    if _is_flight(model):
        def impl(model, t):
            return thrust_corner(model.cfg, model.floats, model.headers, t)
        return impl


@njit(cache=True)
def thrust_corner(cfg, floats, headers, t):
    """The next sample time of the thrust curve after t (s): the thrust is linear between samples."""
    if int(cfg[MODE]) == CHUTE:
        # The end of a parachute's inflation: the drag's corner.
        end = cfg[CHUTE_T0] + cfg[CHUTE_LAG]
        return end if cfg[CHUTE_LAG] > 0.0 and t < end else np.inf
    h = int(cfg[T_THRUST]) * HEADER
    grid, n = headers[h + 7], headers[h + 4]
    tm = t - cfg[IGNITION]
    if tm >= floats[grid + n - 1]:
        return np.inf
    lo, hi = -1, n - 1  # floats[grid + hi] > tm
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if floats[grid + mid] > tm:
            hi = mid
        else:
            lo = mid
    # In flight time a sample may round onto t itself: then the corner is the next one.
    while hi < n and cfg[IGNITION] + floats[grid + hi] <= t:
        hi += 1
    return cfg[IGNITION] + floats[grid + hi] if hi < n else np.inf


@njit(cache=True)
def flight_events(model, t, y, g):
    cfg, event_data = model.cfg, model.event_data
    g[LIFTOFF] = 0.0
    if int(cfg[MODE]) == RAIL:
        derivative(t, y, cfg, model.floats, model.headers, model.thermo, model.wind, model.dy, model.aux)
        g[LIFTOFF] = model.aux[A_RAIL_FORCE]
    g[TOWER_CLEAR] = y[0] * cfg[RAIL_X] + y[1] * cfg[RAIL_Y] + y[2] * cfg[RAIL_Z] - event_data[E_TOWER_LENGTH]
    g[TIME] = t - event_data[E_DEADLINE]
    g[APOGEE] = y[9]
    g[GROUND] = y[2]
    g[ALTITUDE] = y[2] - event_data[E_ALTITUDE]
    g[CEILING] = y[2] - event_data[E_MAX_ALTITUDE]
    # Falling faster than the rate; the mass of the last derivative (constant once the motor is out).
    g[DESCENT] = -y[9] / (cfg[CHUTE_MASS] if int(cfg[MODE]) == CHUTE else model.aux[A_MASS]) - event_data[E_DESCENT]


@njit(cache=True)
def unit_quaternion(y):
    n = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6])
    for k in range(3, 7):
        y[k] /= n


@njit(cache=True)
def open_cda(canopy_cda, xi_cd, body_cda):
    """C_D A (m^2) under an open parachute: its canopy's, scaled by the flight's noise factor, and the
    airframe's hanging below it (rocket_sim.aero.descent), which the canopy's noise leaves alone."""
    return canopy_cda * xi_cd + body_cda


CONTINUE = -1
"""Of _enter and _after: no outcome yet, the flight goes on."""


@njit(cache=True, inline="always")  # a part of its caller, split for reading: no call in the loop
def _enter(p, t, y, cfg, cfgs, pi, pf, failed, xi_cd, floats, headers, thermo, wind, dy, aux, log_e, log_p, log_t,
           log_y, n_log):
    """Enter phase ``p`` at (t, y): its configuration, the parachute open (and inflating) carried over, a
    canopy deployed; then the transitions already true on entry. Returns (phase, outcome, n_log,
    deadline): ``phase`` another one to enter instead, or ``p`` itself to integrate; ``outcome`` an S_*
    that ends the flight here, else CONTINUE."""
    opened = chute_cda(cfg, t) if int(cfg[MODE]) == CHUTE else 0.0
    carried = cfg[SLOTS_CARRIED]
    cfg[:] = cfgs[pi[p, P_CFG]]
    cfg[MODE] = pi[p, P_MODE]
    cfg[SLOTS_CARRIED] = carried
    cfg[DEVICE_CDA] = pf[p, F_DEVICE_CDA]
    if pf[p, F_DEPLOY_CDA] > 0 and failed and pi[p, P_FAILED_NEXT] != NOT_ARMED:
        return pi[p, P_FAILED_NEXT], CONTINUE, n_log, 0.0
    if pf[p, F_DEPLOY_CDA] > 0:
        cfg[CHUTE_MASS] = mass_properties(cfg, floats, headers, t - cfg[IGNITION])[0]
        cfg[CHUTE_CDA] = open_cda(pf[p, F_DEPLOY_CDA], xi_cd, pf[p, F_BODY_CDA])
        cfg[CHUTE_CDA0], cfg[CHUTE_T0], cfg[CHUTE_LAG] = opened, t, pf[p, F_INFLATION]
        n_log = _log(log_e, log_p, log_t, log_y, n_log, DEPLOY, p, t, y)
    deadline = pf[p, F_ABS_TIME] if np.isfinite(pf[p, F_ABS_TIME]) else t + pf[p, F_WAIT]
    nxt = pi[p, P_NEXT:]
    if nxt[ALTITUDE] != NOT_ARMED and y[2] <= pf[p, F_ALTITUDE]:
        return nxt[ALTITUDE], CONTINUE, n_log, deadline
    if nxt[DESCENT] != NOT_ARMED and -kinematics(t, y, cfg, floats, headers)[0][2] >= pf[p, F_DESCENT]:
        return nxt[DESCENT], CONTINUE, n_log, deadline
    if nxt[TIME] != NOT_ARMED and t >= deadline:
        if nxt[TIME] == HANDOFF:
            return p, S_HANDOFF, n_log, deadline
        return nxt[TIME], CONTINUE, n_log, deadline
    if nxt[APOGEE] != NOT_ARMED and cfg[MODE] != CHUTE and y[9] <= 0.0 and _not_rising(t, y, cfg, floats, headers,
                                                                                   thermo, wind, dy, aux):
        n_log = _log(log_e, log_p, log_t, log_y, n_log, APOGEE, p, t, y)
        target = pi[p, P_FAILED_NEXT] if failed and pi[p, P_FAILED_NEXT] != NOT_ARMED else nxt[APOGEE]
        return target, CONTINUE, n_log, deadline
    if nxt[LIFTOFF] != NOT_ARMED:
        derivative(t, y, cfg, floats, headers, thermo, wind, dy, aux)
        if aux[A_RAIL_FORCE] > 0:
            n_log = _log(log_e, log_p, log_t, log_y, n_log, LIFTOFF, p, t, y)
            if pf[p, F_TOWER_LENGTH] <= 0:
                return nxt[LIFTOFF], CONTINUE, n_log, deadline
    return p, CONTINUE, n_log, deadline


@njit(cache=True, inline="always")  # a part of its caller, split for reading: no call in the loop
def _after(status, p, pi, failed):
    """(next phase, outcome) once phase ``p``'s integration ended with ``status`` (an event, or why it
    stopped): the phase the event leads to, or the S_* that ends the flight (outcome CONTINUE if none)."""
    if status == T_END:
        return p, S_TIME_LIMIT
    if status == BUDGET:
        return p, S_STEP_BUDGET
    if status == UNDERFLOW:
        return p, S_UNDERFLOW
    target = pi[p, P_NEXT + status]
    if status == APOGEE and failed and pi[p, P_FAILED_NEXT] != NOT_ARMED:
        target = pi[p, P_FAILED_NEXT]
    if target == LANDED:
        return p, S_LANDED
    if target == HANDOFF:
        return p, S_HANDOFF
    if target == FAILED:
        return p, S_CEILING  # only the ceiling leads to FAILED
    return target, CONTINUE


C_PHASE, C_ENTERED, C_DEADLINE, C_STEP, C_EXTRA_CDA, C_SIZE = range(6)
"""Slots of a carry (rocket_sim.flight.program.advance): the phase flown, whether it has been entered
(its canopy opened, its deadline set), that deadline (s), the last step size (s), and a drag area (m^2)
added to every phase's devices (commanded air brakes)."""


@njit(cache=True)
def run_program(pi, pf, first, t0, y0, cfgs, floats, headers, thermo, wind, failed, xi_cd, rtol, atol, max_step,
                t_max, max_altitude, max_steps, hist_t, hist_y, hist_p, log_e, log_p, log_t, log_y):
    """Fly a body's program from phase ``first`` at (t0, y0). ``cfgs`` (C, CFG_SIZE): the body's
    configurations, noise applied; ``failed``: its parachutes fail (APOGEE leads to the ballistic
    phase); ``xi_cd`` scales every parachute's canopy C_D A. History rows (t, y, phase) and logged events
    (kind, phase, t, y) are written while there is room and counted beyond it.

    Returns (status, t, y, n_hist, n_log, steps, derivative evaluations).
    """
    carry = np.zeros(C_SIZE)
    carry[C_PHASE] = first
    cfg = cfgs[pi[first, P_CFG]].copy()
    return advance(pi, pf, carry, cfg, t0, y0, cfgs, floats, headers, thermo, wind, failed, xi_cd, rtol, atol, max_step,
                   t_max, max_altitude, max_steps, hist_t, hist_y, hist_p, log_e, log_p, log_t, log_y)


@njit(cache=True)
def advance(pi, pf, carry, cfg, t0, y0, cfgs, floats, headers, thermo, wind, failed, xi_cd, rtol, atol, max_step,
            t_max, max_altitude, max_steps, hist_t, hist_y, hist_p, log_e, log_p, log_t, log_y):
    """run_program from where the last call left off, to ``t_max``: ``carry`` (C_SIZE) and ``cfg``
    (CFG_SIZE, the phase's configuration with its canopy as it opens) are that flight's, updated here,
    so that a flight flown in stretches (one control period at a time) is the flight flown at once. A
    carry whose phase is not yet entered (C_ENTERED 0: a new flight, or a canopy commanded open) enters
    it at (t0, y0). Returns as run_program; a stretch that ends at ``t_max`` returns S_TIME_LIMIT."""
    p = int(carry[C_PHASE])
    t, y = t0, y0.copy()
    aux = np.zeros(64)
    dy = np.zeros(STATE_SIZE)
    event_data = np.zeros(ED_SIZE)
    event_data[E_MAX_ALTITUDE] = max_altitude
    model = FlightModel(cfg, floats, headers, thermo, wind, aux, event_data, dy)
    work = work_arrays(STATE_SIZE, N_EVENTS)
    direction = np.empty(N_EVENTS, dtype=np.int64)
    terminal = TERMINAL.copy()
    n_hist = n_log = steps = nfev = 0
    h = carry[C_STEP]
    while True:
        if carry[C_ENTERED] == 0.0:
            entered, outcome, n_log, deadline = _enter(p, t, y, cfg, cfgs, pi, pf, failed, xi_cd, floats, headers,
                                                       thermo, wind, dy, aux, log_e, log_p, log_t, log_y, n_log)
            carry[C_PHASE] = entered
            if outcome != CONTINUE:
                return outcome, t, y, n_hist, n_log, steps, nfev
            if entered != p:
                p = entered
                continue
            cfg[DEVICE_CDA] += carry[C_EXTRA_CDA]
            carry[C_ENTERED], carry[C_DEADLINE] = 1.0, deadline
        nxt = pi[p, P_NEXT:]
        event_data[E_DEADLINE], event_data[E_ALTITUDE] = carry[C_DEADLINE], pf[p, F_ALTITUDE]
        event_data[E_DESCENT] = pf[p, F_DESCENT]
        event_data[E_TOWER_LENGTH] = pf[p, F_TOWER_LENGTH]
        for e in range(N_EVENTS):
            direction[e] = DIRECTION[e] if nxt[e] != NOT_ARMED else 2
        # Lifting off ends the phase on a pad without tower; on a tower it is only recorded.
        terminal[LIFTOFF] = pf[p, F_TOWER_LENGTH] <= 0
        if n_hist < hist_t.size:
            hist_t[n_hist], hist_p[n_hist] = t, p
            hist_y[n_hist, :] = y
        n_hist += 1
        first_row, first_log = n_hist, n_log
        status, t, y, h, n_hist, n_log, taken, evaluations = integrate(
            model, t, y, t_max, h, rtol, atol, max_step, max_steps - steps, direction, terminal, work, hist_t, hist_y,
            n_hist, log_e, log_t, log_y, n_log)
        carry[C_STEP] = h
        steps += taken
        nfev += evaluations
        for k in range(first_row, min(n_hist, hist_p.size)):
            hist_p[k] = p
        for k in range(first_log, min(n_log, log_p.size)):
            log_p[k] = p
        nxt_p, outcome = _after(status, p, pi, failed)
        if nxt_p != p:
            p = nxt_p
            carry[C_PHASE], carry[C_ENTERED] = p, 0.0
        if outcome != CONTINUE:
            return outcome, t, y, n_hist, n_log, steps, nfev


@njit(cache=True)
def _not_rising(t, y, cfg, floats, headers, thermo, wind, dy, aux):
    """A body at or past its apogee: moving down, or at rest and not pushed up (a rocket that has just
    lifted off the pad is at rest and rising)."""
    if y[9] < 0.0:
        return True
    derivative(t, y, cfg, floats, headers, thermo, wind, dy, aux)
    return dy[9] <= 0.0


@njit(cache=True)
def _log(log_e, log_p, log_t, log_y, n, kind, p, t, y):
    if n < log_e.size:
        log_e[n], log_p[n], log_t[n] = kind, p, t
        log_y[n, :] = y
    return n + 1


__all__ = ["CFG_SIZE", "FlightModel", "advance", "run_program"]
