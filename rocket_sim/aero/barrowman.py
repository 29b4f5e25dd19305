"""Normal force, centre of pressure and roll coefficients from the geometry.

Method (Barrowman 1967 as extended by OpenRocket and RocketPy), reference area the largest body
cross-section:

- Body of revolution segment: C_N_alpha = 2 (A_aft - A_fore) / A_ref at
  x = x_fore + (L A_aft - V) / (A_aft - A_fore) (slender-body theory: zero for a cylinder), applied as
  C_N_alpha sin(alpha); plus body lift K (A_planform / A_ref) sin^2(alpha), K = 1.1, at the planform
  centroid, which matters at larger angles of attack.
- Fin set (OpenRocket's method, its technical documentation 3.2.2): one fin's subsonic C_N_alpha =
  2 pi A_R (A_f / A_ref) / (2 + sqrt(4 + (beta A_R / cos G_c)^2)) with A_R = 2 s^2 / A_f, G_c the
  midchord sweep, beta = sqrt(1 - Ma^2) (Diederich, Prandtl-Glauert), up to Ma 0.9; from Ma 1.5 the
  flat plate's third-order Busemann pressure coefficient (A_f / A_ref) (K_1 + K_2 a + K_3 a^2), a the
  angle of attack up to the 20 degree stall (K_1 = 2 / beta, beta = sqrt(Ma^2 - 1): one surface's
  linear term, as OpenRocket has it); between, the quartic that meets both in value and slope, with no
  curvature at Ma 0.9, so C_N_alpha is continuous and smooth through Mach 1. N fins give N/2 times
  one fin (0.948 to 0.75 for 5 to more than 8 fins: fin-fin interference), times the fin-body
  interference 1 + r / (s + r). The centre of pressure lies on the mean aerodynamic chord at a
  quarter of it up to Ma 0.5 and at (A_R beta - 0.67) / (2 A_R beta - 1) of it from Ma 2 (an empirical
  fit to supersonic fin theory), joined by the quintic meeting the second in value and three
  derivatives and the first in value and slope.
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
from rocket_sim.core.constants import GAMMA_AIR

BODY_LIFT_K = 1.1
SUBSONIC_LIMIT = 0.9
SUPERSONIC_START = 1.5
FIN_STALL = math.radians(20.0)
CP_SUBSONIC_LIMIT = 0.5
CP_SUPERSONIC_START = 2.0
FIN_FIN_INTERFERENCE = {5: 0.948, 6: 0.913, 7: 0.854, 8: 0.810}
"""Normal force of N fins against N/2 single fins (OpenRocket's technical documentation: 6 and 8 fins
1.37 and 1.62 times 4, 5 and 7 between; 0.75 beyond 8)."""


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


def _aspect(fins):
    return 2 * fins.span**2 / fins.area


def _subsonic(fins, a_ref, mach):
    """One fin's subsonic C_N_alpha and its derivative with respect to Mach."""
    aspect = _aspect(fins)
    k = aspect / (2 * math.cos(fins.planform[3]))
    root = math.sqrt(1 + (1 - mach**2) * k**2)
    scale = math.pi * aspect * fins.area / a_ref
    return scale / (1 + root), scale * mach * k**2 / (root * (1 + root) ** 2)


def busemann(mach: float) -> tuple[float, float, float]:
    """(K_1, K_2, K_3) of the third-order supersonic pressure coefficient of a flat plate, Ma > 1."""
    b2 = mach**2 - 1
    beta = math.sqrt(b2)
    k2 = ((GAMMA_AIR + 1) * mach**4 - 4 * b2) / (4 * b2**2)
    k3 = ((GAMMA_AIR + 1) * mach**8 + (2 * GAMMA_AIR**2 - 7 * GAMMA_AIR - 5) * mach**6 + 10 * (GAMMA_AIR + 1) * mach**4 + 8) / (
        6 * beta**7)
    return 2 / beta, k2, k3


def _supersonic(fins, a_ref, mach, alpha):
    """One fin's supersonic C_N_alpha at angles of attack ``alpha`` (rad) and its small-angle
    derivative with respect to Mach."""
    a = np.minimum(np.minimum(alpha, math.pi - alpha), FIN_STALL)
    k1, k2, k3 = busemann(mach)
    ratio = fins.area / a_ref
    return ratio * (k1 + k2 * a + k3 * a * a), -2 * ratio * mach / (mach**2 - 1) ** 1.5


def single_fin_slope(fins: FinSet, a_ref: float, mach: float, alpha: ArrayLike = 0.0) -> np.ndarray:
    """C_N_alpha (per rad) of one fin of the set, reference area a_ref, at Mach ``mach`` and angles of
    attack ``alpha`` (rad; the slope depends on them above Ma 0.9)."""
    alpha = np.asarray(alpha, dtype=float)
    if mach <= SUBSONIC_LIMIT:
        return np.full(alpha.shape, _subsonic(fins, a_ref, mach)[0])
    if mach >= SUPERSONIC_START:
        return _supersonic(fins, a_ref, mach, alpha)[0]
    low, low_slope = _subsonic(fins, a_ref, SUBSONIC_LIMIT)
    high, high_slope = _supersonic(fins, a_ref, SUPERSONIC_START, alpha)
    # p(M) = low + low_slope h + c3 h^3 + c4 h^4, h = M - 0.9, meeting the supersonic value and slope.
    span = SUPERSONIC_START - SUBSONIC_LIMIT
    rest, rest_slope = high - low - low_slope * span, high_slope - low_slope
    c4 = (rest_slope * span - 3 * rest) / span**4
    c3 = (rest - c4 * span**4) / span**3
    h = mach - SUBSONIC_LIMIT
    return low + low_slope * h + c3 * h**3 + c4 * h**4


def fin_cp_fraction(fins: FinSet, mach: float) -> float:
    """The fins' centre of pressure as a fraction of the mean aerodynamic chord behind its leading edge."""
    if mach <= CP_SUBSONIC_LIMIT:
        return 0.25
    aspect = _aspect(fins)

    def supersonic(m):
        beta = math.sqrt(m**2 - 1)
        value = (aspect * beta - 0.67) / (2 * aspect * beta - 1)
        return value, 0.34 * aspect / (2 * aspect * beta - 1) ** 2 * m / beta

    if mach >= CP_SUPERSONIC_START:
        return supersonic(mach)[0]
    # p(M) = f(2) + f'(2) h + c4 h^4 + c5 h^5, h = M - 2, with p(0.5) = 0.25 and p'(0.5) = 0.
    f2, d2 = supersonic(CP_SUPERSONIC_START)
    h0 = CP_SUBSONIC_LIMIT - CP_SUPERSONIC_START
    c4, c5 = np.linalg.solve([[h0**4, h0**5], [4 * h0**3, 5 * h0**4]], [0.25 - f2 - d2 * h0, -d2])
    h = mach - CP_SUPERSONIC_START
    return float(f2 + d2 * h + c4 * h**4 + c5 * h**5)


def fin_set_normal_force(fins: FinSet, a_ref: float, mach: float, alpha: ArrayLike = 0.0) -> tuple[np.ndarray, float]:
    """(C_N_alpha at ``alpha``, x_cp) of a fin set with fin-fin and fin-body interference."""
    mac, _, x_mac, _ = fins.planform
    interference = 1 + fins.body_radius / (fins.span + fins.body_radius)
    crowding = FIN_FIN_INTERFERENCE.get(fins.count, 1.0 if fins.count < 5 else 0.75)
    slope = fins.count / 2 * single_fin_slope(fins, a_ref, mach, alpha) * interference * crowding
    return slope, fins.position + x_mac + fin_cp_fraction(fins, mach) * mac


def roll_arm(fins: FinSet) -> float:
    return fins.body_radius + fins.planform[1]


def contributions(airframe: Airframe, mach: float, alpha: ArrayLike = 0.0) -> list[tuple]:
    """Per component: (C_N_alpha per rad at ``alpha``, its x_cp, body-lift coefficient of sin^2 alpha,
    its x); each C_N_alpha has the shape of ``alpha``."""
    a_ref, shape = airframe.reference_area, np.shape(alpha)
    parts = []
    for shell in airframe.bodies:
        slope, x_cp, planform, x_plan = shell_normal_force(shell, a_ref)
        parts.append((np.full(shape, slope), x_cp, BODY_LIFT_K * planform / a_ref, x_plan))
    for fins in airframe.fins:
        parts.append((*fin_set_normal_force(fins, a_ref, mach, alpha), 0.0, 0.0))
    return parts


def pitch_damping(airframe: Airframe, mach: float) -> float:
    """c_mq about the small-angle centre of pressure at a Mach number (per unit omega d / (2 V))."""
    slope, x_cp, _, _ = (np.array(column, dtype=float) for column in zip(*contributions(airframe, mach)))
    if slope.sum() == 0:
        return 0.0
    centre = (slope * x_cp).sum() / slope.sum()
    return -2.0 / (4.0 * airframe.reference_area / math.pi) * (slope * (x_cp - centre) ** 2).sum()


def normal_force(airframe: Airframe, alpha: ArrayLike, mach: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(C_N, X_cp in m, C_N_alpha per rad at alpha 0) at angles of attack ``alpha`` (rad, scalar or
    array) and a Mach number. At alpha = 0, C_N is 0 and X_cp is its small-angle limit, weighted by
    C_N_alpha."""
    alpha = np.asarray(alpha, dtype=float)
    parts = contributions(airframe, mach, alpha)
    slope = np.stack([p[0] for p in parts], axis=-1)
    x_cp, lift, x_lift = (np.array([p[k] for p in parts], dtype=float) for k in (1, 2, 3))
    s = np.sin(alpha)[..., None]
    small = (alpha < 1e-9)[..., None]
    potential = np.where(small, slope, slope * s)
    body_lift = np.where(small, 0.0, lift * s * s)
    total = potential.sum(-1) + body_lift.sum(-1)
    moment = (potential * x_cp).sum(-1) + (body_lift * x_lift).sum(-1)
    centre = np.where(total != 0, moment / np.where(total != 0, total, 1.0), airframe.length / 2)
    c_n = np.where(small[..., 0], 0.0, total)
    return c_n, centre, float(sum(p[0] for p in contributions(airframe, mach)))
