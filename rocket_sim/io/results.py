"""Flight results to files: CSV time histories and events, JSON summary (each written atomically,
rocket_sim.io.files)."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from rocket_sim.flight.result import OUTPUT_COLUMNS, FlightResult
from rocket_sim.io.files import atomic_open, output_directory


def write_csv(result: FlightResult, directory: Path) -> list[Path]:
    """<body>.csv (time histories, OUTPUT_COLUMNS plus phase) and events.csv; returns the paths."""
    directory = Path(directory)
    output_directory(directory)
    paths = []
    for name, body in result.bodies.items():
        history, phases = body.history()
        path = directory / f"{name}.csv"
        with atomic_open(path) as fh:
            writer = csv.writer(fh)
            writer.writerow([*OUTPUT_COLUMNS, "phase"])
            for row, phase in zip(history, phases):
                writer.writerow([f"{v:.9g}" for v in row] + [phase])
        paths.append(path)
    path = directory / "events.csv"
    with atomic_open(path) as fh:
        writer = csv.writer(fh)
        writer.writerow(["body", "event", "t", "x", "y", "z", "vx", "vy", "vz"])
        for ev in result.events:
            writer.writerow([ev.body, ev.name, f"{ev.t:.9g}", *(f"{v:.9g}" for v in (*ev.position, *ev.velocity))])
    paths.append(path)
    return paths


def summary_json(result: FlightResult) -> dict:
    """The main body's summary with the events, as a JSON-ready dict (NaN becomes null)."""
    summary = {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in result.summary().items()}
    summary["events"] = [ev.as_dict() for ev in result.events]
    return summary


def write_summary(result: FlightResult, directory: Path) -> Path:
    path = Path(directory) / "summary.json"
    with atomic_open(path) as fh:
        json.dump(summary_json(result), fh, indent=2)
    return path
