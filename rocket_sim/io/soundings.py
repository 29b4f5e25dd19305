"""Radiosonde soundings: the SHARPpy/SARS text format and University of Wyoming TEXT:LIST pages.

SHARPpy: ``%RAW%`` rows of ``LEVEL (hPa), HGHT (m MSL), TEMP (C), DWPT (C), WDIR (deg, from),
WSPD (knots)`` up to ``%END%``; -9999 marks a missing value. Wyoming TEXT:LIST: a dashed header of
``PRES HGHT TEMP DWPT RELH MIXR DRCT SKNT THTA THTE THTV`` then fixed 7-character columns, blank where
missing. Levels without height or wind are dropped; a level repeating a height is dropped.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from rocket_sim.core.atmosphere import Profile
from rocket_sim.io.errors import InputError

KNOT = 0.514444
MISSING = -9999.0


def is_sharppy(text: str) -> bool:
    return "%RAW%" in text


def is_wyoming(text: str) -> bool:
    return "PRES" in text and "HGHT" in text and "SKNT" in text


def _profile(path, rows):
    """rows: (pressure hPa, height m, temperature C, direction deg, speed kn), NaN for missing."""
    rows = np.array([r for r in rows if math.isfinite(r[1]) and math.isfinite(r[3]) and math.isfinite(r[4])])
    if rows.shape[0] < 2:
        raise InputError(path, "", "fewer than two levels with height and wind")
    rows = rows[np.argsort(rows[:, 1], kind="stable")]
    rows = rows[np.r_[True, np.diff(rows[:, 1]) > 0]]
    pressure, height, temp, direction, speed = rows.T
    direction, speed = np.radians(direction), speed * KNOT
    temperature = temp + 273.15
    known_t = np.isfinite(temperature)
    return Profile(height, -speed * np.sin(direction), -speed * np.cos(direction),
                   temperature=np.interp(height, height[known_t], temperature[known_t]) if known_t.sum() >= 2 else None,
                   pressure=pressure * 100.0, source=str(path))


def parse_sharppy(path: str | Path, text: str) -> Profile:
    try:
        block = text.split("%RAW%", 1)[1].split("%END%", 1)[0]
    except IndexError:
        raise InputError(path, "", "no %RAW% block") from None
    rows = []
    for number, line in enumerate(block.strip().splitlines(), start=1):
        try:
            values = [float(v) for v in line.split(",")]
        except ValueError:
            raise InputError(path, f"%RAW% row {number}", f"not a list of numbers: '{line.strip()}'") from None
        if len(values) < 6:
            raise InputError(path, f"%RAW% row {number}", f"expected 6 fields, found {len(values)}")
        rows.append([math.nan if v <= MISSING + 1 else v for v in (values[0], values[1], values[2], values[4], values[5])])
    return _profile(path, rows)


def parse_wyoming(path: str | Path, text: str) -> Profile:
    lines = text.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.split()[:2] == ["PRES", "HGHT"])
    except StopIteration:
        raise InputError(path, "", "no 'PRES HGHT ...' header of a TEXT:LIST sounding") from None
    names = lines[start].split()
    wanted = [names.index(n) for n in ("PRES", "HGHT", "TEMP", "DRCT", "SKNT")]
    rows = []
    for line in lines[start + 1:]:
        if not line.strip() or set(line.strip()) == {"-"} or line.strip().startswith(("hPa", "Station")):
            if line.strip().startswith("Station") or line.strip().startswith("</PRE>"):
                break
            continue
        if line.lstrip().startswith("<"):
            break
        fields = [line[7 * k:7 * (k + 1)].strip() for k in range(len(names))]
        try:
            rows.append([float(fields[k]) if fields[k] else math.nan for k in wanted])
        except ValueError:
            raise InputError(path, "", f"cannot read the sounding row '{line.strip()}'") from None
    return _profile(path, rows)
