"""A sensors file: the sensors a flight computer reads in the loop (rocket_sim.stochastic.sensors), as YAML.

Each of ``barometer``, ``imu``, ``gnss``, ``magnetometer`` is a mapping of its model's fields (SI units;
a field left out keeps its default), or ``false`` for no such sensor; a sensor left out keeps its
default (the magnetometer's is none). Every value is checked as it is read and an unknown key is refused, the
message naming the file and the key.
"""
from __future__ import annotations

import math
from dataclasses import fields
from pathlib import Path

from rocket_sim.io.config.section import Section
from rocket_sim.io.errors import read_yaml
from rocket_sim.stochastic.sensors import Barometer, Gnss, Imu, Magnetometer, SensorSuite

MODELS = {"barometer": Barometer, "imu": Imu, "gnss": Gnss, "magnetometer": Magnetometer}
SIGNED = {"static_error"}
"""Fields that may be negative (a static port reading low)."""


def load_sensors(path: str | Path) -> SensorSuite:
    """The SensorSuite a sensors file describes; InputError (file, key, problem) on bad input."""
    path = Path(path)
    top = Section(path, "", read_yaml(path, "sensors file"))
    chosen = {}
    for name, model in MODELS.items():
        if not top.has(name):
            continue
        value = top.raw(name)
        if value is False:
            chosen[name] = None
        elif isinstance(value, dict):
            chosen[name] = _model(Section(path, top.where(name), value), model)
        else:
            raise top.error(name, f"expected a mapping of the {name}'s fields, or false for none; got {value!r}")
    top.read.update(MODELS)  # for the message naming the keys known
    top.finish()
    return SensorSuite(**chosen)


def _model(sec: Section, model: type):
    values = {}
    for f in fields(model):
        if not sec.has(f.name):
            continue
        if f.name == "field_enu":
            vector = sec.list(f.name)
            if len(vector) != 3 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vector):
                raise sec.error(f.name, f"expected 3 numbers (T: east, north, up), got {vector!r}")
            values[f.name] = tuple(float(v) for v in vector)
        elif f.name == "rate_hz":
            values[f.name] = sec.number(f.name, positive=True)
        else:
            values[f.name] = sec.number(f.name, minimum=None if f.name in SIGNED else 0.0)
    sec.read.update(f.name for f in fields(model))
    sec.finish()
    return model(**values)
