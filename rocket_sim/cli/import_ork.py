"""``rocket-sim import``: an OpenRocket design (.ork) written as a rocket description YAML."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rocket_sim.io.errors import InputError
from rocket_sim.io.files import write_text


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


def add_parsers(sub: argparse._SubParsersAction) -> None:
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
