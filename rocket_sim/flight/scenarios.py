"""Flight scenarios (Figures 4, 6 and 8): compositions of the launch, climb and descent blocks."""

from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.core.constants import gravity as paper_gravity
from rocket_sim.flight.blocks import FlightError, climb, descend, launch
from rocket_sim.flight.result import Body, FlightEvent, FlightResult


class ScenarioError(ValueError):
    """A scenario that does not fit the rocket description."""


def _deployment_fails(recovery, rng):
    """The paper's decision block (Figure 6): certain at probability 1, otherwise drawn from ``rng``
    (a deterministic flight without rng deploys)."""
    p = recovery.failure_probability
    return p >= 1.0 or (rng is not None and p > 0 and rng.random() < p)


def _single_body(name, config, atmosphere, rng, gravity, failed):
    rocket, integ = config.rocket, config.integration
    body = Body("rocket")
    state = launch(body, rocket, atmosphere, config.tower, integ, gravity)
    state = climb(body, rocket, atmosphere, state, integ, gravity)
    if failed is None:
        failed = _deployment_fails(rocket.recovery, rng)
    descend(body, rocket, atmosphere, state, integ, gravity, failed=failed)
    return FlightResult(name, {"rocket": body}, config=config)


def simple_flight(config, atmosphere, rng=None, gravity=paper_gravity):
    """Ascent in six degrees of freedom to apogee, then descent under the recovery system
    (Figure 4); with a deployment failure drawn at the configured probability when rng is given."""
    return _single_body("simple", config, atmosphere, rng, gravity, failed=None)


def dual_deploy(config, atmosphere, rng=None, gravity=paper_gravity):
    """Simple flight whose recovery is a drogue at apogee then a main at an altitude."""
    chutes = config.rocket.recovery.parachutes
    if len(chutes) < 2 or not chutes[0].at_apogee or chutes[-1].at_apogee:
        raise ScenarioError(f"{config.source}: dual_deploy needs a parachute at apogee followed by one at an "
                            f"altitude; recovery has {[c.name for c in chutes]}")
    return _single_body("dual_deploy", config, atmosphere, rng, gravity, failed=None)


def parachute_failure(config, atmosphere, rng=None, gravity=paper_gravity):
    """Ascent to apogee, then a ballistic six-degree-of-freedom descent (Figure 6, failed branch)."""
    return _single_body("parachute_failure", config, atmosphere, rng, gravity, failed=True)


def two_stage(config, atmosphere, rng=None, gravity=paper_gravity):
    """The complete rocket to separation, then upper stage and booster each to apogee and down under
    its own recovery (Figure 8)."""
    stages = config.stages
    if stages is None:
        raise ScenarioError(f"{config.source}: the two_stage scenario needs a 'stages' section")
    integ = config.integration
    complete = Body("upper")
    state = launch(complete, config.rocket, atmosphere, config.tower, integ, gravity)
    state = climb(complete, config.rocket, atmosphere, state, integ, gravity,
                  until=("separation", stages.separation_time))
    if not any(ev.name == "separation" for ev in complete.events):
        raise FlightError(f"{config.source}: the complete rocket reached apogee at {state.t:.2f} s, before "
                          f"the separation time {stages.separation_time} s")
    booster = Body("booster", events=[FlightEvent("separation", state.t, state.position, state.velocity, "booster")])
    upper_cfg = stages.upper.with_ignition(stages.separation_time + stages.upper_ignition_delay)
    for body, cfg in ((complete, upper_cfg), (booster, stages.booster)):
        s = climb(body, cfg, atmosphere, state, integ, gravity)
        descend(body, cfg, atmosphere, s, integ, gravity, failed=_deployment_fails(cfg.recovery, rng))
    return FlightResult("two_stage", {"upper": complete, "booster": booster}, main="upper", config=config)


SCENARIOS = {
    "simple": simple_flight,
    "dual_deploy": dual_deploy,
    "parachute_failure": parachute_failure,
    "two_stage": two_stage,
}


def fly(config, atmosphere=None, scenario=None, rng=None, gravity=paper_gravity):
    """Fly one deterministic flight (or, with ``rng``, draw the parachute-failure decision).

    Parameters
    ----------
    config : FlightConfig
    atmosphere : Atmosphere, optional
        Still standard atmosphere at the site's altitude if omitted.
    scenario : str, optional
        One of SCENARIOS; by default the description's own ``scenario``, else "two_stage" when it has
        stages, else "simple".
    rng : numpy.random.Generator, optional
    """
    if atmosphere is None:
        atmosphere = Atmosphere(config.site.altitude)
    name = scenario or config.scenario or ("two_stage" if config.stages else "simple")
    if name not in SCENARIOS:
        raise ScenarioError(f"unknown scenario '{name}'; choose one of {', '.join(SCENARIOS)}")
    return SCENARIOS[name](config, atmosphere, rng=rng, gravity=gravity)


__all__ = ["SCENARIOS", "ScenarioError", "fly"]
