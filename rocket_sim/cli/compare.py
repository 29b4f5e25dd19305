"""``rocket-sim compare`` and ``rocket-sim log2bag``: real flight logs against the simulation."""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from rocket_sim.io.errors import InputError
from rocket_sim.io.files import output_directory, write_text
from rocket_sim.io.logs import KINDS


def _load_side(path, kind=None, columns=None, wind=None):
    """A FlightLog from a log file, a bag directory, or a rocket description (flown here)."""
    path = Path(path)
    if path.is_dir():
        from rocket_sim.ros.log_bag import bag_to_log
        return bag_to_log(path)
    if path.suffix.lower() in (".yaml", ".yml") and columns is None:
        from rocket_sim.analysis.compare import log_from_result
        from rocket_sim.flight.scenarios import fly
        from rocket_sim.io.config import load_rocket
        from rocket_sim.io.profile import load_atmosphere
        config = load_rocket(path)
        return log_from_result(fly(config, load_atmosphere(wind or config.weather, config.site)))
    from rocket_sim.io.logs import load_log
    return load_log(path, kind, columns)


def markdown_report(figures: dict, measured_name: str, simulated_name: str) -> str:
    rows = [("launch tower clearance velocity (m/s)", "tower_clear_velocity_measured_mps",
             "tower_clear_velocity_simulated_mps"),
            ("maximum velocity (m/s)", "max_velocity_measured_mps", "max_velocity_simulated_mps"),
            ("apogee, 0.5 s median (m)", "apogee_measured_m", "apogee_simulated_m"),
            ("apogee, highest sample (m)", "apogee_highest_sample_measured_m", "apogee_highest_sample_simulated_m"),
            ("time to apogee (s)", "time_to_apogee_measured_s", "time_to_apogee_simulated_s"),
            ("total flight time (s)", "flight_time_measured_s", "flight_time_simulated_s"),
            ("landing position [E, N] (m)", "landing_measured_m", "landing_simulated_m"),
            ("maximum acceleration (m/s²)", "max_acceleration_measured_mps2", "max_acceleration_simulated_mps2"),
            ("burnout after launch (s)", "burnout_measured_s", "burnout_simulated_s"),
            ("lateral amplitude (m/s²)", "lateral_amplitude_measured_mps2", "lateral_amplitude_simulated_mps2"),
            ("lateral frequency (Hz)", "lateral_frequency_measured_hz", "lateral_frequency_simulated_hz"),
            ("lateral damping ratio", "lateral_damping_ratio_measured", "lateral_damping_ratio_simulated")]
    lines = [f"# {measured_name} against {simulated_name}", "", "| | measured | simulated |", "|---|---|---|"]
    def cell(key):
        value = figures.get(key)
        if value is None:
            return "none"
        return f"[{value[0]:.0f}, {value[1]:.0f}]" if isinstance(value, list) else f"{value:.3f}"

    for label, m, s in rows:
        if m in figures or s in figures:
            lines.append(f"| {label} | {cell(m)} | {cell(s)} |")
    if "landing_difference_m" in figures:
        lines.append(f"| difference in landing positions (m) | {figures['landing_difference_m']:.0f} | |")
    lines += ["", f"- aligned on the {figures['alignment']}; time shift applied to the simulation: "
                  f"{figures['time_shift_s']:.4f} s",
              f"- velocities: measured from the {figures['velocity_source_measured']}, simulated from the "
              f"{figures['velocity_source_simulated']}"]
    if "altitude_rms_error_m" in figures:
        lines.append(f"- altitude RMS error: {figures['altitude_rms_error_m']:.2f} m")
    if "axial_gain" in figures:
        lines.append(f"- axial gain (measured / simulated): {figures['axial_gain']:.4f}")
    if "lateral_lag_s" in figures:
        lines.append(f"- lateral lag of the measurement behind the simulation: {figures['lateral_lag_s']:.4f} s")
    if "lateral_note" in figures:
        lines.append(f"- {figures['lateral_note']}")
    if "fix_miss_m" in figures:
        height = figures["fix_height_m"]
        where = "" if not math.isfinite(height) else f", {height:.0f} m above the pad"
        lines.append(f"- last GNSS fix {figures['fix_time_s']:.1f} s after launch{where}: "
                     f"{figures['fix_miss_m']:.0f} m from the simulation at that time, bearing "
                     f"{figures['fix_miss_bearing_deg']:.0f}° (ground tracks: ground_tracks.png)")
    return "\n".join(lines) + "\n"


def _pair(text, option, expected):
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError(option, "", f"expected {expected}, got '{text}'") from None
    if not (np.isfinite(a) and np.isfinite(b)):
        raise InputError(option, "", f"expected finite {expected}, got '{text}'")
    return a, b


def compare_cmd(args: argparse.Namespace) -> int:
    from rocket_sim.analysis.compare import compare
    measured = _load_side(args.log, args.kind, args.columns)
    if args.gnss:
        from rocket_sim.io.logs.gnss import attach_track, load_gnss
        attach_track(measured, load_gnss(args.gnss))
    simulated = _load_side(args.sim, wind=args.wind)
    if args.landing:
        measured.landing = _pair(args.landing, "--landing", "EAST,NORTH in metres from the pad")
    window = None
    if args.window:
        window = _pair(args.window, "--window", "START,LENGTH in seconds")
    try:
        figures = compare(measured, simulated, window, "xy".index(args.lateral_axis))
    except ValueError as exc:
        raise InputError(args.log, "", f"cannot compare: {exc}") from None
    figures = {k: (v.item() if hasattr(v, "item") else v) for k, v in figures.items()}
    report = markdown_report(figures, Path(args.log).name, Path(args.sim).name)
    if args.out:
        out = Path(args.out)
        output_directory(out)
        write_text(out / "comparison.json", json.dumps(figures, indent=2))
        write_text(out / "comparison.md", report)
        from rocket_sim.io.plots import plot_comparison
        plot_comparison(measured, simulated, figures, out)
    for warning in measured.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    print(json.dumps(figures) if args.json else report)
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help="a flight log (or bag) against a simulation: Table 8 and Figure 17 figures")
    p.add_argument("log", help="log file (its format recognised: rocket-sim logs identify; any other with --columns) "
                   "or bag directory")
    p.add_argument("--sim", required=True, help="rocket description YAML (flown here) or a bag")
    p.add_argument("--kind", help="log format, when it is not recognised from the file: " + ", ".join(KINDS))
    p.add_argument("--columns", help="YAML column map for the log")
    p.add_argument("--wind", help="wind profile for the simulation")
    p.add_argument("--window", metavar="START,LENGTH", help="weathercocking window, s after launch")
    p.add_argument("--lateral-axis", choices=("x", "y"), default="x")
    p.add_argument("--landing", metavar="EAST,NORTH", help="where the rocket was recovered, m from the pad "
                   "(Table 8's landing position and difference)")
    p.add_argument("--gnss", metavar="TRACK.csv", help="the flight computer's GNSS track (CATS gnssInfo, "
                   "ts/latitude/longitude, COTS, AltosUI): the landing (or last fix) miss and the ground tracks")
    p.add_argument("--out", metavar="DIR", help="write comparison.json, comparison.md and PNG overlays")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=compare_cmd)
