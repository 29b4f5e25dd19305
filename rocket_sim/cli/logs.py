"""``rocket-sim logs identify`` (what a log is and how its columns are read) and ``rocket-sim log2bag``
(a log on the avionics topics of an MCAP bag)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rocket_sim.io.errors import InputError
from rocket_sim.io.files import write_text
from rocket_sim.io.logs import KINDS


def log2bag_cmd(args: argparse.Namespace) -> int:
    from rocket_sim.io.logs import load_log
    from rocket_sim.ros.log_bag import log_to_bag
    log = load_log(args.log, args.kind, args.columns)
    if args.gnss:
        from rocket_sim.io.logs.gnss import attach_track, load_gnss
        attach_track(log, load_gnss(args.gnss))
    for warning in log.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    try:
        print(f"wrote {log_to_bag(log, args.output)}")
    except OSError as exc:
        raise InputError(args.output, "", str(exc)) from None
    return 0


def identify_cmd(args: argparse.Namespace) -> int:
    """What a log is and how each of its columns is read; with -o, that as a column map to edit."""
    import yaml

    from rocket_sim.io.logs import identify
    found = identify(args.file)
    if args.json:
        print(json.dumps({"format": found.format, "title": found.title, "column_map": found.column_map,
                          "notes": found.notes, "assumed": found.assumed, "gnss": found.gnss}))
    else:
        print(f"{args.file}: {found.title} ({found.format})")
        for note in found.notes:
            print(f"  - {note}")
        for note in found.assumed:
            print(f"  ! assumed: {note}")
    if args.output:
        if found.format == "gnss":
            raise InputError(args.file, "", "a GNSS track has no column map: give it with --gnss")
        header = [f"# Column map of {Path(args.file).name}: {found.title}, as rocket-sim logs identify read it.",
                  "# Edit and give it with --columns.", *(f"#   {note}" for note in found.notes),
                  *(f"#   ASSUMED: {note}" for note in found.assumed), ""]
        text = "\n".join(header) + yaml.safe_dump(found.column_map, sort_keys=False, allow_unicode=True)
        print(f"wrote {write_text(args.output, text)}", file=sys.stderr if args.json else sys.stdout)
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("logs", help="flight logs: identify a file's format and how its columns are read")
    logs = p.add_subparsers(dest="logs_command", required=True)
    q = logs.add_parser("identify", help="say what a log is, how each column maps (units, gravity convention), "
                        "and with -o write that as a column map to edit")
    q.add_argument("file")
    q.add_argument("-o", "--output", metavar="MAP.yaml", help="write the column map")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=identify_cmd)
    p = sub.add_parser("log2bag", help="a flight log to a rosbag2 MCAP bag of avionics topics")
    p.add_argument("log")
    p.add_argument("-o", "--output", required=True, metavar="DIR")
    p.add_argument("--kind", help="log format, when it is not recognised from the file: " + ", ".join(KINDS))
    p.add_argument("--columns", help="YAML column map for the log")
    p.add_argument("--gnss", metavar="TRACK.csv", help="the flight computer's GNSS track, on /navsat/fix")
    p.set_defaults(func=log2bag_cmd)
