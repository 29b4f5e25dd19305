"""The log formats teams have, recognised from a file's content: its header, its columns and, where a
header leaves them open, its numbers (an RRC3's altitude unit from its own pressure column, an
acceleration's gravity convention from the pad and the apogee).

Each format is a rule that turns the file into a column map (rocket_sim.io.logs.columns), the one way
logs are read; ``identify`` returns that map with a note on every column it maps, so that a format this
does not know is read by editing the nearest map it prints.
"""
from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rocket_sim.core.atmosphere import pressure_altitude
from rocket_sim.core.constants import G0
from rocket_sim.io.errors import InputError


@dataclass
class Table:
    """A CSV log as read: its path, header (as written) and rows of text."""
    path: Path
    header: list[str]
    rows: list[list[str]]

    def find(self, *names: str) -> str | None:
        """The header name whose key (lower case, no spaces, _ or -) is one of ``names``' keys."""
        keys = {_key(h): h for h in reversed(self.header)}
        return next((keys[_key(n)] for n in names if _key(n) in keys), None)

    def values(self, name: str) -> np.ndarray:
        """A column's cells as floats, NaN where a cell is not a number."""
        k = self.header.index(name)
        out = np.full(len(self.rows), np.nan)
        for i, row in enumerate(self.rows):
            try:
                out[i] = float(row[k])
            except (IndexError, ValueError):
                pass
        return out


def _key(name: str) -> str:
    return re.sub(r"[\s_\-]", "", name.strip().lower())


@dataclass
class Identified:
    """What ``identify`` found: the format's name and title, the column map that reads the file, a note
    per mapped column (unit, convention, what was inferred), and whether the file also holds a GNSS
    track (read by rocket_sim.io.logs.gnss from the same file)."""
    format: str
    title: str
    column_map: dict
    notes: list[str] = field(default_factory=list)
    gnss: bool = False
    assumed: list[str] = field(default_factory=list)
    """The notes that are assumptions the data could not confirm: warnings when the log is read."""


@dataclass(frozen=True)
class LogFormat:
    name: str
    title: str
    matches: Callable[[Table], bool]
    build: Callable[[Table], Identified]


def _channel(column: str, unit: str, time: str | None = None, **extra) -> dict:
    spec = {"column": column, "unit": unit, **extra}
    if time is not None:
        spec["time"] = {"column": time, "unit": "s"}
    return spec


def gravity_convention(table: Table, accel: str, altitude: str | None) -> tuple[dict, str, bool]:
    """(offset and sign for the map, a note, whether the data showed it) of a single acceleration column (m/s^2):
    what it reads on the pad (the samples before the altitude first passes 10 m) or, without them,
    around the apogee tells whether it is the specific force (+g at rest, 0 in free fall), the same
    with its axis reversed, or the acceleration with gravity taken out (0 at rest, -g in free fall)."""
    a = table.values(accel)
    z = table.values(altitude) if altitude is not None else None
    rest = None
    if z is not None and np.isfinite(z).any():
        up = np.flatnonzero(z > 10.0)
        pad = a[:up[0] // 2] if up.size else a[:0]  # the first half: a lagging filtered altitude is still low in the boost
        if np.isfinite(pad).sum() >= 3:
            rest = float(np.nanmedian(pad))
        elif up.size:
            top = int(np.nanargmax(z))
            near = a[max(0, top - 5):top + 6]
            if np.isfinite(near).any():
                falling = float(np.nanmedian(near))
                rest = falling + G0 if abs(falling) < 3.0 else (0.0 if abs(falling + G0) < 3.0 else None)
    if rest is None:
        return {}, (f"'{accel}': cannot tell its gravity convention (no pad or apogee samples): read as the specific "
                    "force"), False
    if abs(rest - G0) < 3.0:
        return {}, f"'{accel}': the specific force (reads {rest:.1f} m/s² at rest)", True
    if abs(rest + G0) < 3.0:
        return {"scale": -1.0}, (f"'{accel}': the specific force with its axis reversed (reads {rest:.1f} m/s² at "
                                 "rest)"), True
    if abs(rest) < 3.0:
        return {"offset": G0}, (f"'{accel}': acceleration with gravity taken out (reads {rest:.1f} m/s² at rest, about "
                                f"-9.8 in free fall): {G0} m/s² added to give the specific force"), True
    return {}, f"'{accel}': reads {rest:.1f} m/s² at rest, no known convention: read as the specific force", False


def _vertical_accel_note(column: str) -> str:
    return (f"'{column}' is the unit's vertical acceleration, taken as the axial one: true in the near-vertical "
            "boost and coast that the comparison uses")


# --- the formats -----------------------------------------------------------------------------------------

def _raven(t: Table) -> Identified:
    cmap = {"accel": {"z": _channel("Axial Accel (Gs)", "g", time="Time-Axial Accel (Gs)")},
            "altitude": _channel("Altitude (Ft-AGL)", "ft", time="Time (s)")}
    return Identified("raven", "Featherweight Raven export", cmap, [
        "'Axial Accel (Gs)' on its own time column: the specific force along the roll axis, g",
        "'Altitude (Ft-AGL)' on 'Time (s)': barometric altitude above the pad, feet",
        "no lateral accelerometer axes in this export"])


def _cats_raw(t: Table) -> Identified:
    from rocket_sim.io.logs.columns import CATS
    notes = ["'ts' s; 'Ax', 'Ay', 'Az' m/s², body (x, y, z) = board (x, z, -y): the board's -y is the roll axis",
             "'Gx', 'Gy', 'Gz' deg/s on the same axes"]
    cmap = {k: v for k, v in CATS.items() if k != "pressure"}
    if (t.path.parent / "cats_baro.csv").is_file():
        cmap["pressure"] = dict(CATS["pressure"])
        notes.append("'P' Pa from cats_baro.csv beside it: altitude from the standard atmosphere")
    else:
        notes.append("no cats_baro.csv beside it: no barometer")
    return Identified("cats", "CATS Vega raw export (imu)", cmap, notes)


def _filtered(name: str, title: str) -> Callable[[Table], Identified]:
    def build(t: Table) -> Identified:
        time = t.find("ts")
        altitude = t.find("filteredAltitudeAGL", "filtered_altitude_AGL", "height")
        cmap = {"time": _channel(time, "s"), "altitude": _channel(altitude, "m")}
        notes, assumed = [f"'{time}' s from launch", f"'{altitude}' m above the ground (the unit's filtered altitude)"], []
        velocity = t.find("filteredVelocity", "filtered_velocity", "velocity")
        if velocity is not None:
            cmap["velocity"] = _channel(velocity, "m/s")
            notes.append(f"'{velocity}' m/s: the unit's own velocity")
        accel = t.find("filteredAcceleration", "filtered_acceleration", "acceleration")
        if accel is not None:
            extra, note, seen = gravity_convention(t, accel, altitude)
            cmap["accel"] = {"unit": "m/s^2", "z": _channel(accel, "m/s^2", **extra)}
            notes += [note, _vertical_accel_note(accel)]
            assumed += [] if seen else [note]
        return Identified(name, title, cmap, notes, assumed=assumed)
    return build


def _rrc3(t: Table) -> Identified:
    """Missile Works RRC3 (mDACS export): altitude and velocity in feet or metres as the unit was set,
    pressure in mbar; the unit is the one that makes the altitude agree with the pressure's."""
    time, altitude, pressure = t.find("time"), t.find("altitude"), t.find("pressure")
    z, p = t.values(altitude), t.values(pressure)
    ok = np.isfinite(z) & np.isfinite(p) & (p > 10.0) & (p < 1100.0)
    unit, note, assumed = "ft", "feet (the RRC3's default; no pressure to check it against)", True
    if ok.sum() > 10:
        # Percentiles, not extremes: an RRC3's last rows may be corrupt.
        climb = np.percentile(pressure_altitude(100.0 * p[ok]), [1.0, 99.0])
        rise, gain = float(np.diff(climb)[0]), float(np.diff(np.percentile(z[ok], [1.0, 99.0]))[0])
        if rise > 50.0:
            ratio = gain / rise
            unit = "m" if abs(ratio - 1.0) < abs(ratio - 1 / 0.3048) else "ft"
            note = (f"{'metres' if unit == 'm' else 'feet'}: its climb ({gain:.0f}) against the pressure's "
                    f"({rise:.0f} m) gives {ratio:.2f}")
            assumed = False
    cmap = {"time": _channel(time, "s"), "altitude": _channel(altitude, unit),
            "velocity": _channel(t.find("velocity"), f"{unit}/s")}
    return Identified("rrc3", "Missile Works RRC3 (mDACS export)", cmap, [
        f"'{time}' s", f"'{altitude}' above the pad, {note}", f"'{t.find('velocity')}' {unit}/s: the unit's own velocity",
        f"'{pressure}' mbar: checks the altitude's unit, not read as a channel"],
        assumed=[f"'{altitude}': {note}"] if assumed else [])


def _eggtimer(t: Table) -> Identified:
    cmap = {"time": _channel("T", "ms"), "altitude": _channel("Alt", "ft"), "velocity": _channel("FVeloc", "ft/s")}
    return Identified("eggtimer", "Eggtimer flight data download", cmap, [
        "'T' ms", "'Alt' feet above the pad (the barometer; 'FAlt' is the unit's filtered copy)",
        "'FVeloc' ft/s: the unit's filtered velocity ('Veloc' is its raw difference)"])


def _altos(t: Table) -> Identified:
    from rocket_sim.io.logs.columns import ALTOS
    cmap = {k: (dict(v) if isinstance(v, dict) else v) for k, v in ALTOS.items()}
    notes = ["'time' s from boost (negative on the pad); rows repeating a time are updates of one record: the last "
             "is kept", "'acceleration' m/s² along the axis, zeroed on the pad: 9.80665 added to give the specific force",
             "'pressure' Pa, 'height' m above the pad"]
    speed = t.find("speed", "accel_speed")
    if speed is not None:
        cmap["velocity"] = _channel(speed, "m/s")
        notes.append(f"'{speed}' m/s: the unit's own velocity")
    gnss = t.find("nsat") is not None and t.find("latitude") is not None
    if gnss:
        notes.append("GNSS columns after 'nsat' (TeleMega, TeleMetrum): read as the flight's track")
    return Identified("altos", "Altus Metrum AltOS export (AltosUI 'Export CSV')", cmap, notes, gnss=gnss)


_UNIT = re.compile(r"[\(\[]\s*([a-z/^0-9]+)\s*[\)\]]\s*$|_(ft|m|s|ms|mps|fps)$")


def _unit_of(name: str, default: str | None) -> str | None:
    match = _UNIT.search(name.strip().lower())
    unit = (match.group(1) or match.group(2)) if match else default
    return {"mps": "m/s", "fps": "ft/s", "sec": "s"}.get(unit, unit)


_TIMES = ("t", "ts", "time", "times", "timestamp", "t(s)", "time(s)", "time_s", "t_s", "time(ms)", "time_ms")
_ALTITUDES = ("alt", "altitude", "height", "agl", "altagl", "altitudeagl", "alt(m)", "altitude(m)", "alt_m", "altitude_m",
              "height(m)", "alt(ft)", "altitude(ft)", "alt_ft", "altitude_ft", "height(ft)")
_VELOCITIES = ("vz", "vel", "velocity", "speed", "vz(m/s)", "velocity(m/s)", "vz(ft/s)", "velocity(ft/s)", "vz_mps")


def _plain(t: Table) -> Identified:
    time = t.find(*_TIMES)
    altitudes = [h for h in t.header if _key(h) in {_key(a) for a in _ALTITUDES}]
    # Both units given (Andromeda's alt(ft) and alt(m)): the metres.
    altitude = next((h for h in altitudes if _unit_of(h, None) == "m"), altitudes[0])
    z_unit = _unit_of(altitude, None)
    notes, assumed = [], []
    time_unit = _unit_of(time, "s")
    notes.append(f"'{time}' {time_unit}")
    if z_unit is None:
        z_unit = "m"
        assumed.append(f"'{altitude}' states no unit: metres assumed (rocket-sim logs identify -o writes a map to "
                       "edit)")
    else:
        notes.append(f"'{altitude}' above the pad, {z_unit}")
    cmap = {"time": _channel(time, time_unit), "altitude": _channel(altitude, z_unit)}
    velocities = [h for h in t.header if _key(h) in {_key(v) for v in _VELOCITIES}]
    velocity = next((h for h in velocities if _unit_of(h, None) == f"{z_unit}/s"), velocities[0] if velocities else None)
    if velocity is not None:
        cmap["velocity"] = _channel(velocity, _unit_of(velocity, f"{z_unit}/s"))
        notes.append(f"'{velocity}' {cmap['velocity']['unit']}: the log's own velocity")
    times = t.values(time)
    if np.any(np.diff(times[np.isfinite(times)]) == 0):
        cmap["repeated_times"] = "last"
        notes.append("rows repeating a time: the last of each is kept")
    gnss = t.find("lat", "latitude") is not None and t.find("lon", "long", "longitude") is not None
    if gnss:
        notes.append("latitude and longitude columns: read as the flight's track")
    return Identified("plain", "time and altitude columns", cmap, notes, gnss=gnss, assumed=assumed)


def _gnss(t: Table) -> Identified:
    return Identified("gnss", "GNSS track", {}, ["latitude and longitude without a barometric altitude: a track, "
                                                 "read with --gnss (rocket_sim.io.logs.gnss)"], gnss=True)


def _gnss_matches(t: Table) -> bool:
    return (t.find("lat", "latitude") is not None and t.find("lon", "long", "longitude") is not None
            and (t.find("horzv") is not None or not _plain_matches(t)))


def _has(*names: str) -> Callable[[Table], bool]:
    return lambda t: all(t.find(n) is not None for n in names)


def _plain_matches(t: Table) -> bool:
    return t.find(*_TIMES) is not None and any(_key(h) in {_key(a) for a in _ALTITUDES} for h in t.header)


FORMATS = (
    LogFormat("raven", "Featherweight Raven export", _has("Axial Accel (Gs)", "Altitude (Ft-AGL)", "Time (s)"), _raven),
    LogFormat("cats", "CATS Vega raw export (imu)", _has("ts", "id", "Ax", "Ay", "Az"), _cats_raw),
    LogFormat("euroc", "EuRoC telemetry", lambda t: "ts" in t.header and "filtered_altitude_AGL" in t.header,
              _filtered("euroc", "EuRoC-style telemetry (ts, filtered_altitude_AGL, filtered_acceleration)")),
    LogFormat("cats_filtered", "CATS Vega filtered data", _has("ts", "filteredAltitudeAGL"),
              _filtered("cats_filtered", "CATS Vega filtered data (filteredDataInfo)")),
    LogFormat("cats_flight_info", "CATS Vega flight info", _has("ts", "height", "velocity", "acceleration"),
              _filtered("cats_flight_info", "CATS Vega flight info (height, velocity, acceleration)")),
    LogFormat("altos", "Altus Metrum AltOS export", _has("version", "serial", "flight", "time", "acceleration", "height"),
              _altos),
    LogFormat("rrc3", "Missile Works RRC3", _has("time", "altitude", "pressure", "velocity", "events", "voltages"), _rrc3),
    LogFormat("eggtimer", "Eggtimer", _has("T", "Alt", "Veloc", "FAlt", "FVeloc"), _eggtimer),
    LogFormat("gnss", "GNSS track", _gnss_matches, _gnss),
    LogFormat("plain", "time and altitude columns", _plain_matches, _plain),
)
"""Most specific first: 'plain' would take most of the others' files too."""

NAMES = tuple(f.name for f in FORMATS)


def identify_table(table: Table, kind: str | None = None) -> Identified:
    """What ``table`` is: the first format that matches it, or the format named ``kind`` (checked)."""
    if kind is not None:
        return by_name(table, kind)
    for fmt in FORMATS:
        if fmt.matches(table):
            return fmt.build(table)
    raise InputError(table.path, "", f"unrecognised log format (columns: {', '.join(table.header)[:300]}); "
                                     "write a column map (--columns, see rocket-sim logs identify)")


def by_name(table: Table, name: str) -> Identified:
    fmt = next((f for f in FORMATS if f.name == name), None)
    if fmt is None:
        raise InputError(table.path, "", f"unknown log kind '{name}' (known: {', '.join(NAMES)})")
    if not fmt.matches(table):
        raise InputError(table.path, "", f"not a {fmt.title} log (columns: {', '.join(table.header)[:300]})")
    return fmt.build(table)
