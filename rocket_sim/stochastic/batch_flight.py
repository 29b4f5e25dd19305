"""Many single-stage flights at once.

The scenario of rocket_sim.flight.scenarios (tower, climb split at burnout, apogee, then the descent
plan or a ballistic fall) becomes a small program of phases; every flight runs through it at its own
pace inside one batched integration (rocket_sim.core.batch_rkf45 with resets), so no flight waits,
phase after phase, for the slowest one.
"""
from dataclasses import dataclass

import numpy as np

from rocket_sim.core import quaternion as quat
from rocket_sim.core.batch_models import BatchAtmosphere, BatchParachuteModel, BatchRocketModel, RowParameters
from rocket_sim.core.batch_rkf45 import BatchEvent, integrate_batch
from rocket_sim.flight.blocks import descent_plan
from rocket_sim.stochastic.sampling import stochastic_wind

BATCH_SCENARIOS = ("simple", "dual_deploy", "parachute_failure")
OUTCOME_FIELDS = ("index", "status", "failed", "landing_east_m", "landing_north_m", "flight_time_s", "apogee_m",
                  "apogee_east_m", "apogee_north_m", "time_to_apogee_s", "tower_clear_speed_mps")
"""One row per flight. status: 0 landed, 1 integration failure or time limit."""

TOWER_CLEAR, BURNOUT, APOGEE, GROUND, ALTITUDE, DELAY, CEILING = range(7)
RAIL, FREE, CHUTE = 0, 1, 2


def row_parameters(draws, config, forecast, wind_model):
    """(RowParameters, wind grid) of the flights of ``draws``, all winds on one grid."""
    names = ("c_a", "c_n", "x_cp", "c_r", "eta", "mass", "inertia", "thrust")
    arrays = {name: np.array([d.values[name] for d in draws]) for name in names}
    site = config.site.altitude
    winds = [stochastic_wind(forecast, site, wind_model, d) for d in draws]
    grid = winds[0][0]
    if any(g.shape != grid.shape or np.any(g != grid) for g, _ in winds):
        raise ValueError("the flights of a batch must share one wind grid")
    wind = np.stack([w for _, w in winds])
    elevation = config.tower.elevation + np.array([d.values["tower_elevation"] for d in draws])
    azimuth = config.tower.azimuth + np.array([d.values["tower_azimuth"] for d in draws])
    rail = np.stack([np.cos(elevation) * np.sin(azimuth), np.cos(elevation) * np.cos(azimuth), np.sin(elevation)], 1)
    return RowParameters(wind=wind, rail=rail, **arrays), grid


@dataclass
class Phase:
    """A stretch of flight under one model: ``mode`` is RAIL, FREE or CHUTE; ``events`` maps the
    terminal events armed here to the phase that follows (None: landed). ``deploy`` is the parachute
    opened on entering; ``altitude`` and ``wait`` parametrise the ALTITUDE and DELAY events."""
    name: str
    mode: object
    events: dict
    altitude: float = np.nan
    wait: float = 0.0
    deploy: object = None


def build_program(rocket, tower_length):
    """Phases of a single-stage flight and the index of the first; phase 0 is the ballistic fall of a
    flight whose parachutes failed."""
    segments, mode, pending = [], FREE, None
    for kind, value, name in descent_plan(rocket.recovery):
        if kind == "deploy":
            mode, pending = CHUTE, value
            continue
        event = ALTITUDE if kind == "fall_to" else DELAY
        segments.append(Phase(name, mode, {event: None}, altitude=value if event == ALTITUDE else np.nan,
                              wait=value if event == DELAY else 0.0, deploy=pending))
        pending = None
    segments.append(Phase("landing", mode, {}, deploy=pending))
    phases = [Phase("ballistic", FREE, {GROUND: None})]
    descent = len(phases)
    for k, seg in enumerate(segments):
        for event in seg.events:
            seg.events[event] = descent + k + 1
        seg.events[GROUND] = None
        phases.append(seg)
    coast = len(phases)
    phases.append(Phase("coast", FREE, {APOGEE: descent, CEILING: None}))
    phases.append(Phase("powered", FREE, {BURNOUT: coast, APOGEE: descent, CEILING: None}))
    first = coast + 1
    if tower_length > 0:
        phases.append(Phase("tower", RAIL, {TOWER_CLEAR: coast + 1}))
        first = coast + 2
    return phases, first


class FlightProgram:
    """Runs the phases of every flight: the composite model, the armed events and the resets."""

    def __init__(self, config, atmosphere, params, failed, draws):
        self.rocket, self.tower = config.rocket, config.tower
        self.params, self.failed = params, failed
        n = failed.size
        self.phases, first = build_program(self.rocket, config.tower.length)
        self.phase = np.full(n, first)
        self.rail_model = BatchRocketModel(self.rocket, atmosphere, params, on_rail=True)
        self.free_model = BatchRocketModel(self.rocket, atmosphere, params)
        self.c_d_scale = np.array([d.values["c_d"] for d in draws])
        self.chute_model = BatchParachuteModel(np.zeros(n), np.zeros(n), atmosphere)
        self.deadline = np.zeros(n)
        self.burnout = self.rocket.burnout_time
        self.out = {name: np.full(n, np.nan) for name in OUTCOME_FIELDS}
        self.out["index"][:] = [d.index for d in draws]
        self.out["status"][:] = 0
        self.out["failed"][:] = failed
        self.events = [
            BatchEvent("tower_clear", self._armed(TOWER_CLEAR, lambda t, y, r: np.einsum(
                "ni,ni->n", y[:, 0:3], params.rail[r]) - self.tower.length), 1),
            BatchEvent("burnout", self._armed(BURNOUT, lambda t, y, r: t - self.burnout), 1),
            BatchEvent("apogee", self._armed(APOGEE, lambda t, y, r: y[:, 9]), -1),
            BatchEvent("landed", self._armed(GROUND, lambda t, y, r: y[:, 2]), -1),
            BatchEvent("altitude", self._armed(ALTITUDE, lambda t, y, r: y[:, 2] - self._altitude[self.phase[r]]),
                       -1),
            BatchEvent("delay", self._armed(DELAY, lambda t, y, r: t - self.deadline[r]), 1),
            BatchEvent("altitude_limit",
                       self._armed(CEILING, lambda t, y, r: y[:, 2] - config.integration.max_altitude), 1),
        ]
        self._altitude = np.array([p.altitude for p in self.phases])
        self._armed_table = np.array([[k in p.events for k in range(len(self.events))] for p in self.phases])
        self._modes = np.array([p.mode for p in self.phases])

    def _armed(self, k, fun):
        def g(t, y, rows):
            value = fun(t, y, rows)
            return np.where(self._armed_table[self.phase[rows], k], value, np.nan)
        return g

    def __call__(self, t, y, rows):
        mode = self._modes[self.phase[rows]]
        if mode[0] == mode[-1] and np.all(mode == mode[0]):
            return self._derivative(mode[0], t, y, rows)
        out = np.empty_like(y)
        for m in (RAIL, FREE, CHUTE):
            sel = np.flatnonzero(mode == m)
            if sel.size:
                out[sel] = self._derivative(m, t[sel], y[sel], rows[sel])
        return out

    def _derivative(self, mode, t, y, rows):
        if mode == RAIL:
            return self.rail_model(t, y, rows)
        if mode == FREE:
            return self.free_model(t, y, rows)
        # Three degrees of freedom on the X and P slots of the rocket's state.
        d = self.chute_model(t, y[:, [0, 1, 2, 7, 8, 9]], rows)
        out = np.zeros_like(y)
        out[:, 0:3], out[:, 7:10] = d[:, 0:3], d[:, 3:6]
        return out

    def start(self, rows, t):
        """Enter the phase each of ``rows`` is now in: open its parachute, set its deadline."""
        for p in np.unique(self.phase[rows]):
            sel = self.phase[rows] == p
            phase = self.phases[p]
            if phase.deploy is not None:
                self._deploy(phase.deploy, rows[sel], t[sel])
            self.deadline[rows[sel]] = t[sel] + phase.wait

    def _deploy(self, chute, rows, t):
        self.chute_model.mass[rows] = self.free_model.mass_properties(t, rows)[0]
        self.chute_model.c_d_area[rows] = self.c_d_scale[rows] * chute.c_d * chute.area

    def on_event(self, k, rows, t, y):
        phases = self.phase[rows]
        if k == TOWER_CLEAR:
            self.out["tower_clear_speed_mps"][rows] = np.linalg.norm(self.free_model.velocity(t, y, rows), axis=1)
        if k == APOGEE:
            self.out["apogee_m"][rows], self.out["time_to_apogee_s"][rows] = y[:, 2], t
            self.out["apogee_east_m"][rows], self.out["apogee_north_m"][rows] = y[:, 0], y[:, 1]
        if k == GROUND:
            self.out["landing_east_m"][rows], self.out["landing_north_m"][rows] = y[:, 0], y[:, 1]
            self.out["flight_time_s"][rows] = t
            return y, np.zeros(rows.size, dtype=bool)
        if k == CEILING:
            return y, np.zeros(rows.size, dtype=bool)  # left the models: not landed, so counted as failed
        nxt = np.array([self.phases[p].events[k] for p in phases])
        if k == APOGEE:
            nxt = np.where(self.failed[rows], 0, nxt)  # the ballistic fall
        self.phase[rows] = nxt
        # A deployment altitude already below the rocket (a low apogee) is passed at once.
        while True:
            skip = np.array([ALTITUDE in self.phases[p].events and y[i, 2] <= self.phases[p].altitude
                             for i, p in enumerate(self.phase[rows])], dtype=bool)
            if not skip.any():
                break
            self.start(rows[skip], t[skip])
            self.phase[rows[skip]] = [self.phases[p].events[ALTITUDE] for p in self.phase[rows[skip]]]
        self.start(rows, t)
        return y, np.ones(rows.size, dtype=bool)

    def pad_state(self, ids):
        """Initial states of flights ``ids``: at rest on the pad, aligned with their towers."""
        rail = self.params.rail[ids]
        q0 = np.array([quat.from_two_vectors((0.0, 0.0, 1.0), e) for e in rail])
        zero = np.zeros((ids.size, 3))
        return self.free_model.state(zero, q0, zero, zero, np.zeros(ids.size), ids)

def fly_batch(config, forecast_atmosphere, forecast, wind_model, draws, scenario="simple"):
    """Fly the flights of ``draws`` together; returns a dict of OUTCOME_FIELDS arrays in their order."""
    if scenario not in BATCH_SCENARIOS:
        raise ValueError(f"the batch engine flies {', '.join(BATCH_SCENARIOS)}, not '{scenario}'")
    rocket, integ = config.rocket, config.integration
    n = len(draws)
    params, grid = row_parameters(draws, config, forecast, wind_model)
    atm = BatchAtmosphere(forecast_atmosphere, grid, params.wind)
    failed = np.array([d.failed for d in draws]) | (scenario == "parachute_failure")
    failed &= bool(rocket.recovery.parachutes) or scenario == "parachute_failure"
    program = FlightProgram(config, atm, params, failed, draws)
    integrate_batch(program, np.zeros(n), program.pad_state(np.arange(n)), integ.max_time, program.events,
                    integ.rtol, integ.atol, integ.max_step, program.free_model.normalise, on_event=program.on_event)
    # Flights whose integration failed or ran out of time did not land.
    landed = np.isfinite(program.out["flight_time_s"])
    program.out["status"][~landed] = 1
    return program.out
