"""Measured or published drag curves: CSV with a header ``mach`` and either ``c_d`` or both
``c_d_power_on`` and ``c_d_power_off``. At zero angle of attack C_D is the axial coefficient C_A."""
import csv
from pathlib import Path

import numpy as np

from rocket_sim.core.tables import Table, TableError
from rocket_sim.io.errors import InputError, read_input


def load_drag_curve(path):
    """(C_A power on, C_A power off or None) Tables over Mach."""
    path = Path(path)
    rows = list(csv.DictReader(line for line in read_input(path, "drag curve").splitlines() if line.strip()))
    if not rows:
        raise InputError(path, "", "empty drag curve")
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
    try:
        tables = [Table({"mach": mach}, column(name)) for name in names]
    except TableError as exc:
        raise InputError(path, "mach", str(exc)) from None
    return (tables[0], tables[1] if len(tables) > 1 else None)
