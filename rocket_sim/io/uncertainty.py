"""Parameter uncertainty files (rocket_sim.stochastic.uncertainty as JSON), checked on load.

``rocket-sim calibrate`` writes them; ``montecarlo --uncertainty`` reads one: a path, ``fleet`` (the
shipped file, learned from the shipped fleet) or ``paper`` (Table 7).
"""
from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path

from rocket_sim.io.errors import InputError, read_input
from rocket_sim.io.files import write_text
from rocket_sim.stochastic.sampling import PARAMETERS
from rocket_sim.stochastic.uncertainty import FORMAT, PAPER, Uncertainty

NAMED = ("fleet", "paper")


def default_uncertainty_path() -> Path:
    """The shipped file: the shipped fleet's calibration (rocket-sim calibrate)."""
    return Path(str(resources.files("rocket_sim") / "data" / "uncertainty" / "fleet.json"))


def save_uncertainty(uncertainty: Uncertainty, path: str | Path) -> Path:
    return write_text(path, json.dumps(uncertainty.to_dict(), indent=1))


def load_uncertainty(path: str | Path) -> Uncertainty:
    """An Uncertainty from a file; every parameter named must be known, its sigma finite and not
    negative, a scale's mean positive."""
    path = Path(path)
    try:
        data = json.loads(read_input(path, "uncertainty file"))
    except json.JSONDecodeError as exc:
        raise InputError(path, f"line {exc.lineno}", f"malformed JSON ({exc.msg})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(path, "format", f"not a rocket_sim uncertainty file (expected format '{FORMAT}')")
    parameters = data.get("parameters")
    if not isinstance(parameters, dict):
        raise InputError(path, "parameters", "expected a mapping of parameter name -> {mean, sigma, source}")
    sigmas, means, sources, biases = dict(PAPER.sigmas), {}, dict(PAPER.sources), {}
    for name, entry in parameters.items():
        where = f"parameters.{name}"
        if name not in PARAMETERS:
            raise InputError(path, where, f"unknown parameter (known: {', '.join(PARAMETERS)})")
        if not isinstance(entry, dict):
            raise InputError(path, where, "expected {mean, sigma, source}")
        sigma, mean = entry.get("sigma"), entry.get("mean")
        if not _number(sigma) or sigma < 0:
            raise InputError(path, f"{where}.sigma", f"must be a finite number, not negative, got {sigma!r}")
        if mean is not None and (not _number(mean) or (PARAMETERS[name][0] == "scale" and mean <= 0)):
            raise InputError(path, f"{where}.mean", f"must be a finite number (a scale's positive), got {mean!r}")
        sigmas[name], sources[name] = float(sigma), str(entry.get("source", ""))
        if mean is not None and mean != (1.0 if PARAMETERS[name][0] == "scale" else 0.0):
            means[name] = float(mean)
        if _number(entry.get("bias")):
            biases[name] = float(entry["bias"])
    return Uncertainty(sigmas, means, sources, str(data.get("description", "")), data.get("flights") or {}, biases)


def _number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def resolve_uncertainty(text: str | None) -> tuple[Uncertainty, Path | None]:
    """``fleet`` (or None), ``paper`` or a file: the Uncertainty and the file it came from."""
    if text == "paper":
        return PAPER, None
    path = default_uncertainty_path() if text in (None, "fleet") else Path(text)
    return load_uncertainty(path), path
