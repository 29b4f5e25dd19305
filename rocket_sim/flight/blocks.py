"""One flight through the compiled program (rocket_sim.flight.program), and its record.

``Flight`` packs a flight's configurations (tables into flat arrays, noise factors into their cfg
rows) and its air; ``run_body`` flies one body's program from a state and turns the history the kernel
recorded into Segments and FlightEvents. The Monte Carlo engine flies the same program with the same
kernel, without the record.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rocket_sim.core import quaternion as quat
from rocket_sim.core.atmosphere import Air
from rocket_sim.core.constants import R_EARTH
from rocket_sim.core.parachute_model import ParachuteModel
from rocket_sim.core.rocket import InitialState, Integration, LaunchTower, RocketConfiguration, enu_direction
from rocket_sim.core.rocket_model import (
    CFG_SIZE,
    CHUTE,
    CHUTE_SLOTS,
    DEVICE_CDA,
    FREE,
    IGNITION,
    MODE,
    OMEGA_X,
    OMEGA_Y,
    OMEGA_Z,
    R_CENTRE,
    RAIL,
    STATE_SIZE,
    XI_ORDER,
    RocketModel,
    apply_draw,
    chute_cda,
    kinematics,
    mass_properties,
    pack_rocket,
    state,
)
from rocket_sim.core.tables import Packer
from rocket_sim.flight import program as prog
from rocket_sim.flight.phases import Program
from rocket_sim.flight.result import Body, FlightEvent, Segment, Solution

HISTORY_ROWS, LOG_ROWS = 4096, 64


class FlightError(RuntimeError):
    """A flight that could not be completed (time limit reached, integration failure)."""


@dataclass
class Flight:
    """The packed inputs of one flight: configurations' cfg rows (C, CFG_SIZE), their tables, the air,
    the tower's direction, and the noise of a Monte Carlo draw (``values``, None for nominal)."""
    configs: list
    cfgs: np.ndarray
    floats: np.ndarray
    headers: np.ndarray
    air: object
    rail: tuple
    xi_cd: float = 1.0

    @classmethod
    def pack(cls, configs: Sequence[RocketConfiguration], air: Air, tower: LaunchTower,
             values: dict[str, float] | None = None, rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Flight:
        """``rotation``: the Earth's in the pad's ENU frame (rad/s), zero for an inertial frame."""
        packer = Packer()
        values = values or {}
        elevation = tower.elevation + values.get("tower_elevation", 0.0)
        azimuth = tower.azimuth + values.get("tower_azimuth", 0.0)
        rail = tuple(float(v) for v in enu_direction(elevation, azimuth))
        cfgs = np.zeros((len(configs), CFG_SIZE))
        for k, config in enumerate(configs):
            cfgs[k] = pack_rocket(config, packer, air.site_altitude, rail)
            cfgs[k, [OMEGA_X, OMEGA_Y, OMEGA_Z]] = rotation
            cfgs[k, R_CENTRE] = R_EARTH + air.site_altitude
            apply_draw(cfgs[k], np.array([values.get(name, 1.0) for name in XI_ORDER]), values.get("eta", 0.0),
                       np.array(rail))
        floats, headers = packer.arrays()
        return cls(list(configs), cfgs, floats, headers, air, rail, values.get("c_d", 1.0))


def pad_state(flight: Flight, cfg_index: int = 0) -> tuple[float, np.ndarray]:
    """The rocket at rest on the pad, aligned with its tower: (t, y)."""
    q = quat.from_vertical(*flight.rail)
    zero = np.zeros(3)
    return 0.0, state(0.0, zero, q, zero, zero, flight.cfgs[cfg_index], flight.floats, flight.headers)


def initial_state(flight: Flight, initial: InitialState, cfg_index: int = 0) -> tuple[float, np.ndarray]:
    """The state of a flight that starts in the air (rocket_sim.core.rocket.InitialState): (t, y)."""
    axis = enu_direction(initial.elevation, initial.azimuth)
    # The roll axis onto its direction (nose down too, for a drop test), after the roll about it.
    roll = np.array([np.cos(initial.roll / 2), 0.0, 0.0, np.sin(initial.roll / 2)])
    q = quat.multiply(quat.from_two_vectors(np.array([0.0, 0.0, 1.0]), np.array(axis)), roll)
    r = np.array(quat.rotation_matrix(*q)).reshape(3, 3)
    omega = r @ np.asarray(initial.body_rates, float)
    cfg = flight.cfgs[cfg_index].copy()
    cfg[MODE] = FREE
    return initial.time, state(initial.time, np.asarray(initial.position, float), q, np.asarray(initial.velocity, float),
                               omega, cfg, flight.floats, flight.headers)


def run_body(body: Body, program: Program, first: str, flight: Flight, integration: Integration, t0: float,
             y0: np.ndarray, failed: bool = False) -> tuple[int, float, np.ndarray]:
    """Fly ``body`` (a Body) through ``program`` from phase ``first`` at (t0, y0), appending its
    segments and events; returns (status, t, y). A history longer than the buffers is flown again
    with larger ones (a rare, long flight)."""
    pi, pf = program.arrays()
    first = program.index(first)
    rows, logs = HISTORY_ROWS, LOG_ROWS
    while True:
        hist_t, hist_y, hist_p = np.zeros(rows), np.zeros((rows, STATE_SIZE)), np.zeros(rows, dtype=np.int64)
        log_e, log_p, log_t, log_y = (np.zeros(logs, dtype=np.int64), np.zeros(logs, dtype=np.int64), np.zeros(logs),
                                      np.zeros((logs, STATE_SIZE)))
        status, t, y, n_hist, n_log, steps, nfev = prog.run_program(
            pi, pf, first, t0, np.asarray(y0, float),
            flight.cfgs, flight.floats, flight.headers, flight.air.thermo, flight.air.wind, failed, flight.xi_cd,
            integration.rtol, integration.atol, integration.max_step, integration.max_time, integration.max_altitude,
            integration.max_steps, hist_t, hist_y, hist_p, log_e, log_p, log_t, log_y)
        if n_hist <= rows and n_log <= logs:
            break
        rows, logs = max(rows, 2 * n_hist), max(logs, 2 * n_log)
    body.nfev += nfev
    _record(body, program, flight, hist_t[:n_hist], hist_y[:n_hist], hist_p[:n_hist],
            [(log_e[k], log_p[k], log_t[k], log_y[k]) for k in range(n_log)], failed)
    return status, t, y


NO_CHUTE = (0.0,) * len(CHUTE_SLOTS)


def _phase_cfg(flight, phase, chute=NO_CHUTE):
    cfg = flight.cfgs[phase.cfg].copy()
    cfg[MODE] = phase.mode
    cfg[DEVICE_CDA] = phase.device_cda
    if phase.mode == CHUTE:
        cfg[list(CHUTE_SLOTS)] = chute
    return cfg


def _chute(flight, phase, t, before):
    """The CHUTE_SLOTS values (mass kg, C_D A m^2, the C_D A it inflates from, its opening time and
    inflation s) under the parachute ``phase`` opens at time t after ``before``'s, as the kernel sets them."""
    cfg = _phase_cfg(flight, phase)
    opened = chute_cda(_phase_cfg(flight, phase, before), t) if before[0] > 0 else 0.0
    return (mass_properties(cfg, flight.floats, flight.headers, t - cfg[IGNITION])[0],
            prog.open_cda(phase.deploy_cda, flight.xi_cd, phase.body_cda), opened, t, phase.inflation)


def _record(body, program, flight, hist_t, hist_y, hist_p, logs, failed):
    chute = NO_CHUTE
    deploys = {(int(p), float(t)): y for kind, p, t, y in logs if kind == prog.DEPLOY}
    for kind, p, t, y in logs:
        phase = program.phases[p]
        if kind == prog.DEPLOY:
            chute = _chute(flight, phase, t, chute)
        cfg = _phase_cfg(flight, phase, chute)
        v, _ = kinematics(t, y, cfg, flight.floats, flight.headers)
        body.events.append(FlightEvent(program.event_name(kind, p), float(t), y[0:3].copy(), v, body.name))
        if kind == prog.APOGEE and failed and flight.configs[phase.cfg].recovery.parachutes:
            body.events.append(FlightEvent("parachute_failure", float(t), y[0:3].copy(), v, body.name))
    chute = NO_CHUTE
    bounds = np.flatnonzero(np.diff(hist_p)) + 1
    for rows in np.split(np.arange(hist_t.size), bounds):
        p = int(hist_p[rows[0]])
        phase = program.phases[p]
        start = (p, float(hist_t[rows[0]]))
        if start in deploys:
            chute = _chute(flight, phase, start[1], chute)
        if rows.size < 2:
            continue  # a phase passed through at once
        t, y = hist_t[rows], hist_y[rows]
        if phase.mode == CHUTE:
            model = ParachuteModel(chute[0], chute[1], flight.air, cfg=_phase_cfg(flight, phase, chute))
            solution = Solution(t, y[:, [0, 1, 2, 7, 8, 9]])
        else:
            config = flight.configs[phase.cfg]
            model = RocketModel(config, flight.air, rail=None, cfg=_phase_cfg(flight, phase),
                                tables=(flight.floats, flight.headers))
            solution = Solution(t, y)
        body.segments.append(Segment(body.name, phase.name, model, solution))


def check(status: int, body: Body, y: np.ndarray, integration: Integration, source: str) -> None:
    """Raise FlightError for a program that did not end as it should (landed, or handed over)."""
    if status in (prog.S_LANDED, prog.S_HANDOFF):
        return
    reasons = {
        prog.S_CEILING: f"climbed past max_altitude = {integration.max_altitude:g} m, where the atmosphere model ends",
        prog.S_TIME_LIMIT: f"reached the time limit of {integration.max_time:g} s at altitude {y[2]:.1f} m",
        prog.S_STEP_BUDGET: f"took {integration.max_steps} integration steps (max_steps) at altitude {y[2]:.1f} m "
                            f"without landing",
        prog.S_UNDERFLOW: "integration failed (step size underflow)",
    }
    raise FlightError(f"{source}: {body.name}: {reasons[status]}")


__all__ = ["Flight", "FlightError", "RAIL", "initial_state", "pad_state", "run_body"]
