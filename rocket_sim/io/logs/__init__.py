"""Flight-computer logs read into one FlightLog form."""
from __future__ import annotations

from pathlib import Path

from rocket_sim.io.errors import InputError, read_input
from rocket_sim.io.logs.columns import ALTOS, CATS, RDAS, load_column_map, load_mapped
from rocket_sim.io.logs.flight_log import FlightLog, detect_launch
from rocket_sim.io.logs.raven import load_raven

PRESETS = {"cats": CATS, "rdas": RDAS, "altos": ALTOS}


def load_log(path: str | Path, kind: str | None = None, columns: str | Path | None = None) -> FlightLog:
    """A FlightLog from ``path``: ``kind`` raven, cats, rdas or altos (recognised from the header when
    omitted), or a YAML column map ``columns`` for any other CSV."""
    path = Path(path)
    if columns is not None:
        return load_mapped(path, load_column_map(columns))
    if kind is None:
        lines = read_input(path, "log", errors="replace").splitlines()
        if not lines:
            raise InputError(path, "", "the log is empty")
        first = lines[0]
        if "Axial Accel (Gs)" in first:
            kind = "raven"
        elif first.startswith("ts,id,Ax"):
            kind = "cats"
        elif "acceleration" in first and "height" in first:
            kind = "altos"
        else:
            raise InputError(path, "", "unrecognised log format: give --kind or a --columns map")
    if kind == "raven":
        return load_raven(path)
    if kind not in PRESETS:
        raise InputError(path, "", f"unknown log kind '{kind}' (known: raven, {', '.join(PRESETS)})")
    return load_mapped(path, PRESETS[kind])


__all__ = ["FlightLog", "PRESETS", "detect_launch", "load_log", "load_raven"]
