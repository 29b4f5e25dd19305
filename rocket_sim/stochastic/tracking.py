"""The rocket's state from its telemetry: a Kalman filter over GNSS position, barometric altitude and the
axial accelerometer, and the flight phase read from the data.

The state is x = (east, north, up, v_e, v_n, v_u, a_e, a_n, a_u) from the pad (ENU; m, m/s, m/s^2), a
constant-acceleration model driven by white jerk whose strength depends on the phase: the boost's
thrust, the coast's drag, a canopy's opening (under a canopy the horizontal drift is a velocity random
walk, DRIFT). Every measurement is gated: one whose innovation's squared Mahalanobis distance exceeds
the chi-square point of GATE_PROBABILITY is rejected with a warning, so a glitch never moves the
estimate. A position sensor rejected REJECTIONS_TO_INFLATE times running is right and the estimate wrong
(a GNSS receiver back after a gap, the drift meanwhile more than the model allowed): the positions it
measures are taken from it afresh, their velocities made uncertain by the jump over the gap. The
accelerometer's covariance is inflated instead, just enough for its sample to pass the gate (a canopy's
jolt the model did not expect). A barometer repeating one value while the estimate climbs or falls is
frozen and ignored until it moves; a sample older than the estimate is rejected (the ROS adapter orders
what arrives within its window first); a gap grows the covariance with the process noise, so the spread
of what is predicted from it grows too. Where the fixes stop (a receiver that loses lock after apogee)
the horizontal estimate is the drift model's guess; a prediction then starts from the estimate at the
last fix (``for_prediction``) and flies the wind model's uncertainty over the heights since, instead of
trusting that guess.
"""
from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import chi2

from rocket_sim.core.constants import G0

PAD, BOOST, COAST, DESCENT, LANDED = "pad", "boost", "coast", "descent", "landed"
GATE_PROBABILITY = 0.999
REJECTIONS_TO_INFLATE = 5
RESTART_S = 10.0
"""s: the velocity's spread after a restart from samples too close in time to give a slope."""
GAP_WARN_S = 5.0
"""s: a gap this long in the telemetry is said."""
FIX_GAP_S = 3.0
"""s: a prediction starts from the last GNSS fix's estimate when the newest is older than this (below)."""
JERK = {PAD: (0.01, 1e3), BOOST: (3e4, 3e4), COAST: (100.0, 100.0), DESCENT: (None, 30.0), LANDED: (0.01, 0.01)}
"""(m/s^3)^2 s: the white jerk's spectral density in each phase, horizontal and vertical: on the pad
the climb may begin at any moment; at a canopy's opening the descent rate changes fast."""
DRIFT, DRIFT_SINK = 0.05, 25.0
"""(m/s^2)^2 s, m/s: under a canopy the body drifts with the wind, so its horizontal velocity is a
random walk of this density (no acceleration state: about 1.7 m/s and 60 m in a minute without a fix)
rather than an integrated one, which would let a gap in the fixes grow kilometres wide. Falling faster
than DRIFT_SINK (a fall without a canopy) it passes through the wind's layers faster, and the density
grows with the square of the descent rate."""
GNSS_SIGMA = (5.0, 5.0, 15.0)
"""m: a GNSS fix's east, north and up standard deviations (the vertical is a receiver's weakest)."""
LAUNCH_HEIGHT = 10.0
"""m: the estimate this far above the pad and climbing is a launch."""
APOGEE_SINK = 2.0
"""m/s: the climb is over once the estimate sinks this fast."""
LANDED_HEIGHT, LANDED_SPEED = 15.0, 2.0
"""m, m/s: at rest near the ground."""
FROZEN_S, FROZEN_RATE = 1.0, 5.0
"""s, m/s: a barometer repeating one value this long while the estimate moves faster than this is frozen."""


@functools.cache
def _gate(dimensions: int) -> float:
    """The squared Mahalanobis distance beyond which a measurement of ``dimensions`` is rejected."""
    return float(chi2.ppf(GATE_PROBABILITY, dimensions))


def baro_sigma(speed: float) -> float:
    """m: a barometric altitude's standard deviation; the static port's error grows with the speed
    (several tens of metres through Mach 1)."""
    return 2.0 + 0.1 * speed


@dataclass
class Estimate:
    """The filter's state at ``time`` (s since launch, or the telemetry clock before it): x (9,), P (9, 9)."""
    time: float
    x: np.ndarray
    P: np.ndarray
    phase: str
    launched: bool
    apogee: float
    """m above the pad: the highest estimate so far."""
    apogee_time: float
    """s since launch when it was reached."""

    @property
    def position(self) -> np.ndarray:
        return self.x[0:3]

    @property
    def velocity(self) -> np.ndarray:
        return self.x[3:6]


@dataclass
class Tracker:
    """Feed it measurements in time order (``gnss``, ``baro``, ``axial``); read ``estimate()``.
    ``warn(text)`` is told of every rejection (the ROS node logs a WARN); ``burnout_time`` (s after
    launch) ends the boost."""
    burnout_time: float = 3.0
    warn: Callable[[str], None] = lambda text: None
    time: float = -math.inf
    x: np.ndarray = field(default_factory=lambda: np.zeros(9))
    P: np.ndarray = field(default_factory=lambda: np.diag([1e6, 1e6, 1e4, 1e2, 1e2, 1e2, 1e2, 1e2, 1e2]))
    phase: str = PAD
    launch_time: float | None = None
    apogee: float = 0.0
    apogee_time: float = 0.0
    rejected: dict = field(default_factory=dict)
    counts: dict = field(default_factory=lambda: {"accepted": 0, "rejected": 0})
    anchor: Estimate | None = None
    """The estimate just after the last GNSS fix was taken."""
    _baro_last: tuple = (math.nan, -math.inf)
    _frozen: bool = False

    def estimate(self) -> Estimate:
        since = self.time - self.launch_time if self.launch_time is not None else self.time
        return Estimate(since, self.x.copy(), self.P.copy(), self.phase, self.launch_time is not None, self.apogee,
                        self.apogee_time)

    def for_prediction(self) -> Estimate:
        """The estimate to predict from: the newest, or the one at the last fix if that is more than
        FIX_GAP_S old (a track that had fixes and lost them)."""
        if self.anchor is not None and self.time - self.launch_time - self.anchor.time > FIX_GAP_S:
            return self.anchor
        return self.estimate()

    def _advance(self, t: float) -> bool:
        """Predict to t; False (the sample rejected) for one older than the estimate."""
        if t < self.time:
            self._reject("order", f"a sample at {t:.3f} s is older than the estimate ({self.time:.3f} s): rejected")
            return False
        if math.isfinite(self.time) and t > self.time:
            dt = t - self.time
            if dt > GAP_WARN_S and self.launch_time is not None:
                self.warn(f"no telemetry for {dt:.1f} s (to {t:.2f} s): the estimate's uncertainty grew with the gap")
            f, q = np.eye(9), np.zeros((9, 9))
            jerk = np.array([[dt**5 / 20, dt**4 / 8, dt**3 / 6], [dt**4 / 8, dt**3 / 3, dt**2 / 2],
                             [dt**3 / 6, dt**2 / 2, dt]])
            for k in range(3):
                density = JERK[self.phase][k // 2]
                f[k, 3 + k] = dt
                if density is None:  # a drift: velocity random walk, no acceleration
                    self.x[6 + k], self.P[6 + k, :], self.P[:, 6 + k] = 0.0, 0.0, 0.0
                    drift = DRIFT * max(1.0, (self.x[5] / DRIFT_SINK) ** 2)
                    q[np.ix_([k, 3 + k], [k, 3 + k])] = drift * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
                else:
                    f[k, 6 + k], f[3 + k, 6 + k] = 0.5 * dt * dt, dt
                    q[np.ix_([k, 3 + k, 6 + k], [k, 3 + k, 6 + k])] = jerk * density
            self.x = f @ self.x
            self.P = f @ self.P @ f.T + q
        self.time = t
        return True

    def _reject(self, sensor: str, text: str) -> None:
        self.counts["rejected"] += 1
        self.counts[sensor] = self.counts.get(sensor, 0) + 1
        # Every glitch is said; samples out of order come in runs when a subscriber's queue drops: said
        # at the first and then every hundredth.
        if sensor != "order" or self.counts[sensor] % 100 == 1:
            self.warn(text if sensor != "order" or self.counts[sensor] == 1
                      else f"{text} ({self.counts[sensor]} out of order so far)")

    def _update(self, sensor: str, z: np.ndarray, h: np.ndarray, r: np.ndarray, what: str) -> bool:
        innovation = z - h @ self.x
        s = h @ self.P @ h.T + r
        d2 = float(innovation @ np.linalg.solve(s, innovation))
        gate = _gate(z.size)
        if d2 > gate:
            self.rejected.setdefault(sensor, []).append((self.time, z))
            runs = len(self.rejected[sensor])
            if runs < REJECTIONS_TO_INFLATE:
                self._reject(sensor, f"{what} {d2 ** 0.5:.1f} sigma from the estimate: rejected")
                return False
            rows = [int(np.argmax(row)) for row in h]
            if all(k < 3 for k in rows):
                self.warn(f"{runs} {sensor} samples running disagree with the estimate: its position taken from them")
                self._restart(rows, r, self.rejected[sensor])
                return True
            # Scaling P by f scales the predicted part of s by f: the sample then sits at the gate's half.
            factor = 2.0 * d2 / gate
            self.warn(f"{runs} {sensor} samples running disagree with the estimate: its covariance inflated "
                      f"x{factor:.3g}")
            self.P *= factor
            s = h @ self.P @ h.T + r
        self.rejected[sensor] = []
        gain = np.linalg.solve(s, h @ self.P).T
        self.x = self.x + gain @ innovation
        joseph = np.eye(9) - gain @ h
        self.P = joseph @ self.P @ joseph.T + gain @ r @ gain.T
        self.counts["accepted"] += 1
        self._phase()
        return True

    def _restart(self, rows: list[int], r: np.ndarray, samples: list) -> None:
        """Positions ``rows`` from the newest of the rejected ``samples`` [(t, z)] (covariance r) and
        their velocities from the straight line through them (a least-squares slope's variance)."""
        t = np.array([s[0] for s in samples if s[1].size == len(rows)])
        z = np.array([s[1] for s in samples if s[1].size == len(rows)])
        span = float(np.ptp(t)) if t.size else 0.0
        for k, row in enumerate(rows):
            self.P[row, :], self.P[:, row] = 0.0, 0.0
            self.P[3 + row, :], self.P[:, 3 + row] = 0.0, 0.0
            self.P[row, row] = r[k, k]
            self.x[row] = z[-1, k]
            if span > 0.5:
                self.x[3 + row] = float(np.polyfit(t, z[:, k], 1)[0])
                self.P[3 + row, 3 + row] = 12.0 * r[k, k] / (t.size * span * span) + 1.0
            else:
                self.P[3 + row, 3 + row] = ((z[-1, k] - z[0, k]) / RESTART_S) ** 2 + 1.0
        self.rejected = {}
        self.counts["accepted"] += 1

    def gnss(self, t: float, enu: np.ndarray) -> bool:
        """A fix at ``t``: east, north, up (m from the pad; up NaN when the receiver gives none)."""
        enu = np.asarray(enu, float)
        if not (math.isfinite(t) and np.isfinite(enu[:2]).all()):
            self._reject("gnss", "a GNSS fix with NaN or infinite values: rejected")
            return False
        if not self._advance(t):
            return False
        rows = [0, 1, 2] if math.isfinite(enu[2]) else [0, 1]
        h = np.eye(9)[rows]
        taken = self._update("gnss", enu[rows], h, np.diag(np.square(np.asarray(GNSS_SIGMA)[rows])),
                             f"a GNSS fix at {t:.2f} s")
        if taken and self.launch_time is not None:
            self.anchor = self.estimate()
        return taken

    def baro(self, t: float, altitude: float) -> bool:
        """A barometric altitude (m above the pad) at ``t``."""
        if not (math.isfinite(t) and math.isfinite(altitude)):
            self._reject("baro", "a barometric altitude with NaN or infinite values: rejected")
            return False
        value, since = self._baro_last
        if altitude != value:
            self._baro_last, self._frozen = (altitude, t), False
        elif t - since >= FROZEN_S and abs(self.x[5]) > FROZEN_RATE:
            if not self._frozen:
                self.warn(f"the barometer has read {altitude:.1f} m for {t - since:.1f} s while the estimate moves at "
                          f"{self.x[5]:.0f} m/s: frozen, ignored until it changes")
            self._frozen = True
        if self._frozen:
            self.counts["rejected"] += 1
            return False
        if not self._advance(t):
            return False
        sigma = baro_sigma(float(np.linalg.norm(self.x[3:6])))
        return self._update("baro", np.array([altitude]), np.eye(9)[[2]], np.array([[sigma * sigma]]),
                            f"a barometric altitude at {t:.2f} s")

    def axial(self, t: float, specific_force: float) -> bool:
        """The accelerometer's reading along the roll axis (m/s^2, +g at rest), taken as along the
        velocity while the rocket climbs fast (a small angle of attack); ignored otherwise."""
        if not (math.isfinite(t) and math.isfinite(specific_force)):
            self._reject("accel", "an acceleration with NaN or infinite values: rejected")
            return False
        if not self._advance(t):
            return False
        v = self.x[3:6]
        speed = float(np.linalg.norm(v))
        if self.phase not in (BOOST, COAST) or speed < 30.0 or v[2] <= 0:
            return False
        direction = v / speed
        h = np.zeros((1, 9))
        h[0, 6:9] = direction
        sigma = 2.0 + 0.05 * abs(specific_force)
        return self._update("accel", np.array([specific_force - G0 * direction[2]]), h, np.array([[sigma * sigma]]),
                            f"an acceleration at {t:.2f} s")

    def event(self, t: float, name: str) -> None:
        """A flight computer's or the simulator's event ("launch", "liftoff", "apogee", "drogue", ...)."""
        if name in ("launch", "liftoff") and self.launch_time is None:
            self.launch_time, self.phase = t, BOOST
        elif name == "apogee" and self.phase in (BOOST, COAST):
            self.phase = DESCENT
        elif name in ("landed", "touchdown"):
            self.phase = LANDED

    def _phase(self) -> None:
        up, climb = self.x[2], self.x[5]
        if self.launch_time is not None and up > self.apogee and self.phase in (BOOST, COAST):
            self.apogee, self.apogee_time = float(up), self.time - self.launch_time
        if self.phase == PAD and up > LAUNCH_HEIGHT and climb > 5.0:
            # The launch was when the climb began: back along the estimated climb rate.
            self.launch_time, self.phase = self.time - max(0.0, up / max(climb, 1.0)), BOOST
        elif self.phase == BOOST and self.time - self.launch_time >= self.burnout_time:
            self.phase = COAST
        elif self.phase == COAST and climb < -APOGEE_SINK:
            self.phase = DESCENT
        elif self.phase == DESCENT and up < LANDED_HEIGHT and np.linalg.norm(self.x[3:6]) < LANDED_SPEED:
            self.phase = LANDED
