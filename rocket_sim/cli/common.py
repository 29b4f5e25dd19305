"""What the commands share: reading a description (YAML or OpenRocket), argument types, JSON of numpy."""
from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.core.rocket import FlightConfig
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.io.profile import load_atmosphere


def description(path: str | None, wind: str | None = None) -> tuple[FlightConfig, Atmosphere]:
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


def plain(value: object) -> object:
    """numpy scalars and arrays in JSON."""
    return value.tolist() if hasattr(value, "tolist") else str(value)


def bounded(kind: type, low: float, high: float) -> Callable[[str], float]:
    """An argparse type: a finite ``kind`` (int or float) in [low, high]."""
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {'an integer' if kind is int else 'a number'}, "
                                             f"got '{text}'") from None
        if not (math.isfinite(value) and low <= value <= high):
            raise argparse.ArgumentTypeError(f"must be from {low:{'d' if kind is int else 'g'}} to "
                                             f"{high:{'d' if kind is int else 'g'}}, got {text}")
        return value
    return parse


def fleet_argument(args: argparse.Namespace) -> list:
    from rocket_sim.analysis.fleet import default_fleet_path, load_fleet
    return load_fleet(args.fleet or default_fleet_path())


def add_fleet_command(parsers: argparse._SubParsersAction, name: str, help_text: str, output: str, json_help: str,
                      func: Callable[[argparse.Namespace], int]) -> argparse.ArgumentParser:
    """A command reading a fleet file (default: the shipped fleet), writing ``output``; its parser."""
    p = parsers.add_parser(name, help=help_text)
    p.add_argument("fleet", nargs="?", metavar="FLEET.yaml", help="fleet file (default: the shipped fleet)")
    p.add_argument("-o", "--output", required=True, metavar=output)
    p.add_argument("--json", action="store_true", help=json_help)
    p.set_defaults(func=func)
    return p


@contextmanager
def progress_bar(label: str, unit: str, enabled: bool = True) -> Iterator[Callable[[int, int], None] | None]:
    """A ``progress(done, total)`` callback drawing a bar on stderr (tqdm: rate and time left), closed
    with a final line when the block ends; None when not ``enabled`` (``--json`` runs)."""
    if not enabled:
        yield None
        return
    from tqdm import tqdm
    bar = None

    def update(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=total, unit=unit, desc=label, leave=True, mininterval=0.2, file=sys.stderr)
        bar.update(done - bar.n)
    try:
        yield update
    finally:
        if bar is not None:
            bar.close()
