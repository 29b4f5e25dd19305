"""Forecast-vs-measured profile pairs for fitting the wind model, and the model file.

A pair is two profile files (any format rocket_sim.io.profile reads: CSV, YAML, SHARPpy, Wyoming),
given as ``FORECAST,MEASURED``; or a CSV list with columns ``forecast, measured`` and optionally
``lead_time_h`` (paths relative to the list). Differences measured - forecast are resampled on heights
above the site, which both profiles must cover.
"""
from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import numpy as np

from rocket_sim.io.errors import InputError, read_input
from rocket_sim.io.files import write_text
from rocket_sim.io.profile import load_profile
from rocket_sim.stochastic.wind_model import WindModel


def parse_pair(text: str) -> tuple[Path, Path, float | None]:
    if text.count(",") != 1:
        raise InputError(text, "", "a pair is FORECAST,MEASURED (two profile files separated by one comma)")
    forecast, measured = text.split(",")
    return Path(forecast), Path(measured), None


def read_pair_list(path: str | Path) -> list[tuple[Path, Path, float | None]]:
    path = Path(path)
    rows = list(csv.DictReader(read_input(path, "pair list").splitlines()))
    if not rows:
        raise InputError(path, "", "no pairs: expected a header with forecast and measured columns, then a row per pair")
    pairs = []
    for number, row in enumerate(rows, start=2):
        if not row.get("forecast") or not row.get("measured"):
            raise InputError(path, f"row {number}", "needs 'forecast' and 'measured' columns")
        lead = row.get("lead_time_h")
        pairs.append((path.parent / row["forecast"], path.parent / row["measured"], float(lead) if lead else None))
    return pairs


def differences(pairs: Sequence[tuple[Path, Path, float | None]], heights: np.ndarray, site_altitude: float,
                lead_time: float | None = None, components: Sequence[str] = ("east", "north")) -> dict[str, np.ndarray]:
    """name -> (N, M) measured - forecast on ``heights`` (m above the site) for pairs of that lead time."""
    out = {name: [] for name in components}
    for forecast_path, measured_path, lead in pairs:
        if lead_time is not None and lead is not None and abs(lead - lead_time) > 1e-9:
            continue
        profiles = [load_profile(p, site_altitude) for p in (forecast_path, measured_path)]
        z = heights + site_altitude
        for path, prof in zip((forecast_path, measured_path), profiles):
            if prof.altitude[0] > z[0] + 1.0 or prof.altitude[-1] < z[-1] - 1.0:
                raise InputError(path, "altitude", f"covers {prof.altitude[0]:.0f}-{prof.altitude[-1]:.0f} m MSL, "
                                 f"the grid needs {z[0]:.0f}-{z[-1]:.0f} m")
        f, m = profiles
        for name in components:
            key = f"wind_{name}"
            out[name].append(np.interp(z, m.altitude, getattr(m, key)) - np.interp(z, f.altitude, getattr(f, key)))
    return {name: np.array(rows) for name, rows in out.items()}


def default_wind_model_path() -> Path:
    """The shipped model: ERA5 persistence errors sized by the fleet's descent tracks (rocket-sim wind learn)."""
    return Path(str(resources.files("rocket_sim") / "data" / "wind" / "default_model.json"))


def no_forecast_model_path() -> Path:
    """The shipped model of a flight with no forecast: the wind itself as the fleet's ERA5 hours show it
    (rocket-sim wind learn --no-forecast)."""
    return Path(str(resources.files("rocket_sim") / "data" / "wind" / "no_forecast.json"))


def save_wind_model(model: WindModel, path: str | Path) -> Path:
    """A WindModel to a JSON file (atomically); returns the path."""
    return write_text(path, json.dumps(model.to_dict(), indent=1))


def load_wind_model(path: str | Path) -> WindModel:
    path = Path(path)
    try:
        data = json.loads(read_input(path, "wind model"))
    except json.JSONDecodeError as exc:
        raise InputError(path, f"line {exc.lineno}", f"malformed JSON ({exc.msg})") from None
    if not isinstance(data, dict) or data.get("format") != "rocket_sim wind model 1":
        raise InputError(path, "format", "not a rocket_sim wind model file")
    if data.get("against", "forecast") not in ("forecast", "still air"):
        raise InputError(path, "against", f"expected 'forecast' or 'still air', got {data['against']!r}")
    try:
        return WindModel.from_dict(data)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(path, "", f"incomplete wind model ({exc})") from None
