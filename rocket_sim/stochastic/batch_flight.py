"""Many single-stage flights at once: the scenario of rocket_sim.flight.scenarios (tower, climb split at
burnout, apogee, the descent plan or a ballistic fall) run as phases over a batch, each flight with its
own adaptive steps and events (rocket_sim.core.batch_rkf45)."""
import numpy as np

from rocket_sim.core import quaternion as quat
from rocket_sim.core.batch_models import BatchAtmosphere, BatchParachuteModel, BatchRocketModel, RowParameters, _rotation
from rocket_sim.core.batch_rkf45 import BatchEvent, integrate_batch
from rocket_sim.flight.blocks import descent_plan
from rocket_sim.stochastic.sampling import difference_on_grid, forecast_wind, wind_grid

BATCH_SCENARIOS = ("simple", "dual_deploy", "parachute_failure")
OUTCOME_FIELDS = ("index", "status", "failed", "landing_east_m", "landing_north_m", "flight_time_s", "apogee_m",
                  "apogee_east_m", "apogee_north_m", "time_to_apogee_s", "tower_clear_speed_mps")
"""One row per flight. status: 0 landed, 1 integration failure or time limit."""


def row_parameters(draws, config, grid, base_wind, wind_model):
    names = ("c_a", "c_n", "x_cp", "c_r", "eta", "mass", "inertia", "thrust")
    arrays = {name: np.array([d.values[name] for d in draws]) for name in names}
    site = config.site.altitude
    wind = np.stack([base_wind + difference_on_grid(d, wind_model, grid, site) for d in draws])
    elevation = config.tower.elevation + np.array([d.values["tower_elevation"] for d in draws])
    azimuth = config.tower.azimuth + np.array([d.values["tower_azimuth"] for d in draws])
    rail = np.stack([np.cos(elevation) * np.sin(azimuth), np.cos(elevation) * np.cos(azimuth), np.sin(elevation)], 1)
    return RowParameters(wind=wind, rail=rail, **arrays)


class _Fleet:
    """Kinematic state of every flight between phases (world frame), and its outcome."""

    def __init__(self, n):
        self.t = np.zeros(n)
        self.position = np.zeros((n, 3))
        self.velocity = np.zeros((n, 3))
        self.quaternion = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        self.omega = np.zeros((n, 3))
        self.out = {name: np.full(n, np.nan) for name in OUTCOME_FIELDS}
        self.running = np.ones(n, dtype=bool)


def _update_from_rocket(fleet, model, rows, t, y):
    mass, _, _, inertia, _ = model.mass_properties(t, rows)
    r = _rotation(y[:, 3:7])
    fleet.t[rows] = t
    fleet.position[rows] = y[:, 0:3]
    fleet.velocity[rows] = y[:, 7:10] / mass[:, None]
    fleet.quaternion[rows] = y[:, 3:7]
    body_w = np.einsum("nji,nj->ni", r, y[:, 10:13]) / inertia
    fleet.omega[rows] = np.einsum("nij,nj->ni", r, body_w)


def _run(fleet, model, rows, events, integ, rocket):
    """Integrate ``rows`` of the fleet with ``model`` until their terminal events; returns the status
    per row (event index; -1 time limit; -2 failure), marking failures in the outcome."""
    if rows.size == 0:
        return np.zeros(0, dtype=int)
    if rocket:
        y0 = model.state(fleet.position[rows], fleet.quaternion[rows], fleet.velocity[rows], fleet.omega[rows],
                         fleet.t[rows], rows)
        project = model.normalise
    else:
        y0 = model.state(fleet.position[rows], fleet.velocity[rows], rows)
        project = None
    sol = integrate_batch(model, fleet.t[rows], y0, integ.max_time, events, integ.rtol, integ.atol, integ.max_step,
                          project, rows=rows)
    if rocket:
        _update_from_rocket(fleet, model, rows, sol.t, sol.y)
    else:
        fleet.t[rows], fleet.position[rows] = sol.t, sol.y[:, 0:3]
        fleet.velocity[rows] = sol.y[:, 3:6] / model.mass[rows][:, None]
    bad = rows[sol.status < 0]
    fleet.out["status"][bad] = 1
    fleet.running[bad] = False
    return sol.status


def fly_batch(config, forecast_atmosphere, forecast, wind_model, draws, scenario="simple"):
    """Fly the flights of ``draws`` together; returns a dict of OUTCOME_FIELDS arrays."""
    if scenario not in BATCH_SCENARIOS:
        raise ValueError(f"the batch engine flies {', '.join(BATCH_SCENARIOS)}, not '{scenario}'")
    rocket, integ, tower = config.rocket, config.integration, config.tower
    n = len(draws)
    site = config.site.altitude
    grid = wind_grid(forecast, site, wind_model)
    params = row_parameters(draws, config, grid, forecast_wind(forecast, grid), wind_model)
    atm = BatchAtmosphere(forecast_atmosphere, grid, params.wind)
    fleet = _Fleet(n)
    fleet.out["index"][:] = [d.index for d in draws]
    fleet.out["status"][:] = 0
    failed = np.array([d.failed for d in draws]) | (scenario == "parachute_failure")
    fleet.out["failed"][:] = failed & bool(rocket.recovery.parachutes or scenario == "parachute_failure")
    all_rows = np.arange(n)
    for i in all_rows:
        fleet.quaternion[i] = quat.from_two_vectors((0.0, 0.0, 1.0), params.rail[i])

    # Tower: travel along the rail.
    if tower.length > 0:
        model = BatchRocketModel(rocket, atm, params, on_rail=True)
        clear = BatchEvent("tower_clear", lambda t, y, rows: np.einsum("ni,ni->n", y[:, 0:3], params.rail[rows])
                           - tower.length, True, 1)
        _run(fleet, model, all_rows, [clear], integ, True)
        fleet.out["tower_clear_speed_mps"][:] = np.linalg.norm(fleet.velocity, axis=1)

    free = BatchRocketModel(rocket, atm, params)
    apogee = BatchEvent("apogee", lambda t, y, rows: y[:, 9], True, -1)
    burnout = rocket.burnout_time
    rows = all_rows[fleet.running & (fleet.t < burnout)]
    status = _run(fleet, free, rows, [BatchEvent("burnout", lambda t, y, r: t - burnout, True, 1), apogee], integ, True)
    at_apogee = np.zeros(n, dtype=bool)
    at_apogee[rows[status == 1]] = True
    rows = all_rows[fleet.running & ~at_apogee]
    _run(fleet, free, rows, [apogee], integ, True)
    fleet.out["apogee_m"][:] = fleet.position[:, 2]
    fleet.out["apogee_east_m"][:] = fleet.position[:, 0]
    fleet.out["apogee_north_m"][:] = fleet.position[:, 1]
    fleet.out["time_to_apogee_s"][:] = fleet.t

    ground = BatchEvent("landed", lambda t, y, rows: y[:, 2], True, -1)
    # Ballistic descents (failed deployments) in six degrees of freedom.
    _run(fleet, free, all_rows[fleet.running & failed], [ground], integ, True)
    # The descent plan for the others: the same steps as the single-flight engine.
    rows = all_rows[fleet.running & ~failed]
    model, is_rocket = free, True
    for kind, value, _name in descent_plan(rocket.recovery):
        if kind == "deploy":
            mass = np.zeros(n)
            mass[rows] = free.mass_properties(fleet.t[rows], rows)[0]
            c_d_area = np.array([d.values["c_d"] for d in draws]) * value.c_d * value.area
            model, is_rocket = BatchParachuteModel(mass, c_d_area, atm), False
            continue
        if kind == "fall_to":
            above = rows[fleet.position[rows, 2] > value]
            stop = BatchEvent("trigger", lambda t, y, r, h=value: y[:, 2] - h, True, -1)
        else:
            above = rows
            starts = fleet.t.copy()
            stop = BatchEvent("delay", lambda t, y, r, s=starts, d=value: t - (s[r] + d), True, 1)
        status = _run(fleet, model, above, [ground, stop], integ, is_rocket)
        landed = above[status == 0]
        rows = np.setdiff1d(rows, landed)
        rows = rows[fleet.running[rows]]
    _run(fleet, model, rows, [ground], integ, is_rocket)
    ok = fleet.out["status"] == 0
    fleet.out["landing_east_m"][ok] = fleet.position[ok, 0]
    fleet.out["landing_north_m"][ok] = fleet.position[ok, 1]
    fleet.out["flight_time_s"][ok] = fleet.t[ok]
    return fleet.out
