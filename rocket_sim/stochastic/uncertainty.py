"""Parameter uncertainty: each stochastic parameter's mean and sigma, and where they came from.

A "scale" parameter (rocket_sim.stochastic.sampling.PARAMETERS) is drawn as xi = mean x N(1, sigma^2)
(truncated to positive values by default), an "offset" as mean + N(0, sigma^2). The paper's Table 7
is sigmas alone with means 1 and 0. Learned from a fleet (rocket_sim.analysis.calibration), a
scale's mean is exp of the mean of the flights' log factors and its sigma their standard deviation
(so a factor of 0.8 and one of 1.25 are equally far from 1); an offset's are the mean and standard
deviation of the values. The mean is the bias of the published inputs, the sigma their flight-to-
flight spread: both are kept, and ``with_bias=False`` centres the draws on the published inputs.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from rocket_sim.stochastic.sampling import DEFAULT_SIGMAS, PARAMETERS

FORMAT = "rocket_sim uncertainty 1"
MIN_FLIGHTS = 2
"""A spread needs at least two flights' factors; a parameter with fewer keeps its base value."""


@dataclass
class Uncertainty:
    """sigmas and means by parameter name, each with its source; ``flights``: name -> its factors."""
    sigmas: dict
    means: dict = field(default_factory=dict)
    sources: dict = field(default_factory=dict)
    description: str = ""
    flights: dict = field(default_factory=dict)

    def mean(self, name: str) -> float:
        return self.means.get(name, 1.0 if PARAMETERS[name][0] == "scale" else 0.0)

    def without_bias(self) -> Uncertainty:
        return Uncertainty(dict(self.sigmas), {}, dict(self.sources), self.description + " (means not applied)",
                           dict(self.flights))

    def to_dict(self) -> dict:
        return {"format": FORMAT, "description": self.description,
                "parameters": {name: {"mean": self.mean(name), "sigma": self.sigmas[name],
                                      "source": self.sources.get(name, "")} for name in PARAMETERS},
                "flights": self.flights}


PAPER = Uncertainty(dict(DEFAULT_SIGMAS), {}, {name: "the paper's Table 7" for name in PARAMETERS},
                    "the paper's Table 7 (Box, Bishop and Hunt): its sigmas, no bias")


def _factor_values(rows: Sequence[Mapping], name: str) -> dict[str, list[float]]:
    """flight -> the values of factor ``name`` (c_d: one per canopy)."""
    out = {}
    for row in rows:
        value = row.get(name)
        values = list(value.values()) if isinstance(value, Mapping) else [] if value is None else [value]
        if values:
            out[row["flight"]] = [float(v) for v in values]
    return out


def from_factors(rows: Sequence[Mapping], base: Uncertainty = PAPER, description: str = "") -> Uncertainty:
    """The fleet's uncertainty from calibration rows ({"flight", factor name: value or {canopy: value}}):
    every parameter two or more flights determine is learned, the others keep ``base``'s."""
    sigmas, means, sources = dict(base.sigmas), dict(base.means), dict(base.sources)
    flights = {}
    for name, (kind, _, _) in PARAMETERS.items():
        per_flight = _factor_values(rows, name)
        values = np.array([v for vs in per_flight.values() for v in vs])
        if len(per_flight) < MIN_FLIGHTS or (kind == "scale" and np.any(values <= 0)):
            continue
        x = np.log(values) if kind == "scale" else values
        centre, spread = float(np.mean(x)), float(np.std(x, ddof=1))
        means[name] = math.exp(centre) if kind == "scale" else centre
        sigmas[name] = spread
        sources[name] = f"{values.size} value(s) from {len(per_flight)} flights: {', '.join(per_flight)}"
        for flight, vs in per_flight.items():
            flights.setdefault(flight, {})[name] = vs
    return Uncertainty(sigmas, means, sources, description, flights)
