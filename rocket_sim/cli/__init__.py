"""The ``rocket-sim`` command line: one module per command, each adding its parser; ``main`` runs one
and turns bad input into one line and exit status 2."""
from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from rocket_sim import kernel_cache

kernel_cache.configure()  # before the first kernel is imported: the CLI configures the process

from rocket_sim.io.errors import route_input_warnings  # noqa: E402

COMMANDS = (("fly", ("fly", "demo")), ("launch", ("launch",)), ("describe", ("describe",)),
            ("validate", ("validate",)), ("import_ork", ("import",)), ("montecarlo", ("montecarlo",)),
            ("wind", ("wind",)), ("calibrate", ("calibrate",)), ("compare", ("compare",)),
            ("logs", ("logs", "log2bag")), ("predict", ("predict",)), ("bag", ("bag",)),
            ("bench", ("bench",)))
"""(module of rocket_sim.cli, the commands it adds), in the order ``rocket-sim --help`` lists them."""

USER_ERRORS = (("rocket_sim.io.errors", "InputError"), ("rocket_sim.flight.scenarios", "ScenarioError"),
               ("rocket_sim.flight.blocks", "FlightError"), ("rocket_sim.stochastic.sampling", "SigmaError"),
               ("rocket_sim.stochastic.montecarlo", "SchedulerError"), ("rocket_sim.stochastic.montecarlo", "RunError"))
"""The errors that are the user's input, said in one line (exit 2): looked up among the modules the
command imported (one it did not import cannot have raised its error)."""


def _modules(argv: Sequence[str]) -> list[str]:
    """The command modules to import: the one whose command ``argv`` runs (a process imports what its
    command needs, no more: start-up), or all of them to list them."""
    first = next((a for a in argv if not a.startswith("-")), None)
    chosen = [module for module, names in COMMANDS if first in names]
    return chosen or [module for module, _ in COMMANDS]


def build_parser(modules: Sequence[str] | None = None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rocket-sim", description="Stochastic 6-DOF flight simulator for passively "
                                                                    "controlled high-power rockets.")
    sub = parser.add_subparsers(dest="command", required=True)
    for module in modules or [m for m, _ in COMMANDS]:
        importlib.import_module(f"rocket_sim.cli.{module}").add_parsers(sub)
    return parser


def _is_user_error(exc: BaseException) -> bool:
    return any(module in sys.modules and isinstance(exc, getattr(sys.modules[module], name))
               for module, name in USER_ERRORS)


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(_modules(argv)).parse_args(argv)
    # Input warnings as one stderr line each: 'rocket-sim: warning: FILE: KEY: WHAT WAS DONE'.
    route_input_warnings(lambda message: print(f"rocket-sim: warning: {message}", file=sys.stderr))
    try:
        return args.func(args)
    except Exception as exc:
        if not _is_user_error(exc):
            raise
        print(f"rocket-sim: error: {exc}", file=sys.stderr)
        return 2
