"""A flight's program of phases, built in Python from the description for the compiled interpreter
(rocket_sim.flight.program.run_program).

A body's phases are built back to front: its descent first (the recovery's steps, Table 5), then its
climb, split where the thrust or the drag changes and leading into the descent, then the tower or pad
it starts on. Each phase names the phase its every armed event leads to.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rocket_sim.aero.descent import hanging_drag_area
from rocket_sim.core.rocket import Recovery, RocketConfiguration
from rocket_sim.core.rocket_model import CHUTE, FREE, RAIL
from rocket_sim.flight.program import (
    ALTITUDE,
    APOGEE,
    CEILING,
    DEPLOY,
    DESCENT,
    FAILED,
    GROUND,
    HANDOFF,
    LANDED,
    LIFTOFF,
    NOT_ARMED,
    P_CFG,
    P_FAILED_NEXT,
    P_MODE,
    P_NEXT,
    PF_SIZE,
    PI_SIZE,
    TIME,
    TOWER_CLEAR,
)


@dataclass
class Phase:
    """One phase: ``mode`` RAIL, FREE or CHUTE of configuration ``cfg``; ``events`` maps an armed event
    kind to the phase name (or LANDED, FAILED, HANDOFF) it leads to; names of its time event, its
    altitude or descent-rate trigger event and its deployment for the record."""
    name: str
    mode: int
    cfg: int
    events: dict
    abs_time: float = math.nan
    wait: float = 0.0
    altitude: float = math.nan
    deploy_cda: float = 0.0
    tower_length: float = 0.0
    inflation: float = 0.0
    descent_rate: float = math.nan
    device_cda: float = 0.0
    body_cda: float = 0.0
    time_event: str = ""
    trigger_event: str = ""
    deploy_name: str = ""
    failed_next: str = None
    key: str = None

    def __post_init__(self):
        self.key = self.key or self.name


@dataclass
class Program:
    """Phases (the first is where a body starts) as arrays for the kernel, and their names."""
    phases: list = field(default_factory=list)

    def add(self, phase: Phase) -> str:
        self.phases.append(phase)
        return phase.key

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        index = {p.key: k for k, p in enumerate(self.phases)}

        def target(name):
            return name if isinstance(name, int) else index[name]

        pi = np.full((len(self.phases), PI_SIZE), NOT_ARMED, dtype=np.int64)
        pf = np.zeros((len(self.phases), PF_SIZE))
        for k, p in enumerate(self.phases):
            pi[k, P_MODE], pi[k, P_CFG] = p.mode, p.cfg
            pi[k, P_FAILED_NEXT] = NOT_ARMED if p.failed_next is None else target(p.failed_next)
            for kind, nxt in p.events.items():
                pi[k, P_NEXT + kind] = target(nxt)
            pf[k] = (p.abs_time, p.wait, p.altitude, p.deploy_cda, p.tower_length, p.inflation, p.descent_rate,
                     p.device_cda, p.body_cda)
        return pi, pf

    def index(self, key: str) -> int:
        return next(k for k, p in enumerate(self.phases) if p.key == key)

    def event_name(self, kind: int, phase: int) -> str:
        p = self.phases[phase]
        return {LIFTOFF: "liftoff", TOWER_CLEAR: "tower_clear", TIME: p.time_event, APOGEE: "apogee",
                GROUND: "landed", ALTITUDE: p.trigger_event, CEILING: "altitude_limit", DESCENT: p.trigger_event,
                DEPLOY: p.deploy_name}[kind]


def descent_plan(recovery: Recovery, failed: bool = False, burnout_time: float = math.inf) -> list[tuple]:
    """The steps of the recovery (Table 5): ("fall_to", altitude, name) until a deployment altitude,
    ("until", flight time, name) until a time trigger (``burnout_time``: the motor's, for triggers
    after burnout), ("descend", rate, name) until falling faster than a rate (m/s), ("wait", seconds,
    name) for a deployment delay, ("deploy", Parachute). A failed
    deployment has no steps: ballistic to the ground."""
    steps = []
    for chute in () if failed else recovery.parachutes:
        if chute.deploy_altitude is not None:
            steps.append(("fall_to", chute.deploy_altitude, f"{chute.name}_trigger"))
        elif chute.descent_rate is not None:
            steps.append(("descend", chute.descent_rate, f"{chute.name}_trigger"))
        elif chute.trigger_time(burnout_time) is not None:
            steps.append(("until", chute.trigger_time(burnout_time), f"{chute.name}_trigger"))
        if chute.delay > 0:
            steps.append(("wait", chute.delay, f"{chute.name}_delay"))
        steps.append(("deploy", chute, chute.name))
    return steps


def add_body(program: Program, prefix: str, rocket: RocketConfiguration, cfg: int, tower_length: float = 0.0,
             until: tuple[str, float] | None = None, max_altitude: float = math.inf, on_pad: bool = False) -> str:
    """The phases of one body from its start to the ground, or to the staging ``until`` = (event name,
    time); returns the key of its first phase. A body ``on_pad`` starts on its tower (``tower_length``
    m, 0 for none: the pad alone); a stage starts in flight."""
    body = _Body(program, prefix, rocket, cfg, max_altitude)
    descent = body.descent()
    return body.start(body.climb(descent, until), tower_length, on_pad)


def add_commanded_canopies(program: Program, prefix: str, rocket: RocketConfiguration, cfg: int) -> dict[str, str]:
    """A phase under each of ``rocket``'s parachutes, entered only when a flight computer commands it
    (rocket_sim.flight.stepper): opened on entry, to the ground. One opened on the way up logs the
    apogee under it (and falls on in a twin of it that opens nothing). Returns {parachute name: phase key}."""
    body, keys = _Body(program, prefix, rocket, cfg, math.inf), {}
    for chute in rocket.recovery.parachutes:
        key = f"{prefix}commanded:{chute.name}"
        falling = program.add(Phase(chute.name, CHUTE, cfg, {GROUND: LANDED}, key=f"{key}:after_apogee"))
        keys[chute.name] = program.add(Phase(chute.name, CHUTE, cfg, {GROUND: LANDED, APOGEE: falling},
                                             deploy_cda=chute.c_d * chute.area, deploy_name=chute.name,
                                             inflation=chute.inflation, body_cda=body.body_cda(chute), key=key))
    return keys


class _Body:
    """The phases of one body (configuration ``cfg`` of ``rocket``), added to ``program`` under keys
    that begin with ``prefix``."""

    def __init__(self, program, prefix, rocket, cfg, max_altitude):
        self.program, self.prefix, self.rocket, self.cfg = program, prefix, rocket, cfg
        self.ceiling = {CEILING: FAILED} if math.isfinite(max_altitude) else {}
        self.windows = [(d, *d.window(rocket.burnout_time)) for d in rocket.drag_devices if not d.commanded]

    def key(self, name):
        return f"{self.prefix}{name}"

    def descent(self):
        """Adds the descent: under each parachute in turn, or ballistic (six degrees of freedom) if the
        deployment failed. Returns its phases, each with the parachute opened on entering it (or None)."""
        self.program.add(Phase("ballistic", FREE, self.cfg, {GROUND: LANDED}, key=self.key("ballistic")))
        descent = []
        mode, name, deploy = FREE, "ballistic", None
        for kind, value, event in descent_plan(self.rocket.recovery, burnout_time=self.rocket.burnout_time):
            if kind == "deploy":
                mode, name, deploy = CHUTE, value.name, value
                continue
            phase = Phase(name, mode, self.cfg, {GROUND: LANDED}, key=self.key(f"descent{len(descent)}"))
            if kind == "fall_to":
                phase.events[ALTITUDE], phase.altitude, phase.trigger_event = None, value, event
            elif kind == "until":
                phase.events[TIME], phase.abs_time, phase.time_event = None, value, event
            elif kind == "descend":
                phase.events[DESCENT], phase.descent_rate, phase.trigger_event = None, value, event
            else:
                phase.events[TIME], phase.wait, phase.time_event = None, value, event
            descent.append((phase, deploy))
            deploy = None
        descent.append((Phase(name, mode, self.cfg, {GROUND: LANDED}, key=self.key(f"descent{len(descent)}")),
                        deploy))
        for k, (phase, chute) in enumerate(descent):
            if chute is not None:
                phase.deploy_cda, phase.deploy_name = chute.c_d * chute.area, chute.name
                phase.inflation, phase.body_cda = chute.inflation, self.body_cda(chute)
            for kind in (ALTITUDE, TIME, DESCENT):
                if kind in phase.events:
                    phase.events[kind] = descent[k + 1][0].key
            self.program.add(phase)
        return descent

    def climb(self, descent, until):
        """Adds the climb, split at ignition, burnout, the drag devices and the staging ``until`` so that
        no step straddles a discontinuity, and at a time-triggered first deployment, which may come
        before apogee. Returns the key of its first phase."""
        rocket = self.rocket
        stops = [("ignition", rocket.ignition_time, None), ("burnout", rocket.burnout_time, None)]
        for device, opens, closes in self.windows:
            stops += [(f"{device.name}_open", opens, None)] + ([(f"{device.name}_close", closes, None)]
                                                               if math.isfinite(closes) else [])
        opening = None if until else self.opening_on_the_way_up(descent)
        stops = sorted(stops + ([opening] if opening else []), key=lambda stop: stop[1])
        stops = [s for s in stops if until is None or s[1] < until[1]] + ([(*until, HANDOFF)] if until else [])
        # A stage may separate after the apogee (a recovery separation: OpenRocket's TARC designs part at
        # the ejection charge): the complete rocket falls on to it.
        apogee = self.falling_to(until) if until else descent[0][0].key
        failed_next = None if until else self.key("ballistic")
        climb, since = [], -math.inf
        for k, (event, t_stop, target) in enumerate(stops):
            powered = rocket.ignition_time <= since < rocket.burnout_time or event == "burnout"
            climb.append(Phase("powered" if powered else "coast", FREE, self.cfg,
                               {TIME: target, APOGEE: apogee, **self.ceiling}, abs_time=t_stop, time_event=event,
                               failed_next=failed_next, key=self.key(f"climb{k}"),
                               device_cda=self.devices_open(since, t_stop)))
            since = t_stop
            if target is not None:
                break  # the parachute has opened: the climb goes on under it
        if until is None and opening is None:
            climb.append(Phase("coast", FREE, self.cfg, {APOGEE: apogee, **self.ceiling}, failed_next=failed_next,
                               key=self.key(f"climb{len(climb)}"), device_cda=self.devices_open(since, math.inf)))
        for k, phase in enumerate(climb):
            if TIME in phase.events and phase.events[TIME] is None:
                phase.events[TIME] = climb[k + 1].key
            self.program.add(phase)
        return climb[0].key

    def falling_to(self, until):
        """Adds the complete rocket's fall from its apogee to the staging ``until`` (or the ground)."""
        event, t_stop = until
        return self.program.add(Phase("coast", FREE, self.cfg, {TIME: HANDOFF, GROUND: LANDED, **self.ceiling},
                                      abs_time=t_stop, time_event=event, key=self.key("falling")))

    def start(self, first, tower_length, on_pad):
        """Adds the tower or the pad before the climb's ``first`` phase, if the body starts on one; returns
        the key of the body's first phase."""
        if tower_length > 0:
            return self.program.add(Phase("tower", RAIL, self.cfg, {LIFTOFF: first, TOWER_CLEAR: first},
                                          tower_length=tower_length, key=self.key("tower")))  # liftoff: recorded
        if on_pad:
            # No tower: the pad holds the rocket until the thrust lifts it, then it flies free.
            return self.program.add(Phase("pad", RAIL, self.cfg, {LIFTOFF: first}, key=self.key("pad")))
        return first

    def body_cda(self, chute):
        """The airframe's drag area (m^2) under ``chute``: the description's, or the hanging airframe's."""
        return hanging_drag_area(self.rocket.geometry.a_rb) if chute.body_cda is None else chute.body_cda

    def devices_open(self, start, end):
        """The drag area (m^2) of the devices open over the climb's stretch from ``start`` to ``end`` (s)."""
        return sum(device.cda for device, opens, closes in self.windows if opens <= start and end <= closes)

    def opening_on_the_way_up(self, descent):
        """For a first parachute opened at a flight time: the climb's stop there, (event name, time, the
        phase opening it). That phase (a failed parachute leaves the rocket coasting instead) logs the
        apogee under the parachute and goes on as the descent's phase under it would; a relative delay of
        the next parachute counts from the opening."""
        chutes = self.rocket.recovery.parachutes
        when = chutes[0].trigger_time(self.rocket.burnout_time) if chutes else None
        if when is None:
            return None
        first = chutes[0]
        at = when + first.delay
        under = next(phase for phase, chute in descent if chute is first)
        deadline = dict(abs_time=at + under.wait if TIME in under.events and not math.isfinite(under.abs_time)
                        else under.abs_time, time_event=under.time_event)
        after_apogee = self.program.add(Phase(under.name, CHUTE, self.cfg, dict(under.events),
                                              altitude=under.altitude, descent_rate=under.descent_rate,
                                              trigger_event=under.trigger_event, key=f"{under.key}:after_apogee",
                                              **deadline))
        # The next parachute's altitude and descent-rate triggers are for the way down: armed after the apogee.
        rising = {k: v for k, v in under.events.items() if k not in (ALTITUDE, DESCENT)}
        unopened = self.program.add(Phase("coast", FREE, self.cfg, {APOGEE: self.key("ballistic"), **self.ceiling},
                                          key=f"{under.key}:failed"))
        opened = self.program.add(Phase(under.name, CHUTE, self.cfg, {**rising, APOGEE: after_apogee, **self.ceiling},
                                        deploy_cda=first.c_d * first.area, deploy_name=first.name,
                                        inflation=first.inflation, body_cda=self.body_cda(first), descent_rate=under.descent_rate,
                                        failed_next=unopened, key=f"{under.key}:rising", **deadline))
        return (first.name + ("_delay" if first.delay > 0 else "_trigger")), at, opened
