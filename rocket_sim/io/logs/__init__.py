"""Flight-computer logs read into one FlightLog form."""
from __future__ import annotations

from pathlib import Path

from rocket_sim.io.errors import InputError
from rocket_sim.io.logs.columns import RDAS, _read_csv, load_column_map, load_mapped
from rocket_sim.io.logs.flight_log import FlightLog, detect_launch
from rocket_sim.io.logs.formats import FORMATS, NAMES, Identified, Table, identify_table

KINDS = (*NAMES, "rdas")
"""What ``kind`` may name: the recognised formats, and R-DAS (its columns vary by unit: a starting map)."""


def identify(path: str | Path, kind: str | None = None) -> Identified:
    """What log ``path`` is (``kind`` to insist on one), with the column map that reads it."""
    path = Path(path)
    header, rows = _read_csv(path)
    return identify_table(Table(path, header, rows), kind)


def load_log(path: str | Path, kind: str | None = None, columns: str | Path | None = None) -> FlightLog:
    """A FlightLog from ``path``: its format recognised from its content (or named by ``kind``), or
    read by the YAML column map ``columns``. A log that also holds a GNSS track (AltOS TeleMega, a
    ``t,alt,lat,lon`` file) gets it attached."""
    path = Path(path)
    if columns is not None:
        log = load_mapped(path, load_column_map(columns))
        log.format = f"the column map {Path(columns).name}"
        return log
    if kind == "rdas":
        log = load_mapped(path, RDAS)
        log.format = "an AED R-DAS export (the starting map)"
        return log
    header, rows = _read_csv(path)
    table = Table(path, header, rows)
    found = identify_table(table, kind)
    if found.format == "gnss":
        raise InputError(path, "", "a GNSS track, not a flight computer's log: give it with --gnss")
    log = load_mapped(path, found.column_map, table=(header, rows))
    log.format = found.title
    log.warnings[:0] = found.assumed
    if found.gnss:
        from rocket_sim.io.logs.gnss import attach_track, load_gnss
        attach_track(log, load_gnss(path))
    return log


__all__ = ["FORMATS", "KINDS", "FlightLog", "Identified", "detect_launch", "identify", "load_log"]
