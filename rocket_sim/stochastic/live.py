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
from rocket_sim.flight.result import FlightResult
from rocket_sim.flight.scenarios import fly
from rocket_sim.stochastic import montecarlo as mc
from rocket_sim.stochastic.sampling import forecast_wind
from rocket_sim.stochastic.statistics import LandingAccumulator
from rocket_sim.stochastic.tracking import BOOST, DESCENT, LANDED, Estimate
from rocket_sim.stochastic.wind_model import WindModel

N_ASCENT, N_DESCENT = 200, 100
"""Flights a prediction flies before and after the apogee: a six-degree-of-freedom climb costs about
ten times a descent under a canopy, and a climb's landing spreads wider."""
SETTLE_S = 8.0
"""s after the apogee (and after a change of canopy) before the descent rate is read as a canopy's."""
BALLISTIC = 1.6
"""A descent this many times the first canopy's rate is a fall without one."""
DISTINCT = 1.5
"""Two canopies are told apart by the descent rate only where their rates differ by this factor."""
WIND_BIN_M = 200.0
WIND_MODEL_ERROR = 1.0
"""m/s: a drift reading's error beside the filter's (a canopy's swing, the response-time correction)."""
AIR_START_LEFT_OUT = ("tower_elevation", "tower_azimuth")
"""Left out of an air start's noise: the rail is behind it, and the velocity drawn sets the direction."""
DIRECTION_SPEED = 30.0
"""m/s: slower in the boost, the velocity does not yet show where the rail sent the rocket (the
launch angles' spread still counts): the preflight prediction stands."""
OBSERVED_CD_SIGMA = 0.05
"""The C_D factor's least spread once a steady descent has shown it: the filter's rate to about 2.5 %."""
MIN_DRAG_READINGS = 3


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
    """The wind measured by the drift under a canopy at its steady rate: w = v + tau dv/dt, tau = v_z / g
    (the drift's lag behind the wind, as rocket_sim.analysis.fleet_wind reads a track), dv/dt from
    the readings' own sequence; binned by height (m above the pad)."""
    readings: list = field(default_factory=list)
    """(t s, height m, v_e, v_n m/s, their variances (m/s)^2, tau s)."""

    def add(self, estimate: Estimate) -> None:
        """A reading from ``estimate``, one at a canopy's steady rate (LivePredictor.settled)."""
        x, P = estimate.x, estimate.P
        sink = -x[5]
        if sink <= 1.0:
            return
        if self.readings and estimate.time <= self.readings[-1][0]:
            return  # the same estimate again (a prediction from the last fix while the fixes are lost)
        self.readings.append((estimate.time, x[2], x[3], x[4], P[3, 3], P[4, 4], sink / G0))

    def conditioned(self, model: WindModel, forecast: Profile | None, site_altitude: float,
                    floor: float = 0.0) -> WindModel:
        """``model`` (its heights above ``site_altitude``, a floor's above the pad) given the readings:
        each bin's mean against the forecast there (its variance the readings' mean variance:
        consecutive readings of one filter are not independent)."""
        if not self.readings:
            return model
        t, z, ve, vn, var_e, var_n, tau = (np.array(c) for c in zip(*self.readings))
        slope = [np.gradient(v, t) if t.size > 1 else np.zeros(1) for v in (ve, vn)]
        wind = np.column_stack([ve + tau * slope[0], vn + tau * slope[1]])
        var = 0.5 * (var_e + var_n) + WIND_MODEL_ERROR**2
        bins = np.round(z / WIND_BIN_M).astype(int)
        kept = sorted(set(bins.tolist()))
        heights = np.array([b * WIND_BIN_M for b in kept]) - floor
        mean = np.array([wind[bins == b].mean(axis=0) for b in kept])
        spread = np.array([var[bins == b].mean() for b in kept])
        base = forecast_wind(forecast, heights + site_altitude)[:, :2]
        return model.conditioned(heights, {"east": mean[:, 0] - base[:, 0], "north": mean[:, 1] - base[:, 1]}, spread)


def raised(config: FlightConfig, floor: float) -> FlightConfig:
    """The description with its ground ``floor`` m above the pad: the site that much higher and the
    canopies' altitudes that much lower, so that a flight lands where it passes that height (the air
    and the wind, referenced to sea level, as they were)."""
    chutes = tuple(c if c.deploy_altitude is None else replace(c, deploy_altitude=max(c.deploy_altitude - floor, 0.0))
                   for c in config.rocket.recovery.parachutes)
    rocket = replace(config.rocket, recovery=replace(config.rocket.recovery, parachutes=chutes))
    return replace(config, site=replace(config.site, altitude=config.site.altitude + floor), rocket=rocket)


def crossing(result: FlightResult, floor: float) -> tuple[float, float] | None:
    """(east, north) m where a flight came down through ``floor`` m above the pad, None if it never rose above it."""
    history, _ = result.bodies["rocket"].history()
    z = history[:, 3]
    above = np.flatnonzero(z >= floor)
    if above.size == 0 or above[-1] + 1 >= z.size:
        return None
    k = above[-1]
    f = (z[k] - floor) / (z[k] - z[k + 1])
    return tuple(history[k, 1:3] + f * (history[k + 1, 1:3] - history[k, 1:3]))


class LivePredictor:
    """Predictions for one rocket description in one forecast (``forecast``: a Profile or None) with a
    wind model and the parameter ``sigmas``/``means`` (rocket_sim.stochastic.uncertainty). With a
    ``floor`` (m above the pad) every prediction is of where the rocket passes that height on its way
    down: a GNSS track that ends in the air is scored at its last fix's height."""

    def __init__(self, config: FlightConfig, forecast=None, wind_model: WindModel | None = None,
                 sigmas: dict | None = None, means: dict | None = None, seed: int = 1,
                 n_ascent: int = N_ASCENT, n_descent: int = N_DESCENT, floor: float = 0.0):
        if config.stages is not None or config.initial is not None:
            raise ValueError(f"{config.source}: live prediction is for a one-stage rocket flown from the pad")
        self.floor = floor
        self.config = mc.with_tolerance(config, mc.MC_TOLERANCE)
        self.air_config = raised(self.config, floor) if floor else self.config
        self.forecast, self.wind_model, self.seed = forecast, wind_model, seed
        self.sigmas, self.means = dict(sigmas or {}), dict(means or {})
        self.n_ascent: int = n_ascent
        self.n_descent: int = n_descent
        nominal = fly(self.config, Atmosphere(config.site.altitude, forecast), values=self.means or None)
        body = nominal.bodies["rocket"]
        self.liftoff: float = body.event("liftoff").t
        self.burnout: float = body.event("burnout").t - self.liftoff if body.event("burnout") else 0.0
        self.canopies = Canopies(self.config, nominal)
        self.wind = WindReadings()
        self.drag_readings: dict[int, list[float]] = {}
        self._opened = self._planned = (0, -math.inf)
        """(canopies open, the telemetry time that count was first seen): as flown, and as planned."""
        self._preflight: Prediction | None = None

    def preflight(self) -> Prediction:
        """The prediction from the pad (the Monte Carlo of the description as it stands), made once."""
        if self._preflight is None:
            spec = mc.MonteCarloSpec(self.config, self.n_ascent, self.seed, self.sigmas, self.forecast, self.wind_model,
                                     means=self.means)
            self._preflight = self._run(spec, 0.0, "pad", 0, np.zeros(3), np.zeros(3), [])
            if self.floor:
                self._preflight = self._through_floor(spec, self._preflight)
        return self._preflight

    def _through_floor(self, spec, prediction: Prediction) -> Prediction:
        """The preflight prediction of where each flight passes the floor: each flown again with its history."""
        start = time.perf_counter()
        points = [crossing(mc.rerun(spec, i), self.floor) for i in range(spec.n)]
        points = np.array([p for p in points if p is not None]).reshape(-1, 2)
        zeros = np.zeros(points.shape[0])
        accumulator = LandingAccumulator(by_outcome=False)
        accumulator.add({"status": zeros, "failed": zeros, "landing_east_m": points[:, 0],
                         "landing_north_m": points[:, 1], "apogee_m": zeros})
        return replace(prediction, points=points, summary=accumulator.summary(),
                       cost_s=prediction.cost_s + time.perf_counter() - start)

    def open_count(self, estimate: Estimate) -> tuple[int, list[str]]:
        """Canopies open: the plan's (its triggers at this height and time), or the data's where the
        descent rate shows another count SETTLE_S after the apogee and after the plan's last change
        (a canopy takes seconds to open and the filter to see it)."""
        if estimate.phase not in (DESCENT, LANDED):
            return 0, []
        z, sink = float(estimate.x[2]), float(-estimate.x[5])
        t = estimate.time + self.liftoff
        planned = 0
        for chute in self.config.rocket.recovery.parachutes:
            if not planned_open(chute, z, t, self.burnout + self.liftoff):
                break
            planned += 1
        if planned != self._planned[0]:
            # The first count seen: the plan's first canopy opened at the apogee.
            first = not math.isfinite(self._planned[1])
            self._planned = (planned, estimate.apogee_time if first else estimate.time)
        if estimate.time - max(estimate.apogee_time, self._planned[1]) < SETTLE_S:
            return planned, []
        shown = self.canopies.shown(z, sink)
        if shown is None or shown == planned or not self._distinct(shown, planned, z):
            return planned, []
        names = ["no canopy"] + self.canopies.names
        return shown, [f"the descent at {sink:.1f} m/s and {z:.0f} m is {names[shown]}'s where the plan has "
                       f"{names[planned]}: flown as the data show"]

    def _distinct(self, a: int, b: int, altitude: float) -> bool:
        """Whether a descent under a canopies and one under b differ enough in rate to be told apart."""
        if min(a, b) == 0:
            return True
        ra, rb = self.canopies.rate(a - 1, altitude), self.canopies.rate(b - 1, altitude)
        return math.isfinite(ra) and math.isfinite(rb) and abs(math.log(ra / rb)) > math.log(DISTINCT)

    def predict(self, estimate: Estimate) -> Prediction:
        """The landing predicted from ``estimate`` (the preflight one before a launch and early in the boost)."""
        if not estimate.launched or (estimate.phase == BOOST and np.linalg.norm(estimate.x[3:6]) < DIRECTION_SPEED):
            return replace(self.preflight(), cost_s=0.0)  # made once; this update costs nothing
        opened, notes = self.open_count(estimate)
        if opened != self._opened[0]:
            self._opened = (opened, estimate.time)
        settled = self.settled(estimate)
        if settled:
            self.wind.add(estimate)
        t = estimate.time + self.liftoff
        position, velocity = estimate.x[0:3].copy(), estimate.x[3:6].copy()
        position[2] = max(position[2] - self.floor, 0.1)
        config = replace(self.air_config, initial=InitialState(time=t, position=tuple(position),
                                                               velocity=tuple(velocity)))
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
            wind_model = self.wind.conditioned(wind_model, self.forecast, self.air_config.site.altitude, self.floor)
        sigmas = {k: (0.0 if k in AIR_START_LEFT_OUT else v) for k, v in self.sigmas.items()}
        means = self._canopy_drag(estimate, opened, settled, sigmas, notes)
        spec = mc.MonteCarloSpec(config, n, self.seed, sigmas, self.forecast, wind_model, means=means, starts=starts)
        return self._run(spec, estimate.time, estimate.phase, opened, position, velocity, notes)

    def settled(self, estimate: Estimate) -> bool:
        """Under a canopy at its steady rate: SETTLE_S after the apogee and after the canopies last
        changed, and not decelerating (an opening's jolt, the lag of the drift behind it)."""
        return (estimate.phase == DESCENT and abs(estimate.x[8]) < STEADY_ACCELERATION
                and estimate.time - max(estimate.apogee_time, self._opened[1]) >= SETTLE_S)

    def _canopy_drag(self, estimate: Estimate, opened: int, settled: bool, sigmas: dict, notes: list) -> dict:
        """The parameter centres, with the canopies' C_D factor read from the steady descent rates under
        the open one so far (at terminal speed in the same air, rate^2 ~ 1 / C_D A, as rocket-sim
        calibrate reads it; their mean over the readings); its spread then the readings' own (at least
        OBSERVED_CD_SIGMA) when no canopy is still to come."""
        means = dict(self.means)
        z, sink = float(estimate.x[2]), float(-estimate.x[5])
        nominal = self.canopies.rate(opened - 1, z) if opened else math.nan
        if settled and sink > 1.0 and math.isfinite(nominal):
            self.drag_readings.setdefault(opened, []).append((nominal / sink) ** 2)
        readings = self.drag_readings.get(opened, [])
        if len(readings) < MIN_DRAG_READINGS:
            return means
        factor = float(np.mean(readings)) * means.get("c_d", 1.0)
        means["c_d"] = factor
        if opened == len(self.canopies.names):
            sigmas["c_d"] = max(OBSERVED_CD_SIGMA, float(np.std(readings) / np.mean(readings)))
        notes.append(f"{self.canopies.names[opened - 1]}'s drag x{factor:.2f} of the description's, from "
                     f"{len(readings)} steady descent rates")
        return means

    def _starts(self, rng: np.random.Generator, t: float, estimate: Estimate, n: int) -> np.ndarray:
        """(n, 14) air starts: position and velocity drawn from the estimate, the roll axis along the
        drawn velocity (a stable rocket flies nearly so), at rest in rotation."""
        draws = rng.multivariate_normal(estimate.x[:6], estimate.P[:6, :6], size=n, method="eigh")
        draws[:, 2] = np.maximum(draws[:, 2] - self.floor, 0.1)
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
