"""Real flights flown as their teams published them, against what their logs and GNSS tracks recorded.

A fleet file lists flights: a rocket description, a barometric log (with its kind or column map) and
a GNSS track where there is one, paths relative to the fleet file:

    flights:
      - {name: juno3, rocket: juno3/juno3.yaml, gnss: juno3/cots_GNSS.csv,
         log: {file: juno3/cots_altimeter.csv, columns: juno3/altimeter_columns.yaml}}

A flight whose rocket cannot be described yet gives its ``launch`` block instead (site, time, weather,
as in a rocket description): it is not flown, but its track still measures the wind.

Each flight is flown once, nominally (its description's weather), and compared: the apogee (the log's
from a 0.5 s running median, so that a single ejection spike or corrupt row does not set it), the
descent rate under each canopy in the same altitude band of log and simulation, and the landing (or the
last fix, where the track ends in the air, against the simulated position at the same time since
launch): miss distance and bearing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from rocket_sim.core.rocket import FlightConfig, LaunchSite
from rocket_sim.flight.result import OUTPUT_COLUMNS, FlightResult
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.config import Section, launch_block, load_rocket
from rocket_sim.io.errors import InputError, read_yaml
from rocket_sim.io.logs import load_log
from rocket_sim.io.logs.flight_log import FlightLog
from rocket_sim.io.logs.gnss import GnssTrack, load_gnss
from rocket_sim.io.profile import load_atmosphere

BAND_MARGIN = (150.0, 50.0)
"""m: a canopy's descent band starts this far below where it opened and ends this far above where the
next one opened (or the ground), clear of the opening's transient; at most a quarter and a tenth of
the canopy's span."""


@dataclass
class FleetFlight:
    name: str
    rocket: Path | None
    log: dict | None
    gnss: Path | None
    launch: tuple[LaunchSite, str | None] | None = None
    """A flight without a rocket description: its fleet entry's launch site (and time) and weather file."""

    def site_and_weather(self) -> tuple[LaunchSite, str | None]:
        """The launch site (with its time) and the weather file: the rocket description's, or the entry's."""
        if self.launch is not None:
            return self.launch
        config = self.config()
        return config.site, config.weather

    def config(self) -> FlightConfig:
        """The rocket description this flight flew; ValueError for an entry that only measures wind."""
        if self.rocket is None:
            raise ValueError(f"fleet flight {self.name} has no rocket description")
        return load_rocket(self.rocket)

    def flight_log(self) -> FlightLog | None:
        """Its flight computer's log (its format recognised, or as its entry names it), None without one."""
        if self.log is None:
            return None
        return load_log(self.log["file"], self.log.get("kind"), self.log.get("columns"))


def default_fleet_path() -> Path:
    """The shipped fleet file (rocket_sim/data/fleet/fleet.yaml)."""
    return Path(str(resources.files("rocket_sim") / "data" / "fleet" / "fleet.yaml"))


def load_fleet(path: str | Path) -> list[FleetFlight]:
    """The flights of a fleet file, their paths resolved and checked to exist."""
    path = Path(path)
    data = read_yaml(path, "fleet")
    if not isinstance(data, dict) or not isinstance(data.get("flights"), list):
        raise InputError(path, "flights", "expected a list of flights")
    flights = []
    for k, item in enumerate(data["flights"]):
        where = f"flights[{k}]"
        if not isinstance(item, dict) or ("rocket" in item) == ("launch" in item) or "name" not in item:
            raise InputError(path, where, "expected {name, rocket (or launch), log, gnss}")
        log = item.get("log")
        if log is not None and not (isinstance(log, dict) and isinstance(log.get("file"), str)):
            raise InputError(path, f"{where}.log", "expected {file} (its format recognised), with kind or columns "
                                                  "to name one")
        for key in ("rocket", "gnss"):
            if item.get(key) is not None and not (path.parent / str(item[key])).is_file():
                raise InputError(path, f"{where}.{key}", f"no such file: {item[key]}")
        rocket = path.parent / str(item["rocket"]) if "rocket" in item else None
        launch = None if rocket else launch_block(Section(path, f"{where}.launch", item["launch"]), path.parent)
        flights.append(FleetFlight(str(item["name"]), rocket,
                                   None if log is None else {k: path.parent / v if k in ("file", "columns") else v
                                                             for k, v in log.items()},
                                   None if item.get("gnss") is None else path.parent / str(item["gnss"]), launch))
    return flights


def flown(flights: list[FleetFlight]) -> list[FleetFlight]:
    """The flights with a rocket description."""
    return [f for f in flights if f.rocket is not None]


def descent_rate(t: np.ndarray, z: np.ndarray, top: float, bottom: float, after: float) -> float:
    """m/s: minus the slope of a straight line through the samples after ``after`` between ``bottom``
    and ``top`` m; NaN with fewer than 5 of them."""
    inside = (t > after) & (z <= top) & (z >= bottom)
    if inside.sum() < 5 or np.ptp(t[inside]) < 2.0:
        return math.nan
    return float(-np.polyfit(t[inside], z[inside], 1)[0])


def _canopy_bands(result: FlightResult) -> list[tuple[str, float, float]]:
    """(name, top, bottom) altitude bands (m above the pad) under each canopy the simulation opened."""
    body = result.bodies["rocket"]
    config = result.config
    assert isinstance(config, FlightConfig)  # a flight flown from a description
    opened = [ev for ev in body.events if ev.name in {c.name for c in config.rocket.recovery.parachutes}]
    bands = []
    for k, ev in enumerate(opened):
        below = opened[k + 1].position[2] if k + 1 < len(opened) else 0.0
        span = ev.position[2] - below
        top, bottom = ev.position[2] - min(BAND_MARGIN[0], span / 4), below + min(BAND_MARGIN[1], span / 10)
        if top > bottom:
            bands.append((ev.name, top, bottom))
    return bands


def _history(result):
    history, _ = result.bodies["rocket"].history()
    col = OUTPUT_COLUMNS.index
    return history[:, 0], history[:, col("x")], history[:, col("y")], history[:, col("z")]


def compare_flight(flight: FleetFlight) -> dict:
    """Fly one fleet flight nominally and compare it with its log and track (a dict of figures)."""
    config = flight.config()
    result = fly(config, load_atmosphere(config.weather, config.site))
    t, east, north, up = _history(result)
    liftoff = result.bodies["rocket"].event("liftoff").t
    row: dict = {"flight": flight.name, "apogee_simulated_m": float(up.max())}
    log = flight.flight_log()
    launch = log.launch_time if log is not None else 0.0
    track = None if flight.gnss is None else load_gnss(flight.gnss)
    t_apogee = None
    if log is not None:
        t_apogee, apogee = log.apogee()
        row.update(apogee_logged_m=apogee, apogee_error_percent=100 * (float(up.max()) / apogee - 1))
    for name, top, bottom in _canopy_bands(result):
        row[f"descent_{name}_band_m"] = (round(top), round(bottom))
        row[f"descent_{name}_simulated_mps"] = descent_rate(t, up, top, bottom, float(t[np.argmax(up)]))
        row[f"descent_{name}_logged_mps"] = _logged_rate(log, t_apogee, track, launch, top, bottom)
    if track is not None:
        row.update(_landing(track, log, launch, (t - liftoff, east, north)))
    return row


def _logged_rate(log, t_apogee, track, launch, top, bottom):
    """The descent rate in a band from the barometric log (its apogee at ``t_apogee``), or where it does
    not reach the band (a log that ends early) from the GNSS track's altitude above its pad."""
    rate = math.nan
    if log is not None:
        rate = descent_rate(log.baro_time, log.altitude, top, bottom, t_apogee)
    if math.isnan(rate) and track is not None and track.altitude is not None:
        height = track.altitude - track.origin(launch)[2]
        rate = descent_rate(track.time, height, top, bottom, float(track.time[np.argmax(height)]))
    return rate


def _landing(track: GnssTrack, log: FlightLog | None, launch: float, sim) -> dict:
    """The track's last fix against the simulated position (``sim``: time since lift-off, east, north)
    at the same time since the log's ``launch`` (the simulated landing if it came down before)."""
    height_at = None if log is None else (lambda time: np.interp(time, log.baro_time, log.altitude))
    fix = track.landing(launch_time=launch, height_at=height_at)
    t_sim, east, north = sim
    since_launch = fix["time_s"] - launch
    e, n = float(np.interp(since_launch, t_sim, east)), float(np.interp(since_launch, t_sim, north))
    de, dn = fix["east_m"] - e, fix["north_m"] - n
    return {"fix_east_m": fix["east_m"], "fix_north_m": fix["north_m"], "fix_height_m": fix["height_m"],
            "fix_on_ground": fix["on_ground"], "fix_time_s": since_launch, "simulated_east_m": e,
            "simulated_north_m": n, "miss_m": math.hypot(de, dn),
            "miss_bearing_deg": math.degrees(math.atan2(de, dn)) % 360.0}


def format_fleet(rows: list[dict]) -> str:
    """The figures as a readable table, one block per flight."""
    lines = []
    for row in rows:
        lines.append(f"{row['flight']}")
        for key, value in row.items():
            if key == "flight":
                continue
            text = f"{value:10.2f}" if isinstance(value, float) else f"{value!s:>10}"
            lines.append(f"  {key:<36} {text}")
    return "\n".join(lines)
