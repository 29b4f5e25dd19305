"""The placeholder wind-uncertainty model shipped with the package (rocket_sim/data/wind/default_model.json).

No paired forecasts and measurements are shipped, so the default is fitted, with the same EM as a
site's own model, to synthetic difference profiles drawn from a stated prior: a zero-mean Gaussian
process on heights 0-6000 m above the site (every 200 m), standard deviation 1.5 m/s at the ground
rising linearly to 3.5 m/s at 6000 m, squared-exponential correlation length 1000 m, plus white noise
of 0.5 m/s; independent east and north components; 500 profiles; seed 2026; lead time 1 h. It stands
for a typical short-range forecast error and is a placeholder: fit a site's own pairs with
``rocket-sim wind fit``.
"""
from __future__ import annotations

import numpy as np

from rocket_sim.stochastic.wind_model import WindModel, fit

HEIGHTS = np.arange(0.0, 6001.0, 200.0)
N_BASIS = 13
SEED = 2026
N_PROFILES = 500


def prior_covariance(heights: np.ndarray = HEIGHTS) -> np.ndarray:
    sd = 1.5 + 2.0 * heights / 6000.0
    corr = np.exp(-((heights[:, None] - heights[None, :]) ** 2) / (2 * 1000.0**2))
    return np.outer(sd, sd) * corr + 0.5**2 * np.eye(heights.size)


def synthetic_differences(rng: np.random.Generator, n: int = N_PROFILES,
                          heights: np.ndarray = HEIGHTS) -> dict[str, np.ndarray]:
    cov = prior_covariance(heights)
    return {name: rng.multivariate_normal(np.zeros(heights.size), cov, size=n) for name in ("east", "north")}


def make_default_model() -> WindModel:
    rng = np.random.default_rng(SEED)
    return fit(synthetic_differences(rng), HEIGHTS, n_basis=N_BASIS, lead_time_h=1.0,
               description="placeholder fitted to synthetic differences from the prior in "
                           "rocket_sim/stochastic/default_wind.py; fit your site's own pairs")
