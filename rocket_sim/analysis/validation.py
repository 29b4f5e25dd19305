"""Validation against a real flight: the NDRT 2020 rocket (Featherweight Raven log, ERA5 weather).

The rocket is described from its published facts (launch_configs/rockets/ndrt_2020.yaml), its
coefficients computed from the components, and nothing is tuned to the log. The log's launch (first
rise of the axial acceleration) is aligned with the simulation's lift-off.
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from rocket_sim.analysis.compare import log_from_result, max_acceleration
from rocket_sim.flight.result import OUTPUT_COLUMNS, FlightResult
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.config import load_rocket
from rocket_sim.io.errors import InputError
from rocket_sim.io.logs import load_log
from rocket_sim.io.logs.flight_log import FlightLog
from rocket_sim.io.profile import load_atmosphere

PUBLISHED = {"measured_apogee_m": 1316.8, "rocketpy_apogee_m": 1296.8}
"""RocketPy's documentation of this flight, for comparison (not used by the simulation)."""


def _data(*parts):
    return Path(str(resources.files("rocket_sim").joinpath("data", *parts)))


def ndrt_2020() -> tuple[dict, FlightResult, FlightLog]:
    """Fly NDRT 2020 and compare with its Raven log; returns (figures dict, result, log)."""
    config = load_rocket(_data("rockets", "ndrt_2020.yaml"))
    result = fly(config, load_atmosphere(config.weather, config.site))
    log = load_log(_data("flights", "ndrt_2020", "raven_flight_data.csv"))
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


def plot_ndrt(figures: dict, result: FlightResult, log: FlightLog, path: Path) -> Path:
    from rocket_sim.io.plots import plot_log_overlay
    return plot_log_overlay(result, log, figures["launch_time_in_log_s"], path,
                            title=f"NDRT 2020: apogee {figures['apogee_simulated_m']:.0f} m simulated, "
                                  f"{figures['apogee_measured_m']:.0f} m measured")


OPENROCKET_ROWS = (
    ("mass_kg", "mass at launch", "Mass"),
    ("x_cm_m", "CG at launch", "CG location"),
    ("x_cp_m", "CP (OpenRocket's first, at its alpha and Mach)", "CP location"),
    ("margin_cal", "stability margin there", "Stability margin calibers"),
    ("apogee_m", "apogee", "maxaltitude"),
    ("time_to_apogee_s", "time to apogee", "timetoapogee"),
    ("rod_speed_mps", "rod clearance velocity", "launchrodvelocity"),
    ("max_speed_mps", "maximum velocity", "maxvelocity"),
)
"""Figures of ``openrocket``: key, label, and OpenRocket's series (first sample) or flightdata name."""


def openrocket(path: str | Path, simulation: str | None = None, motor_file: str | Path | None = None) -> list[dict]:
    """This project against OpenRocket on one design: for each stored simulation (or the one named),
    the same design, motor (rebuilt from that simulation, or ``motor_file``, a RASP file) and launch conditions, flown with this
    project's drag estimate and with OpenRocket's own axial drag coefficient. Rows of dicts:
    simulation, figure, openrocket, ours, ours_with_openrocket_drag (apogee and after), and the
    percent differences."""
    from rocket_sim.io.openrocket import atmosphere, load_ork, read_ork, simulations
    names = [simulation] if simulation else [s.name for s in simulations(read_ork(path), path) if s.series]
    if not names:
        raise InputError(path, "", "no stored simulation holds flight data: nothing to validate against (run "
                                   "them in OpenRocket and save the design)")
    rows = []
    for name in names:
        flown = {}
        for drag in ("estimate", "openrocket"):
            config, imported = load_ork(path, motor_file, simulation=name, drag=drag)
            flown[drag] = (config, imported, fly(config, atmosphere(imported)).summary())
        config, imported, summary = flown["estimate"]
        sim, rocket = imported.simulation, config.rocket
        series = sim.series
        k = int(np.flatnonzero(np.isfinite(series["CP location"]))[0])
        (mass, x_cm, *_), _ = rocket.mass_properties(0.0)
        (_, x_cm_k, *_), _ = rocket.mass_properties(series["Time"][k])
        x_cp = float(rocket.aero.x_cp({"alpha": series["Angle of attack"][k], "mach": series["Mach number"][k]}))
        ours = {"mass_kg": mass, "x_cm_m": x_cm, "x_cp_m": x_cp,
                "margin_cal": (x_cp - x_cm_k) / rocket.geometry.diameter, "apogee_m": summary["apogee_m"],
                "time_to_apogee_s": summary["time_to_apogee_s"], "rod_speed_mps": summary["tower_clear_speed_mps"],
                "max_speed_mps": summary["max_speed_mps"]}
        with_drag = flown["openrocket"][2]
        for key, label, source in OPENROCKET_ROWS:
            theirs = float(series[source][0 if key in ("mass_kg", "x_cm_m") else k]) if source in series \
                else sim.summary.get(source)
            row = {"simulation": name, "figure": key, "label": label, "openrocket": theirs, "ours": float(ours[key])}
            summary_key = {"apogee_m": "apogee_m", "time_to_apogee_s": "time_to_apogee_s",
                           "rod_speed_mps": "tower_clear_speed_mps", "max_speed_mps": "max_speed_mps"}.get(key)
            if summary_key:
                row["ours_with_openrocket_drag"] = float(with_drag[summary_key])
            for column in ("ours", "ours_with_openrocket_drag"):
                if key == "margin_cal" and column in row and theirs is not None:
                    # A margin near zero has no meaningful ratio: its difference in calibres.
                    row[column.replace("ours", "difference_cal")] = row[column] - theirs
                elif column in row and theirs:
                    row[column.replace("ours", "difference_percent")] = 100 * (row[column] / theirs - 1)
            rows.append(row)
        rows.append({"simulation": name, "figure": "warnings", "warnings": imported.warnings})
    return rows


def format_openrocket(rows: list[dict]) -> str:
    lines = [f"  {'figure':<48} {'OpenRocket':>11} {'rocket_sim':>11} {'diff %':>7} {'with OR drag':>13} {'diff %':>7}"]
    for row in rows:
        if row["figure"] == "warnings":
            lines += [f"  note: {w}" for w in row["warnings"]]
            continue
        if row["figure"] == "mass_kg":
            lines.append(f"simulation {row['simulation']!r}")
        extra = ""
        if "ours_with_openrocket_drag" in row:
            difference = row.get("difference_percent_with_openrocket_drag", float("nan"))
            extra = f" {row['ours_with_openrocket_drag']:13.3f} {difference:7.2f}"
        if "difference_cal" in row:
            lines.append(f"  {row['label'] + ' (difference in cal)':<48} {row['openrocket']:11.3f} {row['ours']:11.3f} "
                         f"{row['difference_cal']:+7.3f}{extra}")
            continue
        lines.append(f"  {row['label']:<48} {row['openrocket']:11.3f} {row['ours']:11.3f} "
                     f"{row.get('difference_percent', float('nan')):7.2f}{extra}")
    return "\n".join(lines)
