"""Atmosphere: US Standard Atmosphere 1976 (from the `fluids` library) with an optional measured or
forecast profile laid over it.

A profile gives wind (east, north, up) and optionally temperature, pressure and density against
altitude above mean sea level. Within its range its values are linearly interpolated; outside it the
wind is held at the end values and the thermodynamic state keeps the profile's end deviation from the
standard atmosphere (an offset for temperature, a ratio for pressure and density), so nothing jumps
at the profile's top.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache

import numpy as np
from fluids.atmosphere import ATMOSPHERE_1976
from numba import njit
from numpy.typing import ArrayLike

from rocket_sim.core.constants import G0, GAMMA_AIR, R_AIR
from rocket_sim.core.constants import gravity as paper_gravity
from rocket_sim.core.tables import ColumnTable, bracket

_STANDARD_GRID = np.arange(-1000.0, 86000.0 + 1.0, 20.0)
"""Altitudes (m MSL) at which the standard atmosphere is tabulated; linear interpolation on this
grid matches the library to about 1e-6 relative."""


@cache
def _standard_columns():
    states = [ATMOSPHERE_1976(float(z)) for z in _STANDARD_GRID]
    return (np.array([s.T for s in states]), np.array([s.P for s in states]),
            np.array([s.rho for s in states]))


def standard_atmosphere(altitude_msl: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Temperature (K), pressure (Pa), density (kg/m^3) of the 1976 standard at altitudes (m MSL)."""
    z = np.asarray(altitude_msl, dtype=float)
    return tuple(np.interp(z, _STANDARD_GRID, col) for col in _standard_columns())


def pressure_altitude(pressure: ArrayLike) -> np.ndarray:
    """Altitude (m MSL) at which the 1976 standard atmosphere has ``pressure`` (Pa): what a barometric
    altimeter reports."""
    p = _standard_columns()[1]
    return np.interp(-np.asarray(pressure, dtype=float), -p, _STANDARD_GRID)


ISA_LAYERS = np.array([0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0, 84852.0])
ISA_TEMPERATURES = np.array([288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65, 186.95])
"""The ISA's layer bases (m) and their temperatures (K), as OpenRocket's ExtendedISAModel lays them."""
R_ISA = 287.053
"""The ISA's gas constant (J/(kg K)) of those layers; its gravity is the standard G0."""


def launch_day_isa(altitude_msl: ArrayLike, launch_altitude: float, temperature: float,
                   pressure: float) -> tuple[np.ndarray, np.ndarray]:
    """(temperature K, pressure Pa) at altitudes (m MSL) of the ISA started from a launch site's
    measured ``temperature`` (K) and ``pressure`` (Pa) at ``launch_altitude`` (m MSL, below 11 km):
    OpenRocket's "extended ISA". The first layer's temperature runs linearly from the launch value to
    the standard 216.65 K at 11 km, the layers above are the standard's, and the pressure follows the
    hydrostatic equation through each layer at constant gravity. Below the site: the site's values."""
    if not launch_altitude < ISA_LAYERS[1] or not temperature > 0 or not pressure > 0:
        raise ValueError("the launch site must be below 11 km, its temperature and pressure positive")
    layers, temperatures = ISA_LAYERS.copy(), ISA_TEMPERATURES.copy()
    layers[0], temperatures[0] = launch_altitude, temperature
    rates = np.diff(temperatures) / np.diff(layers)

    def across(p0, t0, rate, dz):
        # Hydrostatic dp/dz = -g p / (R T) with T = t0 + rate dz: a power law, or exponential when isothermal.
        if abs(rate) < 1e-9:
            return p0 * np.exp(-G0 * dz / (R_ISA * t0))
        return p0 * (1.0 + rate * dz / t0) ** (-G0 / (rate * R_ISA))

    bases = [float(pressure)]
    for k in range(len(rates) - 1):
        bases.append(float(across(bases[k], temperatures[k], rates[k], layers[k + 1] - layers[k])))
    z = np.clip(np.asarray(altitude_msl, dtype=float), layers[0], layers[-1])
    k = np.clip(np.searchsorted(layers, z, side="right") - 1, 0, len(rates) - 1)
    dz = z - layers[k]
    t = temperatures[k] + rates[k] * dz
    p = np.array([across(bases[i], temperatures[i], rates[i], h) for i, h in zip(k.ravel(), dz.ravel())])
    return t, p.reshape(z.shape)


@dataclass
class Profile:
    """Atmospheric profile against altitude above mean sea level.

    Attributes are 1-D arrays of equal length, altitude strictly increasing (m MSL). Wind is the air's
    velocity (m/s, ENU). ``temperature`` (K), ``pressure`` (Pa), ``density`` (kg/m^3) are optional.
    """
    altitude: np.ndarray
    wind_east: np.ndarray
    wind_north: np.ndarray
    wind_up: np.ndarray = None
    temperature: np.ndarray = None
    pressure: np.ndarray = None
    density: np.ndarray = None
    source: str = field(default="profile")

    def __post_init__(self):
        self.altitude = np.asarray(self.altitude, dtype=float)
        n = self.altitude.size
        for name in ("wind_east", "wind_north", "wind_up", "temperature", "pressure", "density"):
            value = getattr(self, name)
            if value is None:
                if name == "wind_up":
                    setattr(self, name, np.zeros(n))
                continue
            value = np.asarray(value, dtype=float)
            if value.shape != (n,):
                raise ValueError(f"profile column '{name}' has {value.size} values, altitude has {n}")
            if not np.all(np.isfinite(value)):
                raise ValueError(f"profile column '{name}' contains NaN or infinite values")
            setattr(self, name, value)
        if n < 1 or not np.all(np.isfinite(self.altitude)):
            raise ValueError("profile altitude must be a non-empty list of finite numbers")
        if n > 1 and not np.all(np.diff(self.altitude) > 0):
            raise ValueError("profile altitude must be strictly increasing")


class Atmosphere:
    """Density, temperature, pressure and wind at an altitude above the launch pad.

    Parameters
    ----------
    site_altitude : float
        Launch site altitude above mean sea level, m. The world frame's z = 0 is the pad.
    profile : Profile, optional
        Overrides the standard atmosphere and supplies wind; without it the air is still.
    """

    COLUMNS = ("density", "temperature", "pressure", "wind_east", "wind_north", "wind_up")

    def __init__(self, site_altitude=0.0, profile=None):
        self.site_altitude = float(site_altitude)
        self.profile = profile
        t_std, p_std, rho_std = _standard_columns()
        grid = _STANDARD_GRID
        if profile is None:
            zero = np.zeros_like(grid)
            columns = (rho_std, t_std, p_std, zero, zero, zero)
        else:
            grid = np.union1d(grid, profile.altitude)
            columns = self._overlay(grid, profile, *standard_atmosphere(grid))
        self.table = ColumnTable(grid, dict(zip(self.COLUMNS, columns)), axis_name="altitude")

    @staticmethod
    def _overlay(grid, profile, t_std, p_std, rho_std):
        z = profile.altitude
        t_std_k, p_std_k, rho_std_k = standard_atmosphere(z)
        inside = (grid >= z[0]) & (grid <= z[-1])

        def overlay(values, standard_at_knots, standard, relative):
            if values is None:
                return standard
            if relative:
                outside = standard * np.interp(grid, z, values / standard_at_knots)
            else:
                outside = standard + np.interp(grid, z, values - standard_at_knots)
            return np.where(inside, np.interp(grid, z, values), outside)

        temperature = overlay(profile.temperature, t_std_k, t_std, False)
        pressure = overlay(profile.pressure, p_std_k, p_std, True)
        if profile.density is None and (profile.temperature is not None or profile.pressure is not None):
            density = pressure / (R_AIR * temperature)
        else:
            density = overlay(profile.density, rho_std_k, rho_std, True)
        return (density, temperature, pressure, np.interp(grid, z, profile.wind_east),
                np.interp(grid, z, profile.wind_north), np.interp(grid, z, profile.wind_up))

    def __call__(self, z):
        """[density, temperature, pressure, wind_east, wind_north, wind_up] at height z (m above the pad)."""
        return self.table(z + self.site_altitude)[0]

    def speed_of_sound(self, temperature: float | np.ndarray) -> float | np.ndarray:
        return (GAMMA_AIR * R_AIR * temperature) ** 0.5

    def air(self, gravity: Callable[[float], float] = paper_gravity,
            wind: tuple[np.ndarray, np.ndarray] | None = None) -> Air:
        """The Air the compiled dynamics read: this atmosphere's state and gravity on its grid, and its
        wind, or ``wind`` = (grid m MSL, (W, 3)) instead (a stochastic flight's)."""
        grid, data = self.table.axis, self.table.data
        # Keyed by the law itself (equal laws share the table): an id() could be a freed one's, reused.
        key = gravity
        if getattr(self, "_gravity", (None,))[0] != key:
            # g on the grid, kept: a description's flights (a sweep, a benchmark) share their atmosphere
            self._gravity = (key, np.array([gravity(float(z)) for z in grid]))
        g = self._gravity[1]
        thermo = np.column_stack([grid, data[:, 0:3], g])
        if wind is None:
            winds = np.column_stack([grid, data[:, 3:6]])
        else:
            winds = np.column_stack([np.asarray(wind[0], float), np.asarray(wind[1], float)])
        return Air(np.ascontiguousarray(thermo), np.ascontiguousarray(winds), self.site_altitude)


@dataclass
class Air:
    """Tables of the air for the compiled dynamics: ``thermo`` (G, 5) of altitude (m MSL), density,
    temperature, pressure and gravity; ``wind`` (W, 4) of altitude (m MSL) and the wind (east, north,
    up), each linearly interpolated on its own grid and held beyond its ends."""
    thermo: np.ndarray
    wind: np.ndarray
    site_altitude: float

    def __call__(self, z):
        """[density, temperature, pressure, wind_east, wind_north, wind_up] at height z (m above the pad)."""
        rho, temperature, pressure, _, we, wn, wu = air_at(self.thermo, self.wind, z + self.site_altitude)
        return rho, temperature, pressure, we, wn, wu

    def gravity(self, altitude_msl: float) -> float:
        return air_at(self.thermo, self.wind, altitude_msl)[3]

    speed_of_sound = Atmosphere.speed_of_sound


@njit(cache=True, error_model="numpy")
def _row(table, z):
    """(row, weight) of height z (m) in the table's first column: the tables' bracket (a uniform grid,
    as the standard 20 m one, found at once; others bisected)."""
    return bracket(table[:, 0], 0, table.shape[0], z)


@njit(cache=True, error_model="numpy")
def _column(table, i, w, c):
    if table.shape[0] == 1:
        return table[0, c]
    return table[i, c] + w * (table[i + 1, c] - table[i, c])


@njit(cache=True, error_model="numpy")
def air_at(thermo, wind, z):
    """(density, temperature, pressure, gravity, wind east, north, up) at z m above mean sea level."""
    i, w = _row(thermo, z)
    j, v = _row(wind, z)
    return (_column(thermo, i, w, 1), _column(thermo, i, w, 2), _column(thermo, i, w, 3), _column(thermo, i, w, 4),
            _column(wind, j, v, 1), _column(wind, j, v, 2), _column(wind, j, v, 3))
