"""Sensors as a flight computer sees them: each at its own rate with its own errors, read from the true
state of a flight flown one control period at a time (rocket_sim.flight.stepper).

- Barometer: white noise, a first-order lag (the port and the sensor's filter), the static port's
  error with the flow (a pressure coefficient times the dynamic pressure: the error grows with Mach
  squared, and is what fires an altimeter early near Mach 1), quantisation.
- Accelerometer and gyro (an IMU on the body axes): white noise of a noise density (the standard
  deviation at a sample rate r is density * sqrt(r / 2), the Nyquist band), a bias drawn once a flight,
  saturation at the range, quantisation.
- GNSS: a fix of noisy ENU position at its rate, published ``latency`` s after the time it is of, none
  while the specific force exceeds ``max_acceleration`` (the receiver's tracking loops lose lock) and
  for ``reacquire_s`` after.
- Magnetometer (optional): the site's field on the body axes, with noise.

A sensor samples at the first control tick at or after each of its periods (a rate that divides the
tick rate has no jitter). Every draw comes from generators seeded by (seed, sensor), so a flight and
its readings repeat exactly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rocket_sim.core import quaternion as quat
from rocket_sim.core.constants import G0
from rocket_sim.flight.telemetry import Sample


@dataclass(frozen=True)
class Barometer:
    rate_hz: float = 50.0
    noise_pa: float = 2.5
    resolution_pa: float = 1.2
    lag_s: float = 0.02
    static_error: float = 0.0
    """The static ports' pressure coefficient: the reading is off by this times the dynamic pressure."""


@dataclass(frozen=True)
class Imu:
    rate_hz: float = 100.0
    accel_noise_density: float = 1.7e-3
    """(m/s^2)/sqrt(Hz)."""
    accel_bias: float = 0.05
    """m/s^2: each axis's bias, drawn once a flight from N(0, this^2)."""
    accel_range: float = 24.0 * G0
    accel_resolution: float = 0.0
    gyro_noise_density: float = 2.4e-4
    """(rad/s)/sqrt(Hz)."""
    gyro_bias: float = 1e-3
    gyro_range: float = math.radians(2000.0)
    gyro_resolution: float = 0.0


@dataclass(frozen=True)
class Gnss:
    rate_hz: float = 10.0
    horizontal_sd: float = 2.5
    vertical_sd: float = 5.0
    latency_s: float = 0.1
    max_acceleration: float = 4.0 * G0
    reacquire_s: float = 1.0


@dataclass(frozen=True)
class Magnetometer:
    rate_hz: float = 50.0
    field_enu: tuple = (0.0, 2.2e-5, -4.2e-5)
    """T: the site's field, east, north, up."""
    noise_t: float = 3e-7


@dataclass(frozen=True)
class SensorSuite:
    barometer: Barometer | None = field(default_factory=Barometer)
    imu: Imu | None = field(default_factory=Imu)
    gnss: Gnss | None = field(default_factory=Gnss)
    magnetometer: Magnetometer | None = None


@dataclass
class Reading:
    """What one sensor reports: ``kind`` (pressure, imu, fix, magnetic), the time it is of (``t``),
    the time it is published (``t_out``), its value (Pa; (specific force (3,), angular rate (3,)) body
    axes; ENU position (3,) m; field (3,) T body axes) and the true value beside it."""
    kind: str
    t: float
    t_out: float
    value: object
    truth: object


def quantised(value: float | np.ndarray, step: float) -> float | np.ndarray:
    """``value`` on a grid of ``step`` (0: as it is)."""
    return value if step <= 0 else np.round(np.asarray(value) / step) * step


class SensorModel:
    """The readings of ``suite`` along one flight: ``read(sample)`` at each control tick."""

    def __init__(self, suite: SensorSuite, seed: int = 0):
        self.suite = suite
        self.rng = {name: np.random.default_rng([seed, k]) for k, name in enumerate(("barometer", "imu", "gnss", "mag"))}
        imu = suite.imu
        self.bias = (np.zeros(6) if imu is None else np.concatenate(
            [self.rng["imu"].normal(0.0, imu.accel_bias, 3), self.rng["imu"].normal(0.0, imu.gyro_bias, 3)]))
        self.due = {name: -math.inf for name in ("barometer", "imu", "gnss", "mag")}
        self.filtered: float | None = None
        self.last_t: float | None = None
        self.lock_from = -math.inf
        self.latent: list[Reading] = []

    def _is_due(self, name: str, rate: float, t: float) -> bool:
        if t < self.due[name] - 1e-9:
            return False
        period = 1.0 / rate
        self.due[name] = (math.floor(t / period + 1e-9) + 1) * period
        return True

    def read(self, sample: Sample) -> list[Reading]:
        """The readings published at ``sample.t`` (the barometer's lag advances at every call)."""
        t, s = sample.t, self.suite
        out = []
        if s.barometer is not None:
            out += self._barometer(s.barometer, sample)
        if s.imu is not None and self._is_due("imu", s.imu.rate_hz, t):
            out.append(self._imu(s.imu, sample))
        if s.gnss is not None:
            self._gnss(s.gnss, sample)
        if s.magnetometer is not None and self._is_due("mag", s.magnetometer.rate_hz, t):
            out.append(self._magnetometer(s.magnetometer, sample))
        out += [r for r in self.latent if r.t_out <= t + 1e-9]
        self.latent = [r for r in self.latent if r.t_out > t + 1e-9]
        self.last_t = t
        return out

    def _barometer(self, b: Barometer, sample: Sample) -> list[Reading]:
        port = sample.pressure + b.static_error * sample.dynamic_pressure
        if self.filtered is None or b.lag_s <= 0:
            self.filtered = port
        else:
            self.filtered += (1.0 - math.exp(-(sample.t - self.last_t) / b.lag_s)) * (port - self.filtered)
        if not self._is_due("barometer", b.rate_hz, sample.t):
            return []
        value = float(quantised(self.filtered + self.rng["barometer"].normal(0.0, b.noise_pa), b.resolution_pa))
        return [Reading("pressure", sample.t, sample.t, value, sample.pressure)]

    def _imu(self, m: Imu, sample: Sample) -> Reading:
        band = math.sqrt(m.rate_hz / 2.0)
        noise = self.rng["imu"].normal(0.0, 1.0, 6) * np.repeat([m.accel_noise_density * band,
                                                                  m.gyro_noise_density * band], 3)
        truth = np.concatenate([sample.specific_force_body, sample.omega_body])
        raw = truth + self.bias + noise
        accel = quantised(np.clip(raw[:3], -m.accel_range, m.accel_range), m.accel_resolution)
        gyro = quantised(np.clip(raw[3:], -m.gyro_range, m.gyro_range), m.gyro_resolution)
        return Reading("imu", sample.t, sample.t, (np.asarray(accel), np.asarray(gyro)), (truth[:3], truth[3:]))

    def _gnss(self, g: Gnss, sample: Sample) -> None:
        if float(np.linalg.norm(sample.specific_force_body)) > g.max_acceleration:
            self.lock_from = sample.t + g.reacquire_s
        if not self._is_due("gnss", g.rate_hz, sample.t) or sample.t < self.lock_from:
            return
        sd = np.array([g.horizontal_sd, g.horizontal_sd, g.vertical_sd])
        value = sample.position + self.rng["gnss"].normal(0.0, 1.0, 3) * sd
        self.latent.append(Reading("fix", sample.t, sample.t + g.latency_s, value, sample.position.copy()))

    def _magnetometer(self, m: Magnetometer, sample: Sample) -> Reading:
        r = quat.rotation_matrix(*sample.quaternion.tolist())
        truth = np.array(quat.rotate_inverse(r, *m.field_enu))
        value = truth + self.rng["mag"].normal(0.0, m.noise_t, 3)
        return Reading("magnetic", sample.t, sample.t, value, truth)
