"""The ``rocket-sim`` command line: one module per command, each adding its parser; ``main`` runs one
and turns bad input into one line and exit status 2."""
from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from rocket_sim import kernel_cache

kernel_cache.configure()  # before the first kernel is imported: the CLI configures the process

from rocket_sim.cli import (  # noqa: E402
    bag,
    bench,
    calibrate,
    compare,
    describe,
    fly,
    import_ork,
    launch,
    logs,
    montecarlo,
    validate,
    wind,
)
from rocket_sim.flight.blocks import FlightError  # noqa: E402
from rocket_sim.flight.scenarios import ScenarioError  # noqa: E402
from rocket_sim.io.errors import InputError, route_input_warnings  # noqa: E402
from rocket_sim.stochastic.montecarlo import RunError, SchedulerError  # noqa: E402
from rocket_sim.stochastic.sampling import SigmaError  # noqa: E402

COMMANDS = (fly, launch, describe, validate, import_ork, montecarlo, wind, calibrate, compare, logs, bag, bench)
"""In the order ``rocket-sim --help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rocket-sim", description="Stochastic 6-DOF flight simulator for passively "
                                                                    "controlled high-power rockets.")
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parsers(sub)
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
