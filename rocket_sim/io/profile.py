"""Atmosphere profiles from CSV or YAML files, radiosonde soundings (SHARPpy/SARS, Wyoming TEXT:LIST,
recognised by their content) and ERA5 netCDF.

Columns (CSV header or YAML keys, each a list): ``altitude`` (m above mean sea level) or ``height``
(m above the launch site); ``wind_east`` and ``wind_north`` (m/s, the air's velocity), or
``wind_speed`` (m/s) and ``wind_direction_deg`` (where the wind blows from, clockwise from north);
optionally ``wind_up`` (m/s), ``temperature`` (K), ``pressure`` (Pa), ``density`` (kg/m^3).
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from rocket_sim.core.atmosphere import Atmosphere, Profile
from rocket_sim.core.rocket import LaunchSite
from rocket_sim.io import soundings
from rocket_sim.io.era5 import load_era5_profile
from rocket_sim.io.errors import InputError, csv_columns, parse_yaml, read_input, warn

OPTIONAL = ("wind_up", "temperature", "pressure", "density")
KNOWN = ("altitude", "height", "wind_east", "wind_north", "wind_speed", "wind_direction_deg") + OPTIONAL
BOUNDS = {"altitude": (-500.0, 100_000.0), "height": (-500.0, 100_000.0), "wind_east": (-150.0, 150.0),
          "wind_north": (-150.0, 150.0), "wind_up": (-50.0, 50.0), "wind_speed": (0.0, 150.0),
          "wind_direction_deg": (0.0, 360.0), "temperature": (150.0, 350.0), "pressure": (1.0, 120_000.0),
          "density": (1e-6, 2.0)}
"""What the atmosphere up to 100 km holds (the strongest jet streams blow about 100 m/s): a value outside is a
unit or column mistake, refused before anything flies in it."""


def _read_columns(path, text):
    if path.suffix.lower() in (".yaml", ".yml"):
        data = parse_yaml(path, text)
        if not isinstance(data, dict):
            raise InputError(path, "", "expected a mapping of column name to list of values")
        return {str(k): v for k, v in data.items()}
    return csv_columns(path, text, "profile")


MAX_PROFILE_BYTES = 16 * 2**20
"""A sounding's few thousand levels are under 1 MiB; a 3-million-row "profile" would take gigabytes."""


def load_profile(path: str | Path, site_altitude: float = 0.0) -> Profile:
    """Read a profile file into a Profile (altitudes above mean sea level)."""
    path = Path(path)
    text = read_input(path, "profile", errors="replace", max_bytes=MAX_PROFILE_BYTES)
    if soundings.is_sharppy(text):
        return soundings.parse_sharppy(path, text)
    if soundings.is_wyoming(text):
        return soundings.parse_wyoming(path, text)
    columns = _read_columns(path, text)
    unknown = sorted(set(columns) - set(KNOWN))
    if unknown:
        raise InputError(path, unknown[0], f"unknown column (known: {', '.join(KNOWN)})")

    def column(name):
        try:
            values = np.asarray(columns[name], dtype=float)
        except (TypeError, ValueError):
            raise InputError(path, name, "contains a value that is not a number") from None
        if values.ndim != 1 or not np.all(np.isfinite(values)):
            raise InputError(path, name, "contains NaN, infinite or missing values")
        low, high = BOUNDS[name]
        bad = np.flatnonzero((values < low) | (values > high))
        if bad.size:
            raise InputError(path, name, f"value {values[bad[0]]:g} (row {bad[0] + 1}) is outside {low:g}..{high:g}")
        return values

    if ("altitude" in columns) == ("height" in columns):
        raise InputError(path, "altitude", "give exactly one of 'altitude' (m MSL) and 'height' (m above the site)")
    altitude = column("altitude") if "altitude" in columns else column("height") + site_altitude
    if {"wind_east", "wind_north"} <= set(columns):
        east, north = column("wind_east"), column("wind_north")
    elif {"wind_speed", "wind_direction_deg"} <= set(columns):
        speed, direction = column("wind_speed"), np.radians(column("wind_direction_deg"))
        east, north = -speed * np.sin(direction), -speed * np.cos(direction)
    else:
        raise InputError(path, "wind_east", "missing column: give wind_east and wind_north, or wind_speed and "
                         "wind_direction_deg")
    optional = {name: column(name) for name in OPTIONAL if name in columns}
    try:
        return Profile(altitude, east, north, source=str(path), **optional)
    except ValueError as exc:
        raise InputError(path, "", str(exc)) from None


def default_forecast_path() -> Path:
    """The embedded illustrative forecast (south-westerly, 3 m/s at the ground to 12 m/s at 5 km)."""
    return Path(str(resources.files("rocket_sim") / "data" / "weather" / "default_forecast.csv"))


def load_forecast(path: str | Path | None, site: LaunchSite) -> Profile | None:
    """The Profile of a forecast file (any format above; ERA5 at the site and launch time), or None.
    A profile an atmosphere over the site cannot use (one that does not reach down to the site) is
    refused here, naming the file, before any flight is flown."""
    if path is None:
        return None
    path = Path(path)
    if path.suffix.lower() == ".nc":
        if site.time is None:
            raise InputError(path, "launch.time", "reading ERA5 weather needs the launch time in the rocket description")
        profile = load_era5_profile(path, site.latitude, site.longitude, site.time)
    else:
        profile = load_profile(path, site.altitude)
    try:
        Atmosphere(site.altitude, profile)
    except ValueError as exc:
        raise InputError(path, "altitude", str(exc)) from None
    if profile.altitude[0] > site.altitude + 1.0:
        warn(path, "altitude", f"the profile starts at {profile.altitude[0]:.1f} m MSL, "
                               f"{profile.altitude[0] - site.altitude:.1f} m above the launch site: its lowest wind, "
                               "and its deviation from the standard atmosphere, are held down to the ground")
    return profile


def load_atmosphere(path: str | Path | None, site: LaunchSite) -> Atmosphere:
    """Atmosphere over a LaunchSite from a profile file: CSV, YAML, or ERA5 netCDF (``.nc``, read at the
    site's latitude, longitude and launch time). None gives the still standard atmosphere."""
    return Atmosphere(site.altitude, load_forecast(path, site))


__all__ = ["default_forecast_path", "load_atmosphere", "load_forecast", "load_profile"]
