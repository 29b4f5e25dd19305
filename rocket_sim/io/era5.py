"""ERA5 reanalysis on pressure levels (netCDF 3, as the Copernicus data store delivers it) to an
atmosphere profile at a site and time.

Variables: geopotential ``z`` (m^2/s^2), temperature ``t`` (K), wind ``u`` (east) and ``v`` (north)
(m/s), on dimensions (time, level, latitude, longitude); ``level`` in hPa, ``time`` in hours since
1900-01-01. Values are interpolated bilinearly in latitude and longitude and linearly in time.
Geopotential becomes geometric height through h = R H / (R - H), H = z / g0, R = 6356766 m.
"""
from datetime import UTC, datetime

import numpy as np
from scipy.io import netcdf_file

from rocket_sim.core.atmosphere import Profile
from rocket_sim.io.errors import InputError, check_input_file

G0 = 9.80665
EARTH_RADIUS_GEOPOTENTIAL = 6356766.0
EPOCH = datetime(1900, 1, 1, tzinfo=UTC)


def _weights(axis, value, name, path):
    axis = np.asarray(axis, dtype=float)
    order = np.argsort(axis)
    sorted_axis = axis[order]
    if not sorted_axis[0] <= value <= sorted_axis[-1]:
        raise InputError(path, name, f"{value:g} is outside the file's range {sorted_axis[0]:g} to {sorted_axis[-1]:g}")
    if sorted_axis.size == 1:
        return [(order[0], 1.0)]
    k = int(np.clip(np.searchsorted(sorted_axis, value) - 1, 0, sorted_axis.size - 2))
    w = (value - sorted_axis[k]) / (sorted_axis[k + 1] - sorted_axis[k])
    return [(order[k], 1 - w), (order[k + 1], w)]


def load_era5_profile(path, latitude, longitude, time):
    """Profile at (latitude, longitude) in degrees and ``time`` (aware datetime) from an ERA5 file."""
    path = check_input_file(path, "ERA5 file")
    try:
        nc = netcdf_file(path, "r", mmap=False)
    except (OSError, TypeError, ValueError) as exc:
        raise InputError(path, "", f"cannot read as netCDF ({exc})") from None
    with nc:
        missing = [v for v in ("z", "t", "u", "v", "level", "latitude", "longitude", "time") if v not in nc.variables]
        if missing:
            raise InputError(path, missing[0], "missing variable (an ERA5 pressure-level file needs z, t, u, v)")

        def field(name):
            var = nc.variables[name]
            data = var[:].astype(float)
            return data * getattr(var, "scale_factor", 1.0) + getattr(var, "add_offset", 0.0)

        hours = (time - EPOCH).total_seconds() / 3600.0
        w_t = _weights(nc.variables["time"][:], hours, "time", path)
        w_lat = _weights(nc.variables["latitude"][:], latitude, "latitude", path)
        w_lon = _weights(nc.variables["longitude"][:], longitude, "longitude", path)

        def at_site(name):
            data = field(name)
            return sum(wt * wa * wo * data[it, :, ia, io] for it, wt in w_t for ia, wa in w_lat for io, wo in w_lon)

        geopotential_height = at_site("z") / G0
        altitude = EARTH_RADIUS_GEOPOTENTIAL * geopotential_height / (EARTH_RADIUS_GEOPOTENTIAL - geopotential_height)
        pressure = nc.variables["level"][:].astype(float) * 100.0
        temperature, east, north = at_site("t"), at_site("u"), at_site("v")
    order = np.argsort(altitude)
    if not np.all(np.isfinite(altitude)):
        raise InputError(path, "z", "contains missing values at the site")
    return Profile(altitude[order], east[order], north[order], temperature=temperature[order],
                   pressure=pressure[order], source=f"{path} at {latitude:g}, {longitude:g}, {time.isoformat()}")
