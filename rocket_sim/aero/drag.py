"""Zero-angle axial force coefficient C_A(Ma) estimated from the geometry (reference area: the largest
body cross-section). A component build-up in the manner of OpenRocket's, simplified:

- Skin friction: turbulent flat plate Cf = 0.074 Re^-0.2 over the body length (Re at least 1e5: a
  rocket's boundary layer is turbulent in practice), at least the roughness-limited value
  0.032 (roughness / length)^0.2 for ``roughness`` (m, 60 um: ordinary paint),
  times (1 - 0.1 Ma^2) subsonic or 1 / (1 + 0.15 Ma^2)^0.58 supersonic; wetted areas of the bodies
  (with a 1 + 1 / (2 f) fineness correction) and both sides of every fin (with 1 + 2 t / c).
- Fin leading edges (rounded): a quarter of the stagnation pressure over the frontal area N t s.
- Nose and transitions: wave drag above Ma 0.8 from the equivalent cone's half angle theta,
  (0.083 + 0.096 / Ma^2) (theta / 10 deg)^1.69 for Ma >= 1 (a classic fit for cones), ramped in
  over Ma 0.8-1.0; fore-body pressure drag is negligible below that for smooth shapes.
- Base drag: 0.12 + 0.13 Ma^2 subsonic, 0.25 / Ma supersonic, on the base area; with the motor burning,
  the nozzle exit (taken as the motor's cross-section) fills that part of the base.

This is an estimate for a rocket without a measured drag curve; the description's ``drag.scale``
scales it, and a measured C_D(Ma) curve replaces it.
"""
import math

import numpy as np

from rocket_sim.core.constants import GAMMA_AIR, R_AIR

DEFAULT_ROUGHNESS = 60e-6
ROUNDED_EDGE = 0.25
"""Share of the stagnation pressure a rounded fin leading edge feels over its frontal area."""


def skin_friction(reynolds, mach, length, roughness=DEFAULT_ROUGHNESS):
    cf = 0.074 * max(reynolds, 1e5) ** -0.2
    cf = max(cf, 0.032 * (roughness / length) ** 0.2)
    return cf * ((1 - 0.1 * mach**2) if mach < 1 else 1 / (1 + 0.15 * mach**2) ** 0.58)


def _stagnation(mach):
    """Stagnation pressure coefficient behind a normal shock or isentropic, for blunt edges."""
    if mach < 1:
        return 1 + mach**2 / 4 + mach**4 / 40
    return 1.84 - 0.76 / mach**2 + 0.166 / mach**4 + 0.035 / mach**6


def _cone_wave(theta, mach):
    if mach < 0.8 or theta <= 0:
        return 0.0
    full = (0.083 + 0.096 / max(mach, 1.0) ** 2) * (math.degrees(theta) / 10.0) ** 1.69
    return full * min(1.0, (mach - 0.8) / 0.2)


def _base(mach):
    return 0.12 + 0.13 * mach**2 if mach < 1 else 0.25 / mach


def axial_coefficient(airframe, mach, powered, motor_radius=0.0, speed_of_sound=340.3, kinematic_viscosity=1.46e-5,
                      roughness=DEFAULT_ROUGHNESS):
    """C_A at zero angle of attack at ``mach``, with (powered) or without the motor burning."""
    a_ref = airframe.reference_area
    length = airframe.length
    speed = max(mach, 0.1) * speed_of_sound  # the low-speed row stands for flight at ~30 m/s
    cf = skin_friction(speed * length / kinematic_viscosity, mach, length, roughness)
    fineness = length / (2 * airframe.reference_radius)
    wet_body = sum(np.trapezoid(2 * math.pi * r * np.sqrt(1 + np.gradient(r, x) ** 2), x)
                   for x, r in (b.stations() for b in airframe.bodies))
    c_a = cf * (1 + 1 / (2 * fineness)) * wet_body / a_ref
    for fins in airframe.fins:
        mac = fins.planform[0]
        c_a += cf * (1 + 2 * fins.thickness / mac) * 2 * fins.count * fins.area / a_ref
        c_a += ROUNDED_EDGE * _stagnation(mach) * fins.count * fins.thickness * fins.span / a_ref
    for body in airframe.bodies:
        if body.aft_radius > body.fore_radius:
            theta = math.atan((body.aft_radius - body.fore_radius) / body.length)
            c_a += _cone_wave(theta, mach) * math.pi * (body.aft_radius**2 - body.fore_radius**2) / a_ref
    base_radius = airframe.bodies[-1].aft_radius
    base_area = math.pi * (base_radius**2 - (min(motor_radius, base_radius) ** 2 if powered else 0.0))
    return c_a + _base(mach) * base_area / a_ref


def axial_curve(airframe, mach_grid, powered, motor_radius=0.0, site_temperature=288.15):
    """C_A over ``mach_grid`` (sea-level viscosity, speed of sound at ``site_temperature``)."""
    sound = math.sqrt(GAMMA_AIR * R_AIR * site_temperature)
    return np.array([axial_coefficient(airframe, m, powered, motor_radius, sound) for m in mach_grid])
