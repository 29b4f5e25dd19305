"""Flight logs described by a column map: CATS, R-DAS and AltOS exports and any CSV with a YAML map.

A map names, for each quantity of the FlightLog, the column holding it, its unit, and for
accelerometer and gyro channels the body axis it measures ('+x', '-y', ...: board axes mapped to the
rocket's x yaw, y pitch, z roll towards the nose). Channels may use separate time columns (``time``
per channel) and separate files (``file`` per channel, relative to the map).

    time: {column: ts, unit: s}
    accel: {x: {column: Ax, axis: "+x"}, y: {column: Az, axis: "+y"}, z: {column: Ay, axis: "-z"}, unit: m/s^2}
    gyro: {x: {column: Gx, axis: "+x"}, ..., unit: deg/s}
    pressure: {column: P, unit: Pa, file: baro.csv}
    altitude: {column: height, unit: ft}
"""
from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from rocket_sim.core.atmosphere import pressure_altitude
from rocket_sim.io.errors import InputError, read_input, read_yaml
from rocket_sim.io.logs.flight_log import G0, FlightLog

UNITS = {
    "s": 1.0, "ms": 1e-3, "us": 1e-6,
    "m/s^2": 1.0, "g": G0, "ft/s^2": 0.3048,
    "rad/s": 1.0, "deg/s": math.pi / 180,
    "Pa": 1.0, "hPa": 100.0, "kPa": 1000.0, "mbar": 100.0,
    "m": 1.0, "ft": 0.3048, "m/s": 1.0, "ft/s": 0.3048,
}
AXES = {"x": 0, "y": 1, "z": 2}


def _read_csv(path):
    """Header and rows of a CSV; comment lines start with '#', except a first line that names the
    columns after its '#' (AltosUI writes its header as "#version,serial,flight,...")."""
    text = read_input(path, "log", errors="replace")
    lines = [line for line in text.splitlines() if line.strip()]
    if lines and lines[0].startswith("#") and "," in lines[0]:
        lines[0] = lines[0][1:]
    rows = list(csv.reader(line for line in lines if not line.startswith("#")))
    if len(rows) < 2:
        raise InputError(path, "", "no data rows")
    header = [h.strip() for h in rows[0]]
    return header, rows[1:]


class _Files:
    def __init__(self, default, base):
        self.default, self.base, self.cache = Path(default), Path(base), {}

    def table(self, name):
        path = self.default if name is None else self.base / name
        if path not in self.cache:
            self.cache[path] = _read_csv(path)
        return path, self.cache[path]


def _column(files, spec, where, unit_default=None):
    path, (header, rows) = files.table(spec.get("file"))
    name = spec.get("column")
    if name not in header:
        raise InputError(path, name, f"missing column for {where} (found: {', '.join(header)})")
    unit = spec.get("unit", unit_default)
    if unit not in UNITS:
        raise InputError(path, name, f"unknown unit {unit!r} for {where} (known: {', '.join(UNITS)})")
    k = header.index(name)
    values, bad = [], 0
    for row in rows:
        try:
            values.append(float(row[k]) * UNITS[unit] * float(spec.get("scale", 1.0)) + float(spec.get("offset", 0.0)))
        except (IndexError, ValueError):
            values.append(math.nan)
            bad += 1
    return path, np.array(values), bad


def load_mapped(path: str | Path, column_map: Mapping, base: Path | None = None,
                table: tuple[list[str], list[list[str]]] | None = None) -> FlightLog:
    """FlightLog from the CSV ``path`` (its ``table`` of header and rows, when already read) and a column
    map (dict). With ``repeated_times: last`` in the map, rows that repeat a time are taken as updates of
    one sample and the last is kept (AltosUI writes a row per received packet, several at one time)."""
    files = _Files(path, base or Path(path).parent)
    if table is not None:
        files.cache[Path(path)] = table
    warnings = []
    repeated = column_map.get("repeated_times")

    def times(spec, where):
        tspec = spec.get("time", column_map.get("time"))
        if tspec is None:
            raise InputError(path, "time", "the column map names no time column")
        tspec = dict(tspec, file=tspec.get("file", spec.get("file")))
        p, t, _ = _column(files, tspec, f"{where} time", "s")
        return p, t

    def channel_group(name):
        group = column_map.get(name)
        if group is None:
            return None, None
        first = next(v for k, v in group.items() if k in AXES)
        p, t = times(first, name)
        data = np.full((t.size, 3), np.nan)
        absent = [axis for axis in AXES if group.get(axis) is None]
        if absent:
            warnings.append(f"{name}: axis {', '.join(absent)} not recorded")
        for axis_name in AXES:
            spec = group.get(axis_name)
            if spec is None:
                continue
            _, values, _ = _column(files, dict(spec, unit=spec.get("unit", group.get("unit"))), f"{name}.{axis_name}")
            sign, target = spec.get("axis", f"+{axis_name}")[0], AXES[spec.get("axis", f"+{axis_name}")[1]]
            data[:, target] = values if sign == "+" else -values
        return _clean(p, t, data, name, warnings, repeated)

    def single(name):
        spec = column_map.get(name)
        if spec is None:
            return None, None
        p, t = times(spec, name)
        _, values, _ = _column(files, spec, name)
        return _clean(p, t, values, name, warnings, repeated)

    accel_t, accel = channel_group("accel")
    gyro_t, gyro = channel_group("gyro")
    pressure_t, pressure = single("pressure")
    altitude_t, altitude = single("altitude")
    velocity_t, velocity = single("velocity")
    if accel is None and pressure is None and altitude is None:
        raise InputError(path, "", "the column map names no accelerometer, pressure or altitude channel")
    baro_t = altitude_t if altitude is not None else pressure_t
    if altitude is not None and pressure is not None and pressure.size != altitude.size:
        pressure = None  # on its own clock: the altitude is what the log is compared on
        warnings.append("pressure on another time base than the altitude: the altitude is used")
    return FlightLog(str(path), accel_t, accel, gyro_t, gyro, baro_t, pressure, altitude, velocity_t, velocity,
                     warnings=warnings)


MAX_SPEED = 2000.0
"""m/s: faster than any amateur rocket climbs or falls; an altitude sample that would need more is a
glitch of the sensor or the file."""
MAX_ACCELERATION = 100.0 * G0
"""m/s^2: more than any amateur motor gives; a velocity sample that would need more is a glitch."""
LIMITS = {"altitude": (MAX_SPEED, 20.0), "pressure": (MAX_SPEED, 20.0), "velocity": (MAX_ACCELERATION, 5.0)}
"""Channel -> (the fastest it can change per s, its noise): what _jumps allows."""


def _jumps(t: np.ndarray, y: np.ndarray, rate: float, noise: float) -> np.ndarray:
    """Samples of ``y`` that stand off the median of their neighbours (two each side, as many as there
    are) by more than ``rate`` could cover in that span, plus ``noise``: isolated spikes, and corrupt
    last rows, which have no later neighbours to hide among."""
    n = y.size
    if n < 3:
        return np.zeros(n, bool)
    shifts = (-2, -1, 1, 2)
    padded, times = np.pad(y, 2, constant_values=np.nan), np.pad(t, 2, constant_values=np.nan)
    around = np.stack([padded[2 + k:2 + k + n] for k in shifts])
    near = np.stack([times[2 + k:2 + k + n] for k in shifts])
    span = np.nanmax(near, axis=0) - np.nanmin(near, axis=0)
    return np.abs(y - np.nanmedian(around, axis=0)) > rate * span + noise


def _clean(path, t, values, name, warnings, repeated=None):
    """A channel's samples in increasing time: rows without its time are not its samples (channels at
    different rates share rows); rows with a time and no value, rows whose time runs backwards and
    altitudes no rocket could reach are dropped, each kind said once with how many and where."""
    finite = np.any(np.isfinite(values), axis=1) if values.ndim == 2 else np.isfinite(values)
    timed = np.isfinite(t)
    if (timed & ~finite).any():
        k = int(np.flatnonzero(timed & ~finite)[0])
        warnings.append(f"{name}: {int((timed & ~finite).sum())} rows without a value skipped (the first at "
                        f"t = {t[k]:g} s)")
    t, values = t[timed & finite], values[timed & finite]
    if repeated == "last" and t.size:
        last = np.append(np.diff(t) != 0, True)
        t, values = t[last], values[last]
    before = np.concatenate([[-np.inf], np.maximum.accumulate(t)[:-1]]) if t.size else t
    back = t <= before
    if back.any():
        k = int(np.flatnonzero(back)[0])
        warnings.append(f"{name}: {int(back.sum())} rows whose time does not advance dropped (the first at "
                        f"t = {t[k]:g} s, after {before[k]:g} s)")
        t, values = t[~back], values[~back]
    if name in LIMITS and t.size:
        jump = _jumps(t, pressure_altitude(values) if name == "pressure" else values, *LIMITS[name])
        if jump.any():
            where = ", ".join(f"{v:g}" for v in t[jump][:3]) + (" ..." if jump.sum() > 3 else "")
            warnings.append(f"{name}: {int(jump.sum())} samples no rocket could reach dropped (t = {where} s)")
            t, values = t[~jump], values[~jump]
    if t.size < 2:
        raise InputError(path, name, "fewer than two complete samples")
    return t, values


CHANNELS = ("pressure", "altitude", "velocity")
GROUPS = ("accel", "gyro")
SPEC_KEYS = {"column", "unit", "axis", "scale", "offset", "time", "file"}


def _check_spec(path, where, spec, group=False):
    if not isinstance(spec, dict):
        raise InputError(path, where, f"expected a mapping of {', '.join(sorted(SPEC_KEYS))}, got {spec!r:.60}")
    allowed = SPEC_KEYS | (set(AXES) if group else set())
    for key, value in spec.items():
        if key not in allowed:
            raise InputError(path, f"{where}.{key}", f"unknown key (known: {', '.join(sorted(allowed))})")
        if key in AXES or key == "time":
            _check_spec(path, f"{where}.{key}", value)
        elif key in ("column", "file", "unit", "axis") and not isinstance(value, str):
            raise InputError(path, f"{where}.{key}", f"expected text, got {value!r:.60}")
        elif key in ("scale", "offset") and not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise InputError(path, f"{where}.{key}", f"expected a finite number, got {value!r:.60}")
    if key_axis := spec.get("axis"):
        if len(key_axis) != 2 or key_axis[0] not in "+-" or key_axis[1] not in AXES:
            raise InputError(path, f"{where}.axis", f"expected +x, -x, +y, -y, +z or -z, got {key_axis!r}")


def load_column_map(path: str | Path) -> dict:
    """A column map from YAML, every key checked: a misspelt channel would otherwise be ignored."""
    data = read_yaml(path, "column map")
    if not isinstance(data, dict):
        raise InputError(path, "", "expected a mapping of channels (time, accel, gyro, pressure, altitude, velocity)")
    for key, value in data.items():
        if key == "repeated_times":
            if value not in ("last", None):
                raise InputError(path, key, f"expected 'last', got {value!r:.60}")
        elif key in GROUPS:
            _check_spec(path, key, value, group=True)
        elif key in (*CHANNELS, "time"):
            _check_spec(path, key, value)
        else:
            raise InputError(path, key, f"unknown channel (known: time, {', '.join(GROUPS + CHANNELS)}, repeated_times)")
    return data


CATS = {
    "time": {"column": "ts", "unit": "s"},
    "accel": {"unit": "m/s^2", "x": {"column": "Ax", "axis": "+x"}, "y": {"column": "Az", "axis": "+y"},
              "z": {"column": "Ay", "axis": "-z"}},
    "gyro": {"unit": "deg/s", "x": {"column": "Gx", "axis": "+x"}, "y": {"column": "Gz", "axis": "+y"},
             "z": {"column": "Gy", "axis": "-z"}},
    "pressure": {"column": "P", "unit": "Pa", "file": "cats_baro.csv"},
}
"""The CATS export of the Hedy 2025 flight: the board's -y axis is the rocket's roll axis (at rest on
the rail Ay reads about -9.8 m/s^2), so body (x, y, z) = board (x, z, -y), right-handed."""

RDAS = {
    "time": {"column": "time", "unit": "s"},
    "accel": {"unit": "g", "z": {"column": "accel", "axis": "+z"}, "x": {"column": "lateral_x", "axis": "+x"},
              "y": {"column": "lateral_y", "axis": "+y"}},
    "altitude": {"column": "altitude", "unit": "ft"},
}
"""An AED R-DAS export with its 2-axis lateral accelerometer; units and columns vary by unit and
export, so copy this map into a YAML file and edit it (rocket-sim compare --columns FILE)."""

ALTOS = {
    "time": {"column": "time", "unit": "s"},
    "accel": {"unit": "m/s^2", "z": {"column": "acceleration", "axis": "+z", "offset": G0}},
    "pressure": {"column": "pressure", "unit": "Pa"},
    "altitude": {"column": "height", "unit": "m"},
    "repeated_times": "last",
}
"""Altus Metrum AltOS CSV export as AltosUI writes it ('Export CSV'): a header line
"#version,serial,flight,call,time,...", cells padded with spaces, time in s from boost (negative on
the pad), one row per received record so that several rows share a time (the last holds every update
of that instant), acceleration along the axis, pressure and height above the pad. AltOS zeroes the
accelerometer on the pad (its acceleration is the specific force less the pad's 1 g), so G0 is added
back to give the specific force."""
