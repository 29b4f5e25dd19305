"""The motor (a RASP or RockSim file, a thrust curve, or tables over time) and the mass properties: a
table, or a dry rocket plus the motor; the motor checked to sit inside the airframe.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from rocket_sim.core.motor import TABLE_COLUMNS, DryMass, Motor, TabulatedMotor, jet_damping, mass_properties
from rocket_sim.core.rocket import (
    MASS_COLUMNS,
)
from rocket_sim.core.tables import ColumnTable, TableError, check_axis
from rocket_sim.io.config.section import Section, _numbers
from rocket_sim.io.eng import SIZES, load_motor
from rocket_sim.io.errors import InputError, csv_columns, read_input, warn


def _motor(sec, base):
    """A RASP file (``file``), a thrust table (``thrust: {t, values}`` with the masses and case size),
    or a motor table (``table``: t, thrust, mass, x_cm, i_xx, i_zz inline or a CSV file; a hybrid's or
    a liquid's)."""
    if sec is None:
        return None, None
    if sum(sec.has(k) for k in ("file", "thrust", "table")) != 1:
        raise sec.error("file", "give exactly one of 'file' (a motor file), 'thrust' (a thrust table) and "
                                "'table' (thrust, mass, x_cm and inertia over time)")
    if sec.has("table"):
        raw = sec.raw("table")
        tab = _csv_columns(sec.file("table", base, "motor table"), "motor table") if isinstance(raw, str) \
            else sec.section("table")
        columns = {name: _numbers(tab, name, tab.raw(name, required=True)) for name in ("t",) + TABLE_COLUMNS}
        tab.finish()
        try:
            motor = TabulatedMotor(str(sec.raw("name", "motor")), columns.pop("t"), **columns,
                                   length=sec.number("length", required=True, positive=True),
                                   diameter=sec.number("diameter", required=True, positive=True))
        except ValueError as exc:
            raise sec.error("table", str(exc)) from None
    elif sec.has("file"):
        given = {k: sec.number(k, positive=k != "propellant_mass", minimum=0.0) for k in SIZES if sec.has(k)}
        if sec.has("name"):
            given["name"] = str(sec.raw("name"))
        motor = load_motor(sec.file("file", base, "motor file"), given)
    else:
        curve = sec.section("thrust")
        t, thrust = (_numbers(curve, k, curve.raw(k, required=True)) for k in ("t", "values"))
        curve.finish()
        try:
            motor = Motor(str(sec.raw("name", "motor")), t, thrust,
                          propellant_mass=sec.number("propellant_mass", required=True, minimum=0.0),
                          total_mass=sec.number("total_mass", required=True, positive=True),
                          length=sec.number("length", required=True, positive=True),
                          diameter=sec.number("diameter", required=True, positive=True))
        except ValueError as exc:
            raise sec.error("thrust", str(exc)) from None
    if sec.has("propellant_density") and isinstance(motor, Motor):
        motor = replace(motor, propellant_density=sec.number("propellant_density", positive=True))
    if sec.has("cut_at"):
        if not isinstance(motor, Motor):
            raise sec.error("cut_at", "cuts a thrust curve (file or thrust), not a motor table")
        motor = motor.cut_at(sec.number("cut_at", required=True, positive=True))
    reshape = sec.section("reshape")
    if reshape is not None:
        if not isinstance(motor, Motor):
            raise sec.error("reshape", "reshapes a thrust curve (file or thrust), not a motor table")
        try:
            motor = motor.reshaped(reshape.number("burn_time", required=True, positive=True),
                                   reshape.number("total_impulse", required=True, positive=True))
        except ValueError as exc:
            raise sec.error("reshape", str(exc)) from None
        reshape.finish()
    position = sec.number("position")
    sec.finish()
    return motor, position


def _mass_table(tab, x_nozzle):
    t = _numbers(tab, "t", tab.raw("t", required=True))
    try:
        check_axis("t", t)
    except TableError as exc:
        raise tab.error("t", str(exc)) from None
    columns = {name: _numbers(tab, name, tab.raw(name)) for name in MASS_COLUMNS if tab.has(name)}
    if "i_yy" not in columns and "i_xx" in columns:
        columns["i_yy"] = columns["i_xx"]
    for name in MASS_COLUMNS[:5]:
        if name not in columns:
            raise tab.error(name, "required key is missing")
    tab.finish()
    for name, col in columns.items():
        if col.shape != t.shape:
            raise tab.error(name, f"has {col.size} values, t has {t.size}")
        if not np.all(np.isfinite(col)):
            raise tab.error(name, "contains NaN or infinite values")
        if np.any(col < 0) or (name != "c_da" and np.any(col == 0)):
            raise tab.error(name, "must be positive")
    if "c_da" not in columns:  # from the table's own mass flow
        mdot = -np.gradient(columns["mass"], t) if t.size > 1 else np.zeros_like(t)
        columns["c_da"] = jet_damping(mdot, x_nozzle, columns["x_cm"])
    return ColumnTable(t, {name: columns[name] for name in MASS_COLUMNS})


def _dry(sec):
    dry = DryMass(mass=sec.number("mass", required=True, positive=True), x_cm=sec.number("x_cm", required=True),
                  i_xx=sec.number("i_xx", required=True, positive=True),
                  i_zz=sec.number("i_zz", required=True, positive=True), i_yy=sec.number("i_yy", positive=True))
    sec.finish()
    return dry


def _csv_columns(path, what):
    """A CSV file with a header as a Section of number lists, named by the file and its columns."""
    columns = csv_columns(path, read_input(path, what), what)
    for name, cells in columns.items():
        for number, value in enumerate(cells, start=2):
            try:
                cells[number - 2] = float(value)
            except ValueError:
                raise InputError(path, f"row {number}: {name}", f"{value!r} is not a number") from None
    return Section(path, "", columns)


def _mass(sec, motor, position, x_nozzle, parent, components_dry=None, base=None):
    """Mass properties: a table (inline or a CSV file), or a dry rocket (``mass.dry``, else the
    components' sum) plus the motor."""
    if sec is not None and sec.has("table"):
        raw = sec.raw("table")
        tab = _csv_columns(sec.file("table", base, "mass table"), "mass table") if isinstance(raw, str) \
            else sec.section("table")
        table = _mass_table(tab, x_nozzle)
        sec.finish()
        return table
    if sec is not None:
        dry = _dry(sec.section("dry", required=True))
        sec.finish()
    elif components_dry is not None:
        dry = components_dry
    else:
        raise parent.error("mass", "required key is missing")
    if motor is not None and position is None:
        raise InputError(parent.path, parent.where("motor.position"),
                         "required key is missing (the motor's forward end, m from the nose tip)")
    return mass_properties(dry, motor, position or 0.0)


NOZZLE_OVERHANG = 0.1
"""m: a nozzle further aft of the body's end than this is said (a motor hook's few centimetres are not)."""


def _motor_inside(sec, motor, position, body_length):
    """A motor must sit in the airframe: its forward end aft of the nose tip and not wholly behind the
    body; a nozzle well aft of the body's end is flown as given, with a warning."""
    if motor is None or position is None:
        return
    where = f"{sec.where('motor')}.position" if sec.key else "motor.position"
    if position < 0:
        raise InputError(sec.path, where, f"the motor's forward end is {-position:g} m ahead of the nose tip")
    if position >= body_length:
        raise InputError(sec.path, where, f"the motor starts at {position:g} m, behind the body's end at "
                                          f"{body_length:g} m")
    overhang = position + motor.length - body_length
    if overhang > NOZZLE_OVERHANG:
        warn(sec.path, where, f"the nozzle is {overhang:.3f} m aft of the body's end ({body_length:g} m): flown so")


def _thrust(motor):
    return motor.thrust_table() if motor else ColumnTable([0.0, 1.0], {"thrust": [0.0, 0.0]})
