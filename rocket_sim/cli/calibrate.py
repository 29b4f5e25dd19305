"""Commands that learn from a fleet of real flights: ``rocket-sim wind learn`` (the wind model) and
``rocket-sim calibrate`` (the parameter uncertainty)."""
from __future__ import annotations

import argparse
import json
import math
import sys

from rocket_sim.analysis.fleet import default_fleet_path, load_fleet
from rocket_sim.io.wind_pairs import save_wind_model


def _fleet(args):
    return load_fleet(args.fleet or default_fleet_path())


def wind_learn(args: argparse.Namespace) -> int:
    from rocket_sim.analysis.fleet_wind import learn_wind_model
    print("measuring the wind on the fleet's descent tracks and fitting the ERA5 persistence pairs", file=sys.stderr)
    model, rows = learn_wind_model(_fleet(args))
    save_wind_model(model, args.output)
    if args.json:
        print(json.dumps({"leads": rows, "chosen_lead_h": model.lead_time_h, "output": str(args.output)}, indent=2))
    else:
        print(f"{'lead h':>7} {'pairs':>6} {'track drift chi2/dof':>21}")
        for row in rows:
            mark = "  <- chosen" if row["lead_h"] == model.lead_time_h else ""
            print(f"{row['lead_h']:>7g} {row['persistence_pairs']:>6d} {row['chi2_per_dof']:>21.2f}{mark}")
        print(f"wrote {args.output}")
    return 0


def calibrate(args: argparse.Namespace) -> int:
    from rocket_sim.analysis.calibration import calibrate_fleet, print_progress
    from rocket_sim.io.uncertainty import save_uncertainty
    from rocket_sim.stochastic.uncertainty import from_factors
    fleet = args.fleet or default_fleet_path()
    rows = calibrate_fleet(load_fleet(fleet), print_progress)
    uncertainty = from_factors(rows, description=f"learned by rocket-sim calibrate from {fleet}",
                               apply_bias=args.apply_bias)
    save_uncertainty(uncertainty, args.output)
    if args.json:
        print(json.dumps({"flights": rows, **uncertainty.to_dict()}, indent=2))
        return 0
    print(format_factors(rows))
    print()
    print(f"{'parameter':<16} {'mean':>8} {'sigma':>8}  source")
    for name, entry in uncertainty.to_dict()["parameters"].items():
        print(f"{name:<16} {entry['mean']:>8.4f} {entry['sigma']:>8.4f}  {entry['source']}")
    print(f"wrote {args.output}")
    return 0


def format_factors(rows: list[dict]) -> str:
    lines = [f"{'flight':<12} {'apogee log m':>12} {'sim m':>8} {'c_a':>7} {'azimuth deg':>12} {'elevation deg':>14}"
             "  c_d per canopy"]
    for row in rows:
        angles = [f"{math.degrees(row[k]):>{w}.1f}" if k in row else f"{'-':>{w}}"
                  for k, w in (("tower_azimuth", 12), ("tower_elevation", 14))]
        canopies = ", ".join(f"{k} {v:.3f}" for k, v in row["c_d"].items()) or "-"
        lines.append(f"{row['flight']:<12} {row['apogee_logged_m']:>12.1f} {row['apogee_simulated_m']:>8.1f} "
                     f"{row['c_a']:>7.3f} {angles[0]} {angles[1]}  {canopies}")
    return "\n".join(lines)


def _fleet_parser(parsers: argparse._SubParsersAction, name: str, help_text: str, output: str, json_help: str,
                  func) -> None:
    p = parsers.add_parser(name, help=help_text)
    p.add_argument("fleet", nargs="?", metavar="FLEET.yaml", help="fleet file (default: the shipped fleet)")
    p.add_argument("-o", "--output", required=True, metavar=output)
    p.add_argument("--json", action="store_true", help=json_help)
    p.set_defaults(func=func)


def add_parsers(sub: argparse._SubParsersAction) -> None:
    _fleet_parser(sub, "calibrate", "the factors that make each fleet flight meet its log, and their mean and spread "
                  "as Monte Carlo uncertainty", "UNCERTAINTY.json", "print the factors and the uncertainty as JSON",
                  calibrate)
    sub.choices["calibrate"].add_argument("--apply-bias", action="store_true",
                                          help="centre the draws on the fleet's mean factors where significant "
                                               "(default: the spread only, the mean reported)")


def add_wind_learn(wind: argparse._SubParsersAction) -> None:
    _fleet_parser(wind, "learn", "fit the wind model to a fleet's real pairs: ERA5 persistence errors, the lead "
                  "chosen by the wind its descent tracks measured", "MODEL", "print the leads tried as JSON", wind_learn)
