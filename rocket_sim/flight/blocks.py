"""The paper's building blocks (Figures 2 and 3): run one model from a handed-over state until a
stop condition, and hand the final state on.

Every block is ``run_block``: a model, the state it starts from, the events that stop it. The
functions below only choose models and events; none has a loop of its own.
"""
import numpy as np

from rocket_sim.core import quaternion as quat
from rocket_sim.core.parachute_model import ParachuteModel
from rocket_sim.core.rkf45 import Event, integrate
from rocket_sim.core.rocket_model import RocketModel
from rocket_sim.flight.result import FlightEvent, KinematicState, Segment


class FlightError(RuntimeError):
    """A flight that could not be completed (time limit reached, integration failure)."""


def _kinematics(model, t, y):
    if isinstance(model, RocketModel):
        f = model.forces(t, y)
        r = f.rotation
        omega = quat.rotate(r, *f.omega_body)
        return KinematicState(t, y[0:3].copy(), np.array(f.velocity), y[3:7].copy(), np.array(omega))
    return KinematicState(t, y[0:3].copy(), y[3:6] / model.mass, None, None)


def run_block(body, phase, model, start, events, integration):
    """Integrate ``model`` from KinematicState ``start`` until one of its terminal ``events``.

    Returns (Segment, final KinematicState, name of the event that stopped it). Located events are
    appended to ``body.events``; reaching the configuration's time limit first raises FlightError.
    """
    if isinstance(model, RocketModel):
        y0 = model.state(start.position, start.quaternion, start.velocity, start.omega, start.t)
        project = model.normalise
    else:
        y0 = model.state(start.position, start.velocity)
        project = None
    try:
        sol = integrate(model, start.t, y0, integration.max_time, events, rtol=integration.rtol,
                        atol=integration.atol, max_step=integration.max_step, project=project)
    except FloatingPointError as exc:
        raise FlightError(f"{body.name} {phase}: integration failed ({exc})") from exc
    if sol.status == "t_end":
        raise FlightError(f"{body.name} {phase}: reached the time limit of {integration.max_time} s at "
                          f"altitude {sol.y[-1, 2]:.1f} m before '{events[0].name}'")
    segment = Segment(body.name, phase, model, sol)
    body.segments.append(segment)
    for rec in sol.events:
        k = _kinematics(model, rec.t, rec.y)
        body.events.append(FlightEvent(rec.name, rec.t, k.position, k.velocity, body.name))
    return segment, _kinematics(model, sol.t[-1], sol.y[-1]), sol.status


def time_event(name, t_event, terminal=True):
    return Event(name, lambda t, y: t - t_event, terminal=terminal, direction=1)


def ground_event():
    return Event("landed", lambda t, y: y[2], terminal=True, direction=-1)


def pad_state(tower):
    """The rocket at rest on the pad, aligned with the tower."""
    q = quat.from_two_vectors((0.0, 0.0, 1.0), tower.direction())
    return KinematicState(0.0, np.zeros(3), np.zeros(3), q, np.zeros(3))


def launch(body, config, atmosphere, tower, integration, gravity):
    """Tower block: from ignition until the rocket has travelled the tower's length."""
    start = pad_state(tower)
    if tower.length <= 0:
        return start
    model = RocketModel(config, atmosphere, rail=tower, gravity=gravity)
    liftoff = Event("liftoff", model.net_force_along_rail, terminal=False, direction=1)
    if model.net_force_along_rail(start.t, model.state(start.position, start.quaternion, start.velocity,
                                                       start.omega, start.t)) > 0:
        body.events.append(FlightEvent("liftoff", start.t, start.position, start.velocity, body.name))
    clear = Event("tower_clear", model.tower_travel(tower.length), terminal=True, direction=1)
    _, end, _ = run_block(body, "tower", model, start, [clear, liftoff], integration)
    return end


def climb(body, config, atmosphere, start, integration, gravity, until=None):
    """Free flight to apogee, or to ``until`` = (event name, time) if that comes first (staging).

    The flight is split at ignition and burnout so that no step straddles a thrust discontinuity.
    """
    model = RocketModel(config, atmosphere, gravity=gravity)
    apogee = Event("apogee", RocketModel.vertical_momentum, terminal=True, direction=-1)
    ceiling = Event("altitude_limit", lambda t, y: y[2] - integration.max_altitude, terminal=True, direction=1)
    if until is None and start.velocity[2] <= 0.0:
        body.events.append(FlightEvent("apogee", start.t, start.position, start.velocity, body.name))
        return start
    stops = [(name, t) for name, t in (("ignition", config.ignition_time), ("burnout", config.burnout_time))
             if start.t < t and (until is None or t < until[1])]
    stops += [until] if until else []
    state = start
    for name, t_stop in stops:
        _, state, status = run_block(body, _phase(config, state.t), model, state,
                                     [time_event(name, t_stop), apogee, ceiling], integration)
        _check_ceiling(body, status, integration)
        if status == "apogee":
            return state
    if until is None:
        _, state, status = run_block(body, _phase(config, state.t), model, state, [apogee, ceiling], integration)
        _check_ceiling(body, status, integration)
    return state


def _check_ceiling(body, status, integration):
    if status == "altitude_limit":
        raise FlightError(f"{body.name}: climbed past max_altitude = {integration.max_altitude:g} m, where the "
                          f"atmosphere model ends")


def _phase(config, t):
    return "powered" if config.ignition_time <= t < config.burnout_time else "coast"


def descent_plan(recovery, failed=False):
    """The steps of the descent (Table 5), shared by the single-flight and batch engines:
    ("fall_to", altitude, name) until a deployment altitude, ("wait", seconds, name) for a deployment
    delay, ("deploy", Parachute). A failed deployment has no steps: ballistic to the ground."""
    steps = []
    for chute in () if failed else recovery.parachutes:
        if not chute.at_apogee:
            steps.append(("fall_to", chute.deploy_altitude, f"{chute.name}_trigger"))
        if chute.delay > 0:
            steps.append(("wait", chute.delay, f"{chute.name}_delay"))
        steps.append(("deploy", chute, chute.name))
    return steps


def descend(body, config, atmosphere, start, integration, gravity, failed=False):
    """From apogee to the ground: under each parachute in turn (Table 5), or ballistic in six degrees
    of freedom if the deployment failed."""
    model, state, phase = RocketModel(config, atmosphere, gravity=gravity), start, "ballistic"
    if failed and config.recovery.parachutes:
        body.events.append(FlightEvent("parachute_failure", start.t, start.position, start.velocity, body.name))
    for kind, value, name in descent_plan(config.recovery, failed):
        if kind == "deploy":
            body.events.append(FlightEvent(name, state.t, state.position, state.velocity, body.name))
            model = ParachuteModel(config.mass_at(state.t), value.c_d * value.area, atmosphere, gravity=gravity)
            phase = name
            continue
        if kind == "fall_to":
            if state.position[2] <= value:
                continue
            stop = Event(name, lambda t, y, h=value: y[2] - h, terminal=True, direction=-1)
        else:
            stop = time_event(name, state.t + value)
        _, state, status = run_block(body, phase, model, state, [ground_event(), stop], integration)
        if status == "landed":
            return state
    _, state, _ = run_block(body, phase, model, state, [ground_event()], integration)
    return state
