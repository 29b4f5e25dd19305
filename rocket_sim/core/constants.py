"""Physical constants of the dynamic models (the paper's Table 1, with its mu_0 typo corrected)."""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

GAMMA_AIR = 1.4
"""Ratio of specific heats of air."""
R_AIR = 287.0
"""Gas constant of air, J/(kg K)."""
G0 = 9.80665
"""Standard gravity, m/s^2: the ISA's, ERA5's geopotential and the g an accelerometer counts in."""
THETA_0 = 291.15
"""Sutherland reference temperature, K."""
MU_0 = 1.827e-5
"""Sutherland reference dynamic viscosity, Pa s (the paper prints 1.827e-7, a typo)."""
SUTHERLAND_C = 120.0
"""Sutherland's constant for air, K."""
M_EARTH = 5.974e24
"""Mass of the Earth, kg."""
R_EARTH = 6378100.0
"""Radius of the Earth, m."""
G_UNIVERSAL = 6.673e-11
"""Universal gravitational constant, m^3/(kg s^2)."""
EARTH_ROTATION_RATE = 7.292115e-5
"""The Earth's rotation rate (rad/s, WGS-84)."""
WGS84_GM, WGS84_A, WGS84_F, WGS84_J2 = 3.986004418e14, 6378137.0, 1 / 298.257223563, 1.08262982e-3
"""WGS-84: the Earth's gravitational constant (m^3/s^2), equatorial radius (m), flattening, and its
second zonal harmonic J2 (from the normalised C_20 = -0.484166774985e-3: J2 = -sqrt(5) C_20)."""


def gravity(altitude_msl: float | np.ndarray) -> float | np.ndarray:
    """Gravitational acceleration (m/s^2) at a geometric altitude above sea level (m), eq. (27).

    The paper omits G from (27); g = G M_E / (r_E + z)^2.
    """
    r = R_EARTH + altitude_msl
    return G_UNIVERSAL * M_EARTH / (r * r)


@dataclass(frozen=True)
class ConstantGravity:
    """g (m/s^2) the same at every altitude: the option for comparisons with tools that hold it."""
    g: float

    def __call__(self, altitude_msl):
        return self.g


@dataclass(frozen=True)
class J2Gravity:
    """The Earth's gravitation (m/s^2, the radial part; no centrifugal term) over the WGS-84 ellipsoid
    at a latitude (deg), with its oblateness to first order:
    g = GM / r^2 (1 - 3/2 J2 (a / r)^2 (3 sin^2 phi - 1)), r the ellipsoid's geocentric radius there
    plus the altitude. With the Earth's rotation (the centrifugal term), it gives the normal gravity
    9.7803 m/s^2 at the equator and 9.8322 at the poles."""
    latitude: float

    def __call__(self, altitude_msl):
        phi = math.radians(self.latitude)
        b = WGS84_A * (1 - WGS84_F)
        c, s = math.cos(phi), math.sin(phi)
        surface = math.sqrt(((WGS84_A**2 * c) ** 2 + (b**2 * s) ** 2) / ((WGS84_A * c) ** 2 + (b * s) ** 2))
        r = surface + altitude_msl
        return WGS84_GM / r**2 * (1 - 1.5 * WGS84_J2 * (WGS84_A / r) ** 2 * (3 * s * s - 1))


GRAVITY_MODELS = ("inverse_square", "constant", "wgs84_j2")
"""A description's ``launch.gravity``: the paper's eq. (27), its value at the pad held constant, or
the WGS-84 ellipsoid's gravitation with J2 at the site's latitude."""


def gravity_model(name: str, site_altitude: float, latitude: float = 0.0) -> Callable[[float], float]:
    if name == "wgs84_j2":
        return J2Gravity(latitude)
    return gravity if name == "inverse_square" else ConstantGravity(gravity(site_altitude))


def dynamic_viscosity(temperature: float | np.ndarray) -> float | np.ndarray:
    """Dynamic viscosity of air (Pa s) at a temperature (K), Sutherland's law, eq. (15)."""
    return MU_0 * (THETA_0 + SUTHERLAND_C) / (temperature + SUTHERLAND_C) * (temperature / THETA_0) ** 1.5
