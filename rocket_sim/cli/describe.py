"""``rocket-sim describe``: centres of pressure and mass, static margin and coefficients."""
from __future__ import annotations

import argparse
from pathlib import Path

from rocket_sim.analysis.stability import format_description
from rocket_sim.cli.common import description
from rocket_sim.io.files import output_directory


def _describe(args):
    config, _ = description(args.config)
    print(format_description(config))
    if args.plot:
        from rocket_sim.io.plots import plot_profile
        out = Path(args.out)
        output_directory(out)
        rockets = [config.rocket] + ([config.stages.upper, config.stages.booster] if config.stages else [])
        for rocket in rockets:
            print(f"wrote {plot_profile(rocket, out / f'{rocket.name}_profile.png')}")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("describe", help="centre of pressure, centre of mass, static margin and coefficients")
    p.add_argument("config", nargs="?", help="rocket description YAML (default: the embedded demo rocket)")
    p.add_argument("--plot", action="store_true", help="draw the rocket's profile with CP and CM")
    p.add_argument("--out", metavar="DIR", default="out/describe")
    p.set_defaults(func=_describe)
