"""Builders of small rockets and atmospheres for the physics tests, made in code so that each test
states the physics it sets up."""
import math

import numpy as np
import pytest

from rocket_sim import kernel_cache

kernel_cache.configure()  # the test harness, like the CLI, keeps kernels keyed by their sources

from rocket_sim.core.atmosphere import Atmosphere, Profile  # noqa: E402
from rocket_sim.core.rocket import Aerodynamics, Geometry, Integration, Recovery, RocketConfiguration  # noqa: E402
from rocket_sim.core.tables import ColumnTable, Table  # noqa: E402

G0 = 9.80665


def constant_gravity(altitude_msl):
    return G0


def still_mass(mass=5.0, x_cm=1.2, i_xx=2.0, i_yy=None, i_zz=0.01, c_da=0.0):
    ones = np.ones(2)
    return ColumnTable([0.0, 1.0], {"mass": mass * ones, "x_cm": x_cm * ones, "i_xx": i_xx * ones,
                                    "i_yy": (i_xx if i_yy is None else i_yy) * ones, "i_zz": i_zz * ones,
                                    "c_da": c_da * ones})


NO_THRUST = ColumnTable([0.0, 1.0], {"thrust": [0.0, 0.0]})


def rocket(mass_properties=None, thrust=NO_THRUST, c_a=0.0, c_n_alpha=10.0, x_cp=1.6, c_r_slope=0.0, eta=0.0,
           r_f=0.07, x_f=2.3, diameter=0.08, x_accel=1.0, recovery=Recovery(), c_mq=0.0, c_lp=0.0):
    alpha = np.linspace(0, math.pi, 181)
    aero = Aerodynamics(
        c_a=Table.constant(c_a),
        c_n=Table({"alpha": alpha}, c_n_alpha * np.sin(alpha)),
        x_cp=Table.constant(x_cp),
        c_r=Table({"alpha_f": [-1.0, 1.0]}, [-c_r_slope, c_r_slope]),
        c_mq=Table.constant(c_mq),
        c_lp=Table.constant(c_lp),
    )
    geometry = Geometry(x_rb=2.5, a_rb=math.pi * diameter**2 / 4, x_f=x_f, r_f=r_f, eta=eta, x_accel=x_accel)
    return RocketConfiguration("test", thrust, mass_properties or still_mass(), aero, geometry, recovery)


def uniform_air(density=1.2, temperature=288.15, wind=(0.0, 0.0, 0.0)):
    """Air of one density, temperature and wind at every altitude."""
    z = np.array([-2000.0, 100000.0])
    return Atmosphere(0.0, Profile(z, np.full(2, wind[0]), np.full(2, wind[1]), np.full(2, wind[2]),
                                   temperature=np.full(2, temperature), density=np.full(2, density)))


def vacuum():
    return uniform_air(density=0.0)


@pytest.fixture
def tight():
    return Integration(rtol=1e-10, atol=1e-10, max_step=0.5, max_time=600.0)
