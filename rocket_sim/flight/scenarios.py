"""Flight scenarios (Figures 4, 6 and 8): programs of the tower, climb and descent phases.

Each scenario builds its program (rocket_sim.flight.phases.add_body) and flies it with the compiled
kernel; the Monte Carlo engine flies the same programs (``scenario_program``).
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rocket_sim.core.atmosphere import Air, Atmosphere
from rocket_sim.core.constants import gravity_model
from rocket_sim.core.rocket import FlightConfig, Recovery, RocketConfiguration
from rocket_sim.core.rocket_model import rebase
from rocket_sim.flight.blocks import Flight, FlightError, check, initial_state, pad_state, run_body
from rocket_sim.flight.phases import Program, add_body
from rocket_sim.flight.result import Body, FlightEvent, FlightResult


class ScenarioError(ValueError):
    """A scenario that does not fit the rocket description."""


def deployment_fails(recovery: Recovery, rng: np.random.Generator | None) -> bool:
    """The paper's decision block (Figure 6): certain at probability 1, otherwise drawn from ``rng``
    (a deterministic flight without rng deploys)."""
    p = recovery.failure_probability
    return p >= 1.0 or (rng is not None and p > 0 and rng.random() < p)


def scenario_program(config: FlightConfig, name: str) -> tuple[Program, list[RocketConfiguration], dict[str, str]]:
    """(Program, configurations, first phase of each body): one body for the single-stage scenarios;
    for two_stage the complete rocket to separation ("complete"), then "upper" and "booster"."""
    integ, program = config.integration, Program()
    # A flight that starts in the air (launch.initial) has no tower and no pad.
    on_pad = config.initial is None
    tower = config.tower.guided(config.rocket.geometry.x_rb) if on_pad else 0.0
    if name != "two_stage":
        return program, [config.rocket], {"rocket": add_body(program, "", config.rocket, 0, tower,
                                                              max_altitude=integ.max_altitude, on_pad=on_pad)}
    stages = config.stages
    if stages is None:
        raise ScenarioError(f"{config.source}: the two_stage scenario needs a 'stages' section")
    upper = stages.upper.with_ignition(stages.separation_time + stages.upper_ignition_delay)
    firsts = {"complete": add_body(program, "complete:", config.rocket, 0, tower,
                                   until=("separation", stages.separation_time), max_altitude=integ.max_altitude,
                                   on_pad=on_pad),
              "upper": add_body(program, "upper:", upper, 1, max_altitude=integ.max_altitude),
              "booster": add_body(program, "booster:", stages.booster, 2, max_altitude=integ.max_altitude)}
    return program, [config.rocket, upper, stages.booster], firsts


def start(flight: Flight, config: FlightConfig) -> tuple[float, np.ndarray]:
    """(t, y) where the flight starts: on the pad, or the description's launch.initial."""
    return pad_state(flight) if config.initial is None else initial_state(flight, config.initial)


def fly(config: FlightConfig, atmosphere: Atmosphere | Air | None = None, scenario: str | None = None,
        rng: np.random.Generator | None = None, gravity: Callable[[float], float] | None = None,
        values: dict[str, float] | None = None, failed: bool | dict[str, bool] | None = None) -> FlightResult:
    """Fly one deterministic flight (or, with ``rng``, draw the parachute-failure decision).

    Parameters
    ----------
    config : FlightConfig
    atmosphere : Atmosphere or Air, optional
        Still standard atmosphere at the site's altitude if omitted.
    scenario : str, optional
        One of SCENARIOS; by default the description's own ``scenario``, else "two_stage" when it has
        stages, else "simple".
    rng : numpy.random.Generator, optional
    gravity : callable, optional
        g (m/s^2) of the altitude above sea level (m); by default the description's law.
    values : dict, optional
        A Monte Carlo draw's noise (rocket_sim.stochastic.sampling), applied in the kernel.
    failed : bool or dict of body name -> bool, optional
        The deployment decision, when it was made elsewhere (a Monte Carlo run).
    """
    if atmosphere is None:
        atmosphere = Atmosphere(config.site.altitude)
    name = scenario or config.scenario or ("two_stage" if config.stages else "simple")
    if name not in SCENARIOS:
        raise ScenarioError(f"unknown scenario '{name}'; choose one of {', '.join(SCENARIOS)}")
    if name == "dual_deploy":
        chutes = config.rocket.recovery.parachutes
        if len(chutes) < 2 or not chutes[0].at_apogee or chutes[-1].at_apogee:
            raise ScenarioError(f"{config.source}: dual_deploy needs a parachute at apogee followed by one at an "
                                f"altitude; recovery has {[c.name for c in chutes]}")
    gravity = gravity or gravity_model(config.gravity, config.site.altitude, config.site.latitude)
    air = atmosphere.air(gravity) if isinstance(atmosphere, Atmosphere) else atmosphere
    program, configs, firsts = scenario_program(config, name)
    flight = Flight.pack(configs, air, config.tower, values, config.frame_rotation())
    integ = config.integration
    if name != "two_stage":
        if failed is None:
            failed = name == "parachute_failure" or deployment_fails(config.rocket.recovery, rng)
        body = Body("rocket")
        t0, y0 = start(flight, config)
        status, _, y = run_body(body, program, firsts["rocket"], flight, integ, t0, y0, failed)
        check(status, body, y, integ, config.source)
        return FlightResult(name, {"rocket": body}, config=config, nfev=body.nfev)
    complete = Body("upper")
    t0, y0 = start(flight, config)
    status, t, y = run_body(complete, program, firsts["complete"], flight, integ, t0, y0)
    check(status, complete, y, integ, config.source)
    booster = Body("booster")
    for k, body in ((1, complete), (2, booster)):
        if body is booster:
            v = next(e for e in complete.events if e.name == "separation").velocity
            booster.events.append(FlightEvent("separation", t, y[0:3].copy(), v, "booster"))
        y_stage = rebase(t, y, flight.cfgs[0], flight.cfgs[k], flight.floats, flight.headers)
        fails = failed.get(body.name) if isinstance(failed, dict) else deployment_fails(configs[k].recovery, rng)
        status, _, y_end = run_body(body, program, firsts["upper" if k == 1 else "booster"], flight, integ, t, y_stage,
                                    fails)
        check(status, body, y_end, integ, config.source)
    return FlightResult("two_stage", {"upper": complete, "booster": booster}, main="upper", config=config,
                        nfev=complete.nfev + booster.nfev)


SCENARIOS = ("simple", "dual_deploy", "parachute_failure", "two_stage")

__all__ = ["SCENARIOS", "FlightError", "ScenarioError", "fly", "scenario_program"]
