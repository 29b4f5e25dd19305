"""A flight flown one control period at a time, obeying a flight computer's commands: software in the loop.

The same program and kernel as rocket_sim.flight.scenarios.fly (rocket_sim.flight.program.advance
carries the flight from one stretch to the next), with the two inputs a flight computer gives: a
parachute deployed by name, and the commanded drag devices' deployment fraction (air brakes), which
their actuator follows ``latency`` s after the command at most ``rate`` per second. With
``external_recovery`` the description's own triggers are off and only commands open parachutes; without
it they stay armed and a command opens a parachute sooner. Commands are taken at the start of the next
stretch: the control period is the resolution of a deployment's time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from rocket_sim.core.atmosphere import Air, Atmosphere
from rocket_sim.core.constants import gravity_model
from rocket_sim.core.parachute_model import ParachuteModel
from rocket_sim.core.rocket import FlightConfig
from rocket_sim.core.rocket_model import CHUTE, CHUTE_CDA, CHUTE_MASS, DEVICE_CDA, MODE, STATE_SIZE, RocketModel, kinematics
from rocket_sim.flight import program as prog
from rocket_sim.flight.blocks import Flight, check, pad_state
from rocket_sim.flight.phases import Program, add_body, add_commanded_canopies
from rocket_sim.flight.result import Body, FlightEvent
from rocket_sim.flight.telemetry import Sample, pad_samples, state_sample

LOG_ROWS = 16


@dataclass
class Actuator:
    """A commanded drag device's deployment: the fraction (0 closed, 1 open) it is at and is moving to."""
    cda: float
    rate: float
    latency: float
    fraction: float = 0.0
    target: float = 0.0
    pending: tuple = ()
    """(time s it takes effect, fraction) of the commands not yet acted on."""

    def command(self, t: float, fraction: float) -> None:
        self.pending = (*self.pending, (t + self.latency, min(max(fraction, 0.0), 1.0)))

    def move(self, t0: float, t1: float) -> float:
        """The fraction over [t0, t1] (s): the target of the last command due by t0, approached at the
        rate; held at its value at the stretch's middle (the stretch is one control period)."""
        due = [c for c in self.pending if c[0] <= t0]
        if due:
            self.target = due[-1][1]
            self.pending = tuple(c for c in self.pending if c[0] > t0)
        step = self.rate * (t1 - t0)
        middle = self.fraction + float(np.clip(self.target - self.fraction, -step / 2, step / 2))
        self.fraction += float(np.clip(self.target - self.fraction, -step, step))
        return middle


class Stepper:
    """One rocket's flight (a one-stage description from its pad) flown by ``advance`` to successive times.

    ``events``: the FlightEvents so far; ``t``, ``y``: the time (s) and kernel state now; ``landed``.
    """

    def __init__(self, config: FlightConfig, atmosphere: Atmosphere | Air | None = None,
                 external_recovery: bool = False, values: dict[str, float] | None = None):
        if config.stages is not None or config.initial is not None:
            raise ValueError(f"{config.source}: software in the loop flies a one-stage rocket from its pad")
        atmosphere = atmosphere or Atmosphere(config.site.altitude)
        gravity = gravity_model(config.gravity, config.site.altitude, config.site.latitude)
        self.air = atmosphere.air(gravity) if isinstance(atmosphere, Atmosphere) else atmosphere
        self.config, self.external = config, external_recovery
        rocket, self.program = config.rocket, Program()
        flown = replace(rocket, recovery=replace(rocket.recovery, parachutes=())) if external_recovery else rocket
        tower = config.tower.guided(rocket.geometry.x_rb)
        first = add_body(self.program, "", flown, 0, tower, max_altitude=config.integration.max_altitude, on_pad=True)
        if external_recovery:
            self.canopies = add_commanded_canopies(self.program, "", rocket, 0)
        else:
            self.canopies = {p.deploy_name: p.key for p in self.program.phases
                             if p.deploy_name and p.key.startswith("descent")}
        self.flight = Flight.pack([rocket], self.air, config.tower, values, config.frame_rotation())
        self.pi, self.pf = self.program.arrays()
        self.carry = np.zeros(prog.C_SIZE)
        self.carry[prog.C_PHASE] = self.program.index(first)
        self.cfg = self.flight.cfgs[0].copy()
        self.t, self.y = pad_state(self.flight)
        self.events: list[FlightEvent] = []
        self.open: list[str] = []
        self.landed = False
        self.actuators = {d.name: Actuator(d.cda, d.rate, d.latency) for d in rocket.drag_devices if d.commanded}
        self._logs = (np.zeros(LOG_ROWS, dtype=np.int64), np.zeros(LOG_ROWS, dtype=np.int64), np.zeros(LOG_ROWS),
                      np.zeros((LOG_ROWS, STATE_SIZE)))
        self._none = (np.zeros(0), np.zeros((0, STATE_SIZE)), np.zeros(0, dtype=np.int64))
        self._pad = state_sample(self._model(), self.t, self.y, "rocket", "pad")

    @property
    def launched(self) -> bool:
        return any(e.name == "liftoff" for e in self.events)

    @property
    def phase(self) -> str:
        return self.program.phases[int(self.carry[prog.C_PHASE])].name

    def deploy(self, name: str) -> str | None:
        """Open parachute ``name`` at the start of the next stretch; None, or why the command is refused."""
        if name not in self.canopies:
            known = ", ".join(self.canopies) or "none"
            return f"no parachute {name!r} (the description's: {known})"
        if self.landed:
            return "the rocket has landed"
        if not self.launched:
            return "before liftoff"
        if name in self.open:
            return f"{name} is already open"
        self.carry[prog.C_PHASE] = self.program.index(self.canopies[name])
        self.carry[prog.C_ENTERED] = 0.0
        return None

    def air_brakes(self, fraction: float, name: str | None = None) -> str | None:
        """Command the drag device ``name`` (the only commanded one by default) to ``fraction`` of its
        travel, taken now; None, or why the command is refused."""
        if not self.actuators:
            return "the description has no commanded drag device"
        if name is None and len(self.actuators) > 1:
            return f"name the device: {', '.join(self.actuators)}"
        actuator = self.actuators.get(name or next(iter(self.actuators)))
        if actuator is None:
            return f"no commanded drag device {name!r} (the description's: {', '.join(self.actuators)})"
        if not math.isfinite(fraction):
            return f"the deployment fraction must be a number, got {fraction}"
        actuator.command(self.t, fraction)
        return None

    def advance(self, t_end: float) -> list[FlightEvent]:
        """Fly to ``t_end`` s (or the landing); returns the events of the stretch."""
        if self.landed or t_end <= self.t:
            return []
        extra = sum(a.cda * a.move(self.t, t_end) for a in self.actuators.values())
        if self.carry[prog.C_ENTERED]:
            self.cfg[DEVICE_CDA] += extra - self.carry[prog.C_EXTRA_CDA]
        self.carry[prog.C_EXTRA_CDA] = extra
        integ = self.config.integration
        status, t, y, _, n_log, _, _ = prog.advance(
            self.pi, self.pf, self.carry, self.cfg, self.t, self.y, self.flight.cfgs, self.flight.floats,
            self.flight.headers, self.air.thermo, self.air.wind, False, self.flight.xi_cd, integ.rtol, integ.atol,
            integ.max_step, min(t_end, integ.max_time), integ.max_altitude, integ.max_steps, *self._none, *self._logs)
        self.t, self.y = t, y
        new = [self._event(*(log[k] for log in self._logs)) for k in range(min(n_log, LOG_ROWS))]
        self.events += new
        self.open += [e.name for e in new if e.name in self.canopies]
        if status == prog.S_LANDED:
            self.landed = True
        elif status != prog.S_TIME_LIMIT or t < t_end:
            check(status, Body("rocket"), y, integ, self.config.source)
        return new

    def _event(self, kind, p, t, y) -> FlightEvent:
        v, _ = kinematics(t, y, self.cfg, self.flight.floats, self.flight.headers)
        return FlightEvent(self.program.event_name(int(kind), int(p)), float(t), y[0:3].copy(), v, "rocket")

    def _model(self) -> RocketModel | ParachuteModel:
        if int(self.cfg[MODE]) == CHUTE:
            return ParachuteModel(self.cfg[CHUTE_MASS], self.cfg[CHUTE_CDA], self.air, cfg=self.cfg.copy())
        return RocketModel(self.config.rocket, self.air, rail=None, cfg=self.cfg.copy(),
                           tables=(self.flight.floats, self.flight.headers))

    def sample(self) -> Sample:
        """The true state now as telemetry: on the pad at rest until the liftoff."""
        if not self.launched:
            g = self.air.gravity(float(self._pad.position[2]) + self.air.site_altitude)
            return next(pad_samples(self._pad, [self.t], g))
        y = self.y[[0, 1, 2, 7, 8, 9]] if int(self.cfg[MODE]) == CHUTE else self.y
        return state_sample(self._model(), self.t, y, "rocket", self.phase)
