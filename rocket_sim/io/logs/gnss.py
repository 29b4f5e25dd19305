"""GNSS tracks of real flights: where the rocket was launched from and where it came down.

Read from the CSV files teams have: CATS ``gnssInfo.csv`` and EuRoC-style ``ts,latitude,longitude``
files, the COTS tracker format ``time,ALT,HORZV,VERTV,LAT,LON`` (altitude in feet above sea level), and
AltosUI exports (TeleMega, TeleMetrum: the columns after ``nsat``). Rows without a fix (empty, zero or
out-of-range coordinates) are skipped, and so are rows whose time does not advance (a logger's time
that loops), each kind counted in the track's warnings.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pymap3d

from rocket_sim.io.errors import InputError
from rocket_sim.io.logs.columns import _read_csv
from rocket_sim.io.logs.flight_log import FlightLog

FT = 0.3048
IN_THE_AIR = 30.0
"""m above the pad: a track whose last fix is higher than this ended in the air."""
NULL_ISLAND = 1e-3
"""deg: a fix this close to (0, 0) is a receiver without a fix writing zeros (or -0.0001, as Astra's does)."""


@dataclass
class GnssTrack:
    """Fixes in time order: ``time`` (s, the file's clock), latitude and longitude (deg, WGS 84) and
    ``altitude`` (m above sea level, None when the file has none)."""
    source: str
    time: np.ndarray
    latitude: np.ndarray
    longitude: np.ndarray
    altitude: np.ndarray | None = None
    warnings: list = field(default_factory=list)

    def origin(self, launch_time: float | None = None) -> tuple[float, float, float]:
        """(latitude, longitude, altitude m or NaN) of the pad: the median of the fixes up to
        ``launch_time`` (the first fix when there are none before it, or no launch time is given)."""
        before = self.time <= launch_time if launch_time is not None else np.zeros(self.time.size, bool)
        k = before if before.any() else np.arange(self.time.size) == 0
        altitude = float(np.median(self.altitude[k])) if self.altitude is not None else math.nan
        return float(np.median(self.latitude[k])), float(np.median(self.longitude[k])), altitude

    def fresh_enu(self, launch_time: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(time, east, north) of the fixes that moved, east and north m of the pad: a receiver that
        has lost lock repeats its last fix, which is no measurement of where the rocket was."""
        latitude, longitude, _ = self.origin(launch_time)
        east, north = self.enu(latitude, longitude)
        fresh = np.append(True, (np.diff(east) != 0) | (np.diff(north) != 0))
        return self.time[fresh], east[fresh], north[fresh]

    def enu(self, latitude: float, longitude: float) -> tuple[np.ndarray, np.ndarray]:
        """(east, north) m of every fix from the point given (pymap3d, on the WGS 84 ellipsoid)."""
        e, n, _ = pymap3d.geodetic2enu(self.latitude, self.longitude, np.zeros(self.time.size),
                                       latitude, longitude, 0.0)
        return np.asarray(e), np.asarray(n)

    def landing(self, launch_time: float | None = None, height_at: object = None) -> dict:
        """The last fix from the pad (``origin``): east, north (m), its time and its height above the
        pad (m; from the track's altitude, else ``height_at(time)``, a barometric log's, else NaN), and
        whether the track reached the ground."""
        latitude, longitude, pad_altitude = self.origin(launch_time)
        east, north = self.enu(latitude, longitude)
        t = float(self.time[-1])
        if self.altitude is not None:
            height = float(self.altitude[-1] - pad_altitude)
        else:
            height = float(height_at(t)) if height_at is not None else math.nan
        return {"east_m": float(east[-1]), "north_m": float(north[-1]), "time_s": t, "height_m": height,
                "on_ground": bool(math.isfinite(height) and height < IN_THE_AIR)}


def _column(header, names, after=0):
    lowered = [h.lower() for h in header]
    for name in names:
        if name in lowered[after:]:
            return after + lowered[after:].index(name)
    return None


def _layout(path, header):
    """(time, latitude, longitude, altitude) column indices and the altitude's unit of a known format."""
    if "nsat" in [h.lower() for h in header]:  # AltosUI: the GNSS block follows 'nsat'
        start = [h.lower() for h in header].index("nsat")
        columns = (_column(header, ("time",)), _column(header, ("latitude",), start),
                   _column(header, ("longitude",), start), _column(header, ("altitude",), start))
        return columns, 1.0
    lat, lon = _column(header, ("latitude", "lat")), _column(header, ("longitude", "lon", "long"))
    time = _column(header, ("ts", "time", "t", "time (s)"))
    if None in (lat, lon, time):
        raise InputError(path, "", "not a GNSS track: expected columns for the time (ts or time), latitude "
                                   f"and longitude, found {', '.join(header)}")
    if "ALT" in header:  # the COTS tracker's altitude, feet above sea level
        return (time, lat, lon, header.index("ALT")), FT
    return (time, lat, lon, _column(header, ("altitude", "alt_m"))), 1.0


def load_gnss(path: str | Path) -> GnssTrack:
    """A GnssTrack from a CSV file of one of the formats above."""
    path = Path(path)
    header, rows = _read_csv(path)
    (c_t, c_lat, c_lon, c_alt), unit = _layout(path, header)
    kept, no_fix, stalled, last = [], 0, 0, -math.inf
    for row in rows:
        try:
            values = [float(row[c]) for c in (c_t, c_lat, c_lon)]
            alt = float(row[c_alt]) * unit if c_alt is not None else math.nan
        except (ValueError, IndexError):
            no_fix += 1
            continue
        t, lat, lon = values
        no_position = abs(lat) > 90 or abs(lon) > 180 or (abs(lat) < NULL_ISLAND and abs(lon) < NULL_ISLAND)
        if not all(math.isfinite(v) for v in values) or no_position:
            no_fix += 1
        elif t <= last:
            stalled += 1
        else:
            kept.append((t, lat, lon, alt))
            last = t
    if len(kept) < 2:
        raise InputError(path, "", f"fewer than two GNSS fixes ({len(kept)} of {len(rows)} rows)")
    data = np.array(kept)
    warnings = [f"{no_fix} row(s) without a fix skipped"] if no_fix else []
    warnings += [f"{stalled} row(s) whose time does not advance skipped"] if stalled else []
    altitude = data[:, 3] if c_alt is not None and np.isfinite(data[:, 3]).all() else None
    return GnssTrack(str(path), data[:, 0], data[:, 1], data[:, 2], altitude, warnings)


def attach_track(log: FlightLog, track: GnssTrack) -> FlightLog:
    """``log`` with the GNSS track of the same flight computer (the same clock): its ground track east
    and north of the pad (the fixes before the log's launch) and, as the landing, its last fix."""
    latitude, longitude, _ = track.origin(log.launch_time)
    east, north = track.enu(latitude, longitude)
    log.gnss, log.ground_track = track, (track.time, east, north)
    log.landing = (float(east[-1]), float(north[-1]))
    log.warnings += [f"GNSS: {w}" for w in track.warnings]
    return log
