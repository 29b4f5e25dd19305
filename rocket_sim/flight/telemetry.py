"""Telemetry of a flown flight at a fixed rate: what an avionics bay would report.

Between accepted steps the state is the cubic Hermite interpolant of the step (its states and their
derivatives), and every output is recomputed from the model at that state, so a 100 Hz stream is as
accurate as the integration rather than a polyline through its steps. Under a parachute the rocket's
attitude is not modelled: the body is taken to hang vertically (identity orientation, no rotation).
Before ignition (``pad_time``) the rocket stands still on the pad in its launch attitude, and the
accelerometer reads the reaction to gravity, R^T (0, 0, g): +g along the roll axis on a vertical tower.
"""
from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from rocket_sim.core import quaternion as quat
from rocket_sim.core.parachute_model import ParachuteModel
from rocket_sim.core.rocket_model import RocketModel, attitude
from rocket_sim.flight.result import FlightResult

UPRIGHT = np.array([1.0, 0.0, 0.0, 0.0])
MAX_RATE_HZ = 1000.0
"""The highest telemetry rate offered (flight_sim's publish_rate, fly --bag --rate): faster than avionics
log, and a full flight at it is already 170,000 samples per topic."""


@dataclass
class Sample:
    """One telemetry sample (SI, world ENU unless said otherwise)."""
    t: float
    body: str
    phase: str
    position: np.ndarray
    velocity: np.ndarray
    quaternion: np.ndarray
    """[s, x, y, z], body to world."""
    omega_body: np.ndarray
    specific_force_body: np.ndarray
    """Accelerometer reading at its body position, m/s^2, body axes."""
    pressure: float
    """Static pressure, Pa."""
    mach: float = 0.0
    dynamic_pressure: float = 0.0
    """Pa, of the flow past the body (its speed through the air)."""


def hermite(y0: np.ndarray, f0: np.ndarray, y1: np.ndarray, f1: np.ndarray, h: float, s: float | np.ndarray) -> np.ndarray:
    """The cubic Hermite interpolant of a step of size h from (y0, f0) to (y1, f1), at the fraction s of
    the step: a state between accepted steps from their states and derivatives."""
    return ((2 * s**3 - 3 * s**2 + 1) * y0 + (s**3 - 2 * s**2 + s) * h * f0
            + (-2 * s**3 + 3 * s**2) * y1 + (s**3 - s**2) * h * f1)


def _segment_samples(segment, times, body):
    model, sol = segment.model, segment.solution
    derivatives = [np.asarray(model(t, y), dtype=float) for t, y in zip(sol.t, sol.y)]
    for t in times:
        k = int(np.clip(np.searchsorted(sol.t, t, side="right") - 1, 0, sol.t.size - 2)) if sol.t.size > 1 else 0
        h = sol.t[k + 1] - sol.t[k] if sol.t.size > 1 else 0.0
        if h > 0:
            y = hermite(sol.y[k], derivatives[k], sol.y[k + 1], derivatives[k + 1], h, (t - sol.t[k]) / h)
        else:
            y = sol.y[k]
        yield state_sample(model, t, y, body, segment.phase)


def state_sample(model: RocketModel | ParachuteModel, t: float, y: np.ndarray, body: str, phase: str) -> Sample:
    """The Sample of state ``y`` at time ``t`` (s) under ``model``: a RocketModel's full state, or a
    ParachuteModel's (position, momentum)."""
    z = float(y[2])
    rho, temperature, pressure, *wind = model.atmosphere(z)
    if isinstance(model, RocketModel):
        y = model.normalise(y)
        f = model.forces(t, y)
        accel = np.array(model.accelerometer(t, y, f))
        return Sample(t, body, phase, y[0:3].copy(), np.array(f.velocity), attitude(y), np.array(f.omega_body), accel,
                      float(pressure), f.mach, f.dynamic_pressure)
    d = np.asarray(model(t, y))
    g = model.gravity(z + model.atmosphere.site_altitude)
    specific = d[3:6] / model.mass + np.array([0.0, 0.0, g])
    airspeed = float(np.linalg.norm(y[3:6] / model.mass - np.asarray(wind, float)))
    return Sample(t, body, phase, y[0:3].copy(), y[3:6] / model.mass, UPRIGHT.copy(), np.zeros(3), specific,
                  float(pressure), airspeed / float(model.atmosphere.speed_of_sound(temperature)),
                  0.5 * float(rho) * airspeed**2)


def pad_samples(first: Sample, times: np.ndarray | list[float], gravity: float) -> Iterator[Sample]:
    """``first`` (a Sample of the rocket on its pad) at each of ``times``, at rest: the accelerometer reads
    the reaction to gravity."""
    r = quat.rotation_matrix(*first.quaternion.tolist())
    at_rest = np.array(quat.rotate_inverse(r, 0.0, 0.0, gravity))
    for t in times:
        yield Sample(float(t), first.body, "pad", first.position.copy(), np.zeros(3), first.quaternion.copy(),
                     np.zeros(3), at_rest.copy(), first.pressure)


def sample(result: FlightResult, rate_hz: float, body: str | None = None, pad_time: float = 0.0) -> Iterator[Sample]:
    """Samples of one body of a FlightResult every 1/rate_hz seconds from its first to its last time,
    preceded by ``pad_time`` seconds at rest on the pad (negative times, ignition at t = 0)."""
    if not rate_hz > 0:
        raise ValueError(f"telemetry rate must be positive, got {rate_hz}")
    name = body or result.main
    segments = result.bodies[name].segments
    t_start, t_end = segments[0].solution.t[0], segments[-1].solution.t[-1]
    if pad_time > 0:
        first = next(_segment_samples(segments[0], [t_start], name))
        model = segments[0].model
        g = model.gravity(float(first.position[2]) + model.atmosphere.site_altitude)
        yield from pad_samples(first, t_start - pad_time + np.arange(0.0, pad_time, 1.0 / rate_hz), g)
    times = np.arange(t_start, t_end, 1.0 / rate_hz)
    times = np.append(times, t_end) if times.size == 0 or times[-1] < t_end else times
    for i, seg in enumerate(segments):
        lo, hi = seg.solution.t[0], seg.solution.t[-1]
        last = i == len(segments) - 1
        mine = times[(times >= lo) & ((times <= hi) if last else (times < hi))]
        yield from _segment_samples(seg, mine, name)
