"""Commands that learn from a fleet of real flights: ``rocket-sim wind learn`` (the wind model) and
``rocket-sim calibrate`` (the parameter uncertainty)."""
from __future__ import annotations

import argparse
import json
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


def add_wind_learn(wind: argparse._SubParsersAction) -> None:
    p = wind.add_parser("learn", help="fit the wind model to a fleet's real pairs: ERA5 persistence errors, the "
                                      "lead chosen by the wind its descent tracks measured")
    p.add_argument("fleet", nargs="?", metavar="FLEET.yaml", help="fleet file (default: the shipped fleet)")
    p.add_argument("-o", "--output", required=True, metavar="MODEL")
    p.add_argument("--json", action="store_true", help="print the leads tried as JSON")
    p.set_defaults(func=wind_learn)
