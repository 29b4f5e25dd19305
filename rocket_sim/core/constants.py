"""Physical constants of the dynamic models (the paper's Table 1, with its mu_0 typo corrected)."""
from dataclasses import dataclass

GAMMA_AIR = 1.4
"""Ratio of specific heats of air."""
R_AIR = 287.0
"""Gas constant of air, J/(kg K)."""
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


def gravity(altitude_msl):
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


GRAVITY_MODELS = ("inverse_square", "constant")
"""A description's ``launch.gravity``: the paper's eq. (27), or its value at the pad held constant."""


def gravity_model(name, site_altitude):
    return gravity if name == "inverse_square" else ConstantGravity(gravity(site_altitude))


def dynamic_viscosity(temperature):
    """Dynamic viscosity of air (Pa s) at a temperature (K), Sutherland's law, eq. (15)."""
    return MU_0 * (THETA_0 + SUTHERLAND_C) / (temperature + SUTHERLAND_C) * (temperature / THETA_0) ** 1.5
