"""Validation against a real flight: the NDRT 2020 rocket (Featherweight Raven log, ERA5 weather).

The rocket is described from its published facts (launch_configs/rockets/ndrt_2020.yaml), its
coefficients computed from the components, and nothing is tuned to the log. The log's launch (first
rise of the axial acceleration) is aligned with the simulation's lift-off.
"""
from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from rocket_sim.analysis.compare import log_from_result, max_acceleration
from rocket_sim.core.rocket import RocketConfiguration
from rocket_sim.flight.result import OUTPUT_COLUMNS, FlightResult
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.config import load_rocket
from rocket_sim.io.errors import InputError
from rocket_sim.io.logs import load_log
from rocket_sim.io.logs.flight_log import FlightLog
from rocket_sim.io.openrocket.document import StoredSimulation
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
            row: dict[str, Any] = {"simulation": name, "figure": key, "label": label, "openrocket": theirs,
                                   "ours": float(ours[key])}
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
        along = cp_along_flight(rocket, sim, config.stages.upper if config.stages else None)
        rows.append({"simulation": name, "figure": "cp_along_flight", "samples": int(along["time_s"].size),
                     "max_mach": float(along["mach"].max()) if along["mach"].size else None,
                     "roll_dependent": along["roll_dependent"],
                     "max_difference_percent_length": along["max_difference_percent_length"],
                     "c_n_ratio_median": _median_or_none(along.get("c_n_ratio"))})
        rows.append({"simulation": name, "figure": "warnings", "warnings": imported.warnings})
    return rows


CP_ALPHA_LIMIT = math.radians(20.0)
"""Angle of attack up to which stored CPs are checked: above it OpenRocket clamps its fins' normal
force at their stall and this project's fins go on (sin alpha): two models, not one to check."""


def _stretches(rocket, upper, sim, t):
    """(body, from, to) of the checked stretches: the rocket from the rod's clearance to the apogee or
    the first stage separation; then (given ``upper``) the upper stage to the apogee, the series being
    its own after the separation."""
    first = {kind: time for kind, time in reversed(sim.events)}
    apogee, separation = first.get("apogee", t[-1]), first.get("stageseparation", math.inf)
    stretches = [(rocket, first.get("launchrod", 0.0), min(apogee, separation))]
    if upper is not None and separation < apogee:
        # The sample at the separation itself is still the complete rocket's.
        stretches.append((upper, np.nextafter(separation, math.inf), apogee))
    return stretches


def cp_along_flight(rocket: RocketConfiguration, sim: StoredSimulation,
                    upper: RocketConfiguration | None = None) -> dict:
    """This project's CP (and C_N where stored) at every sample of OpenRocket's stored simulation from
    the launch rod's clearance to the apogee where the angle of attack is below CP_ALPHA_LIMIT: the
    ``rocket``'s up to a stage separation, ``upper``'s after it (the series are the upper stage's).
    Returns the samples' times, Mach numbers, angles (rad), OpenRocket's and this project's CP (m),
    the largest difference as a percentage of the body's length (of the means along the flight where
    a set of one or two fins makes OpenRocket's CP depend on the roll angle, ``roll_dependent``), and
    C_N ratios (this project's over OpenRocket's, where it exceeds 0.1)."""
    series = sim.series
    t = np.asarray(series["Time"], float)
    cp, alpha, mach = (np.asarray(series.get(k, np.full(t.shape, np.nan)), float)
                       for k in ("CP location", "Angle of attack", "Mach number"))
    valid = np.isfinite(cp) & np.isfinite(mach) & (np.abs(alpha) <= CP_ALPHA_LIMIT)
    picks, ours, c_n, lengths, fins = [], [], [], [], []
    for body, begin, end in _stretches(rocket, upper, sim, t):
        pick = np.flatnonzero(valid & (t >= begin) & (t < end))
        points = [{"alpha": abs(alpha[k]), "mach": mach[k]} for k in pick]
        picks.append(pick)
        ours += [float(body.aero.x_cp(p)) for p in points]
        c_n += [float(body.aero.c_n(p)) for p in points]
        lengths += [body.geometry.x_rb] * pick.size
        fins += list(body.airframe.fins) if body.airframe is not None else []
    use = np.concatenate(picks)
    ours_m, c_n_ours, lengths_m = np.array(ours), np.array(c_n), np.array(lengths)
    # OpenRocket turns a set of one or two fins with the roll angle (C_N_alpha sin^2 of the angle between
    # the fins and the cross flow), which its series do not store; this project's normal force is
    # the roll average (N/2 fins' worth). There the means along the flight are compared.
    roll_dependent = any(f.count < 3 for f in fins)
    out = {"time_s": t[use], "mach": mach[use], "alpha_rad": np.abs(alpha[use]), "openrocket_cp_m": cp[use],
           "cp_m": ours_m, "roll_dependent": roll_dependent, "max_difference_percent_length": float("nan")}
    if use.size:
        relative = (ours_m - cp[use]) / lengths_m
        out["max_difference_percent_length"] = float(100 * (abs(relative.mean()) if roll_dependent
                                                            else np.abs(relative).max()))
    if "Normal force coefficient" in series:
        theirs = np.asarray(series["Normal force coefficient"], float)[use]
        big = np.abs(theirs) > 0.1  # stored to three decimals
        out["c_n_ratio"] = c_n_ours[big] / theirs[big]
    return out


def _median_or_none(values):
    return float(np.median(values)) if values is not None and len(values) else None


def _format_cp_along(row: dict) -> str:
    if not row["samples"]:
        return (f"  CP along the flight: no stored sample below {math.degrees(CP_ALPHA_LIMIT):g} degrees of attack "
                "before apogee")
    which = "difference of the means (a set of 1-2 fins: OpenRocket's CP turns with the roll)" if row["roll_dependent"] \
        else "largest difference"
    text = (f"  CP along the flight, {row['samples']} samples to Mach {row['max_mach']:.2f}: {which} "
            f"{row['max_difference_percent_length']:.2f} % of the length")
    if row["c_n_ratio_median"] is not None:
        text += f"; C_N median ratio {row['c_n_ratio_median']:.3f}"
    return text


def format_openrocket(rows: list[dict]) -> str:
    lines = [f"  {'figure':<48} {'OpenRocket':>11} {'rocket_sim':>11} {'diff %':>7} {'with OR drag':>13} {'diff %':>7}"]
    for row in rows:
        if row["figure"] == "warnings":
            lines += [f"  note: {w}" for w in row["warnings"]]
            continue
        if row["figure"] == "cp_along_flight":
            lines.append(_format_cp_along(row))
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
