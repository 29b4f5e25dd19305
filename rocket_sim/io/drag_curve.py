"""Measured or published drag curves: CSV with a header ``mach`` and either ``c_d`` or both
``c_d_power_on`` and ``c_d_power_off``, or without a header: columns mach, c_d (and c_d power off).
At zero angle of attack C_D is the axial coefficient C_A. Rows out of Mach order are sorted, and
repeated Mach numbers averaged, with a warning."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from rocket_sim.core.tables import Table, TableError
from rocket_sim.io.errors import InputError, read_input, warn

HEADERLESS = {2: ("mach", "c_d"), 3: ("mach", "c_d_power_on", "c_d_power_off")}


def _is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def load_drag_curve(path: str | Path) -> tuple[Table, Table | None]:
    """(C_A power on, C_A power off or None) Tables over Mach."""
    path = Path(path)
    lines = [line for line in read_input(path, "drag curve").splitlines() if line.strip() and not line.startswith("#")]
    if not lines:
        raise InputError(path, "", "empty drag curve")
    first = next(csv.reader(lines[:1]))
    if all(_is_number(v) for v in first):
        if len(first) not in HEADERLESS:
            raise InputError(path, "line 1", f"a drag curve without a header has 2 or 3 columns (mach, c_d[, c_d power "
                                             f"off]); found {len(first)}")
        lines = [",".join(HEADERLESS[len(first)])] + lines
    rows = list(csv.DictReader(lines))
    if not rows:
        raise InputError(path, "", "no data rows (expected mach and c_d columns)")
    header = set(rows[0])
    if "mach" not in header:
        raise InputError(path, "mach", "missing column")
    names = ["c_d"] if "c_d" in header else ["c_d_power_on", "c_d_power_off"]
    for name in names:
        if name not in header:
            raise InputError(path, name, "missing column: give c_d, or c_d_power_on and c_d_power_off")

    def column(name):
        try:
            values = np.array([float(r[name]) for r in rows])
        except (TypeError, ValueError):
            raise InputError(path, name, "contains a value that is not a number") from None
        if not np.all(np.isfinite(values)):
            raise InputError(path, name, "contains NaN or infinite values")
        return values

    mach = column("mach")
    curves = [column(name) for name in names]
    if np.any(np.diff(mach) <= 0):
        grid, inverse = np.unique(mach, return_inverse=True)
        repeated = mach.size - grid.size
        curves = [np.bincount(inverse, c) / np.bincount(inverse) for c in curves]
        warn(path, "mach", "Mach numbers out of order, sorted" + (f"; {repeated} repeated, averaged" if repeated else ""))
        mach = grid
    try:
        tables = [Table({"mach": mach}, c) for c in curves]
    except TableError as exc:
        raise InputError(path, "mach", str(exc)) from None
    return (tables[0], tables[1] if len(tables) > 1 else None)
