"""The ``rocket-sim`` command line."""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from rocket_sim.bag_command import add_parsers as add_bag_parsers
from rocket_sim.compare_command import add_parsers as add_compare_parsers
from rocket_sim.fleet_command import add_parsers as add_fleet_parsers
from rocket_sim.flight import sanity
from rocket_sim.flight.blocks import FlightError
from rocket_sim.flight.result import FlightResult
from rocket_sim.flight.scenarios import SCENARIOS, ScenarioError, fly
from rocket_sim.flight.telemetry import MAX_RATE_HZ
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.io.errors import InputError, route_input_warnings, warn
from rocket_sim.io.files import output_directory, write_text
from rocket_sim.io.profile import load_atmosphere
from rocket_sim.io.results import summary_json, write_csv, write_summary
from rocket_sim.mc_command import add_parsers as add_stochastic_parsers
from rocket_sim.mc_command import bounded
from rocket_sim.stochastic.montecarlo import RunError, SchedulerError
from rocket_sim.stochastic.sampling import SigmaError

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
    config, atmosphere = _description(args.config, args.wind)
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


def _description(path, wind=None):
    """(FlightConfig, Atmosphere) of a rocket description: YAML, or an OpenRocket design (.ork) flown
    in its first stored simulation's conditions; ``wind`` (a profile file) replaces the weather."""
    if path and Path(path).suffix.lower() == ".ork":
        from rocket_sim.io.openrocket import atmosphere, load_ork
        config, imported = load_ork(path)
        for warning in imported.warnings:
            print(f"rocket-sim: {Path(path).name}: {warning}", file=sys.stderr)
        return config, load_atmosphere(wind, config.site) if wind else atmosphere(imported)
    config = load_rocket(path or default_rocket_path())
    return config, load_atmosphere(wind or config.weather, config.site)


def _import(args):
    from rocket_sim.io.config import rocket_from_data
    from rocket_sim.io.openrocket import import_ork, to_yaml, weather_profile
    out = Path(args.output)
    if out.exists() and out.is_dir():
        raise InputError(out, "", "-o names a directory; give the YAML file to write")
    imported = import_ork(args.file, args.motor, args.simulation, args.drag)
    rocket_from_data(imported.data, Path(args.file), Path(args.file).resolve().parent)  # valid before written
    profile, text = weather_profile(imported)
    written = []
    if profile is not None:
        weather = out.with_name(f"{out.stem}_weather.csv")
        imported.data["launch"]["weather"] = weather.name
        speed = imported.wind[0] if imported.wind else 0.0
        air = (f"; launch {imported.launch_air[0]:g} K, {imported.launch_air[1]:g} Pa (extended ISA)"
               if imported.launch_air else "")
        imported.notes[("launch", "weather")] = f"the simulation's steady wind, {speed:g} m/s{air}"
        written.append(write_text(weather, text))
    written.insert(0, write_text(out, to_yaml(imported)))
    for warning in imported.warnings:
        print(f"rocket-sim: {Path(args.file).name}: {warning}", file=sys.stderr)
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


def _launch(args):
    from rocket_sim.ros.launch import main as launch
    return launch([args.file, *args.arguments])


def _describe(args):
    from rocket_sim.describe import format_description
    config, _ = _description(args.config)
    print(format_description(config))
    if args.plot:
        from rocket_sim.io.plots import plot_profile
        out = Path(args.out)
        output_directory(out)
        rockets = [config.rocket] + ([config.stages.upper, config.stages.booster] if config.stages else [])
        for rocket in rockets:
            print(f"wrote {plot_profile(rocket, out / f'{rocket.name}_profile.png')}")
    return 0


def _report_rows(args, rows, text, name):
    """Validation rows: JSON or the readable ``text`` on stdout, and with --out the JSON as ``name``."""
    print(json.dumps(rows) if args.json else text)
    if args.out:
        output_directory(args.out)
        print(f"wrote {write_text(Path(args.out) / name, json.dumps(rows, indent=2))}",
              file=sys.stderr if args.json else sys.stdout)
    return 0


def _validate_fleet(args):
    from rocket_sim.analysis import loo
    from rocket_sim.analysis.fleet import compare_flight, default_fleet_path, flown, format_fleet, load_fleet
    from rocket_sim.io.plots import plot_leave_one_out
    fleet = load_fleet(default_fleet_path() if args.fleet is True else args.fleet)
    rows, flights = [], flown(fleet)
    for k, flight in enumerate(flights):
        print(f"flying {flight.name} ({k + 1} of {len(flights)})", file=sys.stderr)
        rows.append(compare_flight(flight))
    predicted = [] if args.loo == 0 else loo.leave_one_out(fleet, n=args.loo, apply_bias=args.apply_bias,
                                                           progress=lambda text: print(text, file=sys.stderr))
    report = {"flights": rows, "leave_one_out": [loo.without_arrays(r) for r in predicted],
              "summary": loo.summary(predicted) if predicted else {}}
    out = Path(args.out or "out/fleet")
    output_directory(out)
    written = [write_text(out / "fleet.json", json.dumps(report, indent=2, default=_plain))]
    if predicted:
        written.append(plot_leave_one_out(predicted, out / "leave_one_out.png"))
    if args.json:
        print(json.dumps(report, default=_plain))
    else:
        print(format_fleet(rows))
        if predicted:
            print(f"\nleave-one-out ({args.loo} flights each, learned from the other flights):")
            print(loo.format_loo(predicted))
    for path in written:
        print(f"wrote {path}", file=sys.stderr if args.json else sys.stdout)
    return 0


def _plain(value):
    """numpy scalars and arrays in JSON."""
    return value.tolist() if hasattr(value, "tolist") else str(value)


def _validate(args):
    if args.fleet:
        return _validate_fleet(args)
    if args.openrocket:
        from rocket_sim.validation import format_openrocket, openrocket
        rows = openrocket(args.openrocket, args.simulation)
        return _report_rows(args, rows, format_openrocket(rows), Path(args.openrocket).stem + ".json")
    from rocket_sim.validation import ndrt_2020, plot_ndrt
    figures, result, log = ndrt_2020()
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"  {key:<36} {value:10.2f}")
    if args.out:
        out = Path(args.out)
        output_directory(out)
        write_text(out / "ndrt_2020.json", json.dumps(figures, indent=2))
        path = plot_ndrt(figures, result, log, out / "ndrt_2020_overlay.png")
        if not args.json:
            print(f"wrote {path}")
    return 0


def _bench(args):
    from rocket_sim import benchmark
    if args.compile:
        return benchmark.compile_kernels()
    if args.montecarlo:
        return benchmark.run_montecarlo(args.montecarlo, args.workers, args.rtol)
    if args.ros:
        return benchmark.run_ros(real_time=not args.no_jitter)
    return benchmark.run(repeats=args.repeats)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rocket-sim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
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
    p = sub.add_parser("launch", help="start the nodes of a ROS 2 YAML launch file (where ros2 launch is absent)")
    p.add_argument("file")
    p.add_argument("arguments", nargs="*", metavar="NAME:=VALUE")
    p.set_defaults(func=_launch)
    p = sub.add_parser("describe", help="centre of pressure, centre of mass, static margin and coefficients")
    p.add_argument("config", nargs="?", help="rocket description YAML (default: the embedded demo rocket)")
    p.add_argument("--plot", action="store_true", help="draw the rocket's profile with CP and CM")
    p.add_argument("--out", metavar="DIR", default="out/describe")
    p.set_defaults(func=_describe)
    p = sub.add_parser("validate", help="fly NDRT 2020 and compare with its flight log (Raven, ERA5 weather); "
                                        "or --openrocket FILE.ork against OpenRocket's stored simulations")
    p.add_argument("--out", metavar="DIR", help="write the figures (JSON) and the overlay plot here")
    p.add_argument("--json", action="store_true")
    p.add_argument("--openrocket", metavar="FILE.ork", help="instead: this project against the design's stored "
                                                            "OpenRocket simulations")
    p.add_argument("--simulation", metavar="NAME", help="with --openrocket: only this stored simulation")
    p.add_argument("--fleet", nargs="?", const=True, metavar="FLEET.yaml",
                   help="instead: every flight of a fleet file (default: the shipped fleet) against its log and "
                        "GNSS track: apogee, descent rate under each canopy, landing miss; then each predicted "
                        "leave-one-out (figures, fleet.json and leave_one_out.png in --out, default out/fleet)")
    p.add_argument("--loo", type=bounded(int, 0, 100000), default=200, metavar="N",
                   help="with --fleet: Monte Carlo flights per leave-one-out prediction (default 200; 0: none)")
    p.add_argument("--apply-bias", action="store_true",
                   help="with --fleet: centre each prediction on the other flights' mean factors (rocket-sim calibrate)")
    p.set_defaults(func=_validate)
    p = sub.add_parser("import", help="write an OpenRocket design (.ork) as a rocket description YAML")
    p.add_argument("file", metavar="FILE.ork")
    p.add_argument("-o", "--output", required=True, metavar="ROCKET.yaml")
    p.add_argument("--motor", metavar="FILE.eng", help="the motor's RASP file (default: rebuilt from the "
                                                       "simulation's Thrust and Motor mass)")
    p.add_argument("--simulation", metavar="NAME", help="stored simulation for the motor and the launch "
                                                        "conditions (default: the first with data)")
    p.add_argument("--drag", choices=("estimate", "openrocket"), default="estimate",
                   help="this project's drag estimate (default) or the simulation's OpenRocket drag curve")
    p.set_defaults(func=_import)
    add_stochastic_parsers(sub)
    add_fleet_parsers(sub)
    add_compare_parsers(sub)
    add_bag_parsers(sub)
    p = sub.add_parser("bench", help="print performance figures (single flight, or --montecarlo N)")
    p.add_argument("--repeats", type=int, default=20)
    p.add_argument("--montecarlo", type=int, metavar="N", help="instead: flights/s of N stochastic flights")
    p.add_argument("--ros", action="store_true", help="instead: bag export speed, messages lost at 10x, 20x, 50x "
                                                       "and as fast as possible, flight_sim jitter (6 min)")
    p.add_argument("--no-jitter", action="store_true", help="with --ros: skip the 3-minute real-time jitter run")
    p.add_argument("--compile", action="store_true", help="instead: compile the flight kernels (setup does it)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--rtol", type=float, help="Monte Carlo tolerance (default that of rocket-sim montecarlo)")
    p.set_defaults(func=_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    # Input warnings as one stderr line each: 'rocket-sim: warning: FILE: KEY: WHAT WAS DONE'.
    route_input_warnings(lambda message: print(f"rocket-sim: warning: {message}", file=sys.stderr))
    try:
        return args.func(args)
    except (InputError, ScenarioError, FlightError, SigmaError, SchedulerError, RunError) as exc:
        print(f"rocket-sim: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
