"""A flight as a program of phases (the paper's blocks, Figures 2-8), run by compiled code.

A phase is a stretch of flight under one model (on the tower, free flight in six degrees of freedom,
under a parachute in three) with the events armed in it and the phase each leads to. The program is
built here in Python from the description; ``run_program`` (numba) interprets it: one flight, phase
after phase, with the one RKF45 of rocket_sim.core.rkf45. The single-flight engine calls it for one
body with its history recorded; the Monte Carlo engine calls it for many flights in parallel threads.

Entering a phase opens its parachute (the rocket's mass at that time under the parachute's C_D A),
sets its deadline, and passes at once through a deployment altitude already below the rocket or a
time already past, as the paper's decision blocks do.
"""
import math
from collections import namedtuple
from dataclasses import dataclass, field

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
    FREE,
    IGNITION,
    MODE,
    RAIL,
    RAIL_X,
    RAIL_Y,
    RAIL_Z,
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
models, or reached apogee before its staging); the body hands over to its stages."""
(S_LANDED, S_CEILING, S_TIME_LIMIT, S_STEP_BUDGET, S_UNDERFLOW, S_HANDOFF, S_EARLY_APOGEE) = range(7)
STATUS_NAMES = ("landed", "altitude_limit", "time_limit", "step_budget", "step_size_underflow", "handoff",
                "apogee_before_separation")
"""How a program ends."""
P_MODE, P_CFG, P_FAILED_NEXT, P_NEXT = 0, 1, 2, 3
PI_SIZE = P_NEXT + N_EVENTS
F_ABS_TIME, F_WAIT, F_ALTITUDE, F_DEPLOY_CDA, F_TOWER_LENGTH, F_INFLATION, F_DESCENT, F_DEVICE_CDA, PF_SIZE = range(9)
E_DEADLINE, E_ALTITUDE, E_TOWER_LENGTH, E_MAX_ALTITUDE, E_DESCENT, ED_SIZE = range(6)


@dataclass
class Phase:
    """One phase: ``mode`` RAIL, FREE or CHUTE of configuration ``cfg``; ``events`` maps an armed event
    kind to the phase name (or LANDED, FAILED, HANDOFF) it leads to; names of its time, altitude and
    deployment events for the record."""
    name: str
    mode: int
    cfg: int
    events: dict
    abs_time: float = math.nan
    wait: float = 0.0
    altitude: float = math.nan
    deploy_cda: float = 0.0
    tower_length: float = 0.0
    inflation: float = 0.0
    descent_rate: float = math.nan
    device_cda: float = 0.0
    time_event: str = ""
    altitude_event: str = ""
    deploy_name: str = ""
    failed_next: str = None
    key: str = None

    def __post_init__(self):
        self.key = self.key or self.name


@dataclass
class Program:
    """Phases (the first is where a body starts) as arrays for the kernel, and their names."""
    phases: list = field(default_factory=list)

    def add(self, phase):
        self.phases.append(phase)
        return phase.key

    def arrays(self):
        index = {p.key: k for k, p in enumerate(self.phases)}

        def target(name):
            return name if isinstance(name, int) else index[name]

        pi = np.full((len(self.phases), PI_SIZE), NOT_ARMED, dtype=np.int64)
        pf = np.zeros((len(self.phases), PF_SIZE))
        for k, p in enumerate(self.phases):
            pi[k, P_MODE], pi[k, P_CFG] = p.mode, p.cfg
            pi[k, P_FAILED_NEXT] = NOT_ARMED if p.failed_next is None else target(p.failed_next)
            for kind, nxt in p.events.items():
                pi[k, P_NEXT + kind] = target(nxt)
            pf[k] = (p.abs_time, p.wait, p.altitude, p.deploy_cda, p.tower_length, p.inflation, p.descent_rate,
                     p.device_cda)
        return pi, pf

    def index(self, key):
        return next(k for k, p in enumerate(self.phases) if p.key == key)

    def event_name(self, kind, phase):
        p = self.phases[phase]
        return {LIFTOFF: "liftoff", TOWER_CLEAR: "tower_clear", TIME: p.time_event, APOGEE: "apogee",
                GROUND: "landed", ALTITUDE: p.altitude_event, CEILING: "altitude_limit", DESCENT: p.altitude_event,
                DEPLOY: p.deploy_name}[kind]


def descent_plan(recovery, failed=False, burnout_time=math.inf):
    """The steps of the recovery (Table 5): ("fall_to", altitude, name) until a deployment altitude,
    ("until", flight time, name) until a time trigger (``burnout_time``: the motor's, for triggers
    after burnout), ("descend", rate, name) until falling faster than a rate (m/s), ("wait", seconds,
    name) for a deployment delay, ("deploy", Parachute). A failed
    deployment has no steps: ballistic to the ground."""
    steps = []
    for chute in () if failed else recovery.parachutes:
        if chute.deploy_altitude is not None:
            steps.append(("fall_to", chute.deploy_altitude, f"{chute.name}_trigger"))
        elif chute.descent_rate is not None:
            steps.append(("descend", chute.descent_rate, f"{chute.name}_trigger"))
        elif chute.trigger_time(burnout_time) is not None:
            steps.append(("until", chute.trigger_time(burnout_time), f"{chute.name}_trigger"))
        if chute.delay > 0:
            steps.append(("wait", chute.delay, f"{chute.name}_delay"))
        steps.append(("deploy", chute, chute.name))
    return steps


def add_body(program, prefix, rocket, cfg, tower_length=0.0, until=None, max_altitude=math.inf, on_pad=False):
    """The phases of one body from its start to the ground, or to the staging ``until`` = (event name,
    time); returns the key of its first phase. A body ``on_pad`` starts on its tower (``tower_length``
    m, 0 for none: the pad alone); a stage starts in flight."""
    key = lambda name: f"{prefix}{name}"  # noqa: E731
    ceiling = {CEILING: FAILED} if math.isfinite(max_altitude) else {}
    # The descent: under each parachute in turn, or ballistic (six degrees of freedom) if deployment failed.
    program.add(Phase("ballistic", FREE, cfg, {GROUND: LANDED}, key=key("ballistic")))
    descent = []
    mode, name, deploy = FREE, "ballistic", None
    for kind, value, event in descent_plan(rocket.recovery, burnout_time=rocket.burnout_time):
        if kind == "deploy":
            mode, name, deploy = CHUTE, value.name, value
            continue
        phase = Phase(name, mode, cfg, {GROUND: LANDED}, key=key(f"descent{len(descent)}"))
        if kind == "fall_to":
            phase.events[ALTITUDE], phase.altitude, phase.altitude_event = None, value, event
        elif kind == "until":
            phase.events[TIME], phase.abs_time, phase.time_event = None, value, event
        elif kind == "descend":
            phase.events[DESCENT], phase.descent_rate, phase.altitude_event = None, value, event
        else:
            phase.events[TIME], phase.wait, phase.time_event = None, value, event
        descent.append((phase, deploy))
        deploy = None
    descent.append((Phase(name, mode, cfg, {GROUND: LANDED}, key=key(f"descent{len(descent)}")), deploy))
    for k, (phase, chute) in enumerate(descent):
        if chute is not None:
            phase.deploy_cda, phase.deploy_name, phase.inflation = chute.c_d * chute.area, chute.name, chute.inflation
        for kind in (ALTITUDE, TIME, DESCENT):
            if kind in phase.events:
                phase.events[kind] = descent[k + 1][0].key
        program.add(phase)
    first_descent = descent[0][0].key
    # The climb, split at ignition, burnout and the staging so that no step straddles a discontinuity,
    # and at a time-triggered first deployment, which may come before apogee.
    stops = [("ignition", rocket.ignition_time, None), ("burnout", rocket.burnout_time, None)]
    windows = [(d, *d.window(rocket.burnout_time)) for d in rocket.drag_devices]
    for device, opens, closes in windows:
        stops += [(f"{device.name}_open", opens, None)] + ([(f"{device.name}_close", closes, None)]
                                                           if math.isfinite(closes) else [])
    opening = None if until else _opening_on_the_way_up(program, key, cfg, rocket, descent, ceiling)
    stops = sorted(stops + ([opening] if opening else []), key=lambda stop: stop[1])
    stops = [s for s in stops if until is None or s[1] < until[1]] + ([(*until, HANDOFF)] if until else [])
    apogee = FAILED if until else first_descent
    climb, since = [], -math.inf
    for k, (event, t_stop, target) in enumerate(stops):
        phase_name = "powered" if rocket.ignition_time <= since < rocket.burnout_time or event == "burnout" else "coast"
        climb.append(Phase(phase_name, FREE, cfg, {TIME: target, APOGEE: apogee, **ceiling}, abs_time=t_stop,
                           time_event=event, failed_next=None if until else key("ballistic"), key=key(f"climb{k}"),
                           device_cda=_devices_open(windows, since, t_stop)))
        since = t_stop
        if target is not None:
            break  # the parachute has opened: the climb goes on under it
    if until is None and opening is None:
        climb.append(Phase("coast", FREE, cfg, {APOGEE: apogee, **ceiling}, failed_next=key("ballistic"),
                           key=key(f"climb{len(climb)}"), device_cda=_devices_open(windows, since, math.inf)))
    for k, phase in enumerate(climb):
        if TIME in phase.events and phase.events[TIME] is None:
            phase.events[TIME] = climb[k + 1].key
        program.add(phase)
    first = climb[0].key
    if tower_length > 0:
        first = program.add(Phase("tower", RAIL, cfg, {LIFTOFF: first, TOWER_CLEAR: first},
                                  tower_length=tower_length, key=key("tower")))  # liftoff: recorded only
    elif on_pad:
        # No tower: the pad holds the rocket until the thrust lifts it, then it flies free.
        first = program.add(Phase("pad", RAIL, cfg, {LIFTOFF: first}, key=key("pad")))
    return first


def _devices_open(windows, start, end):
    """The drag area (m^2) of the devices open over the climb's stretch from ``start`` to ``end`` (s)."""
    return sum(device.cda for device, opens, closes in windows if opens <= start and end <= closes)


def _opening_on_the_way_up(program, key, cfg, rocket, descent, ceiling):
    """For a first parachute opened at a flight time: the climb's stop there, (event name, time, the
    phase opening it). That phase (a failed parachute leaves the rocket coasting instead) logs the
    apogee under the parachute and goes on as the descent's phase under it would; a relative delay of
    the next parachute counts from the opening."""
    chutes = rocket.recovery.parachutes
    when = chutes[0].trigger_time(rocket.burnout_time) if chutes else None
    if when is None:
        return None
    at = when + chutes[0].delay
    under = next(phase for phase, chute in descent if chute is chutes[0])
    deadline = dict(abs_time=at + under.wait if TIME in under.events and not math.isfinite(under.abs_time)
                    else under.abs_time, time_event=under.time_event)
    after_apogee = program.add(Phase(under.name, CHUTE, cfg, dict(under.events), altitude=under.altitude,
                                     descent_rate=under.descent_rate,
                                     altitude_event=under.altitude_event, key=f"{under.key}:after_apogee", **deadline))
    # The next parachute's altitude and descent-rate triggers are for the way down: armed after the apogee.
    rising = {k: v for k, v in under.events.items() if k not in (ALTITUDE, DESCENT)}
    unopened = program.add(Phase("coast", FREE, cfg, {APOGEE: key("ballistic"), **ceiling},
                                 key=f"{under.key}:failed"))
    opened = program.add(Phase(under.name, CHUTE, cfg, {**rising, APOGEE: after_apogee, **ceiling},
                               deploy_cda=chutes[0].c_d * chutes[0].area, deploy_name=chutes[0].name,
                               inflation=chutes[0].inflation, descent_rate=under.descent_rate,
                               failed_next=unopened, key=f"{under.key}:rising", **deadline))
    return (chutes[0].name + ("_delay" if chutes[0].delay > 0 else "_trigger")), at, opened


FlightModel = namedtuple("FlightModel", ["cfg", "floats", "headers", "thermo", "wind", "aux", "event_data"])
"""What the integrator integrates in a phase: the configuration in its mode (cfg), its tables, the air,
scratch for the derivative's outputs, and the armed events' parameters (E_* slots)."""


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
        dy = np.empty(13)
        derivative(t, y, cfg, model.floats, model.headers, model.thermo, model.wind, dy, model.aux)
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
def run_program(pi, pf, first, t0, y0, cfgs, floats, headers, thermo, wind, failed, xi_cd, rtol, atol, max_step,
                t_max, max_altitude, max_steps, hist_t, hist_y, hist_p, log_e, log_p, log_t, log_y):
    """Fly a body's program from phase ``first`` at (t0, y0). ``cfgs`` (C, CFG_SIZE): the body's
    configurations, noise applied; ``failed``: its parachutes fail (APOGEE leads to the ballistic
    phase); ``xi_cd`` scales every parachute's C_D A. History rows (t, y, phase) and logged events
    (kind, phase, t, y) are written while there is room and counted beyond it.

    Returns (status, t, y, n_hist, n_log, steps, derivative evaluations).
    """
    p = first
    t, y = t0, y0.copy()
    cfg = cfgs[pi[p, P_CFG]].copy()
    aux = np.zeros(64)
    dy = np.zeros(13)
    event_data = np.zeros(ED_SIZE)
    event_data[E_MAX_ALTITUDE] = max_altitude
    model = FlightModel(cfg, floats, headers, thermo, wind, aux, event_data)
    work = work_arrays(13, N_EVENTS)
    direction = np.empty(N_EVENTS, dtype=np.int64)
    terminal = TERMINAL.copy()
    n_hist = n_log = steps = nfev = 0
    h = 0.0
    while True:
        # Enter phase p, the parachute open (and inflating) carried over.
        opened = chute_cda(cfg, t) if int(cfg[MODE]) == CHUTE else 0.0
        carried = cfg[SLOTS_CARRIED]
        cfg[:] = cfgs[pi[p, P_CFG]]
        cfg[MODE] = pi[p, P_MODE]
        cfg[SLOTS_CARRIED] = carried
        cfg[DEVICE_CDA] = pf[p, F_DEVICE_CDA]
        if pf[p, F_DEPLOY_CDA] > 0 and failed and pi[p, P_FAILED_NEXT] != NOT_ARMED:
            p = pi[p, P_FAILED_NEXT]
            continue
        if pf[p, F_DEPLOY_CDA] > 0:
            cfg[CHUTE_MASS] = mass_properties(cfg, floats, headers, t - cfg[IGNITION])[0]
            cfg[CHUTE_CDA] = pf[p, F_DEPLOY_CDA] * xi_cd
            cfg[CHUTE_CDA0], cfg[CHUTE_T0], cfg[CHUTE_LAG] = opened, t, pf[p, F_INFLATION]
            n_log = _log(log_e, log_p, log_t, log_y, n_log, DEPLOY, p, t, y)
        deadline = pf[p, F_ABS_TIME] if np.isfinite(pf[p, F_ABS_TIME]) else t + pf[p, F_WAIT]
        nxt = pi[p, P_NEXT:]
        if nxt[ALTITUDE] != NOT_ARMED and y[2] <= pf[p, F_ALTITUDE]:
            p = nxt[ALTITUDE]
            continue
        if nxt[DESCENT] != NOT_ARMED and -kinematics(t, y, cfg, floats, headers)[0][2] >= pf[p, F_DESCENT]:
            p = nxt[DESCENT]
            continue
        if nxt[TIME] != NOT_ARMED and t >= deadline:
            if nxt[TIME] == HANDOFF:
                return S_HANDOFF, t, y, n_hist, n_log, steps, nfev
            p = nxt[TIME]
            continue
        if nxt[APOGEE] != NOT_ARMED and cfg[MODE] != CHUTE and y[9] <= 0.0 and _not_rising(t, y, cfg, floats, headers,
                                                                                       thermo, wind, dy, aux):
            n_log = _log(log_e, log_p, log_t, log_y, n_log, APOGEE, p, t, y)
            target = pi[p, P_FAILED_NEXT] if failed and pi[p, P_FAILED_NEXT] != NOT_ARMED else nxt[APOGEE]
            if target < 0:
                return S_EARLY_APOGEE, t, y, n_hist, n_log, steps, nfev
            p = target
            continue
        if nxt[LIFTOFF] != NOT_ARMED:
            derivative(t, y, cfg, floats, headers, thermo, wind, dy, aux)
            if aux[A_RAIL_FORCE] > 0:
                n_log = _log(log_e, log_p, log_t, log_y, n_log, LIFTOFF, p, t, y)
                if pf[p, F_TOWER_LENGTH] <= 0:
                    p = nxt[LIFTOFF]
                    continue
        event_data[E_DEADLINE], event_data[E_ALTITUDE] = deadline, pf[p, F_ALTITUDE]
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
        steps += taken
        nfev += evaluations
        for k in range(first_row, min(n_hist, hist_p.size)):
            hist_p[k] = p
        for k in range(first_log, min(n_log, log_p.size)):
            log_p[k] = p
        if status == T_END:
            return S_TIME_LIMIT, t, y, n_hist, n_log, steps, nfev
        if status == BUDGET:
            return S_STEP_BUDGET, t, y, n_hist, n_log, steps, nfev
        if status == UNDERFLOW:
            return S_UNDERFLOW, t, y, n_hist, n_log, steps, nfev
        target = nxt[status]
        if status == APOGEE and failed and pi[p, P_FAILED_NEXT] != NOT_ARMED:
            target = pi[p, P_FAILED_NEXT]
        if target == LANDED:
            return S_LANDED, t, y, n_hist, n_log, steps, nfev
        if target == HANDOFF:
            return S_HANDOFF, t, y, n_hist, n_log, steps, nfev
        if target == FAILED:
            return S_CEILING if status == CEILING else S_EARLY_APOGEE, t, y, n_hist, n_log, steps, nfev
        p = target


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


__all__ = ["CFG_SIZE", "FlightModel", "Program", "add_body", "descent_plan", "run_program"]
