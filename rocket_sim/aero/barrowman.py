"""Normal force, centre of pressure and roll coefficients from the geometry.

Method (Barrowman 1967 as extended by OpenRocket and RocketPy), reference area the largest body
cross-section:

- Body of revolution segment: C_N_alpha = 2 (A_aft - A_fore) / A_ref at
  x = x_fore + (L A_aft - V) / (A_aft - A_fore) (slender-body theory: zero for a cylinder), applied as
  C_N_alpha sin(alpha); plus body lift K (A_planform / A_ref) sin^2(alpha), K = 1.1, at the planform
  centroid, which matters at larger angles of attack.
- Fin set: one fin's C_N_alpha = 2 pi A_R (A_f / A_ref) / (2 + sqrt(4 + (beta A_R / cos G_c)^2)) with
  A_R = 2 s^2 / A_f, G_c the midchord sweep, beta = sqrt(1 - Ma^2) (Prandtl-Glauert, Ma <= 0.8); above
  Ma 1.2 the supersonic flat-plate value 4 (A_f / A_ref) / sqrt(Ma^2 - 1) (Ackeret), linear between.
  N fins give N/2 times one fin, times the fin-body interference 1 + r / (s + r). The centre of pressure
  is a quarter of the mean aerodynamic chord behind its leading edge.
- Pitch damping about the centre of pressure: each component's normal force at its own x_i sees the
  rotation's velocity omega (x_i - X_cp) there, so c_mq = -(2 / d^2) sum C_N_alpha,i (x_i - X_cp)^2
  (small angles; rocket_sim.core.rocket.Aerodynamics says how the model adds the part about the CM).
- Roll: C_R = N C_N_alpha,1 alpha_f about the fins' mean-aerodynamic-chord radius r_f = r + y_mac; the
  rocket model turns roll rate into fin angle of attack, which gives the roll damping.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from rocket_sim.aero.components import Airframe, FinSet, Shell

BODY_LIFT_K = 1.1
SUBSONIC_LIMIT = 0.8
SUPERSONIC_START = 1.2


def shell_normal_force(shell: Shell, a_ref: float) -> tuple[float, float, float, float]:
    """(C_N_alpha, x_cp, planform_area, x_planform) of a body of revolution."""
    x, r = shell.stations()
    area = math.pi * r**2
    a_fore, a_aft = math.pi * shell.fore_radius**2, math.pi * shell.aft_radius**2
    volume = np.trapezoid(area, x)
    planform = np.trapezoid(2 * r, x)
    x_plan = np.trapezoid(2 * r * x, x) / planform
    if abs(a_aft - a_fore) < 1e-15:
        return 0.0, shell.position + shell.length / 2, planform, x_plan
    x_cp = shell.position + (shell.length * a_aft - volume) / (a_aft - a_fore)
    return 2 * (a_aft - a_fore) / a_ref, x_cp, planform, x_plan


def _single_fin_slope_subsonic(fins, a_ref, beta):
    aspect = 2 * fins.span**2 / fins.area
    gamma_c = fins.planform[3]
    return 2 * math.pi * aspect * (fins.area / a_ref) / (2 + math.sqrt(4 + (beta * aspect / math.cos(gamma_c)) ** 2))


def single_fin_slope(fins: FinSet, a_ref: float, mach: float) -> float:
    """C_N_alpha (per rad) of one fin of the set, reference area a_ref, at Mach ``mach``."""
    if mach <= SUBSONIC_LIMIT:
        return _single_fin_slope_subsonic(fins, a_ref, math.sqrt(1 - mach**2))
    if mach >= SUPERSONIC_START:
        return 4 * (fins.area / a_ref) / math.sqrt(mach**2 - 1)
    low = _single_fin_slope_subsonic(fins, a_ref, math.sqrt(1 - SUBSONIC_LIMIT**2))
    high = 4 * (fins.area / a_ref) / math.sqrt(SUPERSONIC_START**2 - 1)
    w = (mach - SUBSONIC_LIMIT) / (SUPERSONIC_START - SUBSONIC_LIMIT)
    return (1 - w) * low + w * high


def fin_set_normal_force(fins: FinSet, a_ref: float, mach: float) -> tuple[float, float]:
    """(C_N_alpha, x_cp) of a fin set with fin-body interference."""
    mac, _, x_mac, _ = fins.planform
    interference = 1 + fins.body_radius / (fins.span + fins.body_radius)
    return fins.count / 2 * single_fin_slope(fins, a_ref, mach) * interference, fins.position + x_mac + mac / 4


def roll_arm(fins: FinSet) -> float:
    return fins.body_radius + fins.planform[1]


def contributions(airframe: Airframe, mach: float) -> list[tuple[float, float, float, float]]:
    """Per component: (C_N_alpha per rad, its x_cp, body-lift coefficient of sin^2 alpha, its x)."""
    a_ref = airframe.reference_area
    parts = []
    for shell in airframe.bodies:
        slope, x_cp, planform, x_plan = shell_normal_force(shell, a_ref)
        parts.append((slope, x_cp, BODY_LIFT_K * planform / a_ref, x_plan))
    for fins in airframe.fins:
        parts.append((*fin_set_normal_force(fins, a_ref, mach), 0.0, 0.0))
    return parts


def pitch_damping(airframe: Airframe, mach: float) -> float:
    """c_mq about the small-angle centre of pressure at a Mach number (per unit omega d / (2 V))."""
    slope, x_cp, _, _ = np.array(contributions(airframe, mach)).T
    if slope.sum() == 0:
        return 0.0
    centre = (slope * x_cp).sum() / slope.sum()
    return -2.0 / (4.0 * airframe.reference_area / math.pi) * (slope * (x_cp - centre) ** 2).sum()


def normal_force(airframe: Airframe, alpha: ArrayLike, mach: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(C_N, X_cp in m, C_N_alpha per rad) at angles of attack ``alpha`` (rad, scalar or array) and a
    Mach number. At alpha = 0, C_N is 0 and X_cp is its small-angle limit, weighted by C_N_alpha."""
    slope, x_cp, lift, x_lift = np.array(contributions(airframe, mach)).T
    alpha = np.asarray(alpha, dtype=float)
    s = np.sin(alpha)[..., None]
    small = (alpha < 1e-9)[..., None]
    potential = np.where(small, slope, slope * s)
    body_lift = np.where(small, 0.0, lift * s * s)
    total = potential.sum(-1) + body_lift.sum(-1)
    moment = (potential * x_cp).sum(-1) + (body_lift * x_lift).sum(-1)
    centre = np.where(total != 0, moment / np.where(total != 0, total, 1.0), airframe.length / 2)
    c_n = np.where(small[..., 0], 0.0, total)
    return c_n, centre, slope.sum()
