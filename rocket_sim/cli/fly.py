"""``rocket-sim fly`` and ``rocket-sim demo``: one deterministic flight, its summary and files."""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from rocket_sim.cli.common import description
from rocket_sim.flight import sanity
from rocket_sim.flight.result import FlightResult
from rocket_sim.flight.scenarios import SCENARIOS, fly
from rocket_sim.flight.telemetry import MAX_RATE_HZ
from rocket_sim.io.config import default_rocket_path
from rocket_sim.io.errors import InputError, warn
from rocket_sim.io.results import summary_json, write_csv, write_summary

SUMMARY_ROWS = (
    ("tower_clear_speed_mps", "Launch tower clearance velocity", "m/s", "{:.1f}"),
    ("max_speed_mps", "Maximum velocity", "m/s", "{:.1f}"),
    ("max_mach", "Maximum Mach number", "", "{:.2f}"),
    ("max_acceleration_mps2", "Maximum acceleration", "m/s^2", "{:.1f}"),
    ("static_margin_cal", "Static margin at tower clearance", "cal", "{:.2f}"),
    ("apogee_m", "Apogee altitude", "m", "{:.1f}"),
    ("time_to_apogee_s", "Time to apogee", "s", "{:.2f}"),
    ("flight_time_s", "Total flight time", "s", "{:.1f}"),
    ("landing_speed_mps", "Landing speed", "m/s", "{:.1f}"),
)


def format_summary(result: FlightResult) -> str:
    lines = []
    for body in result.bodies:
        s = result.summary(body)
        lines.append(f"{result.scenario} flight, body '{body}'" + (" (parachute failed)" if s["parachute_failed"] else ""))
        for key, label, unit, fmt in SUMMARY_ROWS:
            lines.append(f"  {label:<36} {fmt.format(s[key]):>10} {unit}")
        lines.append(f"  {'Landing position [E, N]':<36} [{s['landing_east_m']:.1f}, {s['landing_north_m']:.1f}] m")
    return "\n".join(lines)


def _fly(args):
    if args.bag and not 0 < args.rate <= MAX_RATE_HZ:
        raise InputError("--rate", "", f"must be above 0 and at most {MAX_RATE_HZ:g} Hz, got {args.rate}")
    if args.bag and Path(args.bag).exists() and (not Path(args.bag).is_dir() or any(Path(args.bag).iterdir())):
        raise InputError(args.bag, "", "the bag directory exists and is not empty")
    if args.out and Path(args.out).exists() and not Path(args.out).is_dir():
        raise InputError(args.out, "", "--out names a file; it must be a directory (made if absent)")
    config, atmosphere = description(args.config, args.wind)
    result = fly(config, atmosphere, scenario=args.scenario)
    for key, message in sanity.after_flight(config, result):
        warn(config.source, key, message)
    written = []
    if args.out:
        written += write_csv(result, args.out)
        written.append(write_summary(result, args.out))
        if args.plot:
            from rocket_sim.io.plots import plot_flight
            written += plot_flight(result, args.out)
    if args.bag:
        from rocket_sim.ros.export import export_bag
        try:
            written.append(export_bag(result, config.site, args.bag, args.rate))
        except OSError as exc:
            raise InputError(args.bag, "", f"cannot write the bag ({exc})") from None
    if args.json:
        print(json.dumps(summary_json(result)))
    else:
        print(format_summary(result))
        for path in written:
            print(f"wrote {path}")
    return 0


def _demo(args):
    from rocket_sim.io.profile import default_forecast_path
    args.config, args.scenario, args.json, args.plot, args.bag = None, None, False, True, None
    args.wind = str(default_forecast_path())
    args.out = args.out or "out/demo"
    print(f"Flying the embedded demonstration rocket {default_rocket_path().name} in the embedded forecast "
          f"({default_forecast_path().name})")
    status = _fly(args)
    if status or args.no_ros:
        return status
    from rocket_sim.ros.launch import main as launch
    from rocket_sim.ros.launch import package_share
    bag = Path("bags") / time.strftime("demo_%Y%m%dT%H%M%S")
    print(f"\nROS 2 graph (weather, recorder, flight_sim) at {args.real_time_factor:g}x real time, recording {bag}")
    return launch([str(package_share("rocket_sim") / "launch_configs" / "sim.launch.yaml"), f"bag:={bag}",
                   f"real_time_factor:={args.real_time_factor}"])


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fly", help="fly one deterministic flight and print its summary")
    p.add_argument("config", nargs="?", help="rocket description YAML or OpenRocket design .ork (default: the "
                                             "embedded demo rocket)")
    p.add_argument("--wind", metavar="PROFILE", help="atmosphere/wind profile, CSV or YAML")
    p.add_argument("--scenario", choices=sorted(SCENARIOS), help="default: two_stage with stages, else simple")
    p.add_argument("--out", metavar="DIR", help="write CSV time histories, events and summary.json here")
    p.add_argument("--plot", action="store_true", help="with --out, also write PNG plots")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--bag", metavar="DIR", help="also write the flight_sim topics to a rosbag2 MCAP bag (needs rclpy)")
    p.add_argument("--rate", type=float, default=100.0, help="telemetry rate of --bag, Hz")
    p.set_defaults(func=_fly)
    p = sub.add_parser("demo", help="fly the embedded demo rocket (CSV and plots in out/demo), then run the "
                                    "ROS 2 graph and record a bag")
    p.add_argument("--out", metavar="DIR")
    p.add_argument("--real-time-factor", type=float, default=5.0)
    p.add_argument("--no-ros", action="store_true", help="only the library part")
    p.set_defaults(func=_demo)
