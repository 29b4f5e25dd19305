"""Stochastic rocket parameters (the paper's Section 4.2.1) and the per-flight random inputs.

Every flight i of a run with seed S draws its random inputs from its own generators: one standard
normal per parameter of PARAMETERS and then one uniform for the parachute decision from
``numpy.random.default_rng([S, i])``, and its wind difference profiles from
``numpy.random.default_rng([S, i, 1])`` (wind_rng), so that a weather service can hand out flight i's
wind without knowing the rocket. A two-stage flight draws the deployment of each stage from
``numpy.random.default_rng([S, i, 2])`` (stage_rng). A flight's inputs therefore depend only on (S, i):
not on batch size, worker count or executor, and any flight can be re-run alone. Changing a sigma
rescales the same normals (common random numbers), which keeps sensitivity sweeps (Section 5.4) free
of sampling noise between their runs.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
from scipy.special import ndtr, ndtri

from rocket_sim.core.atmosphere import Profile
from rocket_sim.stochastic.wind_model import WindModel

# name: (kind, default sigma, what it perturbs). "scale": xi ~ N(1, sigma^2) multiplies every value;
# "offset": N(0, sigma^2) is added (zero-mean parameters). Defaults are the paper's Table 7.
PARAMETERS = {
    "c_a": ("scale", 0.2, "axial force coefficient C_A (power on and off)"),
    "c_n": ("scale", 0.1, "normal force coefficient C_N"),
    "x_cp": ("scale", 0.05, "centre of pressure X_cp"),
    "c_d": ("scale", 0.1, "parachute drag coefficients C_D"),
    "eta": ("offset", 0.0087, "fin cant eta, rad"),
    "c_r": ("scale", 0.0, "roll coefficient C_R"),
    "mass": ("scale", 0.0, "mass (and with it inertia and jet damping)"),
    "inertia": ("scale", 0.0, "moments of inertia"),
    "thrust": ("scale", 0.0, "thrust"),
    "tower_elevation": ("offset", 0.0, "launch tower elevation, rad"),
    "tower_azimuth": ("offset", 0.0, "launch tower azimuth, rad"),
}
DEFAULT_SIGMAS = {name: spec[1] for name, spec in PARAMETERS.items()}


class SigmaError(ValueError):
    """An unknown stochastic parameter or an invalid sigma."""


def parse_sigmas(items: Iterable[str] | Mapping[str, float],
                 base: Mapping[str, float] | None = None) -> dict[str, float]:
    """Sigmas from 'name=value' strings (or a dict) over the defaults; rejects unknown names and
    negative or non-finite values."""
    sigmas = dict(DEFAULT_SIGMAS if base is None else base)
    pairs = items.items() if isinstance(items, dict) else (_split(item) for item in items)
    for name, value in pairs:
        if name not in PARAMETERS:
            raise SigmaError(f"unknown stochastic parameter '{name}' (known: {', '.join(PARAMETERS)})")
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise SigmaError(f"sigma of '{name}' is not a number: {value!r}") from None
        if not math.isfinite(value) or value < 0:
            raise SigmaError(f"sigma of '{name}' must be finite and not negative, got {value}")
        sigmas[name] = value
    return sigmas


def _split(item):
    if "=" not in item:
        raise SigmaError(f"expected name=value, got '{item}'")
    name, value = item.split("=", 1)
    return name.strip(), value.strip()


@dataclass
class FlightDraw:
    """One flight's random inputs: values of PARAMETERS (scales or offsets), the deployment failure,
    and wind difference profiles on the wind model's heights (component -> (M,) array) or None.
    ``profile_wind`` = (grid m MSL, (G, 3) wind) replaces forecast plus difference when the flight's
    wind was supplied from outside (a weather service)."""
    index: int
    values: dict
    failed: bool
    wind: dict = None
    profile_wind: tuple = None
    stage_failed: tuple = (False, False)
    """A two-stage flight's deployment failures: upper stage, booster."""


DRAWS = ("truncated", "gaussian")
"""How a "scale" coefficient is drawn. ``truncated`` (the default): N(1, sigma^2) truncated to xi > 0,
because every scaled quantity (C_A, C_N, X_cp, C_D, C_R, mass, inertia, thrust) is positive and a
negative draw (0.6 % of draws at sigma = 0.4) flies a rocket that cannot exist: a negative C_N is
unstable, a negative C_D falls faster than free fall. ``gaussian``: the paper's N(1, sigma^2) as printed.
Offsets (eta and the tower angles) are Gaussian in both."""


def truncated_scale(z: float, sigma: float) -> float:
    """xi = 1 + sigma z' with z' the standard normal z carried, quantile for quantile, onto the normal
    truncated to z' > -1/sigma: the same uniform as the Gaussian draw, so sweeps keep common random
    numbers; at sigma = 0.2 only Phi(-5) = 2.9e-7 of the probability moves, and typical draws by about
    1e-6."""
    if sigma == 0:
        return 1.0
    low = ndtr(-1.0 / sigma)
    return 1.0 + sigma * float(ndtri(low + ndtr(z) * (1.0 - low)))


def draw_flight(seed: int, index: int, sigmas: Mapping[str, float], failure_probability: float = 0.0,
                wind_model: WindModel | None = None, wind_noise: bool = False, draws: str = "truncated",
                means: Mapping[str, float] | None = None) -> FlightDraw:
    """Flight ``index``'s inputs. ``means``: a parameter's centre (a scale's factor, an offset's value;
    rocket_sim.stochastic.uncertainty), 1 or 0 where not given."""
    if draws not in DRAWS:
        raise SigmaError(f"draws must be one of {', '.join(DRAWS)}, got '{draws}'")
    means = means or {}
    rng = np.random.default_rng([seed, index])
    normals = rng.standard_normal(len(PARAMETERS))
    values = {}
    for (name, (kind, _, _)), z in zip(PARAMETERS.items(), normals):
        if kind == "scale":
            xi = truncated_scale(z, sigmas[name]) if draws == "truncated" else 1.0 + sigmas[name] * z
            values[name] = means.get(name, 1.0) * xi
        else:
            values[name] = means.get(name, 0.0) + sigmas[name] * z
    u = rng.random()
    failed = failure_probability >= 1.0 or (failure_probability > 0 and u < failure_probability)
    wind = sample_wind(seed, index, wind_model, wind_noise) if wind_model is not None else None
    return FlightDraw(index, values, bool(failed), wind)


def wind_rng(seed: int, index: int) -> np.random.Generator:
    return np.random.default_rng([seed, index, 1])


def stage_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of a two-stage flight's per-stage deployment decisions."""
    return np.random.default_rng([seed, index, 2])


def sample_wind(seed: int, index: int, wind_model: WindModel, noise: bool = False) -> dict[str, np.ndarray]:
    """Flight ``index``'s wind difference profiles: component -> (M,) on the model's heights."""
    return wind_model.sample(wind_rng(seed, index), noise=noise)


def wind_grid(forecast: Profile | None, site_altitude: float, wind_model: WindModel | None) -> np.ndarray:
    """Altitudes (m MSL) on which stochastic winds are tabulated: the forecast's and the model's."""
    grids = [np.array([site_altitude])]
    if forecast is not None:
        grids.append(forecast.altitude)
    if wind_model is not None:
        grids.append(wind_model.heights + site_altitude)
    return np.unique(np.concatenate(grids))


def forecast_wind(forecast: Profile | None, grid: np.ndarray) -> np.ndarray:
    """(G, 3) forecast wind on ``grid`` (still air without a forecast)."""
    if forecast is None:
        return np.zeros((grid.size, 3))
    return np.stack([np.interp(grid, forecast.altitude, c)
                     for c in (forecast.wind_east, forecast.wind_north, forecast.wind_up)], axis=1)


def difference_on_grid(draw: FlightDraw, wind_model: WindModel, grid: np.ndarray, site_altitude: float) -> np.ndarray:
    """(G, 3) sampled difference profile on ``grid``, held at its end values beyond the model."""
    out = np.zeros((grid.size, 3))
    if draw.wind is None:
        return out
    heights = wind_model.heights + site_altitude
    for k, name in enumerate(("east", "north", "up")):
        if name in draw.wind:
            out[:, k] = np.interp(grid, heights, draw.wind[name])
    return out


def stochastic_wind(forecast: Profile | None, site_altitude: float, wind_model: WindModel | None,
                    draw: FlightDraw) -> tuple[np.ndarray, np.ndarray]:
    """(grid m MSL, (G, 3) wind) of one flight: the forecast plus its difference profile."""
    if draw.profile_wind is not None:
        return draw.profile_wind
    grid = wind_grid(forecast, site_altitude, wind_model)
    return grid, forecast_wind(forecast, grid) + difference_on_grid(draw, wind_model, grid, site_altitude)
