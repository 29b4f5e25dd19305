"""The rocket description (YAML), validated on load into core objects.

Every problem is reported as an InputError naming the file, the dotted key and what is wrong.
The format is documented in the README ("Rocket description"); units are SI, angles in radians
except the keys ending in ``_deg``.
"""
import math
from importlib import resources
from pathlib import Path

import numpy as np
import yaml

from rocket_sim.core.motor import DryMass, Motor, mass_properties
from rocket_sim.core.rocket import (
    MASS_COLUMNS, Aerodynamics, FlightConfig, Geometry, Integration, LaunchSite, LaunchTower, Parachute,
    Recovery, RocketConfiguration, Stages,
)
from rocket_sim.core.tables import ColumnTable, Table, TableError
from rocket_sim.flight.scenarios import SCENARIOS
from rocket_sim.io.eng import load_eng
from rocket_sim.io.errors import InputError

ROCKET_SECTIONS = ("name", "motor", "mass", "geometry", "aerodynamics", "recovery")
COEFFICIENT_AXES = {
    "c_a": ("re", "alpha", "mach"),
    "c_a_power_off": ("re", "alpha", "mach"),
    "c_n": ("re", "alpha", "mach"),
    "c_r": ("re", "alpha_f", "mach"),
    "x_cp": ("alpha", "mach"),
}
ALPHA_GRID = np.linspace(0.0, math.pi, 91)


def default_rocket_path():
    """The embedded demonstration rocket (the paper's Section 5 L730 rocket)."""
    return Path(str(resources.files("rocket_sim") / "data" / "rockets" / "paper_l730.yaml"))


class Section:
    """A mapping read from the file, with the dotted key it sits at, for messages.

    Reading a key marks it as known; ``finish()`` then rejects whatever was not read.
    """

    def __init__(self, path, key, data):
        self.path, self.key = path, key
        if not isinstance(data, dict):
            raise InputError(path, key or "top level", f"expected a mapping, got {type(data).__name__}")
        self.data, self.read = data, set()

    def where(self, name):
        return f"{self.key}.{name}" if self.key else name

    def error(self, name, problem):
        return InputError(self.path, self.where(name), problem)

    def has(self, name):
        return name in self.data

    def raw(self, name, default=None, required=False):
        self.read.add(name)
        if name not in self.data:
            if required:
                raise self.error(name, "required key is missing")
            return default
        return self.data[name]

    def number(self, name, default=None, required=False, minimum=None, positive=False):
        value = self.raw(name, default, required)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(name, f"expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise self.error(name, "must be finite")
        if positive and value <= 0:
            raise self.error(name, f"must be positive, got {value:g}")
        if minimum is not None and value < minimum:
            raise self.error(name, f"must be at least {minimum:g}, got {value:g}")
        return value

    def section(self, name, required=False):
        value = self.raw(name, None, required)
        return None if value is None else Section(self.path, self.where(name), value)

    def finish(self):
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
    """A RASP file (``file``) or a thrust table (``thrust: {t, values}`` with the masses and case size)."""
    if sec is None:
        return None, None
    if sec.has("file") == sec.has("thrust"):
        raise sec.error("file", "give exactly one of 'file' (a RASP .eng motor file) and 'thrust' (a table)")
    if sec.has("file"):
        motor = load_eng(base / sec.raw("file"))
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
    position = sec.number("position")
    sec.finish()
    return motor, position


def _mass(sec, motor, position, x_nozzle):
    if sec.has("table"):
        tab = sec.section("table")
        t = _numbers(tab, "t", tab.raw("t", required=True))
        columns = {}
        for name in ("mass", "x_cm", "i_xx", "i_yy", "i_zz", "c_da"):
            if tab.has(name):
                columns[name] = _numbers(tab, name, tab.raw(name))
        if "i_yy" not in columns and "i_xx" in columns:
            columns["i_yy"] = columns["i_xx"]
        for name in MASS_COLUMNS[:5]:
            if name not in columns:
                raise tab.error(name, "required key is missing")
        if "c_da" not in columns:
            # Jet damping from the table's own mass flow.
            mdot = -np.gradient(columns["mass"], t) if t.size > 1 else np.zeros_like(t)
            columns["c_da"] = np.clip(mdot, 0.0, None) * (x_nozzle - columns["x_cm"]) ** 2
        tab.finish()
        sec.finish()
        for name in ("mass", "i_xx", "i_yy", "i_zz", "c_da"):
            if np.any(columns[name] < 0) or (name != "c_da" and np.any(columns[name] == 0)):
                raise tab.error(name, "must be positive")
        try:
            return ColumnTable(t, {name: columns[name] for name in MASS_COLUMNS})
        except TableError as exc:
            raise sec.error("table", str(exc)) from None
    dry_sec = sec.section("dry", required=True)
    sec.finish()
    dry = DryMass(mass=dry_sec.number("mass", required=True, positive=True),
                  x_cm=dry_sec.number("x_cm", required=True),
                  i_xx=dry_sec.number("i_xx", required=True, positive=True),
                  i_zz=dry_sec.number("i_zz", required=True, positive=True),
                  i_yy=dry_sec.number("i_yy", positive=True))
    dry_sec.finish()
    if motor is None:
        zero = np.zeros(2)
        return ColumnTable([0.0, 1.0], {"mass": zero + dry.mass, "x_cm": zero + dry.x_cm, "i_xx": zero + dry.i_xx,
                                        "i_yy": zero + (dry.i_yy or dry.i_xx), "i_zz": zero + dry.i_zz, "c_da": zero})
    if position is None:
        raise InputError(sec.path, sec.key.replace("mass", "motor.position"),
                         "required key is missing (the motor's forward end, m from the nose tip)")
    return mass_properties(dry, motor, position)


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
        slope = _table(sec, "c_n_alpha", ("mach",))
        # C_N = C_N_alpha(Ma) sin(alpha): linear at small alpha, zero flying backwards.
        if slope.axis_names:
            mach = np.asarray(slope.grids[0])
            tables["c_n"] = Table({"alpha": ALPHA_GRID, "mach": mach},
                                  np.outer(np.sin(ALPHA_GRID), slope.values))
        else:
            tables["c_n"] = Table({"alpha": ALPHA_GRID}, slope(None) * np.sin(ALPHA_GRID))
    if tables["c_n"] is None:
        raise sec.error("c_n", "required key is missing (or give c_n_alpha, per radian)")
    if sec.has("c_r_alpha_f"):
        if tables["c_r"] is not None:
            raise sec.error("c_r_alpha_f", "give either 'c_r' or 'c_r_alpha_f', not both")
        slope = sec.number("c_r_alpha_f")
        tables["c_r"] = Table({"alpha_f": [-math.pi / 2, math.pi / 2]}, [-slope * math.pi / 2, slope * math.pi / 2])
    n_fin = sec.raw("n_fin_points", 4)
    if not isinstance(n_fin, int) or isinstance(n_fin, bool) or n_fin < 1:
        raise sec.error("n_fin_points", f"expected a positive whole number, got {n_fin!r}")
    sec.finish()
    if tables["c_r"] is None:
        tables["c_r"] = Table.constant(0.0)
    return Aerodynamics(**tables, n_fin_points=n_fin)


def _recovery(sec):
    if sec is None:
        return Recovery()
    p_fail = sec.number("failure_probability", default=0.0, minimum=0.0)
    if p_fail > 1:
        raise sec.error("failure_probability", f"must be between 0 and 1, got {p_fail:g}")
    chutes = []
    for k, item in enumerate(sec.raw("parachutes", []) or []):
        c = Section(sec.path, f"{sec.where('parachutes')}[{k}]", item)
        name = str(c.raw("name", f"parachute_{k + 1}"))
        c_d = c.number("c_d", required=True, positive=True)
        if c.has("diameter") == c.has("area"):
            raise c.error("area", "give exactly one of 'area' and 'diameter'")
        area = c.number("area", positive=True) if c.has("area") else math.pi * c.number("diameter", positive=True) ** 2 / 4
        deploy = c.raw("deploy", "apogee")
        if deploy == "apogee":
            altitude = None
        elif isinstance(deploy, dict) and set(deploy) == {"altitude"}:
            altitude = Section(c.path, c.where("deploy"), deploy).number("altitude", minimum=0.0)
        else:
            raise c.error("deploy", f"expected 'apogee' or {{altitude: metres}}, got {deploy!r}")
        chutes.append(Parachute(name, c_d, area, altitude, c.number("delay", default=0.0, minimum=0.0)))
        c.finish()
    sec.finish()
    altitudes = [c.deploy_altitude for c in chutes if not c.at_apogee]
    if altitudes != sorted(altitudes, reverse=True):
        raise sec.error("parachutes", "altitude-triggered parachutes must be listed from the highest down")
    return Recovery(tuple(chutes), p_fail)


def _configuration(sec, base, name_default):
    """One configuration's keys of ``sec`` (ROCKET_SECTIONS); the caller finishes ``sec``."""
    motor, position = _motor(sec.section("motor"), base)
    geometry = _geometry(sec.section("geometry", required=True))
    nozzle = position + motor.length if motor is not None and position is not None else geometry.x_rb
    mass_table = _mass(sec.section("mass", required=True), motor, position, nozzle)
    thrust = motor.thrust_table() if motor else ColumnTable([0.0, 1.0], {"thrust": [0.0, 0.0]})
    config = RocketConfiguration(
        name=str(sec.raw("name", name_default)),
        thrust=thrust,
        mass_properties=mass_table,
        aero=_aerodynamics(sec.section("aerodynamics", required=True)),
        geometry=geometry,
        recovery=_recovery(sec.section("recovery")),
    )
    return config


def _launch(sec):
    if sec is None:
        return LaunchTower(), LaunchSite()
    tower_sec, site_sec = sec.section("tower"), sec.section("site")
    sec.finish()
    tower = LaunchTower()
    if tower_sec:
        elevation = tower_sec.number("elevation_deg", default=90.0)
        if not 0 < elevation <= 90:
            raise tower_sec.error("elevation_deg", f"must be in (0, 90] degrees, got {elevation:g}")
        tower = LaunchTower(tower_sec.number("length", default=0.0, minimum=0.0), math.radians(elevation),
                            math.radians(tower_sec.number("azimuth_deg", default=0.0)))
        tower_sec.finish()
    site = LaunchSite()
    if site_sec:
        lat = site_sec.number("latitude", default=0.0)
        if not -90 <= lat <= 90:
            raise site_sec.error("latitude", f"must be within [-90, 90] degrees, got {lat:g}")
        site = LaunchSite(lat, site_sec.number("longitude", default=0.0), site_sec.number("altitude", default=0.0))
        site_sec.finish()
    return tower, site


def _integration(sec):
    if sec is None:
        return Integration()
    d = Integration()
    integ = Integration(rtol=sec.number("rtol", d.rtol, positive=True), atol=sec.number("atol", d.atol, positive=True),
                        max_step=sec.number("max_step", d.max_step, positive=True),
                        max_time=sec.number("max_time", d.max_time, positive=True))
    sec.finish()
    return integ


def load_rocket(path):
    """Read and validate a rocket description; returns a FlightConfig.

    Raises InputError (file, key, problem) on any bad input.
    """
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise InputError(path, "", f"cannot read rocket description ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else ""
        raise InputError(path, where, f"malformed YAML ({getattr(exc, 'problem', None) or exc})") from None
    top = Section(path, "", data if data is not None else {})
    base = path.resolve().parent
    rocket = _configuration(top, base, path.stem)
    tower, site = _launch(top.section("launch"))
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
    return FlightConfig(rocket, tower, site, stages, integration, scenario=scenario, source=str(path))
