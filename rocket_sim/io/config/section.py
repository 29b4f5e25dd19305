"""A part of a description as read: each value checked as it is taken (its type, its range, the file it
names), every key the reader did not take refused, each message naming the file and the key.
"""
from __future__ import annotations

import math
import numbers
from pathlib import Path

import numpy as np

from rocket_sim.core.tables import Table, TableError
from rocket_sim.io.errors import InputError, check_input_file

COEFFICIENT_AXES = {
    "c_a": ("re", "alpha", "mach"),
    "c_a_power_off": ("re", "alpha", "mach"),
    "c_n": ("re", "alpha", "mach"),
    "c_r": ("re", "alpha_f", "mach"),
    "x_cp": ("alpha", "mach"),
    "c_mq": ("mach",),
    "c_lp": ("mach",),
}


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


def _vector(sec, name):
    values = _numbers(sec, name, sec.raw(name, [0.0, 0.0, 0.0]))
    if values.shape != (3,):
        raise sec.error(name, f"expected 3 numbers, got {values.size}")
    return tuple(float(v) for v in values)


def _whole(sec, name, default, low, high):
    value = sec.number(name, default)
    if value != int(value) or not low <= value <= high:
        raise sec.error(name, f"must be a whole number from {low} to {high}, got {value:g}")
    return int(value)
