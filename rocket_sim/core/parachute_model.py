"""The parachute dynamic model, Section 3.2: state (X, P), three degrees of freedom.

Drag opposes the air-relative velocity V = X_dot - W with magnitude 1/2 rho V^2 C_D A_P (40), along
the unit vector -V_hat (the paper's (41) omits the normalisation). The equations are the CHUTE mode of
the compiled derivative (rocket_sim.core.rocket_model.derivative), on the X and P slots of its state;
this class gives them the (X, P) form of the paper.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rocket_sim.core.atmosphere import Air
from rocket_sim.core.constants import gravity as paper_gravity
from rocket_sim.core.rocket_model import CFG_SIZE, CHUTE, CHUTE_CDA, CHUTE_MASS, MODE, SITE, STATE_SIZE, derivative


class ParachuteModel:
    """Point mass ``mass`` (kg, rocket and parachute) under a drag area ``c_d_area`` (m^2).

    c_d_area = 0 gives a drag-free ballistic point mass.
    """

    def __init__(self, mass, c_d_area, atmosphere, gravity=paper_gravity, cfg=None):
        """``cfg``: a flight's cfg row in CHUTE mode (its parachute inflating, the frame turning) instead."""
        self.mass = float(mass)
        self.c_d_area = float(c_d_area)
        self.air = atmosphere if isinstance(atmosphere, Air) else atmosphere.air(gravity)
        if cfg is None:
            cfg = np.zeros(CFG_SIZE)
            cfg[[MODE, CHUTE_MASS, CHUTE_CDA, SITE]] = CHUTE, self.mass, self.c_d_area, self.air.site_altitude
        self.cfg = cfg
        self._none = (np.zeros(1), np.zeros(11, dtype=np.int64))

    @property
    def atmosphere(self) -> Air:
        return self.air

    def gravity(self, altitude_msl: float) -> float:
        return self.air.gravity(altitude_msl)

    def state(self, position: ArrayLike, velocity: ArrayLike) -> np.ndarray:
        return np.r_[position, self.mass * np.asarray(velocity, float)]

    def __call__(self, t, y):
        full, dy = np.zeros(STATE_SIZE), np.zeros(STATE_SIZE)
        full[0:3], full[3], full[7:10] = y[0:3], 1.0, y[3:6]
        derivative(float(t), full, self.cfg, *self._none, self.air.thermo, self.air.wind, dy, np.zeros(64))
        return np.r_[dy[0:3], dy[7:10]]

    @staticmethod
    def altitude(t: float, y: np.ndarray) -> float:
        return y[2]
