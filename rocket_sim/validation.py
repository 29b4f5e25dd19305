"""Validation against a real flight: the NDRT 2020 rocket (Featherweight Raven log, ERA5 weather).

The rocket is described from its published facts (launch_configs/rockets/ndrt_2020.yaml), its
coefficients computed from the components, and nothing is tuned to the log. The log's launch (first
rise of the axial acceleration) is aligned with the simulation's lift-off.
"""
from importlib import resources
from pathlib import Path

import numpy as np

from rocket_sim.compare import log_from_result, max_acceleration
from rocket_sim.flight.result import OUTPUT_COLUMNS
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.config import load_rocket
from rocket_sim.io.logs import load_raven
from rocket_sim.io.profile import load_atmosphere

PUBLISHED = {"measured_apogee_m": 1316.8, "rocketpy_apogee_m": 1296.8}
"""RocketPy's documentation of this flight, for comparison (not used by the simulation)."""


def _data(*parts):
    return Path(str(resources.files("rocket_sim").joinpath("data", *parts)))


def ndrt_2020():
    """Fly NDRT 2020 and compare with its Raven log; returns (figures dict, result, log)."""
    config = load_rocket(_data("rockets", "ndrt_2020.yaml"))
    result = fly(config, load_atmosphere(config.weather, config.site))
    log = load_raven(_data("flights", "ndrt_2020", "raven_flight_data.csv"))
    body = result.bodies["rocket"]
    history, _ = body.history()
    t_sim, z_sim = history[:, 0], history[:, OUTPUT_COLUMNS.index("z")]
    liftoff = body.event("liftoff").t
    launch = log.launch_time
    t_apogee_log, apogee_log = log.apogee()
    summary = result.summary()
    # Altitude against time since launch over the whole log, where the flight is simulated.
    t_log = log.baro_time - launch
    inside = (t_log >= 0) & (t_log <= t_sim[-1] - liftoff)
    z_at_log = np.interp(t_log[inside] + liftoff, t_sim, z_sim)
    error = z_at_log - log.altitude[inside]
    ascent = t_log[inside] <= t_apogee_log - launch
    figures = {
        "launch_time_in_log_s": launch,
        "apogee_measured_m": apogee_log,
        "apogee_simulated_m": summary["apogee_m"],
        "apogee_error_percent": 100 * (summary["apogee_m"] / apogee_log - 1),
        "time_to_apogee_measured_s": t_apogee_log - launch,
        "time_to_apogee_simulated_s": summary["time_to_apogee_s"] - liftoff,
        "max_axial_accel_measured_mps2": max_acceleration(log),
        "max_axial_accel_simulated_mps2": max_acceleration(log_from_result(result), liftoff),
        "altitude_rms_error_ascent_m": float(np.sqrt(np.mean(error[ascent] ** 2))),
        "altitude_rms_error_flight_m": float(np.sqrt(np.mean(error**2))),
        "landing_east_m": summary["landing_east_m"],
        "landing_north_m": summary["landing_north_m"],
        **{f"published_{k}": v for k, v in PUBLISHED.items()},
    }
    return figures, result, log


def plot_ndrt(figures, result, log, path):
    from rocket_sim.io.plots import plot_log_overlay
    return plot_log_overlay(result, log, figures["launch_time_in_log_s"], path,
                            title=f"NDRT 2020: apogee {figures['apogee_simulated_m']:.0f} m simulated, "
                                  f"{figures['apogee_measured_m']:.0f} m measured")
