"""The Python interface: a rocket, a flight and a Monte Carlo run in a few readable lines.

    import rocket_sim as rs

    config = rs.rocket({"name": "mine", "motor": {...}, "components": [...], ...})  # no file needed
    result = rs.fly(config)              # in the description's launch.weather, if it names one
    table = rs.columns(result)           # named columns with units; table.to_pandas() with pandas
    flights, summary = rs.montecarlo(config, n=200, seed=1)

A description given as a mapping is the YAML description's content and goes through the same
validation (its messages name "<python>" and the key). These are thin adapters over the library:
rocket_sim.io.config, rocket_sim.flight.scenarios.fly and rocket_sim.stochastic.montecarlo.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from rocket_sim.core.atmosphere import Air, Atmosphere, Profile
from rocket_sim.core.rocket import FlightConfig
from rocket_sim.flight import sanity, scenarios
from rocket_sim.flight.result import OUTPUT_COLUMNS, FlightResult
from rocket_sim.io.config import rocket_from_data
from rocket_sim.io.errors import warn
from rocket_sim.io.profile import load_atmosphere, load_forecast
from rocket_sim.stochastic.uncertainty import Uncertainty
from rocket_sim.stochastic.wind_model import WindModel

if TYPE_CHECKING:
    import pandas

UNITS = {"t": "s", "x": "m", "y": "m", "z": "m", "vx": "m/s", "vy": "m/s", "vz": "m/s", "qs": "", "qx": "",
         "qy": "", "qz": "", "wx": "rad/s", "wy": "rad/s", "wz": "rad/s", "alpha": "rad", "mach": "",
         "accel_x": "m/s^2", "accel_y": "m/s^2", "accel_z": "m/s^2", "ax": "m/s^2", "ay": "m/s^2", "az": "m/s^2",
         "thrust": "N", "mass": "kg"}
SUFFIX_UNITS = (("_mps", "m/s"), ("_m", "m"), ("_s", "s"))


class Columns(dict):
    """Named columns (name -> (n,) array) with their ``units`` (name -> unit, SI; "" dimensionless)."""

    def __init__(self, columns, units):
        super().__init__(columns)
        self.units = dict(units)

    def to_pandas(self) -> pandas.DataFrame:
        """A pandas DataFrame whose column names carry their units ("z [m]")."""
        try:
            import pandas
        except ImportError:
            raise ImportError("to_pandas() needs pandas: pip install pandas") from None
        return pandas.DataFrame({f"{k} [{u}]" if (u := self.units.get(k)) else k: v for k, v in self.items()})


def rocket(description: Mapping, base: str | Path = ".") -> FlightConfig:
    """A FlightConfig from a description given as a mapping (what a rocket YAML file holds); relative
    file names (motor, drag curve, weather) are under ``base``."""
    return rocket_from_data(description, Path("<python>"), Path(base).resolve())


def fly(config: FlightConfig, atmosphere: Atmosphere | Air | None = None, scenario: str | None = None,
        **kwargs) -> FlightResult:
    """One flight (rocket_sim.flight.scenarios.fly) in ``atmosphere``, or by default in the
    description's own ``launch.weather`` (still standard air if it names none)."""
    _check_config(config)
    if atmosphere is None and config.weather:
        atmosphere = load_atmosphere(config.weather, config.site)
    result = scenarios.fly(config, atmosphere, scenario=scenario, **kwargs)
    for key, message in sanity.after_flight(config, result):
        warn(config.source, key, message)
    return result


def _check_config(config):
    if not isinstance(config, FlightConfig):
        raise TypeError(f"config must be a FlightConfig (rocket_sim.api.rocket(...) or load_rocket(path)), "
                        f"got {type(config).__name__}")


def columns(result: FlightResult, body: str | None = None) -> Columns:
    """A flight's recorded history (one row per integration step) as named columns with units, with a
    ``phase`` column naming the phase of each row."""
    history, phases = result.bodies[body or result.main].history()
    table = {name: history[:, k] for k, name in enumerate(OUTPUT_COLUMNS)}
    table["phase"] = np.array(phases)
    return Columns(table, {**UNITS, "phase": ""})


def _unit(name):
    return next((unit for suffix, unit in SUFFIX_UNITS if name.endswith(suffix)), "")


def montecarlo(config: FlightConfig, n: int, seed: int = 1, sigmas: Mapping[str, float] | Iterable[str] | None = None,
               forecast: str | Path | Profile | None = None, wind_model: WindModel | None = None,
               scenario: str | None = None, workers: int = 2,
               uncertainty: str | Path | Uncertainty = "fleet") -> tuple[Columns, dict]:
    """A Monte Carlo run in memory: (flights, summary). ``flights`` holds one row per flight (landing
    point, apogee, status, the sampled inputs; Columns), ``summary`` the landing statistics.
    ``uncertainty``: the parameters' means and sigmas, "fleet" (learned from the shipped fleet),
    "paper" (Table 7), a rocket-sim calibrate file or an Uncertainty; ``sigmas``: name -> sigma over
    those; ``forecast``: a profile file or a Profile (default the description's launch.weather, else
    still air); ``wind_model``: a WindModel for the wind's uncertainty. Nothing is written to disk."""
    from rocket_sim.io.uncertainty import resolve_uncertainty
    from rocket_sim.stochastic import montecarlo as mc
    from rocket_sim.stochastic.sampling import parse_sigmas
    from rocket_sim.stochastic.sinks import MemorySink
    _check_config(config)
    if not isinstance(uncertainty, Uncertainty):
        uncertainty, _ = resolve_uncertainty(str(uncertainty))
    given = parse_sigmas(sigmas or {}, uncertainty.sigmas)
    forecast = forecast if forecast is not None else config.weather
    if isinstance(forecast, (str, Path)):
        forecast = load_forecast(forecast, config.site)
    spec = mc.MonteCarloSpec(config, n, seed, given, forecast, wind_model, scenario, means=dict(uncertainty.means))
    result = mc.run(spec, MemorySink(), workers=workers)
    flights = result.sink.arrays()
    return Columns(flights, {name: _unit(name) for name in flights}), result.summary


__all__ = ["Columns", "columns", "fly", "montecarlo", "rocket"]
