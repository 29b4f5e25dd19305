"""Zero-angle drag coefficient C_D0(Ma) = C_A0 estimated from the geometry (reference area: the largest
body cross-section): the component build-up of Barrowman's thesis as OpenRocket implements it
(Niskanen, "OpenRocket technical documentation", 2013, section 3.4; equation numbers below are its):

- Skin friction (3.78-3.85): fully turbulent Cf = 1 / (1.50 ln Re - 5.6)^2 on the rocket's length
  (1.48e-2 below Re 1e4), corrected for compressibility, and never below each surface's
  roughness-limited value 0.032 (roughness / length)^0.2; on the bodies' wetted area with the
  fineness correction 1 + 1 / (2 f_B), and on both sides of every fin with 1 + 2 t / c_mac.
- Body pressure drag: noses and shoulders (3.86-3.87, B.1-B.8) from the joint angle phi at low speed
  (0.8 sin^2 phi), rising as a M^b to the cone's transonic value; conical wave drag above (Hoerner's
  2.1 sin^2 e + 0.5 sin e / beta, where e is the equivalent cone's half angle), times the ogive's shape
  factor 0.72 (k - 0.5)^2 + 0.82 (other shapes keep the cone's value: an upper estimate).
  Boattails (3.88): the base drag over their frontal area, faded out as length / (d_fore - d_aft)
  goes from 1 to 3.
- Fin pressure drag (3.89-3.93) on the frontal area N t s: the leading edge (a cylinder in cross
  flow if rounded or airfoil-shaped, the stagnation pressure if square) times cos^2 of its sweep, and
  the trailing edge's base drag (all of it square, half rounded, none for an airfoil).
- Base drag (3.94): 0.12 + 0.13 Ma^2 subsonic, 0.25 / Ma supersonic, on the base; with the motor
  burning, the nozzle exit (taken as the motor's cross-section) fills that part of it.
- Launch lugs: open tubes, the wall a blunt ring (stagnation pressure ahead, base pressure behind)
  and the bore's pipe friction. (The documentation's 3.95-3.96 takes a lug longer than its diameter
  as a solid cylinder: for the model rocket's 35 x 7 mm lug that is 0.067 against this 0.047, and
  OpenRocket 24.12's pressure drag of that rocket is that of this model within 0.006.)
- Rail buttons: cylinders in cross flow (C_D 1.2 times the stagnation pressure ratio; Hoerner,
  "Fluid-dynamic drag", 3-9) at the mean speed of a turbulent boundary layer's linear profile over
  their height, thickness 0.37 x Re_x^-0.2. OpenRocket uses the cylinder curve of NACA TN 2960 times
  its blunt-body factor 0.85 q_stag/q: about 10 % less than this at Ma 0.3.

This is an estimate for a rocket without a measured drag curve; the description's ``drag.scale``
scales it, and a measured C_D(Ma) curve replaces it.
"""
from __future__ import annotations

import math

import numpy as np

from rocket_sim.aero.components import Airframe, LaunchLug
from rocket_sim.core.constants import GAMMA_AIR, R_AIR

TERMS = ("friction", "pressure", "base", "parasitic")
LOW_SPEED_MACH = 0.1
"""The Mach number the Ma = 0 row is computed at (about 34 m/s): friction needs a speed."""


def friction_coefficient(reynolds: float, mach: float, length: float, roughness: float) -> float:
    """Skin friction coefficient of a surface of ``roughness`` (m) on a body of ``length`` (m)."""
    turbulent = 1.48e-2 if reynolds < 1e4 else 1.0 / (1.50 * math.log(reynolds) - 5.6) ** 2
    sub, sup = 1 - 0.1 * mach**2, 1 / (1 + 0.15 * mach**2) ** 0.58
    rough_sub, rough_sup = 1 - 0.1 * mach**2, 1 / (1 + 0.18 * mach**2)
    w = min(max((mach - 0.9) / 0.2, 0.0), 1.0)  # compressibility blended over Ma 0.9-1.1
    turbulent *= (1 - w) * sub + w * sup
    limited = 0.032 * (roughness / length) ** 0.2 * ((1 - w) * rough_sub + w * rough_sup) if roughness > 0 else 0.0
    return max(turbulent, limited)


def stagnation(mach: float) -> float:
    """Pressure drag coefficient of a blunt face: 0.85 q_stag / q (B.1-B.2)."""
    if mach <= 1:
        ratio = 1 + mach**2 / 4 + mach**4 / 40
    else:
        ratio = 1.84 - 0.76 / mach**2 + 0.166 / mach**4 + 0.035 / mach**6
    return 0.85 * ratio


def base(mach: float) -> float:
    return 0.12 + 0.13 * mach**2 if mach <= 1 else 0.25 / mach


def _rounded_edge(mach):
    """Pressure drag of a rounded leading edge normal to the flow (3.89)."""
    if mach < 0.9:
        return (1 - mach**2) ** -0.417 - 1
    if mach < 1:
        # Linear to the supersonic branch (the documentation's 1 / (...) is a typo: it jumps at Ma 1).
        return 1 - 1.785 * (mach - 0.9)
    return 1.214 - 0.502 / mach**2 + 0.1095 / mach**4


def _cone(sin_e, mach):
    """Hoerner's conical wave drag (B.4) with its value and slope at Ma 1 (B.5-B.6), a cubic between
    Ma 1 and 1.3: (C, dC/dMa)."""
    def supersonic(m):
        beta = math.sqrt(m * m - 1)
        return 2.1 * sin_e**2 + 0.5 * sin_e / beta, -0.5 * sin_e * m / beta**3
    c1 = sin_e
    s1 = 4 / (GAMMA_AIR + 1) * (1 - 0.5 * c1)
    if mach >= 1.3:
        return supersonic(mach)
    if mach <= 1:
        return c1, s1
    c2, s2 = supersonic(1.3)
    h, t = 0.3, (mach - 1) / 0.3  # cubic Hermite between (1, c1, s1) and (1.3, c2, s2)
    h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
    dh = (6 * t**2 - 6 * t, 3 * t**2 - 4 * t + 1, -6 * t**2 + 6 * t, 3 * t**2 - 2 * t)
    value = h00 * c1 + h10 * h * s1 + h01 * c2 + h11 * h * s2
    slope = (dh[0] * c1 + dh[1] * h * s1 + dh[2] * c2 + dh[3] * h * s2) / h
    return value, slope


def _fore_pressure(shell, mach):
    """Pressure drag coefficient (on the ring it adds) of a nose or shoulder widening aft."""
    rise = shell.aft_radius - shell.fore_radius
    sin_e = rise / math.hypot(rise, shell.length)
    x, r = shell.stations()
    sin_phi = math.sin(math.atan(max((r[-1] - r[-2]) / (x[-1] - x[-2]), 0.0)))  # the joint angle
    low = 0.8 * sin_phi**2
    factor = 1.0
    if shell.shape == "ogive":
        k = 1.0 if shell.parameter is None else shell.parameter
        factor = 0.72 * (k - 0.5) ** 2 + 0.82
    c, slope = _cone(sin_e, max(mach, 1.0))
    c, slope = factor * c, factor * slope
    if mach >= 1:
        return c
    a = c - low
    if a <= 0:
        return low
    return a * mach ** (slope / a) + low


def _body_pressure(shell, mach):
    if shell.aft_radius > shell.fore_radius:
        ring = math.pi * (shell.aft_radius**2 - shell.fore_radius**2)
        return _fore_pressure(shell, mach) * ring
    if shell.aft_radius < shell.fore_radius:
        ring = math.pi * (shell.fore_radius**2 - shell.aft_radius**2)
        gamma = shell.length / (2 * (shell.fore_radius - shell.aft_radius))
        fade = 1.0 if gamma <= 1 else (3 - gamma) / 2 if gamma < 3 else 0.0
        return base(mach) * fade * ring
    return 0.0


def _fin_pressure(fins, mach):
    leading = _rounded_edge(mach) if fins.cross_section != "square" else stagnation(mach)
    trailing = {"square": 1.0, "rounded": 0.5, "airfoil": 0.0}[fins.cross_section] * base(mach)
    return (leading * fins.leading_edge_cos2 + trailing) * fins.count * fins.thickness * fins.span


def _lug(lug, mach, speed, kinematic_viscosity):
    """A lug open to the flow: its wall a blunt ring (stagnation pressure ahead, base pressure behind)
    and the air through its bore losing Darcy's pipe friction lambda L / d (laminar 64 / Re, else
    Blasius' 0.316 Re^-0.25 of a smooth pipe)."""
    ring = math.pi * (lug.radius**2 - lug.inner_radius**2)
    bore = 0.0
    if lug.inner_radius > 0 and lug.length > 0:
        d = 2 * lug.inner_radius
        re = max(speed * d / kinematic_viscosity, 1.0)
        darcy = 64 / re if re < 2300 else 0.316 * re**-0.25
        bore = darcy * lug.length / d * math.pi * lug.inner_radius**2
    return ((stagnation(mach) + base(mach)) * ring + bore) * lug.count


def _button(button, mach, speed, kinematic_viscosity):
    total = 0.0
    for x in button.stations:
        delta = 0.37 * x * (max(speed * x / kinematic_viscosity, 1.0)) ** -0.2 if x > 0 else 0.0
        h = button.height
        # Mean speed over the button, the boundary layer's profile linear from 0 at the wall to the
        # free stream at delta.
        share = (h - delta / 2) / h if h > delta else h / (2 * delta)
        total += 1.2 * stagnation(mach * share) / 0.85 * share**2 * button.frontal_area
    return total


def drag_terms(airframe: Airframe, mach: float, powered: bool, motor_radius: float = 0.0, speed_of_sound: float = 340.3,
               kinematic_viscosity: float = 1.46e-5) -> dict[str, float]:
    """The parts of C_D0 at ``mach`` (dict over TERMS, each on the reference area), with (powered) or
    without the motor burning; ``motor_radius`` (m), ``speed_of_sound`` (m/s), ``kinematic_viscosity``
    (m^2/s)."""
    a_ref = airframe.reference_area
    length = airframe.length
    speed = max(mach, LOW_SPEED_MACH) * speed_of_sound
    reynolds = speed * length / kinematic_viscosity
    body = 0.0
    for b in airframe.bodies:
        x, r = b.stations()
        wet = np.trapezoid(2 * math.pi * r * np.sqrt(1 + np.gradient(r, x) ** 2), x)
        body += friction_coefficient(reynolds, mach, length, b.roughness) * wet
    fineness = length / (2 * airframe.reference_radius)
    friction = body * (1 + 1 / (2 * fineness))
    pressure = sum(_body_pressure(b, mach) for b in airframe.bodies)
    for fins in airframe.fins:
        cf = friction_coefficient(reynolds, mach, length, fins.roughness)
        friction += cf * (1 + 2 * fins.thickness / fins.planform[0]) * 2 * fins.count * fins.area
        pressure += _fin_pressure(fins, mach)
    base_radius = airframe.bodies[-1].aft_radius
    base_area = math.pi * (base_radius**2 - (min(motor_radius, base_radius) ** 2 if powered else 0.0))
    parasitic = sum((_lug if isinstance(p, LaunchLug) else _button)(p, mach, speed, kinematic_viscosity)
                    for p in airframe.protrusions)
    return {"friction": friction / a_ref, "pressure": pressure / a_ref, "base": base(mach) * base_area / a_ref,
            "parasitic": parasitic / a_ref}


def axial_coefficient(airframe: Airframe, mach: float, powered: bool, motor_radius: float = 0.0,
                      speed_of_sound: float = 340.3, kinematic_viscosity: float = 1.46e-5) -> float:
    """C_A at zero angle of attack at ``mach``, with (powered) or without the motor burning."""
    return sum(drag_terms(airframe, mach, powered, motor_radius, speed_of_sound, kinematic_viscosity).values())


def axial_curve(airframe: Airframe, mach_grid: np.ndarray, powered: bool, motor_radius: float = 0.0,
                site_temperature: float = 288.15) -> np.ndarray:
    """C_A over ``mach_grid`` (sea-level viscosity, speed of sound at ``site_temperature``)."""
    sound = math.sqrt(GAMMA_AIR * R_AIR * site_temperature)
    return np.array([axial_coefficient(airframe, m, powered, motor_radius, sound) for m in mach_grid])
