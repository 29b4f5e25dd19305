"""Where will it land: a Monte Carlo forward from the state the telemetry shows (rocket_sim.stochastic.tracking).

Each prediction flies the rest of the flight from draws of the estimated position and velocity (their
covariance, so a gap in the telemetry widens it), with the description's remaining program: the
motor still burning, the canopies not yet open and their triggers, the parameter uncertainty (the
launch angles left out: the rail is behind it) and the wind model around the forecast. Under a canopy
the drift measured so far (the wind at the heights already passed, w = v + (v_z / g) dv/dt as in
rocket_sim.analysis.fleet_wind) conditions the wind model, so the heights still below move with their
correlation to it. Which canopies are open is the plan's unless the descent rate says otherwise for
SETTLE_S (a main opened early, a drogue or main that did not open): then what the data show is flown.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from rocket_sim.core import quaternion as quat
from rocket_sim.core.atmosphere import Atmosphere, Profile
from rocket_sim.core.constants import G0
from rocket_sim.core.rocket import FlightConfig, InitialState, Parachute, Recovery
from rocket_sim.flight.scenarios import fly
from rocket_sim.stochastic import montecarlo as mc
from rocket_sim.stochastic.sampling import forecast_wind
from rocket_sim.stochastic.statistics import LandingAccumulator
from rocket_sim.stochastic.tracking import DESCENT, LANDED, Estimate
from rocket_sim.stochastic.wind_model import WindModel

N_ASCENT, N_DESCENT = 200, 100
"""Flights a prediction flies before and after the apogee: a six-degree-of-freedom climb costs about
ten times a descent under a canopy, and a climb's landing spreads wider."""
SETTLE_S = 8.0
"""s after the apogee (and after a change of canopy) before the descent rate is read as a canopy's."""
BALLISTIC = 1.6
"""A descent this many times the first canopy's rate is a fall without one."""
WIND_BIN_M = 200.0
WIND_MODEL_ERROR = 1.0
"""m/s: a drift reading's error beside the filter's (a canopy's swing, the response-time correction)."""
AIR_START_LEFT_OUT = ("tower_elevation", "tower_azimuth")


@dataclass
class Prediction:
    """One prediction: ``time`` s since launch of the telemetry it used; landings (n, 2) m east/north
    of the pad; ``summary`` as the Monte Carlo's (mean, covariance, ellipses); the vacuum ballistic
    impact point of the estimate's mean for comparison; what it assumed (``notes``)."""
    time: float
    phase: str
    canopies: int
    points: np.ndarray
    summary: dict
    impact_point: np.ndarray
    notes: list = field(default_factory=list)
    cost_s: float = 0.0


def impact_point(position: np.ndarray, velocity: np.ndarray, g: float = G0) -> np.ndarray:
    """(east, north) m where a body at ``position`` moving at ``velocity`` would hit the pad's level
    in a vacuum: what a GNSS receiver's instantaneous impact point gives."""
    z, vz = max(float(position[2]), 0.0), float(velocity[2])
    t = (vz + math.sqrt(vz * vz + 2.0 * g * z)) / g
    return np.asarray(position[:2], float) + t * np.asarray(velocity[:2], float)


STEADY_ACCELERATION = 0.5
"""m/s^2: a descent decelerating less than this is at its canopy's rate (not opening, not falling free)."""


class Canopies:
    """The nominal flight's steady descent rate under each canopy against altitude (held at its ends
    beyond the heights it fell through), and the count of canopies a descent rate shows open."""

    def __init__(self, config: FlightConfig, result):
        self.names = [c.name for c in config.rocket.recovery.parachutes]
        history, phases = result.bodies["rocket"].history()
        z, vz, az = history[:, 3], history[:, 6], history[:, 21]
        self.rates = []
        for name in self.names:
            rows = np.array([p == name for p in phases]) & (vz < 0) & (np.abs(az) < STEADY_ACCELERATION)
            order = np.argsort(z[rows])
            self.rates.append((z[rows][order], -vz[rows][order]) if rows.any() else None)

    def rate(self, k: int, altitude: float) -> float:
        """m/s under canopy k (0-based) at ``altitude`` m above the pad, as the nominal flight fell."""
        table = self.rates[k]
        return math.nan if table is None else float(np.interp(altitude, *table))

    def shown(self, altitude: float, rate: float) -> int | None:
        """How many canopies the descent ``rate`` (m/s) at ``altitude`` says are open: the one whose
        nominal rate is nearest in ratio, 0 for a fall faster than BALLISTIC times the first's; None
        when it says nothing (not falling: on the ground, or at the top)."""
        rates = [self.rate(k, altitude) for k in range(len(self.names))]
        if rate < 1.0:
            return None
        if not rates or not math.isfinite(rates[0]) or rate > BALLISTIC * rates[0]:
            return 0
        ratios = [abs(math.log(rate / r)) if math.isfinite(r) and r > 0 else math.inf for r in rates]
        return int(np.argmin(ratios)) + 1


def planned_open(chute: Parachute, altitude: float, t: float, burnout_time: float) -> bool:
    """Whether the plan has ``chute`` open on the way down at ``altitude`` (m) and flight time ``t`` (s),
    its predecessors open (a descent-rate trigger is taken as fired)."""
    due = chute.trigger_time(burnout_time)
    return (chute.at_apogee or chute.descent_rate is not None
            or (chute.deploy_altitude is not None and altitude <= chute.deploy_altitude) or (due is not None and t >= due))


def remaining_recovery(recovery: Recovery, open_count: int, altitude: float, t: float,
                       burnout_time: float) -> tuple[Recovery, list[str]]:
    """The recovery still to come once ``open_count`` canopies are open at ``altitude`` (m) and flight
    time ``t`` (s): the one open now (opening on entry, already inflated, no failure to draw), then
    each later one whose trigger is still ahead; one whose trigger has passed did not open (a note)."""
    chutes, notes = list(recovery.parachutes), []
    kept = [replace(chutes[open_count - 1], deploy_altitude=None, deploy_time=None, after_burnout=None,
                    descent_rate=None, delay=0.0, inflation=0.0)] if open_count else []
    for chute in chutes[open_count:]:
        if planned_open(chute, altitude, t, burnout_time) and chute.descent_rate is None:
            notes.append(f"{chute.name} should have opened by now and has not: flown without it")
        else:
            kept.append(chute)
    return Recovery(tuple(kept), 0.0 if open_count else recovery.failure_probability), notes


@dataclass
class WindReadings:
    """The wind measured by the drift under a canopy, binned by height (m above the pad)."""
    sums: dict = field(default_factory=dict)

    def add(self, estimate: Estimate) -> None:
        x, P = estimate.x, estimate.P
        sink = -x[5]
        if estimate.phase != DESCENT or sink <= 1.0 or abs(x[8]) > 2.0:
            return
        tau = sink / G0
        wind = x[3:5] + tau * x[6:8]
        var = np.diag(P)[3:5] + tau * tau * np.diag(P)[6:8] + WIND_MODEL_ERROR**2
        b = int(round(x[2] / WIND_BIN_M))
        n, s, v = self.sums.get(b, (0, np.zeros(2), np.zeros(2)))
        self.sums[b] = (n + 1, s + wind, v + var)

    def conditioned(self, model: WindModel, forecast: Profile | None, site_altitude: float) -> WindModel:
        """``model`` given the readings: each bin's mean against the forecast there (its variance the
        readings' mean variance: consecutive readings of one filter are not independent)."""
        if not self.sums:
            return model
        bins = sorted(self.sums)
        heights = np.array([b * WIND_BIN_M for b in bins])
        wind = np.array([self.sums[b][1] / self.sums[b][0] for b in bins])
        var = np.array([self.sums[b][2] / self.sums[b][0] for b in bins])
        base = forecast_wind(forecast, heights + site_altitude)[:, :2]
        return model.conditioned(heights, {"east": wind[:, 0] - base[:, 0], "north": wind[:, 1] - base[:, 1]},
                                 var.mean(axis=1))


class LivePredictor:
    """Predictions for one rocket description in one forecast (``forecast``: a Profile or None) with a
    wind model and the parameter ``sigmas``/``means`` (rocket_sim.stochastic.uncertainty)."""

    def __init__(self, config: FlightConfig, forecast=None, wind_model: WindModel | None = None,
                 sigmas: dict | None = None, means: dict | None = None, seed: int = 1,
                 n_ascent: int = N_ASCENT, n_descent: int = N_DESCENT):
        self.config = mc.with_tolerance(config, mc.MC_TOLERANCE)
        self.forecast, self.wind_model, self.seed = forecast, wind_model, seed
        self.sigmas, self.means = dict(sigmas or {}), dict(means or {})
        self.n_ascent, self.n_descent = n_ascent, n_descent
        nominal = fly(self.config, Atmosphere(config.site.altitude, forecast), values=self.means or None)
        body = nominal.bodies["rocket"]
        self.liftoff = body.event("liftoff").t
        self.burnout = body.event("burnout").t - self.liftoff if body.event("burnout") else 0.0
        self.canopies = Canopies(self.config, nominal)
        self.wind = WindReadings()
        self._preflight: Prediction | None = None

    def preflight(self) -> Prediction:
        """The prediction from the pad (the Monte Carlo of the description as it stands), made once."""
        if self._preflight is None:
            spec = mc.MonteCarloSpec(self.config, self.n_ascent, self.seed, self.sigmas, self.forecast, self.wind_model,
                                     means=self.means)
            self._preflight = self._run(spec, 0.0, "pad", 0, np.zeros(3), np.zeros(3), [])
        return self._preflight

    def open_count(self, estimate: Estimate) -> tuple[int, list[str]]:
        """Canopies open: the plan's (the nominal flight's phase at this height), or the data's where
        the descent rate has shown another count SETTLE_S after the apogee."""
        if estimate.phase not in (DESCENT, LANDED):
            return 0, []
        z, sink = float(estimate.x[2]), float(-estimate.x[5])
        t = estimate.time + self.liftoff
        planned = 0
        for chute in self.config.rocket.recovery.parachutes:
            if not planned_open(chute, z, t, self.burnout + self.liftoff):
                break
            planned += 1
        if estimate.time - estimate.apogee_time < SETTLE_S:
            return planned, []
        shown = self.canopies.shown(z, sink)
        if shown is None or shown == planned:
            return planned, []
        names = ["no canopy"] + self.canopies.names
        return shown, [f"the descent at {sink:.1f} m/s and {z:.0f} m is {names[shown]}'s where the plan has "
                       f"{names[planned]}: flown as the data show"]

    def predict(self, estimate: Estimate) -> Prediction:
        """The landing predicted from ``estimate`` (the preflight one before a launch)."""
        if not estimate.launched:
            return self.preflight()
        self.wind.add(estimate)
        opened, notes = self.open_count(estimate)
        t = estimate.time + self.liftoff
        position, velocity = estimate.x[0:3].copy(), estimate.x[3:6].copy()
        position[2] = max(position[2], 0.1)
        config = replace(self.config, initial=InitialState(time=t, position=tuple(position), velocity=tuple(velocity)))
        if opened:
            recovery, more = remaining_recovery(config.rocket.recovery, opened, position[2], t,
                                                self.burnout + self.liftoff)
            config = replace(config, rocket=replace(config.rocket, recovery=recovery))
            notes += more
        n = self.n_descent if estimate.phase in (DESCENT, LANDED) else self.n_ascent
        rng = np.random.default_rng([self.seed, int(round(abs(estimate.time) * 1000))])
        starts = self._starts(rng, t, estimate, n)
        wind_model = self.wind_model
        if wind_model is not None and estimate.phase == DESCENT:
            wind_model = self.wind.conditioned(wind_model, self.forecast, self.config.site.altitude)
        sigmas = {k: (0.0 if k in AIR_START_LEFT_OUT else v) for k, v in self.sigmas.items()}
        spec = mc.MonteCarloSpec(config, n, self.seed, sigmas, self.forecast, wind_model, means=self.means,
                                 starts=starts)
        return self._run(spec, estimate.time, estimate.phase, opened, position, velocity, notes)

    def _starts(self, rng: np.random.Generator, t: float, estimate: Estimate, n: int) -> np.ndarray:
        """(n, 14) air starts: position and velocity drawn from the estimate, the roll axis along the
        drawn velocity (a stable rocket flies nearly so), at rest in rotation."""
        draws = rng.multivariate_normal(estimate.x[:6], estimate.P[:6, :6], size=n, method="eigh")
        draws[:, 2] = np.maximum(draws[:, 2], 0.1)
        rows = np.zeros((n, 14))
        rows[:, 0] = t
        rows[:, 1:4], rows[:, 8:11] = draws[:, :3], draws[:, 3:6]
        for i, v in enumerate(draws[:, 3:6]):
            speed = float(np.linalg.norm(v))
            axis = v / speed if speed > 1e-6 else np.array([0.0, 0.0, 1.0])
            if axis[2] < -0.999:  # straight down has no shortest rotation from the vertical
                axis = np.array([1e-3, 0.0, -1.0]) / math.sqrt(1.0 + 1e-6)
            rows[i, 4:8] = quat.from_vertical(*axis)
        return rows

    def _run(self, spec, since, phase, opened, position, velocity, notes) -> Prediction:
        start = time.perf_counter()
        outcome = mc.run_chunk(spec, range(spec.n))
        accumulator = LandingAccumulator(by_outcome=False)
        accumulator.add(outcome)
        landed = outcome["status"] == 0
        points = np.column_stack([outcome["landing_east_m"][landed], outcome["landing_north_m"][landed]])
        return Prediction(since, phase, opened, points, accumulator.summary(), impact_point(position, velocity),
                          notes, time.perf_counter() - start)
