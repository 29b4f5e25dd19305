"""Motor files: RASP .eng (a header line 'name diameter_mm length_mm delays propellant_kg total_kg
maker' followed by 'time thrust' lines, ';' starting a comment; the header may be missing), RockSim
.rse (XML: an <engine> with its masses in grams and sizes in mm, and <eng-data t f m cg> samples), and
CSV or plain text of 'time,thrust' (a header line optional).

The description may give the motor's ``name``, ``propellant_mass``, ``total_mass`` (kg), ``length`` and
``diameter`` (m) beside the file: they replace the file's, and are required where it has none.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from xml.etree import ElementTree

from rocket_sim.core.motor import Motor
from rocket_sim.io.errors import InputError, read_input, warn

SIZES = ("propellant_mass", "total_mass", "length", "diameter")


def _rasp(path, text):
    header, times, thrusts = None, [], []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        fields = line.replace(",", " ").split()
        if header is None and not times and not _numeric(fields):
            if len(fields) == 2:
                continue  # a CSV's column names: time,thrust
            if len(fields) < 7:
                raise InputError(path, f"line {number}", "the header needs 7 fields: name diameter(mm) "
                                 f"length(mm) delays propellant(kg) total(kg) manufacturer; found {len(fields)}")
            try:
                header = {"name": fields[0], "diameter": float(fields[1]) / 1000, "length": float(fields[2]) / 1000,
                          "propellant_mass": float(fields[4]), "total_mass": float(fields[5])}
            except ValueError:
                raise InputError(path, f"line {number}", f"header field is not a number in '{line}'") from None
            continue
        if len(fields) != 2 or not _numeric(fields):
            raise InputError(path, f"line {number}", f"expected 'time thrust', got '{line}'")
        times.append(float(fields[0]))
        thrusts.append(float(fields[1]))
    return header or {}, times, thrusts


def _numeric(fields):
    try:
        [float(v) for v in fields]
    except ValueError:
        return False
    return True


def _rse(path, text):
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as exc:
        raise InputError(path, f"line {exc.position[0]}", f"not RockSim .rse XML ({exc})") from None
    engine = root.find(".//engine")
    if engine is None:
        raise InputError(path, "<engine>", "no engine in the file")
    try:
        header = {"name": engine.get("code", path.stem), "diameter": float(engine.get("dia")) / 1000,
                  "length": float(engine.get("len")) / 1000, "propellant_mass": float(engine.get("propWt")) / 1000,
                  "total_mass": float(engine.get("initWt")) / 1000}
        samples = [(float(d.get("t")), float(d.get("f"))) for d in engine.findall("data/eng-data")]
    except (TypeError, ValueError):
        raise InputError(path, "<engine>", "dia, len, propWt, initWt and each eng-data's t and f must be numbers") from None
    return header, [t for t, _ in samples], [f for _, f in samples]


def load_motor(path: str | Path, given: Mapping[str, object] | None = None) -> Motor:
    """A Motor from a motor file, with the description's ``given`` values (name, masses kg, sizes m)
    replacing or completing the file's. Negative thrust samples are clipped to zero with a warning."""
    path = Path(path)
    text = read_input(path, "motor file", errors="replace")
    header, times, thrusts = (_rse if path.suffix.lower() == ".rse" else _rasp)(path, text)
    if len(times) < 2:
        raise InputError(path, "", f"needs at least two thrust points, found {len(times)}")
    values = {**header, **{k: v for k, v in (given or {}).items() if v is not None}}
    missing = [k for k in SIZES if k not in values]
    if missing:
        raise InputError(path, "", f"the file gives no {', '.join(missing)}: give motor.{', motor.'.join(missing)} "
                                   "beside motor.file")
    if any(not math.isfinite(v) for v in times + thrusts):
        raise InputError(path, "", "a time or thrust is not a finite number")
    negative = sum(f < 0 for f in thrusts)
    if negative:
        warn(path, "", f"{negative} negative thrust sample(s) (a load cell's offset) clipped to zero")
        thrusts = [max(f, 0.0) for f in thrusts]
    try:
        return Motor(str(values.get("name", path.stem)), times, thrusts, values["propellant_mass"], values["total_mass"],
                     values["length"], values["diameter"])
    except ValueError as exc:
        raise InputError(path, "", str(exc)) from None

