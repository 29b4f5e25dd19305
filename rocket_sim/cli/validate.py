"""``rocket-sim validate``: NDRT 2020 against its log, OpenRocket designs against OpenRocket's own
simulations, the fleet against its logs and GNSS tracks (and leave-one-out)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rocket_sim.cli.common import bounded, plain
from rocket_sim.io.files import output_directory, write_text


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
    written = [write_text(out / "fleet.json", json.dumps(report, indent=2, default=plain))]
    if predicted:
        written.append(plot_leave_one_out(predicted, out / "leave_one_out.png"))
    if args.json:
        print(json.dumps(report, default=plain))
    else:
        print(format_fleet(rows))
        if predicted:
            print(f"\nleave-one-out ({args.loo} flights each, learned from the other flights):")
            print(loo.format_loo(predicted))
    for path in written:
        print(f"wrote {path}", file=sys.stderr if args.json else sys.stdout)
    return 0


def _validate(args):
    if args.fleet:
        return _validate_fleet(args)
    if args.openrocket:
        from rocket_sim.analysis.validation import format_openrocket, openrocket
        rows = openrocket(args.openrocket, args.simulation, args.motor)
        return _report_rows(args, rows, format_openrocket(rows), Path(args.openrocket).stem + ".json")
    from rocket_sim.analysis.validation import ndrt_2020, plot_ndrt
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


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="fly NDRT 2020 and compare with its flight log (Raven, ERA5 weather); "
                                        "or --openrocket FILE.ork against OpenRocket's stored simulations")
    p.add_argument("--out", metavar="DIR", help="write the figures (JSON) and the overlay plot here")
    p.add_argument("--json", action="store_true")
    p.add_argument("--openrocket", metavar="FILE.ork", help="instead: this project against the design's stored "
                                                            "OpenRocket simulations")
    p.add_argument("--simulation", metavar="NAME", help="with --openrocket: only this stored simulation")
    p.add_argument("--motor", metavar="FILE.eng", help="with --openrocket: the motor's RASP file, for a design whose "
                                                       "simulations do not store its thrust and mass")
    p.add_argument("--fleet", nargs="?", const=True, metavar="FLEET.yaml",
                   help="instead: every flight of a fleet file (default: the shipped fleet) against its log and "
                        "GNSS track: apogee, descent rate under each canopy, landing miss; then each predicted "
                        "leave-one-out (figures, fleet.json and leave_one_out.png in --out, default out/fleet)")
    p.add_argument("--loo", type=bounded(int, 0, 100000), default=200, metavar="N",
                   help="with --fleet: Monte Carlo flights per leave-one-out prediction (default 200; 0: none)")
    p.add_argument("--apply-bias", action="store_true",
                   help="with --fleet: centre each prediction on the other flights' mean factors (rocket-sim calibrate)")
    p.set_defaults(func=_validate)
