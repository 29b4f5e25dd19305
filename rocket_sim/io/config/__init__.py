"""The rocket description (YAML), validated on load into core objects.

Every problem is reported as an InputError naming the file, the dotted key and what is wrong.
The format is documented in docs/rocket_description.md; units are SI, angles in radians
except the keys ending in ``_deg``.
"""
from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

from rocket_sim.aero import build
from rocket_sim.core.rocket import Aerodynamics, FlightConfig, Geometry, RocketConfiguration, Stages
from rocket_sim.core.tables import Table
from rocket_sim.flight import sanity
from rocket_sim.flight.scenarios import SCENARIOS
from rocket_sim.io.config.airframe import _component_configuration
from rocket_sim.io.config.launch import _check_buttons, _integration, _launch, launch_block
from rocket_sim.io.config.motor import _mass, _motor, _motor_inside, _thrust
from rocket_sim.io.config.recovery import _drag_devices, _recovery
from rocket_sim.io.config.section import COEFFICIENT_AXES, MAX_FIN_POINTS, Section, _table
from rocket_sim.io.errors import InputError, read_yaml, warn


def default_rocket_path() -> Path:
    """The embedded demonstration rocket (the paper's Section 5 L730 rocket)."""
    return Path(str(resources.files("rocket_sim") / "data" / "rockets" / "paper_l730.yaml"))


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


__all__ = ["Section", "default_rocket_path", "launch_block", "load_rocket", "rocket_from_data"]
