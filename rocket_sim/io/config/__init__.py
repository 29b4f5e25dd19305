"""The rocket description (YAML), validated on load into core objects.

Every problem is reported as an InputError naming the file, the dotted key and what is wrong.
The format is documented in the README ("Rocket description"); units are SI, angles in radians
except the keys ending in ``_deg``.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import replace
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path

import numpy as np

from rocket_sim.aero import build
from rocket_sim.aero.components import DEFAULT_ROUGHNESS, Airframe, FinSet, GeometryError, LaunchLug, PointMass, RailButton, Shell
from rocket_sim.aero.mass import dry_mass
from rocket_sim.core.constants import GRAVITY_MODELS
from rocket_sim.core.motor import TABLE_COLUMNS, DryMass, Motor, TabulatedMotor, jet_damping, mass_properties
from rocket_sim.core.rocket import (
    MASS_COLUMNS,
    Aerodynamics,
    DragDevice,
    FlightConfig,
    Geometry,
    InitialState,
    Integration,
    LaunchSite,
    LaunchTower,
    Parachute,
    Recovery,
    RocketConfiguration,
    Stages,
)
from rocket_sim.core.tables import ColumnTable, Table, TableError, check_axis
from rocket_sim.flight import sanity
from rocket_sim.flight.scenarios import SCENARIOS
from rocket_sim.io.drag_curve import load_drag_curve
from rocket_sim.io.eng import SIZES, load_motor
from rocket_sim.io.errors import InputError, check_input_file, csv_columns, read_input, read_yaml, warn

COEFFICIENT_AXES = {
    "c_a": ("re", "alpha", "mach"),
    "c_a_power_off": ("re", "alpha", "mach"),
    "c_n": ("re", "alpha", "mach"),
    "c_r": ("re", "alpha_f", "mach"),
    "x_cp": ("alpha", "mach"),
    "c_mq": ("mach",),
    "c_lp": ("mach",),
}


def default_rocket_path() -> Path:
    """The embedded demonstration rocket (the paper's Section 5 L730 rocket)."""
    return Path(str(resources.files("rocket_sim") / "data" / "rockets" / "paper_l730.yaml"))


MAX_MAGNITUDE = 1e7
"""No scalar of a rocket description exceeds this in SI units (masses in kg, lengths in m, ...)."""
MIN_POSITIVE = 1e-9
"""A positive quantity below this (a diameter of 1e-300 m) is a typo, and would underflow areas."""
MAX_FIN_POINTS = 1000


class Section:
    """A mapping read from the file, with the dotted key it sits at, for messages.

    Reading a key marks it as known; ``finish()`` then rejects whatever was not read.
    """

    def __init__(self, path, key, data):
        self.path, self.key = path, key
        if not isinstance(data, dict):
            raise InputError(path, key or "top level", f"expected a mapping, got {type(data).__name__}")
        self.data, self.read = data, set()

    def where(self, name: str) -> str:
        if not name:
            return self.key
        return f"{self.key}.{name}" if self.key else name

    def error(self, name: str, problem: str) -> InputError:
        return InputError(self.path, self.where(name), problem)

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, default: object = None, required: bool = False) -> object:
        self.read.add(name)
        if name not in self.data:
            if required:
                raise self.error(name, "required key is missing")
            return default
        if self.data[name] is None:
            # YAML's empty value or null: nothing was given, and silently taking the default would
            # fly something the file does not say.
            raise self.error(name, "has no value (null): give one, or leave the key out")
        return self.data[name]

    def text(self, name: str, default: str | None = None, required: bool = False) -> str | None:
        """A string value (a file name, a name, a choice); a file name must not be empty."""
        value = self.raw(name, default, required)
        if value is not None and (not isinstance(value, str) or not value.strip()):
            raise self.error(name, f"expected a file name or a name, got {value!r}")
        return value

    def number(self, name: str, default: float | None = None, required: bool = False, minimum: float | None = None,
               positive: bool = False) -> float | None:
        value = self.raw(name, default, required)
        if value is None:
            return None
        # numpy's scalars too (a description built in code): numbers.Real, not a bool.
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise self.error(name, f"expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise self.error(name, "must be finite")
        if abs(value) > MAX_MAGNITUDE:
            raise self.error(name, f"must be at most {MAX_MAGNITUDE:g} in magnitude (SI units), got {value:g}")
        if positive and value <= 0:
            raise self.error(name, f"must be positive, got {value:g}")
        if positive and value < MIN_POSITIVE:
            raise self.error(name, f"is too small to be real: at least {MIN_POSITIVE:g} in SI units, got {value:g}")
        if minimum is not None and value < minimum:
            raise self.error(name, f"must be at least {minimum:g}, got {value:g}")
        return value

    def file(self, name: str, base: Path, what: str) -> Path | None:
        """The file a key names, relative to ``base``: one that is missing or no regular file is an
        error at the key (the description's file and key, then the file named)."""
        value = self.text(name)
        if value is None:
            return None
        path = base / value
        try:
            return check_input_file(path, what)
        except InputError as exc:
            raise self.error(name, f"{value}: {exc.problem}") from None

    def list(self, name: str) -> list:
        """A list value (empty when the key is left out)."""
        value = self.raw(name, [])
        if not isinstance(value, list):
            raise self.error(name, f"expected a list, got {value!r}")
        return value

    def section(self, name: str, required: bool = False) -> Section | None:
        value = self.raw(name, None, required)
        return None if value is None else Section(self.path, self.where(name), value)

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.read)
        if unknown:
            raise self.error(unknown[0], f"unknown key (known here: {', '.join(sorted(self.read))})")


def _numbers(section, name, value):
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise section.error(name, "expected a list of numbers") from None
    return arr


def _table(section, name, allowed, required=False):
    """A coefficient: a number (constant) or a mapping of axes (in ``allowed`` order) and values."""
    value = section.raw(name, required=required)
    if value is None:
        return None
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return Table.constant(section.number(name))
    sub = Section(section.path, section.where(name), value)
    axes = {axis: _numbers(sub, axis, sub.raw(axis)) for axis in allowed if sub.has(axis)}
    values = _numbers(sub, "values", sub.raw("values", required=True))
    sub.finish()
    if not axes:
        raise section.error(name, f"a table needs at least one axis among {', '.join(allowed)}")
    try:
        return Table(axes, values)
    except TableError as exc:
        raise section.error(name, str(exc)) from None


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


def _geometry(sec):
    length = sec.number("x_rb", required=True, positive=True)
    if sec.has("diameter") == sec.has("a_rb"):
        raise sec.error("diameter", "give exactly one of 'diameter' and 'a_rb'")
    if sec.has("diameter"):
        area = math.pi * sec.number("diameter", positive=True) ** 2 / 4
    else:
        area = sec.number("a_rb", positive=True)
    geo = Geometry(x_rb=length, a_rb=area, x_f=sec.number("x_f", required=True),
                   r_f=sec.number("r_f", required=True, positive=True), eta=sec.number("eta", default=0.0),
                   x_accel=sec.number("x_accel", default=0.0))
    sec.finish()
    return geo


def _aerodynamics(sec):
    tables = {name: _table(sec, name, axes) for name, axes in COEFFICIENT_AXES.items()}
    for name in ("c_a", "x_cp"):
        if tables[name] is None:
            raise sec.error(name, "required key is missing")
    if sec.has("c_n_alpha"):
        if tables["c_n"] is not None:
            raise sec.error("c_n_alpha", "give either 'c_n' or 'c_n_alpha', not both")
        tables["c_n"] = build.normal_force_from_slope(_table(sec, "c_n_alpha", ("mach",)))
    if tables["c_n"] is None:
        raise sec.error("c_n", "required key is missing (or give c_n_alpha, per radian)")
    if sec.has("c_r_alpha_f"):
        if tables["c_r"] is not None:
            raise sec.error("c_r_alpha_f", "give either 'c_r' or 'c_r_alpha_f', not both")
        tables["c_r"] = build.linear_roll_forcing(sec.number("c_r_alpha_f"))
    n_fin = sec.raw("n_fin_points", 4)
    if not isinstance(n_fin, int) or isinstance(n_fin, bool) or not 1 <= n_fin <= MAX_FIN_POINTS:
        raise sec.error("n_fin_points", f"expected a whole number from 1 to {MAX_FIN_POINTS}, got {n_fin!r}")
    sec.finish()
    for name in ("c_r", "c_mq", "c_lp"):
        if tables[name] is None:
            tables[name] = Table.constant(0.0)
    return Aerodynamics(**tables, n_fin_points=n_fin)


def _drag_devices(sec):
    devices = []
    for k, item in enumerate(sec.raw("drag_devices", []) or []):
        c = Section(sec.path, f"{sec.where('drag_devices')}[{k}]", item)
        name = str(c.raw("name", f"device_{k + 1}"))
        cda = c.number("c_d", required=True, positive=True) * c.number("area", required=True, positive=True)
        times = {}
        for when in ("open", "close"):
            sub = c.section(when)
            if sub is None:
                continue
            given = [key for key in ("time", "after_burnout") if sub.has(key)]
            if len(given) != 1:
                raise c.error(when, "expected {time: s} or {after_burnout: s}")
            times[f"{when}_{given[0]}"] = sub.number(given[0], minimum=0.0)
            sub.finish()
        c.finish()
        device = DragDevice(name, cda, **times)
        opens, closes = device.window(0.0)
        if device.open_after_burnout is None and device.close_after_burnout is None and closes <= opens:
            raise c.error("close", f"closes at {closes:g} s, before it opens at {opens:g} s")
        devices.append(device)
    return tuple(devices)


DEPLOY_TRIGGERS = {"altitude": "deploy_altitude", "time": "deploy_time", "after_burnout": "after_burnout",
                   "descent_rate": "descent_rate"}
"""A parachute's ``deploy`` mapping key -> the Parachute field it sets."""


def _recovery(sec):
    if sec is None:
        return Recovery()
    p_fail = sec.number("failure_probability", default=0.0, minimum=0.0)
    if p_fail > 1:
        raise sec.error("failure_probability", f"must be between 0 and 1, got {p_fail:g}")
    chutes = []
    for k, item in enumerate(sec.list("parachutes")):
        c = Section(sec.path, f"{sec.where('parachutes')}[{k}]", item)
        name = str(c.raw("name", f"parachute_{k + 1}"))
        c_d = c.number("c_d", required=True, positive=True)
        if c.has("diameter") == c.has("area"):
            raise c.error("area", "give exactly one of 'area' and 'diameter'")
        area = c.number("area", positive=True) if c.has("area") else math.pi * c.number("diameter", positive=True) ** 2 / 4
        deploy = c.raw("deploy", "apogee")
        trigger = {}
        if isinstance(deploy, dict) and len(deploy) == 1 and set(deploy) <= set(DEPLOY_TRIGGERS):
            (key, field_name), = ((k, DEPLOY_TRIGGERS[k]) for k in deploy)
            trigger[field_name] = Section(c.path, c.where("deploy"), deploy).number(key, minimum=0.0)
        elif deploy == "previous" and k == 0:
            raise c.error("deploy", "previous on the first parachute: there is no previous one to follow (apogee?)")
        elif deploy not in ("apogee", "previous"):
            raise c.error("deploy", "expected apogee, previous (the delay after the previous parachute), "
                                    f"{{altitude: m}}, {{time: s}}, {{after_burnout: s}} or {{descent_rate: m/s}}, "
                                    f"got {deploy!r}")
        chutes.append(Parachute(name, c_d, area, delay=c.number("delay", default=0.0, minimum=0.0),
                                inflation=c.number("inflation", default=0.0, minimum=0.0),
                                body_cda=c.number("body_cda", default=None, minimum=0.0), **trigger))
        c.finish()
    sec.finish()
    altitudes = [c.deploy_altitude for c in chutes if c.deploy_altitude is not None]
    if altitudes != sorted(altitudes, reverse=True):
        raise sec.error("parachutes", "altitude-triggered parachutes must be listed from the highest down")
    return Recovery(tuple(chutes), p_fail)


def _configuration(sec, base, name_default):
    """One configuration's keys of ``sec`` (name, motor, mass, geometry, aerodynamics or components, recovery);
    the caller finishes ``sec``."""
    motor, position = _motor(sec.section("motor"), base)
    if sec.has("components"):
        return _component_configuration(sec, base, name_default, motor, position)
    geometry = _geometry(sec.section("geometry", required=True))
    _motor_inside(sec, motor, position, geometry.x_rb)
    nozzle = position + motor.length if motor is not None and position is not None else geometry.x_rb
    return RocketConfiguration(
        name=str(sec.raw("name", name_default)),
        thrust=_thrust(motor),
        mass_properties=_mass(sec.section("mass"), motor, position, nozzle, sec, base=base),
        aero=_aerodynamics(sec.section("aerodynamics", required=True)),
        geometry=geometry,
        recovery=_recovery(sec.section("recovery")),
        drag_devices=_drag_devices(sec),
    )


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


def _launch(sec, base):
    if sec is None:
        return LaunchTower(), LaunchSite(), None, GRAVITY_MODELS[0], None, False
    tower_sec, site_sec, initial_sec = sec.section("tower"), sec.section("site"), sec.section("initial")
    if initial_sec is not None and tower_sec is not None:
        raise sec.error("initial", "give either 'tower' (a flight from the pad) or 'initial' (one that starts in the "
                                   "air), not both")
    initial = _initial(initial_sec) if initial_sec is not None else None
    weather = sec.file("weather", base, "weather file")
    gravity = sec.raw("gravity", GRAVITY_MODELS[0])
    if gravity not in GRAVITY_MODELS:
        raise sec.error("gravity", f"expected one of {', '.join(GRAVITY_MODELS)}, got {gravity!r}")
    earth_rotation = sec.raw("earth_rotation", False)
    if not isinstance(earth_rotation, bool):
        raise sec.error("earth_rotation", f"expected true or false, got {earth_rotation!r}")
    when = sec.raw("time")
    if when is not None:
        try:
            when = when if isinstance(when, datetime) else datetime.fromisoformat(str(when).replace("Z", "+00:00"))
        except ValueError:
            raise sec.error("time", f"expected an ISO 8601 time such as 2020-02-23T16:00:00Z, got {when!r}") from None
        when = when if when.tzinfo else when.replace(tzinfo=UTC)
    sec.finish()
    tower = LaunchTower()
    if tower_sec:
        elevation = tower_sec.number("elevation_deg", default=90.0)
        if not 0 < elevation <= 90:
            raise tower_sec.error("elevation_deg", f"must be in (0, 90] degrees, got {elevation:g}")
        buttons = tuple(float(b) for b in _numbers(tower_sec, "buttons", tower_sec.raw("buttons", [])))
        tower = LaunchTower(tower_sec.number("length", default=0.0, minimum=0.0), math.radians(elevation),
                            math.radians(tower_sec.number("azimuth_deg", default=0.0)), buttons)
        tower_sec.finish()
    site = LaunchSite(time=when)
    if site_sec:
        lat = site_sec.number("latitude", default=0.0)
        if not -90 <= lat <= 90:
            raise site_sec.error("latitude", f"must be within [-90, 90] degrees, got {lat:g}")
        site = LaunchSite(lat, site_sec.number("longitude", default=0.0), site_sec.number("altitude", default=0.0),
                          when)
        site_sec.finish()
    return tower, site, (str(weather) if weather is not None else None), gravity, initial, earth_rotation


def launch_block(sec: Section, base: Path) -> tuple[LaunchSite, str | None]:
    """The site (with its launch time) and the weather file of a ``launch`` mapping read alone, as a fleet
    file gives it for a flight without a rocket description."""
    _, site, weather, *_ = _launch(sec, base)
    return site, weather


def _check_buttons(path, tower, body_length):
    where = "launch.tower.buttons"
    for b in tower.buttons:
        if not 0 <= b <= body_length:
            raise InputError(path, where, f"a button at {b:g} m is not on the {body_length:g} m rocket")
    if tower.buttons and tower.guided(body_length) <= 0:
        raise InputError(path, where, f"the last button is {body_length - max(tower.buttons):g} m from the tail: "
                                      f"more than the {tower.length:g} m rail, which would not guide the rocket")


def _vector(sec, name):
    values = _numbers(sec, name, sec.raw(name, [0.0, 0.0, 0.0]))
    if values.shape != (3,):
        raise sec.error(name, f"expected 3 numbers, got {values.size}")
    return tuple(float(v) for v in values)


def _initial(sec):
    elevation = sec.number("elevation_deg", default=90.0)
    if not -90 <= elevation <= 90:
        raise sec.error("elevation_deg", f"must be within [-90, 90] degrees, got {elevation:g}")
    initial = InitialState(time=sec.number("time", default=0.0, minimum=0.0), position=_vector(sec, "position"),
                           velocity=_vector(sec, "velocity"), elevation=math.radians(elevation),
                           azimuth=math.radians(sec.number("azimuth_deg", default=0.0)),
                           roll=math.radians(sec.number("roll_deg", default=0.0)), body_rates=_vector(sec, "body_rates"))
    if initial.position[2] < 0:
        raise sec.error("position", f"the start must not be below the pad (z = {initial.position[2]:g} m)")
    sec.finish()
    return initial


def _whole(sec, name, default, low, high):
    value = sec.number(name, default)
    if value != int(value) or not low <= value <= high:
        raise sec.error(name, f"must be a whole number from {low} to {high}, got {value:g}")
    return int(value)


def _integration(sec):
    if sec is None:
        return Integration()
    d = Integration()
    integ = Integration(rtol=sec.number("rtol", d.rtol, positive=True), atol=sec.number("atol", d.atol, positive=True),
                        max_step=sec.number("max_step", d.max_step, positive=True),
                        max_time=sec.number("max_time", d.max_time, positive=True),
                        max_altitude=sec.number("max_altitude", d.max_altitude, positive=True),
                        max_steps=_whole(sec, "max_steps", d.max_steps, 100, 10_000_000))
    sec.finish()
    return integ


def load_rocket(path: str | Path) -> FlightConfig:
    """Read and validate a rocket description; returns a FlightConfig.

    Raises InputError (file, key, problem) on any bad input.
    """
    path = Path(path)
    return rocket_from_data(read_yaml(path, "rocket description"), path, path.resolve().parent)


def rocket_from_data(data: object, path: Path, base: Path) -> FlightConfig:
    """A FlightConfig from a description already read (``data``, as the YAML's mapping), whose
    messages name ``path`` and whose relative file names are under ``base``."""
    top = Section(path, "", data if data is not None else {})
    rocket = _configuration(top, base, path.stem)
    tower, site, weather, gravity, initial, earth_rotation = _launch(top.section("launch"), base)
    _check_buttons(path, tower, rocket.geometry.x_rb)
    integration = _integration(top.section("integration"))
    stages = None
    st = top.section("stages")
    if st is not None:
        parts = {}
        for part in ("upper", "booster"):
            sub = st.section(part, required=True)
            parts[part] = _configuration(sub, base, part)
            sub.finish()
        stages = Stages(separation_time=st.number("separation_time", required=True, positive=True),
                        upper_ignition_delay=st.number("upper_ignition_delay", default=0.0, minimum=0.0), **parts)
        st.finish()
    scenario = top.raw("scenario")
    if scenario is not None and scenario not in SCENARIOS:
        raise top.error("scenario", f"unknown scenario {scenario!r}; choose one of {', '.join(SCENARIOS)}")
    top.finish()
    config = FlightConfig(rocket, tower, site, stages, integration, scenario=scenario, weather=weather,
                          source=str(path), gravity=gravity, initial=initial, earth_rotation=earth_rotation)
    for key, message, fatal in sanity.problems(config):
        if fatal:
            raise InputError(path, key, message)
        warn(path, key, message)
    return config
