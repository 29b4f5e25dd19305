"""What a description asks for that can never happen in flight, found before anything is flown.

Each problem is (key, message, fatal): a fatal one is a description that cannot mean what it says (a
start below the ground, a site above the atmosphere's table); the others fly as given, said once
(a trigger that cannot fire within the flight's time limit, a brake window that never opens). A start
below the pad is refused where the description is read.
"""
from __future__ import annotations

from rocket_sim.core.atmosphere import _STANDARD_GRID
from rocket_sim.core.rocket import FlightConfig, RocketConfiguration
from rocket_sim.flight.result import FlightResult

ATMOSPHERE_TOP = float(_STANDARD_GRID[-1])
"""m above sea level: the top of the standard atmosphere's table."""


def _recovery_problems(rocket: RocketConfiguration, limit: float, prefix: str) -> list[tuple[str, str, bool]]:
    burnout = rocket.burnout_time
    out = []
    for k, chute in enumerate(rocket.recovery.parachutes):
        fires = chute.trigger_time(burnout)
        if fires is not None and fires >= limit:
            out.append((f"{prefix}recovery.parachutes[{k}].deploy", f"{chute.name} would open at {fires:g} s, after the "
                        f"flight's time limit ({limit:g} s, integration.max_time): it can never open", False))
    for k, device in enumerate(rocket.drag_devices):
        opens, closes = device.window(burnout)
        key = f"{prefix}drag_devices[{k}]"
        if closes <= opens:
            out.append((key, f"{device.name} closes at {closes:g} s, before it opens at {opens:g} s (the motor burns "
                        f"out at {burnout:g} s): it never opens", False))
        elif opens >= limit:
            out.append((key, f"{device.name} would open at {opens:g} s, after the flight's time limit ({limit:g} s)",
                        False))
    return out


def problems(config: FlightConfig) -> list[tuple[str, str, bool]]:
    """(key, message, fatal) of everything in ``config`` that cannot happen as described."""
    limit = config.integration.max_time
    out = []
    if config.site.altitude >= ATMOSPHERE_TOP:
        out.append(("launch.site.altitude", f"{config.site.altitude:g} m is above the standard atmosphere's table "
                    f"({ATMOSPHERE_TOP:g} m): there is no air to fly in", True))
    if config.initial is not None:
        z, vz = config.initial.position[2], config.initial.velocity[2]
        if z == 0 and vz < 0:
            out.append(("launch.initial.velocity", "starts on the ground moving down: it would never leave it, nor "
                        "land", True))
    for rocket, prefix, _ in _bodies(config):
        out += _recovery_problems(rocket, limit, prefix)
    return out


def _bodies(config: FlightConfig) -> list[tuple[RocketConfiguration, str, str]]:
    """(rocket, its key prefix in the description, its body's name in a FlightResult)."""
    return [(config.rocket, "", "rocket")] if config.stages is None else [
        (config.stages.upper, "stages.upper.", "upper"), (config.stages.booster, "stages.booster.", "booster")]


def after_flight(config: FlightConfig, result: FlightResult) -> list[tuple[str, str]]:
    """(key, message) of what flew other than the description reads: a canopy set to open on the way
    down at a height the flight never reached opened at apogee instead."""
    out = []
    for rocket, prefix, name in _bodies(config):
        body = result.bodies.get(name)
        apogee = body.event("apogee") if body is not None else None
        if apogee is None:
            continue
        for k, chute in enumerate(rocket.recovery.parachutes):
            opened = body.event(chute.name)
            if (chute.deploy_altitude is not None and chute.deploy_altitude > apogee.position[2]
                    and opened is not None):
                out.append((f"{prefix}recovery.parachutes[{k}].deploy",
                            f"{chute.name} is set to open at {chute.deploy_altitude:g} m on the way down, above "
                            f"the apogee ({apogee.position[2]:.0f} m): it opened at {opened.t:.1f} s, as the descent began"))
    return out
