"""Featherweight Raven CSV exports: channel pairs of a time column and a value column, each at its own
rate, e.g. ``Time-Axial Accel (Gs)``, ``Axial Accel (Gs)``, then ``Time (s)``, ``Altitude (Ft-AGL)``.
Flags columns (``bILBA``) are ignored. Accelerations in g, altitude in feet above the ground."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from rocket_sim.io.errors import InputError, check_input_file
from rocket_sim.io.logs.flight_log import G0, FlightLog

FEET = 0.3048
ACCEL, ACCEL_TIME = "Axial Accel (Gs)", "Time-Axial Accel (Gs)"
ALTITUDE, ALTITUDE_TIME = "Altitude (Ft-AGL)", "Time (s)"


def load_raven(path: str | Path) -> FlightLog:
    path = check_input_file(path, "Raven log")
    try:
        with open(path, newline="", errors="replace") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise InputError(path, "", f"cannot read Raven log ({exc.strerror})") from None
    if not rows:
        raise InputError(path, "", "empty file")
    header = [h.strip() for h in rows[0]]
    for name in (ACCEL_TIME, ACCEL, ALTITUDE_TIME, ALTITUDE):
        if name not in header:
            raise InputError(path, name, f"missing column (found: {', '.join(header)})")

    def channel(time_name, value_name):
        it, iv = header.index(time_name), header.index(value_name)
        t, v = [], []
        for number, row in enumerate(rows[1:], start=2):
            if len(row) <= max(it, iv) or not row[it].strip():
                continue
            try:
                t.append(float(row[it]))
                v.append(float(row[iv]))
            except ValueError:
                raise InputError(path, f"row {number}", f"'{value_name}' or its time is not a number") from None
        t, v = np.array(t), np.array(v)
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise InputError(path, time_name, "needs at least two samples in increasing time")
        return t, v

    accel_t, accel = channel(ACCEL_TIME, ACCEL)
    baro_t, altitude = channel(ALTITUDE_TIME, ALTITUDE)
    force = np.full((accel.size, 3), np.nan)
    force[:, 2] = accel * G0
    return FlightLog(str(path), accel_time=accel_t, specific_force=force, baro_time=baro_t, altitude=altitude * FEET,
                     warnings=["Raven: lateral accelerometer axes not recorded"])
