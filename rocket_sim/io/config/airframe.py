"""The description's components form (nose cone, body tubes, transitions, fins, lugs, buttons, masses) as
the airframe the aero package builds coefficients and masses from.
"""
from __future__ import annotations

import math

import numpy as np

from rocket_sim.aero import build
from rocket_sim.aero.components import DEFAULT_ROUGHNESS, Airframe, FinSet, GeometryError, LaunchLug, PointMass, RailButton, Shell
from rocket_sim.aero.mass import dry_mass
from rocket_sim.core.rocket import (
    RocketConfiguration,
)
from rocket_sim.io.config.motor import _mass, _motor_inside, _thrust
from rocket_sim.io.config.recovery import _drag_devices, _recovery
from rocket_sim.io.config.section import Section, _numbers, _table
from rocket_sim.io.drag_curve import load_drag_curve


def _component_configuration(sec, base, name_default, motor, position):
    """Geometry, aerodynamics and dry mass computed from ``components`` (rocket_sim.aero)."""
    if sec.has("aerodynamics"):
        raise sec.error("aerodynamics", "give either 'components' (coefficients computed) or 'aerodynamics', not both")
    airframe = _airframe(sec)
    geo_sec = sec.section("geometry")
    x_accel = geo_sec.number("x_accel", default=0.0) if geo_sec else 0.0
    if geo_sec:
        geo_sec.finish()
    _motor_inside(sec, motor, position, airframe.length)
    nozzle = position + motor.length if motor is not None and position is not None else airframe.length
    try:
        components_dry = dry_mass(airframe) if not sec.has("mass") else None
    except ValueError as exc:
        raise sec.error("components", f"{exc}") from None
    axial, scale = _drag(sec.section("drag"), base)
    motor_radius = motor.diameter / 2 if motor else 0.0
    return RocketConfiguration(
        name=str(sec.raw("name", name_default)),
        thrust=_thrust(motor),
        mass_properties=_mass(sec.section("mass"), motor, position, nozzle, sec, components_dry, base),
        aero=build.aerodynamics(airframe, axial, scale, motor_radius),
        geometry=build.geometry(airframe, x_accel),
        recovery=_recovery(sec.section("recovery")),
        drag_devices=_drag_devices(sec),
        airframe=airframe,
    )


COMPONENT_TYPES = ("nose_cone", "body_tube", "transition", "fins", "launch_lug", "rail_button", "mass")


def _airframe(sec):
    items = sec.raw("components")
    if not isinstance(items, list) or not items:
        raise sec.error("components", "expected a non-empty list of components")
    bodies, fins, masses, protrusions = [], [], [], []
    for k, item in enumerate(items):
        c = Section(sec.path, f"{sec.where('components')}[{k}]", item)
        kind = c.raw("type", required=True)
        if kind not in COMPONENT_TYPES:
            raise c.error("type", f"unknown component type {kind!r} (known: {', '.join(COMPONENT_TYPES)})")
        name = str(c.raw("name", f"{kind}_{k + 1}"))
        try:
            if kind == "mass":
                masses.append(PointMass(name, c.number("mass", required=True), c.number("position", required=True)))
            elif kind == "fins":
                fins.append(_fin_set(c, name, bodies))
            elif kind in ("launch_lug", "rail_button"):
                protrusions.append(_protrusion(c, kind, name))
            else:
                bodies.append(_shell(c, kind, name, bodies[-1].end if bodies else 0.0))
        except GeometryError as exc:
            raise c.error("", str(exc)) from None
        c.finish()
    try:
        return Airframe(tuple(bodies), tuple(fins), tuple(masses), tuple(protrusions))
    except GeometryError as exc:
        raise sec.error("components", str(exc)) from None


def _shell(c, kind, name, next_position):
    position = c.number("position", default=next_position)
    length = c.number("length", required=True)
    common = dict(mass=c.number("mass", default=0.0), x_cm=c.number("x_cm"),
                  roughness=c.number("roughness", default=DEFAULT_ROUGHNESS, minimum=0.0))
    if kind == "nose_cone":
        return Shell(name, position, length, 0.0, c.number("radius", required=True), str(c.raw("shape", "ogive")),
                     c.number("parameter"), **common)
    if kind == "body_tube":
        radius = c.number("radius", required=True)
        return Shell(name, position, length, radius, radius, **common)
    return Shell(name, position, length, c.number("fore_radius", required=True), c.number("aft_radius", required=True),
                 str(c.raw("shape", "conical")), c.number("parameter"), **common)


def _fin_set(c, name, bodies):
    position = c.number("position", required=True)
    count = c.raw("count", required=True)
    if not isinstance(count, int) or isinstance(count, bool) or count < 1:
        raise c.error("count", f"expected a positive whole number, got {count!r}")
    body_radius = c.number("body_radius")
    if body_radius is None:
        body_radius = max((float(b.radius(position)) for b in bodies), default=0.0)
    common = dict(thickness=c.number("thickness", default=0.003, minimum=0.0),
                  cant=math.radians(c.number("cant_deg", default=0.0)), mass=c.number("mass", default=0.0),
                  cross_section=str(c.raw("cross_section", "square")),
                  roughness=c.number("roughness", default=DEFAULT_ROUGHNESS, minimum=0.0))
    if c.has("points"):
        return FinSet(name, count, tuple(map(tuple, _numbers(c, "points", c.raw("points")).tolist())), position,
                      body_radius, **common)
    span = c.number("span", required=True)
    if c.has("sweep_angle_deg") and c.has("sweep"):
        raise c.error("sweep", "give either 'sweep' (m) or 'sweep_angle_deg', not both")
    sweep = (span * math.tan(math.radians(c.number("sweep_angle_deg"))) if c.has("sweep_angle_deg")
             else c.number("sweep", default=0.0))
    return FinSet.trapezoidal(name, count, c.number("root_chord", required=True), c.number("tip_chord", required=True),
                              span, sweep, position, body_radius, **common)


def _protrusion(c, kind, name):
    common = dict(position=c.number("position", required=True), mass=c.number("mass", default=0.0))
    count = c.raw("count", 1)
    if not isinstance(count, int) or isinstance(count, bool) or count < 1:
        raise c.error("count", f"expected a positive whole number, got {count!r}")
    if kind == "launch_lug":
        return LaunchLug(name, length=c.number("length", required=True), radius=c.number("radius", required=True),
                         inner_radius=c.number("inner_radius", default=0.0), count=count, **common)
    return RailButton(name, diameter=c.number("diameter", required=True), height=c.number("height", required=True),
                      count=count, separation=c.number("separation", default=0.0),
                      inner_diameter=c.number("inner_diameter"), inner_height=c.number("inner_height", default=0.0),
                      **common)


def _drag(sec, base):
    """((C_A power on, power off) Tables or None for the estimate, scale factor)."""
    if sec is None:
        return None, 1.0
    scale = sec.number("scale", default=1.0, positive=True)
    given = [k for k in ("c_d", "file", "estimate") if sec.has(k)]
    if len(given) != 1:
        raise sec.error("c_d", "give exactly one of 'c_d' (a number), 'file' (a CSV drag curve) and 'estimate: true'")
    if given == ["estimate"]:
        if sec.raw("estimate") is not True:
            raise sec.error("estimate", "expected true")
        axial = None
    elif given == ["c_d"]:
        # A number, or a table over Mach; c_d_power_off (the same forms) once the motor has stopped.
        axial = tuple(_drag_table(sec, k) for k in ("c_d", "c_d_power_off"))
    else:
        axial = load_drag_curve(sec.file("file", base, "drag curve"))
    if sec.has("file_power_off"):
        if given != ["file"]:
            raise sec.error("file_power_off", "a power-off drag curve goes with 'file' (the power-on one)")
        axial = (axial[0], load_drag_curve(sec.file("file_power_off", base, "drag curve"))[0])
    sec.finish()
    return axial, scale


def _drag_table(sec, name):
    table = _table(sec, name, ("mach",))
    if table is not None and not np.all(np.asarray(table.values) > 0):
        raise sec.error(name, "drag coefficients must be positive")
    return table
