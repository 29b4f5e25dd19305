"""Parameter uncertainty: each stochastic parameter's mean and sigma, and where they came from.

A "scale" parameter (rocket_sim.stochastic.sampling.PARAMETERS) is drawn as xi = mean x N(1, sigma^2)
(truncated to positive values by default), an "offset" as mean + N(0, sigma^2). The paper's Table 7
is sigmas alone with means 1 and 0. Learned from a fleet (rocket_sim.analysis.calibration), a
scale's mean is exp of the mean of the flights' log factors and its sigma their standard deviation
(so a factor of 0.8 and one of 1.25 are equally far from 1); an offset's are the mean and standard
deviation of the values. The mean is the bias of the published inputs, the sigma their flight-to-
flight spread. The spread is the Monte Carlo noise; the bias is reported beside it and by default
not applied: left out in turn (rocket-sim validate --fleet), the fleet's mean apogee factor moved
the one flight with an apogee above its log further from it (docs/validation.md). ``apply_bias`` centres the
draws on each mean the flights determine (two standard errors from neutral).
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
ABSORBED = {"c_n": ("c_a", "tower_elevation", "tower_azimuth"), "x_cp": ("c_a", "tower_elevation", "tower_azimuth"),
            "eta": ("c_a", "tower_elevation", "tower_azimuth")}
"""Parameters whose effect on the records the fitted factors already carry: C_A is fitted to the whole
apogee error and the launch angles to the whole apogee position, whatever C_N, X_cp or a fin cant did
to them; drawing those as well would count their part of the spread twice."""
SIGNIFICANT = 2.0
"""A fleet mean is applied where it lies this many standard errors (sigma / sqrt(values)) from neutral;
a smaller one is as likely the flights' scatter as a bias (three scattered launch azimuths, say)."""


@dataclass
class Uncertainty:
    """sigmas and means by parameter name, each with its source; ``flights``: name -> its factors."""
    sigmas: dict
    means: dict = field(default_factory=dict)
    sources: dict = field(default_factory=dict)
    description: str = ""
    flights: dict = field(default_factory=dict)
    biases: dict = field(default_factory=dict)
    """The fleet's mean factor (scale) or value (offset) per learned parameter: reported, applied only
    where ``means`` holds it too."""

    def mean(self, name: str) -> float:
        return self.means.get(name, 1.0 if PARAMETERS[name][0] == "scale" else 0.0)

    def to_dict(self) -> dict:
        return {"format": FORMAT, "description": self.description,
                "parameters": {name: {"mean": self.mean(name), "sigma": self.sigmas[name],
                                      **({"bias": self.biases[name]} if name in self.biases else {}),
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


def from_factors(rows: Sequence[Mapping], base: Uncertainty = PAPER, description: str = "",
                 apply_bias: bool = False) -> Uncertainty:
    """The fleet's uncertainty from calibration rows ({"flight", factor name: value or {canopy: value}}):
    every parameter two or more flights determine is learned, the others keep ``base``'s. The fleet's
    mean is reported as the bias; with ``apply_bias`` the draws are centred on it where it is
    significant (SIGNIFICANT standard errors from neutral)."""
    sigmas, means, sources = dict(base.sigmas), dict(base.means), dict(base.sources)
    flights, biases = {}, {}
    for name, (kind, _, _) in PARAMETERS.items():
        per_flight = _factor_values(rows, name)
        values = np.array([v for vs in per_flight.values() for v in vs])
        if len(per_flight) < MIN_FLIGHTS or (kind == "scale" and np.any(values <= 0)):
            continue
        x = np.log(values) if kind == "scale" else values
        centre, spread = float(np.mean(x)), float(np.std(x, ddof=1))
        biases[name] = math.exp(centre) if kind == "scale" else centre
        significant = abs(centre) >= SIGNIFICANT * spread / math.sqrt(x.size)
        applied = apply_bias and significant
        if applied:
            means[name] = biases[name]
        sigmas[name] = spread
        verdict = "applied" if applied else "not applied" if significant else "within two standard errors, not applied"
        sources[name] = (f"{values.size} value(s) from {len(per_flight)} flights: {', '.join(per_flight)}; fleet mean "
                         f"{biases[name]:.4g} ({verdict})")
        for flight, vs in per_flight.items():
            flights.setdefault(flight, {})[name] = vs
    for name, carriers in ABSORBED.items():
        if all(c in biases for c in carriers):
            sigmas[name], sources[name] = 0.0, f"carried by the fitted {', '.join(carriers)} (not drawn again)"
    return Uncertainty(sigmas, means, sources, description, flights, biases)
