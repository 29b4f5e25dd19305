"""The parachute dynamic model, Section 3.2: state (X, P), three degrees of freedom.

Drag opposes the air-relative velocity V = X_dot - W with magnitude 1/2 rho V^2 C_D A_P (40), along
the unit vector -V_hat (the paper's (41) omits the normalisation).
"""
import math

import numpy as np

from rocket_sim.core.constants import gravity as paper_gravity


class ParachuteModel:
    """Point mass ``mass`` (kg, rocket and parachute) under a drag area ``c_d * area`` (m^2).

    c_d_area = 0 gives a drag-free ballistic point mass.
    """

    def __init__(self, mass, c_d_area, atmosphere, gravity=paper_gravity):
        self.mass = float(mass)
        self.c_d_area = float(c_d_area)
        self.atmosphere = atmosphere
        self.gravity = gravity

    def state(self, position, velocity):
        return np.r_[position, self.mass * np.asarray(velocity, float)]

    def __call__(self, t, y):
        x, yy, z, px, py, pz = y.tolist()
        m = self.mass
        rho, _, _, w_e, w_n, w_u = self.atmosphere(z)
        vx, vy, vz = px / m, py / m, pz / m
        ux, uy, uz = vx - w_e, vy - w_n, vz - w_u
        # 1/2 rho V^2 C_D A along -V_hat is -1/2 rho |V| C_D A V.
        k = -0.5 * rho * math.sqrt(ux * ux + uy * uy + uz * uz) * self.c_d_area
        g = self.gravity(z + self.atmosphere.site_altitude)
        return [vx, vy, vz, k * ux, k * uy, k * uz - m * g]

    @staticmethod
    def altitude(t, y):
        return y[2]
