"""``rocket-sim calibrate``: the factors that make each flight of a fleet meet its log, and their spread
as the Monte Carlo's parameter uncertainty."""
from __future__ import annotations

import argparse
import json
import math
import sys

from rocket_sim.cli.common import add_fleet_command, fleet_argument


def calibrate(args: argparse.Namespace) -> int:
    from rocket_sim.analysis.calibration import calibrate_fleet
    from rocket_sim.analysis.fleet import default_fleet_path
    from rocket_sim.io.uncertainty import save_uncertainty
    from rocket_sim.stochastic.uncertainty import from_factors
    fleet = args.fleet or default_fleet_path()
    rows = calibrate_fleet(fleet_argument(args), lambda name: print(f"calibrating {name}", file=sys.stderr))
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


def add_parsers(sub: argparse._SubParsersAction) -> None:
    add_fleet_command(sub, "calibrate", "the factors that make each fleet flight meet its log, and their mean and spread "
                  "as Monte Carlo uncertainty", "UNCERTAINTY.json", "print the factors and the uncertainty as JSON",
                  calibrate)
    sub.choices["calibrate"].add_argument("--apply-bias", action="store_true",
                                          help="centre the draws on the fleet's mean factors where significant "
                                               "(default: the spread only, the mean reported)")
