"""ERA5 reanalysis on pressure levels to an atmosphere profile at a site and time, from the files the
Copernicus data store delivers: netCDF 3 (the old store: ``level``, ``time`` in hours since
1900-01-01; read with scipy) and netCDF-4, which is HDF5 (the store since 2024: ``pressure_level``,
``valid_time`` in seconds since 1970-01-01; read with h5py).

Variables: geopotential ``z`` (m^2/s^2), temperature ``t`` (K), wind ``u`` (east) and ``v`` (north)
(m/s), on dimensions (time, level, latitude, longitude), level in hPa, packed values unpacked with
their scale_factor and add_offset; the time axis's units attribute says its epoch. Values are
interpolated bilinearly in latitude and longitude and linearly in time. Geopotential becomes geometric
height through h = R H / (R - H), H = z / g0, R = 6356766 m.
"""
from __future__ import annotations

import re
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np

from rocket_sim.core.atmosphere import Profile
from rocket_sim.core.constants import G0
from rocket_sim.io.errors import InputError, check_input_file

EARTH_RADIUS_GEOPOTENTIAL = 6356766.0
EPOCH = datetime(1900, 1, 1, tzinfo=UTC)


def _weights(axis, value, name, path):
    try:
        axis = np.asarray(axis, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(path, name, "is not numeric") from None
    if axis.size == 0 or not np.all(np.isfinite(axis)):
        raise InputError(path, name, "is empty or holds missing values")
    order = np.argsort(axis)
    sorted_axis = axis[order]
    if not sorted_axis[0] <= value <= sorted_axis[-1]:
        raise InputError(path, name, f"{value:g} is outside the file's range {sorted_axis[0]:g} to {sorted_axis[-1]:g}")
    if sorted_axis.size == 1:
        return [(order[0], 1.0)]
    k = int(np.clip(np.searchsorted(sorted_axis, value) - 1, 0, sorted_axis.size - 2))
    w = (value - sorted_axis[k]) / (sorted_axis[k + 1] - sorted_axis[k])
    return [(order[k], 1 - w), (order[k + 1], w)]


NAMES = {"level": ("level", "pressure_level"), "time": ("time", "valid_time")}
"""The axes' names in the old and the new data store's files."""
UNIT_SECONDS = {"seconds": 1.0, "minutes": 60.0, "hours": 3600.0, "days": 86400.0}


WANTED = {"z", "t", "u", "v", "latitude", "longitude", *NAMES["level"], *NAMES["time"]}
"""The variables an ERA5 profile needs; the rest of a file is never read."""
MAX_VALUES = 50_000_000
"""Values a variable may hold (400 MB of float64): a day of hourly ERA5 on 37 levels over a 2 x 2 degree
box is 1.5 million; more is not an ERA5 download for a launch site."""


def _attributes(items):
    return {k: v.decode() if isinstance(v, bytes) else v for k, v in items}


def _checked_size(path, name, shape):
    size = int(np.prod(shape, dtype=np.float64)) if len(shape) else 1
    if size > MAX_VALUES:
        raise InputError(path, name, f"holds {size:,} values, more than the {MAX_VALUES:,} an ERA5 file for a launch "
                                     "site has")


def _variables(path):
    """name -> (array, attributes) of the variables of a netCDF 3 or netCDF-4 (HDF5) file that WANTED
    names, each checked to be of a bounded size and stored in the file itself before it is read."""
    with open(path, "rb") as fh:
        magic = fh.read(4)
    try:
        if magic.startswith(b"CDF"):
            from scipy.io import netcdf_file  # here: scipy.io costs 0.1 s to import, and most flights read no ERA5

            with netcdf_file(path, "r", mmap=False) as nc:
                out = {}
                for name, var in nc.variables.items():
                    if name in WANTED:
                        _checked_size(path, name, var.shape)
                        out[name] = (np.array(var[:]), _attributes(var._attributes.items()))
                return out
        if magic == b"\x89HDF":
            return _hdf5_variables(path)
    except (OSError, TypeError, ValueError, KeyError, IndexError, MemoryError) as exc:
        raise InputError(path, "", f"cannot read as netCDF ({exc})") from None
    raise InputError(path, "", "not a netCDF file (neither netCDF 3 nor netCDF-4/HDF5)")


def _hdf5_variables(path):
    import h5py
    out = {}
    with h5py.File(path, "r") as h5:
        for name in WANTED & set(h5.keys()):
            ds = h5[name]
            if not isinstance(ds, h5py.Dataset):
                continue
            if ds.external or ds.is_virtual:
                # Data kept outside the file (which could name /dev/zero): never followed.
                raise InputError(path, name, "its data are stored outside the file: not read")
            _checked_size(path, name, ds.shape or ())
            out[name] = (ds[()], _attributes(ds.attrs.items()))
    return out


def _hours_since_epoch(values, attributes, path, name):
    """A time axis as hours since 1900-01-01, from its units ("hours since 1900-01-01 00:00:00.0")."""
    units = str(attributes.get("units", "hours since 1900-01-01"))
    match = re.match(r"\s*(\w+)\s+since\s+(\d{4}-\d{1,2}-\d{1,2})(?:[ T](\d{1,2}:\d{2}(?::\d{2})?))?", units)
    if not match or match.group(1) not in UNIT_SECONDS:
        raise InputError(path, name, f"time units {units!r} are not '<seconds|minutes|hours|days> since <date>'")
    epoch = datetime.fromisoformat(match.group(2) + ("T" + match.group(3) if match.group(3) else "")).replace(tzinfo=UTC)
    offset = (epoch - EPOCH) / timedelta(hours=1)
    return np.asarray(values, dtype=float) * UNIT_SECONDS[match.group(1)] / 3600.0 + offset


def era5_times(path: str | Path) -> list[datetime]:
    """The times (aware datetimes, UTC) an ERA5 file holds, in order."""
    path = check_input_file(path, "ERA5 file")
    variables = _variables(path)
    name = next((n for n in NAMES["time"] if n in variables), None)
    if name is None:
        raise InputError(path, "time", "missing variable (an ERA5 pressure-level file has a time axis)")
    hours = np.sort(_hours_since_epoch(*variables[name], path, name))
    return [EPOCH + timedelta(hours=float(h)) for h in hours]


def load_era5_profile(path: str | Path, latitude: float, longitude: float, time: datetime) -> Profile:
    """Profile at (latitude, longitude) in degrees and ``time`` (aware datetime) from an ERA5 file."""
    path = check_input_file(path, "ERA5 file")
    variables = _variables(path)
    axis = {k: next((n for n in names if n in variables), None) for k, names in NAMES.items()}
    missing = [v for v in ("z", "t", "u", "v", "latitude", "longitude") if v not in variables]
    missing += [names[0] for k, names in NAMES.items() if axis[k] is None]
    if missing:
        raise InputError(path, missing[0], "missing variable (an ERA5 pressure-level file needs z, t, u, v)")

    def field(name):
        """The variable unpacked, its fill values (netCDF's _FillValue and missing_value) as NaN."""
        data, attributes = variables[name]
        if np.ndim(data) != 4:
            raise InputError(path, name, f"expected (time, level, latitude, longitude) values, got shape {np.shape(data)}")
        try:
            scale, offset = (float(attributes.get(k, d)) for k, d in (("scale_factor", 1.0), ("add_offset", 0.0)))
            raw = np.asarray(data, dtype=float)
            fills = [float(np.ravel(attributes[k])[0]) for k in ("_FillValue", "missing_value") if k in attributes]
        except (TypeError, ValueError):
            raise InputError(path, name, "its scale_factor, add_offset or fill value is not a number") from None
        raw = np.where(np.isin(raw, fills), np.nan, raw) if fills else raw
        return raw * scale + offset

    hours = (time - EPOCH).total_seconds() / 3600.0
    w_t = _weights(_hours_since_epoch(*variables[axis["time"]], path, axis["time"]), hours, "time", path)
    w_lat = _weights(variables["latitude"][0], latitude, "latitude", path)
    w_lon = _weights(variables["longitude"][0], longitude, "longitude", path)

    def at_site(name):
        data = field(name)
        try:
            values = sum(wt * wa * wo * data[it, :, ia, io] for it, wt in w_t for ia, wa in w_lat for io, wo in w_lon)
        except IndexError:
            raise InputError(path, name, "its shape does not match the time, latitude and longitude axes") from None
        if not np.all(np.isfinite(values)):
            # A fill value flown as a number would be a 0.6 or -6 m/s wind that nobody measured.
            raise InputError(path, name, "has missing values (its fill value, or NaN) at the site and time")
        return values

    geopotential_height = at_site("z") / G0
    altitude = EARTH_RADIUS_GEOPOTENTIAL * geopotential_height / (EARTH_RADIUS_GEOPOTENTIAL - geopotential_height)
    pressure = variables[axis["level"]][0].astype(float) * 100.0
    if pressure.shape != altitude.shape or not np.all(np.isfinite(pressure) & (pressure > 0)):
        raise InputError(path, axis["level"], "pressure levels must be positive hPa, one per level of z")
    temperature, east, north = at_site("t"), at_site("u"), at_site("v")
    order = np.argsort(altitude)
    if not np.all(np.isfinite(altitude)):
        raise InputError(path, "z", "contains missing values at the site")
    return Profile(altitude[order], east[order], north[order], temperature=temperature[order],
                   pressure=pressure[order], source=f"{path} at {latitude:g}, {longitude:g}, {time.isoformat()}")
